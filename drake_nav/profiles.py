"""Parameter profiles and command-line overrides (``--profile``, ``--set``).

A profile is a set of parameter values applied over a scenario's own parameters:

- ``default``: the project's defaults (every addition beyond the paper at its default);
- ``before_elimination``: the defaults as they were before the backward elimination
  switched the additions it found no benefit in off (docs/gvo.md); the results measured
  before it ran with these;
- ``paper``: the paper's method as written: Algorithm 1 (``PlannerParams.PAPER_SWITCHES``,
  no standing berth), Algorithm 3 (every GVO addition off, no margins beyond the bodies, the
  static range shrunk along a planned path) and the plain Kalman filter (no maneuver step, no
  re-acquisition, no evidence of motion from seen-free floor) over clusters whose covariance
  is the circle fit's alone (no pose uncertainty). Sensors, the platform, the follower and the
  rest of the perception's clustering are the same in both.

An override is ``SECTION.FIELD=VALUE`` (``gvo.p_th=0.2``, ``gvo.acceleration_window=null``,
``planner.grid_route=true``), applied after the profile, checked like a scenario file's
parameters: a bad one raises :class:`~drake_nav.validation.ConfigError` reading
``--set gvo.p_th=abc: must be a number``. The scenario's ``crowd_model`` section may be set the
same way (``crowd_model.kind=orca``, ``crowd_model.robot_visible=false``): any scenario's
people then move by that model (a person's own ``model`` still wins), e.g. to rerun a suite of
scripted people with reactive ones.
"""

import dataclasses as dc
import math
import types
import typing
from collections.abc import Sequence
from typing import Any

from drake_nav.params import Params, PlannerParams
from drake_nav.scenario import CrowdModelSpec, Scenario
from drake_nav.validation import ConfigError, check_values

__all__ = [
    "BEFORE_ELIMINATION",
    "PAPER",
    "PROFILES",
    "OverrideError",
    "apply_overrides",
    "apply_profile",
    "configure_params",
    "configure_scenario",
    "parse_override",
]

#: The paper profile's values, by section and field.
PAPER: dict[str, dict[str, Any]] = {
    "planner": {
        **PlannerParams.PAPER_SWITCHES,
        "standing_berth": 0.0,
        "standing_floor": None,
        "blocked_lookahead": None,
        "standing_goal": False,
        "overtake_lookahead": None,
        "start_turn_rate": None,
        "blocked_own_clearance": False,
    },
    "gvo": {
        "acceleration_window": None,
        "static_map": False,
        "escape_speed": None,
        "person_escape": False,
        "turn_away": False,
        "trailing_reach": False,
        "brake_aware_fallback": False,
        "contact_fallback": False,
        "hit_escape": False,
        "longest_speed_cap": False,
        "yield_speed": False,
        "stop_after": None,
        "w_v": 1.0,
        "w_w": 1.0,
        "stale_stop": False,
        "headway": 0.0,
        "standing_headway": 0.0,
        "person_margin": 0.0,
        "static_margin": 0.0,
        "full_propagation": False,
        "path_static_range": True,
        "static_range_reach": False,
    },
    "clusterer": {"pose_uncertainty": False, "bounded_clearing": False, "free_min_view": None},
    "tracker": {
        "maneuver": False,
        "reacquire": False,
        "coast_unseen": False,
        "free_space_evidence": False,
        "evidence_window": None,
        "vacated_evidence": False,
        "coast_occluded": False,
    },
}

#: The defaults before the backward elimination (docs/gvo.md): the values it switched off or
#: changed, and those changed since, restored. Every result measured before it was run with
#: these.
BEFORE_ELIMINATION: dict[str, dict[str, Any]] = {
    "tracker": {
        "accel_noise_std": 0.6,
        "maneuver": True,
        "evidence_window": None,
        "vacated_evidence": False,
    },
    "clusterer": {"free_min_view": None},
    "planner": {"blocked_own_clearance": False},
    "gvo": {
        "path_static_range": False,
        "brake_aware_fallback": True,
        "contact_fallback": True,
        "static_map": True,
        "turn_away": True,
        "trailing_reach": True,
    },
}

#: Profile name -> its values (``default`` changes nothing).
PROFILES: dict[str, dict[str, dict[str, Any]]] = {
    "default": {},
    "paper": PAPER,
    "before_elimination": BEFORE_ELIMINATION,
}


class OverrideError(ConfigError):
    """A bad ``--set``: its message is ``--set TEXT: what is wrong``."""

    def __init__(self, text: str, reason: str):
        super().__init__(None, "--set", text, reason)
        self.args = (f"--set {text}: {reason}",)

    def __str__(self) -> str:
        return self.args[0]


#: Sections of the scenario (not of its parameters) that an override may set.
SCENARIO_SECTIONS: dict[str, type] = {"crowd_model": CrowdModelSpec}


def _sections() -> dict[str, type]:
    hints = typing.get_type_hints(Params)
    return {**{f.name: hints[f.name] for f in dc.fields(Params)}, **SCENARIO_SECTIONS}


def _parse_value(text: str, value: str, tp: Any) -> Any:
    """VALUE as the field's type (``null`` for an optional field), or OverrideError."""
    optional = False
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        optional, tp = len(args) < len(typing.get_args(tp)), args[0]
    word = value.strip()
    if optional and word.lower() in ("null", "none", "~"):
        return None
    if tp is bool:
        if word.lower() in ("true", "false"):
            return word.lower() == "true"
        raise OverrideError(text, "must be true or false")
    if tp is int:
        try:
            return int(word)
        except ValueError:
            raise OverrideError(
                text, "must be an integer" + (" or null" if optional else "")
            ) from None
    if tp is float:
        try:
            number = float(word)
        except ValueError:
            raise OverrideError(
                text, "must be a number" + (" or null" if optional else "")
            ) from None
        if not math.isfinite(number):
            raise OverrideError(text, "must be finite (no NaN or inf)")
        return number
    if tp is str:
        return word
    raise OverrideError(text, f"cannot be set from the command line ({tp!r})")


def parse_override(text: str) -> tuple[str, str, Any]:
    """``SECTION.FIELD=VALUE`` -> (section, field, typed value); OverrideError names what is
    wrong (no ``=``, an unknown section or field, a value of the wrong type)."""
    if not isinstance(text, str) or "=" not in text:
        raise OverrideError(str(text), "expected SECTION.FIELD=VALUE, e.g. gvo.p_th=0.2")
    key, value = text.split("=", 1)
    key = key.strip()
    if "," in value:
        raise OverrideError(
            text, "a list of values is a sweep: only drake-nav bench runs one (one value here)"
        )
    sections = _sections()
    if "." not in key:
        raise OverrideError(
            text, f"expected SECTION.FIELD (sections: {', '.join(sections)}) before '='"
        )
    section, field = key.split(".", 1)
    if section not in sections:
        raise OverrideError(text, f"unknown section {section!r} (known: {', '.join(sections)})")
    cls = sections[section]
    fields = {f.name for f in dc.fields(cls)}
    if field not in fields:
        raise OverrideError(
            text, f"unknown field {field!r} of {section} (known: {', '.join(sorted(fields))})"
        )
    tp = typing.get_type_hints(cls)[field]
    return section, field, _parse_value(text, value, tp)


def _replace(params: Params, section: str, values: dict, what: str) -> Params:
    current = getattr(params, section)
    try:
        new = dc.replace(current, **values)
    except ConfigError as e:
        raise OverrideError(what, f"{e.field} = {e.value!r}: {e.reason}") from None
    return dc.replace(params, **{section: new})


def apply_profile(params: Params, profile: str) -> Params:
    """``params`` with the named profile's values (``default``: unchanged)."""
    if profile not in PROFILES:
        raise ConfigError(None, "--profile", profile, f"must be one of {', '.join(PROFILES)}")
    for section, values in PROFILES[profile].items():
        params = dc.replace(params, **{section: dc.replace(getattr(params, section), **values)})
    return params


def apply_overrides(params: Params, overrides: Sequence[str]) -> Params:
    """``params`` with each ``SECTION.FIELD=VALUE`` applied in order (checked as a scenario
    file's parameters are: types, bounds, cross-field relations).

    Raises:
        OverrideError: a bad override, or one of a scenario section (``crowd_model``), which
            only :func:`configure_scenario` applies.
    """
    for text in overrides:
        section, field, value = parse_override(text)
        if section in SCENARIO_SECTIONS:
            raise OverrideError(
                text, f"{section} is the scenario's, not a parameter: apply it to a scenario"
            )
        params = _replace(params, section, {field: value}, text)
        try:
            check_values(params)
        except ConfigError as e:
            raise OverrideError(text, f"{e.field} = {e.value!r}: {e.reason}") from None
    return params


def configure_params(
    params: Params, profile: str = "default", overrides: Sequence[str] = ()
) -> Params:
    """The profile, then the overrides, over ``params`` (a scenario's)."""
    return apply_overrides(apply_profile(params, profile), overrides)


def configure_scenario(
    scenario: Scenario, profile: str = "default", overrides: Sequence[str] = ()
) -> Scenario:
    """A copy of ``scenario`` with the profile and the overrides applied: those of a scenario
    section (``crowd_model.kind=orca``) to the scenario, in order, the rest to its parameters
    (:func:`configure_params`).

    Raises:
        ConfigError: an unknown profile; OverrideError: a bad override.
    """
    own, rest = [], []
    for text in overrides:
        (own if parse_override(text)[0] in SCENARIO_SECTIONS else rest).append(text)
    params = configure_params(scenario.params, profile, rest)
    changed = {}
    for text in own:
        section, field, value = parse_override(text)
        current = changed.get(section, getattr(scenario, section))
        new = dc.replace(current, **{field: value})
        try:
            check_values(new, section)
        except ConfigError as e:
            raise OverrideError(text, f"{e.field} = {e.value!r}: {e.reason}") from None
        changed[section] = new
    return dc.replace(scenario, params=params, **changed)
