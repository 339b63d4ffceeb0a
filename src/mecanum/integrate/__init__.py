"""One integrator layer for every model: y' = f(t, y) through output times, events, guards.

The driver :func:`solve` takes the method as a strategy object (:class:`RK4`, the thesis'
fixed-step classical Runge–Kutta; :class:`Adaptive`, scipy's DOP853 and friends); events
(:class:`Event`) stop a run and guards (:class:`Divergence`, :class:`FiniteDerivative`,
:class:`InputsAfterStart`, :class:`Stall`, :class:`ConstraintDrift`) fail it loudly with
the time and the state. Kinematic, dynamic, printed-equation, trailer, towing and
verification runs all integrate through it (``docs/architecture.md``).

The layer imports numpy, scipy (inside :class:`Adaptive` runs) and :mod:`mecanum.errors`
only, so that every model above the core can use it — the equations of
:mod:`mecanum.dynamics` as well as the runs of :mod:`mecanum.simulate`, which re-exports it
as :mod:`mecanum.simulate.ivp`.

The names of :mod:`mecanum.integrate.ivp` are loaded from there on first use, so that
importing :mod:`mecanum.integrate.limits` (the limits and the step check that a compiled
fixed-step run needs) loads neither the driver nor the guards.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names of ivp's __all__, for type checkers and editors
    from mecanum.integrate.ivp import *  # noqa: F403


def __getattr__(name: str) -> Any:
    # ivp's names, and its __all__ as this package's (a star import asks for it): loaded on
    # first use; a private or dunder name is never ivp's, so asking for it loads nothing.
    if name.startswith("_") and name != "__all__":
        raise AttributeError(f"module 'mecanum.integrate' has no attribute {name!r}")
    ivp = import_module("mecanum.integrate.ivp")
    if name != "__all__" and name not in ivp.__all__:
        raise AttributeError(f"module 'mecanum.integrate' has no attribute {name!r}")
    value = getattr(ivp, name)
    globals()[name] = value  # found directly from now on
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *import_module("mecanum.integrate.ivp").__all__})
