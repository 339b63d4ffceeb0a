"""The integrator layer's limits, and the check of a fixed step: what a run needs to know
before it integrates, in a module that loads nothing else.

A fixed-step run through the compiled kernel (:mod:`mecanum.simulate.dynamic`) checks its
step and hands :data:`DIVERGENCE_RATE` to the kernel without loading the driver, its methods
and its guards (:mod:`mecanum.integrate.ivp`, :mod:`mecanum.integrate.guards`): loading them,
eleven frozen dataclasses, takes 7 ms of the one-shot ``mecanum simulate``'s start-up on a quiet
2-core machine, 12 ms in its slow phases (``docs/performance.md``). Those modules import
these names, and they stay importable from there and from :mod:`mecanum.integrate`.
"""

from __future__ import annotations

import math

from mecanum.errors import ConfigError

__all__ = [
    "CONSTRAINT_DRIFT_LIMIT",
    "DIVERGENCE_RATE",
    "STALL_EVALUATIONS",
    "STALL_FRACTION",
    "STEP_SLACK",
    "check_step",
]

#: A wheel rate above this [rad/s] (≈ 10⁶ rpm) means the run has diverged.
DIVERGENCE_RATE = 1e5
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
#: An output interval up to this much (relative) longer than the RK4 step is one step. Output
#: times k·dt carry a few ulp of t of rounding, which relative to a 1 ms step at t = 10 s
#: is ~2e-12: a tighter slack cut hundreds of 1 ms intervals into two half steps.
STEP_SLACK = 1e-9


def check_step(step) -> None:
    """Refuse an RK4 step that is missing, not finite or not > 0 (what :class:`RK4` checks).

    Raises
    ------
    ConfigError
        Naming the step received.

    Examples
    --------
    >>> check_step(0.0)
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: method 'rk4' needs a step > 0 s, got 0.0
    """
    if step is None or not math.isfinite(step) or not step > 0:
        raise ConfigError(f"method 'rk4' needs a step > 0 s, got {step}")
