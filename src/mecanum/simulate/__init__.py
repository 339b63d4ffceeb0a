"""Simulation in time: kinematic runs, dynamic runs and odometry.

The integrators (one driver, :func:`mecanum.simulate.ivp.solve`, with its events and
guards) are scipy's adaptive DOP853 (default; the error is controlled per component
relative to its own scale) and the classical fixed-step Runge–Kutta of order four that
the thesis used (``method="rk4"``, with ``step``). Every result is
time-major and sampled at the output times ``t_start, t_start + dt, …, t_end``.
:func:`simulate_batch` runs that RK4 for many robots, parameter sets or inputs at once in one
compiled kernel; :func:`odometry_batch` integrates many wheel-angle logs at once.
"""

from __future__ import annotations

from mecanum.simulate._integrate import DEFAULT_RTOL, MAX_OUTPUT_ROWS, output_times
from mecanum.simulate.batch import BatchRun, odometry_batch, simulate_batch
from mecanum.simulate.dynamic import DynamicRun, simulate_dynamics
from mecanum.simulate.kinematic import (
    KinematicRun,
    OdometryResult,
    inverse_trajectory,
    odometry,
    simulate_forward,
)

__all__ = [
    "DEFAULT_RTOL",
    "MAX_OUTPUT_ROWS",
    "BatchRun",
    "DynamicRun",
    "KinematicRun",
    "OdometryResult",
    "inverse_trajectory",
    "odometry",
    "odometry_batch",
    "output_times",
    "simulate_batch",
    "simulate_dynamics",
    "simulate_forward",
]
