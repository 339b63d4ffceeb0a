"""The guards of the integrator layer: checks that stop a run loudly, with its time and state.

Each raises :class:`~mecanum.errors.SimulationError` with ``t``, ``state`` and ``kind`` set:
:class:`Divergence` (``"diverged"``), :class:`FiniteDerivative` (``"non-finite"``),
:class:`InputsAfterStart` (``"input"``), :class:`Stall` (``"stalled"``) and
:class:`ConstraintDrift` (``"drift"``). :func:`mecanum.integrate.solve` applies them
around every evaluation (:func:`guarded`); all are importable from :mod:`mecanum.integrate`
(and :mod:`mecanum.simulate.ivp`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mecanum.errors import ExpressionError, SimulationError
from mecanum.integrate.limits import (
    CONSTRAINT_DRIFT_LIMIT,
    DIVERGENCE_RATE,
    STALL_EVALUATIONS,
    STALL_FRACTION,
)

__all__ = [
    "CONSTRAINT_DRIFT_LIMIT",
    "DIVERGENCE_RATE",
    "STALL_EVALUATIONS",
    "STALL_FRACTION",
    "ConstraintDrift",
    "Divergence",
    "FiniteDerivative",
    "Guard",
    "InputsAfterStart",
    "Stall",
    "check_constraint_drift",
    "format_state",
    "guarded",
]


def format_state(y) -> str:
    """A state vector on one line (an error message is one line).

    >>> format_state([1.0, 2.5e-7])
    '[1.0e+00 2.5e-07]'
    """
    return np.array2string(np.asarray(y, dtype=float), precision=6, max_line_width=10**6)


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


def guarded(rhs, guards: Sequence[Guard], t0: float, t_end: float):
    """``rhs(t, y, *args)`` with the checks of ``guards`` around each evaluation.

    What :func:`solve` integrates; for a driver of its own that needs the same checks.
    The guards run in their order: their ``before`` hooks, the evaluation (an
    :class:`InputsAfterStart` turns a later input failure into a SimulationError), then
    their ``after`` hooks. The callable's ``last`` holds the last (t, y) evaluated.
    """
    armed = [g.arm(float(t0), float(t_end)) for g in guards]
    befores = [g for g in armed if type(g).before is not Guard.before]
    afters = [g for g in armed if type(g).after is not Guard.after]
    inputs = next((g.t0 for g in armed if isinstance(g, _InputsArmed)), None)
    quiet = any(isinstance(g, FiniteDerivative) for g in armed)
    last = [float(t0), None]

    def call(tt, y, args):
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

    def fun(tt, y, *args):
        last[0], last[1] = float(tt), y
        if quiet:
            with np.errstate(all="ignore"):  # a non-finite value is reported just below
                dy = call(tt, y, args)
        else:
            dy = call(tt, y, args)
        for g in afters:
            g.after(tt, y, dy)
        return dy

    fun.last = last
    fun.guards = armed
    return fun
