"""ROS 2 exports against ros2_controllers' formulas, written from the controllers' source:

mecanum_drive_controller: the base twist moved to the wheels' centre,
(vx_c, vy_c) = Rot(θ)(vx, vy) + ω (y_o, −x_o) with (x_o, y_o, θ) = base_frame_offset, then
FL = (vx_c − vy_c − k ω)/r, FR = (vx_c + vy_c + k ω)/r, RR = (vx_c − vy_c + k ω)/r,
RL = (vx_c + vy_c − k ω)/r. omni_wheel_drive_controller: wheel i at α_i = offset + 2πi/n
turns at (sin α_i vx − cos α_i vy − ρ ω)/r.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from convert_support import assert_rates_equal, asymmetric_mecanum

from mecanum.convert import read_ros2_mecanum, read_ros2_omni, to_ros2_mecanum, to_ros2_omni
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec, WheelSpec, kiwi, preset, x_drive
from mecanum.kinematics import KinematicModel


def mecanum_controller(params: dict, base_twists: np.ndarray) -> dict[str, np.ndarray]:
    """Wheel rates [rad/s] by joint name, as mecanum_drive_controller computes them."""
    kin = params["kinematics"]
    off = kin["base_frame_offset"]
    r, k = kin["wheels_radius"], kin["sum_of_robot_center_projection_on_X_Y_axis"]
    vx, vy, w = base_twists.T
    c, s = math.cos(off["theta"]), math.sin(off["theta"])
    vxc = c * vx - s * vy + off["y"] * w
    vyc = s * vx + c * vy - off["x"] * w
    return {
        params["front_left_wheel_command_joint_name"]: (vxc - vyc - k * w) / r,
        params["front_right_wheel_command_joint_name"]: (vxc + vyc + k * w) / r,
        params["rear_right_wheel_command_joint_name"]: (vxc - vyc + k * w) / r,
        params["rear_left_wheel_command_joint_name"]: (vxc + vyc - k * w) / r,
    }


def omni_controller(params: dict, twists: np.ndarray) -> dict[str, np.ndarray]:
    names = params["wheel_names"]
    n = len(names)
    vx, vy, w = twists.T
    out = {}
    for i, name in enumerate(names):
        a = params["wheel_offset"] + 2 * math.pi * i / n
        out[name] = (math.sin(a) * vx - math.cos(a) * vy - w * params["robot_radius"]) / params[
            "wheel_radius"
        ]
    return out


def _params(text: str) -> dict:
    data = yaml.safe_load(text)
    (controller,) = data
    return data[controller]["ros__parameters"]


def _twist_at_G(base_twists: np.ndarray, base_frame) -> np.ndarray:
    """The body twist at G of a twist given in a base frame at pose base_frame from G."""
    bx, by, bt = base_frame
    c, s = math.cos(bt), math.sin(bt)
    vx, vy, w = base_twists.T
    return np.stack([c * vx - s * vy + w * by, s * vx + c * vy - w * bx, w], axis=1)


@pytest.mark.parametrize(
    ("robot", "base_frame"),
    [
        (preset("competition"), (0.0, 0.0, 0.0)),
        (asymmetric_mecanum(), (0.0, 0.0, 0.0)),
        (asymmetric_mecanum(), (0.12, -0.05, 0.0)),
        (asymmetric_mecanum(), (0.12, -0.05, 0.3)),
    ],
)
def test_mecanum_controller_reproduces_mecanums_rates(robot, base_frame, twists):
    params = _params(to_ros2_mecanum(robot, base_frame))
    ros = mecanum_controller(params, twists)
    ours = KinematicModel(robot).inverse(_twist_at_G(twists, base_frame))
    got = np.stack([ros[w.name] for w in robot.wheels], axis=1)
    assert_rates_equal(got, ours, str(base_frame))


def test_literal_reading_of_base_frame_offset_is_wrong(twists):
    """The offset read as 'the centre's position in the base frame' (the vector reversed)
    gives wrong rates wherever the robot turns: the conversion docs/conventions.md states."""
    robot = asymmetric_mecanum()
    params = _params(to_ros2_mecanum(robot))
    off = params["kinematics"]["base_frame_offset"]
    params["kinematics"]["base_frame_offset"] = {"x": -off["x"], "y": -off["y"], "theta": 0.0}
    ros = mecanum_controller(params, twists)
    got = np.stack([ros[w.name] for w in robot.wheels], axis=1)
    err = np.abs(got - KinematicModel(robot).inverse(twists)).max()
    assert err > 1.0  # rad/s: 2 |offset| ω / r at ω up to 6 rad/s, r = 5 cm


@pytest.mark.parametrize("robot", [kiwi(), x_drive(), kiwi(radius_to_wheel=0.2)])
def test_omni_controller_reproduces_mecanums_rates_with_the_stated_signs(robot, twists):
    text = to_ros2_omni(robot)
    params = _params(text)
    ros = omni_controller(params, twists)
    # mecanum's kiwi rolls along the anticlockwise tangent: every joint is inverted
    assert "invert the" in text
    got = np.stack([-ros[w.name] for w in robot.wheels], axis=1)
    assert_rates_equal(got, KinematicModel(robot).inverse(twists), robot.name)


def test_omni_wheels_along_the_clockwise_tangent_need_no_inversion(twists):
    wheels = tuple(
        WheelSpec(name=f"w{i}", x=0.2 * math.cos(a), y=0.2 * math.sin(a), radius=0.04,
                  roller_angle=math.pi / 2, heading=a - math.pi / 2)
        for i, a in enumerate(math.radians(d) for d in (30, 150, 270)))  # fmt: skip
    robot = RobotSpec(name="cw", wheels=wheels)
    text = to_ros2_omni(robot)
    assert "invert the" not in text
    ros = omni_controller(_params(text), twists)
    got = np.stack([ros[w.name] for w in robot.wheels], axis=1)
    assert_rates_equal(got, KinematicModel(robot).inverse(twists), "cw")


@pytest.mark.parametrize("robot", [preset("competition"), asymmetric_mecanum()])
def test_mecanum_round_trip(robot, twists):
    back = read_ros2_mecanum(to_ros2_mecanum(robot))
    assert_rates_equal(KinematicModel(back).inverse(twists), KinematicModel(robot).inverse(twists))
    assert [w.name for w in back.wheels] == [w.name for w in robot.wheels]


def test_omni_round_trip_in_the_controllers_directions(twists):
    robot = kiwi()
    back = read_ros2_omni(to_ros2_omni(robot))
    by_name = {w.name: i for i, w in enumerate(back.wheels)}
    ours = KinematicModel(robot).inverse(twists)
    theirs = KinematicModel(back).inverse(twists)
    got = np.stack([-theirs[:, by_name[w.name]] for w in robot.wheels], axis=1)
    assert_rates_equal(got, ours)


def test_yaml_floats_are_floats():
    params = _params(to_ros2_mecanum(asymmetric_mecanum(), (1e-5, 0.0, 0.0)))
    assert isinstance(params["kinematics"]["base_frame_offset"]["x"], float)


@pytest.mark.parametrize(
    ("robot", "fn", "words"),
    [
        (preset("thesis"), to_ros2_omni, "takes omni wheels"),
        (asymmetric_mecanum(delta=30.0), to_ros2_mecanum, "assumes roller angles"),
        (preset("kiwi"), to_ros2_mecanum, "four Mecanum wheels"),
    ],
)
def test_robots_the_controllers_cannot_represent_are_refused(robot, fn, words):
    with pytest.raises(ConfigError, match=words):
        fn(robot)
