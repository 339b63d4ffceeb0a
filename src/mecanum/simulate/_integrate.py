"""The time grid of outputs, the tolerances of a run, and the thin ``integrate`` of older callers.

The integrators themselves (scipy's DOP853 and the thesis' fixed-step RK4), their
events and their guards live in :mod:`mecanum.simulate.ivp`, loaded by the functions here
that integrate: a compiled fixed-step run needs only the limits
(:mod:`mecanum.integrate.limits`).
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.errors import ConfigError, ShapeError
from mecanum.integrate.limits import (
    DIVERGENCE_RATE,
    STALL_EVALUATIONS,
    STALL_FRACTION,
    STEP_SLACK,
)

__all__ = [
    "ATOL_FRACTION",
    "DEFAULT_RTOL",
    "DIVERGENCE_RATE",
    "MAX_OUTPUT_ROWS",
    "MAX_RK4_STEPS",
    "STALL_EVALUATIONS",
    "STALL_FRACTION",
    "STEP_SLACK",
    "guard_inputs",
    "initial_angles",
    "integrate",
    "output_times",
    "run_guards",
]

#: Default relative tolerance of the adaptive integrator. DOP853 at 1e-12 keeps the
#: global error of smooth runs below the promised 1e-9 relative with margin.
DEFAULT_RTOL = 1e-12
#: Absolute tolerances are this fraction of rtol times each component's scale, so that
#: tiny SI values (a 20 mm robot moves micro-metres) are still resolved relatively.
ATOL_FRACTION = 1e-3
#: Largest number of output rows a run may ask for.
MAX_OUTPUT_ROWS = 10_000_000
#: Largest number of fixed RK4 steps a run may take ((t_end − t_start)/step): the cost of a
#: run is bounded like its output (a step of 1e-9 s over 10 s would run for hours).
MAX_RK4_STEPS = 10_000_000


def run_guards(rates=None) -> tuple:
    """The guards of a simulation run: stalls, inputs after the start, finite y' and rows,
    and (with ``rates``, the components of y' that are wheel rates) divergence."""
    from mecanum.integrate.guards import Divergence, FiniteDerivative, InputsAfterStart, Stall

    guards = (Stall(), InputsAfterStart(), FiniteDerivative())
    return guards if rates is None else (*guards, Divergence(rates))


def guard_inputs(rhs, t0: float, t_end: float | None = None):
    """``rhs`` with its input failures after ``t0`` and (with ``t_end``) a stall as errors.

    The checks of :class:`~mecanum.simulate.ivp.InputsAfterStart` and
    :class:`~mecanum.simulate.ivp.Stall`, for a driver of its own (the trailer runs').
    """
    from mecanum.integrate.guards import InputsAfterStart, Stall, guarded

    if t_end is None:
        return guarded(rhs, (InputsAfterStart(),), t0, t0)
    return guarded(rhs, (Stall(), InputsAfterStart()), t0, t_end)


def output_times(t_start: float, t_end: float, dt: float) -> np.ndarray:
    """Rows at t_start, t_start + dt, …, with t_end always the last row.

    Raises
    ------
    ConfigError
        For non-finite values, ``dt <= 0``, ``t_end <= t_start`` or too many rows.

    Examples
    --------
    >>> output_times(0.0, 1.0, 0.4)
    array([0. , 0.4, 0.8, 1. ])
    """
    problems = []
    for key, v in (("t_start", t_start), ("t_end", t_end), ("dt", dt)):
        if not math.isfinite(v):
            problems.append(f"{key} must be finite, got {v}")
    if problems:
        raise ConfigError(problems=problems)
    if not dt > 0:
        raise ConfigError(f"dt must be > 0 s, got {dt}")
    if not t_end > t_start:
        raise ConfigError(f"t_end ({t_end} s) must be after t_start ({t_start} s)")
    span = t_end - t_start
    k = math.floor(span / dt * (1 + 1e-12))
    if k + 2 > MAX_OUTPUT_ROWS:
        raise ConfigError(
            f"(t_end - t_start)/dt = {span / dt:.4g} rows exceed the limit of "
            f"{MAX_OUTPUT_ROWS}; choose a larger dt"
        )
    t = t_start + dt * np.arange(k + 1)
    if t_end - t[-1] > 1e-9 * max(dt, abs(t_end)):
        t = np.append(t, t_end)
    else:
        t[-1] = t_end
    return t


def integrate(
    rhs,
    y0: np.ndarray,
    t: np.ndarray,
    *,
    method: str,
    step: float | None,
    rtol: float,
    atol: np.ndarray,
    rates=None,
) -> tuple[np.ndarray, dict]:
    """Integrate y' = rhs(t, y) and return y at the times t, shape (N, m), and the record.

    :func:`mecanum.simulate.ivp.solve` with the method named by ``method`` and
    :func:`run_guards`: ``rates`` (a slice or index array) names the components of y'
    that are wheel rates, one above :data:`DIVERGENCE_RATE` stops the run at once as
    diverging, instead of letting the adaptive integrator shrink its step towards the
    singularity.
    """
    from mecanum.integrate.ivp import solve, solver_for

    solver = solver_for(method, step=step, rtol=rtol, atol=atol)
    sol = solve(rhs, y0, t, solver=solver, guards=run_guards(rates))
    return sol.y, sol.info


def initial_angles(n: int, initial_wheel_angles) -> np.ndarray:
    if initial_wheel_angles is None:
        return np.zeros(n)
    phi0 = np.asarray(initial_wheel_angles, dtype=float)
    if phi0.shape != (n,):
        raise ShapeError(f"initial_wheel_angles must have shape ({n},), got {phi0.shape}")
    return phi0
