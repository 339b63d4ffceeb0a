"""desaturate and the wheel accelerations both ways (API-drive.md), with WPILib's cases ported.

WPILib's MecanumDriveWheelSpeeds.desaturate and MecanumDriveKinematics accelerations tests,
rewritten for mecanum's names: rates are wheel rates φ̇ [rad/s] (R = 1 m turns WPILib's
surface speeds into rates without a factor), and the test robot of WPILib's kinematics
tests, wheels at (±12, ±12) length units, becomes the same square with R = 1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.errors import ConfigError, ShapeError, SingularConfigurationError
from mecanum.geometry import mecanum_robot, preset
from mecanum.kinematics import KinematicModel, desaturate

#: Exact algebra in float64 (a few operations on numbers of order 10–100).
EXACT = 1e-12


@pytest.fixture(scope="module")
def square():
    """WPILib's kinematics test robot: wheels at (±12, ±12), R = 1, the thesis rollers."""
    return KinematicModel(mecanum_robot(l1=12, l2=12, d1=12, d2=12, radius=1.0))


# -- desaturate ----------------------------------------------------------------------------


def test_desaturate_scales_the_fastest_wheel_to_the_limit():
    """WPILib: speeds (5, 6, 4, 7) desaturated to 5.5 all scale by 5.5/7."""
    got = desaturate([5.0, 6.0, 4.0, 7.0], 5.5)
    k = 5.5 / 7.0
    np.testing.assert_allclose(got, [5 * k, 6 * k, 4 * k, 7 * k], rtol=EXACT)
    assert got[3] == 5.5


def test_desaturate_keeps_signs_and_uses_the_largest_magnitude():
    """WPILib: (-5, 6, 4, -7) to 5.5: the negative wheel sets the factor, signs stay."""
    got = desaturate([-5.0, 6.0, 4.0, -7.0], 5.5)
    k = 5.5 / 7.0
    np.testing.assert_allclose(got, [-5 * k, 6 * k, 4 * k, -7 * k], rtol=EXACT)


def test_desaturate_leaves_rates_within_the_limit_untouched():
    rates = np.array([1.0, -2.0, 0.5, 2.0])
    got = desaturate(rates, 2.0)  # exactly at the limit: unchanged
    assert np.array_equal(got, rates)
    assert got is not rates


def test_desaturate_never_modifies_its_input():
    rates = np.array([10.0, -20.0, 5.0, 0.0])
    before = rates.copy()
    desaturate(rates, 1.0)
    assert np.array_equal(rates, before)


def test_desaturate_with_a_limit_per_wheel():
    """The largest ratio |rate_i| / max_i becomes 1, the others keep their proportion."""
    got = desaturate([4.0, 3.0, -1.0], [2.0, 6.0, 1.0])  # ratios 2, 0.5, 1 → factor 1/2
    np.testing.assert_allclose(got, [2.0, 1.5, -0.5], rtol=EXACT)
    assert np.max(np.abs(got) / [2.0, 6.0, 1.0]) == pytest.approx(1.0, abs=EXACT)


def test_desaturate_batches_row_by_row():
    rates = np.array([[5.0, 6.0, 4.0, 7.0], [1.0, 1.0, 1.0, 1.0]])
    got = desaturate(rates, 5.5)
    np.testing.assert_allclose(got[0], desaturate(rates[0], 5.5), rtol=0)
    assert np.array_equal(got[1], rates[1])


def test_desaturated_rates_drive_in_the_same_direction(square):
    """Scaling all wheels by one factor scales the twist by it: the path is kept."""
    twist = np.array([3.0, -2.0, 0.4])
    rates = square.inverse(twist)
    got = square.least_squares(desaturate(rates, 2.0)).twist_body
    np.testing.assert_allclose(got, twist * 2.0 / np.abs(rates).max(), rtol=EXACT)


@pytest.mark.parametrize("limit", [0.0, -1.0, math.inf, math.nan, [1.0, 2.0]])
def test_desaturate_refuses_bad_limits(limit):
    with pytest.raises(ConfigError, match="max_rate"):
        desaturate([1.0, 2.0, 3.0, 4.0], limit)


def test_desaturate_refuses_a_scalar():
    with pytest.raises(ShapeError):
        desaturate(3.0, 1.0)


# -- accelerations: WPILib's cases ---------------------------------------------------------


def test_straight_line_inverse_accelerations(square):
    """WPILib: ChassisAccelerations(5, 0, 0) → every wheel 5."""
    np.testing.assert_allclose(square.inverse_acceleration([5.0, 0.0, 0.0]), [5.0] * 4,
                               rtol=EXACT)  # fmt: skip


def test_straight_line_forward_accelerations(square):
    """WPILib: wheel accelerations (3.536, 3.536, 3.536, 3.536) → (3.536, 0, 0)."""
    a = 3.536
    np.testing.assert_allclose(square.forward_acceleration([a] * 4), [a, 0.0, 0.0],
                               rtol=EXACT, atol=EXACT)  # fmt: skip


def test_strafe_inverse_accelerations(square):
    """WPILib: ChassisAccelerations(0, 4, 0) → (−4, 4, 4, −4)."""
    np.testing.assert_allclose(square.inverse_acceleration([0.0, 4.0, 0.0]), [-4, 4, 4, -4],
                               rtol=EXACT)  # fmt: skip


def test_strafe_forward_accelerations(square):
    """WPILib: (−2.828, 2.828, 2.828, −2.828) → (0, 2.828, 0)."""
    a = 2.828427
    got = square.forward_acceleration([-a, a, a, -a])
    np.testing.assert_allclose(got, [0.0, a, 0.0], rtol=EXACT, atol=EXACT)


def test_rotation_inverse_accelerations(square):
    """WPILib: ChassisAccelerations(0, 0, 2π) → ∓ 2π·24 = ∓150.796 per wheel."""
    w = 2 * math.pi
    got = square.inverse_acceleration([0.0, 0.0, w])
    np.testing.assert_allclose(got, np.array([-1, 1, -1, 1]) * 24 * w, rtol=EXACT)
    assert got[1] == pytest.approx(150.79645, abs=1e-5)


def test_rotation_forward_accelerations(square):
    """WPILib: (−150.796, 150.796, −150.796, 150.796) → ω̇ = 2π."""
    a = 24 * 2 * math.pi
    got = square.forward_acceleration([-a, a, -a, a])
    np.testing.assert_allclose(got, [0.0, 0.0, 2 * math.pi], rtol=EXACT, atol=EXACT)


def test_mixed_translation_rotation_accelerations_round_trip(square):
    """WPILib: ChassisAccelerations(2, 3, 1) ↔ (−25, 29, −19, 23)."""
    rates = square.inverse_acceleration([2.0, 3.0, 1.0])
    np.testing.assert_allclose(rates, [-25.0, 29.0, -19.0, 23.0], rtol=EXACT)
    np.testing.assert_allclose(square.forward_acceleration(rates), [2.0, 3.0, 1.0], rtol=EXACT)


def test_off_centre_rotation_accelerations():
    """WPILib's off-centre case: G moved to the front-left wheel, ω̇ = 2π."""
    model = KinematicModel(mecanum_robot(l1=0, l2=24, d1=0.0001, d2=23.9999, radius=1.0))
    # G 1e-4 beside wheel 1 (a robot file may not put G on a wheel's centre). WPILib's
    # rows: −(x+y), x−y, x−y, −(x+y) times ω̇ with each wheel's own (x, y).
    w = 2 * math.pi
    expected = [-(0 + 0.0001) * w, (0 + 23.9999) * w, (-24 - 0.0001) * w, -(-24 - 23.9999) * w]
    got = model.inverse_acceleration([0.0, 0.0, w])
    np.testing.assert_allclose(got, expected, rtol=EXACT)


# -- accelerations: independent facts ------------------------------------------------------


def test_accelerations_are_the_derivative_of_the_rates():
    """φ̈ is the time derivative of φ̇ = J_B ν along ν(t) (central difference)."""
    model = KinematicModel.of(preset("thesis"))
    nu = lambda t: np.array([np.sin(t), 0.3 * t**2, np.cos(2 * t)])  # noqa: E731
    nu_dot = lambda t: np.array([np.cos(t), 0.6 * t, -2 * np.sin(2 * t)])  # noqa: E731
    t, h = 0.7, 1e-5
    numeric = (model.inverse(nu(t + h)) - model.inverse(nu(t - h))) / (2 * h)
    # central difference: error ~ h² |ν'''| · |J| ~ 1e-10 · 15 / 0.01 (R = 0.01 m)
    np.testing.assert_allclose(model.inverse_acceleration(nu_dot(t)), numeric, atol=1e-6)


def test_forward_acceleration_default_is_all_wheels_unlike_forward():
    """known=None means every wheel here (least squares), the first three in ``forward``."""
    model = KinematicModel.of(preset("thesis"))
    slipping = np.array([1.0, 1.0, 1.0, 2.0])
    ls = model.least_squares(slipping).twist_body
    first3 = model.forward(slipping[:3]).twist_body
    np.testing.assert_allclose(model.forward_acceleration(slipping), ls, rtol=EXACT)
    assert not np.allclose(ls, first3)
    np.testing.assert_allclose(model.forward_acceleration(slipping[:3], known=(0, 1, 2)),
                               first3, rtol=EXACT)  # fmt: skip


def test_accelerations_batch_and_never_modify_inputs():
    model = KinematicModel.of(preset("kiwi"))
    nu_dot = np.random.default_rng(3).normal(size=(5, 2, 3))
    before = nu_dot.copy()
    rates = model.inverse_acceleration(nu_dot)
    assert rates.shape == (5, 2, 3)
    np.testing.assert_allclose(model.forward_acceleration(rates), nu_dot, rtol=1e-11, atol=EXACT)
    assert np.array_equal(nu_dot, before)


def test_forward_acceleration_with_too_few_wheels_is_singular():
    model = KinematicModel.of(preset("thesis"))
    with pytest.raises(SingularConfigurationError, match="at least 3"):
        model.forward_acceleration([1.0, 2.0], known=(0, 1))
    with pytest.raises(ShapeError):
        model.forward_acceleration([1.0, 2.0, 3.0])
