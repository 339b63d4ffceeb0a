"""Readers of other tools' trajectories: mecanum's CSV, WPILib trajectory JSON, Choreo ``.traj``.

Each reader returns a :class:`SampledTrajectory` — times, world-frame poses and, where the
file gives them, world-frame velocities and accelerations — for
:func:`mecanum.planning.check_trajectory`. Problems name the file and the row or key.

* mecanum CSV: ``t_s, x_m, y_m, psi_rad`` and optionally ``xdot_m_s, ydot_m_s, psidot_rad_s``;
* WPILib JSON (``TrajectoryUtil.toPathweaverJson`` / ``to_json``): a list of states with
  ``time``, ``velocity``, ``acceleration``, ``curvature`` and ``pose`` (``translation``
  x, y; ``rotation`` radians). The heading is the pose's rotation (WPILib's generator turns
  the robot along the path), its rate v κ;
* Choreo ``.traj``: ``trajectory.samples`` (format 1 and later: ``t, x, y, heading, vx, vy,
  omega`` and ``ax, ay, alpha``) or, for the v0 files, ``samples`` with ``timestamp,
  velocityX, velocityY, angularVelocity``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mecanum.errors import DataFormatError

__all__ = ["SampledTrajectory", "read_trajectory"]


@dataclass(frozen=True, slots=True, eq=False)
class SampledTrajectory:
    """A trajectory as a file gives it (world frame, SI).

    Attributes
    ----------
    t : ndarray, shape (N,)
    pose : ndarray, shape (N, 3)
    velocity_world, acceleration_world : ndarray, shape (N, 3), or None
    format : str
        ``"csv"``, ``"wpilib"`` or ``"choreo"``.
    """

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray | None
    acceleration_world: np.ndarray | None
    format: str


def _floats(name: str, rows: list[dict], keys: tuple[str, ...], where: str) -> np.ndarray:
    out = np.empty((len(rows), len(keys)))
    for i, row in enumerate(rows):
        for j, key in enumerate(keys):
            try:
                out[i, j] = float(row[key])
            except (KeyError, TypeError, ValueError):
                raise DataFormatError(
                    f"{name}: {where} {i + 1}: {key!r} must be a number, got "
                    f"{row.get(key) if isinstance(row, dict) else row!r}"
                ) from None
    if not np.all(np.isfinite(out)):
        i = int(np.argmax(~np.all(np.isfinite(out), axis=1)))
        raise DataFormatError(f"{name}: {where} {i + 1}: values must be finite")
    return out


def _read_csv(path: Path) -> SampledTrajectory:
    from mecanum.io.results import read_timeseries_csv

    cols = read_timeseries_csv(path)
    need = ("t_s", "x_m", "y_m", "psi_rad")
    missing = [k for k in need if k not in cols]
    if missing:
        raise DataFormatError(
            f"{path}: missing column(s) {', '.join(missing)} (a "
            "trajectory CSV needs t_s, x_m, y_m, psi_rad)"
        )
    data = np.column_stack([cols[k] for k in need])
    vel_keys = ("xdot_m_s", "ydot_m_s", "psidot_rad_s")
    vel = np.column_stack([cols[k] for k in vel_keys]) if all(k in cols for k in vel_keys) else None
    for name, arr in (("pose", data), ("velocity", vel)):
        if arr is not None and not np.all(np.isfinite(arr)):
            row = int(np.argmax(~np.all(np.isfinite(arr), axis=1))) + 1
            raise DataFormatError(f"{path}: row {row}: the {name} must be finite")
    return SampledTrajectory(data[:, 0], data[:, 1:], vel, None, "csv")


def _read_wpilib(path: Path, states: list) -> SampledTrajectory:
    flat = []
    for i, s in enumerate(states):
        try:
            flat.append(
                {
                    "time": s["time"],
                    "velocity": s["velocity"],
                    "acceleration": s["acceleration"],
                    "curvature": s["curvature"],
                    "x": s["pose"]["translation"]["x"],
                    "y": s["pose"]["translation"]["y"],
                    "psi": s["pose"]["rotation"]["radians"],
                }
            )
        except (KeyError, TypeError):
            raise DataFormatError(
                f"{path}: state {i + 1} is not a WPILib trajectory state (time, velocity, "
                "acceleration, curvature, pose.translation.x/y, pose.rotation.radians)"
            ) from None
    d = _floats(
        str(path), flat, ("time", "velocity", "acceleration", "curvature", "x", "y", "psi"), "state"
    )
    t, v, a, k, psi = d[:, 0], d[:, 1], d[:, 2], d[:, 3], np.unwrap(d[:, 6])
    c, s = np.cos(psi), np.sin(psi)
    vel = np.stack([v * c, v * s, v * k], axis=1)
    # a_t along the tangent, v² κ towards the centre; ψ̈ = d(v κ)/dt differentiated (the
    # file has no dκ/ds, and a κ alone misses v² dκ/ds).
    psi_dd = np.gradient(v * k, t, edge_order=2) if t.size > 2 else np.zeros_like(t)
    acc = np.stack([a * c - v * v * k * s, a * s + v * v * k * c, psi_dd], axis=1)
    return SampledTrajectory(t, np.stack([d[:, 4], d[:, 5], psi], axis=1), vel, acc, "wpilib")


def _read_choreo(path: Path, doc: dict) -> SampledTrajectory:
    traj = doc.get("trajectory")
    if isinstance(traj, dict) and isinstance(traj.get("samples"), list):
        samples = traj["samples"]
        keys = ("t", "x", "y", "heading", "vx", "vy", "omega")
        acc_keys = ("ax", "ay", "alpha")
    elif isinstance(doc.get("samples"), list):
        samples = doc["samples"]
        keys = ("timestamp", "x", "y", "heading", "velocityX", "velocityY", "angularVelocity")
        acc_keys = None
    else:
        raise DataFormatError(f"{path}: not a Choreo trajectory (no trajectory.samples)")
    if not samples:
        raise DataFormatError(f"{path}: the trajectory has no samples")
    d = _floats(str(path), samples, keys, "sample")
    acc = None
    if acc_keys and all(k in samples[0] for k in acc_keys):
        acc = _floats(str(path), samples, acc_keys, "sample")
    return SampledTrajectory(d[:, 0], d[:, 1:4], d[:, 4:7], acc, "choreo")


def read_trajectory(path) -> SampledTrajectory:
    """Read a trajectory file: mecanum CSV, WPILib JSON or Choreo ``.traj`` (by content).

    Raises
    ------
    DataFormatError
        Unreadable file, unknown format, a missing key or a bad value (naming the file and
        the row, state or sample).
    """
    p = Path(path)
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"{p}: cannot read the trajectory: {exc}") from None
    stripped = text.lstrip()
    if stripped.startswith(("[", "{")):
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise DataFormatError(f"{p}: not valid JSON: {exc}") from None
        result = _read_wpilib(p, doc) if isinstance(doc, list) else _read_choreo(p, doc)
    else:
        result = _read_csv(p)
    if result.t.size < 2:
        raise DataFormatError(f"{p}: a trajectory needs at least 2 samples")
    return result
