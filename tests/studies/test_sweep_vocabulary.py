"""The sweep's parameter names are the robot file's keys: one vocabulary, not two.

The sweep reads the robot file's own key table (:mod:`mecanum.robot_keys`, which
``tests/io/test_robot_keys.py`` checks against what the reader and writer really do); here
the independent fact is the specs' fields themselves (``dataclasses.fields``).
"""

from __future__ import annotations

import dataclasses
import inspect

from mecanum.geometry import BodySpec, WheelSpec
from mecanum.motor import MotorSpec
from mecanum.studies.sweep import vocabulary


def test_every_key_sets_a_field_of_its_spec():
    wheel = {f.name for f in dataclasses.fields(WheelSpec)}
    body = {f.name for f in dataclasses.fields(BodySpec)}
    motor = set(inspect.signature(MotorSpec).parameters)
    assert set(vocabulary.robot_file_fields("wheels").values()) <= wheel
    assert set(vocabulary.robot_file_fields("body").values()) <= body
    assert set(vocabulary.robot_file_fields("motor").values()) <= motor


def test_the_parameter_tables_come_from_the_robot_file_keys():
    wheels = vocabulary.robot_file_fields("wheels")
    assert vocabulary.WHEEL_FIELDS == wheels
    assert set(vocabulary.ALL_WHEEL_KEYS) == set(wheels) - {"x_m", "y_m", "heading_deg"}
    assert vocabulary.BODY_FIELDS == {
        f"body.{k}": v for k, v in vocabulary.robot_file_fields("body").items()
    }
    # every motor key but the limits, the keys of both forms first
    motor = vocabulary.robot_file_fields("motor")
    assert set(vocabulary.MOTOR_KEYS) == set(motor) - {"max_current_A", "max_speed_rad_s"}
    assert list(vocabulary.MOTOR_KEYS)[:3] == ["nominal_voltage_V", "gear_ratio", "efficiency"]
    assert vocabulary.MOTOR_LIMIT_FIELDS == ("max_current", "max_speed")
