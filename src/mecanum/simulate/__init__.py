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

from typing import TYPE_CHECKING, Any

from mecanum.simulate._integrate import DEFAULT_RTOL, MAX_OUTPUT_ROWS, output_times
from mecanum.simulate.dynamic import DynamicRun, simulate_dynamics

if TYPE_CHECKING:
    from mecanum.simulate.batch import BatchRun, odometry_batch, simulate_batch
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

#: Names imported from their module on first use: the batch runs' module and the kinematic
#: runs' are not needed by a dynamic run (the one-shot ``mecanum simulate``).
_LAZY = {
    "BatchRun": "batch",
    "odometry_batch": "batch",
    "simulate_batch": "batch",
    "KinematicRun": "kinematic",
    "OdometryResult": "kinematic",
    "inverse_trajectory": "kinematic",
    "odometry": "kinematic",
    "simulate_forward": "kinematic",
}


def __getattr__(name: str) -> Any:
    """The names of :data:`_LAZY`, imported from their module on first use (PEP 562)."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(f"{__name__}.{_LAZY[name]}"), name)
    globals()[name] = value
    return value
