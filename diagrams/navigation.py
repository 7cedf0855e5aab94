"""The navigation diagram: build it, write its Graphviz picture, run an episode.

    python diagrams/navigation.py head_on [--method gvo_rrt] [--seed 0] [--out DIR]

Writes DIR/navigation_METHOD.dot (``Diagram.GetGraphvizString``) and, where Graphviz's ``dot``
is installed, the SVG; then runs an episode and writes result.json, trajectory.csv and
tracks.csv beside it (as ``drake-nav run``).
"""

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from drake_nav import load_scenario
from drake_nav.episode import EpisodeResult, run_episode, write_episode
from drake_nav.navigation import build_navigation_diagram
from drake_nav.scenario import Scenario


def run(
    *,
    scenario: Scenario,
    method: str = "gvo_rrt",
    seed: int = 0,
    out: str | Path = "out/navigation",
    meshcat=None,
) -> EpisodeResult:
    """Write the diagram's .dot (and .svg) to ``out`` and run one episode there."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    nav = build_navigation_diagram(scenario, method, seed)
    dot = out / f"navigation_{method}.dot"
    dot.write_text(nav.diagram.GetGraphvizString(max_depth=1))
    if shutil.which("dot"):
        subprocess.run(
            ["dot", "-Tsvg", str(dot), "-o", str(dot.with_suffix(".svg"))], check=False, timeout=60
        )
    result = run_episode(scenario, method, seed, meshcat=meshcat)
    write_episode(result, out)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", help="a YAML path or a built-in name")
    parser.add_argument("--method", default="gvo_rrt")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="out/navigation")
    args = parser.parse_args(argv)
    result = run(
        scenario=load_scenario(args.scenario), method=args.method, seed=args.seed, out=args.out
    )
    print(result.summary_line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
