"""A measured run: what a robot's encoders, motors and a ground-truth system recorded.

:class:`MeasuredRun` is the one form in which logs reach comparison, calibration and the
mounting check, whatever they came from — a CSV file (:mod:`mecanum.io.measured`), a
ROS 2 bag, the MuJoCo testbed or a synthetic run. It holds arrays on one time grid, in SI
units, with the wheel numbering of the robot (1-based in files, 0-based here).

The checks here are those every source needs (shapes, finiteness, increasing time);
a reader adds the file, column, topic or row to its own messages before building one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mecanum.errors import DataFormatError

__all__ = ["MeasuredRun"]


@dataclass(frozen=True, eq=False)
class MeasuredRun:
    """A logged run on one time grid.

    Parameters
    ----------
    t : array (N,)
        Time [s], strictly increasing, N >= 2.
    phi : array (N, n), optional
        Wheel angles [rad] (encoders), wheel i in column i - 1.
    phidot : array (N, n), optional
        Wheel rates [rad/s]. At least one of ``phi`` and ``phidot`` is needed.
    pose : array (N, 3), optional
        Ground-truth pose x [m], y [m], psi [rad] (world frame; psi unwrapped, continuous).
    voltage, current : array (N, n), optional
        Motor terminal voltages [V] and currents [A].
    yaw_rate : array (N,), optional
        An IMU's yaw rate [rad/s].
    source : str
        Where the run came from, for messages (a file name, ``"testbed"``, ...).
    meta : dict
        Free-form facts about the run (the bag's topics, the testbed's settings, ...).

    Raises
    ------
    DataFormatError
        On shapes that disagree, non-finite values or time that does not increase;
        the message starts with ``source``.

    Examples
    --------
    >>> run = MeasuredRun(t=[0.0, 0.1, 0.2], phidot=[[1.0, 1, 1, 1]] * 3, source="demo")
    >>> run.n_wheels, float(run.wheel_angles()[-1, 0])
    (4, 0.2)
    """

    t: np.ndarray
    phi: np.ndarray | None = None
    phidot: np.ndarray | None = None
    pose: np.ndarray | None = None
    voltage: np.ndarray | None = None
    current: np.ndarray | None = None
    yaw_rate: np.ndarray | None = None
    source: str = "measured run"
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = self.source
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise DataFormatError(f"{where}: needs at least 2 samples, got {t.size}")
        _finite(where, "t_s", t)
        steps = np.diff(t)
        if not np.all(steps > 0):
            k = int(np.argmax(~(steps > 0))) + 1
            raise DataFormatError(
                f"{where}: time must increase strictly; sample {k + 1} has t = {t[k]!r} "
                f"after {t[k - 1]!r}"
            )
        object.__setattr__(self, "t", t)
        n = None
        for name, column in (
            ("phi", "phi{i}_rad"),
            ("phidot", "phidot{i}_rad_s"),
            ("voltage", "U{i}_V"),
            ("current", "I{i}_A"),
        ):
            value = getattr(self, name)
            if value is None:
                continue
            a = np.asarray(value, dtype=float)
            if a.ndim != 2 or a.shape[0] != t.size:
                raise DataFormatError(
                    f"{where}: {name} must have shape ({t.size}, n_wheels), got {a.shape}"
                )
            if n is None:
                n = a.shape[1]
            elif a.shape[1] != n:
                raise DataFormatError(
                    f"{where}: {name} has {a.shape[1]} wheels, the other columns {n}"
                )
            for i in range(a.shape[1]):
                _finite(where, column.format(i=i + 1), a[:, i])
            object.__setattr__(self, name, a)
        if self.phi is None and self.phidot is None:
            raise DataFormatError(
                f"{where}: needs wheel angles phi{{i}}_rad or wheel rates phidot{{i}}_rad_s"
            )
        if n is None or n < 1:
            raise DataFormatError(f"{where}: needs at least one wheel")
        if self.pose is not None:
            p = np.asarray(self.pose, dtype=float)
            if p.shape != (t.size, 3):
                raise DataFormatError(f"{where}: pose must have shape ({t.size}, 3), got {p.shape}")
            for k, column in enumerate(("x_m", "y_m", "psi_rad")):
                _finite(where, column, p[:, k])
            object.__setattr__(self, "pose", p)
        if self.yaw_rate is not None:
            w = np.asarray(self.yaw_rate, dtype=float)
            if w.shape != t.shape:
                raise DataFormatError(
                    f"{where}: yaw_rate must have shape ({t.size},), got {w.shape}"
                )
            _finite(where, "imu_psidot_rad_s", w)
            object.__setattr__(self, "yaw_rate", w)

    @property
    def n_wheels(self) -> int:
        """The number of wheels logged."""
        return (self.phi if self.phi is not None else self.phidot).shape[1]

    @property
    def duration(self) -> float:
        """t[-1] - t[0] [s]."""
        return float(self.t[-1] - self.t[0])

    def wheel_rates(self) -> np.ndarray:
        """Wheel rates (N, n) [rad/s]: as logged, or the derivative of the logged angles.

        The derivative is numpy's second-order central difference (one-sided at the ends),
        which is exact for angles that vary linearly or quadratically in time.
        """
        if self.phidot is not None:
            return self.phidot
        return np.gradient(self.phi, self.t, axis=0)

    def wheel_angles(self) -> np.ndarray:
        """Wheel angles (N, n) [rad]: as logged, or the trapezoidal integral of the rates."""
        if self.phi is not None:
            return self.phi
        from scipy.integrate import cumulative_trapezoid

        return cumulative_trapezoid(self.phidot, self.t, axis=0, initial=0.0)

    def columns(self) -> dict[str, np.ndarray]:
        """The run as the measured-run CSV columns (``docs/formats.md``), in their order."""
        cols: dict[str, np.ndarray] = {"t_s": self.t}
        if self.pose is not None:
            cols.update(x_m=self.pose[:, 0], y_m=self.pose[:, 1], psi_rad=self.pose[:, 2])
        for name, column in (
            ("phi", "phi{i}_rad"),
            ("phidot", "phidot{i}_rad_s"),
            ("voltage", "U{i}_V"),
            ("current", "I{i}_A"),
        ):
            value = getattr(self, name)
            if value is not None:
                for i in range(value.shape[1]):
                    cols[column.format(i=i + 1)] = value[:, i]
        if self.yaw_rate is not None:
            cols["imu_psidot_rad_s"] = self.yaw_rate
        return cols

    def slice(self, start: int, stop: int) -> MeasuredRun:
        """Samples ``start:stop`` as a new run (for segments)."""
        pick = {
            name: None if getattr(self, name) is None else getattr(self, name)[start:stop]
            for name in ("phi", "phidot", "pose", "voltage", "current", "yaw_rate")
        }
        return MeasuredRun(t=self.t[start:stop], source=self.source, meta=dict(self.meta), **pick)


def _finite(where: str, column: str, values: np.ndarray) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        raise DataFormatError(f"{where}: {column} must be finite; sample {k + 1} is {values[k]!r}")
