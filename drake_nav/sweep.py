"""Parameter sweeps for ``drake-nav bench``: ``--set SECTION.FIELD=V1,V2,...``.

A ``--set`` with one value is a fixed override (every episode gets it); one with several
comma-separated values is a swept field. The bench runs the grid of all combinations of the
swept fields' values, each over every scenario, method and seed. Values are checked as
``--set`` values are (:func:`drake_nav.profiles.parse_override`) and written in one canonical
form (``0.10`` and ``.1`` are the same value ``0.1``; ``None`` and ``~`` are ``null``), so a
combination names one set of parameters whatever way it was typed.
"""

import dataclasses as dc
import itertools
import re
from collections.abc import Sequence

from drake_nav.profiles import OverrideError, parse_override

__all__ = ["Sweep", "canonical_value", "combination_label", "combination_slug", "parse_sets"]


def canonical_value(value) -> str:
    """A typed override value as text: ``null``, ``true``/``false``, ints and floats by repr."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


@dc.dataclass(frozen=True)
class Sweep:
    """The fixed overrides and the swept fields of a bench's ``--set`` arguments."""

    fixed: tuple[str, ...] = ()  # SECTION.FIELD=VALUE for every episode, as given
    fields: tuple[str, ...] = ()  # the swept SECTION.FIELD names, in --set order
    values: tuple[tuple[str, ...], ...] = ()  # each swept field's canonical values, in order

    def combinations(self) -> list[tuple[tuple[str, str], ...]]:
        """Every combination as ((field, value), ...) pairs; ``[()]`` without a sweep."""
        return [
            tuple(zip(self.fields, combo, strict=True))
            for combo in itertools.product(*self.values)
        ]

    def overrides(self, combination: Sequence[tuple[str, str]]) -> tuple[str, ...]:
        """The override strings of one combination: the fixed ones, then the swept ones."""
        return (*self.fixed, *(f"{f}={v}" for f, v in combination))


def parse_sets(texts: Sequence[str]) -> Sweep:
    """Split ``--set`` arguments into fixed overrides and swept fields.

    Raises:
        OverrideError: a malformed one, a bad value (named with its position in the list), an
            empty value in a list, or one field set twice.
    """
    fixed: list[str] = []
    fields: list[str] = []
    values: list[tuple[str, ...]] = []
    seen: set[str] = set()
    for text in texts:
        if not isinstance(text, str) or "=" not in text:
            parse_override(text)  # raises with the usual message
        key, value = text.split("=", 1)
        key = key.strip()
        if key in seen:
            raise OverrideError(text, f"{key} is set twice (give its values in one --set)")
        seen.add(key)
        items = value.split(",")
        if len(items) == 1:
            parse_override(text)
            fixed.append(text)
            continue
        typed = []
        for i, item in enumerate(items):
            if not item.strip():
                raise OverrideError(text, f"value {i + 1} of the list is empty")
            _s, _f, v = parse_override(f"{key}={item}")
            typed.append(canonical_value(v))
        fields.append(key)
        values.append(tuple(dict.fromkeys(typed)))
    return Sweep(tuple(fixed), tuple(fields), tuple(values))


def combination_label(combination: Sequence[tuple[str, str]]) -> str:
    """``gvo.p_th=0.1 gvo.t_c_th=2.0`` (empty without a sweep)."""
    return " ".join(f"{f}={v}" for f, v in combination)


def combination_slug(combination: Sequence[tuple[str, str]]) -> str:
    """A file-name-safe name of a combination: ``gvo.p_th=0.1_gvo.t_c_th=2.0``."""
    return "_".join(re.sub(r"[^A-Za-z0-9._=+-]", "-", f"{f}={v}") for f, v in combination)
