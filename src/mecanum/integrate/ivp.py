"""The one driver of initial-value problems: y' = f(t, y) through output times, events, guards.

As scipy's ``solve_ivp``, the method is a strategy object (:class:`RK4`, the thesis'
fixed-step classical Runge–Kutta, or :class:`Adaptive`, scipy's DOP853 and friends);
events (:class:`Event`: where a run stops) and guards (where a run fails loudly, with the
time and the state: :class:`Divergence`, :class:`FiniteDerivative`,
:class:`InputsAfterStart`, :class:`Stall`, :class:`ConstraintDrift`) belong to the driver
:func:`solve`, not to each model (the guards are defined in :mod:`mecanum.integrate.guards`
and importable from here).

Examples
--------
Exponential decay y' = −y from y(0) = 1, sampled at t = 0, 0.5, 1:

>>> import numpy as np
>>> sol = solve(lambda t, y: -y, np.array([1.0]), np.array([0.0, 0.5, 1.0]), solver=RK4(1e-2))
>>> bool(np.allclose(sol.y[:, 0], np.exp(-sol.t), rtol=1e-9)), sol.info["nfev"]
(True, 400)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from mecanum.errors import ConfigError, SimulationError
from mecanum.integrate.guards import (
    CONSTRAINT_DRIFT_LIMIT,
    DIVERGENCE_RATE,
    STALL_EVALUATIONS,
    STALL_FRACTION,
    ConstraintDrift,
    Divergence,
    FiniteDerivative,
    Guard,
    InputsAfterStart,
    Stall,
    check_constraint_drift,
    format_state,
    guarded,
)
from mecanum.integrate.limits import STEP_SLACK, check_step

__all__ = [
    "CONSTRAINT_DRIFT_LIMIT",
    "DIVERGENCE_RATE",
    "RK4",
    "STALL_EVALUATIONS",
    "STALL_FRACTION",
    "STEP_SLACK",
    "Adaptive",
    "ConstraintDrift",
    "Divergence",
    "Event",
    "EventHit",
    "FiniteDerivative",
    "Guard",
    "InputsAfterStart",
    "Solution",
    "Stall",
    "check_constraint_drift",
    "format_state",
    "guarded",
    "solve",
    "solver_for",
]


# --- methods ------------------------------------------------------------------------------


@dataclass(frozen=True)
class RK4:
    """The classical fixed-step Runge–Kutta method of order four (the thesis' integrator).

    Each output interval [t_k, t_k+1] is split into m = max(1, ⌈span/step·(1 − STEP_SLACK)⌉)
    equal steps h = span/m, and y ← y + h/6 (k1 + 2 k2 + 2 k3 + k4).

    Parameters
    ----------
    step : float
        The largest step [s], > 0.

    Raises
    ------
    ConfigError
        If ``step`` is missing, not finite or not > 0.
    """

    step: float

    def __post_init__(self) -> None:
        check_step(self.step)


@dataclass(frozen=True)
class Adaptive:
    """scipy's ``solve_ivp`` with an adaptive method (default DOP853), sampled at the outputs.

    Parameters
    ----------
    rtol : float
        Relative tolerance, in (0, 1).
    atol : float or ndarray (m,)
        Absolute tolerance, per component of y.
    method : str, default "DOP853"
        A ``solve_ivp`` method name.

    Raises
    ------
    ConfigError
        If ``rtol`` is not in (0, 1).
    """

    rtol: float
    atol: float | np.ndarray
    method: str = "DOP853"

    def __post_init__(self) -> None:
        if not 0 < self.rtol < 1:
            raise ConfigError(f"rtol must be in (0, 1), got {self.rtol}")


def solver_for(method: str, *, step: float | None, rtol: float, atol) -> RK4 | Adaptive:
    """The method of a run by its name: ``"adaptive"`` (DOP853) or ``"rk4"``.

    Raises
    ------
    ConfigError
        For another name, an RK4 step that is not > 0, or an rtol not in (0, 1).

    >>> solver_for("rk4", step=0.01, rtol=1e-9, atol=1e-12)
    RK4(step=0.01)
    """
    if method == "adaptive":
        return Adaptive(rtol, atol)
    if method == "rk4":
        return RK4(step)
    raise ConfigError(f"method must be 'adaptive' or 'rk4', got {method!r}")


# --- events and the result ----------------------------------------------------------------


@dataclass(frozen=True)
class Event:
    """A terminal event: g(t, y) > 0 at the start, the run stops where g first reaches 0.

    Parameters
    ----------
    name : str
        Reported in :attr:`EventHit.name`.
    g : callable (t, y) -> float
    locate : {"interpolate", "step_end"}
        With :class:`RK4`: "interpolate" stops at the linear interpolation of g's zero
        within the step (time and state); "step_end" stops at the end of the step after
        which g <= 0 (the row of an output time that step reaches is kept). With
        :class:`Adaptive` both are root-found on the dense output by ``solve_ivp``.
    """

    name: str
    g: Callable[[float, np.ndarray], float]
    locate: str = "interpolate"

    def __post_init__(self) -> None:
        if self.locate not in ("interpolate", "step_end"):
            raise ConfigError(
                f"event {self.name!r}: locate must be 'interpolate' or 'step_end', "
                f"got {self.locate!r}"
            )


@dataclass(frozen=True)
class EventHit:
    """Where and which event stopped a run: its name, the time t [s] and the state y (m,)."""

    name: str
    t: float
    y: np.ndarray


@dataclass(frozen=True)
class Solution:
    """The outcome of :func:`solve`.

    Attributes
    ----------
    t : ndarray (N,)
        The output times reached: all of ``t_out`` when no event hit, else those up to it.
    y : ndarray (N, m)
        The state at each reached output time, time-major.
    hit : EventHit or None
        The event that stopped the run; the caller decides whether to raise or go on.
    info : dict
        The solver record of the sidecars: ``{"method": "DOP853", "rtol", "atol" (list),
        "nfev"}`` or ``{"method": "rk4", "step_s", "nfev"}``.
    """

    t: np.ndarray
    y: np.ndarray
    hit: EventHit | None
    info: dict = field(default_factory=dict)


# --- the driver ---------------------------------------------------------------------------


def solve(
    rhs,
    y0,
    t_out,
    *,
    solver: RK4 | Adaptive,
    events: Sequence[Event] = (),
    guards: Sequence[Guard] = (),
    args: tuple = (),
    t_start: float | None = None,
) -> Solution:
    """Integrate y' = rhs(t, y, *args) from ``t_out[0]`` through the output times ``t_out``.

    Parameters
    ----------
    rhs : callable (t, y, *args) -> ndarray (m,)
    y0 : ndarray (m,)
        The state at the start, ``t_out[0]`` (or ``t_start``).
    t_out : ndarray (N,)
        Increasing output times [s]; the first is the start (unless ``t_start``).
    solver : RK4 or Adaptive
    events : sequence of Event
        Terminal events; the first to reach zero stops the run (:attr:`Solution.hit`).
        With RK4 the "interpolate" events are checked after each step in their order,
        then the "step_end" ones.
    guards : sequence of guards
        Checks that raise :class:`~mecanum.errors.SimulationError` with ``t``, ``state``
        and ``kind``, applied in their order around each evaluation.
    args : tuple
        Extra arguments of ``rhs``.
    t_start : float, optional
        A start before ``t_out[0]`` that is not an output time (a run going on from an
        event): ``y0`` is then not a row of the solution. (The adaptive method interpolates
        no row at the start: a first step that holds no output needs no dense output.)

    Returns
    -------
    Solution

    Raises
    ------
    SimulationError
        From a guard, or if the adaptive integrator fails (``kind="failed"``).
    """
    t_out = np.asarray(t_out, dtype=float)
    y0 = np.asarray(y0)
    t0 = float(t_out[0]) if t_start is None else float(t_start)
    t_end = float(t_out[-1])
    checked = guarded(rhs, guards, t0, t_end)
    checked.last[1] = y0
    if args:

        def fun(tt, y):
            return checked(tt, y, *args)

        fun.last = checked.last
    else:
        fun = checked
    if isinstance(solver, Adaptive):
        sol = _adaptive(fun, y0, t0, t_out, solver, events)
    elif isinstance(solver, RK4):
        if t_start is None:
            sol = _rk4(fun, y0, t_out, solver, events)
        else:
            sol = _rk4(fun, y0, np.concatenate([[t0], t_out]), solver, events)
            sol = Solution(sol.t[1:], sol.y[1:], sol.hit, sol.info)
    else:
        raise ConfigError(f"solver must be RK4 or Adaptive, got {type(solver).__name__}")
    for g in checked.guards:
        g.rows(sol.t, sol.y)
    return sol


def _adaptive(fun, y0, t0, t_out, solver: Adaptive, events) -> Solution:
    from scipy.integrate import solve_ivp  # ~0.2 s to import: only when needed

    funcs = []
    for ev in events:

        def event(tt, y, g=ev.g):
            return g(tt, y)

        event.terminal = True
        funcs.append(event)
    sol = solve_ivp(
        fun,
        (t0, t_out[-1]),
        y0,
        method=solver.method,
        t_eval=t_out,
        rtol=solver.rtol,
        atol=solver.atol,
        events=funcs or None,
    )
    hit = None
    if sol.status == 1:
        hits = [(float(te[0]), k) for k, te in enumerate(sol.t_events) if te.size]
        te, k = min(hits)
        hit = EventHit(events[k].name, te, sol.y_events[k][0])
    elif sol.status != 0:
        t_last, y_last = fun.last
        raise SimulationError(
            f"integrator failed at t = {t_last:.9g} s: {sol.message} "
            f"(state {format_state(y_last)})",
            t=t_last,
            state=np.array(y_last, dtype=float),
            kind="failed",
        )
    y_rows = np.asarray(sol.y, dtype=float).reshape(y0.size, -1).T.copy()  # [] when none
    info = {
        "method": solver.method,
        "rtol": solver.rtol,
        "atol": np.asarray(solver.atol).tolist(),
        "nfev": int(sol.nfev),
    }
    return Solution(np.asarray(sol.t, dtype=float), y_rows, hit, info)


def _rk4(fun, y0, t_out, solver: RK4, events) -> Solution:
    step = solver.step
    interpolated = [ev for ev in events if ev.locate == "interpolate"]
    at_step_end = [ev for ev in events if ev.locate == "step_end"]
    out = np.empty((t_out.size, y0.size))
    out[0] = y = y0.astype(float)
    g_prev = [ev.g(float(t_out[0]), y) for ev in interpolated]
    nfev, hit, rows = 0, None, t_out.size
    for k in range(t_out.size - 1):
        t_next = t_out[k + 1]
        span = t_next - t_out[k]
        m = max(1, math.ceil(span / step * (1 - STEP_SLACK)))
        h = span / m
        tk = t_out[k]
        for j in range(m):
            tj = tk + j * h
            with np.errstate(over="ignore", invalid="ignore"):  # reported by the guards
                k1 = fun(tj, y)
                k2 = fun(tj + h / 2, y + h / 2 * k1)
                k3 = fun(tj + h / 2, y + h / 2 * k2)
                k4 = fun(tj + h, y + h * k3)
                y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            nfev += 4
            if not events:
                y = y_new
                continue
            t_new = t_next if j == m - 1 else tj + h
            for e, ev in enumerate(interpolated):
                g_new = ev.g(t_new, y_new)
                if g_new <= 0:
                    f = g_prev[e] / (g_prev[e] - g_new)
                    hit = EventHit(ev.name, float(tj + f * h), y + f * (y_new - y))
                    break
                g_prev[e] = g_new
            if hit is not None:
                rows = k + 1
                break
            y = y_new
            ev = next((ev for ev in at_step_end if ev.g(t_new, y) <= 0), None)
            if ev is not None:
                hit = EventHit(ev.name, float(t_new), y)
                if j == m - 1:
                    out[k + 1] = y
                    rows = k + 2
                else:
                    rows = k + 1
                break
        if hit is not None:
            break
        out[k + 1] = y
    if hit is not None:
        t_rows, out = t_out[:rows].copy(), out[:rows].copy()
    else:
        t_rows = t_out
    return Solution(t_rows, out, hit, {"method": "rk4", "step_s": step, "nfev": nfev})
