"""The planner and the re-timing against closed forms and an independent feasibility check.

Every output row of a plan is re-checked with the reduced dynamics and a linear programme of
its own (scipy's linprog): some torque split meets the voltage (back-EMF included) and the
traction limits. The time law along a straight line is compared with the bang-bang closed
form (traction only) and the cruise speed with the motor's free speed (back-EMF).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from mecanum.allocation import ActuatorLimits
from mecanum.dynamics.reduced import DynamicModel
from mecanum.dynamics.traction import STANDARD_GRAVITY, static_normal_loads
from mecanum.errors import ComputationError, ConfigError
from mecanum.geometry import preset
from mecanum.motor import DriveGains
from mecanum.planning import SampledPath, check_trajectory, plan, retime

#: Relative slack of the independent LP: the planner's bounded QP lands on active bounds to
#: ~1e-9; its rows are certified to FEASIBLE_RTOL = 1e-9 of the limits.
LP_RTOL = 1e-7
#: The discrete time law converges at first order in the grid spacing: with 400 grid points
#: on a 4 m line its duration is within this fraction of the continuous optimum.
GRID_RTOL = 5e-3

#: The time-optimal duration through WAYPOINTS [s]: CasADi/IPOPT direct transcription, N = 200.
OPTIMUM_S = 2.185
#: The transcription enforces the limits at its nodes only: it may undercut a motion feasible at
#: every instant by about its discretisation error (2.187 s at N = 100, 2.185 s at N = 200).
TRANSCRIPTION_RTOL = 5e-3

WAYPOINTS = [[0.0, 0.0, 0.0], [2.0, 1.0, math.pi / 2], [4.0, 0.0, 0.0]]


@pytest.fixture(scope="module")
def robot():
    return preset("competition")


@pytest.fixture(scope="module")
def planned(robot):
    return plan(robot, WAYPOINTS, max_evaluations=30)


def independent_split_exists(robot, pose, vel, acc, u_max, mu) -> np.ndarray:
    """Per row, whether some τ with J_Bᵀ τ = b meets |U| ≤ u_max and |λ| ≤ μ N (own LP)."""
    dyn = DynamicModel(robot)
    J = dyn.kinematics.jacobian
    gains = DriveGains.of(robot)
    loads = static_normal_loads(robot)
    jw = np.array([w.inertia_axle for w in robot.wheels])
    rs = np.array([w.radius * math.sin(w.roller_angle) for w in robot.wheels])
    ok = []
    for p, v, a in zip(pose, vel, acc, strict=True):
        c, s = math.cos(p[2]), math.sin(p[2])
        R_T = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
        nu = R_T @ v
        nud = R_T @ a + np.array([nu[2] * nu[1], -nu[2] * nu[0], 0.0])
        b = dyn.reduced_mass @ nud + dyn.bias(nu)
        rate, wacc = J @ nu, J @ nud
        # |τ + c φ̇| ≤ a U and |τ − J_w φ̈| ≤ μ N |R sin δ|: bounds on each τ_i.
        lo = np.maximum(-gains.a * u_max - gains.c * rate, jw * wacc - mu * loads * np.abs(rs))
        hi = np.minimum(gains.a * u_max - gains.c * rate, jw * wacc + mu * loads * np.abs(rs))
        slack = LP_RTOL * np.maximum(np.abs(lo), np.abs(hi))
        res = linprog(
            np.zeros(4),
            A_eq=J.T,
            b_eq=b,
            bounds=list(zip(lo - slack, hi + slack, strict=True)),
            method="highs",
        )
        ok.append(res.status == 0)
    return np.array(ok)


def test_every_planned_row_is_drivable(robot, planned):
    t = planned.sample_times(0.01)
    pose, vel, acc = planned.motion(t)
    ok = independent_split_exists(robot, pose, vel, acc, 12.0, 0.8)
    assert ok.all(), t[~ok]


def test_plan_passes_the_waypoints_at_rest_at_the_ends(planned):
    law = planned.law
    q, _, _ = planned.path.evaluate(np.array([0.0, 1.0, 2.0]))
    np.testing.assert_allclose(q, WAYPOINTS, atol=1e-12)
    assert law.sd[0] == 0.0 and law.sd[-1] == 0.0
    # Not below the optimum, 2.185 s by direct transcription (benchmarks/_transcription.py,
    # CasADi/IPOPT at N = 200; the rows here are feasible, so they cannot beat it by more than
    # the transcription's node-only constraints allow), within 12 % of it on this test's small
    # budget of 30 time laws, and far below WPILib's 2.52 s at 3 m/s, 3 m/s² (infeasible).
    assert OPTIMUM_S * (1 - TRANSCRIPTION_RTOL) < planned.duration < OPTIMUM_S * 1.12


def test_rows_bind_a_limit(planned):
    rows = planned.rows(planned.sample_times(0.01))
    assert rows["solved"].all()
    assert abs(rows["voltages"]).max() == pytest.approx(12.0, rel=1e-6)  # time-optimal: binds


def test_straight_line_traction_bang_bang(robot):
    # Traction only (a voltage no motor reaches): a_max = μ g sin δ for straight-ahead
    # motion with equal loads, λ_i = m a /(4 sin δ); T = 2 √(L / a_max).
    L = 4.0
    path = SampledPath(np.linspace(0, 1, 401), np.outer(np.linspace(0, 1, 401), [L, 0, 0]))
    traj = retime(robot, path, ActuatorLimits(voltage=1e4, friction_coefficient=0.8))
    a_max = 0.8 * STANDARD_GRAVITY * math.sin(math.pi / 4)
    assert traj.duration == pytest.approx(2 * math.sqrt(L / a_max), rel=GRID_RTOL)


def test_straight_line_cruises_at_the_free_speed(robot):
    # Voltage only: the cruise speed is the free speed R U/(k_e N), where the back-EMF
    # takes the whole voltage (no torque needed at constant speed).
    m = robot.motor_of(0)
    v_free = robot.wheels[0].radius * 12.0 / (m.back_emf_constant * m.gear_ratio)
    L = 20.0
    path = SampledPath(np.linspace(0, 1, 401), np.outer(np.linspace(0, 1, 401), [L, 0, 0]))
    traj = retime(robot, path, ActuatorLimits(friction_coefficient=None))
    _, vel, _ = traj.motion(np.linspace(0, traj.duration, 400))
    assert vel[:, 0].max() == pytest.approx(v_free * traj.safety, rel=1e-3)


def test_check_agrees_with_the_plan(robot, planned):
    t = planned.sample_times(0.01)
    pose, vel, acc = planned.motion(t)
    res = check_trajectory(robot, t, pose, vel, acc)
    assert res.feasible and res.max_traction_ratio <= 1 + 1e-9
    faster = check_trajectory(robot, t / 1.2, pose, vel * 1.2, acc * 1.44)
    assert not faster.feasible
    assert {v.limit for v in faster.violations} <= {"voltage", "traction"}
    assert faster.max_traction_ratio > 1.0


def test_coincident_waypoints_and_no_voltage_are_refused(robot):
    with pytest.raises(ConfigError, match="same position"):
        plan(robot, [[0, 0, 0], [0, 0, 1.0]])
    with pytest.raises(ConfigError, match="leaves no voltage"):
        plan(robot, WAYPOINTS, voltage_margin=12.0)


def test_unbounded_speed_is_a_computation_error():
    # The kiwi robot has no motors: it cannot be planned at all (an input problem)...
    with pytest.raises(ConfigError):
        plan(preset("kiwi"), WAYPOINTS)
    # ... and a path speed without any bound on it is refused as a computation.
    robot = preset("competition")
    path = SampledPath([0.0, 1.0], [[0, 0, 0], [1, 0, 0]])
    with pytest.raises(ComputationError):
        retime(robot, path, ActuatorLimits(voltage=None, current=10.0, friction_coefficient=None))


def test_straight_line_current_and_wheel_speed(robot):
    # Current and wheel speed only: a = 4 η N k_t I_max /(R M_xx) (M_xx = m + Σ J_w/R²) up to
    # v = ω_max R, then cruise, then brake: T = L/v + v/a (trapezoidal profile).
    m = robot.motor_of(0)
    R = robot.wheels[0].radius
    i_max, w_max, L = 40.0, 30.0, 6.0
    m_xx = DynamicModel(robot).reduced_mass[0, 0]
    a = 4 * m.efficiency * m.gear_ratio * m.torque_constant * i_max / (R * m_xx)
    v = w_max * R
    path = SampledPath(np.linspace(0, 1, 801), np.outer(np.linspace(0, 1, 801), [L, 0, 0]))
    traj = retime(
        robot,
        path,
        ActuatorLimits(voltage=None, current=i_max, wheel_speed=w_max, friction_coefficient=None),
    )
    expected = L / (v * traj.safety) + v * traj.safety / (a * traj.safety)
    assert traj.duration == pytest.approx(expected, rel=GRID_RTOL)
    rows = traj.rows(traj.sample_times(0.01))
    assert np.abs(rows["currents"]).max() <= i_max * (1 + 1e-9)
    assert np.abs(rows["wheel_rates"]).max() <= w_max * (1 + 1e-9)


def test_keep_out_circle_is_avoided(robot):
    from mecanum.planning import KeepOut

    keep = KeepOut(circles=((1.5, 0.1, 0.5),))
    traj = plan(robot, [[0, 0, 0], [3, 0, 0]], keep_out=keep, max_evaluations=60)
    q = traj.path.evaluate(np.linspace(0, 1, 2001))[0]
    assert keep.depth(q[:, :2]).max() == 0.0
    straight = 2 * math.sqrt(3.0 / (0.8 * STANDARD_GRAVITY * math.sin(math.pi / 4)))
    assert traj.duration > straight  # the detour costs time
    with pytest.raises(ConfigError, match="waypoint 1 lies inside keep-out circle 1"):
        plan(robot, [[1.5, 0, 0], [3, 0, 0]], keep_out=keep)
