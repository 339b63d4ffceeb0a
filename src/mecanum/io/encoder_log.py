"""What dead reckoning reads beside a measured run: a gyro's angle and absolute fixes.

The wheels (and an IMU's yaw rate) come from the measured-run readers
(:func:`mecanum.io.measured.load_measured_run`); this module adds

* the gyro: a CSV column ``gyro_psi_rad`` (or ``gyro_psi_deg``) with the gyro's yaw
  angle, else the run's yaw rate (``imu_psidot_rad_s``, a bag's ``sensor_msgs/Imu``)
  integrated by the trapezoidal rule (:func:`gyro_angles`);
* fixes: a CSV of absolute poses (:func:`read_fixes`, ``docs/formats.md``, "Fixes").
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from mecanum.errors import DataFormatError
from mecanum.io.results import read_timeseries_csv
from mecanum.verify.measured import MeasuredRun

__all__ = ["FIX_COLUMNS", "gyro_angles", "read_fixes"]

#: The columns of a fixes CSV: required, then optional (all or none of the σ).
FIX_COLUMNS = ("t_s", "x_m", "y_m", "psi_rad")
_ARRIVAL = "t_received_s"
_STD = ("std_x_m", "std_y_m", "std_psi_rad")
_GYRO = {"gyro_psi_rad": 1.0, "gyro_psi_deg": math.pi / 180.0}


def gyro_angles(path: str | os.PathLike, run: MeasuredRun) -> tuple[np.ndarray | None, str]:
    """The gyro's yaw angle [rad] on the run's samples, and where it came from.

    A measured-run CSV may carry the angle itself (``gyro_psi_rad`` or ``gyro_psi_deg``);
    otherwise the run's yaw rate is integrated (from 0 at the first sample). (None, "")
    when the log has neither.
    """
    p = Path(path)
    if p.is_file() and p.suffix.lower() not in (".mcap", ".db3"):
        names = [c for c in run.meta.get("ignored_columns", ()) if c in _GYRO]
        if len(names) > 1:
            raise DataFormatError(
                f"{path}: columns {' and '.join(names)} both give the gyro angle; keep one"
            )
        if names:
            data = read_timeseries_csv(p)
            angle = data[names[0]] * _GYRO[names[0]]
            if angle.shape != run.t.shape or not np.all(np.isfinite(angle)):
                k = int(np.argmax(~np.isfinite(angle)))
                raise DataFormatError(
                    f"{path}: line {k + 2} (row {k + 1}), column {names[0]!r}: every row needs "
                    "a finite gyro angle"
                )
            return angle, f"column {names[0]}"
    if run.yaw_rate is not None:
        w = run.yaw_rate
        angle = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(run.t))])
        return angle, "yaw rate integrated"
    return None, ""


def read_fixes(path: str | os.PathLike) -> np.ndarray:
    """Absolute pose fixes from a CSV: one a row, shape (k, 4), (k, 5) or (k, 8).

    Columns ``t_s`` (when the fix was valid, on the log's clock), ``x_m``, ``y_m``,
    ``psi_rad``; optionally ``t_received_s`` (when it arrived; default when valid) and
    ``std_x_m``, ``std_y_m``, ``std_psi_rad`` (its σ; all three or none). The rows come
    back in that column order (t, x, y, ψ[, t_received][, σx, σy, σψ]).

    Raises
    ------
    DataFormatError
        Naming the file, column and row: a missing column, a value that is not finite, a
        σ that is not > 0, a fix received before it was valid.
    """
    source = os.fspath(path)
    data = read_timeseries_csv(path)
    missing = [c for c in FIX_COLUMNS if c not in data]
    problems = []
    if missing:
        problems.append(
            f"{source}: missing column(s) {', '.join(missing)}; a fixes file has "
            f"{', '.join(FIX_COLUMNS)} and optionally {_ARRIVAL}, {', '.join(_STD)}"
        )
    stds = [c for c in _STD if c in data]
    if stds and len(stds) < 3:
        problems.append(f"{source}: give all of {', '.join(_STD)} or none (got {', '.join(stds)})")
    if problems:
        raise DataFormatError("\n".join(problems))
    columns = (
        list(FIX_COLUMNS) + ([_ARRIVAL] if _ARRIVAL in data else []) + (list(_STD) if stds else [])
    )
    table = np.column_stack([data[c] for c in columns])
    for j, c in enumerate(columns):
        bad = np.flatnonzero(~np.isfinite(table[:, j]))
        if bad.size:
            problems.append(
                f"{source}: line {bad[0] + 2} (row {bad[0] + 1}), column {c!r}: not finite"
            )
        if c in _STD and np.any(table[:, j] <= 0):
            k = int(np.argmax(table[:, j] <= 0))
            problems.append(f"{source}: line {k + 2} (row {k + 1}), column {c!r}: must be > 0")
    if _ARRIVAL in data and not problems:
        late = table[:, 4] < table[:, 0]
        if late.any():
            k = int(np.argmax(late))
            problems.append(
                f"{source}: line {k + 2} (row {k + 1}): {_ARRIVAL} {table[k, 4]!r} is before "
                f"the time the fix was valid, t_s {table[k, 0]!r}"
            )
    if problems:
        raise DataFormatError("\n".join(problems[:10]))
    return table
