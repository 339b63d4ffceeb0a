"""Shared fixtures: the robots most tests use.

Tolerances live in each test module beside the reason that sizes them; hypothesis
settings are given per test (``derandomize=True`` so every run draws the same cases,
``deadline=None`` because timings never decide a test).
"""

from __future__ import annotations

import pytest

from mecanum.geometry import RobotSpec, preset
from mecanum.kinematics import KinematicModel


@pytest.fixture(scope="session")
def thesis() -> RobotSpec:
    """Thesis §2.2 simulation robot: l = 0.1 m, d = 0.05 m, R = 0.01 m, δ = (45, −45, −45, 45)°."""
    return preset("thesis")


@pytest.fixture(scope="session")
def thesis_model(thesis) -> KinematicModel:
    return KinematicModel(thesis)
