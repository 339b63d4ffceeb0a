"""The one integrator layer, where the runs of :mod:`mecanum.simulate` find it.

The driver lives in :mod:`mecanum.integrate` (below :mod:`mecanum.dynamics` in the layers, so
that the printed equations integrate through it too); this module keeps every one of its
names importable from here.
"""

from __future__ import annotations

from mecanum.integrate.ivp import *  # noqa: F403 (a re-export: the names of __all__)
from mecanum.integrate.ivp import __all__  # noqa: F401
