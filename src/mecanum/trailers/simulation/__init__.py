"""Simulation of robot–trailer systems: the kinematic trailer run and the towing dynamic run.

:func:`~mecanum.trailers.simulation.kinematic.integrate_trailer` drives a model with known
wheel rates; :func:`~mecanum.trailers.simulation.towing.integrate_towing` integrates its
dynamics. Both return an :class:`ArticulatedRun` (:class:`TrailerRun`, :class:`TowingRun`).
The public entrances are :func:`mecanum.trailers.simulate_trailer` and
:func:`mecanum.trailers.simulate_towing`.
"""

from __future__ import annotations

from mecanum.trailers.simulation.kinematic import RateFunction, integrate_trailer
from mecanum.trailers.simulation.results import ArticulatedRun, TowingRun, TrailerRun
from mecanum.trailers.simulation.towing import TimeFunction, integrate_towing
from mecanum.trailers.simulation.towing_outputs import CONSTRAINT_DRIFT_LIMIT

__all__ = [
    "CONSTRAINT_DRIFT_LIMIT",
    "ArticulatedRun",
    "RateFunction",
    "TimeFunction",
    "TowingRun",
    "TrailerRun",
    "integrate_towing",
    "integrate_trailer",
]
