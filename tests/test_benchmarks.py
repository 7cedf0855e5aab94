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


def test_paired_difference_with_strata_sees_an_effect_confined_to_one_scenario():
    """One scenario of four 10 of 10 better, the other three identical: resampling scenarios
    draws only untouched ones with probability (3/4)^4 = 32%, so that interval reaches 0;
    with the scenarios fixed strata every draw holds the one scenario's ten differences of 1,
    so the interval is exactly 10 / 40 = 0.25 at both ends."""
    keys = [(s, k) for s in ("a", "b", "c", "d") for k in range(10)]
    better = {k: 1.0 if k[0] == "a" else 0.0 for k in keys}
    worse = dict.fromkeys(keys, 0.0)
    rng = np.random.default_rng(0)
    mean, lo, hi = gvo_ablation.paired_difference(better, worse, float, rng)
    assert mean == 0.25 and lo == 0.0 and hi > 0.25
    assert gvo_ablation.paired_difference(better, worse, float, rng, strata=True) == (
        0.25,
        0.25,
        0.25,
    )
    # Within a scenario the seeds are still resampled: a mixed one gives a real interval.
    mixed = {k: float(k[1] % 2) if k[0] == "a" else 0.0 for k in keys}
    mean, lo, hi = gvo_ablation.paired_difference(mixed, worse, float, rng, strata=True)
    assert mean == 0.125 and 0.0 < lo < 0.125 < hi < 0.25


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


def _fake_episode(job, runs_dir):
    """A stand-in for an episode: with the tracker's maneuver model off the robot drives into
    a person at 0.5 m/s in every episode; with the static map off it fails one seed in two
    (success 50 points below); with the turn away off it arrives 1 s later; any other switch
    changes nothing."""
    from drake_nav.results_file import RESULT_COLUMNS

    row = dict.fromkeys(RESULT_COLUMNS)
    row.update(scenario=job.scenario, method=job.method, profile=job.profile, seed=job.seed)
    row.update(outcome="success", time_to_goal=10.0, impact_speed=None, sim_time_s=10.0)
    row.update(wall_time_s=0.0)
    row.update(error="", sweep=job.sweep)
    if "tracker.maneuver=false" in job.overrides:
        row.update(outcome="collision", time_to_goal=None, impact_speed=0.5)
    elif "gvo.static_map=false" in job.overrides and job.seed % 2:
        row.update(outcome="timeout", time_to_goal=None)
    if "gvo.turn_away=false" in job.overrides and row["outcome"] == "success":
        row.update(time_to_goal=11.0)
    return row


def _no_episode(job, runs_dir):
    raise AssertionError(f"ran {job.key} again")


def test_backward_elimination_keeps_what_is_measurably_needed_and_resumes(tmp_path, capsys):
    """Four candidates on the paper suite (4 scenarios x 6 seeds): the maneuver model's removal
    collides in every episode and the static map's fails half of them (both kept, outside their
    intervals); the turn away (1 s slower: time is not in the rule) and the stale stop (no
    change) go off, and the final stack has both off. A second call runs no episode and
    reports the same decisions; --steps stops after that many new steps."""
    import backward_elimination as be

    cands = "no_tracker_maneuver,no_turn_away,no_static_map,no_stale_stop"
    argv = ["--out", str(tmp_path / "e"), "--suites", "paper", "--first-seed", "3", "--runs",
            "6", "--jobs", "1", "--quiet", "--candidates", cands,
            "--set", "tracker.accel_noise_std=0.9"]  # fmt: skip
    assert be.main(argv, runner=_fake_episode) == 0
    record = json.loads((tmp_path / "e" / "elimination.json").read_text())
    assert record["kept"] == ["no_tracker_maneuver", "no_static_map"]
    assert record["off"] == ["no_turn_away", "no_stale_stop"]
    assert record["final_overrides"] == [
        "tracker.accel_noise_std=0.9", "gvo.turn_away=false", "gvo.stale_stop=false"
    ]  # fmt: skip
    maneuver = record["steps"][0]["diffs"]["paper"]
    assert maneuver["episodes"] == 24 and maneuver["fast"] == [24, 0]
    assert maneuver["d_fast"] == [1.0, 1.0, 1.0]
    static = record["steps"][2]["diffs"]["paper"]
    assert static["success"] == [12, 24] and static["d_success"][0] == pytest.approx(-0.5)
    assert static["d_success"][2] < 0
    assert (maneuver["changed"], maneuver["better"], maneuver["worse"]) == (24, 0, 24)
    assert (static["changed"], static["better"], static["worse"]) == (12, 0, 12)
    turn = record["steps"][1]["diffs"]["paper"]
    assert turn["changed"] == 24 and turn["d_time"] == pytest.approx([1.0, 1.0, 1.0])
    stale = record["steps"][3]["diffs"]["paper"]  # on the stack without the turn away
    assert stale["changed"] == 0 and stale["d_time"] == pytest.approx([0.0, 0.0, 0.0])
    first = capsys.readouterr().out
    assert "| 1 | no_tracker_maneuver | paper | 24 | 0 / 24 | 24 / 0 |" in first
    assert "off: no_turn_away, no_stale_stop; kept: no_tracker_maneuver, no_static_map" in first
    assert be.main(argv, runner=_no_episode) == 0  # resumed: every step complete
    assert capsys.readouterr().out == first
    # A new elimination limited to one step: the base and one candidate only.
    limited = ["--out", str(tmp_path / "f"), *argv[2:], "--steps", "1"]
    assert be.main(limited, runner=_fake_episode) == 0
    record = json.loads((tmp_path / "f" / "elimination.json").read_text())
    assert [s["candidate"] for s in record["steps"]] == ["no_tracker_maneuver"]
    assert not (tmp_path / "f" / "02_no_turn_away").exists()
    # --keep: the turn away kept whatever its rows say; the stale stop's step then runs on
    # the stack with it, and the record and the table say what the rule would have done.
    kept = ["--out", str(tmp_path / "g"), *argv[2:], "--keep", "no_turn_away"]
    assert be.main(kept, runner=_fake_episode) == 0
    record = json.loads((tmp_path / "g" / "elimination.json").read_text())
    assert record["kept"] == ["no_tracker_maneuver", "no_turn_away", "no_static_map"]
    assert record["off"] == ["no_stale_stop"]
    assert record["steps"][1]["by_rule"] == "off" and "by_rule" not in record["steps"][0]
    assert record["final_overrides"] == ["tracker.accel_noise_std=0.9", "gvo.stale_stop=false"]
    assert "| kept (--keep; the rule: off) |" in capsys.readouterr().out


def test_backward_elimination_refuses_bad_candidates(tmp_path, capsys):
    import backward_elimination as be

    with pytest.raises(SystemExit):
        be.main(["--out", str(tmp_path), "--candidates", "no_such_thing"])
    assert "paper-restoring row of gvo_ablation: no_such_thing" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        be.main(["--out", str(tmp_path), "--candidates", "with_overtake"])
    assert "with_overtake" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        be.main(["--out", str(tmp_path), "--candidates", "no_escape,no_escape"])
    assert "named twice" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        be.main(["--out", str(tmp_path), "--candidates", "no_escape", "--keep", "no_static_map"])
    assert "--keep: not a candidate: no_static_map" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        be.main(["--out", str(tmp_path), "--set", "gvo.p_th=abc", "--suites", "paper"])
    assert "gvo.p_th=abc: must be a number" in capsys.readouterr().err
    assert not (tmp_path / "base" / "paper" / "results.csv").exists()


def test_backward_elimination_candidates_are_ablation_rows_once_each():
    import backward_elimination as be

    assert len(set(be.CANDIDATES)) == len(be.CANDIDATES)
    assert all(c in gvo_ablation.VARIANTS for c in be.CANDIDATES)
    assert all(c.startswith("no_") or c in gvo_ablation.PAPER_RESTORED for c in be.CANDIDATES)
    # measured outside their intervals where their failures live: never candidates
    proven = {"no_person_margin", "no_person_escape", "no_free_space_evidence"}
    proven |= {"no_bounded_clearing", "no_pose_uncertainty"}
    assert proven <= set(gvo_ablation.VARIANTS) and proven.isdisjoint(be.CANDIDATES)


def _perception_counts(phantoms, moving=100, recalled=90, visible=100, d2=(1.0, 3.0, 9.0)):
    import perception_switch as ps

    class Score:  # the fields of perception_eval.EpisodePerception that are counted
        phantom_track_scans, moving_track_scans = phantoms, moving
        recalled_scans, visible_scans = recalled, visible
        mahalanobis_d2 = np.array(d2)

    return ps.counts(Score())


def test_perception_switch_pools_counts_and_pairs_seeds():
    """Pooled ratios, not means of per-episode ratios; the same episodes differ by exactly 0;
    a switch whose removal adds phantoms in every seed has an interval above 0."""
    import perception_switch as ps

    e = _perception_counts(5, moving=50)
    assert e["phantom rate"] == (5, 50) and e["in 68%"] == (1, 3) and e["in 95%"] == (2, 3)
    on = {s: _perception_counts(s, moving=10 * (s + 1)) for s in range(10)}
    # 45 phantoms of 550 moving track-scans, not the mean of 0/10, 1/20, ...
    assert ps.pooled(list(on.values()), "phantom rate") == pytest.approx(45 / 550)
    assert ps.paired_rate_difference(on, on, "phantom rate") == (0.0, 0.0, 0.0)
    off = {s: _perception_counts(s + 20, moving=10 * (s + 1) + 20) for s in range(10)}
    d, lo, hi = ps.paired_rate_difference(on, off, "phantom rate")
    assert d == pytest.approx(245 / 750 - 45 / 550) and 0 < lo < d < hi
    text = ps.report(on, off, "s, x.y on / off")
    assert "| phantom rate | 8.2% | 32.7% | +24.5 (" in text and text.count("**") == 1
    assert "0: 0 / 20, 1: 1 / 21" in text


def test_perception_switch_refuses_a_directory_without_runs(tmp_path, capsys):
    import perception_switch as ps

    with pytest.raises(SystemExit):
        ps.main(["head_on", "clusterer.bounded_clearing", "--out", str(tmp_path), "--report"])
    assert "no on/runs/" in capsys.readouterr().err


def test_the_committed_elimination_is_what_its_rows_say(capsys):
    """docs/elimination/: every step's rows cover the base's (scenario, seed) pairs, and its
    decisions, read again from those rows, are the ones elimination.json records."""
    import csv

    import backward_elimination as be

    root = Path(__file__).resolve().parents[1] / "docs" / "elimination"
    record = json.loads((root / "elimination.json").read_text())
    base = {}
    for suite in record["suites"]:
        with (root / "base" / suite / "results.csv").open(newline="") as f:
            base[suite] = {(r["scenario"], int(r["seed"])) for r in csv.DictReader(f)}
        seeds = {s for _, s in base[suite]}
        assert seeds == set(range(record["first_seed"], record["first_seed"] + record["runs"]))
    assert record["steps"], "no step committed"
    argv = ["--out", str(root), "--report", "--first-seed", str(record["first_seed"])]
    argv += ["--runs", str(record["runs"]), "--suites", ",".join(record["suites"])]
    for o in record["base_overrides"]:
        argv += ["--set", o]
    if record.get("keep"):
        argv += ["--keep", ",".join(record["keep"])]
    if "confirm" in record:
        argv += ["--confirm-first-seed", str(record["confirm"]["first_seed"])]
    assert be.main(argv) == 0
    table = capsys.readouterr().out
    for step in record["steps"]:
        for suite in record["suites"]:
            path = root / f"{step['step']:02d}_{step['candidate']}" / suite / "results.csv"
            with path.open(newline="") as f:
                assert {(r["scenario"], int(r["seed"])) for r in csv.DictReader(f)} == base[suite]
            d = step["diffs"][suite]
            forced = " (--keep; the rule: off)" if "by_rule" in step else ""
            assert (
                f"| {step['step']} | {step['candidate']} | {suite} | {d['episodes']} "
                f"| {d['success'][0]} / {d['success'][1]} | {d['fast'][0]} / {d['fast'][1]} "
                f"| {be._pp(d['d_success'])} | {be._pp(d['d_fast'])} "
                f"| {step['decision']}{forced} |"
            ) in table
        assert ("by_rule" in step) <= (step["candidate"] in record.get("keep", []))
        assert step["decision"] == ("kept" if step["candidate"] in record["kept"] else "off")
    assert f"off: {', '.join(record['off']) or 'none'};" in table
    for suite, d in record.get("confirm", {}).get("diffs", {}).items():
        assert (
            f"| confirm | final vs base (seeds from {record['confirm']['first_seed']}) "
            f"| {suite} | {d['episodes']} | {d['success'][0]} / {d['success'][1]} |" in table
        )


def test_perception_clutter_groups_a_sweeps_episodes_by_its_values(tmp_path):
    """Each swept value is its own group, read from its own run directory; error rows and
    runs without scans are left out."""
    from perception_clutter import episode_groups

    a, b = (("clusterer.free_min_view", "0.2"),), (("clusterer.free_min_view", "0.3"),)
    rows = {
        ("room_1", "gvo_rrt", 7, a): {"outcome": "success"},
        ("room_1", "gvo_rrt", 7, b): {"outcome": "success"},
        ("stress_fast_people", "gvo_rrt", 7, b): {"outcome": "collision"},
        ("room_2", "gvo_rrt", 7, b): {"outcome": "error"},
        ("room_3", "gvo_rrt", 7, b): {"outcome": "timeout"},  # no scans kept
    }
    for name in (
        "room_1_gvo_rrt_7_clusterer.free_min_view=0.2",
        "room_1_gvo_rrt_7_clusterer.free_min_view=0.3",
        "stress_fast_people_gvo_rrt_7_clusterer.free_min_view=0.3",
        "room_2_gvo_rrt_7_clusterer.free_min_view=0.3",
    ):
        (tmp_path / name).mkdir()
        (tmp_path / name / "scans.npz").write_bytes(b"")
    got = episode_groups(rows, tmp_path)
    assert sorted(got) == [
        ("rooms", "gvo_rrt", a),
        ("rooms", "gvo_rrt", b),
        ("stress", "gvo_rrt", b),
    ]
    assert [(s, r.name) for s, _seed, _row, r in got[("rooms", "gvo_rrt", b)]] == [
        ("room_1", "room_1_gvo_rrt_7_clusterer.free_min_view=0.3")
    ]
    assert got[("stress", "gvo_rrt", b)][0][2]["outcome"] == "collision"
    plain = episode_groups({("room_1", "gvo_rrt", 7, ()): {"outcome": "success"}}, tmp_path)
    assert plain == {}  # room_1_gvo_rrt_7 was never run


def test_perception_clutter_pairs_each_arm_with_the_first_by_room():
    """Arm b has 10 fewer phantom track-scans of 100 in each of four rooms: -10 pp, an interval
    that excludes 0 (every resample is -10); recall is the same: 0 (0, 0)."""
    from types import SimpleNamespace

    from perception_clutter import paired_arms

    def score(phantoms):
        return SimpleNamespace(
            phantom_track_scans=phantoms,
            moving_track_scans=100,
            recalled_scans=9,
            visible_scans=10,
            mahalanobis_d2=np.array([1.0, 9.0]),
        )

    a, b = (("clusterer.free_min_view", "null"),), (("clusterer.free_min_view", "0.2"),)
    groups = {
        ("rooms", "gvo_rrt", a): [(f"room_{k}", 7, {}, score(20)) for k in range(4)],
        ("rooms", "gvo_rrt", b): [(f"room_{k}", 7, {}, score(10)) for k in range(4)],
    }
    text = paired_arms(groups)
    assert "each arm against clusterer.free_min_view=null" in text
    line = next(s for s in text.splitlines() if s.startswith("| clusterer.free_min_view=0.2"))
    assert "| 4 | 10.0%, -10.0 (-10.0, -10.0) ** | 90.0%, +0.0 (+0.0, +0.0) |" in line
    assert paired_arms({("rooms", "gvo_rrt", a): groups[("rooms", "gvo_rrt", a)]}) == ""
