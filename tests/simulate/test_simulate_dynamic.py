"""Dynamic runs: conservation, closed forms, invariances, the compiled kernel, the motor drive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.dynamics.traction import check_traction, static_normal_loads
from mecanum.errors import ConfigError, SimulationError
from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot, preset
from mecanum.motor import MAXON_DCX16S
from mecanum.simulate import simulate_dynamics
from robots import off_centre_robot

#: The power balance is promised to 1e-8 relative (issue: dynamics); the adaptive
#: integrator at its default rtol = 1e-12 stays far below, so 1e-8 is a real bound.
POWER_BALANCE = 1e-8
#: Closed forms evaluated through the default integrator: its accuracy promise.
INTEGRATOR = dict(rtol=1e-9, atol=0.0)
#: Two implementations of the same RK4 arithmetic: round-off only.
SAME_ARITHMETIC = dict(rtol=1e-12, atol=1e-15)


TORQUES = (
    lambda t: 0.1 * np.sin(t),
    lambda t: 0.05 + 0.02 * t,
    lambda t: -0.03 * np.cos(2 * t),
    lambda t: 0.08 + 0 * t,
)


def test_power_balance_off_centre_time_varying_torques():
    run = simulate_dynamics(off_centre_robot(), torques=TORQUES, t_end=10.0, dt=0.01)
    d_ke = run.kinetic_energy - run.kinetic_energy[0]
    scale = np.max(np.abs(run.input_work))
    assert scale > 1e-3  # the run does real work
    assert np.max(np.abs(d_ke - run.input_work)) / scale < POWER_BALANCE
    assert run.checks["power_balance_error"] < POWER_BALANCE


def test_zero_torque_keeps_kinetic_energy():
    run = simulate_dynamics(
        off_centre_robot(),
        torques=[lambda t: 0.0] * 4,
        t_end=10.0,
        dt=0.1,
        initial_velocity_world=(0.3, -0.2, 1.5),
    )
    assert run.kinetic_energy[0] > 0.1
    np.testing.assert_allclose(run.kinetic_energy, run.kinetic_energy[0], rtol=1e-10)
    np.testing.assert_allclose(run.input_work, 0.0, atol=0.0)


def test_equal_torques_uniform_acceleration_closed_form():
    # Issue closed form: x(t) = 2 M t² / (R (m + 4 J_w33 / R²)), y = ψ = 0, m = m_G + 4 m_w.
    robot = preset("thesis")
    M, R = 2e-4, 0.01
    m = robot.body.mass + sum(w.mass for w in robot.wheels)
    J = robot.wheels[0].inertia_axle
    run = simulate_dynamics(robot, torques=[lambda t: M] * 4, t_end=5.0, dt=0.5)
    expected = 2 * M * run.t**2 / (R * (m + 4 * J / R**2))
    np.testing.assert_allclose(run.pose[1:, 0], expected[1:], **INTEGRATOR)
    assert np.max(np.abs(run.pose[:, 1:])) < 1e-12 * expected[-1]


def test_torques_ramp_closed_form_thesis_fig_2_11():
    # M = c t on every wheel: x = 2 c t³ / (3 R (m + 4 J / R²)).
    robot = preset("thesis")
    c, R = 1e-4, 0.01
    m = robot.body.mass + 4 * robot.wheels[0].mass
    J = robot.wheels[0].inertia_axle
    run = simulate_dynamics(robot, torques=[lambda t: c * t] * 4, t_end=4.0, dt=1.0)
    expected = 2 * c * run.t**3 / (3 * R * (m + 4 * J / R**2))
    np.testing.assert_allclose(run.pose[1:, 0], expected[1:], **INTEGRATOR)


def test_rotating_initial_heading_rotates_trajectory():
    robot = off_centre_robot()
    base = simulate_dynamics(robot, torques=TORQUES, t_end=5.0, dt=0.5)
    alpha = 0.7
    turned = simulate_dynamics(
        robot, torques=TORQUES, t_end=5.0, dt=0.5, initial_pose=(0.0, 0.0, alpha)
    )
    c, s = math.cos(alpha), math.sin(alpha)
    xy = base.pose[:, :2] @ np.array([[c, s], [-s, c]])
    scale = np.max(np.abs(base.pose[:, :2]))
    np.testing.assert_allclose(turned.pose[:, :2], xy, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(turned.pose[:, 2], base.pose[:, 2] + alpha, rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        turned.twist_body, base.twist_body, rtol=0, atol=1e-9 * np.max(np.abs(base.twist_body))
    )


def _kernel_arguments(robot, **kw):
    """The arguments simulate_dynamics passes to the RK4 kernel for a run."""
    from mecanum.simulate import _kernels, _kernels_engine

    seen = {}
    original, aot = _kernels.rk4_dynamics, _kernels_engine._module

    def spy(*args):
        seen["args"] = args
        return original(*args)

    _kernels.rk4_dynamics = spy
    _kernels_engine._module = None  # the JIT's route, with or without an ahead-of-time build
    try:
        simulate_dynamics(robot, method="rk4", **kw)
    except SimulationError:  # a diverging run: the kernel ran and said so
        pass
    finally:
        _kernels.rk4_dynamics = original
        _kernels_engine._module = aot
    return seen["args"]


@pytest.mark.parametrize(
    "case",
    ["torques", "voltages", "three_wheels", "diverging"],
)
def test_plain_float_rk4_is_the_compiled_kernel_bit_for_bit(case):
    # The one-shot engine of a short run (mecanum.simulate._plain) repeats the kernel's
    # arithmetic operation for operation: the rows, the status and the step reached agree
    # exactly, not just to round-off.
    from mecanum.simulate import _kernels, _plain

    robot = off_centre_robot()
    if case == "three_wheels":
        from dataclasses import replace

        robot = replace(preset("kiwi"), body=BodySpec(mass=2.0, inertia=0.02))
    kw = {"t_end": 2.0, "dt": 0.1, "step": 1e-3}
    if case == "torques" or case == "three_wheels":
        kw["torques"] = TORQUES[: robot.n_wheels]
    elif case == "diverging":
        kw["torques"] = [parse_expression("exp(8*t)")] * robot.n_wheels
    else:
        robot = preset("thesis")
        kw["voltages"] = [parse_expression(e) for e in ("3*sin(t)", "2", "-1", "0.5*t")]
    args = _kernel_arguments(robot, **kw)
    compiled, plain = _kernels.rk4_dynamics(*args), _plain.rk4_dynamics(*args)
    assert plain[1:] == compiled[1:]
    assert np.array_equal(plain[0], compiled[0])
    assert (compiled[1] != _kernels.OK) == (case == "diverging")


def test_compiled_rk4_equals_python_rk4():
    robot = off_centre_robot()
    fast = simulate_dynamics(robot, torques=TORQUES, t_end=3.0, dt=0.1, method="rk4", step=1e-3)
    slow = simulate_dynamics(
        robot, torques=TORQUES, t_end=3.0, dt=0.1, method="rk4", step=1e-3, compiled=False
    )
    from mecanum.simulate import _kernels_engine

    aot = _kernels_engine.compiled() is not None  # a current build of make install
    assert fast.solver["engine"] == ("ahead-of-time" if aot else "compiled")
    for a, b in (
        (fast.pose, slow.pose),
        (fast.twist_body, slow.twist_body),
        (fast.wheel_angles, slow.wheel_angles),
        (fast.input_work, slow.input_work),
    ):
        np.testing.assert_allclose(a, b, **SAME_ARITHMETIC)


def test_rk4_converges_to_adaptive_at_fourth_order():
    robot = off_centre_robot()
    ref = simulate_dynamics(robot, torques=TORQUES, t_end=2.0, dt=0.5)
    errs = []
    for step in (0.02, 0.01):
        run = simulate_dynamics(robot, torques=TORQUES, t_end=2.0, dt=0.5, method="rk4", step=step)
        errs.append(np.max(np.abs(run.pose - ref.pose)))
    assert 12 < errs[0] / errs[1] < 20  # 2⁴ = 16 for a fourth-order method


def test_constant_voltage_reaches_motor_steady_speed():
    # Symmetric robot, U on all wheels, no friction: m_eff v̇ = (4/R)(C_u U − C_v v/R) gives
    # v(t) = v_ss (1 − exp(−t/T)), v_ss = R C_u U / C_v, T = m_eff R² / (4 C_v).
    robot = preset("thesis")
    U, R = 3.0, 0.01
    cu, cv = MAXON_DCX16S.torque_constant_per_volt, MAXON_DCX16S.speed_constant
    m_eff = robot.body.mass + 4 * robot.wheels[0].mass + 4 * robot.wheels[0].inertia_axle / R**2
    T = m_eff * R**2 / (4 * cv)
    run = simulate_dynamics(robot, voltages=[lambda t: U] * 4, t_end=8 * T, dt=T / 4)
    v_ss = R * cu * U / cv
    expected = v_ss * (1 - np.exp(-run.t / T))
    np.testing.assert_allclose(run.velocity_world[1:, 0], expected[1:], **INTEGRATOR)
    # At steady state the wheels turn at the no-load speed of U and draw no current.
    np.testing.assert_allclose(run.wheel_rates[-1], cu * U / cv * (1 - math.exp(-8)), rtol=1e-9)
    assert np.all(run.currents[-1] < 1e-3 * run.currents[0])


def test_voltage_drive_energy_balance():
    # Electrical energy = mechanical work + copper loss  R_a ∫ Σ I² dt (an ideal motor).
    robot = preset("thesis")
    run = simulate_dynamics(
        robot,
        voltages=[lambda t: 6.0, lambda t: 5.0, lambda t: 4.0, lambda t: 6.0 * np.cos(t)],
        t_end=2.0,
        dt=1e-3,
    )
    ra = MAXON_DCX16S.resistance
    loss = ra * np.trapezoid(np.sum(run.currents**2, axis=1), run.t)
    # trapezoid quadrature of a smooth integrand at dt = 1 ms: relative error ~1e-7
    np.testing.assert_allclose(run.electrical_energy[-1], run.input_work[-1] + loss, rtol=1e-6)


def test_voltage_drive_needs_motor():
    robot = off_centre_robot()
    with pytest.raises(ConfigError, match=r"\[motor\]"):
        simulate_dynamics(robot, voltages=[lambda t: 1.0] * 4, t_end=1.0, dt=0.1)


def test_missing_body_names_keys():
    robot = preset("kiwi")
    with pytest.raises(ConfigError, match=r"\[body\].*mass_kg.*inertia_kg_m2"):
        simulate_dynamics(robot, torques=[lambda t: 0.0] * 3, t_end=1.0, dt=0.1)


def test_exploding_torque_stops_with_time():
    robot = preset("thesis")
    with pytest.raises(SimulationError, match=r"diverges.*t = "):
        simulate_dynamics(
            robot,
            torques=[lambda t: 1e-3 * np.exp(5 * t)] * 4,
            t_end=20.0,
            dt=0.1,
            method="rk4",
            step=1e-3,
        )
    with pytest.raises(SimulationError, match=r"t = "):
        simulate_dynamics(robot, torques=[lambda t: 1e-3 * np.exp(5 * t)] * 4, t_end=20.0, dt=0.1)


def test_columns_follow_the_contract():
    run = simulate_dynamics(preset("thesis"), voltages=[lambda t: 1.0] * 4, t_end=0.1, dt=0.05)
    cols = list(run.columns())
    assert cols[:7] == ["t_s", "x_m", "y_m", "psi_rad", "xdot_m_s", "ydot_m_s", "psidot_rad_s"]
    for fmt in ("phi{}_rad", "phidot{}_rad_s", "M{}_Nm", "U{}_V", "I{}_A", "lambda{}_N"):
        assert [fmt.format(i) for i in range(1, 5)] == [
            c for c in cols if c in {fmt.format(i) for i in range(1, 5)}
        ]
    assert cols[-3:] == ["kinetic_energy_J", "input_work_J", "electrical_energy_J"]


def test_static_loads_symmetric_and_off_centre():
    robot = preset("thesis")
    m = robot.body.mass + 4 * robot.wheels[0].mass
    np.testing.assert_allclose(static_normal_loads(robot, 9.81), m * 9.81 / 4, rtol=1e-14)
    # Three wheels: statically determinate, the loads are the lever rule.
    tri = RobotSpec(
        name="tri", body=BodySpec(mass=1.0, inertia=0.1), wheels=(*preset("kiwi").wheels,)
    )
    loads = static_normal_loads(tri, 10.0)
    pos = np.array([[w.x, w.y] for w in tri.wheels])
    np.testing.assert_allclose(loads.sum(), 10.0, rtol=1e-14)
    np.testing.assert_allclose(loads @ pos, [0.0, 0.0], atol=1e-14)
    # G far outside the wheels: the robot tips.
    tipping = mecanum_robot(
        l1=0.5, l2=-0.4, d1=0.1, d2=0.1, radius=0.05, body=BodySpec(mass=1.0, inertia=0.1)
    )
    with pytest.raises(ConfigError, match="tips over"):
        static_normal_loads(tipping)


def test_traction_flags_where_friction_is_exceeded():
    # Equal torques τ = c t from rest on the symmetric robot: v̇ = 4τ/(R m_eff), φ̈ = v̇/R and
    # λ = (τ − J φ̈)/(R sin 45°) (thesis (4)–(7)), so the wheels slip once
    # c t (1 − 4J/(R² m_eff)) / (R sin 45°) > μ N with N = m g / 4.
    robot = preset("thesis")
    c, R, mu, g = 1e-3, 0.01, 0.2, 9.80665
    m = robot.body.mass + 4 * robot.wheels[0].mass
    J = robot.wheels[0].inertia_axle
    m_eff = m + 4 * J / R**2
    run = simulate_dynamics(robot, torques=[lambda t: c * t] * 4, t_end=4.0, dt=0.01)
    lam = c * run.t * (1 - 4 * J / (R**2 * m_eff)) / (R * math.sin(math.pi / 4))
    np.testing.assert_allclose(
        np.abs(run.traction), lam[:, None] * np.ones(4), rtol=1e-9, atol=1e-12
    )
    t_slip = mu * m * g / 4 * R * math.sin(math.pi / 4) / (c * (1 - 4 * J / (R**2 * m_eff)))
    report = check_traction(robot, run.t, run.traction, friction_coefficient=mu)
    assert 0 < t_slip < 4.0
    assert report.first_slip_time == pytest.approx(run.t[run.t > t_slip][0], abs=1e-12)
    assert not np.any(report.slipping[run.t < t_slip - 1e-9])
