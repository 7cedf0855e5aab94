"""Real-time factor of the world alone: the wheel-contact Turtlebot and N scripted people.

    python benchmarks/world_rtf.py [--people 5] [--duration 20]

Prints the plant's time step, the number of pedestrians, simulated and wall time and the
real-time factor, for the robot alone and with the pedestrians (one core).
"""

import argparse

from drake_nav import scenario_from_string
from drake_nav.open_loop import drive_open_loop


def crowd_scenario(people: int) -> str:
    lines = [
        "world: {bounds: [0, 0, 12, 10], walls: true, boxes: [{center: [4, 7], size: [1, 1]}],",
        "        cylinders: [{center: [8, 3], radius: 0.4}]}",
        "robot: {start: [1, 5, 0], goal: [11, 5]}",
        "pedestrians:",
    ]
    for i in range(people):
        y = 1.0 + 8.0 * (i + 0.5) / max(people, 1)
        lines.append(
            f"  - {{waypoints: [[11, {y:.2f}], [1, {y:.2f}], [11, {y:.2f}]], speed: 1.0}}"
        )
    if people == 0:
        lines[-1] = "pedestrians: []"
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--people", type=int, default=5)
    parser.add_argument("--duration", type=float, default=20.0, help="simulated s")
    args = parser.parse_args()
    print(f"{'pedestrians':>11} {'lidar':>6} {'sim s':>7} {'wall s':>7} {'RTF':>6}")
    for people in sorted({0, args.people}):
        scenario = scenario_from_string(crowd_scenario(people), "crowd")
        for lidar in (False, True):
            r = drive_open_loop(scenario, 0.4, 0.1, args.duration, lidar=lidar)
            print(
                f"{people:>11} {'on' if lidar else 'off':>6} {r.sim_time_s:7.1f} "
                f"{r.wall_time_s:7.2f} {r.real_time_factor:6.1f}"
            )
    print("time step 2e-3 s (SAP); RTF = simulated / wall time, > 1 is faster than real time")


if __name__ == "__main__":
    main()
