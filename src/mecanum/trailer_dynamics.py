"""Dynamics of a robot towing a passive trailer (re-exports).

The model lives in :mod:`mecanum.trailers` (equations, charts, simulation,
:class:`~mecanum.trailers.towing_model.TowingModel`); this module keeps its names importable
from where they were.
"""

from __future__ import annotations

from mecanum.trailers.charts import CHART_SWITCH_RATIO
from mecanum.trailers.simulation.results import TowingRun
from mecanum.trailers.simulation.towing import TimeFunction
from mecanum.trailers.simulation.towing_outputs import CONSTRAINT_DRIFT_LIMIT
from mecanum.trailers.towing_model import TowingModel, simulate_towing

__all__ = [
    "CHART_SWITCH_RATIO",
    "CONSTRAINT_DRIFT_LIMIT",
    "TimeFunction",
    "TowingModel",
    "TowingRun",
    "simulate_towing",
]
