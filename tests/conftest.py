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


@pytest.fixture(scope="session")
def demo_build(tmp_path_factory):
    """``mecanum demo --out PARENT/report`` run once for the session: the report directory.

    The demo takes about 20 s; the tests that read its report (its sections, the browser, the
    files it writes) share this build and must not change it. PARENT holds nothing else.
    """
    from mecanum.cli import main

    out = tmp_path_factory.mktemp("demo-session") / "report"
    assert main(["demo", "--out", str(out)]) == 0
    return out
