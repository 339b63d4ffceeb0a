"""Closed-form trajectories: a line, a circle, a figure eight, the thesis' paths.

Each factory writes its closed form as expression text (floats exactly, by ``repr``) and
returns an :class:`~mecanum.trajectory.expression.ExpressionTrajectory`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mecanum.errors import DomainError, ShapeError
from mecanum.expressions import parse_expression
from mecanum.trajectory.base import _finite_float
from mecanum.trajectory.expression import ExpressionTrajectory

__all__ = ["circle", "diagonal_line", "figure_eight", "line", "thesis_lissajous"]

_HEADINGS = ("fixed", "tangent")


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
