"""The planner benchmarks' own logic: their options and statistics (the benchmarks' numbers are
measurements, not tests; OMPL is not needed here)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import gvo_ablation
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


def test_gvo_ablation_variants_are_valid_overrides():
    from drake_nav.params import Params
    from drake_nav.profiles import configure_params

    for name, (profile, overrides) in gvo_ablation.VARIANTS.items():
        configure_params(Params(), profile, overrides)  # raises on a bad one
        if name.startswith("no_"):
            assert profile == "default" and len(overrides) == 1, name
    # lean: every unproven addition off at once, each as its own row switches it off
    lean = gvo_ablation.VARIANTS["lean"][1]
    assert len(lean) == len(gvo_ablation.UNPROVEN) == 11
    assert "gvo.person_margin=0" not in lean and "gvo.turn_away=false" in lean


def test_gvo_ablation_paired_difference():
    """Per (scenario, seed) differences: identical outcomes give exactly 0 with a zero-width
    interval; one scenario 10 of 10 better, another equal, gives +0.5 with an interval that
    stays inside [0, 1] and includes 0.5."""
    rng = np.random.default_rng(0)
    keys = [(s, k) for s in ("a", "b") for k in range(10)]
    same = {k: 1.0 for k in keys}
    assert gvo_ablation.paired_difference(same, same, float, rng) == (0.0, 0.0, 0.0)
    better = {k: 1.0 if k[0] == "a" else 0.0 for k in keys}
    worse = dict.fromkeys(keys, 0.0)
    mean, lo, hi = gvo_ablation.paired_difference(better, worse, float, rng)
    assert mean == 0.5 and 0.0 <= lo <= 0.5 <= hi <= 1.0
    assert gvo_ablation.paired_difference(better, {}, float, rng) is None


def _ablation_rows(path, outcomes):
    path.parent.mkdir(parents=True)
    cols = ["scenario", "method", "profile", "seed", "outcome", "time_to_goal", "impact_speed"]
    lines = [",".join([*cols, "mean_abs_dw_dt"])]
    for seed, (outcome, impact) in enumerate(outcomes):
        ttg = "10" if outcome == "success" else ""
        lines.append(f"s1,gvo_rrt,x,{seed},{outcome},{ttg},{impact},1.5")
    path.write_text("\n".join(lines) + "\n")


def test_gvo_ablation_report_counts_fast_collisions_and_marks_differences(tmp_path):
    """Default: 10 successes. A variant: 6 successes, 3 collisions at 0.5 m/s and 1 at rest
    (0.0 m/s): 3 fast collisions of 10; its success 40 points below the default's, an interval
    that excludes 0 (marked **)."""
    _ablation_rows(tmp_path / "default" / "paper" / "results.csv", [("success", "")] * 10)
    _ablation_rows(
        tmp_path / "no_x" / "paper" / "results.csv",
        [("success", "")] * 6 + [("collision", "0.5")] * 3 + [("collision", "0.0")],
    )
    text = gvo_ablation.report(tmp_path)
    line = next(x for x in text.splitlines() if "| no_x |" in x)
    cells = [c.strip() for c in line.split("|")[1:-1]]
    assert cells[3] == "10" and cells[4].startswith("6/10") and cells[5].startswith("3/10")
    assert cells[6].startswith("4/10") and cells[7].startswith("0/10")
    assert cells[8].startswith("-40.0") and cells[8].endswith("**")
    assert cells[10].startswith("10.00")


def test_the_results_page_is_generated_from_the_committed_benches():
    import results_tables

    assert results_tables.main(["--check"]) == 0


def test_the_results_tables_count_outcomes_as_the_files_hold_them(tmp_path):
    import results_tables

    header = "scenario,method,profile,seed,outcome,impact_speed,at_fault,error\n"
    lines = [
        "s,gvo_rrt,default,0,success,,,",
        "s,gvo_rrt,default,1,collision,0.35,robot,",
        "s,gvo_rrt,default,2,collision,0.02,person,",
        "s,gvo_rrt,default,3,timeout,,,",
    ]
    path = tmp_path / "results.csv"
    path.write_text(header + "\n".join(lines) + "\n")
    rows = results_tables.load_rows(path)
    assert [r["seed"] for r in rows] == [0, 1, 2, 3]
    line = results_tables.totals(rows).splitlines()[-1]
    cells = [c.strip() for c in line.strip("|").split("|")]
    # 1 of 4 succeeded (Wilson 95%: 4.6-69.9%); 2 collisions, one above 0.1 m/s, the robot's
    assert cells[:2] == ["gvo_rrt", "4"]
    assert cells[2] == "1 (25.0%, 4.6-69.9)"
    assert cells[3:] == ["2", "1", "1", "1", "0"]


def test_the_committed_ablation_rows_are_whole_and_reported():
    """docs/ablation/<variant>/<suite>/results.csv: each suite's 20 seeds (20-39) of every
    scenario, and the report's success counts those rows' successes."""
    import csv
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "docs" / "ablation"
    table = gvo_ablation.report(root)
    found = sorted(root.glob("*/*/results.csv"))
    assert found
    for path in found:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
        scenarios = {r["scenario"] for r in rows}
        assert {int(r["seed"]) for r in rows} == set(range(20, 40)), path
        assert len(rows) == 20 * len(scenarios), path
        wins = sum(r["outcome"] == "success" for r in rows)
        variant, suite = path.parent.parent.name, path.parent.name
        assert f"| {suite} | {variant} | gvo_rrt | {len(rows)} | {wins}/{len(rows)} (" in table
