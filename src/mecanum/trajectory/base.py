"""The trajectory interface: the pose (x, y, ψ) of G in the world frame and its derivatives.

:class:`Trajectory` checks the times against its domain and leaves the pose, velocity and
acceleration to subclasses; :func:`sample_trajectory` samples all three at once.
"""

from __future__ import annotations

import abc
import math
from typing import Any

import numpy as np

from mecanum.errors import DomainError

__all__ = ["Trajectory", "sample_trajectory"]


def _format_number(value: float | None, missing: str) -> str:
    if value is None:
        return missing
    s = repr(float(value))
    return s[:-2] if s.endswith(".0") else s


def _finite_float(value: Any, what: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise DomainError(f"{what} must be a real number, got {value!r}") from None
    if not math.isfinite(number):
        raise DomainError(f"{what} must be finite, got {number!r}")
    return number


class Trajectory(abc.ABC):
    """A pose trajectory (x, y, psi) of the centre of mass G in the world frame.

    Subclasses implement ``_pose``, ``_velocity`` and ``_acceleration`` on
    validated float64 times and provide ``t_start`` and ``t_end``.  The public
    methods check the times against the domain first.

    Attributes
    ----------
    t_start : float or None
        First time of the domain [s]; None if unbounded below.
    t_end : float or None
        Last time of the domain [s]; None if unbounded above.

    Examples
    --------
    >>> from mecanum.trajectory import Trajectory, line
    >>> traj = line(velocity=(1.0, 0.0))
    >>> isinstance(traj, Trajectory), traj.t_start, traj.t_end
    (True, None, None)
    """

    __slots__ = ()

    t_start: float | None
    t_end: float | None

    def _times(self, t: Any) -> np.ndarray:
        times = np.asarray(t)
        if times.dtype.kind not in "iuf":
            raise TypeError(f"times must be real numbers, got dtype {times.dtype}")
        times = times.astype(np.float64, copy=False)
        flat = times.ravel()
        bad = ~np.isfinite(flat)
        if self.t_start is not None:
            bad |= flat < self.t_start
        if self.t_end is not None:
            bad |= flat > self.t_end
        if bad.any():
            first = flat[int(np.argmax(bad))]
            domain = (
                f"[{_format_number(self.t_start, '-inf')}, {_format_number(self.t_end, 'inf')}]"
            )
            raise DomainError(
                f"t = {_format_number(first, '')} s is outside the time domain {domain} s "
                "of the trajectory"
            )
        return times

    @abc.abstractmethod
    def _pose(self, t: np.ndarray) -> np.ndarray:
        """Pose at validated times ``t`` (...,) -> (..., 3)."""

    @abc.abstractmethod
    def _velocity(self, t: np.ndarray) -> np.ndarray:
        """Velocity at validated times ``t`` (...,) -> (..., 3)."""

    @abc.abstractmethod
    def _acceleration(self, t: np.ndarray) -> np.ndarray:
        """Acceleration at validated times ``t`` (...,) -> (..., 3)."""

    def pose(self, t: Any) -> np.ndarray:
        """Pose of G in the world frame.

        Parameters
        ----------
        t : float or array_like of float, shape (...)
            Times [s], inside the domain ``[t_start, t_end]``.

        Returns
        -------
        numpy.ndarray of float64, shape (..., 3)
            ``(x [m], y [m], psi [rad])``.

        Raises
        ------
        DomainError
            If a time is not finite or lies outside the domain.
        ExpressionError
            For an expression trajectory, if a value is not finite.

        Examples
        --------
        >>> from mecanum.trajectory import line
        >>> line(velocity=(1.0, 2.0), omega=0.5).pose([0.0, 2.0]).tolist()
        [[0.0, 0.0, 0.0], [2.0, 4.0, 1.0]]
        """
        return self._pose(self._times(t))

    def velocity(self, t: Any) -> np.ndarray:
        """First time derivative of the pose, world frame.

        Parameters
        ----------
        t : float or array_like of float, shape (...)
            Times [s], inside the domain ``[t_start, t_end]``.

        Returns
        -------
        numpy.ndarray of float64, shape (..., 3)
            ``(dx/dt [m/s], dy/dt [m/s], dpsi/dt [rad/s])``.

        Raises
        ------
        DomainError
            If a time is not finite or lies outside the domain.
        ExpressionError
            For an expression trajectory, if a value is not finite.

        Examples
        --------
        >>> from mecanum.trajectory import line
        >>> line(velocity=(1.0, 2.0), omega=0.5).velocity(3.0).tolist()
        [1.0, 2.0, 0.5]
        """
        return self._velocity(self._times(t))

    def acceleration(self, t: Any) -> np.ndarray:
        """Second time derivative of the pose, world frame.

        Parameters
        ----------
        t : float or array_like of float, shape (...)
            Times [s], inside the domain ``[t_start, t_end]``.

        Returns
        -------
        numpy.ndarray of float64, shape (..., 3)
            ``(d2x/dt2 [m/s^2], d2y/dt2 [m/s^2], d2psi/dt2 [rad/s^2])``.

        Raises
        ------
        DomainError
            If a time is not finite or lies outside the domain.
        ExpressionError
            For an expression trajectory, if a value is not finite.

        Examples
        --------
        >>> from mecanum.trajectory import thesis_lissajous
        >>> thesis_lissajous().acceleration(0.0).tolist()
        [-4.0, -0.0, 0.0]
        """
        return self._acceleration(self._times(t))


def sample_trajectory(traj: Trajectory, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose, velocity and acceleration of a trajectory at the times ``t``.

    Parameters
    ----------
    traj : Trajectory
        The trajectory.
    t : float or array_like of float, shape (...)
        Times [s].

    Returns
    -------
    pose, velocity, acceleration : numpy.ndarray of float64, shape (..., 3)
        As :meth:`Trajectory.pose`, :meth:`Trajectory.velocity` and
        :meth:`Trajectory.acceleration`.

    Raises
    ------
    DomainError
        If a time lies outside the trajectory's domain.
    ExpressionError
        For an expression trajectory, if a value is not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.trajectory import circle, sample_trajectory
    >>> pose, vel, acc = sample_trajectory(circle(1.0, 2 * np.pi), np.linspace(0, 1, 5))
    >>> pose.shape, vel.shape, acc.shape
    ((5, 3), (5, 3), (5, 3))
    """
    return traj.pose(t), traj.velocity(t), traj.acceleration(t)
