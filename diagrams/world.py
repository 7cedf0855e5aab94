"""The world alone: drive the Turtlebot open loop with a constant command.

    python diagrams/world.py head_on --v 0.5 --w 0.3 --duration 10 [--meshcat] [--record F.html]

Builds the scenario's MultibodyPlant (robot, pedestrians, obstacles), a DiffDriveController
fed a constant ``[v, w]``, Odometry and the Lidar2D, simulates, and prints the final true pose
and the real-time factor (the same as ``drake-nav world``). With ``--meshcat`` it shows the
world and the scan points (blue static, red pedestrian, by truth label) live; ``--record``
writes a self-contained HTML replay.
"""

import argparse
import json
import sys

from drake_nav import load_scenario
from drake_nav.open_loop import OpenLoopResult, drive_open_loop
from drake_nav.scenario import Scenario


def run(
    *,
    scenario: Scenario,
    v: float = 0.5,
    w: float = 0.0,
    duration: float = 5.0,
    seed: int = 0,
    meshcat=None,
    record: str | None = None,
    realtime_rate: float = 0.0,
) -> OpenLoopResult:
    """Drive ``scenario``'s robot with a constant command (m/s, rad/s) for ``duration`` s."""
    return drive_open_loop(
        scenario,
        v,
        w,
        duration,
        seed=seed,
        meshcat=meshcat,
        record=record,
        realtime_rate=realtime_rate,
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", help="a YAML path or a built-in name")
    parser.add_argument("--v", type=float, default=0.5, help="m/s")
    parser.add_argument("--w", type=float, default=0.0, help="rad/s")
    parser.add_argument("--duration", type=float, default=5.0, help="simulated s")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--meshcat", action="store_true", help="show it in Meshcat, real time")
    parser.add_argument("--record", metavar="FILE.html", help="write an HTML replay")
    args = parser.parse_args(argv)
    meshcat = None
    if args.meshcat:
        from drake_nav.visualization import make_meshcat

        meshcat = make_meshcat()
        print(f"Meshcat: {meshcat.web_url()}")
    result = run(
        scenario=load_scenario(args.scenario),
        v=args.v,
        w=args.w,
        duration=args.duration,
        seed=args.seed,
        meshcat=meshcat,
        record=args.record,
        realtime_rate=1.0 if meshcat else 0.0,
    )
    print(json.dumps(result.summary()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
