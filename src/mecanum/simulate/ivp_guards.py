"""The integrator's guards, where the runs of :mod:`mecanum.simulate` find them.

Defined in :mod:`mecanum.integrate.guards`; this module keeps their names importable here.
"""

from __future__ import annotations

from mecanum.integrate.guards import *  # noqa: F403 (a re-export: the names of __all__)
from mecanum.integrate.guards import __all__  # noqa: F401
