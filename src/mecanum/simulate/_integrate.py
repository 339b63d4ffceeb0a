"""The time grid of outputs and the two integrators every run uses.

``adaptive``: scipy's DOP853 with per-component absolute tolerances; ``rk4``: the
classical fixed-step Runge–Kutta of order four that the thesis used.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.errors import ConfigError, ShapeError, SimulationError

__all__ = [
    "DEFAULT_RTOL",
    "DIVERGENCE_RATE",
    "MAX_OUTPUT_ROWS",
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
    last = [float(t[0])]

    def checked(tt, y):
        last[0] = float(tt)
        with np.errstate(all="ignore"):  # a non-finite value is reported just below
            dy = rhs(tt, y)
        if not np.all(np.isfinite(dy)):
            raise SimulationError(
                f"non-finite derivative at t = {tt:.9g} s (state {np.array2string(y, precision=6)})"
            )
        if rates is not None and np.max(np.abs(dy[rates])) > DIVERGENCE_RATE:
            raise SimulationError(
                f"the run diverges: a wheel rate exceeds {DIVERGENCE_RATE:g} rad/s at "
                f"t = {tt:.9g} s (pose {np.array2string(y[:3], precision=6)})")
        return dy

    if method == "adaptive":
        from scipy.integrate import solve_ivp  # ~0.2 s to import: only when needed

        if not 0 < rtol < 1:
            raise ConfigError(f"rtol must be in (0, 1), got {rtol}")
        sol = solve_ivp(checked, (t[0], t[-1]), y0, method="DOP853", t_eval=t,
                        rtol=rtol, atol=atol)
        if sol.status != 0:
            raise SimulationError(f"integrator failed at t = {last[0]:.9g} s: {sol.message}")
        return sol.y.T.copy(), {"method": "DOP853", "rtol": rtol, "atol": atol.tolist(),
                                "nfev": int(sol.nfev)}
    if method == "rk4":
        if step is None or not math.isfinite(step) or not step > 0:
            raise ConfigError(f"method 'rk4' needs a step > 0 s, got {step}")
        out = np.empty((t.size, y0.size))
        out[0] = y = y0.astype(float)
        nfev = 0
        for k in range(t.size - 1):
            span = t[k + 1] - t[k]
            m = max(1, math.ceil(span / step * (1 - 1e-12)))
            h = span / m
            tk = t[k]
            for j in range(m):
                tj = tk + j * h
                k1 = checked(tj, y)
                k2 = checked(tj + h / 2, y + h / 2 * k1)
                k3 = checked(tj + h / 2, y + h / 2 * k2)
                k4 = checked(tj + h, y + h * k3)
                y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            nfev += 4 * m
            out[k + 1] = y
        return out, {"method": "rk4", "step_s": step, "nfev": nfev}
    raise ConfigError(f"method must be 'adaptive' or 'rk4', got {method!r}")


def initial_angles(n: int, initial_wheel_angles) -> np.ndarray:
    if initial_wheel_angles is None:
        return np.zeros(n)
    phi0 = np.asarray(initial_wheel_angles, dtype=float)
    if phi0.shape != (n,):
        raise ShapeError(f"initial_wheel_angles must have shape ({n},), got {phi0.shape}")
    return phi0


