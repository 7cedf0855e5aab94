"""Profiles and ``--set`` overrides: the paper profile is Algorithms 1 and 3 as written."""

import dataclasses as dc
import math

import pytest

from drake_nav.params import GVOParams, Params, PlannerParams, TrackerParams
from drake_nav.profiles import (
    PAPER,
    OverrideError,
    apply_overrides,
    apply_profile,
    configure_params,
    configure_scenario,
    parse_override,
)
from drake_nav.validation import ConfigError

#: Every addition beyond the paper and its value in the paper's method (written out here,
#: not read from the profile under test).
ADDITIONS_OFF = {
    "gvo": {
        "acceleration_window": None,
        "static_map": False,
        "escape_speed": None,
        "turn_away": False,
        "trailing_reach": False,
        "brake_aware_fallback": False,
        "contact_fallback": False,
        "hit_escape": False,
        "longest_speed_cap": False,
        "yield_speed": False,
        "stop_after": None,
        "stale_stop": False,
        "headway": 0.0,
        "standing_headway": 0.0,
        "person_margin": 0.0,
    },
    "planner": {
        "informed_rounds": 1,
        "geodesic_informed": False,
        "geodesic_levels": False,
        "shrink_informed": False,
        "steer_turn": False,
        "reachable_nearest": False,
        "grid_route": False,
        "standing_berth": 0.0,
        "standing_floor": None,
        "blocked_lookahead": None,
        "start_turn_rate": None,
        "blocked_own_clearance": False,
    },
    "tracker": {
        "maneuver": False,
        "reacquire": False,
        "coast_unseen": False,
        "free_space_evidence": False,
        "evidence_window": None,
        "vacated_evidence": False,
    },
    "clusterer": {"pose_uncertainty": False, "bounded_clearing": False, "free_min_view": None},
}


def test_the_paper_profile_switches_every_addition_off():
    paper = apply_profile(Params(), "paper")
    for section, values in ADDITIONS_OFF.items():
        for field, value in values.items():
            assert getattr(getattr(paper, section), field) == value, f"{section}.{field}"
    # The paper's static check is D_s < radius_robot, and its static range shrinks along a
    # reference path; its Sigma(t) = Sigma_p + t^2 Sigma_v.
    assert paper.gvo.static_margin == 0.0 and paper.gvo.path_static_range
    assert not paper.gvo.full_propagation
    # Its choice among the accepted actions is the plain 2-norm of u - u* (the default weighs
    # the turn rate less).
    assert paper.gvo.w_v == paper.gvo.w_w == 1.0 and Params().gvo.w_w < 1.0
    # Table I / Fig. 3 values are shared with the default profile.
    default = Params()
    assert (paper.platform, paper.lidar) == (default.platform, default.lidar)
    assert (paper.planner.density, paper.planner.max_edge) == (8.0, 0.6)


#: What the backward elimination switched off or changed (docs/gvo.md), with the value it
#: had before; written out here, not read from the profile under test.
ELIMINATED = {
    # evidence_window, vacated_evidence and free_min_view not by the elimination: on after it
    # (docs/perception.md)
    "tracker": {
        "accel_noise_std": (0.9, 0.6),
        "maneuver": (False, True),
        "evidence_window": (1.0, None),
        "vacated_evidence": (True, False),
    },
    "clusterer": {"free_min_view": (0.2, None)},
    # not by the elimination: switched on after it (docs/planner.md)
    "planner": {"blocked_own_clearance": (True, False)},
    "gvo": {
        "path_static_range": (True, False),
        "brake_aware_fallback": (False, True),
        "contact_fallback": (False, True),
        "static_map": (False, True),
        "turn_away": (False, True),
        "trailing_reach": (False, True),
    },
}


def test_default_profile_changes_nothing_and_the_defaults_are_the_eliminations():
    assert apply_profile(Params(), "default") == Params()
    gvo, tracker = GVOParams(), TrackerParams()
    for section, values in ELIMINATED.items():
        for field, (now, _) in values.items():
            assert getattr(getattr(Params(), section), field) == now, f"{section}.{field}"
    # Kept: the escape (by the elimination), the person margin and escape, the pose
    # uncertainty, the free-space evidence, the bounded clearing (measured where their
    # failures live), the stale-perception stop (the safe behaviour without scans), the
    # tracker's re-acquisition (without it and the maneuver step a person's track is lost).
    assert gvo.escape_speed == 0.1 and gvo.person_margin > 0 and gvo.person_escape
    assert gvo.stale_stop and tracker.reacquire and tracker.free_space_evidence
    assert PlannerParams().as_paper() == dc.replace(
        PlannerParams(),
        **{
            k: v
            for k, v in ADDITIONS_OFF["planner"].items()
            if k
            not in (
                "standing_berth",
                "standing_floor",
                "blocked_lookahead",
                "start_turn_rate",
                "blocked_own_clearance",
            )
        },
    )


def test_the_before_elimination_profile_restores_the_earlier_defaults():
    before = apply_profile(Params(), "before_elimination")
    for section, values in ELIMINATED.items():
        for field, (_, was) in values.items():
            assert getattr(getattr(before, section), field) == was, f"{section}.{field}"
    changed = {(s, f) for s, values in ELIMINATED.items() for f in values}
    for section in ("tracker", "gvo", "planner", "clusterer", "follower"):
        for f in dc.fields(getattr(Params(), section)):
            if (section, f.name) not in changed:
                assert getattr(getattr(before, section), f.name) == getattr(
                    getattr(Params(), section), f.name
                ), f"{section}.{f.name}"


def test_paper_profile_sections_name_real_fields():
    for section, values in PAPER.items():
        names = {f.name for f in dc.fields(getattr(Params(), section))}
        assert set(values) <= names, set(values) - names


@pytest.mark.parametrize(
    "text,expected",
    [
        ("gvo.p_th=0.2", ("gvo", "p_th", 0.2)),
        ("gvo.n_actions=200", ("gvo", "n_actions", 200)),
        ("gvo.acceleration_window=null", ("gvo", "acceleration_window", None)),
        ("gvo.acceleration_window=0.5", ("gvo", "acceleration_window", 0.5)),
        ("planner.grid_route=true", ("planner", "grid_route", True)),
        ("gvo.turn_away=False", ("gvo", "turn_away", False)),
        (" tracker.max_speed = 3 ", ("tracker", "max_speed", 3.0)),
    ],
)
def test_overrides_parse_to_the_fields_type(text, expected):
    assert parse_override(text) == expected


@pytest.mark.parametrize(
    "text,message",
    [
        ("gvo.p_th=abc", "--set gvo.p_th=abc: must be a number"),
        ("gvo.p_th", "--set gvo.p_th: expected SECTION.FIELD=VALUE"),
        ("p_th=0.1", "--set p_th=0.1: expected SECTION.FIELD"),
        ("gvx.p_th=0.1", "unknown section 'gvx'"),
        ("gvo.pth=0.1", "unknown field 'pth' of gvo"),
        ("gvo.turn_away=1", "--set gvo.turn_away=1: must be true or false"),
        ("gvo.n_actions=2.5", "must be an integer"),
        ("gvo.p_th=null", "must be a number"),
        ("gvo.dt=inf", "must be finite"),
        ("gvo.acceleration_window=soon", "must be a number or null"),
    ],
)
def test_bad_overrides_name_the_override_and_what_is_wrong(text, message):
    with pytest.raises(OverrideError, match=message.replace("(", r"\(")):
        apply_overrides(Params(), [text])


def test_overrides_are_checked_against_bounds_and_relations():
    with pytest.raises(
        ConfigError, match=r"--set gvo.p_th=1.5: GVOParams.p_th = 1.5: must be < 1"
    ):
        apply_overrides(Params(), ["gvo.p_th=1.5"])
    with pytest.raises(ConfigError, match=r"first_density = 20\.0: must be <= density = 8"):
        apply_overrides(Params(), ["planner.first_density=20"])
    # Relations across sections (follower.v_cruise <= platform.v_max) too.
    with pytest.raises(ConfigError, match=r"--set platform\.v_max=0\.5: follower\.v_cruise"):
        apply_overrides(Params(), ["platform.v_max=0.5"])


def test_overrides_apply_after_the_profile_and_in_order():
    p = configure_params(
        Params(), "paper", ["gvo.contact_fallback=true", "gvo.p_th=0.3", "gvo.p_th=0.05"]
    )
    assert p.gvo.contact_fallback and not p.gvo.turn_away  # the rest of the paper profile
    assert math.isclose(p.gvo.p_th, 0.05)


def test_an_unknown_profile_is_refused():
    with pytest.raises(ConfigError, match="--profile = 'papers': must be one of default, paper"):
        apply_profile(Params(), "papers")


def _scripted_scenario():
    from drake_nav import scenario_from_string

    return scenario_from_string(
        "world: {bounds: [0, 0, 6, 6]}\nrobot: {start: [1, 1, 0], goal: [5, 5]}\n"
        "pedestrians: [{waypoints: [[1, 5], [5, 5]], speed: 1.0}]\n"
    )


def test_crowd_model_overrides_set_the_scenarios_people_and_the_rest_its_parameters():
    s = _scripted_scenario()
    dut = configure_scenario(
        s, "paper", ["crowd_model.kind=social_force", "gvo.p_th=0.3", "crowd_model.rate_hz=40"]
    )
    assert (dut.crowd_model.kind, dut.crowd_model.rate_hz) == ("social_force", 40.0)
    assert dut.crowd_model.robot_visible  # untouched fields keep the scenario's values
    assert math.isclose(dut.params.gvo.p_th, 0.3) and not dut.params.gvo.person_escape
    assert s.crowd_model.kind == "scripted" and s.params.gvo.person_escape  # as loaded
    assert parse_override("crowd_model.robot_visible=false") == (
        "crowd_model",
        "robot_visible",
        False,
    )


@pytest.mark.parametrize(
    "text,message",
    [
        ("crowd_model.kind=rvo", "crowd_model.kind = 'rvo': unknown crowd model"),
        ("crowd_model.rate_hz=500", "crowd_model.rate_hz = 500.0: must be <= 100"),
        ("crowd_model.robot_visible=yes", "must be true or false"),
        ("crowd_model.speed=1", "unknown field 'speed' of crowd_model"),
    ],
)
def test_bad_crowd_model_overrides_name_the_override(text, message):
    with pytest.raises(OverrideError, match=f"--set {text}: .*" + message.replace("(", r"\(")):
        configure_scenario(_scripted_scenario(), "default", [text])


def test_a_crowd_model_override_is_not_a_parameter():
    with pytest.raises(OverrideError, match="crowd_model is the scenario's, not a parameter"):
        configure_params(Params(), "default", ["crowd_model.kind=orca"])
