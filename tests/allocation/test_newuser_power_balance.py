"""Issue 17, item 2: the allocation's power balance is not an alarm on a steady motion."""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.allocation import allocate
from mecanum.geometry import preset
from mecanum.trajectory import ExpressionTrajectory

#: Simpson's rule on 121 samples of smooth powers: the relative error of W − ΔT stays far
#: below this (round-off ~1e-16 on a steady motion, ~1e-8 on an accelerating one).
QUADRATURE = 1e-6


@pytest.fixture(scope="module")
def circle():
    """A constant-speed circle: the wheels exchange energy, the total work and ΔT are 0."""
    traj = ExpressionTrajectory.from_strings("0.5*cos(t)", "0.5*sin(t)", "0")
    return allocate(preset("thesis"), traj, t=np.linspace(0.0, 6.0, 121))


def test_steady_circle_has_a_round_off_power_balance(circle):
    # The premise: W and ΔT are round-off, the wheels' powers are not.
    assert np.max(np.abs(circle.input_work)) < 1e-12
    assert np.max(np.abs(circle.torques * circle.wheel_rates)) > 1e-3
    assert circle.checks["power_balance_error"] < QUADRATURE


def test_accelerating_motion_still_measures_the_quadrature():
    traj = ExpressionTrajectory.from_strings("0.1*t**2", "0", "0")
    res = allocate(preset("thesis"), traj, t=np.linspace(0.0, 2.0, 41))
    # W = ΔT = ½ m v² (D8): the work is large and the check stays small.
    assert res.input_work[-1] > 1e-3
    assert res.checks["power_balance_error"] < QUADRATURE
