"""Articulated planar mechanisms: a robot towing a trailer on a rod (re-exports).

The model lives in :mod:`mecanum.trailers` (mechanism, equations, solvability, descriptions,
simulation); this module keeps its names importable from where they were.
"""

from __future__ import annotations

from mecanum.trailers.articulated_model import ArticulatedModel, simulate_trailer
from mecanum.trailers.equations import GENERIC_SAMPLES, GENERIC_SEED, RANK_TOLERANCE
from mecanum.trailers.mechanism import PlanarMechanism, RigidBody, WheelMount
from mecanum.trailers.simulation.kinematic import RateFunction
from mecanum.trailers.simulation.results import ArticulatedRun, TrailerRun
from mecanum.trailers.solvability import (
    LINE_MATCH,
    NEAR_SINGULAR_CONDITION,
    ROOT_MATCH,
    SCAN_LINES,
    SCAN_SAMPLES,
    SINGULAR_CONDITION,
    KnownSetAnalysis,
)
from mecanum.trailers.spec import TrailerSpec, scenario_of

__all__ = [
    "GENERIC_SAMPLES",
    "GENERIC_SEED",
    "LINE_MATCH",
    "NEAR_SINGULAR_CONDITION",
    "RANK_TOLERANCE",
    "ROOT_MATCH",
    "SCAN_LINES",
    "SCAN_SAMPLES",
    "SINGULAR_CONDITION",
    "ArticulatedModel",
    "ArticulatedRun",
    "KnownSetAnalysis",
    "PlanarMechanism",
    "RateFunction",
    "RigidBody",
    "TrailerRun",
    "TrailerSpec",
    "WheelMount",
    "scenario_of",
    "simulate_trailer",
]
