"""Trajectories through waypoints: C2 cubic splines (scipy, imported when one is built)."""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass, field
from typing import Any

import numpy as np

from mecanum.errors import DomainError, ShapeError
from mecanum.trajectory.base import Trajectory, _format_number

__all__ = ["SplineTrajectory"]

_BC_TYPES = ("natural", "clamped", "not-a-knot")


@dataclass(frozen=True, slots=True, eq=False)
class SplineTrajectory(Trajectory):
    """C2 cubic-spline trajectory through waypoints.

    Each component is interpolated by a cubic spline
    (:class:`scipy.interpolate.CubicSpline`, one vector-valued spline whose
    columns are fitted independently), so the pose is twice continuously
    differentiable and the derivatives are those of the piecewise cubics.

    Parameters
    ----------
    times : array_like of float, shape (N,)
        Waypoint times [s], strictly increasing, N >= 2.
    poses : array_like of float, shape (N, 3)
        Waypoint poses ``(x [m], y [m], psi [rad])``.
    bc_type : {"natural", "clamped", "not-a-knot"}, default "natural"
        End conditions: zero second derivative, zero first derivative (the
        robot starts and ends at rest) or a continuous third derivative at the
        second and penultimate knots.
    unwrap_heading : bool, default True
        Unwrap the waypoint headings with :func:`numpy.unwrap` before fitting,
        so that consecutive waypoints 3.1 and -3.1 rad make a short turn of
        0.083 rad, not a turn of -6.2 rad.  The spline then passes through the
        unwrapped headings (equal to the given ones modulo 2 pi).

    Attributes
    ----------
    times : numpy.ndarray, shape (N,)
        The waypoint times (read-only copy).
    poses : numpy.ndarray, shape (N, 3)
        The waypoint poses as given (read-only copy).
    knot_poses : numpy.ndarray, shape (N, 3)
        The poses the spline passes through (headings unwrapped if asked).
    t_start, t_end : float
        ``times[0]`` and ``times[-1]``.

    Raises
    ------
    ShapeError
        If ``times`` is not 1-D, ``poses`` is not (N, 3) or N < 2.
    DomainError
        If a value is not finite, ``times`` is not strictly increasing (the
        message names the index) or ``bc_type`` is unknown.

    Examples
    --------
    >>> from mecanum.trajectory import SplineTrajectory
    >>> traj = SplineTrajectory([0.0, 1.0, 2.0], [[0, 0, 0], [1, 1, 0], [2, 0, 0]])
    >>> traj.pose(1.0).tolist()
    [1.0, 1.0, 0.0]
    >>> traj.t_start, traj.t_end
    (0.0, 2.0)
    """

    times: np.ndarray
    poses: np.ndarray
    _: KW_ONLY
    bc_type: str = "natural"
    unwrap_heading: bool = True
    knot_poses: np.ndarray = field(init=False, repr=False)
    _spline: Any = field(init=False, repr=False)

    def __post_init__(self) -> None:
        times = np.array(self.times, dtype=np.float64)
        poses = np.array(self.poses, dtype=np.float64)
        if times.ndim != 1:
            raise ShapeError(f"times must have shape (N,), got {times.shape}")
        if poses.ndim != 2 or poses.shape[1] != 3:
            raise ShapeError(f"poses must have shape (N, 3), got {poses.shape}")
        if poses.shape[0] < 2:
            raise ShapeError(f"a spline needs at least 2 waypoints, got {poses.shape[0]}")
        if times.shape[0] != poses.shape[0]:
            raise ShapeError(
                f"times has {times.shape[0]} entries but poses has {poses.shape[0]} rows"
            )
        if not np.isfinite(times).all():
            i = int(np.argmin(np.isfinite(times)))
            raise DomainError(f"times[{i}] = {_format_number(times[i], '')} is not finite")
        if not np.isfinite(poses).all():
            i, j = np.argwhere(~np.isfinite(poses))[0]
            raise DomainError(f"poses[{i}, {j}] = {_format_number(poses[i, j], '')} is not finite")
        steps = np.diff(times)
        if (steps <= 0).any():
            i = int(np.argmax(steps <= 0)) + 1
            raise DomainError(
                f"times must be strictly increasing: times[{i}] = "
                f"{_format_number(times[i], '')} is not greater than times[{i - 1}] = "
                f"{_format_number(times[i - 1], '')}"
            )
        if self.bc_type not in _BC_TYPES:
            raise DomainError(
                f"bc_type must be one of {', '.join(_BC_TYPES)}; got {self.bc_type!r}"
            )
        knots = poses.copy()
        if self.unwrap_heading:
            knots[:, 2] = np.unwrap(poses[:, 2])
        from scipy.interpolate import CubicSpline  # imported lazily: slow to import

        spline = CubicSpline(times, knots, axis=0, bc_type=self.bc_type)
        for array in (times, poses, knots):
            array.flags.writeable = False
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "poses", poses)
        object.__setattr__(self, "knot_poses", knots)
        object.__setattr__(self, "_spline", spline)

    @property
    def t_start(self) -> float:  # type: ignore[override]
        """First waypoint time [s].

        Returns
        -------
        float
            ``times[0]``.

        Examples
        --------
        >>> from mecanum.trajectory import SplineTrajectory
        >>> SplineTrajectory([1.0, 3.0], [[0, 0, 0], [1, 0, 0]]).t_start
        1.0
        """
        return float(self.times[0])

    @property
    def t_end(self) -> float:  # type: ignore[override]
        """Last waypoint time [s].

        Returns
        -------
        float
            ``times[-1]``.

        Examples
        --------
        >>> from mecanum.trajectory import SplineTrajectory
        >>> SplineTrajectory([1.0, 3.0], [[0, 0, 0], [1, 0, 0]]).t_end
        3.0
        """
        return float(self.times[-1])

    def _pose(self, t: np.ndarray) -> np.ndarray:
        return np.asarray(self._spline(t), dtype=np.float64)

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        return np.asarray(self._spline(t, 1), dtype=np.float64)

    def _acceleration(self, t: np.ndarray) -> np.ndarray:
        return np.asarray(self._spline(t, 2), dtype=np.float64)
