"""The measured-run CSV: its columns and units, read into and written from a MeasuredRun.

The format of ``docs/formats.md`` ("Measured runs"): ``t_s``, wheel angles
``phi{i}_rad`` and/or rates ``phidot{i}_rad_s``, the pose ``x_m``, ``y_m``,
``psi_rad`` and optionally ``U{i}_V``, ``I{i}_A``, ``imu_psidot_rad_s``; common
other units (``t_ms``, ``phi1_deg``, ``phidot1_rpm``, ``x_mm``, ``psi_deg``, ...)
are converted (:data:`CSV_UNITS`).
"""

from __future__ import annotations

import csv
import math
import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from mecanum.errors import DataFormatError, InputError
from mecanum.io.results import read_timeseries_csv, write_timeseries_csv
from mecanum.verify.measured import MeasuredRun

__all__ = ["CSV_UNITS", "read_measured_csv", "write_measured_csv"]


#: At most this many problems are listed for a malformed measured-run CSV.
_MAX_PROBLEMS = 10

# -- CSV columns and their units ------------------------------------------------------------

_Convert = Callable[[np.ndarray], np.ndarray] | None  # None: the contract unit, taken as is


def _div(k: float) -> _Convert:
    # Division by an exact power of ten is correctly rounded (1 mm = 0.001 m exactly as
    # far as float64 can say); multiplying by 1e-3 would add a second rounding.
    return lambda a: a / k


def _mul(k: float) -> _Convert:
    return lambda a: a * k


_TIME = {"s": None, "ms": _div(1e3), "us": _div(1e6), "ns": _div(1e9)}
_LENGTH = {"m": None, "mm": _div(1e3), "cm": _div(1e2)}
_ANGLE = {"rad": None, "deg": np.deg2rad}
#: Encoder counts: converted with the reader's ``counts_per_rev`` (this marker stands in).
_COUNTS = "counts"
_WHEEL_ANGLE = {"rad": None, "deg": np.deg2rad, "rev": _mul(2 * math.pi), "counts": _COUNTS}
_RATE = {"rad_s": None, "deg_s": np.deg2rad}
_WHEEL_RATE = {
    "rad_s": None,
    "deg_s": np.deg2rad,
    "rpm": _mul(math.pi / 30),
    "rev_s": _mul(2 * math.pi),
    "rad_min": _div(60.0),
}
_VOLTAGE = {"V": None, "mV": _div(1e3)}
_CURRENT = {"A": None, "mA": _div(1e3)}

#: Per quantity of the measured-run CSV: (what it is, {unit suffix: conversion to SI}).
#: The first unit is the contract's (SI) one. ``{i}`` is the 1-based wheel number.
CSV_UNITS: dict[str, tuple[str, dict[str, _Convert]]] = {
    "t": ("time", _TIME),
    "x": ("position x", _LENGTH),
    "y": ("position y", _LENGTH),
    "psi": ("heading", _ANGLE),
    "phi{i}": ("wheel angle", _WHEEL_ANGLE),
    "phidot{i}": ("wheel rate", _WHEEL_RATE),
    "U{i}": ("motor voltage", _VOLTAGE),
    "I{i}": ("motor current", _CURRENT),
    "imu_psidot": ("IMU yaw rate", _RATE),
}
# Longer names first, so that ``phidot1`` is not read as ``phi`` + ``dot1``.
_PATTERN = (
    r"^(?:(?P<scalar>t|x|y|psi|imu_psidot)|(?P<wheel>phidot|phi|U|I)(?P<index>\d+))"
    r"(?:_(?P<unit>.*))?$"
)
_NAME = re.compile(_PATTERN)
_NAME_ANY_CASE = re.compile(_PATTERN, re.IGNORECASE)
#: Suffixes that are units: a schema quantity with one of these that it does not accept
#: is an error (``x_km``, ``phi1_V``); with any other suffix (``x_ref``, ``psi_est``) the
#: column is another quantity and is ignored.
_UNIT_WORDS = frozenset(
    {u for _, units in CSV_UNITS.values() for u in units}
    | {
        "km",
        "um",
        "in",
        "inch",
        "ft",
        "min",
        "h",
        "hz",
        "Hz",
        "rps",
        "rad_ms",
        "deg_ms",
        "m_s",
        "mm_s",
        "cm_s",
        "km_h",
        "kV",
        "uA",
        "kA",
        "N",
        "Nm",
        "N_m",
        "W",
        "J",
        "kg",
        "g",
        "ticks",
        "counts",
        "count",
        "cpr",
        "percent",
        "pct",
        "1",
    }
)
_LOWER_UNITS = frozenset(u.lower() for u in _UNIT_WORDS)
#: Wheel quantities: CSV prefix → MeasuredRun field.
_WHEEL_FIELDS = {"phi": "phi", "phidot": "phidot", "U": "voltage", "I": "current"}


def _accepted(key: str, index: int | None = None) -> str:
    stem = key if index is None else key.replace("{i}", str(index))
    return ", ".join(f"{stem}_{u}" for u in CSV_UNITS[key][1])


def _parse_header(
    names: Sequence[str], where: str, n_wheels: int | None, counts_per_rev: float | None = None
):
    """Map the header to quantities; return (plan, ignored, problems).

    ``plan`` maps (quantity key, wheel index or None) to (column, conversion).
    """
    plan: dict[tuple[str, int | None], tuple[str, _Convert]] = {}
    seen: set[tuple[str, int | None]] = set()  # quantities given, with a good unit or not
    ignored: list[str] = []
    problems: list[str] = []
    for position, name in enumerate(names, 1):
        if not name.strip():
            problems.append(
                f"{where}: column {position} of the header has no name; every column needs one "
                "(t_s, x_m, phi1_rad, ...)"
            )
            continue
        m = _NAME.match(name)
        if m is None:
            near = _NAME_ANY_CASE.match(name)
            if near and (near["unit"] is None or near["unit"].lower() in _LOWER_UNITS):
                problems.append(
                    f"{where}: column {name!r} looks like a measured-run column in the wrong "
                    "case; names and units are case-sensitive (t_s, x_m, psi_rad, "
                    "phi1_rad, phidot1_rad_s, U1_V, I1_A, ...)"
                )
            else:
                ignored.append(name)
            continue
        if m["unit"] is not None and m["unit"] not in _UNIT_WORDS:
            ignored.append(name)  # another quantity, e.g. x_ref or psi_est
            continue
        if m["scalar"]:
            key, index = m["scalar"], None
        else:
            key, index = m["wheel"] + "{i}", int(m["index"])
            if index < 1:
                problems.append(
                    f"{where}: column {name!r}: wheels are numbered from 1 (wheel 1 front-left)"
                )
                continue
        seen.add((key, index))
        what, units = CSV_UNITS[key]
        unit = m["unit"]
        if unit is None or unit not in units:
            got = "has no unit" if unit is None else f"has unit {unit!r}, not a unit of {what}"
            problems.append(
                f"{where}: column {name!r} ({what}) {got}; accepted: {_accepted(key, index)}"
            )
            continue
        if name in plan.get((key, index), ("",))[:1]:
            problems.append(
                f"{where}: column {name!r} appears more than once; names must be unique"
            )
            continue
        if (key, index) in plan:
            first = plan[key, index][0]
            problems.append(
                f"{where}: columns {first!r} and {name!r} both give the {what}"
                + ("" if index is None else f" of wheel {index}")
                + "; keep one"
            )
            continue
        convert = units[unit]
        if convert is _COUNTS:
            if counts_per_rev is None:
                problems.append(
                    f"{where}: column {name!r} holds encoder counts: give the counts per wheel "
                    "revolution (counts_per_rev=N, --counts-per-rev N)"
                )
                continue
            convert = _mul(2 * math.pi / counts_per_rev)
        plan[key, index] = (name, convert)
    if ("t", None) not in seen:
        problems.append(f"{where}: missing column t_s (time [s]; also accepted: t_ms, t_us, t_ns)")
    pose = [k for k in ("x", "y", "psi") if (k, None) in seen]
    if pose and len(pose) < 3:
        missing = [
            f"{k}_{'rad' if k == 'psi' else 'm'}" for k in ("x", "y", "psi") if k not in pose
        ]
        problems.append(
            f"{where}: the ground-truth pose is incomplete: missing {', '.join(missing)} "
            "(give x_m, y_m and psi_rad, or none of them)"
        )
    indices = {key: sorted(i for k, i in seen if k == key) for key in CSV_UNITS if "{i}" in key}
    n = (
        n_wheels
        if n_wheels is not None
        else max((max(v) for v in indices.values() if v), default=0)
    )
    if not indices["phi{i}"] and not indices["phidot{i}"]:
        sought = f"1..{n_wheels}" if n_wheels else "1..n"
        problems.append(
            f"{where}: no wheel columns: expected phi{{i}}_rad (angles) and/or "
            f"phidot{{i}}_rad_s (rates) for wheels {sought}"
        )
    for key, have in indices.items():
        if not have:
            continue
        unit = next(iter(CSV_UNITS[key][1]))
        stem = key.replace("{i}", "")
        extra = [i for i in have if i > n]
        if extra:
            problems.append(
                f"{where}: columns for wheel(s) {', '.join(map(str, extra))} ({stem}"
                f"{extra[0]}_...), but the robot has {n} wheels"
            )
        missing = [f"{stem}{i}_{unit}" for i in range(1, n + 1) if i not in have]
        if missing:
            problems.append(
                f"{where}: missing column(s) {', '.join(missing)}: {CSV_UNITS[key][0]} "
                f"columns must cover wheels 1..{n}"
            )
    return plan, ignored, problems, n


def _header(path: Path, source: str) -> list[str] | None:
    """The header's column names, or None if the file cannot be read (the full reader says why)."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            row = next(csv.reader(fh, skipinitialspace=True), None)
    except (OSError, UnicodeDecodeError, csv.Error):
        return None
    return None if row is None else [cell.strip() for cell in row]


def read_measured_csv(
    path: str | os.PathLike,
    *,
    n_wheels: int | None = None,
    counts_per_rev: float | None = None,
) -> MeasuredRun:
    """Read a measured-run CSV (``docs/formats.md``, "Measured runs").

    Parameters
    ----------
    path : path
        The CSV file.
    n_wheels : int, optional
        The robot's number of wheels; the wheel columns must then cover exactly
        wheels 1..n_wheels. Without it, the highest wheel number found.
    counts_per_rev : float, optional
        Encoder counts per wheel revolution: columns ``phi{i}_counts`` need it
        (``--counts-per-rev``).

    Returns
    -------
    MeasuredRun
        SI values on the file's time grid (time as in the file, not shifted). The
        heading is unwrapped (jumps of more than π between rows are taken as
        wrap-arounds and removed), so ψ is continuous. ``meta`` holds ``format``,
        ``columns`` (CSV column → quantity), ``ignored_columns`` (columns that are not
        part of the schema, e.g. ``xdot_m_s`` of a simulation's CSV) and
        ``psi_unwrapped``.

    Raises
    ------
    DataFormatError
        Naming the file and the column or row (1-based file line): a missing file or
        column, a column whose unit is unknown or wrong (listing the accepted
        ones), two columns for one quantity, a cell that is empty, not a number or
        not finite, time that does not increase. Up to ten problems at once.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "log.csv"
    >>> _ = p.write_text("t_ms,phidot1_rpm,phidot2_rad_s,phidot3_rad_s\\n0,60,1,1\\n500,60,1,1\\n")
    >>> run = read_measured_csv(p)
    >>> float(run.t[1]), round(float(run.phidot[0, 0]), 9)     # 500 ms; 60 rpm = 2π rad/s
    (0.5, 6.283185307)
    >>> _ = p.write_text("t_s,x_km,y_m,psi_rad,phi1_rad\\n0,0,0,0,0\\n")
    >>> read_measured_csv(p)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mecanum.errors.DataFormatError: ...log.csv: column 'x_km' (position x) has unit 'km', ...
    """
    p = Path(path)
    source = os.fspath(path)
    if n_wheels is not None and (not isinstance(n_wheels, int) or n_wheels < 1):
        raise InputError(f"n_wheels must be a positive integer, got {n_wheels!r}")
    if counts_per_rev is not None and not (
        isinstance(counts_per_rev, int | float) and math.isfinite(counts_per_rev)
        and counts_per_rev > 0
    ):  # fmt: skip
        raise InputError(
            f"counts per revolution must be a number > 0 (--counts-per-rev), got {counts_per_rev!r}"
        )
    names = _header(p, source)
    if names is not None:  # check the header first: a wrong unit is the cause of bad rows
        plan, ignored, problems, n = _parse_header(names, source, n_wheels, counts_per_rev)
        if problems:
            raise DataFormatError("\n".join(problems[:_MAX_PROBLEMS]))
    data = read_timeseries_csv(p)  # every cell a number, names unique (its messages)
    plan, ignored, problems, n = _parse_header(list(data), source, n_wheels, counts_per_rev)
    if problems:
        raise DataFormatError("\n".join(problems[:_MAX_PROBLEMS]))
    rows = len(next(iter(data.values())))
    if rows < 2:
        raise DataFormatError(f"{source}: needs at least 2 data rows, got {rows}")
    for column, _ in plan.values():
        bad = np.flatnonzero(~np.isfinite(data[column]))
        if bad.size:
            k = int(bad[0])
            problems.append(
                f"{source}: line {k + 2} (row {k + 1}), column {column!r}: "
                f"{float(data[column][k])!r}; every row needs a finite value"
                + (f" ({bad.size} rows in all)" if bad.size > 1 else "")
            )
    if problems:
        raise DataFormatError("\n".join(problems[:_MAX_PROBLEMS]))

    def si(key: str, index: int | None = None) -> np.ndarray:
        column, convert = plan[key, index]
        values = data[column]
        return values if convert is None else convert(values)

    t = si("t")
    t_column = plan["t", None][0]
    steps = np.diff(t)
    if not np.all(steps > 0):
        k = int(np.argmax(~(steps > 0))) + 1
        raise DataFormatError(
            f"{source}: line {k + 2} (row {k + 1}), column {t_column!r}: time "
            f"{float(data[t_column][k])!r} does not increase (row {k}: "
            f"{float(data[t_column][k - 1])!r}); "
            "rows must be in strictly increasing time"
        )
    fields: dict[str, np.ndarray | None] = {}
    for prefix, name in _WHEEL_FIELDS.items():
        key = prefix + "{i}"
        if (key, 1) in plan:
            fields[name] = np.column_stack([si(key, i) for i in range(1, n + 1)])
    unwrapped = False
    if ("x", None) in plan:
        psi = si("psi")
        if np.any(np.abs(np.diff(psi)) > math.pi):
            psi, unwrapped = np.unwrap(psi), True
        fields["pose"] = np.column_stack([si("x"), si("y"), psi])
    if ("imu_psidot", None) in plan:
        fields["yaw_rate"] = si("imu_psidot")
    meta = {
        "format": "csv",
        "columns": {
            column: key.replace("{i}", str(i or "")) for (key, i), (column, _) in plan.items()
        },
        "ignored_columns": ignored,
        "psi_unwrapped": unwrapped,
    }
    if counts_per_rev is not None and any(c.endswith("_counts") for c, _ in plan.values()):
        meta["counts_per_rev"] = float(counts_per_rev)
    return MeasuredRun(t=t, source=source, meta=meta, **fields)


def write_measured_csv(path: str | os.PathLike, run: MeasuredRun) -> Path:
    """Write ``run`` as a measured-run CSV in SI units, with its JSON sidecar, atomically.

    The columns are :meth:`MeasuredRun.columns`; reading the file back with
    :func:`read_measured_csv` gives the same arrays bit for bit (numbers are written as
    the shortest text that reads back as the same float64).

    Returns
    -------
    Path
        The CSV's path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "run.csv"
    >>> run = MeasuredRun(t=[0.0, 0.1], phidot=[[1 / 3, 1.0, 1.0]] * 2)
    >>> _ = write_measured_csv(p, run)
    >>> bool((read_measured_csv(p).phidot == run.phidot).all())
    True
    """
    p = Path(path)
    write_timeseries_csv(
        p, run.columns(), {"kind": "measured run", "source": run.source, "n_wheels": run.n_wheels}
    )
    return p
