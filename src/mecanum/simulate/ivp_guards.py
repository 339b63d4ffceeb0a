"""The integrator's guards, where the runs of :mod:`mecanum.simulate` find them.

Defined in :mod:`mecanum.integrate.guards`; this module keeps their names importable here.
"""

from __future__ import annotations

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
