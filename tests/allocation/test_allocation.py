"""Inverse dynamics and allocation: exact dynamics, the thesis' closed form corrected, the voltage
identity, canonical motions, limits and feasibility, time scaling, comparisons, closed loop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mecanum.allocation import (
    FEASIBLE_RTOL,
    ActuatorLimits,
    AllocationModel,
    TimeScaledTrajectory,
    allocate,
    closed_loop,
    compare_allocations,
    inverse_dynamics,
    time_scaling,
)
from mecanum.dynamics.reduced import DynamicModel
from mecanum.dynamics.traction import TractionReport, static_normal_loads
from mecanum.errors import (
    ConfigError,
    DomainError,
    ExpressionError,
    ShapeError,
    SingularConfigurationError,
)
from mecanum.geometry import BodySpec, RobotSpec, WheelSpec, kiwi, mecanum_robot, preset, x_drive
from mecanum.kinematics import KinematicModel
from mecanum.motor import MAXON_DCX16S, MotorSpec
from mecanum.trajectory import (
    ExpressionTrajectory,
    SplineTrajectory,
    Trajectory,
    diagonal_line,
    thesis_lissajous,
)
from robots import light_off_centre_robot as off_centre_robot

#: Linear algebra on float64 data of unit condition: round-off only.
EXACT = dict(rtol=1e-12, atol=0.0)
#: The same, as a fraction of the peak of the quantity compared (for arrays with zeros).
ROUND_OFF = 1e-12
#: Sums over ~10³ samples of quantities that agree sample by sample to round-off.
SUMMED_ROUND_OFF = 1e-9
#: Composite Simpson at dt = 0.01 s on the Lissajous: error ≈ dt⁴ max|f⁽⁴⁾|/180 ≲ 1e-9.
SIMPSON = 1e-8
#: HiGHS (the LP of the min-max row) is run at 1e-10 feasibility; relative peaks agree to 1e-4.
LP = 1e-4
#: SLSQP, an independent QP solver run at ftol 1e-14, reaches the optimum to ~1e-7 relative.
SLSQP = 1e-6
#: The promise of the issue for the dynamics residual and the forward-dynamics check (relative).
DYNAMICS = 1e-10
#: Closed-loop tracking promised by the issue (relative to the path length over 10 s).
CLOSED_LOOP = 1e-7
#: hypothesis: the same cases every run; timings never decide a test.
SEEDED = dict(derandomize=True, deadline=None)

#: The issue's Lissajous with yaw: ψ̈ ≠ 0, so every term of the closed form (A18) is exercised.
LISSAJOUS_YAW = ("cos(2*t)", "sin(t)", "0.3*sin(t)")


def robot_a() -> RobotSpec:
    """nexus100 geometry and masses (3 kg chassis, four 0.3 kg 100 mm wheels) with the Maxon
    DCX 16 S of thesis §2.5, no gearbox: the robot of the issue's 86 V example and, with it,
    ERRATA S12's "SI robot" (0.2914 V on wheels 2 and 3 for x = y = t)."""
    return mecanum_robot(
        l1=0.15,
        l2=0.15,
        d1=0.15,
        d2=0.15,
        radius=0.05,
        name="nexus100-dcx16s",
        body=BodySpec(mass=3.0, inertia=0.05),
        motor=MAXON_DCX16S,
        wheel_mass=0.3,
        wheel_inertia_axle=3.75e-4,
        wheel_inertia_vertical=2.275e-4,
    )


def six_wheel_robot() -> RobotSpec:
    """Six Mecanum wheels: a three-dimensional null space, so the QP is a real QP."""
    body = BodySpec(mass=5.0, inertia=0.2)
    places = [
        ("fl", 0.2, 0.15, 45),
        ("fr", 0.2, -0.15, -45),
        ("ml", 0.0, 0.15, -45),
        ("mr", 0.0, -0.15, 45),
        ("rl", -0.2, 0.15, -45),
        ("rr", -0.2, -0.15, 45),
    ]
    wheels = tuple(
        WheelSpec(
            name=n,
            x=x,
            y=y,
            radius=0.05,
            roller_angle=math.radians(a),
            mass=0.3,
            inertia_axle=3e-4,
            inertia_vertical=2e-4,
        )
        for n, x, y, a in places
    )
    motor = MotorSpec(
        nominal_voltage=12.0, nominal_torque=0.12, nominal_speed=30.0, stall_torque=0.8
    )
    return RobotSpec(name="six", wheels=wheels, body=body, motor=motor)


def with_wheel_motors(robot: RobotSpec, motors) -> RobotSpec:
    wheels = tuple(
        dataclasses.replace(w, motor=m) for w, m in zip(robot.wheels, motors, strict=True)
    )
    return dataclasses.replace(robot, wheels=wheels, motor=None)


def mixed_motor_robot() -> RobotSpec:
    """The thesis robot with four different drives (gear ratios, windings, efficiencies)."""
    base = MAXON_DCX16S
    motors = [
        base,
        dataclasses.replace(base, gear_ratio=2.0, efficiency=0.9),
        MotorSpec.from_electrical(
            resistance=2.0, torque_constant=0.01, nominal_voltage=6.0, gear_ratio=1.5
        ),
        MotorSpec.from_electrical(
            resistance=6.0,
            torque_constant=0.006,
            back_emf_constant=0.0065,
            nominal_voltage=6.0,
            efficiency=0.8,
        ),
    ]
    return with_wheel_motors(preset("thesis"), motors)


ROBOTS = {
    "thesis": preset("thesis"),
    "nexus100": preset("nexus100"),
    "off-centre": off_centre_robot(),
    "kiwi": kiwi(
        body=BodySpec(mass=2.0, inertia=0.04),
        wheel_mass=0.2,
        wheel_inertia_axle=1e-4,
        wheel_inertia_vertical=8e-5,
    ),
    "x-drive": x_drive(body=BodySpec(mass=4.0, inertia=0.1)),
    "six-wheel": six_wheel_robot(),
}


# ---------------------------------------------------------------------------------------------
# inverse dynamics meets the dynamics exactly


@pytest.mark.parametrize("name", list(ROBOTS))
def test_allocation_meets_the_dynamics_exactly(name):
    robot = ROBOTS[name]
    res = inverse_dynamics(robot, ExpressionTrajectory(*LISSAJOUS_YAW), np.linspace(0, 7, 301))
    J = KinematicModel(robot).jacobian
    b = res.generalized_forces
    assert np.max(np.abs(b)) > 0.0
    assert np.max(np.abs(res.torques @ J - b)) <= DYNAMICS * np.max(np.abs(b))
    # Forward dynamics with these torques at the sampled state: the trajectory's ν̇.
    nu_dot = DynamicModel(robot).acceleration(res.twist_body, res.torques)
    scale = np.max(np.abs(res.twist_body_dot))
    assert np.max(np.abs(nu_dot - res.twist_body_dot)) <= DYNAMICS * scale


def test_body_acceleration_is_the_derivative_of_the_twist():
    # (A2) checked independently: central differences of ν(t) = Rᵀ(ψ)(ẋ, ẏ, ψ̇); error h²·ν'''/6.
    robot, traj = preset("thesis"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t, h = np.linspace(0.1, 6.0, 60), 1e-5
    nu = [inverse_dynamics(robot, traj, t + s).twist_body for s in (-h, h)]
    fd = (nu[1] - nu[0]) / (2 * h)
    np.testing.assert_allclose(
        inverse_dynamics(robot, traj, t).twist_body_dot, fd, rtol=0, atol=1e-8
    )  # h² ≈ 1e-10 truncation, 1e-11 round-off


def test_batch_equals_loop():
    robot, traj = off_centre_robot(), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 3, 7)
    batch = inverse_dynamics(robot, traj, t)
    for k, tk in enumerate(t):
        one = inverse_dynamics(robot, traj, [tk])
        np.testing.assert_allclose(one.torques[0], batch.torques[k], **EXACT)
        np.testing.assert_allclose(one.traction[0], batch.traction[k], **EXACT)


def test_rotating_the_world_leaves_torques_unchanged():
    robot, a = off_centre_robot(), 0.7
    c, s = math.cos(a), math.sin(a)
    x, y, psi = LISSAJOUS_YAW
    turned = ExpressionTrajectory(
        f"{c!r}*({x}) - {s!r}*({y})", f"{s!r}*({x}) + {c!r}*({y})", f"{psi} + {a!r}"
    )
    t = np.linspace(0, 5, 51)
    ref = inverse_dynamics(robot, ExpressionTrajectory(x, y, psi), t)
    rot = inverse_dynamics(robot, turned, t)
    scale = np.max(np.abs(ref.torques))
    np.testing.assert_allclose(rot.torques, ref.torques, rtol=0, atol=ROUND_OFF * scale)


@settings(max_examples=60, **SEEDED)
@given(
    name=st.sampled_from(["thesis", "off-centre", "six-wheel", "x-drive"]),
    b=st.lists(st.floats(-5, 5), min_size=3, max_size=3),
    eps=st.floats(-1.0, 1.0).filter(lambda e: abs(e) > 1e-6),
    k=st.integers(0, 2),
)
def test_no_step_along_the_null_space_lowers_the_cost(name, b, eps, k):
    robot = ROBOTS[name]
    model = AllocationModel(robot)
    n = robot.n_wheels
    tau = model.solve(np.array([b]), np.zeros((1, n)), np.zeros((1, n))).torques[0]
    Z = model.null_basis
    w = Z[:, k % Z.shape[1]]
    J = KinematicModel(robot).jacobian
    np.testing.assert_allclose(w @ J, 0.0, atol=1e-14 * np.abs(J).max())  # w ∈ null(J_Bᵀ)
    cost, stepped = np.sum(tau**2), np.sum((tau + eps * w) ** 2)
    assert stepped >= cost
    # τ_min ⟂ null(J_Bᵀ): the cost grows by exactly ε² |w|² (Pythagoras). A difference of two
    # sums: cancellation costs digits in proportion to cost/ε² (≤ 1e3 here), hence 1e-9.
    np.testing.assert_allclose(stepped - cost, eps**2, rtol=1e-9, atol=ROUND_OFF * cost)


# ---------------------------------------------------------------------------------------------
# the thesis' closed form (§2.5), corrected (ERRATA S3–S6)


def closed_form(robot: RobotSpec, traj: Trajectory, t, *, printed_c: bool = False):
    """A, B, C and M_i,min of thesis §2.5 with ERRATA S4 (double dots) and S5 (the C fixed)."""
    w = robot.wheels[0]
    R, l, d = w.radius, w.x, w.y
    m = robot.body.mass + 4 * w.mass
    J = w.inertia_axle
    Jc = robot.body.inertia + 4 * w.inertia_vertical + 4 * w.mass * (l**2 + d**2)  # S1
    p, v, a = traj.pose(t), traj.velocity(t), traj.acceleration(t)
    (xd, yd, psd), (xdd, ydd, psdd), psi = v.T, a.T, p[:, 2]
    k = 4 * J / R**2
    X = xdd * (m + k) + k * yd * psd
    Y = ydd * (m + k) - k * xd * psd
    cp, sp = np.cos(psi + np.pi / 4), np.sin(psi + np.pi / 4)
    A = R * math.sqrt(2) / 2 * (X * cp + Y * sp)
    B = R * math.sqrt(2) / 2 * (X * sp - Y * cp)
    lever = (l**2 + d**2) if printed_c else (l + d) ** 2
    C = R / (l + d) * psdd * (Jc + 4 * J * lever / R**2)
    M = np.stack([B / 2 - C / 4, A / 2 + C / 4, A / 2 - C / 4, B / 2 + C / 4], axis=1)
    return A, B, C, M


def test_min_norm_equals_the_corrected_closed_form():
    # Thesis §2.5: M1 = B/2 − C/4, M2 = A/2 + C/4, M3 = A/2 − C/4, M4 = B/2 + C/4 with A, B as
    # printed but double dots (S4) and C = R/(l+d) ψ̈ (J_c + 4J(l+d)²/R²) (S5).
    robot, traj = preset("thesis"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 401)
    *_, M = closed_form(robot, traj, t)
    res = inverse_dynamics(robot, traj, t)
    assert np.ptp(traj.acceleration(t)[:, 2]) > 0.5  # ψ̈ ≠ 0 really
    np.testing.assert_allclose(res.torques, M, rtol=0, atol=ROUND_OFF * np.max(np.abs(M)))


def test_printed_c_differs_when_the_yaw_accelerates():
    # ERRATA S5: the printed C has 4J/R² (l² + d²) instead of 4J(l + d)²/R².
    robot, traj = preset("thesis"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 401)
    _, _, C, M = closed_form(robot, traj, t)
    _, _, C_printed, M_printed = closed_form(robot, traj, t, printed_c=True)
    w = robot.wheels[0]
    Jc = robot.body.inertia + 4 * w.inertia_vertical + 4 * w.mass * (w.x**2 + w.y**2)
    k = 4 * w.inertia_axle / w.radius**2
    ratio = (Jc + k * (w.x**2 + w.y**2)) / (Jc + k * (w.x + w.y) ** 2)
    np.testing.assert_allclose(C_printed, ratio * C, rtol=ROUND_OFF, atol=1e-18)
    assert ratio < 0.95  # 0.943: the printed C asks 5.7 % too little yaw torque here
    assert np.max(np.abs(C_printed - C)) > 1e-2 * np.max(np.abs(C))
    dC = (C_printed - C) / 4  # M1, M3 get −C/4, M2, M4 get +C/4
    np.testing.assert_allclose(
        M_printed - M,
        np.stack([-dC, dC, -dC, dC], axis=1),
        rtol=0,
        atol=ROUND_OFF * np.max(np.abs(M)),
    )
    # With the printed C the robot does not follow the trajectory: its yaw acceleration is off.
    res = inverse_dynamics(robot, traj, t)
    nu_dot = DynamicModel(robot).acceleration(res.twist_body, M_printed)
    psdd = traj.acceleration(t)[:, 2]
    # Round-off through M_r⁻¹ (condition ≈ 1e2) and small ψ̈ near its zeros: 1e-9, 1e-12 rad/s².
    np.testing.assert_allclose(nu_dot[:, 2], ratio * psdd, rtol=1e-9, atol=1e-12)


def test_printed_equation_16_sign_pattern_is_wrong():
    # ERRATA S3: (16) prints M2 − M1 + M3 − M4 for the yaw. That combination is A − B, the
    # body-y force: with it the printed system (17)–(19) has rank 2 and cannot fix the yaw.
    robot, traj = preset("thesis"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 201)
    A, B, C, _ = closed_form(robot, traj, t)
    M = inverse_dynamics(robot, traj, t).torques
    M1, M2, M3, M4 = M.T
    scale = np.max(np.abs(M))
    np.testing.assert_allclose(M2 - M1 + M4 - M3, C, rtol=0, atol=ROUND_OFF * scale)  # correct C
    np.testing.assert_allclose(M2 - M1 + M3 - M4, A - B, rtol=0, atol=ROUND_OFF * scale)
    assert np.max(np.abs((A - B) - C)) > 0.1 * scale
    printed = np.array([[0, 1, 1, 0], [1, 0, 0, 1], [-1, 1, 1, -1]])
    corrected = np.array([[0, 1, 1, 0], [1, 0, 0, 1], [-1, 1, -1, 1]])
    assert np.linalg.matrix_rank(printed) == 2
    assert np.linalg.matrix_rank(corrected) == 3


# ---------------------------------------------------------------------------------------------
# voltages: ERRATA S8, S9


def voltage_formula(robot: RobotSpec, tau, rates):
    """U_i = (M_i,min/(η N) + C_v N φ̇_i)/C_u (ERRATA S9)."""
    m = robot.motor
    n = m.gear_ratio
    return (tau / (m.efficiency * n) + m.speed_constant * n * rates) / m.torque_constant_per_volt


def test_min_voltage_identity_identical_motors():
    robot, traj = preset("thesis"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 401)
    torque = allocate(robot, traj, t)
    volt = allocate(robot, traj, t, objective="voltage")
    U = voltage_formula(robot, torque.torques, torque.wheel_rates)
    np.testing.assert_allclose(volt.voltages, U, rtol=0, atol=ROUND_OFF * np.max(np.abs(U)))
    np.testing.assert_allclose(
        volt.torques, torque.torques, rtol=0, atol=ROUND_OFF * np.max(np.abs(torque.torques))
    )


@settings(max_examples=40, **SEEDED)
@given(
    l1=st.floats(0.05, 0.3),
    l2=st.floats(0.05, 0.3),
    d1=st.floats(0.05, 0.3),
    d2=st.floats(0.05, 0.3),
    r=st.floats(0.01, 0.1),
    angles=st.lists(st.floats(20, 70), min_size=4, max_size=4),
    gear=st.floats(1.0, 50.0),
    eta=st.floats(0.5, 1.0),
    t0=st.floats(0.0, 6.0),
)
def test_min_voltage_identity_in_any_geometry(l1, l2, d1, d2, r, angles, gear, eta, t0):
    # S9: argmin Σ U² = (argmin Σ M²/(η N) + C_v N φ̇)/C_u, because φ̇ ∈ range(J_B) ⟂ null(J_Bᵀ).
    signs = (1, -1, -1, 1)
    robot = mecanum_robot(
        l1=l1,
        l2=l2,
        d1=d1,
        d2=d2,
        radius=r,
        roller_angles_deg=tuple(s * a for s, a in zip(signs, angles, strict=True)),
        body=BodySpec(mass=3.0, inertia=0.05),
        wheel_mass=0.2,
        wheel_inertia_axle=1e-4,
        wheel_inertia_vertical=1e-4,
        motor=dataclasses.replace(MAXON_DCX16S, gear_ratio=gear, efficiency=eta),
    )
    traj, t = ExpressionTrajectory(*LISSAJOUS_YAW), t0 + np.array([0.0, 0.5, 1.0])
    torque = allocate(robot, traj, t)
    volt = allocate(robot, traj, t, objective="voltage")
    U = voltage_formula(robot, torque.torques, torque.wheel_rates)
    # Random geometries and gear ratios up to 50: (J_Bᵀ diag a)⁺ loses a digit more than EXACT.
    np.testing.assert_allclose(volt.voltages, U, rtol=0, atol=10 * ROUND_OFF * np.max(np.abs(U)))


def test_different_motors_voltage_objective_is_its_own_optimum():
    robot, traj = mixed_motor_robot(), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 101)
    volt = allocate(robot, traj, t, objective="voltage")
    torque = allocate(robot, traj, t)
    J = KinematicModel(robot).jacobian
    b = volt.generalized_forces
    assert np.max(np.abs(volt.torques @ J - b)) <= DYNAMICS * np.max(np.abs(b))
    # The ΣU² optimum: no step along the voltage null space lowers it (U enters τ affinely).
    model = volt.model
    U, Z = volt.voltages, model.null_basis
    for eps in (1e-3, -1e-3, 0.3, -0.3):
        assert np.all(np.sum((U + eps * Z[:, 0]) ** 2, axis=1) >= np.sum(U**2, axis=1))
    # ... which the identical-motor formula does not give here, and which beats min Σ τ² on Σ U².
    assert np.max(np.abs(volt.torques - torque.torques)) > 1e-3 * np.max(np.abs(torque.torques))
    assert np.all(np.sum(volt.voltages**2, 1) <= np.sum(torque.voltages**2, 1) * (1 + ROUND_OFF))


def test_power_objective_s8():
    # S8: P_el = Σ R_a I² + Σ (k_e/(η k_t)) τ φ̇; the second sum is fixed by the motion for
    # identical motors, so min Σ τ² is min P_el. With different motors the two differ.
    traj, t = ExpressionTrajectory(*LISSAJOUS_YAW), np.linspace(0, 2 * np.pi, 101)
    same = preset("thesis")
    a, p = allocate(same, traj, t), allocate(same, traj, t, objective="power")
    np.testing.assert_allclose(
        p.torques, a.torques, rtol=0, atol=ROUND_OFF * np.max(np.abs(a.torques))
    )
    m = same.motor
    identity = (
        a.copper_loss
        + m.back_emf_constant / (m.efficiency * m.torque_constant) * a.mechanical_power
    )
    np.testing.assert_allclose(
        a.electrical_power,
        identity,
        rtol=ROUND_OFF,
        atol=ROUND_OFF * np.max(np.abs(a.electrical_power)),
    )
    mixed = mixed_motor_robot()
    a, p = allocate(mixed, traj, t), allocate(mixed, traj, t, objective="power")
    assert np.all(p.electrical_power <= a.electrical_power + ROUND_OFF * np.abs(a.electrical_power))
    assert np.max(a.electrical_power - p.electrical_power) > 1e-3 * np.max(a.electrical_power)


# ---------------------------------------------------------------------------------------------
# canonical motions


def test_uniform_diagonal_needs_no_torque_and_pure_back_emf():
    # ERRATA S12: x = y = t, ψ ≡ 0 needs M_i ≡ 0 (no friction); the voltages are U = k_e φ̇.
    # φ̇ = J_B (1, 1, 0) = (0, 2/R, 2/R, 0). nexus100: R = 0.05 m, k_e = C_v/C_u =
    # (0.68/30)/(0.8/12) = 0.34 V·s/rad → 40 rad/s · 0.34 = 13.6 V. Robot A (DCX 16 S):
    # k_e = 7.2838e-3 V·s/rad → 0.29135 V, ERRATA S12's "0.2914 V on wheels 2 and 3".
    t = np.linspace(0, 3, 31)
    k_e = (6.46e-3 / 506.8) / (10.5e-3 / 6.0)  # DCX 16 S, ERRATA S7
    assert round(40 * k_e, 4) == 0.2914
    for robot, volts in ((preset("nexus100"), 13.6), (robot_a(), 40 * k_e)):
        res = allocate(robot, diagonal_line(1.0), t, objective="voltage")
        assert np.max(np.abs(res.torques)) < 1e-15
        np.testing.assert_allclose(
            res.wheel_rates, np.tile([0.0, 40.0, 40.0, 0.0], (31, 1)), rtol=1e-14, atol=1e-12
        )
        np.testing.assert_allclose(
            res.voltages, np.tile([0.0, volts, volts, 0.0], (31, 1)), rtol=ROUND_OFF, atol=1e-12
        )
        np.testing.assert_allclose(res.currents, 0.0, atol=1e-12)
        np.testing.assert_allclose(res.electrical_power, 0.0, atol=1e-12)


def test_uniform_diagonal_while_turning_needs_torque():
    # Same world velocity with ψ = 0.5 t: the body-frame twist turns, ν̇ ≠ 0, and the
    # wheels' spin inertia gives the gyroscopic terms ∓4J/R² ẏψ̇ of (D10) (ERRATA S2).
    robot = preset("nexus100")
    traj, t = ExpressionTrajectory("t", "t", "0.5*t"), np.linspace(0, 4, 41)
    res = inverse_dynamics(robot, traj, t)
    *_, M = closed_form(robot, traj, t)
    # The rigid body moves uniformly (m ω E v cancels m ν̇); the wheels' spin inertia does not:
    # max |τ| = (R/4)(4J/R²) ψ̇ |v| √2 = 0.0075 N·m (|v| = √2 m/s, ψ̇ = 0.5 rad/s,
    # J = 3.75e-4 kg·m², R = 0.05 m).
    np.testing.assert_allclose(np.max(np.abs(res.torques)), 0.0075, rtol=ROUND_OFF)
    np.testing.assert_allclose(res.torques, M, rtol=0, atol=ROUND_OFF * np.max(np.abs(M)))


# ---------------------------------------------------------------------------------------------
# quadratures, energies, columns


def test_wheel_angles_and_energies():
    # With ψ ≡ 0 the wheel angles are exact: φ = J_B (x − x0, y − y0, 0). Composite Simpson at
    # dt = 0.01 s errs by ~dt⁴ φ⁽⁵⁾ ≈ 1e-8 relative; the power balance W = ΔT (D8) likewise.
    robot, traj = preset("nexus100"), thesis_lissajous()
    t = np.linspace(0, 10, 1001)
    res = allocate(robot, traj, t)
    J = KinematicModel(robot).jacobian
    p = traj.pose(t)
    exact = np.column_stack([p[:, 0] - p[0, 0], p[:, 1] - p[0, 1], 0 * t]) @ J.T
    np.testing.assert_allclose(
        res.wheel_angles, exact, rtol=0, atol=SIMPSON * np.max(np.abs(exact))
    )
    assert res.checks["power_balance_error"] < 1e-6
    assert res.checks["dynamics_residual"] < DYNAMICS
    # Power duality: τ·φ̇ = b·ν, sample by sample.
    np.testing.assert_allclose(
        res.mechanical_power,
        np.sum(res.generalized_forces * res.twist_body, axis=1),
        rtol=ROUND_OFF,
        atol=ROUND_OFF * np.max(np.abs(res.mechanical_power)),
    )
    np.testing.assert_allclose(
        res.electrical_energy[-1] - res.copper_energy[-1], res.input_work[-1], rtol=SUMMED_ROUND_OFF
    )  # k_t = k_e, η = 1: P − R I² = τφ̇
    np.testing.assert_allclose(res.peak_current, np.max(np.abs(res.currents), axis=0), **EXACT)


def test_columns_follow_the_contract():
    res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0, 1, 5))
    cols = res.columns()
    expected = ["t_s", "x_m", "y_m", "psi_rad", "xdot_m_s", "ydot_m_s", "psidot_rad_s"]
    for fmt in ("phi{}_rad", "phidot{}_rad_s", "M{}_Nm", "U{}_V", "I{}_A", "lambda{}_N"):
        expected += [fmt.format(i) for i in range(1, 5)]
    expected += [
        "P_el_W",
        "P_mech_W",
        "copper_loss_W",
        "electrical_energy_J",
        "copper_energy_J",
        "input_work_J",
        "kinetic_energy_J",
    ]
    assert list(cols) == expected
    assert all(c.shape == (5,) for c in cols.values())
    no_motor = dataclasses.replace(preset("thesis"), motor=None)
    cols = allocate(no_motor, thesis_lissajous(), np.linspace(0, 1, 5)).columns()
    assert "U1_V" not in cols and "P_el_W" not in cols and "M4_Nm" in cols


def test_traction_check_on_the_allocation():
    res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0, 6, 61))
    rep = res.check_traction(friction_coefficient=0.5)
    assert isinstance(rep, TractionReport)
    np.testing.assert_allclose(
        rep.utilisation * 0.5 * rep.normal_loads, np.abs(res.traction), rtol=ROUND_OFF
    )


# ---------------------------------------------------------------------------------------------
# limits: bounded allocation and feasibility


def min_max_peak(robot, traj, t) -> float:
    """The smallest max |τ_i| any allocation reaches along the trajectory (the min-max row)."""
    return compare_allocations(robot, traj, t)["min-max"].peak_torque


def check_bounds(res, lim, tol=FEASIBLE_RTOL):
    """Every sample marked feasible meets every limit to ``tol`` relative."""
    ok = res.feasibility.feasible
    if res.voltages is not None:
        assert np.all(np.abs(res.voltages[ok]) <= lim.voltage * (1 + tol))
        assert np.all(np.abs(res.currents[ok]) <= lim.current * (1 + tol))
    assert np.all(np.abs(res.wheel_rates[ok]) <= lim.wheel_speed * (1 + tol))
    if lim.friction_coefficient is not None:
        assert np.all(
            np.abs(res.traction[ok]) <= lim.friction_coefficient * lim.normal_loads * (1 + tol)
        )


def test_bounded_equals_unbounded_when_no_limit_is_active():
    robot, traj = off_centre_robot(), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 7, 201)
    free = allocate(robot, traj, t)
    bounded = allocate(robot, traj, t, limits=ActuatorLimits(voltage=1e3, current=1e3))
    assert bounded.feasibility.ok
    assert np.array_equal(bounded.torques, free.torques)  # bit for bit
    volt_free = allocate(robot, traj, t, objective="voltage")
    volt_bounded = allocate(robot, traj, t, objective="voltage", limits=ActuatorLimits(voltage=1e3))
    assert np.array_equal(volt_bounded.voltages, volt_free.voltages)


def test_bounded_allocation_meets_current_limits_the_unbounded_one_breaks():
    # The min-max allocation's peak torque is the smallest current limit any allocation meets.
    robot, traj = preset("nexus100"), ExpressionTrajectory("cos(2*t)", "sin(t)", "2*sin(t)")
    t = np.linspace(0, 2 * np.pi, 315)
    kt = robot.motor.torque_constant
    peak = min_max_peak(robot, traj, t)
    free = allocate(robot, traj, t)
    assert np.max(np.abs(free.torques)) > peak * 1.03  # min-norm breaks it
    limits = ActuatorLimits(voltage=None, current=1.001 * peak / kt)
    res = allocate(robot, traj, t, limits=limits)
    lim = limits.resolve(robot)
    assert res.feasibility.ok, res.feasibility.describe()
    check_bounds(res, lim)
    J = KinematicModel(robot).jacobian
    b = res.generalized_forces
    assert np.max(np.abs(res.torques @ J - b)) <= DYNAMICS * np.max(np.abs(b))
    inside = np.all(np.abs(free.currents) <= lim.current, axis=1)
    assert np.array_equal(res.torques[inside], free.torques[inside])
    assert np.count_nonzero(~inside) > 10
    # Just below the min-max peak, no allocation meets the limit somewhere: reported.
    tight = allocate(robot, traj, t, limits=ActuatorLimits(voltage=None, current=0.999 * peak / kt))
    assert not tight.feasibility.ok
    assert all(v.limit == "current" for v in tight.feasibility.violations)
    worst = max(v.excess_percent for v in tight.feasibility.violations)
    np.testing.assert_allclose(worst, 100 * (1 / 0.999 - 1), rtol=LP)  # the min-max optimum


@settings(max_examples=30, **SEEDED)
@given(
    b=st.lists(st.floats(-20, 20), min_size=3, max_size=3).filter(
        lambda v: np.linalg.norm(v) > 1.0
    ),
    rates=st.lists(st.floats(-30, 30), min_size=3, max_size=3),
    theta=st.floats(0.1, 0.9),
)
def test_bounded_qp_against_slsqp(b, rates, theta):
    # The six-wheel robot (3-D null space): the LDP/NNLS solution is the QP optimum that an
    # independent solver (SLSQP) finds, within its tolerance.
    from scipy.optimize import minimize

    robot = six_wheel_robot()
    free_model = AllocationModel(robot)
    J = KinematicModel(robot).jacobian
    bb = np.array([b])
    phid = np.array([rates]) @ J.T
    zeros = np.zeros_like(phid)
    tau0 = free_model.solve(bb, phid, zeros).torques[0]
    Z = free_model.null_basis
    # Smallest achievable peak (an LP), then a current limit between it and the min-norm peak.
    from scipy.optimize import linprog

    m = Z.shape[1]
    A_ub = np.vstack([np.hstack([Z, -np.ones((6, 1))]), np.hstack([-Z, -np.ones((6, 1))])])
    lp = linprog(
        np.r_[np.zeros(m), 1.0],
        A_ub=A_ub,
        b_ub=np.r_[-tau0, tau0],
        bounds=[(None, None)] * m + [(0, None)],
    )
    cap = lp.x[-1] + theta * (np.max(np.abs(tau0)) - lp.x[-1])
    kt = robot.motor.torque_constant
    model = AllocationModel(robot, limits=ActuatorLimits(voltage=None, current=cap / kt))
    sol = model.solve(bb, phid, zeros)
    tau = sol.torques[0]
    assert sol.solved[0]
    assert np.max(np.abs(tau)) <= cap * (1 + FEASIBLE_RTOL)
    np.testing.assert_allclose(tau @ J, b, rtol=0, atol=ROUND_OFF * np.max(np.abs(b)))
    ref = minimize(
        lambda z: np.sum((tau0 + Z @ z) ** 2),
        np.zeros(m),
        method="SLSQP",
        jac=lambda z: 2 * Z.T @ (tau0 + Z @ z),
        constraints=[
            {"type": "ineq", "fun": lambda z: cap - (tau0 + Z @ z), "jac": lambda z: -Z},
            {"type": "ineq", "fun": lambda z: cap + (tau0 + Z @ z), "jac": lambda z: Z},
        ],
        options={"ftol": 1e-14, "maxiter": 500},
    )
    tau_ref = tau0 + Z @ ref.x
    assert np.sum(tau**2) <= np.sum(tau_ref**2) * (1 + 1e-9)
    np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=SLSQP * cap)


def test_least_violating_allocation_where_no_allocation_fits():
    robot, traj = preset("nexus100"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 315)
    kt = robot.motor.torque_constant
    peak = min_max_peak(robot, traj, t)
    res = allocate(robot, traj, t, limits=ActuatorLimits(voltage=None, current=0.7 * peak / kt))
    rep = res.feasibility
    bad = ~rep.feasible
    assert np.any(bad) and np.any(rep.feasible)
    # Still the dynamics, exactly.
    J, b = KinematicModel(robot).jacobian, res.generalized_forces
    assert np.max(np.abs(res.torques @ J - b)) <= DYNAMICS * np.max(np.abs(b))
    # Least violating: no step along the null space lowers the peak |τ| of a bad sample.
    w = res.model.null_basis[:, 0]
    for s in np.flatnonzero(bad)[::5]:
        worst = np.max(np.abs(res.torques[s]))
        for eps in (1e-4, -1e-4, 1e-2, -1e-2):
            # The final QP widens the least violation by 1e-6 of itself (A13): that much slack.
            assert np.max(np.abs(res.torques[s] + eps * worst * w)) >= worst * (1 - 2e-6)
    np.testing.assert_allclose(
        rep.relative_excess[bad],
        np.max(np.abs(res.currents[bad]), axis=1) / (0.7 * peak / kt) - 1,
        rtol=ROUND_OFF,
    )
    text = rep.describe()
    assert text.startswith(f"Infeasible at {np.count_nonzero(bad)} of 315 samples (|I| ≤ ")
    assert "wheel 1 (front_left): |I| exceeds" in text


def test_traction_limit_is_allocated():
    # An off-centre robot loads its wheels unequally: min Σ τ² asks the light wheels for as
    # much as the heavy ones; the traction limit moves torque to the loaded wheels.
    robot = dataclasses.replace(
        mecanum_robot(
            l1=0.2,
            l2=0.05,
            d1=0.1,
            d2=0.1,
            radius=0.05,
            body=BodySpec(mass=3.0, inertia=0.05),
            wheel_mass=0.2,
            wheel_inertia_axle=2e-4,
            motor=MAXON_DCX16S,
        ),
        friction_coefficient=0.6,
    )
    traj, t = (
        ExpressionTrajectory("0.3*cos(2*t)", "0.2*sin(3*t)", "0.2*sin(t)"),
        np.linspace(0, 2 * np.pi, 201),
    )
    loads = static_normal_loads(robot)
    assert np.ptp(loads) > 1.0
    free = allocate(robot, traj, t)
    util = np.abs(free.traction) / (0.6 * loads)
    assert util.max() > 1.0
    limits = ActuatorLimits(voltage=None, current=None, friction_coefficient="robot")
    res = allocate(robot, traj, t, limits=limits)
    lim = limits.resolve(robot)
    check_bounds(res, lim)
    assert np.count_nonzero(res.feasibility.feasible) > np.count_nonzero(np.all(util <= 1, 1))
    assert res.check_traction().utilisation[res.feasibility.feasible].max() <= 1 + FEASIBLE_RTOL


def test_speed_limit_is_reported_not_allocated():
    robot, traj = robot_a(), thesis_lissajous()
    t = np.linspace(0, 2 * np.pi, 101)
    free = allocate(robot, traj, t)
    cap = 0.8 * np.max(np.abs(free.wheel_rates))
    res = allocate(
        robot, traj, t, limits=ActuatorLimits(voltage=None, current=None, wheel_speed=cap)
    )
    assert np.array_equal(res.torques, free.torques)
    assert {v.limit for v in res.feasibility.violations} == {"wheel_speed"}
    np.testing.assert_allclose(
        max(v.excess_percent for v in res.feasibility.violations), 25.0, rtol=ROUND_OFF
    )
    # From the motor: max_speed [motor rad/s] / gear ratio.
    geared = dataclasses.replace(
        robot, motor=dataclasses.replace(MAXON_DCX16S, gear_ratio=4.0, max_speed=400.0)
    )
    assert ActuatorLimits().resolve(geared).wheel_speed.tolist() == [100.0] * 4


# ---------------------------------------------------------------------------------------------
# the thesis' feasibility example, and time scaling


def test_thesis_feasibility_example_86_volts():
    """x = cos 2t, y = sin t [m] on robot A (3 kg chassis + 4 × 0.3 kg wheels, R = 50 mm,
    DCX 16 S, no gearbox) at 6 V: the min-ΣU² allocation peaks at 171.43 V, not "roughly 86 V".

    The peak is at t = π/2 (ẍ = 4, ÿ = −1 m/s², ẋ = ẏ = 0, no back-EMF): wheels 1 and 4 carry
    (R/4)(F_x − F_y) = 0.0125 · 4.8 kg · 5 m/s² = 0.3 N·m → U = 0.3/C_u = 171.43 V (m_eff =
    m + 4J/R² = 4.2 + 0.6 kg). The issue's 86 V is 3 kg · 4 m/s² · R/4 / C_u = 85.71 V: the
    x-acceleration at t = 0 alone, a 3 kg robot with massless wheels. Reported to the lead.
    """
    robot, traj = robot_a(), thesis_lissajous()
    t = np.linspace(0, 2 * np.pi, 2001)
    res = allocate(robot, traj, t, objective="voltage", limits=ActuatorLimits())
    peak = float(np.max(res.peak_voltage))
    cu = MAXON_DCX16S.torque_constant_per_volt
    np.testing.assert_allclose(peak, 0.05 / 4 * 4.8 * 5 / cu, rtol=1e-5)  # 171.43 V
    assert 3.0 * 4.0 * 0.05 / 4 / cu == pytest.approx(85.714, rel=1e-4)  # the figure
    assert not res.feasibility.ok
    assert np.count_nonzero(res.feasibility.feasible) == 0


def test_time_scaling_is_the_smallest_feasible_factor():
    robot, traj = robot_a(), thesis_lissajous()
    t = np.linspace(0, 2 * np.pi, 201)
    limits = ActuatorLimits()
    res = time_scaling(robot, traj, t, limits=limits)

    def feasible(k):
        return allocate(robot, TimeScaledTrajectory(traj, k), k * t, limits=limits).feasibility.ok

    assert res.allocation.feasibility.ok and feasible(res.k)
    assert not feasible(res.k * (1 - 1e-3))
    lo, hi = 1.0, 20.0  # independent bisection
    assert not feasible(lo) and feasible(hi)
    while hi - lo > 1e-7 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    np.testing.assert_allclose(res.k, hi, rtol=1e-6)
    # ≈ √(171.4/6) less the back-EMF's help: k = 5.35, 2π s become 33.6 s.
    assert 5.0 < res.k < 5.7
    np.testing.assert_allclose(res.duration, res.k * 2 * np.pi, rtol=ROUND_OFF)
    assert res.monotone_from == 1.0  # back-EMF ≪ 6 V here
    assert "Slow the trajectory down by k = 5.3" in res.describe()


def test_time_scaling_closed_form_for_a_current_limit():
    # Current limits alone: b ∝ 1/k², so k = √(min-max peak torque / (k_t I_max)).
    robot, traj = preset("nexus100"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 201)
    peak = min_max_peak(robot, traj, t)
    i_max = 0.5 * peak / robot.motor.torque_constant
    res = time_scaling(robot, traj, t, limits=ActuatorLimits(voltage=None, current=i_max))
    np.testing.assert_allclose(res.k, math.sqrt(2.0), rtol=1e-7)


def test_time_scaling_below_the_no_load_speed_threshold():
    # nexus100 at 12 V: the Lissajous runs wheels above the no-load speed (k_m = 1.55 > 1),
    # where slowing down can break feasibility; the scan-then-bisect still finds the boundary.
    robot, traj = preset("nexus100"), thesis_lissajous()
    t = np.linspace(0, 2 * np.pi, 201)
    limits = ActuatorLimits()
    res = time_scaling(robot, traj, t, limits=limits)
    assert res.monotone_from > 1.5
    assert res.allocation.feasibility.ok
    k = res.k * (1 - 1e-3)
    assert not allocate(robot, TimeScaledTrajectory(traj, k), k * t, limits=limits).feasibility.ok
    assert time_scaling(robot, traj, t, limits=ActuatorLimits(voltage=100.0)).k == 1.0


def test_time_scaling_gives_up_clearly():
    robot, traj = robot_a(), thesis_lissajous()
    with pytest.raises(DomainError, match=r"no slow-down k <= 2 makes the trajectory feasible"):
        time_scaling(robot, traj, np.linspace(0, 6, 61), limits=ActuatorLimits(), k_max=2.0)


def test_time_scaled_trajectory():
    base = ExpressionTrajectory(*LISSAJOUS_YAW, t_start=0.0, t_end=7.0)
    slow = TimeScaledTrajectory(base, 3.0)
    t = np.linspace(0, 21, 22)
    np.testing.assert_allclose(slow.pose(t), base.pose(t / 3), **EXACT)
    np.testing.assert_allclose(slow.velocity(t), base.velocity(t / 3) / 3, **EXACT)
    np.testing.assert_allclose(slow.acceleration(t), base.acceleration(t / 3) / 9, **EXACT)
    assert (slow.t_start, slow.t_end) == (0.0, 21.0)
    with pytest.raises(DomainError, match="outside the time domain"):
        slow.pose(21.5)
    for bad in (0.0, -1.0, math.inf):
        with pytest.raises(DomainError, match="time-scaling factor"):
            TimeScaledTrajectory(base, bad)


# ---------------------------------------------------------------------------------------------
# comparisons


def test_compare_allocations():
    robot, traj = preset("nexus100"), ExpressionTrajectory(*LISSAJOUS_YAW)
    t = np.linspace(0, 2 * np.pi, 401)
    cmp = compare_allocations(robot, traj, t, preload=0.1)
    names = [r.name for r in cmp.rows]
    assert names == ["min-norm", "proportional", "min-voltage", "min-max", "idle-wheel", "preload"]
    base = cmp["min-norm"]
    for r in cmp.rows:
        assert r.dynamics_residual < DYNAMICS
        assert r.torque_cost >= base.torque_cost * (1 - ROUND_OFF)
        assert r.copper_energy >= base.copper_energy * (1 - ROUND_OFF)
        assert r.electrical_energy >= base.electrical_energy * (1 - ROUND_OFF)
        # S8: P_el − copper = Σ τφ̇ (k_t = k_e, η = 1) is the same for every allocation.
        np.testing.assert_allclose(
            r.electrical_energy - r.copper_energy,
            base.input_work,
            rtol=SUMMED_ROUND_OFF,
            atol=SUMMED_ROUND_OFF * base.electrical_energy,
        )
    np.testing.assert_allclose(
        cmp["proportional"].torques, base.torques, rtol=0, atol=ROUND_OFF * base.peak_torque
    )
    np.testing.assert_allclose(
        cmp["min-voltage"].torques, base.torques, rtol=0, atol=ROUND_OFF * base.peak_torque
    )
    # The preload adds exactly z0² per second to Σ τ² (Pythagoras), Simpson-exact on a constant.
    np.testing.assert_allclose(
        cmp["preload"].torque_cost - base.torque_cost, 0.1**2 * 2 * np.pi, rtol=SUMMED_ROUND_OFF
    )
    assert np.max(np.abs(cmp["idle-wheel"].torques[:, 3])) < 1e-15
    assert cmp["min-max"].peak_torque < base.peak_torque
    assert "min-norm" in cmp.table() and "WPILib" in cmp.describe()


# ---------------------------------------------------------------------------------------------
# closed loop


@pytest.mark.parametrize("objective", ["torque", "voltage"])
def test_closed_loop_recovers_the_trajectory(objective):
    robot, traj = preset("nexus100"), thesis_lissajous()
    res = allocate(robot, traj, np.linspace(0, 10, 1001), objective=objective)
    loop = closed_loop(robot, res)
    assert loop.drive == objective
    assert loop.path_length > 10.0
    assert loop.relative_position_error <= CLOSED_LOOP
    assert loop.max_heading_error <= CLOSED_LOOP
    assert "drive: max position error" in loop.describe()


def test_closed_loop_with_yaw_on_the_thesis_robot():
    robot, traj = preset("thesis"), ExpressionTrajectory(*LISSAJOUS_YAW)
    loop = closed_loop(robot, allocate(robot, traj, np.linspace(0, 10, 501)))
    assert loop.relative_position_error <= CLOSED_LOOP
    assert loop.max_heading_error <= CLOSED_LOOP


def test_closed_loop_shows_a_model_mismatch():
    robot, traj = preset("nexus100"), thesis_lissajous()
    res = allocate(robot, traj, np.linspace(0, 3, 31))
    heavier = dataclasses.replace(robot, body=BodySpec(mass=3.3, inertia=0.05))
    assert closed_loop(heavier, res).relative_position_error > 1e-2  # 0.037: 0.17 m in 3 s


# ---------------------------------------------------------------------------------------------
# bad input


class _NanTrajectory(Trajectory):
    t_start = None
    t_end = None

    def _pose(self, t):
        return np.zeros((*np.shape(t), 3))

    def _velocity(self, t):
        return np.zeros((*np.shape(t), 3))

    def _acceleration(self, t):
        out = np.zeros((*np.shape(t), 3))
        out[np.asarray(t) > 1.5, 0] = np.nan
        return out


def test_trajectory_not_twice_differentiable():
    robot = preset("thesis")
    with pytest.raises(ExpressionError, match=r"not finite at t = 0"):
        allocate(robot, ExpressionTrajectory("sqrt(t)", "0", "0", t_start=0.0), [0.0, 0.5])
    with pytest.raises(DomainError, match=r"acceleration is not finite at t = 2.0 s"):
        allocate(robot, _NanTrajectory(), [0.0, 1.0, 2.0, 3.0])
    # A spline is C² by construction: allocation works up to its ends.
    spline = SplineTrajectory([0, 1, 2], [[0, 0, 0], [1, 0.5, 0.1], [2, 0, 0]])
    assert allocate(robot, spline, [0.0, 1.0, 2.0]).torques.shape == (3, 4)


def test_missing_motor_or_body_is_a_config_error():
    no_motor = dataclasses.replace(preset("thesis"), motor=None)
    traj = thesis_lissajous()
    with pytest.raises(ConfigError, match=r"voltage objective needs a motor.*\[motor\]"):
        allocate(no_motor, traj, [0.0, 1.0], objective="voltage")
    with pytest.raises(ConfigError, match=r"voltage limit needs a motor.*\[motor\]"):
        allocate(no_motor, traj, [0.0, 1.0], limits=ActuatorLimits())
    assert (
        allocate(
            no_motor,
            traj,
            [0.0, 1.0],
            limits=ActuatorLimits(voltage=None, current=None, wheel_speed=10.0),
        ).voltages
        is None
    )
    no_body = dataclasses.replace(preset("thesis"), body=None)
    with pytest.raises(ConfigError, match=r"\[body\]"):
        inverse_dynamics(no_body, traj, [0.0])


def test_bad_arguments():
    robot, traj = preset("thesis"), thesis_lissajous()
    with pytest.raises(ConfigError, match="objective must be one of torque, voltage, power"):
        allocate(robot, traj, [0.0], objective="energy")
    with pytest.raises(DomainError, match=r"strictly increasing: t\[2\]"):
        allocate(robot, traj, [0.0, 1.0, 1.0])
    with pytest.raises(ShapeError, match="1-D"):
        allocate(robot, traj, [[0.0, 1.0]])
    with pytest.raises(DomainError, match="finite"):
        allocate(robot, traj, [0.0, math.nan])
    with pytest.raises(ConfigError) as err:
        ActuatorLimits(voltage=-1.0, current="max", friction_coefficient=0.0)
    assert len(err.value.problems) == 3
    with pytest.raises(ConfigError, match="needs 1 or 4 values"):
        ActuatorLimits(voltage=(6.0, 6.0)).resolve(robot)
    with pytest.raises(ConfigError, match="friction_coefficient='robot'"):
        ActuatorLimits(friction_coefficient="robot").resolve(robot)
    flat = RobotSpec(
        name="flat",
        body=BodySpec(mass=1.0, inertia=0.01),
        wheels=tuple(
            WheelSpec(name=f"w{i}", x=x, y=y, radius=0.03, roller_angle=math.pi / 2)
            for i, (x, y) in enumerate([(0.1, 0.1), (0.1, -0.1), (-0.1, 0.0)])
        ),
    )
    with pytest.raises(SingularConfigurationError, match="rank J_B < 3"):
        inverse_dynamics(flat, traj, [0.0])


def test_infeasible_limits_give_a_report_not_a_crash():
    robot, traj = robot_a(), thesis_lissajous()
    res = allocate(
        robot,
        traj,
        np.linspace(0, 2 * np.pi, 101),
        limits=ActuatorLimits(
            voltage=0.01, current=1e-4, wheel_speed=1.0, friction_coefficient=0.01
        ),
    )
    rep = res.feasibility
    assert not rep.feasible.any()
    assert {v.limit for v in rep.violations} == {"voltage", "current", "wheel_speed", "traction"}
    assert np.all(np.isfinite(res.torques))
    assert rep.describe().startswith(
        "Infeasible at 100 of 101 samples"
    ) or rep.describe().startswith("Infeasible at 101 of 101 samples")
