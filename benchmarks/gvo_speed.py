"""GVOSelector decision time against the number of sampled actions (one core).

    python benchmarks/gvo_speed.py [--repeats 50]

A realistic scene: 811 scan points on a 10 x 8 room's walls and two boxes seen from the robot,
5 confirmed tracks around it, 30 steps of 0.1 s (t_d_th = 3 s); prints ms per decision for
n = 100, 500, 2000 and the ratio to the 5 ms target at 500.
"""

import argparse
import dataclasses as dc
import time

import numpy as np

from drake_nav.algorithms.gvo import gvo_decide
from drake_nav.params import GVOParams, PlatformParams

TARGET_MS = 5.0


def scan_points(pose) -> np.ndarray:
    a = pose[2] + np.deg2rad(np.linspace(-135, 135, 811))
    c, s = np.cos(a), np.sin(a)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (10 - pose[0]) / c, np.where(c < 0, -pose[0] / c, np.inf))
        ty = np.where(s > 0, (8 - pose[1]) / s, np.where(s < 0, -pose[1] / s, np.inf))
    r = np.minimum(tx, ty)
    r[300:340] = 1.8  # two boxes in view
    r[560:600] = 2.5
    return pose[:2] + r[:, None] * np.column_stack([c, s])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    pose = np.array([4.0, 4.0, 0.0])
    pts = scan_points(pose)
    means = np.array(
        [[6, 4.5, -1, 0], [7, 3, -0.5, 0.5], [5, 6, 0, -1], [3, 2, 1, 0.3], [8, 6, -0.8, -0.8]],
        float,
    )
    covs = np.tile(np.diag([0.01**2, 0.01**2, 0.1**2, 0.1**2]), (5, 1, 1))
    radii = np.full(5, 0.3)
    platform = PlatformParams()
    print(f"{'n':>6} {'actions':>8} {'steps':>6} {'ms/decision':>12}")
    for n in (100, 500, 2000):
        params = dc.replace(GVOParams(), n_actions=n, t_d_th=3.0)
        gvo_decide(pose, np.array([0.8, 0.0]), pts, means, covs, radii, params, platform)
        start = time.perf_counter()
        for _ in range(args.repeats):
            d = gvo_decide(pose, np.array([0.8, 0.0]), pts, means, covs, radii, params, platform)
        ms = (time.perf_counter() - start) / args.repeats * 1e3
        steps = int(np.ceil(3.0 / params.dt))
        print(f"{n:>6} {len(d.actions):>8} {steps:>6} {ms:12.2f}")
        if n == 500:
            ratio = ms / TARGET_MS
    print(f"n = 500: {ratio:.2f} x the 5 ms target (mode of the last decision: {d.mode})")


if __name__ == "__main__":
    main()
