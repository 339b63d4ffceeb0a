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
"""

from __future__ import annotations

from mecanum.integrate.ivp import *  # noqa: F403 (the layer's names: ivp's __all__)
from mecanum.integrate.ivp import __all__  # noqa: F401
