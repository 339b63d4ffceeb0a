"""A trailer's axle path made drivable (flatness) and steered closed loop, forwards and back.

The facts: the towing dynamics driven by the flat robot motion put the axle on the path
(an independent model of the same mechanism); the refusals name what and where (a cusp, a
jackknife, a motor limit); reversing, which is unstable open loop, converges closed loop.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.control import (
    TrailerPathRefused,
    TrailerSteering,
    plan_trailer_path,
    steer_trailer,
)
from mecanum.errors import ConfigError
from mecanum.geometry import preset
from mecanum.trailers import TrailerSpec
from mecanum.trajectory import ExpressionTrajectory

T_PATH = 4.0
S = f"(10*(t/{T_PATH})**3-15*(t/{T_PATH})**4+6*(t/{T_PATH})**5)"
#: An S of 1 m reversed, curvature up to ~2.6 1/m.
S_PATH = (f"-1*{S}", f"0.066*sin(2*pi*{S})")

#: RK4 at 50 ms on the smooth prescribed motion (the axle's deviation is O(h⁴)) [m].
FLATNESS_TOL = 1e-4


@pytest.fixture(scope="module")
def robot():
    return preset("competition")


@pytest.fixture(scope="module")
def trailer():
    return TrailerSpec(
        rod_length=0.6,
        half_track=0.2,
        wheel_radius=0.05,
        wheel_type="conventional",
        joint="fixed",
        robot_hitch=(-0.3, 0.0),
        mass=5.0,
        inertia=0.15,
    )


@pytest.fixture(scope="module")
def plan(robot, trailer):
    return plan_trailer_path(
        robot,
        trailer,
        ExpressionTrajectory(*S_PATH),
        t_end=T_PATH,
        dt=0.05,
        reverse=True,
        step=0.05,
    )


def test_flat_robot_motion_puts_the_axle_on_the_path(plan, trailer):
    assert plan.checks["open_loop_axle_deviation_m"] < FLATNESS_TOL
    # Reversing: the trailer's heading points away from the motion, the hitch L ahead of it.
    k = plan.t.size // 3
    motion = math.atan2(*np.gradient(plan.axle, plan.t, axis=0)[k, ::-1])
    assert abs(math.remainder(motion - plan.theta[k] - math.pi, 2 * math.pi)) < 1e-2
    hitch = plan.axle[k] + 0.6 * np.array([math.cos(plan.theta[k]), math.sin(plan.theta[k])])
    psi = plan.robot_pose[k, 2]
    g = hitch - np.array([-0.3 * math.cos(psi), -0.3 * math.sin(psi)])
    np.testing.assert_allclose(plan.robot_pose[k, :2], g, atol=1e-12)
    assert plan.checks["peak_voltage_V"] < 12.0
    assert 2.0 < plan.checks["max_curvature_1_m"] < 3.2


def test_towing_forwards_the_trailer_trails_its_direction_of_motion(robot, trailer):
    path = ExpressionTrajectory("0.5*t", "0.2*sin(t)")
    fwd = plan_trailer_path(robot, trailer, path, t_end=2.0, dt=0.1, limits=False)
    back = plan_trailer_path(robot, trailer, path, t_end=2.0, dt=0.1, reverse=True, limits=False)
    direction = np.arctan2(0.2 * np.cos(fwd.t), 0.5)
    np.testing.assert_allclose(fwd.theta, direction, atol=1e-12)
    np.testing.assert_allclose(np.cos(back.theta - fwd.theta), -1.0, atol=1e-12)
    assert np.all(fwd.speed > 0) and np.all(back.speed < 0)
    # κ of y = 0.2 sin(2x) at x = 0: y'' / (1 + y'²)^1.5 = 0 there, −0.8 sin(2x)/… elsewhere.
    x = 0.5 * fwd.t
    kappa = -0.8 * np.sin(2 * x) / (1 + (0.4 * np.cos(2 * x)) ** 2) ** 1.5
    np.testing.assert_allclose(fwd.curvature, kappa, atol=1e-12)


def test_reversing_converges_closed_loop_on_the_kinematic_model(plan):
    run = steer_trailer(
        TrailerSteering(plan),
        model="kinematic",
        rate=20.0,
        step=0.05,
        settle=0.0,
        initial_offset=(0.0, 0.02, 0.0),
    )
    err = run.axle_error
    assert err[0] == pytest.approx(0.02, rel=1e-9)
    assert err[-1] < 0.1 * err[0]


def test_a_cusp_is_refused_with_its_time(robot, trailer):
    path = ExpressionTrajectory("(t-1)**3", "0")  # stops at t = 1 and goes on
    with pytest.raises(TrailerPathRefused, match=r"stops at t = 1 s") as e:
        plan_trailer_path(robot, trailer, path, t_end=2.0, dt=0.05, limits=False)
    assert e.value.kind == "cusp" and e.value.t == pytest.approx(1.0)


def test_a_jackknife_is_refused_where_it_happens(robot, trailer):
    path = ExpressionTrajectory(f"-2*{S}", f"0.324*sin(2*pi*{S})")  # heading swings ±46°
    with pytest.raises(TrailerPathRefused, match="jackknife") as e:
        plan_trailer_path(
            robot, trailer, path, t_end=T_PATH, dt=0.05, reverse=True, heading="fixed", limits=False
        )
    assert e.value.kind == "jackknife" and 0 < e.value.t < T_PATH
    ok = plan_trailer_path(
        robot,
        trailer,
        path,
        t_end=T_PATH,
        dt=0.05,
        reverse=True,
        heading="fixed",
        heading_offset=math.radians(46.0),
        limits=False,
    )
    assert ok.checks["max_articulation_rad"] < math.pi / 2


def test_motor_limits_are_refused_naming_the_wheel(robot, trailer):
    fast = "(10*(t/0.8)**3-15*(t/0.8)**4+6*(t/0.8)**5)"
    path = ExpressionTrajectory(f"-1*{fast}", f"0.066*sin(2*pi*{fast})")
    with pytest.raises(TrailerPathRefused, match=r"wheel \d .* needs \|voltage\|") as e:
        plan_trailer_path(robot, trailer, path, t_end=0.8, dt=0.05, reverse=True, step=0.05)
    assert e.value.kind == "voltage" and e.value.wheel in (1, 2, 3, 4)


def test_only_the_on_axle_trailer(robot):
    free = TrailerSpec(
        rod_length=0.3, half_track=0.1, wheel_radius=0.05, wheel_type="conventional", joint="free"
    )
    with pytest.raises(ConfigError, match="scenario 2"):
        plan_trailer_path(robot, free, ExpressionTrajectory("t", "0"), t_end=1.0)


def test_steering_on_the_towing_dynamics_with_a_heavier_trailer(robot, trailer):
    import dataclasses

    short = "(10*(t/1.5)**3-15*(t/1.5)**4+6*(t/1.5)**5)"
    path = ExpressionTrajectory(f"0.4*{short}", f"0.1*{short}**2")
    plan = plan_trailer_path(robot, trailer, path, t_end=1.5, dt=0.1, step=0.1)
    heavy = dataclasses.replace(trailer, mass=6.0, inertia=0.18)
    run = steer_trailer(
        TrailerSteering(plan),
        model="dynamic",
        rate=20.0,
        step=0.05,
        settle=0.0,
        plant_trailer=heavy,
    )
    assert run.voltages.shape == (run.t.size, 4)
    assert run.figures["max_axle_error_m"] < 0.01
    with pytest.raises(ConfigError, match="rod length and hitches"):
        steer_trailer(
            TrailerSteering(plan), plant_trailer=dataclasses.replace(trailer, rod_length=0.5)
        )
