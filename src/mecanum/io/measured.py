"""Measured runs in and out: the measured-run CSV and ROS 2 bags (``docs/formats.md``).

A measured run — what a robot's encoders, motors, an IMU and a ground-truth system
(motion capture, a total station, ...) recorded — reaches mecanum as a
:class:`~mecanum.verify.measured.MeasuredRun`, from either

* a **CSV file** (:func:`read_measured_csv`): ``t_s``, wheel angles ``phi{i}_rad``
  and/or rates ``phidot{i}_rad_s``, the pose ``x_m``, ``y_m``, ``psi_rad`` and
  optionally ``U{i}_V``, ``I{i}_A``, ``imu_psidot_rad_s``; common other units
  (``t_ms``, ``phi1_deg``, ``phidot1_rpm``, ``x_mm``, ``psi_deg``, ...) are converted;
* a **ROS 2 bag** (:func:`read_rosbag`), read with the ``rosbags`` library (no ROS
  installation): ``sensor_msgs/JointState`` for the wheels, ``nav_msgs/Odometry``,
  ``geometry_msgs/PoseStamped`` or TF for the ground truth, resampled onto the joint
  states' time stamps.

:func:`load_measured_run` chooses by what the path is. :func:`write_measured_csv` and
:func:`write_rosbag` write runs (atomically: a failed write leaves nothing behind).
"""

from __future__ import annotations

import csv
import itertools
import math
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import RobotSpec
from mecanum.io.results import read_timeseries_csv, write_timeseries_csv
from mecanum.verify.measured import MeasuredRun

__all__ = [
    "BAG_SUFFIXES",
    "CSV_UNITS",
    "is_rosbag",
    "load_measured_run",
    "read_measured_csv",
    "read_rosbag",
    "write_measured_csv",
    "write_rosbag",
]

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
_WHEEL_ANGLE = {"rad": None, "deg": np.deg2rad, "rev": _mul(2 * math.pi)}
_RATE = {"rad_s": None, "deg_s": np.deg2rad}
_WHEEL_RATE = {
    "rad_s": None,
    "deg_s": np.deg2rad,
    "rpm": _mul(math.pi / 30),
    "rev_s": _mul(2 * math.pi),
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


def _parse_header(names: Sequence[str], where: str, n_wheels: int | None):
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
        plan[key, index] = (name, units[unit])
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


def read_measured_csv(path: str | os.PathLike, *, n_wheels: int | None = None) -> MeasuredRun:
    """Read a measured-run CSV (``docs/formats.md``, "Measured runs").

    Parameters
    ----------
    path : path
        The CSV file.
    n_wheels : int, optional
        The robot's number of wheels; the wheel columns must then cover exactly
        wheels 1..n_wheels. Without it, the highest wheel number found.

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
    names = _header(p, source)
    if names is not None:  # check the header first: a wrong unit is the cause of bad rows
        plan, ignored, problems, n = _parse_header(names, source, n_wheels)
        if problems:
            raise DataFormatError("\n".join(problems[:_MAX_PROBLEMS]))
    data = read_timeseries_csv(p)  # every cell a number, names unique (its messages)
    plan, ignored, problems, n = _parse_header(list(data), source, n_wheels)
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


# -- ROS 2 bags -----------------------------------------------------------------------------

#: Storage files rosbags reads on their own (a bag directory holds one with its metadata.yaml).
BAG_SUFFIXES = (".mcap", ".db3")
_JOINT_STATE = "sensor_msgs/msg/JointState"
_POSE_TYPES = (
    "nav_msgs/msg/Odometry",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
)
_TF_TYPE = "tf2_msgs/msg/TFMessage"
_IMU = "sensor_msgs/msg/Imu"
_ARRAYS = ("std_msgs/msg/Float64MultiArray", "std_msgs/msg/Float32MultiArray")
#: Joint names tried for a wheel named ``w`` when no ``joints`` are given, in this order.
_JOINT_PATTERNS = ("{}", "{}_joint", "{}_wheel_joint", "{}_wheel")


def is_rosbag(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a ROS 2 bag: a directory with metadata.yaml, or an .mcap/.db3 file."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").is_file()
    return p.suffix.lower() in BAG_SUFFIXES and p.is_file()


def _rosbags():
    try:
        from rosbags.rosbag2 import Reader, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - the extra is part of the development install
        raise InputError(
            "reading ROS 2 bags needs the rosbags library: pip install mecanum[rosbags]"
        ) from None
    return Reader, Writer, get_typestore(Stores.ROS2_HUMBLE)


def _stamp_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _yaw(q) -> float:
    """Yaw [rad] of a quaternion (x, y, z, w), the heading of a body whose z stays up."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class _Stream:
    """Samples of one topic: integer time stamps [ns] and rows of values."""

    def __init__(self, topic: str, *, has_header: bool = True):
        self.topic = topic
        self.has_header = has_header  # False: the message type has no header; bag times
        self.stamps: list[int] = []
        self.rows: list[Sequence[float]] = []
        self.header_zero = 0
        self.receive: list[int] = []

    def add(self, stamp: int | None, receive: int, row: Sequence[float]) -> None:
        if stamp is None or stamp == 0:
            self.header_zero += 1
        self.stamps.append(stamp or 0)
        self.receive.append(receive)
        self.rows.append(row)

    def arrays(self, stamps: str) -> tuple[np.ndarray, np.ndarray, int]:
        """(stamps [ns] sorted, values, number of repeated stamps dropped)."""
        use_receive = stamps == "bag" or self.header_zero == len(self.stamps)
        ns = np.array(self.receive if use_receive else self.stamps, dtype=np.int64)
        values = np.array(self.rows, dtype=float).reshape(len(self.rows), -1)
        order = np.argsort(ns, kind="stable")
        ns, values = ns[order], values[order]
        keep = np.concatenate([[True], np.diff(ns) > 0])
        return ns[keep], values[keep], int((~keep).sum())


def _topics_text(topics: Mapping[str, str]) -> str:
    return ", ".join(f"{t} ({m})" for t, m in sorted(topics.items())) or "none"


def _pick_topic(
    topics: Mapping[str, str],
    types: Sequence[str],
    given: str | None,
    what: str,
    where: str,
    *,
    required: bool,
) -> str | None:
    if given is not None:
        if given not in topics:
            raise DataFormatError(
                f"{where}: no topic {given!r} ({what}); the bag has: {_topics_text(topics)}"
            )
        if topics[given] not in types:
            raise DataFormatError(
                f"{where}: topic {given!r} is {topics[given]}, expected {' or '.join(types)} "
                f"({what})"
            )
        return given
    found = sorted(t for t, m in topics.items() if m in types)
    if len(found) == 1:
        return found[0]
    if not found:
        if required:
            raise DataFormatError(
                f"{where}: no {what} topic ({' or '.join(types)}); the bag has: "
                f"{_topics_text(topics)}"
            )
        return None
    raise DataFormatError(
        f"{where}: {len(found)} {what} topics ({', '.join(found)}); say which one to use"
    )


def _wheel_joints(
    robot: RobotSpec, joints: Sequence[str] | None, names: set[str], where: str, topic: str
) -> list[str]:
    n = robot.n_wheels
    if joints is not None:
        joints = [str(j) for j in joints]
        if len(joints) != n:
            raise InputError(
                f"joints: {len(joints)} names given, but robot {robot.name!r} has {n} wheels; "
                "give one joint name per wheel, wheel 1 first"
            )
        missing = [j for j in joints if j not in names]
        if missing:
            raise DataFormatError(
                f"{where}: topic {topic!r} has no joint(s) {', '.join(map(repr, missing))}; "
                f"its joints: {', '.join(sorted(names)) or 'none'}"
            )
        return joints
    chosen = []
    for i, w in enumerate(robot.wheels, start=1):
        match = next((p.format(w.name) for p in _JOINT_PATTERNS if p.format(w.name) in names), None)
        if match is None:
            tried = ", ".join(repr(p.format(w.name)) for p in _JOINT_PATTERNS)
            raise DataFormatError(
                f"{where}: topic {topic!r} has no joint for wheel {i} ({w.name}): tried {tried}; "
                f"its joints: {', '.join(sorted(names)) or 'none'}; give the joint names in "
                "wheel order (joints=..., --joints)"
            )
        chosen.append(match)
    return chosen


def read_rosbag(
    path: str | os.PathLike,
    robot: RobotSpec,
    *,
    joints: Sequence[str] | None = None,
    joint_topic: str | None = None,
    pose_topic: str | None = None,
    tf_frames: tuple[str, str] | None = None,
    imu_topic: str | None = None,
    voltage_topic: str | None = None,
    current_topic: str | None = None,
    stamps: str = "header",
    unwrap_joints: bool = False,
) -> MeasuredRun:
    """Read a ROS 2 bag (directory, ``.mcap`` or ``.db3``) into a measured run.

    Parameters
    ----------
    path : path
        The bag: a directory with ``metadata.yaml``, or an ``.mcap`` / ``.db3`` file.
    robot : RobotSpec
        Its wheel names map the joints (``name``, ``name_joint``, ``name_wheel_joint``
        or ``name_wheel``, the first that exists), unless ``joints`` is given.
    joints : sequence of str, optional
        The JointState names of wheels 1..n, in wheel order.
    joint_topic : str, optional
        The ``sensor_msgs/JointState`` topic; default the only one in the bag.
        ``position`` [rad] gives the wheel angles, ``velocity`` [rad/s] the rates (each
        where every message carries it for the wheel joints); ``effort`` (a torque) is
        not used.
    pose_topic : str, optional
        The ground truth: a ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or
        ``geometry_msgs/PoseWithCovarianceStamped`` topic, or ``"/tf"``. Default the only
        such topic; TF when there is none and ``/tf`` has a unique parent → child pair
        (or ``tf_frames``). ``"none"``: no ground truth. A bag without one is read
        without it; a topic asked for and missing is an error.
    tf_frames : (str, str), optional
        (parent, child) frames of the ground-truth transform in ``/tf``.
    imu_topic : str, optional
        A ``sensor_msgs/Imu`` topic; ``angular_velocity.z`` is the yaw rate (the IMU
        mounted z up). Default the only one, if any.
    voltage_topic, current_topic : str, optional
        ``std_msgs/Float64MultiArray`` (or ``Float32MultiArray``) topics carrying one
        value per wheel, wheel 1 first, in V and A, time-stamped by the bag.
    stamps : {"header", "bag"}
        Time stamps: the messages' header stamps (default; a topic whose header stamps
        are all zero uses the bag's) or the bag's receive times.
    unwrap_joints : bool
        Treat joint positions as wrapped into (−π, π] and unwrap them.

    Returns
    -------
    MeasuredRun
        On the joint states' stamps inside the time range every stream covers; time
        ``t`` [s] from the first of them (``meta["t0_ns"]`` is its absolute stamp). The
        other streams are interpolated linearly; the heading is unwrapped before.

    Raises
    ------
    DataFormatError
        Naming the bag and the topic: a topic missing (listing the bag's topics), a
        joint missing (listing the topic's joints), no time overlap, a message with
        the wrong number of values.
    """
    where = os.fspath(path)
    p = Path(path)
    if stamps not in ("header", "bag"):
        raise InputError(f"stamps must be 'header' or 'bag', got {stamps!r}")
    if not p.exists():
        raise DataFormatError(f"{where}: no such bag")
    if not is_rosbag(p):
        raise DataFormatError(
            f"{where}: not a ROS 2 bag (a directory with metadata.yaml, or an "
            f"{' or '.join(BAG_SUFFIXES)} file)"
        )
    Reader, _, store = _rosbags()
    try:
        reader = Reader(p)
        reader.open()
    except Exception as exc:  # rosbags raises its own errors for unreadable bags
        reason = " ".join(str(exc).split())  # one line: rosbags quotes YAML over several
        raise DataFormatError(f"{where}: cannot read the bag: {reason}") from None
    try:
        topics = {t: info.msgtype for t, info in reader.topics.items()}
        chosen = _choose_topics(
            topics,
            where,
            joint_topic,
            pose_topic,
            tf_frames,
            imu_topic,
            voltage_topic,
            current_topic,
        )
        raw = _messages(reader, store, chosen, where)
    finally:
        reader.close()

    bag = _BagStreams(where, stamps, topics)
    phi, phidot = bag.joints(raw[chosen["joints"]], chosen["joints"], robot, joints)
    if phi is not None and unwrap_joints:
        phi = np.unwrap(phi, axis=0)
    if chosen["tf"]:
        bag.transforms(raw["/tf"], tf_frames)
    elif chosen["pose"] is not None:
        bag.poses(raw[chosen["pose"]], chosen["pose"])
    else:
        bag.meta["notes"].append("no ground-truth pose in the bag")
    if chosen["imu"] is not None:
        bag.yaw_rates(raw[chosen["imu"]], chosen["imu"])
    for what in ("voltage", "current"):
        if chosen[what] is not None:
            bag.arrays(raw[chosen[what]], chosen[what], what, robot.n_wheels)
    return bag.run(phi, phidot)


def _choose_topics(
    topics, where, joint_topic, pose_topic, tf_frames, imu_topic, voltage_topic, current_topic
) -> dict[str, Any]:
    """The topic of each stream (None where not read); ``tf``: the ground truth is in /tf."""
    tf = pose_topic in ("/tf", "tf") or (pose_topic is None and tf_frames is not None)
    pose = None
    if not tf and pose_topic != "none":
        pose = _pick_topic(
            topics, _POSE_TYPES, pose_topic, "ground-truth pose", where, required=False
        )
        tf = pose is None and pose_topic is None and topics.get("/tf") == _TF_TYPE
    if tf and topics.get("/tf") != _TF_TYPE:
        raise DataFormatError(
            f"{where}: no /tf topic ({_TF_TYPE}) for the ground truth; the bag has: "
            f"{_topics_text(topics)}"
        )

    def optional(given: str | None, types, what: str) -> str | None:
        return _pick_topic(topics, types, given, what, where, required=False) if given else None

    return {
        "joints": _pick_topic(
            topics, (_JOINT_STATE,), joint_topic, "joint-state", where, required=True
        ),
        "pose": pose,
        "tf": tf,
        "imu": _pick_topic(topics, (_IMU,), imu_topic, "IMU", where, required=False),
        "voltage": optional(voltage_topic, _ARRAYS, "voltage"),
        "current": optional(current_topic, _ARRAYS, "current"),
    }


def _messages(reader, store, chosen: dict[str, Any], where: str) -> dict[str, list]:
    """(receive time [ns], message) of every chosen topic, deserialised."""
    wanted = {t for k, t in chosen.items() if k != "tf" and t}
    if chosen["tf"]:
        wanted.add("/tf")
    connections = [c for c in reader.connections if c.topic in wanted]
    raw: dict[str, list[tuple[int, Any]]] = {t: [] for t in wanted}
    try:
        for con, receive, data in reader.messages(connections=connections):
            raw[con.topic].append((receive, store.deserialize_cdr(data, con.msgtype)))
    except Exception as exc:  # a corrupt bag or a definition rosbags does not know
        raise DataFormatError(f"{where}: cannot decode the bag's messages: {exc}") from None
    return raw


class _BagStreams:
    """The streams read from one bag, then aligned on the joint states' stamps."""

    def __init__(self, where: str, stamps: str, topics: dict[str, str]):
        self.where, self.stamps = where, stamps
        self.streams: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.meta: dict[str, Any] = {"format": "rosbag2", "topics": topics, "notes": []}

    def _finish(self, stream: _Stream, what: str) -> None:
        if len(stream.stamps) < 2:
            raise DataFormatError(
                f"{self.where}: topic {stream.topic!r} ({what}) has {len(stream.stamps)} "
                "message(s); needs at least 2"
            )
        ns, values, dropped = stream.arrays(self.stamps)
        all_zero = stream.header_zero == len(stream.stamps)
        if self.stamps == "header" and all_zero and stream.has_header:
            self.meta["notes"].append(
                f"{stream.topic}: header stamps are zero; used the bag's times"
            )
        if dropped:
            self.meta["notes"].append(
                f"{stream.topic}: {dropped} message(s) with a repeated stamp dropped"
            )
        self.streams[what] = (ns, values)

    def joints(self, msgs, topic: str, robot: RobotSpec, joints):
        """(phi, phidot) on the joint stamps, each None where the messages lack it."""
        if not msgs:
            raise DataFormatError(f"{self.where}: topic {topic!r} (joint states) has no messages")
        names = set().union(*(m.name for _, m in msgs))
        wheel_joints = _wheel_joints(robot, joints, names, self.where, topic)
        n = robot.n_wheels
        pos, vel = _Stream(topic), _Stream(topic)
        has_pos = has_vel = True
        for receive, m in msgs:  # names map to values; their order may change per message
            index = {name: k for k, name in enumerate(m.name)}
            if not all(j in index for j in wheel_joints):
                continue  # a message of other joints on the same topic
            ks = [index[j] for j in wheel_joints]
            has_pos &= len(m.position) == len(m.name)
            has_vel &= len(m.velocity) == len(m.name)
            stamp = _stamp_ns(m.header.stamp)
            pos.add(stamp, receive, [float(m.position[k]) for k in ks] if has_pos else [0.0] * n)
            vel.add(stamp, receive, [float(m.velocity[k]) for k in ks] if has_vel else [0.0] * n)
        if not (has_pos or has_vel):
            raise DataFormatError(
                f"{self.where}: topic {topic!r}: the joint states carry neither position nor "
                f"velocity for every message of joints {', '.join(wheel_joints)}"
            )
        self._finish(pos, "joints")
        phi = self.streams["joints"][1] if has_pos else None
        phidot = None
        if has_vel:
            self._finish(vel, "joint rates")
            phidot = self.streams.pop("joint rates")[1]
        fields = [f for f, ok in (("position", has_pos), ("velocity", has_vel)) if ok]
        self.meta.update(joint_topic=topic, joints=wheel_joints, joint_fields=fields)
        return phi, phidot

    def transforms(self, msgs, tf_frames) -> None:
        """The ground truth from /tf: the transform (parent, child), given or the only one."""
        pairs: dict[tuple[str, str], _Stream] = {}
        for receive, m in msgs:
            for tr in m.transforms:
                key = (tr.header.frame_id.lstrip("/"), tr.child_frame_id.lstrip("/"))
                s = pairs.setdefault(key, _Stream("/tf"))
                q, v = tr.transform.rotation, tr.transform.translation
                s.add(_stamp_ns(tr.header.stamp), receive, (v.x, v.y, _yaw(q)))
        have = ", ".join(f"{a} -> {b}" for a, b in sorted(pairs)) or "none"
        if tf_frames is not None:
            key = (str(tf_frames[0]).lstrip("/"), str(tf_frames[1]).lstrip("/"))
            if key not in pairs:
                raise DataFormatError(
                    f"{self.where}: topic '/tf' has no transform {key[0]} -> {key[1]}; "
                    f"it has: {have}"
                )
        elif len(pairs) == 1:
            key = next(iter(pairs))
        else:
            raise DataFormatError(
                f"{self.where}: topic '/tf' has {len(pairs)} transforms ({have}); say which is "
                "the ground truth (tf_frames=(parent, child), --tf-frames PARENT CHILD), or "
                "read none (pose_topic='none', --pose-topic none)"
            )
        self._finish(pairs[key], "pose")
        self.meta.update(pose_topic="/tf", tf_frames=list(key))

    def poses(self, msgs, topic: str) -> None:
        """The ground truth from Odometry, PoseStamped or PoseWithCovarianceStamped."""
        s = _Stream(topic)
        for receive, m in msgs:
            pose = m.pose.pose if hasattr(m.pose, "pose") else m.pose
            xy_yaw = (pose.position.x, pose.position.y, _yaw(pose.orientation))
            s.add(_stamp_ns(m.header.stamp), receive, xy_yaw)
        self._finish(s, "pose")
        self.meta.update(pose_topic=topic)

    def yaw_rates(self, msgs, topic: str) -> None:
        s = _Stream(topic)
        for receive, m in msgs:
            s.add(_stamp_ns(m.header.stamp), receive, (m.angular_velocity.z,))
        self._finish(s, "yaw rate")
        self.meta.update(imu_topic=topic)

    def arrays(self, msgs, topic: str, what: str, n: int) -> None:
        """Voltages or currents, one value per wheel; these messages have no header."""
        s = _Stream(topic, has_header=False)
        for receive, m in msgs:
            if len(m.data) != n:
                raise DataFormatError(
                    f"{self.where}: topic {topic!r} ({what}): a message has {len(m.data)} "
                    f"values, expected {n} (one per wheel, wheel 1 first)"
                )
            s.add(None, receive, [float(x) for x in m.data])
        self._finish(s, what)
        self.meta[f"{what}_topic"] = topic

    def run(self, phi, phidot) -> MeasuredRun:
        """The run on the joint stamps inside the range every stream covers."""
        t_ns = self.streams["joints"][0]
        lo = max(int(ns[0]) for ns, _ in self.streams.values())
        hi = min(int(ns[-1]) for ns, _ in self.streams.values())
        inside = (t_ns >= lo) & (t_ns <= hi)
        if inside.sum() < 2:
            first = min(int(ns[0]) for ns, _ in self.streams.values())
            ranges = ", ".join(
                f"{what} {(ns[0] - first) / 1e9:.6g}..{(ns[-1] - first) / 1e9:.6g} s"
                for what, (ns, _) in self.streams.items()
            )
            raise DataFormatError(
                f"{self.where}: the topics do not overlap in time (fewer than 2 joint states "
                f"inside the common range); from the first stamp: {ranges}"
            )
        t0 = int(t_ns[inside][0])
        t = (t_ns[inside] - t0) / 1e9  # an int64 difference, then one correctly rounded division

        def resample(what: str) -> np.ndarray:
            ns, values = self.streams[what]
            x = (ns - t0) / 1e9
            return np.column_stack([np.interp(t, x, v) for v in values.T])

        fields: dict[str, Any] = {
            "phi": None if phi is None else phi[inside],
            "phidot": None if phidot is None else phidot[inside],
        }
        if "pose" in self.streams:
            values = self.streams["pose"][1]
            values[:, 2] = np.unwrap(values[:, 2])  # before interpolating across a wrap
            fields["pose"] = resample("pose")
        if "yaw rate" in self.streams:
            fields["yaw_rate"] = resample("yaw rate")[:, 0]
        for what in ("voltage", "current"):
            if what in self.streams:
                fields[what] = resample(what)
        self.meta.update(t0_ns=t0, dropped_outside_overlap=int((~inside).sum()))
        return MeasuredRun(t=t, source=self.where, meta=self.meta, **fields)


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def write_rosbag(
    path: str | os.PathLike,
    run: MeasuredRun,
    *,
    joints: Sequence[str],
    joint_topic: str = "/joint_states",
    pose_topic: str = "/ground_truth",
    pose_type: str = "odometry",
    frames: tuple[str, str] = ("world", "base_link"),
    imu_topic: str = "/imu",
    voltage_topic: str = "/wheel_voltages",
    current_topic: str = "/wheel_currents",
    storage: str = "sqlite3",
    start_ns: int = 1_700_000_000_000_000_000,
) -> Path:
    """Write ``run`` as a ROS 2 bag directory that :func:`read_rosbag` reads back.

    Every sample becomes one message per stream, stamped ``start_ns + round(t·1e9)``
    (header and bag time alike): ``sensor_msgs/JointState`` on ``joint_topic`` (names
    ``joints``, wheel order; position and/or velocity), the pose on ``pose_topic`` as
    ``nav_msgs/Odometry`` (``pose_type="odometry"``), ``geometry_msgs/PoseStamped``
    (``"pose"``) or a TF transform on ``/tf`` (``"tf"``), both between ``frames``
    (parent, child); the yaw rate as ``sensor_msgs/Imu``; voltages and currents as
    ``std_msgs/Float64MultiArray``.

    Parameters
    ----------
    path : path
        The bag directory to create; it must not exist, its parent must.
    storage : {"sqlite3", "mcap"}
        The storage plugin.

    Returns
    -------
    Path
        The bag directory. It appears complete or not at all (written beside it under a
        temporary name, then renamed).
    """
    _, Writer, store = _rosbags()
    from rosbags.rosbag2 import StoragePlugin

    p = Path(path)
    joints = [str(j) for j in joints]
    if len(joints) != run.n_wheels:
        raise InputError(f"joints: {len(joints)} names for a run of {run.n_wheels} wheels")
    if pose_type not in ("odometry", "pose", "tf"):
        raise InputError(f"pose_type must be 'odometry', 'pose' or 'tf', got {pose_type!r}")
    plugins = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}
    if storage not in plugins:
        raise InputError(f"storage must be 'sqlite3' or 'mcap', got {storage!r}")
    if p.exists():
        raise InputError(f"{p}: exists already; a bag is never overwritten")
    if not p.parent.is_dir():
        raise InputError(f"{p}: directory {p.parent} does not exist")
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    JointState = T[_JOINT_STATE]
    P = T["geometry_msgs/msg/Point"]
    Q = T["geometry_msgs/msg/Quaternion"]
    V3 = T["geometry_msgs/msg/Vector3"]
    Pose = T["geometry_msgs/msg/Pose"]
    empty = np.zeros(0)
    cov36, cov9 = np.zeros(36), np.zeros(9)
    ns = [start_ns + round(float(t) * 1e9) for t in run.t]
    if any(b <= a for a, b in itertools.pairwise(ns)):
        raise InputError("run times closer than 1 ns cannot be written to a bag")

    tmp = Path(tempfile.mkdtemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp"))
    try:
        with Writer(tmp / p.name, version=9, storage_plugin=plugins[storage]) as w:

            def conn(topic: str, msgtype: str):
                return w.add_connection(topic, msgtype, typestore=store)

            cj = conn(joint_topic, _JOINT_STATE)
            cp = None
            if run.pose is not None:
                cp = conn(
                    "/tf" if pose_type == "tf" else pose_topic,
                    {
                        "odometry": "nav_msgs/msg/Odometry",
                        "pose": "geometry_msgs/msg/PoseStamped",
                        "tf": _TF_TYPE,
                    }[pose_type],
                )
            ci = conn(imu_topic, _IMU) if run.yaw_rate is not None else None
            cv = conn(voltage_topic, _ARRAYS[0]) if run.voltage is not None else None
            cc = conn(current_topic, _ARRAYS[0]) if run.current is not None else None
            layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)

            def write(c, stamp: int, msg) -> None:
                w.write(c, stamp, store.serialize_cdr(msg, msg.__msgtype__))

            for k, stamp in enumerate(ns):
                header = Header(
                    stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id=frames[0]
                )
                write(
                    cj,
                    stamp,
                    JointState(
                        header=header,
                        name=joints,
                        position=empty if run.phi is None else run.phi[k].copy(),
                        velocity=empty if run.phidot is None else run.phidot[k].copy(),
                        effort=empty,
                    ),
                )
                if cp is not None:
                    x, y, psi = (float(v) for v in run.pose[k])
                    qx, qy, qz, qw = _quaternion(psi)
                    q = Q(x=qx, y=qy, z=qz, w=qw)
                    if pose_type == "tf":
                        tr = T["geometry_msgs/msg/TransformStamped"](
                            header=header,
                            child_frame_id=frames[1],
                            transform=T["geometry_msgs/msg/Transform"](
                                translation=V3(x=x, y=y, z=0.0), rotation=q
                            ),
                        )
                        msg = T[_TF_TYPE](transforms=[tr])
                    else:
                        pose = Pose(position=P(x=x, y=y, z=0.0), orientation=q)
                        if pose_type == "pose":
                            msg = T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
                        else:
                            twist = T["geometry_msgs/msg/Twist"](
                                linear=V3(x=0.0, y=0.0, z=0.0), angular=V3(x=0.0, y=0.0, z=0.0)
                            )
                            msg = T["nav_msgs/msg/Odometry"](
                                header=header,
                                child_frame_id=frames[1],
                                pose=T["geometry_msgs/msg/PoseWithCovariance"](
                                    pose=pose, covariance=cov36
                                ),
                                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                                    twist=twist, covariance=cov36
                                ),
                            )
                    write(cp, stamp, msg)
                if ci is not None:
                    zero = V3(x=0.0, y=0.0, z=0.0)
                    write(
                        ci,
                        stamp,
                        T[_IMU](
                            header=header,
                            orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0),
                            orientation_covariance=cov9,
                            angular_velocity=V3(x=0.0, y=0.0, z=float(run.yaw_rate[k])),
                            angular_velocity_covariance=cov9,
                            linear_acceleration=zero,
                            linear_acceleration_covariance=cov9,
                        ),
                    )
                for c, values in ((cv, run.voltage), (cc, run.current)):
                    if c is not None:
                        write(c, stamp, T[_ARRAYS[0]](layout=layout, data=values[k].copy()))
        # rosbags writes a directory; mecanum.io.atomic renames files only, so the
        # directory is renamed here (atomic on POSIX within one file system).
        os.rename(tmp / p.name, p)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return p


# -- either ---------------------------------------------------------------------------------

_BAG_OPTIONS = frozenset(
    (
        "joints",
        "joint_topic",
        "pose_topic",
        "tf_frames",
        "imu_topic",
        "voltage_topic",
        "current_topic",
        "stamps",
        "unwrap_joints",
    )
)


def load_measured_run(path: str | os.PathLike, robot: RobotSpec, **options: Any) -> MeasuredRun:
    """A measured run from a CSV file or a ROS 2 bag, chosen by what ``path`` is.

    A directory with ``metadata.yaml`` or an ``.mcap`` / ``.db3`` file is a bag, read by
    :func:`read_rosbag` with ``options``; anything else is a measured-run CSV, read by
    :func:`read_measured_csv` with ``n_wheels = robot.n_wheels`` (the bag options do
    not apply to it).

    Raises
    ------
    InputError
        For a missing path, a directory that is not a bag, options a CSV does not
        take, and every problem :func:`read_measured_csv` and :func:`read_rosbag` report.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> load_measured_run("/no/such/log.csv", preset("thesis"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mecanum.errors.DataFormatError: /no/such/log.csv: no such file
    """
    unknown = sorted(set(options) - _BAG_OPTIONS)
    if unknown:
        raise InputError(
            f"load_measured_run: unknown option(s) {', '.join(unknown)}; known: "
            f"{', '.join(sorted(_BAG_OPTIONS))}"
        )
    p = Path(path)
    where = os.fspath(path)
    if not p.exists():
        raise DataFormatError(f"{where}: no such file")
    if is_rosbag(p):
        return read_rosbag(p, robot, **options)
    if p.is_dir():
        raise DataFormatError(
            f"{where}: is a directory without metadata.yaml: neither a ROS 2 bag nor a CSV file"
        )
    given = sorted(k for k, v in options.items() if v is not None and v is not False)
    if given:
        raise InputError(f"{where}: {', '.join(given)} apply to ROS 2 bags only, not to a CSV file")
    return read_measured_csv(p, n_wheels=robot.n_wheels)
