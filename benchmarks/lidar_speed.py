"""Lidar2D cost per scan against the number of shapes (811 beams, one core).

    python benchmarks/lidar_speed.py [--repeats 200]

Builds rooms with N shapes (walls + boxes + cylinders, half of them rotated), times the
Lidar2D's cast (pose queries from the QueryObject + analytic casting, noise-free) and prints ms
per scan and the ratio to the 2 ms target at 30 shapes.
"""

import argparse
import time

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from drake_nav import scenario_from_string
from drake_nav.world import add_lidar, build_world

TARGET_MS = 2.0


def room(n_shapes: int, seed: int = 0) -> str:
    rng = np.random.default_rng(seed)
    n = max(n_shapes - 4, 0)  # the walls are 4 boxes
    boxes, cyls = [], []
    for i in range(n):
        x, y = rng.uniform(1.5, 18.5, 2)
        while min(np.hypot(x - 10, y - 10), np.hypot(x - 18, y - 18)) < 1.2:
            x, y = rng.uniform(1.5, 18.5, 2)
        if i % 2:
            boxes.append(f"{{center: [{x:.2f}, {y:.2f}], size: [0.6, 0.4], yaw: {i * 0.3:.2f}}}")
        else:
            cyls.append(f"{{center: [{x:.2f}, {y:.2f}], radius: 0.3}}")
    return (
        f"world: {{bounds: [0, 0, 20, 20], walls: true, boxes: [{', '.join(boxes)}],"
        f" cylinders: [{', '.join(cyls)}]}}\n"
        "robot: {start: [10, 10, 0], goal: [18, 18]}\n"
    )


def time_cast(n_shapes: int, repeats: int) -> tuple[int, float]:
    builder = DiagramBuilder()
    world = build_world(builder, scenario_from_string(room(n_shapes)))
    lidar = add_lidar(builder, world)
    diagram = builder.Build()
    context = lidar.GetMyContextFromRoot(diagram.CreateDefaultContext())
    query = lidar.GetInputPort("geometry_query").Eval(context)
    lidar.cast(query)
    start = time.perf_counter()
    for _ in range(repeats):
        lidar.cast(query)
    return lidar.num_targets, (time.perf_counter() - start) / repeats * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    print(f"{'shapes':>6} {'ms/scan':>8} {'ratio to 2 ms':>14}")
    for n in (5, 10, 20, 30, 50, 100):
        shapes, ms = time_cast(n, args.repeats)
        print(f"{shapes:>6} {ms:8.3f} {ms / TARGET_MS:14.2f}")


if __name__ == "__main__":
    main()
