"""A planned trajectory as the follower reads it: the contract CSV, interpolated in time.

:class:`PlannedTrajectory` holds the rows of the contract CSV that ``mecanum plan`` (and
``mecanum allocate``) write — ``t_s, x_m, y_m, psi_rad, xdot_m_s, ydot_m_s, psidot_rad_s``
and, where the plan has motors, ``U{i}_V`` — and gives the reference at any time: pose,
world velocity, world acceleration (differentiated from the velocities: the contract has
no acceleration columns), the body twist and its rate, and the planned voltages. Before the
first row and after the last the reference holds the end pose at rest.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from mecanum.errors import DataFormatError

__all__ = ["REQUIRED_COLUMNS", "PlannedTrajectory", "ReferenceSample"]

#: The columns a plan must have (the contract CSV of ``docs/formats.md``).
REQUIRED_COLUMNS = ("t_s", "x_m", "y_m", "psi_rad", "xdot_m_s", "ydot_m_s", "psidot_rad_s")


@dataclass(frozen=True, slots=True)
class ReferenceSample:
    """The reference at one time.

    Attributes
    ----------
    pose : ndarray (3,)
        (x [m], y [m], ψ [rad]), world frame.
    velocity_world : ndarray (3,)
        (ẋ, ẏ, ψ̇) [m/s, m/s, rad/s].
    acceleration_world : ndarray (3,)
        (ẍ, ÿ, ψ̈) [m/s², m/s², rad/s²].
    voltages : ndarray (n,) or None
        The plan's motor voltages [V] (None where the plan has none).
    active : bool
        False before the first and after the last row (the reference then holds still).
    """

    pose: np.ndarray
    velocity_world: np.ndarray
    acceleration_world: np.ndarray
    voltages: np.ndarray | None
    active: bool


class PlannedTrajectory:
    """The rows of a plan, with linear interpolation between them.

    Parameters
    ----------
    t : ndarray (N,)
        Strictly increasing times [s], N ≥ 2.
    pose, velocity_world : ndarray (N, 3)
        (x, y, ψ) and (ẋ, ẏ, ψ̇), world frame; ψ is unwrapped here.
    voltages : ndarray (N, n), optional
        Planned motor voltages [V].
    source : str
        Named in messages (the file).

    Raises
    ------
    DataFormatError
        For fewer than two rows, times that do not increase, or non-finite values.
    """

    def __init__(self, t, pose, velocity_world, voltages=None, source: str = "plan") -> None:
        t = np.asarray(t, dtype=float)
        pose = np.array(pose, dtype=float)
        vel = np.asarray(velocity_world, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise DataFormatError(f"{source}: a plan needs at least two rows, got {t.size}")
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            k = int(bad[0])
            raise DataFormatError(
                f"{source}: t_s must increase; row {k + 2} has t_s = {t[k + 1]:g} after {t[k]:g}"
            )
        for name, a in (("pose", pose), ("velocity", vel)) + (
            (("voltage", voltages),) if voltages is not None else ()
        ):
            a = np.asarray(a, dtype=float)
            if not np.all(np.isfinite(a)):
                row = int(np.argmax(~np.all(np.isfinite(a.reshape(t.size, -1)), axis=1)))
                raise DataFormatError(f"{source}: row {row + 1} has a non-finite {name} value")
        pose[:, 2] = np.unwrap(pose[:, 2])
        self.t = t
        self.pose = pose
        self.velocity_world = vel
        # The contract has no accelerations: second-order differences of the velocities
        # (exact for velocities quadratic in t, the sampling of a smooth plan).
        self.acceleration_world = (
            np.gradient(vel, t, axis=0, edge_order=2)
            if t.size > 2
            else np.repeat(np.diff(vel, axis=0) / np.diff(t)[:, None], 2, axis=0)
        )
        self.voltages = None if voltages is None else np.asarray(voltages, dtype=float)
        self.source = source

    @classmethod
    def from_csv(cls, path: str | os.PathLike, n_wheels: int | None = None) -> PlannedTrajectory:
        """Read a contract CSV (``docs/formats.md``); ``U{i}_V`` are used when all n are there.

        Raises
        ------
        DataFormatError
            Naming the file and the missing columns, or a row that is not usable.
        """
        from mecanum.io.results import read_timeseries_csv

        cols = read_timeseries_csv(path)
        source = os.fspath(path)
        missing = [c for c in REQUIRED_COLUMNS if c not in cols]
        if missing:
            raise DataFormatError(
                f"{source}: a plan needs the columns {', '.join(REQUIRED_COLUMNS)}; missing "
                f"{', '.join(missing)}"
            )
        volts = None
        names = [c for c in cols if c.startswith("U") and c.endswith("_V")]
        if names:
            n = n_wheels if n_wheels is not None else len(names)
            wanted = [f"U{i}_V" for i in range(1, n + 1)]
            absent = [c for c in wanted if c not in cols]
            if absent:
                raise DataFormatError(
                    f"{source}: the plan has voltage columns but not {', '.join(absent)} "
                    f"(the robot has {n} wheels)"
                )
            volts = np.stack([cols[c] for c in wanted], axis=1)
        return cls(
            cols["t_s"],
            np.stack([cols["x_m"], cols["y_m"], cols["psi_rad"]], axis=1),
            np.stack([cols["xdot_m_s"], cols["ydot_m_s"], cols["psidot_rad_s"]], axis=1),
            volts,
            source=source,
        )

    @property
    def t_start(self) -> float:
        """First time [s]."""
        return float(self.t[0])

    @property
    def t_end(self) -> float:
        """Last time [s]."""
        return float(self.t[-1])

    def sample(self, t: float) -> ReferenceSample:
        """The reference at t [s] (linear interpolation; at rest outside the plan)."""
        ts = self.t
        if t < ts[0] or t > ts[-1]:
            k = 0 if t < ts[0] else -1
            zero = np.zeros(3)
            volts = None
            if self.voltages is not None:
                volts = np.zeros(self.voltages.shape[1])
            return ReferenceSample(self.pose[k].copy(), zero, zero.copy(), volts, False)
        j = int(np.clip(np.searchsorted(ts, t, side="right") - 1, 0, ts.size - 2))
        w = (t - ts[j]) / (ts[j + 1] - ts[j])

        def lerp(a):
            return (1.0 - w) * a[j] + w * a[j + 1]

        volts = None if self.voltages is None else lerp(self.voltages)
        return ReferenceSample(
            lerp(self.pose), lerp(self.velocity_world), lerp(self.acceleration_world), volts, True
        )

    def poses_at(self, t) -> np.ndarray:
        """Reference poses (N, 3) at the times t (N,), held at the ends."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.t, self.pose[:, k]) for k in range(3)], axis=1)
