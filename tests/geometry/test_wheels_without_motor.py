"""RobotSpec.wheels_without_motor: the one "needs a motor for every wheel" query."""

from __future__ import annotations

import dataclasses

from mecanum import preset
from mecanum.motor import MAXON_DCX16S


def test_every_wheel_driven_by_the_robot_motor():
    assert preset("thesis").wheels_without_motor() == ()


def test_no_motor_at_all_lists_every_wheel_1_based():
    robot = dataclasses.replace(preset("thesis"), motor=None)
    assert robot.wheels_without_motor() == (1, 2, 3, 4)


def test_own_motors_count_and_the_rest_are_listed():
    robot = dataclasses.replace(preset("thesis"), motor=None)
    wheels = list(robot.wheels)
    wheels[0] = dataclasses.replace(wheels[0], motor=MAXON_DCX16S)
    wheels[2] = dataclasses.replace(wheels[2], motor=MAXON_DCX16S)
    robot = dataclasses.replace(robot, wheels=tuple(wheels))
    assert robot.wheels_without_motor() == (2, 4)
    # The same answer as asking motor_of wheel by wheel (0-based there).
    assert robot.wheels_without_motor() == tuple(
        i + 1 for i in range(robot.n_wheels) if robot.motor_of(i) is None
    )
