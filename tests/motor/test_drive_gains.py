"""The drive law τ = a U − c φ̇ − τ_f(φ̇) (mecanum.motor.DriveGains) against MotorSpec."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mecanum.errors import ConfigError
from mecanum.geometry import preset
from mecanum.motor import MAXON_DCX16S, DriveFriction, DriveGains
from mecanum.verify.compare import drive_torques

#: Two orders of the same products and sums: round-off.
ROUND_OFF = dict(rtol=1e-12, atol=1e-18)
GEARED = dataclasses.replace(MAXON_DCX16S, gear_ratio=3.0, efficiency=0.8)


def test_gains_are_the_motor_wheel_torque():
    """a U − c φ̇ equals η N (C_u U − C_v N φ̇) of MotorSpec.wheel_torque."""
    motors = [MAXON_DCX16S, GEARED]
    g = DriveGains.of_motors(motors)
    u, r = np.array([[6.0, -2.0], [1.5, 4.0]]), np.array([[100.0, -30.0], [0.0, 250.0]])
    expected = np.stack([m.wheel_torque(u[:, i], r[:, i]) for i, m in enumerate(motors)], axis=1)
    np.testing.assert_allclose(g.torque(u, r), expected, **ROUND_OFF)
    m = GEARED
    assert g.a[1] == m.efficiency * m.gear_ratio * m.torque_constant_per_volt
    assert g.c[1] == m.efficiency * m.gear_ratio**2 * m.speed_constant


def test_friction_is_subtracted():
    f = DriveFriction(coulomb=0.01, viscous=1e-4)
    g = DriveGains.of_motors([GEARED] * 2, friction=f)
    r = np.array([-50.0, 20.0])
    free = DriveGains.of_motors([GEARED] * 2).torque([3.0, 3.0], r)
    np.testing.assert_allclose(g.torque([3.0, 3.0], r), free - f.torque(r), **ROUND_OFF)


def test_of_a_robot_and_the_verification_agree():
    robot = preset("thesis")
    g = DriveGains.of(robot)
    u, r = np.array([1.0, 2.0, 3.0, 4.0]), np.array([10.0, 0.0, -5.0, 1.0])
    np.testing.assert_array_equal(drive_torques(robot, u, r), g.torque(u, r))


def test_a_wheel_without_motor_is_named():
    robot = dataclasses.replace(preset("thesis"), motor=None)
    with pytest.raises(ConfigError, match="needs a motor for every wheel"):
        DriveGains.of(robot)
