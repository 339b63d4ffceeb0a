"""Feedforward gains from the model, checked by driving the dynamic model with them."""

from __future__ import annotations

import numpy as np
import pytest
from convert_support import asymmetric_mecanum

from mecanum.convert import feedforward_gains
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError
from mecanum.geometry import preset
from mecanum.motor import DriveFriction


@pytest.mark.parametrize("robot", [preset("competition"), preset("thesis"), asymmetric_mecanum()])
@pytest.mark.parametrize(
    ("direction", "gain"), [((1.0, 0, 0), "kA"), ((0, 1.0, 0), "kA_strafe"),
                            ((0, 0, 1.0), "kA_turn")])  # fmt: skip
def test_voltages_from_the_gains_give_the_acceleration(robot, direction, gain):
    """U = kV v + kA a per wheel, from rest and at speed, gives exactly ν̇ in the model
    (no Coriolis terms in pure translation from rest / on the spot at ν = 0)."""
    g = feedforward_gains(robot)
    dyn = DynamicModel(robot)
    nu_dot = np.array(direction) * 0.7
    radius = np.array([w.radius for w in robot.wheels])
    a_surface = radius * dyn.kinematics.inverse_acceleration(nu_dot)
    for speed in (0.0, 0.4):
        nu = np.array(direction) * speed
        v_surface = radius * dyn.kinematics.inverse(nu)
        volts = g.kV * v_surface + getattr(g, gain) * a_surface
        torques = [robot.motor_of(i).wheel_torque(volts[i], v_surface[i] / radius[i])
                   for i in range(robot.n_wheels)]  # fmt: skip
        got = dyn.acceleration(nu, torques)
        if speed == 0.0 or direction[2] == 0.0:
            np.testing.assert_allclose(got, nu_dot, atol=1e-12 * np.abs(nu_dot).max() * 10)


def test_kv_times_free_speed_is_the_nominal_voltage():
    g = feedforward_gains(preset("competition"))
    np.testing.assert_allclose(g.kV * g.free_speed, 12.0, rtol=1e-14)
    # NEO at 12:1 on 6 in wheels: 5676 rpm free at 1.8 A is 604.8 rad/s at 0 A
    assert g.free_speed[0] == pytest.approx(604.76 / 12 * 0.0762, rel=1e-4)


def test_ks_from_coulomb_friction():
    robot = preset("competition")
    g = feedforward_gains(robot, DriveFriction(coulomb=0.3))
    m = robot.motor
    assert g.kS[0] == pytest.approx(0.3 * m.resistance / (m.gear_ratio * m.torque_constant))
    assert feedforward_gains(robot).kS[0] == 0.0


def test_needs_motors_and_body():
    import dataclasses

    with pytest.raises(ConfigError, match="need a motor for every wheel"):
        feedforward_gains(dataclasses.replace(preset("competition"), motor=None))
    with pytest.raises(ConfigError, match="add \\[body\\]"):
        feedforward_gains(dataclasses.replace(preset("competition"), body=None))
