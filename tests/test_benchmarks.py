"""The planner benchmarks' own logic: their options and statistics (the benchmarks' numbers are
measurements, not tests; OMPL is not needed here)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import planner_ablation
import planner_vs_ompl


def test_set_overrides_are_planner_fields_checked_like_parameters():
    got = planner_vs_ompl._overrides(["informed_rounds=2", "grid_route=true", "density=6"])
    assert got == {"informed_rounds": 2, "grid_route": True, "density": 6.0}
    with pytest.raises(SystemExit, match="--set rounds=2: must be FIELD=VALUE"):
        planner_vs_ompl._overrides(["rounds=2"])
    with pytest.raises(SystemExit, match="--set grid_route=yes: must be true or false"):
        planner_vs_ompl._overrides(["grid_route=yes"])
    with pytest.raises(SystemExit, match="informed_rounds"):
        planner_vs_ompl._overrides(["informed_rounds=0"])  # outside its bounds


def test_the_ablations_intervals():
    # Wilson's interval for 0 of 100: [0, z^2 / (n + z^2)] with z = 1.96.
    lo, hi = planner_ablation._wilson(0, 100)
    assert lo == pytest.approx(0.0, abs=1e-12)
    assert hi == pytest.approx(1.959964**2 / (100 + 1.959964**2), rel=1e-4)
    # Every map's runs equal: the bootstrap interval of their mean is that value.
    same = [np.full(5, 1.02) for _ in range(10)]
    assert planner_ablation._bootstrap_mean(same, np.random.default_rng(0)) == pytest.approx(
        (1.02, 1.02)
    )
    spread = [np.full(5, v) for v in np.linspace(1.0, 1.1, 20)]
    lo, hi = planner_ablation._bootstrap_mean(spread, np.random.default_rng(0))
    assert lo < 1.05 < hi and hi - lo < 0.05


def test_a_benchmark_json_reports_as_a_table(tmp_path):
    row = dict(
        map=3, rrt_share=1.0, first_ms=9.0, median_ms=80.0, max_ms=120.0, length=14.0,
        ompl_length=15.0, ompl_range="14.50-16.00", grid_length=13.9,
        vs_ompl=14.0 / 15.0, vs_grid=14.0 / 13.9,
    )  # fmt: skip
    data = dict(
        seeds=5, sources={"rrt_informed": 4, "rrt_first": 1}, failures=[], median_ms=80.0,
        max_ms=120.0, maps=[row],
    )  # fmt: skip
    path = tmp_path / "b.json"
    path.write_text(json.dumps(data))
    text = planner_vs_ompl.report(str(path))
    assert (
        "| 3 | 100% | 9 | 80 / 120 | 14.00 | 15.00 (14.50-16.00) | 13.90 | 0.933 | 1.007 |" in text
    )
    assert "5 of 5 paths from the RRT*" in text and "0 maps above 1.03); / the grid" in text
