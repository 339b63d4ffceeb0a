"""The time grid of outputs and the two integrators every run uses.

``adaptive``: scipy's DOP853 with per-component absolute tolerances; ``rk4``: the
classical fixed-step Runge–Kutta of order four that the thesis used.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.errors import ConfigError, ExpressionError, ShapeError, SimulationError

__all__ = [
    "DEFAULT_RTOL",
    "DIVERGENCE_RATE",
    "MAX_OUTPUT_ROWS",
    "MAX_RK4_STEPS",
    "STALL_EVALUATIONS",
    "guard_inputs",
    "initial_angles",
    "integrate",
    "output_times",
]

#: Default relative tolerance of the adaptive integrator. DOP853 at 1e-12 keeps the
#: global error of smooth runs below the promised 1e-9 relative with margin.
DEFAULT_RTOL = 1e-12
#: Absolute tolerances are this fraction of rtol times each component's scale, so that
#: tiny SI values (a 20 mm robot moves micro-metres) are still resolved relatively.
ATOL_FRACTION = 1e-3
#: Largest number of output rows a run may ask for.
MAX_OUTPUT_ROWS = 10_000_000
#: A wheel rate above this [rad/s] (≈ 10⁶ rpm) means the run has diverged.
DIVERGENCE_RATE = 1e5
#: An output interval up to this much (relative) longer than the RK4 step is one step. Output
#: times k·dt carry a few ulp of t of rounding, which relative to a 1 ms step at t = 10 s
#: is ~2e-12: a tighter slack cut hundreds of 1 ms intervals into two half steps.
STEP_SLACK = 1e-9
#: Largest number of fixed RK4 steps a run may take ((t_end − t_start)/step): the cost of a
#: run is bounded like its output (a step of 1e-9 s over 10 s would run for hours).
MAX_RK4_STEPS = 10_000_000


def _state(y) -> str:
    """A state vector on one line (an error message is one line)."""
    return np.array2string(np.asarray(y, dtype=float), precision=6, max_line_width=10**6)


#: The integrator is stuck when this many derivative evaluations advance the time by less
#: than :data:`STALL_FRACTION` of the run: a smooth run takes a few thousand evaluations in
#: all; a non-smooth input (|1 − t|^-0.9) or a stiff system makes the adaptive step
#: collapse, and the run would grind on for hours instead of stopping within seconds.
STALL_EVALUATIONS = 50_000
STALL_FRACTION = 1e-8


def guard_inputs(rhs, t0: float, t_end: float | None = None):
    """``rhs`` with its input failures after ``t0`` and a stalled integration as errors.

    An input expression that is not finite at the start time is invalid input
    (:class:`~mecanum.errors.ExpressionError`, CLI exit 2). One that becomes non-finite
    at a time the integrator reaches later (``1/(1 - t)`` through t = 1, between two
    output times) stops the run: :class:`~mecanum.errors.SimulationError` (exit 1)
    with the time and the state reached. With ``t_end``, :data:`STALL_EVALUATIONS`
    evaluations that advance the time by less than :data:`STALL_FRACTION` of the run
    stop it too, with the time and the state where the step collapsed.
    """
    progress = STALL_FRACTION * (t_end - t0) if t_end is not None else None
    mark = [float(t0), 0]  # time reached, evaluations since it was last passed

    def guarded(tt, y, *args):
        if progress is not None:
            if tt > mark[0] + progress:
                mark[0], mark[1] = float(tt), 0
            else:
                mark[1] += 1
                if mark[1] > STALL_EVALUATIONS:
                    raise SimulationError(
                        f"the integrator is stuck at t = {tt:.12g} s: {STALL_EVALUATIONS:,} "
                        f"evaluations advanced the time by less than {progress:.3g} s (an "
                        "input or the motion is not smooth there, or the system is stiff; "
                        f"--method rk4 --step S steps through it) (state {_state(y)})"
                    )
        try:
            return rhs(tt, y, *args)
        except ExpressionError as exc:
            if float(tt) == float(t0):
                raise
            raise SimulationError(
                f"{exc}, reached while integrating (state {_state(y)})"
            ) from None

    return guarded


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
        raise ConfigError(f"(t_end - t_start)/dt = {span / dt:.4g} rows exceed the limit of "
                          f"{MAX_OUTPUT_ROWS}; choose a larger dt")
    t = t_start + dt * np.arange(k + 1)
    if t_end - t[-1] > 1e-9 * max(dt, abs(t_end)):
        t = np.append(t, t_end)
    else:
        t[-1] = t_end
    return t


def integrate(rhs, y0: np.ndarray, t: np.ndarray, *, method: str, step: float | None,
              rtol: float, atol: np.ndarray, rates=None) -> tuple[np.ndarray, dict]:
    """Integrate y' = rhs(t, y) and return y at the times t, shape (N, m).

    ``rates`` (a slice or index array) names the components of y' that are wheel rates:
    one above :data:`DIVERGENCE_RATE` stops the run at once as diverging, instead of
    letting the adaptive integrator shrink its step towards the singularity.
    """
    last = [float(t[0]), y0]
    rhs = guard_inputs(rhs, float(t[0]), float(t[-1]))

    def checked(tt, y):
        last[0], last[1] = float(tt), y
        with np.errstate(all="ignore"):  # a non-finite value is reported just below
            dy = rhs(tt, y)
        if not np.all(np.isfinite(dy)):
            raise SimulationError(
                f"non-finite derivative at t = {tt:.9g} s (state {_state(y)})"
            )
        if rates is not None and np.max(np.abs(dy[rates])) > DIVERGENCE_RATE:
            raise SimulationError(
                f"the run diverges: a wheel rate exceeds {DIVERGENCE_RATE:g} rad/s at "
                f"t = {tt:.9g} s (pose {_state(y[:3])})")
        return dy

    if method == "adaptive":
        from scipy.integrate import solve_ivp  # ~0.2 s to import: only when needed

        if not 0 < rtol < 1:
            raise ConfigError(f"rtol must be in (0, 1), got {rtol}")
        sol = solve_ivp(checked, (t[0], t[-1]), y0, method="DOP853", t_eval=t,
                        rtol=rtol, atol=atol)
        if sol.status != 0:
            raise SimulationError(f"integrator failed at t = {last[0]:.9g} s: {sol.message} "
                                  f"(state {_state(last[1])})")
        return _finite(sol.y.T.copy(), t), {"method": "DOP853", "rtol": rtol,
                                            "atol": atol.tolist(), "nfev": int(sol.nfev)}
    if method == "rk4":
        if step is None or not math.isfinite(step) or not step > 0:
            raise ConfigError(f"method 'rk4' needs a step > 0 s, got {step}")
        out = np.empty((t.size, y0.size))
        out[0] = y = y0.astype(float)
        nfev = 0
        for k in range(t.size - 1):
            span = t[k + 1] - t[k]
            m = max(1, math.ceil(span / step * (1 - STEP_SLACK)))
            h = span / m
            tk = t[k]
            for j in range(m):
                tj = tk + j * h
                with np.errstate(over="ignore", invalid="ignore"):  # reported by checked/_finite
                    k1 = checked(tj, y)
                    k2 = checked(tj + h / 2, y + h / 2 * k1)
                    k3 = checked(tj + h / 2, y + h / 2 * k2)
                    k4 = checked(tj + h, y + h * k3)
                    y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            nfev += 4 * m
            out[k + 1] = y
        return _finite(out, t), {"method": "rk4", "step_s": step, "nfev": nfev}
    raise ConfigError(f"method must be 'adaptive' or 'rk4', got {method!r}")


def _finite(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``y`` (N, m) if every value is finite; else the first row that is not, as an error.

    Every derivative is checked as it is evaluated, but a finite derivative can still
    carry the state past float64's range in one step: no such row is ever returned.
    """
    bad = ~np.all(np.isfinite(y), axis=1)
    if np.any(bad):
        row = int(np.argmax(bad))
        raise SimulationError(
            f"the state became non-finite at t = {t[row]:.9g} s (state {_state(y[row])}; "
            f"last finite state at t = {t[max(row - 1, 0)]:.9g} s: {_state(y[max(row - 1, 0)])})"
        )
    return y


def initial_angles(n: int, initial_wheel_angles) -> np.ndarray:
    if initial_wheel_angles is None:
        return np.zeros(n)
    phi0 = np.asarray(initial_wheel_angles, dtype=float)
    if phi0.shape != (n,):
        raise ShapeError(f"initial_wheel_angles must have shape ({n},), got {phi0.shape}")
    return phi0


