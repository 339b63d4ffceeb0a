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

The package: :mod:`~mecanum.trajectory.base` (the interface),
:mod:`~mecanum.trajectory.expression`, :mod:`~mecanum.trajectory.shapes` (the factories)
and :mod:`~mecanum.trajectory.spline`; every name is importable from
``mecanum.trajectory``.

This package imports only numpy and the standard library at import time (scipy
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

from mecanum.trajectory.base import Trajectory, sample_trajectory
from mecanum.trajectory.expression import ExpressionTrajectory
from mecanum.trajectory.shapes import circle, diagonal_line, figure_eight, line, thesis_lissajous
from mecanum.trajectory.spline import SplineTrajectory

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
