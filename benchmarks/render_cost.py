"""What an episode video costs: ``drake-nav render`` of one episode to GIF and MP4.

    python benchmarks/render_cost.py [--scenario scene4] [--seed 0] [--fps 15]

Runs the episode (``gvo_rrt``, its scans kept), then renders it to GIF (without and with the
scan) and to MP4 (when imageio-ffmpeg is installed), and prints per video: render time, file
size, frames per simulated second, against the targets for a 20 s episode (GIF in at most
30 s, at most 5 MB, at least 10 frames per simulated second). Wall-clock numbers: they depend
on the machine and its load.
"""

import argparse
import tempfile
import time
from pathlib import Path

from drake_nav import load_scenario
from drake_nav.episode import run_episode, write_episode
from drake_nav.render import render_run


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="scene4")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=15.0)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        result = run_episode(load_scenario(args.scenario), "gvo_rrt", args.seed, scans=True)
        write_episode(result, tmp / "run")
        sim = float(result.trajectory[-1, 0])
        print(f"{args.scenario} seed {args.seed}: {result.outcome}, {sim:.1f} s simulated")
        print("| video | render (s) | size (MB) | frames / sim s | targets (GIF) |")
        print("|---|---:|---:|---:|---|")
        videos = [("gif", False), ("gif", True)]
        try:
            import imageio_ffmpeg  # noqa: F401

            videos.append(("mp4", False))
        except ImportError:
            print("(imageio-ffmpeg not installed: no MP4)")
        for suffix, scan in videos:
            out = tmp / f"v{'_scan' if scan else ''}.{suffix}"
            start = time.perf_counter()
            render_run(tmp / "run", out, fps=args.fps, scan=scan, progress=False)
            wall = time.perf_counter() - start
            mb = out.stat().st_size / 1e6
            frames = int(sim * args.fps) + 1
            target = "<= 30 s, <= 5 MB, >= 10" if suffix == "gif" else ""
            print(
                f"| {suffix}{' + scan' if scan else ''} | {wall:.1f} | {mb:.2f} "
                f"| {frames / max(sim, 1e-9):.1f} | {target} |"
            )


if __name__ == "__main__":
    main()
