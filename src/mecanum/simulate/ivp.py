"""The one integrator layer, where the runs of :mod:`mecanum.simulate` find it.

The driver lives in :mod:`mecanum.integrate` (below :mod:`mecanum.dynamics` in the layers, so
that the printed equations integrate through it too); this module keeps its names
importable from here.
"""

from __future__ import annotations

from mecanum.integrate.ivp import (
    CONSTRAINT_DRIFT_LIMIT,
    DIVERGENCE_RATE,
    RK4,
    STALL_EVALUATIONS,
    STALL_FRACTION,
    STEP_SLACK,
    Adaptive,
    ConstraintDrift,
    Divergence,
    Event,
    EventHit,
    FiniteDerivative,
    Guard,
    InputsAfterStart,
    Solution,
    Stall,
    check_constraint_drift,
    format_state,
    guarded,
    solve,
    solver_for,
)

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
