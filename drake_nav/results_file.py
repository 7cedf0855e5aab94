"""The bench's results file, ``DIR/results.csv``: its columns (one definition the summary and
the figures derive from), reading it back with every corrupt line reported and set aside, and
the single writer that appends a row with one ``write`` on an ``O_APPEND`` descriptor and
fsyncs it, so a killed bench leaves at most one torn last line.
"""

import csv
import io
import math
import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path

from drake_nav.metrics import EPISODE_METRICS, RESULT_OUTCOMES
from drake_nav.validation import ConfigError

__all__ = ["FAULTS", "OUTCOMES", "RESULT_COLUMNS", "read_results", "results_header"]


#: Episode outcomes in results.csv; ``error`` is an episode whose simulation raised.
OUTCOMES = RESULT_OUTCOMES

_METRICS = EPISODE_METRICS

#: Values of the at_fault column (empty: no collision with a person).
FAULTS = ("robot", "person")

#: Columns of results.csv (floats; empty = not applicable, e.g. time_to_goal of a collision).
RESULT_COLUMNS = (
    "scenario",
    "method",
    "profile",
    "seed",
    "outcome",
    *_METRICS,
    "control_p50_ms",
    "control_p99_ms",
    "planner_max_ms",
    "sim_time_s",
    "wall_time_s",
    "at_fault",
    "error",
)

#: The numeric columns of results.csv (empty: not applicable).
_NUMBER_COLUMNS = tuple(c for c in RESULT_COLUMNS[5:] if c not in ("at_fault", "error"))


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


# ---------------------------------------------------------------------------------------------
# results.csv


def _header(swept: Sequence[str] = ()) -> str:
    """results.csv's header: RESULT_COLUMNS, then one column per swept SECTION.FIELD."""
    return ",".join((*RESULT_COLUMNS, *swept))


def _csv_line(row: dict, swept: Sequence[str] = ()) -> str:
    values = dict(row.get("sweep", ()))
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(
        [_fmt(row.get(c)) for c in RESULT_COLUMNS] + [values.get(f, "") for f in swept]
    )
    return buf.getvalue()


_SWEPT_COLUMN = re.compile(r"^[a-z_]+\.[a-z_0-9]+$")


def results_header(path: "str | Path") -> tuple[str, ...] | None:
    """The swept SECTION.FIELD columns of a results.csv (after RESULT_COLUMNS), or None when
    the file is missing or empty."""
    path = Path(path)
    if not path.exists():
        return None
    with open(path, encoding="utf-8", errors="replace") as f:
        head = f.readline().rstrip("\n")
    names = head.split(",")
    if not head or names[: len(RESULT_COLUMNS)] != list(RESULT_COLUMNS):
        return None
    return tuple(names[len(RESULT_COLUMNS) :])


def _parse_row(fields: list, swept: Sequence[str] = ()) -> dict:
    """One results.csv record as a typed row; ValueError says what is wrong."""
    n = len(RESULT_COLUMNS) + len(swept)
    if len(fields) != n:
        raise ValueError(f"{len(fields)} fields, expected {n}")
    raw = dict(zip(RESULT_COLUMNS, fields[: len(RESULT_COLUMNS)], strict=True))
    if not raw["scenario"] or not raw["method"]:
        raise ValueError("empty scenario or method")
    row: dict = {"scenario": raw["scenario"], "method": raw["method"], "profile": raw["profile"]}
    try:
        row["seed"] = int(raw["seed"])
    except ValueError:
        raise ValueError(f"seed = {raw['seed']!r} is not an integer") from None
    if raw["outcome"] not in OUTCOMES:
        raise ValueError(f"outcome = {raw['outcome']!r} is not one of {', '.join(OUTCOMES)}")
    row["outcome"] = raw["outcome"]
    for c in _NUMBER_COLUMNS:
        if raw[c] == "":
            row[c] = None
            continue
        try:
            row[c] = float(raw[c])
        except ValueError:
            raise ValueError(f"{c} = {raw[c]!r} is not a number") from None
    if row["outcome"] != "error" and row["sim_time_s"] is None:
        raise ValueError("sim_time_s is empty")
    if raw["at_fault"] not in ("", *FAULTS):
        raise ValueError(f"at_fault = {raw['at_fault']!r} is not one of {', '.join(FAULTS)}")
    row["at_fault"] = raw["at_fault"] or None
    row["error"] = raw["error"]
    values = fields[len(RESULT_COLUMNS) :]
    if any(not v for v in values):
        raise ValueError("a swept parameter's column is empty")
    row["sweep"] = tuple(zip(swept, values, strict=True))
    return row


def read_results(path: "str | Path", *, warn: Callable[[str], None] | None = None):
    """Read results.csv: (rows keyed by (scenario, method, seed, sweep), corrupt (line
    number, text, reason) list). ``sweep`` is the row's ((SECTION.FIELD, value), ...) of a
    parameter sweep, ``()`` without one. A duplicate key keeps the first row and counts the
    rest as corrupt."""
    path = Path(path)
    rows: dict = {}
    bad: list = []
    if not path.exists():
        return rows, bad
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("utf-8", errors="replace")
    lines = text.split("\n")
    torn = lines[-1] != ""  # the last write did not finish its line
    if not torn:
        lines = lines[:-1]
    swept = results_header(path) or ()
    if any(not _SWEPT_COLUMN.match(name) for name in swept):
        raise ConfigError(
            str(path), "(header)", lines[0][:80], "columns after error must be SECTION.FIELD"
        )
    if lines and lines[0] != _header(swept) and lines[0].startswith("scenario,method,"):
        raise ConfigError(
            str(path),
            "(header)",
            lines[0][:80],
            "written by an earlier drake-nav (other columns): use --force to start over or "
            "another --out",
        )
    if not lines or lines[0] != _header(swept):
        head = lines[0] if lines else ""
        raise ConfigError(
            str(path),
            "(header)",
            head[:80],
            f"not a drake-nav results file (expected {','.join(RESULT_COLUMNS[:4])},...)",
        )
    for number, line in enumerate(lines[1:], start=2):
        try:
            if torn and number == len(lines):
                raise ValueError("incomplete last line (the bench was interrupted mid-write)")
            fields = next(csv.reader([line]))
            row = _parse_row(fields, swept)
            key = (row["scenario"], row["method"], row["seed"], row["sweep"])
            if key in rows:
                raise ValueError(f"duplicate of an earlier row for {key}")
            rows[key] = row
        except (ValueError, csv.Error, StopIteration) as e:
            bad.append((number, line, str(e) or type(e).__name__))
            if warn is not None:
                warn(f"{path}:{number}: corrupt row ({e}): {line[:60]!r}")
    return rows, bad


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _rewrite_results(path: Path, rows: dict, bad: list, swept: Sequence[str] = ()) -> None:
    """Set corrupt lines aside in results.rejected.csv and rewrite results.csv without them."""
    rejected = path.with_name("results.rejected.csv")
    with open(rejected, "a", encoding="utf-8") as f:
        for number, line, reason in bad:
            f.write(f"# line {number}: {reason}\n{line}\n")
    body = "".join(_csv_line(r, swept) for r in rows.values())
    _write_atomic(path, _header(swept) + "\n" + body)


class _Appender:
    """Appends rows to results.csv: one ``os.write`` per row on O_APPEND, then fsync."""

    def __init__(self, path: Path, swept: Sequence[str] = ()):
        self._swept = tuple(swept)
        if not path.exists():
            _write_atomic(path, _header(self._swept) + "\n")
        self._fd = os.open(path, os.O_WRONLY | os.O_APPEND)

    def append(self, row: dict) -> None:
        os.write(self._fd, _csv_line(row, self._swept).encode("utf-8"))
        os.fsync(self._fd)

    def close(self) -> None:
        os.close(self._fd)
