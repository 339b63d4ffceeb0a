"""Wheel friction as a term of the dynamic model: closed form, energy, the verification's drive."""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.motor import DriveFriction
from mecanum.simulate import simulate_dynamics
from mecanum.verify.compare import simulate_voltage_drive

#: Closed forms through the default adaptive integrator (rtol 1e-12): its accuracy promise.
INTEGRATOR = dict(rtol=1e-9, atol=1e-12)
#: The power balance is promised to 1e-8 relative (as for runs without friction).
POWER_BALANCE = 1e-8
#: RK4 at 4 substeps of 10 ms against the adaptive run: error ~ (h/T)⁴ with T ≈ 0.1 s.
RK4_REL = 1e-5

# Thesis robot (§2.2), forward motion: φ̇_i = v/R on every wheel, m_eff = m_G + 4 m_w +
# 4 J_w33/R² = 0.8 + 0.08 + 0.04 = 0.92 kg (as in tests/simulate/test_numerical_failure.py).
R, M_EFF = 0.01, 0.92
TORQUE, VISCOUS = 1e-4, 1e-5


def test_viscous_friction_closed_form():
    """m_eff v̇ = 4 (M − b v/R)/R: v = v_ss (1 − e^(−t/T)), v_ss = M R/b, T = m_eff R²/(4 b)."""
    friction = DriveFriction(viscous=VISCOUS)
    run = simulate_dynamics(
        preset("thesis"), torques=[lambda t: TORQUE] * 4, t_end=5.0, dt=0.5, friction=friction
    )
    v_ss, T = TORQUE * R / VISCOUS, M_EFF * R**2 / (4 * VISCOUS)
    t = run.t
    np.testing.assert_allclose(run.twist_body[:, 0], v_ss * (1 - np.exp(-t / T)), **INTEGRATOR)
    np.testing.assert_allclose(run.pose[:, 0], v_ss * (t - T * (1 - np.exp(-t / T))), **INTEGRATOR)
    # The wheels get τ = M − b φ̇; the drive's work is W = ∫ 4 M φ̇ dt = 4 M x / R.
    np.testing.assert_allclose(run.torques, TORQUE - VISCOUS * run.wheel_rates, rtol=1e-12)
    np.testing.assert_allclose(run.input_work, 4 * TORQUE * run.pose[:, 0] / R, **INTEGRATOR)


def test_friction_dissipates_what_the_drive_puts_in():
    """T − T0 = W − D, D = ∫ τ_f·φ̇ dt > 0, under Coulomb and viscous friction and voltages."""
    robot = preset("nexus100")
    friction = DriveFriction(coulomb=0.02, viscous=0.002)
    volts = [lambda t: 6.0, lambda t: -3.0 + t, lambda t: 4.0, lambda t: 5.0 * np.cos(t)]
    run = simulate_dynamics(robot, voltages=volts, t_end=2.0, dt=0.1, friction=friction)
    assert run.checks["power_balance_error"] < POWER_BALANCE
    balance = run.kinetic_energy - run.kinetic_energy[0] - (run.input_work - run.friction_work)
    assert np.max(np.abs(balance)) < POWER_BALANCE * np.max(run.input_work)
    assert run.friction_work[-1] > 0
    assert "friction_work_J" in run.columns()
    free = simulate_dynamics(robot, voltages=volts, t_end=2.0, dt=0.1)
    assert free.friction_work is None and "friction_work_J" not in free.columns()
    assert run.kinetic_energy[-1] < free.kinetic_energy[-1]


def test_rk4_with_friction_is_the_python_rk4():
    robot = preset("nexus100")
    friction = DriveFriction(coulomb=0.02, viscous=0.002)
    kw = dict(
        voltages=[lambda t: 6.0] * 4, t_end=0.5, dt=0.1, method="rk4", step=1e-3, friction=friction
    )
    a = simulate_dynamics(robot, **kw)
    b = simulate_dynamics(robot, compiled=False, **kw)
    np.testing.assert_array_equal(a.pose, b.pose)
    assert a.solver == b.solver == {"method": "rk4", "step_s": 1e-3, "nfev": 2000}


@pytest.mark.parametrize("friction", [None, DriveFriction(coulomb=0.02, viscous=0.002)])
def test_the_verification_drive_is_the_simulator(friction):
    """compare.simulate_voltage_drive (held samples, RK4) against simulate_dynamics (DOP853)."""
    robot = preset("nexus100")
    volts = np.array([6.0, -3.0, 4.0, 5.0])
    t = np.arange(101) * 0.01
    ours = simulate_voltage_drive(robot, t, np.tile(volts, (t.size, 1)), friction=friction)
    ref = simulate_dynamics(
        robot, voltages=[lambda tt, u=u: u for u in volts], t_end=1.0, dt=0.01, friction=friction
    )
    scale = np.max(np.abs(ref.wheel_rates))
    assert np.max(np.abs(ours.wheel_rates - ref.wheel_rates)) < RK4_REL * scale
    # The works against their final size: the Coulomb term switches within ~1 rad/s of
    # rest, fast at the start, where RK4's relative error is largest.
    work = np.max(ref.input_work)
    assert np.max(np.abs(ours.motor_work - ref.input_work)) < RK4_REL * work
    lost = np.zeros(t.size) if friction is None else ref.friction_work
    assert np.max(np.abs(ours.friction_work - lost)) < RK4_REL * work
