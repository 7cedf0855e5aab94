"""The update schedule: one scan flows through the stack, in order, within one instant."""

import re
from pathlib import Path

import pytest
from pydrake.systems.analysis import Simulator

from drake_nav import schedule
from drake_nav.navigation import build_navigation_diagram
from drake_nav.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
PIPELINE = ["Lidar2D", "LidarClusterer", "KalmanTracker", "RRTStarPlanner", "KlancarFollower"]


def test_the_pipeline_runs_in_order_within_a_fraction_of_the_scan_period():
    offsets = [schedule.OFFSETS[name] for name in PIPELINE] + [schedule.GVO]
    assert offsets == sorted(offsets) and len(set(offsets)) == len(offsets)
    assert offsets[-1] < 0.1 / 15  # a tenth of a 15 Hz scan period
    assert schedule.GOAL_REFERENCE == schedule.FOLLOWER and schedule.DWA == schedule.GVO


def _at(nav, sim, t):
    sim.AdvanceTo(t)
    root = sim.get_context()

    def out(system, port):
        return system.GetOutputPort(port).Eval(system.GetMyContextFromRoot(root))

    return {
        "scan": out(nav.lidar, "scan").t,
        "clusters": out(nav.clusterer, "clusters").t,
        "tracks": out(nav.tracker, "tracks").t,
        "plans": out(nav.planner, "planner_stats").plans,
        "follower": out(nav.follower, "status"),
        "gvo": out(nav.gvo, "diagnostics").t,
    }


def test_one_scan_is_clustered_tracked_planned_followed_and_checked_in_its_instant():
    nav = build_navigation_diagram(load_scenario("head_on"), "gvo_rrt", seed=0)
    sim = Simulator(nav.diagram)
    period = load_scenario("head_on").params.lidar.period
    t_scan = 3 * period
    half = 0.5e-3
    before = _at(nav, sim, t_scan - half)
    assert before["scan"] == pytest.approx(t_scan - period)
    seen = {}
    for name, offset in [
        ("lidar", schedule.LIDAR),
        ("clusterer", schedule.CLUSTERER),
        ("tracker", schedule.TRACKER),
        ("planner", schedule.PLANNER),
        ("follower", schedule.FOLLOWER),
        ("gvo", schedule.GVO),
    ]:
        seen[name] = _at(nav, sim, t_scan + offset + half)
    assert seen["lidar"]["scan"] == pytest.approx(t_scan)
    assert seen["lidar"]["clusters"] == pytest.approx(t_scan - period)
    assert seen["clusterer"]["clusters"] == pytest.approx(t_scan)
    assert seen["clusterer"]["tracks"] == pytest.approx(t_scan - period)
    assert seen["tracker"]["tracks"] == pytest.approx(t_scan)
    # the diagnostics carry the decision time
    assert seen["follower"]["gvo"] == pytest.approx(t_scan - period + schedule.GVO)
    assert seen["gvo"]["gvo"] == pytest.approx(t_scan + schedule.GVO)


def test_the_first_plan_is_followed_in_the_same_instant():
    scenario = load_scenario("head_on")
    nav = build_navigation_diagram(scenario, "gvo_rrt", seed=0)
    sim = Simulator(nav.diagram)
    period = scenario.params.lidar.period
    half = 0.5e-3
    for k in range(10):
        t_scan = k * period
        before = _at(nav, sim, t_scan + schedule.TRACKER + half)["plans"]
        after = _at(nav, sim, t_scan + schedule.PLANNER + half)["plans"]
        if after > 0:
            break
    else:
        pytest.fail("no plan in the first 10 scans")
    assert before == 0 and after == 1
    # the follower, 1 ms later, follows the path planned in this instant
    assert _at(nav, sim, t_scan + schedule.FOLLOWER + half)["follower"] != "no_path"


def test_the_architecture_page_lists_every_scheduled_system_with_its_offset():
    text = (ROOT / "docs" / "architecture.md").read_text()
    for name, offset in schedule.OFFSETS.items():
        row = next((line for line in text.splitlines() if f"`{name}`" in line), None)
        assert row is not None, name
        ms = "0" if offset == 0 else f"{offset * 1e3:g} ms"
        assert re.search(rf"\| {re.escape(ms)} \|", row), (name, row)
