"""The tracking controller and its plant against independent facts.

Plans are made with the allocation (min Σ U², no limits), the contract CSV that
``mecanum plan`` writes as well. The facts: the inverse dynamics the follower uses without
plan voltages is the allocation's (identical motors: min Σ τ² = min Σ U², ERRATA S8/S9); the
slip plant below the friction limit is the reduced model (D7), integrated by another
formulation; at the limit the body's acceleration is bounded by μ g (Coulomb); an exact
plant driven by the plan's voltages stays on the plan.
"""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.allocation import allocate
from mecanum.control import (
    FollowerGains,
    ModelError,
    PlannedTrajectory,
    SensorNoise,
    SlipPlant,
    TrajectoryFollower,
    follow,
    perturbed,
    scale_to_limit,
)
from mecanum.errors import ConfigError, DataFormatError
from mecanum.geometry import preset
from mecanum.simulate import simulate_dynamics
from mecanum.trajectory import ExpressionTrajectory

#: A 1.2 s rest-to-rest move (quintic time law) of 0.6 m, 0.3 m and 0.5 rad.
T_MOVE = 1.2
S = f"(10*(t/{T_MOVE})**3-15*(t/{T_MOVE})**4+6*(t/{T_MOVE})**5)"

#: Round-off of the pseudo-inverse split and of the voltages written with 17 digits [V].
SPLIT_TOL = 1e-9
#: The same RK4 substeps on two formulations that agree exactly while nothing slips (the
#: slip stays 0): what is left is round-off [m, m/s].
FORMULATION_TOL = 1e-10
#: The exact plant follows the plan's voltages; what remains is the interpolation of the
#: plan at 10 ms rows and the hold of 20 ms, corrected by the feedback [m].
EXACT_PLANT_TOL = 5e-4


@pytest.fixture(scope="module")
def robot():
    return preset("competition")


@pytest.fixture(scope="module")
def plan_rows(robot):
    traj = ExpressionTrajectory(f"0.6*{S}", f"0.3*{S}", f"0.5*{S}")
    t = np.linspace(0.0, T_MOVE, 61)
    res = allocate(robot, traj, t, objective="voltage")
    return t, traj, res


@pytest.fixture(scope="module")
def plan(plan_rows):
    t, traj, res = plan_rows
    pose = np.array([traj.pose(tt) for tt in t])
    vel = np.array([traj.velocity(tt) for tt in t])
    return PlannedTrajectory(t, pose, vel, res.voltages)


def test_inverse_dynamics_feedforward_is_the_allocation(robot, plan, plan_rows):
    t, _traj, res = plan_rows
    without = PlannedTrajectory(plan.t, plan.pose, plan.velocity_world)
    f = TrajectoryFollower(robot, without, rate=1e9)  # mid-period shift 5e-10 s: none
    # The plan differentiates velocities for ν̇: exact where they are quadratic in t, so
    # compare at the rows against the allocation's analytic accelerations within O(dt²).
    volts = np.array([f.feedforward_voltages(tt) for tt in t[1:-1]])
    assert np.max(np.abs(volts - res.voltages[1:-1])) < 5e-3 * np.max(np.abs(res.voltages))
    # With the accelerations given exactly, the split is the allocation's to round-off.
    for k in (5, 30, 50):
        nu, nu_dot = res.twist_body[k], res.twist_body_dot[k]
        tau = f._split @ (f.model.reduced_mass @ nu_dot + f.model.bias(nu))
        u = (tau + f.drive.c * (f._J @ nu)) / f.drive.a
        assert np.max(np.abs(u - res.voltages[k])) < SPLIT_TOL


def test_scale_to_limit_keeps_the_ratios():
    u = np.array([6.0, -24.0, 3.0, 12.0])
    got, k = scale_to_limit(u, 12.0)
    assert k == 0.5 and np.max(np.abs(got)) == 12.0
    np.testing.assert_allclose(got / u, 0.5)
    same, one = scale_to_limit(u / 4, 12.0)
    assert one == 1.0 and np.array_equal(same, u / 4)


def test_slip_plant_below_the_limit_is_the_reduced_model(robot):
    volts = [3.0, 5.0, -2.0, 4.0]
    plant = SlipPlant(robot, slip=False)
    from mecanum.integrate import RK4, solve

    y0 = plant.initial_state((0.1, -0.2, 0.3))
    sol = solve(plant.rhs, y0, np.array([0.0, 0.5]), solver=RK4(1e-3), args=(np.array(volts),))
    ref = simulate_dynamics(
        robot,
        voltages=[lambda t, v=v: v for v in volts],
        t_end=0.5,
        dt=0.5,
        initial_pose=(0.1, -0.2, 0.3),
        method="rk4",
        step=1e-3,
        compiled=False,
    )
    n = robot.n_wheels
    np.testing.assert_allclose(sol.y[-1, :3], ref.pose[-1], atol=FORMULATION_TOL)
    np.testing.assert_allclose(sol.y[-1, 3 + n : 6 + n], ref.twist_body[-1], atol=FORMULATION_TOL)
    np.testing.assert_allclose(sol.y[-1, 6 + n :], ref.wheel_rates[-1], atol=FORMULATION_TOL)


def test_traction_saturates_at_mu_n_and_bounds_the_acceleration(robot):
    mu = 0.1
    plant = SlipPlant(robot, friction_coefficient=mu)
    y = plant.initial_state((0.0, 0.0, 0.0))
    u = np.full(4, 12.0)
    out = plant.outputs(y, u)
    assert np.all(out["slipping"])  # a full-voltage start on a slippery floor
    np.testing.assert_allclose(np.abs(out["traction"]), plant.traction_limit, rtol=1e-12)
    dy = plant.rhs(0.0, y, u)
    n = plant.n
    accel = np.hypot(dy[3 + n], dy[4 + n])
    g = 9.80665
    assert accel <= mu * g * (1 + 1e-9)  # Coulomb: |m a| ≤ Σ μ N_i = μ m g
    # The wheels spin up faster than the body: slip grows.
    assert np.all(dy[6 + n :] > plant._J @ dy[3 + n : 6 + n])


def test_perturbed_robot():
    base = preset("competition")
    p = perturbed(
        base, ModelError(mass=1.1, wheel_radius=0.98, torque_constant=0.9, resistance=1.2)
    )
    assert p.body.mass == pytest.approx(1.1 * base.body.mass)
    assert p.wheels[2].radius == pytest.approx(0.98 * base.wheels[2].radius)
    m, m0 = p.motor_of(0), base.motor_of(0)
    assert m.torque_constant == pytest.approx(0.9 * m0.torque_constant)
    assert m.resistance == pytest.approx(1.2 * m0.resistance)
    with pytest.raises(ConfigError, match="mass"):
        ModelError(mass=0.0)


def test_exact_plant_stays_on_the_plan(robot, plan):
    f = TrajectoryFollower(robot, plan)
    run = follow(f, SlipPlant(robot), plan, step=4e-3, settle=0.0)
    assert run.figures["max_position_error_m"] < EXACT_PLANT_TOL
    assert run.figures["max_heading_error_rad"] < 2 * EXACT_PLANT_TOL / 0.3
    # Feedback matters: without it, +20 % mass leaves the robot behind.
    heavy = SlipPlant(perturbed(robot, ModelError(mass=1.2)))
    closed = follow(f, heavy, plan, step=4e-3, settle=0.0)
    open_loop = follow(
        TrajectoryFollower(robot, plan, gains=FollowerGains(0.0)),
        heavy,
        plan,
        step=4e-3,
        settle=0.0,
    )
    assert closed.figures["rms_position_error_m"] < 0.25 * open_loop.figures["rms_position_error_m"]


def test_noise_is_seeded(robot, plan):
    f = TrajectoryFollower(robot, plan)
    a = follow(f, SlipPlant(robot), plan, step=0.01, settle=0.0, noise=SensorNoise(), seed=3)
    b = follow(f, SlipPlant(robot), plan, step=0.01, settle=0.0, noise=SensorNoise(), seed=3)
    c = follow(f, SlipPlant(robot), plan, step=0.01, settle=0.0, noise=SensorNoise(), seed=4)
    assert np.array_equal(a.voltages, b.voltages)
    assert not np.array_equal(a.voltages, c.voltages)


def test_from_csv_reads_the_contract_and_names_what_is_missing(tmp_path, robot):
    good = tmp_path / "plan.csv"
    good.write_text(
        "t_s,x_m,y_m,psi_rad,xdot_m_s,ydot_m_s,psidot_rad_s,U1_V,U2_V,U3_V,U4_V\n"
        "0,0,0,0,0,0,0,0,0,0,0\n1,1,0,0,0,0,0,1,1,1,1\n",
        encoding="utf-8",
    )
    f = TrajectoryFollower.from_csv(robot, good)
    assert f.use_plan_voltages and f.plan.t_end == 1.0
    assert f.command(2.0, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0)).tolist() == [0.0] * 4  # held
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,x_m,y_m\n0,0,0\n1,1,0\n", encoding="utf-8")
    with pytest.raises(DataFormatError, match=r"bad\.csv.*missing psi_rad, xdot_m_s"):
        TrajectoryFollower.from_csv(robot, bad)
    back = tmp_path / "back.csv"
    back.write_text(
        "t_s,x_m,y_m,psi_rad,xdot_m_s,ydot_m_s,psidot_rad_s\n0,0,0,0,0,0,0\n0,1,0,0,0,0,0\n",
        encoding="utf-8",
    )
    with pytest.raises(DataFormatError, match="row 2 has t_s = 0"):
        TrajectoryFollower.from_csv(robot, back)
