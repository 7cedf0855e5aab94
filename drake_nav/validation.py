"""Schema and value checks shared by scenario files and parameter dataclasses.

Every error raised here reads ``FILE: field.path = value: what is wrong`` (``FILE: `` is left
out when the values did not come from a file). Drake's ``yaml_load_typed`` names neither the file
nor the field, so scenario files are first walked against the dataclass schema here
(:func:`check_raw`), then built by Drake, then their values checked (:func:`check_values`).

Field constraints live in ``dataclasses.field(metadata=...)`` through :func:`num` and
:func:`seq`, so one declaration states the default, the unit (in a comment) and the bounds.
A dataclass may add cross-field relations with a ``_relations()`` method yielding
``(field_name, value, reason)``.
"""

import dataclasses as dc
import math
import types
import typing
from collections.abc import Iterator
from typing import Any

__all__ = [
    "ConfigError",
    "check_raw",
    "check_values",
    "format_value",
    "num",
    "seq",
]


def format_value(value: Any, limit: int = 80) -> str:
    """A short, readable rendering of ``value`` for an error message."""
    if isinstance(value, float):
        text = repr(value)
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(format_value(v, limit) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k}: {format_value(v, limit)}" for k, v in value.items()) + "}"
    elif dc.is_dataclass(value) and not isinstance(value, type):
        text = f"{type(value).__name__}(...)"
    else:
        text = repr(value)
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return text


def _printable(text: str) -> str:
    """Text with control and other non-printable characters escaped (``\\x1e``): a message
    stays on one line whatever junk a file holds."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class ConfigError(ValueError):
    """A bad value in a scenario file or a parameter dataclass.

    Attributes:
        file: the file the value came from, or None.
        field: the dotted field path, e.g. ``pedestrians[0].speed``.
        value: the offending value (raw, as read).
        reason: what is wrong with it.
    """

    def __init__(self, file: str | None, field: str, value: Any, reason: str):
        self.file = file
        self.field = _printable(field) or "(root)"
        self.value = value
        self.reason = reason
        prefix = f"{file}: " if file else ""
        super().__init__(
            f"{prefix}{self.field} = {_printable(format_value(value))}: {_printable(reason)}"
        )


def num(
    default: float | int | None,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    required: bool = False,
) -> Any:
    """A numeric dataclass field with bounds checked by :func:`check_values`.

    ``required`` makes the key mandatory in a file (the default serves Python callers).
    """
    return dc.field(
        default=default,
        metadata={"gt": gt, "ge": ge, "lt": lt, "le": le, "required": required},
    )


def seq(
    factory: Any,
    *,
    length: int | None = None,
    min_length: int | None = None,
    item_length: int | None = None,
    required: bool = False,
    gt: float | None = None,
    ge: float | None = None,
) -> Any:
    """A list dataclass field with length (and element bound) checks."""
    return dc.field(
        default_factory=factory,
        metadata={
            "length": length,
            "min_length": min_length,
            "item_length": item_length,
            "required": required,
            "gt": gt,
            "ge": ge,
        },
    )


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    if key == "" or not isinstance(key, str):
        key = repr(key)
    return f"{path}.{key}" if path else key


def _strip_optional(tp: Any) -> tuple[Any, bool]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def _type_name(tp: Any) -> str:
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if typing.get_origin(tp) is list:
        return "a list"
    if dc.is_dataclass(tp):
        return "a mapping"
    return str(tp)


def check_raw(raw: Any, schema: Any, path: str = "") -> None:
    """Walk raw YAML data against a dataclass schema; raise ConfigError (without file).

    Checks mapping-ness, unknown and missing required keys, scalar types (a bool is not a
    number), finiteness of numbers, and list lengths declared with :func:`seq`.
    """
    tp, optional = _strip_optional(schema)
    if raw is None:
        if optional:
            return
        raise ConfigError(None, path, raw, f"is empty; expected {_type_name(tp)}")
    if dc.is_dataclass(tp):
        if not isinstance(raw, dict):
            raise ConfigError(None, path, raw, "expected a mapping of keys to values")
        hints = typing.get_type_hints(tp)
        fields = {f.name: f for f in dc.fields(tp) if not f.metadata.get("internal")}
        for key in raw:
            if not isinstance(key, str) or key not in fields:
                known = ", ".join(fields)
                raise ConfigError(
                    None, _join(path, str(key)), raw[key], f"unknown key (known keys: {known})"
                )
        for name, f in fields.items():
            if f.metadata.get("required") and name not in raw:
                raise ConfigError(None, _join(path, name), None, "missing required key")
        for key, value in raw.items():
            f = fields[key]
            sub = _join(path, key)
            check_raw(value, hints[key], sub)
            _check_lengths(value, f.metadata, sub)
        return
    origin = typing.get_origin(tp)
    if origin is list:
        if not isinstance(raw, list):
            raise ConfigError(None, path, raw, "expected a list")
        (item_tp,) = typing.get_args(tp)
        for i, item in enumerate(raw):
            check_raw(item, item_tp, _join(path, i))
        return
    if tp is float:
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise ConfigError(None, path, raw, "expected a number")
        if not math.isfinite(raw):
            raise ConfigError(None, path, raw, "must be finite (no NaN or inf)")
        return
    if tp is int:
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise ConfigError(None, path, raw, "expected an integer")
        return
    if tp is bool:
        if not isinstance(raw, bool):
            raise ConfigError(None, path, raw, "expected true or false")
        return
    if tp is str:
        if not isinstance(raw, str):
            raise ConfigError(None, path, raw, "expected a string")
        return
    raise TypeError(f"check_raw: unsupported schema type {tp!r} at {path!r}")


def _check_lengths(value: Any, meta: typing.Mapping[str, Any], path: str) -> None:
    if not isinstance(value, list):
        return
    n = meta.get("length")
    if n is not None and len(value) != n:
        raise ConfigError(None, path, value, f"expected {n} values, got {len(value)}")
    n = meta.get("min_length")
    if n is not None and len(value) < n:
        raise ConfigError(None, path, value, f"expected at least {n} entries, got {len(value)}")
    n = meta.get("item_length")
    if n is not None:
        for i, item in enumerate(value):
            if isinstance(item, list) and len(item) != n:
                raise ConfigError(
                    None, _join(path, i), item, f"expected {n} values, got {len(item)}"
                )


def _check_bounds(value: Any, meta: typing.Mapping[str, Any], path: str) -> None:
    items = value if isinstance(value, list) else [value]
    for item in items:
        if isinstance(item, list):
            _check_bounds(item, meta, path)
            continue
        if isinstance(item, bool) or not isinstance(item, (int, float)):
            continue
        if not math.isfinite(item):
            raise ConfigError(None, path, value, "must be finite (no NaN or inf)")
        for key, ok, word in (
            ("gt", lambda x, b: x > b, ">"),
            ("ge", lambda x, b: x >= b, ">="),
            ("lt", lambda x, b: x < b, "<"),
            ("le", lambda x, b: x <= b, "<="),
        ):
            bound = meta.get(key)
            if bound is not None and not ok(item, bound):
                raise ConfigError(None, path, value, f"must be {word} {bound:g}")


def check_values(obj: Any, path: str = "") -> None:
    """Check a dataclass instance's values against the bounds of its fields, recursively.

    Raises ConfigError (without file) naming the first bad field. Calls each dataclass's
    ``_relations()`` for cross-field checks.
    """
    if isinstance(obj, list):
        for i, item in enumerate(obj):
            check_values(item, _join(path, i))
        return
    if not dc.is_dataclass(obj) or isinstance(obj, type):
        return
    for f in dc.fields(obj):
        value = getattr(obj, f.name)
        sub = _join(path, f.name)
        _check_lengths(value, f.metadata, sub)
        _check_bounds(value, f.metadata, sub)
        check_values(value, sub)
    relations: Iterator[tuple[str, Any, str]] | None = getattr(obj, "_relations", lambda: None)()
    for name, value, reason in relations or ():
        raise ConfigError(None, _join(path, name), value, reason)
