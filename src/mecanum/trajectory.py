"""Trajectories of the pose (x, y, psi) of the robot in the world frame.

A trajectory gives the pose of the robot's centre of mass G -- position
``x``, ``y`` [m] and heading ``psi`` [rad] -- in the world frame as a function
of the time ``t`` [s], together with its exact first and second time
derivatives.  All methods take a float or an array of times of any shape
``(...)`` and return arrays of shape ``(..., 3)`` whose last axis holds the
components ``(x, y, psi)``, ``(dx/dt, dy/dt, dpsi/dt)`` or
``(d2x/dt2, d2y/dt2, d2psi/dt2)``.

Two kinds are provided:

* :class:`ExpressionTrajectory` -- each component an :class:`~mecanum.expressions.Expression`
  in ``t`` (text such as ``"cos(2*t)"``), differentiated symbolically; the
  factories :func:`line`, :func:`circle`, :func:`figure_eight`,
  :func:`diagonal_line` and :func:`thesis_lissajous` build such trajectories
  from closed forms;
* :class:`SplineTrajectory` -- C2 cubic splines through waypoints
  (:class:`scipy.interpolate.CubicSpline`).

The heading is never wrapped to (-pi, pi]: it is a continuous function of time,
so its derivatives are meaningful.

This module imports only numpy and the standard library at import time (scipy
is imported when a :class:`SplineTrajectory` is built), so that the command
line starts quickly.

Examples
--------
>>> from mecanum.trajectory import circle
>>> traj = circle(radius=2.0, period=10.0, heading="tangent")
>>> traj.pose(0.0).round(6).tolist()
[2.0, 0.0, 1.570796]
>>> traj.velocity([0.0, 2.5]).round(6).tolist()
[[0.0, 1.256637, 0.628319], [-1.256637, 0.0, 0.628319]]
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from dataclasses import KW_ONLY, dataclass, field
from typing import Any

import numpy as np

from mecanum.errors import DomainError, ShapeError
from mecanum.expressions import Expression, parse_expression

__all__ = [
    "ExpressionTrajectory",
    "SplineTrajectory",
    "Trajectory",
    "circle",
    "diagonal_line",
    "figure_eight",
    "line",
    "sample_trajectory",
    "thesis_lissajous",
]

_HEADINGS = ("fixed", "tangent")
_BC_TYPES = ("natural", "clamped", "not-a-knot")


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


def _literal(value: float) -> str:
    """Exact text of a float for an expression (repr round-trips float64)."""
    text = repr(float(value))
    return f"({text})" if text.startswith("-") else text


def _affine(offset: float, slope: float) -> str:
    """Text of ``offset + slope*t``, without zero terms."""
    offset, slope = float(offset), float(slope)
    if slope == 0.0:
        return _literal(offset)
    term = "t" if abs(slope) == 1.0 else f"{abs(slope)!r}*t"
    if offset == 0.0:
        return term if slope > 0 else f"-{term}"
    return f"{_literal(offset)} {'+' if slope > 0 else '-'} {term}"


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


def _check_domain(t_start: Any, t_end: Any) -> tuple[float | None, float | None]:
    start = None if t_start is None else _finite_float(t_start, "t_start")
    end = None if t_end is None else _finite_float(t_end, "t_end")
    if start is not None and end is not None and not start < end:
        raise DomainError(f"t_start = {start!r} s must be less than t_end = {end!r} s")
    return start, end


@dataclass(frozen=True, slots=True)
class ExpressionTrajectory(Trajectory):
    """A trajectory whose components are expressions in ``t``.

    Derivatives are exact: they are the symbolic derivatives of the
    expressions (:meth:`~mecanum.expressions.Expression.derivative`).

    Parameters
    ----------
    x, y : str or Expression
        Position of G in the world frame [m] as functions of ``t`` [s].  Text is
        parsed with :func:`~mecanum.expressions.parse_expression`, named
        ``"x"`` and ``"y"`` in error messages.
    psi : str or Expression, default "0"
        Heading [rad], named ``"psi"``.
    t_start, t_end : float or None, default None
        Time domain [s] (keyword only); None means unbounded.

    Raises
    ------
    ExpressionError
        If a text is not a valid expression.
    DomainError
        If the domain is not finite or ``t_start >= t_end``.
    TypeError
        If a component is neither text nor an Expression.

    Examples
    --------
    >>> from mecanum.trajectory import ExpressionTrajectory
    >>> traj = ExpressionTrajectory("cos(t)", "sin(t)", "t")
    >>> traj.velocity(0.0).tolist()
    [-0.0, 1.0, 1.0]
    >>> print(traj)
    x(t) = cos(t), y(t) = sin(t), psi(t) = t
    """

    x: Expression | str
    y: Expression | str
    psi: Expression | str = "0"
    _: KW_ONLY
    t_start: float | None = None
    t_end: float | None = None

    def __post_init__(self) -> None:
        for attr in ("x", "y", "psi"):
            value = getattr(self, attr)
            if isinstance(value, str):
                object.__setattr__(self, attr, parse_expression(value, name=attr))
            elif not isinstance(value, Expression):
                raise TypeError(f"{attr} must be a str or an Expression, got {value!r}")
        start, end = _check_domain(self.t_start, self.t_end)
        object.__setattr__(self, "t_start", start)
        object.__setattr__(self, "t_end", end)

    @classmethod
    def from_strings(
        cls,
        x: str,
        y: str,
        psi: str = "0",
        names: Sequence[str] = ("--x", "--y", "--psi"),
        *,
        t_start: float | None = None,
        t_end: float | None = None,
    ) -> ExpressionTrajectory:
        """Build from text, naming each component as the caller wishes in messages.

        Parameters
        ----------
        x, y, psi : str
            Expressions in ``t`` for x [m], y [m] and psi [rad].
        names : sequence of 3 str, default ("--x", "--y", "--psi")
            Names of the three texts in error messages (e.g. the CLI flags).
        t_start, t_end : float or None, default None
            Time domain [s].

        Returns
        -------
        ExpressionTrajectory
            The trajectory.

        Raises
        ------
        ExpressionError
            If a text is not a valid expression; the message names its flag.
        ShapeError
            If ``names`` does not hold exactly three names.

        Examples
        --------
        >>> from mecanum.trajectory import ExpressionTrajectory
        >>> ExpressionTrajectory.from_strings("t", "2*t").pose(1.0).tolist()
        [1.0, 2.0, 0.0]
        >>> ExpressionTrajectory.from_strings("t", "2*u")  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        mecanum.errors.ExpressionError: --y: unknown name 'u' in '2*u'; allowed: ...
        """
        names = tuple(names)
        if len(names) != 3:
            raise ShapeError(f"names must hold 3 names (x, y, psi), got {len(names)}")
        return cls(
            parse_expression(x, name=names[0]),
            parse_expression(y, name=names[1]),
            parse_expression(psi, name=names[2]),
            t_start=t_start,
            t_end=t_end,
        )

    def _components(self) -> tuple[Expression, Expression, Expression]:
        return self.x, self.y, self.psi  # type: ignore[return-value]

    def _pose(self, t: np.ndarray) -> np.ndarray:
        return np.stack([c(t) for c in self._components()], axis=-1)

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        return np.stack([c.derivative(1)(t) for c in self._components()], axis=-1)

    def _acceleration(self, t: np.ndarray) -> np.ndarray:
        return np.stack([c.derivative(2)(t) for c in self._components()], axis=-1)

    def __str__(self) -> str:
        x, y, psi = self._components()
        return f"x(t) = {x}, y(t) = {y}, psi(t) = {psi}"


# --------------------------------------------------------------------------------------
# factories


def _check_heading(heading: str) -> str:
    if heading not in _HEADINGS:
        raise DomainError(f"heading must be one of {', '.join(_HEADINGS)}; got {heading!r}")
    return heading


def _vector(value: Any, size: int, what: str) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64)
    if array.shape != (size,):
        raise ShapeError(f"{what} must have shape ({size},), got {array.shape}")
    if not np.isfinite(array).all():
        raise DomainError(f"{what} must be finite, got {array.tolist()}")
    return array


def line(
    velocity: Sequence[float],
    omega: float = 0.0,
    start: Sequence[float] = (0.0, 0.0, 0.0),
) -> ExpressionTrajectory:
    """Straight line at constant world velocity and constant yaw rate.

    ``x = x0 + vx t``, ``y = y0 + vy t``, ``psi = psi0 + omega t``.

    Parameters
    ----------
    velocity : sequence of 2 float
        ``(vx, vy)``, world-frame velocity of G [m/s].
    omega : float, default 0.0
        Yaw rate [rad/s].
    start : sequence of 3 float, default (0, 0, 0)
        Pose ``(x0 [m], y0 [m], psi0 [rad])`` at ``t = 0``.

    Returns
    -------
    ExpressionTrajectory
        The trajectory, unbounded in time.

    Raises
    ------
    ShapeError
        If ``velocity`` or ``start`` has the wrong length.
    DomainError
        If a value is not finite.

    Examples
    --------
    >>> from mecanum.trajectory import line
    >>> traj = line(velocity=(0.5, -0.25), omega=0.1, start=(1.0, 2.0, 0.0))
    >>> print(traj)
    x(t) = 1 + 0.5*t, y(t) = 2 - 0.25*t, psi(t) = 0.1*t
    >>> traj.pose(2.0).tolist()
    [2.0, 1.5, 0.2]
    """
    vx, vy = _vector(velocity, 2, "velocity")
    x0, y0, psi0 = _vector(start, 3, "start")
    w = _finite_float(omega, "omega")
    return ExpressionTrajectory(
        parse_expression(_affine(x0, vx), name="x"),
        parse_expression(_affine(y0, vy), name="y"),
        parse_expression(_affine(psi0, w), name="psi"),
    )


def circle(
    radius: float,
    period: float,
    *,
    center: Sequence[float] = (0.0, 0.0),
    heading: str = "fixed",
    psi0: float = 0.0,
) -> ExpressionTrajectory:
    """Counter-clockwise circle at constant speed.

    ``x = cx + r cos(w t)``, ``y = cy + r sin(w t)`` with ``w = 2 pi / period``;
    G starts at ``(cx + r, cy)``.  The speed is ``2 pi r / period``.

    Parameters
    ----------
    radius : float
        Radius ``r`` [m], > 0.
    period : float
        Time of one revolution [s], > 0.
    center : sequence of 2 float, default (0, 0)
        Centre ``(cx, cy)`` [m].
    heading : {"fixed", "tangent"}, default "fixed"
        ``"fixed"``: ``psi = psi0``.  ``"tangent"``: the heading follows the
        direction of travel, ``psi = w t + pi/2 + psi0`` (continuous, not
        wrapped), so ``psi0`` is the angle between the robot's x axis and the
        direction of travel.
    psi0 : float, default 0.0
        Heading, or heading offset, [rad].

    Returns
    -------
    ExpressionTrajectory
        The trajectory, unbounded in time.

    Raises
    ------
    DomainError
        If ``radius`` or ``period`` is not positive and finite, or ``heading``
        is unknown.
    ShapeError
        If ``center`` does not have two components.

    Examples
    --------
    >>> from mecanum.trajectory import circle
    >>> traj = circle(1.0, 4.0, center=(1.0, 0.0))
    >>> traj.pose(1.0).round(12).tolist()
    [1.0, 1.0, 0.0]
    """
    r = _finite_float(radius, "radius")
    T = _finite_float(period, "period")
    if r <= 0 or T <= 0:
        raise DomainError(f"radius and period must be > 0, got radius={r!r}, period={T!r}")
    cx, cy = _vector(center, 2, "center")
    offset = _finite_float(psi0, "psi0")
    w = 2.0 * math.pi / T
    x = f"{_literal(cx)} + {_literal(r)}*cos({_literal(w)}*t)"
    y = f"{_literal(cy)} + {_literal(r)}*sin({_literal(w)}*t)"
    if _check_heading(heading) == "fixed":
        psi = _literal(offset)
    else:
        psi = _affine(offset + math.pi / 2.0, w)
    return ExpressionTrajectory(x, y, psi)


def figure_eight(
    size: float,
    period: float,
    *,
    heading: str = "fixed",
    psi0: float = 0.0,
) -> ExpressionTrajectory:
    """Figure eight: the lemniscate of Gerono.

    ``x = a sin(w t)``, ``y = a sin(w t) cos(w t)`` with ``a = size`` and
    ``w = 2 pi / period``; the curve spans ``[-a, a]`` in x and ``[-a/2, a/2]``
    in y and passes through the origin twice per period.

    Parameters
    ----------
    size : float
        Half-width ``a`` [m], > 0.
    period : float
        Time of one full figure eight [s], > 0.
    heading : {"fixed", "tangent"}, default "fixed"
        ``"fixed"``: ``psi = psi0``.  ``"tangent"``: the heading follows the
        direction of travel, ``psi = atan2(cos(w t), -cos(2 w t)) - pi/2 + psi0``:
        the direction of the velocity ``a w (cos(w t), cos(2 w t))`` taken on a
        branch that is continuous along the whole curve (the speed never
        vanishes, and the heading stays in (-3 pi/2, pi/2)).
    psi0 : float, default 0.0
        Heading, or heading offset, [rad].

    Returns
    -------
    ExpressionTrajectory
        The trajectory, unbounded in time.

    Raises
    ------
    DomainError
        If ``size`` or ``period`` is not positive and finite, or ``heading`` is
        unknown.

    Examples
    --------
    >>> from mecanum.trajectory import figure_eight
    >>> traj = figure_eight(2.0, 8.0, heading="tangent")
    >>> traj.pose(2.0).round(12).tolist()
    [2.0, 0.0, -1.570796326795]
    """
    a = _finite_float(size, "size")
    T = _finite_float(period, "period")
    if a <= 0 or T <= 0:
        raise DomainError(f"size and period must be > 0, got size={a!r}, period={T!r}")
    offset = _finite_float(psi0, "psi0")
    w = 2.0 * math.pi / T
    wt = f"{_literal(w)}*t"
    x = f"{_literal(a)}*sin({wt})"
    y = f"{_literal(a)}*sin({wt})*cos({wt})"
    if _check_heading(heading) == "fixed":
        psi = _literal(offset)
    else:
        psi = f"atan2(cos({wt}), -cos({_literal(2.0 * w)}*t)) + {_literal(offset - math.pi / 2)}"
    return ExpressionTrajectory(x, y, psi)


def thesis_lissajous() -> ExpressionTrajectory:
    """The Lissajous trajectory of the thesis' Fig 2.12.

    ``x = cos(2 t)``, ``y = sin(t)`` [m], ``psi = 0``; period ``2 pi`` s.

    Returns
    -------
    ExpressionTrajectory
        The trajectory, unbounded in time.

    Examples
    --------
    >>> from mecanum.trajectory import thesis_lissajous
    >>> traj = thesis_lissajous()
    >>> print(traj)
    x(t) = cos(2*t), y(t) = sin(t), psi(t) = 0
    >>> traj.velocity(0.0).tolist()
    [-0.0, 1.0, 0.0]
    """
    return ExpressionTrajectory("cos(2*t)", "sin(t)", "0")


def diagonal_line(speed: float) -> ExpressionTrajectory:
    """Diagonal straight line ``x = y = speed t``, ``psi = 0``.

    Note that ``speed`` is the rate of each coordinate: the speed along the
    path is ``sqrt(2) * speed``.

    Parameters
    ----------
    speed : float
        ``dx/dt = dy/dt`` [m/s].

    Returns
    -------
    ExpressionTrajectory
        The trajectory, unbounded in time.

    Raises
    ------
    DomainError
        If ``speed`` is not finite.

    Examples
    --------
    >>> from mecanum.trajectory import diagonal_line
    >>> diagonal_line(0.5).pose(2.0).tolist()
    [1.0, 1.0, 0.0]
    """
    v = _finite_float(speed, "speed")
    return ExpressionTrajectory(_affine(0.0, v), _affine(0.0, v), "0")


# --------------------------------------------------------------------------------------
# splines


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
