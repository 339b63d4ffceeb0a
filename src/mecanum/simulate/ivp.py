"""The one driver of initial-value problems: y' = f(t, y) through output times, events, guards.

As scipy's ``solve_ivp``, the method is a strategy object (:class:`RK4`, the thesis'
fixed-step classical Runge–Kutta, or :class:`Adaptive`, scipy's DOP853 and friends);
events (:class:`Event`: where a run stops) and guards (where a run fails loudly, with the
time and the state: :class:`Divergence`, :class:`FiniteDerivative`,
:class:`InputsAfterStart`, :class:`Stall`, :class:`ConstraintDrift`) belong to the driver
:func:`solve`, not to each model.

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

from mecanum.errors import ConfigError, ExpressionError, SimulationError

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
    "solve",
]

#: A wheel rate above this [rad/s] (≈ 10⁶ rpm) means the run has diverged.
DIVERGENCE_RATE = 1e5
#: An output interval up to this much (relative) longer than the RK4 step is one step. Output
#: times k·dt carry a few ulp of t of rounding, which relative to a 1 ms step at t = 10 s
#: is ~2e-12: a tighter slack cut hundreds of 1 ms intervals into two half steps.
STEP_SLACK = 1e-9
#: The integrator is stuck when this many derivative evaluations advance the time by less
#: than :data:`STALL_FRACTION` of the run: a smooth run takes a few thousand evaluations in
#: all; a non-smooth input (|1 − t|^-0.9) or a stiff system makes the adaptive step
#: collapse, and the run would grind on for hours instead of stopping within seconds.
STALL_EVALUATIONS = 50_000
STALL_FRACTION = 1e-8
#: Largest relative constraint residual |A q̇| / max Σ|A_ij q̇_j| a run may end with. The
#: speeds come from the null-space basis, so the residual is round-off (~1e-15); a million
#: times that means the constraints no longer hold and the run is not the model's.
CONSTRAINT_DRIFT_LIMIT = 1e-9


def format_state(y) -> str:
    """A state vector on one line (an error message is one line).

    >>> format_state([1.0, 2.5e-7])
    '[1.0e+00 2.5e-07]'
    """
    return np.array2string(np.asarray(y, dtype=float), precision=6, max_line_width=10**6)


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
        step = self.step
        if step is None or not math.isfinite(step) or not step > 0:
            raise ConfigError(f"method 'rk4' needs a step > 0 s, got {step}")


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


# --- guards -------------------------------------------------------------------------------


class Guard:
    """A check of the driver: before and after each derivative evaluation, and on the rows.

    Subclasses override any of :meth:`before`, :meth:`after` and :meth:`rows` (raising
    :class:`~mecanum.errors.SimulationError` with ``t``, ``state`` and ``kind``), and
    :meth:`arm` if they keep state during a run.
    """

    def arm(self, t0: float, t_end: float) -> Guard:
        """The guard for one run from ``t0`` to ``t_end`` (a fresh one if it keeps state)."""
        return self

    def before(self, t: float, y: np.ndarray) -> None:
        """Called before each evaluation of the right-hand side."""

    def after(self, t: float, y: np.ndarray, dy: np.ndarray) -> None:
        """Called with each derivative y' = dy at (t, y)."""

    def rows(self, t: np.ndarray, y: np.ndarray) -> None:
        """Called with the rows a run returns."""


@dataclass(frozen=True)
class FiniteDerivative(Guard):
    """Every y' must be finite, and no non-finite row is ever returned.

    A finite derivative can still carry the state past float64's range in one step: the
    rows are checked too. Floating-point warnings of the right-hand side are silenced,
    as its non-finite results are reported here.
    """

    def after(self, t, y, dy) -> None:
        if not np.all(np.isfinite(dy)):
            raise SimulationError(
                f"non-finite derivative at t = {t:.9g} s (state {format_state(y)})",
                t=t,
                state=np.array(y, dtype=float),
                kind="non-finite",
            )

    def rows(self, t, y) -> None:
        bad = ~np.all(np.isfinite(y), axis=1)
        if np.any(bad):
            row = int(np.argmax(bad))
            last = max(row - 1, 0)
            raise SimulationError(
                f"the state became non-finite at t = {t[row]:.9g} s (state "
                f"{format_state(y[row])}; last finite state at t = {t[last]:.9g} s: "
                f"{format_state(y[last])})",
                t=t[row],
                state=np.array(y[row], dtype=float),
                kind="non-finite",
            )


@dataclass(frozen=True)
class Divergence(Guard):
    """A wheel-rate component of y' above ``limit`` [rad/s] stops the run as diverging.

    Without it the adaptive integrator would shrink its step towards the singularity.

    Parameters
    ----------
    index : slice or int array
        The components of y' that are wheel rates.
    limit : float, default :data:`DIVERGENCE_RATE`
    """

    index: slice | np.ndarray | Sequence[int]
    limit: float = DIVERGENCE_RATE

    def after(self, t, y, dy) -> None:
        if np.max(np.abs(dy[self.index])) > self.limit:
            raise SimulationError(
                f"the run diverges: a wheel rate exceeds {self.limit:g} rad/s at "
                f"t = {t:.9g} s (pose {format_state(y[:3])})",
                t=t,
                state=np.array(y, dtype=float),
                kind="diverged",
            )


@dataclass(frozen=True)
class InputsAfterStart(Guard):
    """An input that turns non-finite after the start stops the run (exit 1).

    At the start time it stays an :class:`~mecanum.errors.ExpressionError` (invalid input,
    exit 2); later (``1/(1 - t)`` through t = 1, between two output times) it becomes a
    :class:`~mecanum.errors.SimulationError` with the time and the state reached.
    """

    def arm(self, t0, t_end) -> Guard:
        return _InputsArmed(float(t0))


@dataclass(frozen=True)
class _InputsArmed(Guard):
    t0: float


@dataclass(frozen=True)
class Stall(Guard):
    """``evaluations`` evaluations advancing the time by less than ``fraction`` of the run fail.

    Parameters
    ----------
    evaluations : int, default :data:`STALL_EVALUATIONS`
    fraction : float, default :data:`STALL_FRACTION`
    """

    evaluations: int = STALL_EVALUATIONS
    fraction: float = STALL_FRACTION

    def arm(self, t0, t_end) -> Guard:
        return _StallArmed(self.evaluations, self.fraction * (t_end - t0), float(t0))


class _StallArmed(Guard):
    def __init__(self, evaluations: int, progress: float, t0: float) -> None:
        self.evaluations, self.progress = evaluations, progress
        self.mark, self.count = t0, 0  # time reached, evaluations since it was last passed

    def before(self, t, y) -> None:
        if t > self.mark + self.progress:
            self.mark, self.count = float(t), 0
            return
        self.count += 1
        if self.count > self.evaluations:
            raise SimulationError(
                f"the integrator is stuck at t = {t:.12g} s: {self.evaluations:,} "
                f"evaluations advanced the time by less than {self.progress:.3g} s (an "
                "input or the motion is not smooth there, or the system is stiff; "
                f"--method rk4 --step S steps through it) (state {format_state(y)})",
                t=t,
                state=np.array(y, dtype=float),
                kind="stalled",
            )


def check_constraint_drift(residual, terms, t, q, limit: float = CONSTRAINT_DRIFT_LIMIT) -> None:
    """Raise if the constraints A(q) q̇ = 0 drift beyond ``limit``, relative.

    Parameters
    ----------
    residual : ndarray (N,)
        max_i |(A q̇)_i| at each row [m/s].
    terms : ndarray (N,)
        max_i Σ_j |A_ij q̇_j|: the size of what cancels [m/s].
    t : ndarray (N,)
        The rows' times [s].
    q : ndarray (N, n)
        The rows' configurations.
    limit : float, default :data:`CONSTRAINT_DRIFT_LIMIT`

    Raises
    ------
    SimulationError
        At the first row whose relative residual exceeds the limit (``kind="drift"``).
    """
    relative = residual / np.maximum(terms, 1e-300)
    relative[terms <= 1e-300] = 0.0  # at rest: nothing to cancel
    if np.any(relative > limit):
        row = int(np.argmax(relative > limit))
        raise SimulationError(
            f"the wheel constraints drift: |A q̇| = {residual[row]:.3g} m/s at t = {t[row]:.9g} s, "
            f"{relative[row]:.3g} of the terms that must cancel (limit "
            f"{limit:g}; state q = "
            f"{np.array2string(q[row], precision=6, max_line_width=10**6)})",
            t=t[row],
            state=np.array(q[row], dtype=float),
            kind="drift",
        )


@dataclass(frozen=True)
class ConstraintDrift(Guard):
    """The relative residual of A(q) q̇ = 0 on the returned rows must stay below ``limit``.

    Parameters
    ----------
    residual : callable (t, y) -> (residual, terms)
        max_i |(A q̇)_i| and max_i Σ_j |A_ij q̇_j| at (t, y) [m/s].
    limit : float, default :data:`CONSTRAINT_DRIFT_LIMIT`
    """

    residual: Callable[[float, np.ndarray], tuple[float, float]]
    limit: float = CONSTRAINT_DRIFT_LIMIT

    def rows(self, t, y) -> None:
        pairs = np.array(
            [self.residual(float(tt), yy) for tt, yy in zip(t, y, strict=True)], dtype=float
        ).reshape(-1, 2)
        check_constraint_drift(pairs[:, 0], pairs[:, 1], t, y, self.limit)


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
    armed = [g.arm(t0, t_end) for g in guards]
    fun = _guarded(rhs, args, armed, t0, y0)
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
    for g in armed:
        g.rows(sol.t, sol.y)
    return sol


def _guarded(rhs, args, armed, t0, y0):
    """``rhs`` with the guards' checks around each evaluation; records the last (t, y)."""
    befores = [g for g in armed if type(g).before is not Guard.before]
    afters = [g for g in armed if type(g).after is not Guard.after]
    inputs = next((g.t0 for g in armed if isinstance(g, _InputsArmed)), None)
    quiet = any(isinstance(g, FiniteDerivative) for g in armed)
    last = [t0, y0]

    def call(tt, y):
        for g in befores:
            g.before(tt, y)
        if inputs is None:
            return rhs(tt, y, *args)
        try:
            return rhs(tt, y, *args)
        except ExpressionError as exc:
            if float(tt) == inputs:
                raise
            raise SimulationError(
                f"{exc}, reached while integrating (state {format_state(y)})",
                t=tt,
                state=np.array(y, dtype=float),
                kind="input",
            ) from None

    def fun(tt, y):
        last[0], last[1] = float(tt), y
        if quiet:
            with np.errstate(all="ignore"):  # a non-finite value is reported just below
                dy = call(tt, y)
        else:
            dy = call(tt, y)
        for g in afters:
            g.after(tt, y, dy)
        return dy

    fun.last = last
    return fun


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
