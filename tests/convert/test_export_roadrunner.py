"""Road Runner export against Road Runner's MecanumKinematics formulas (written from its
documentation: leftFront = vx − L vy − T ω, leftBack = vx + L vy − T ω, rightBack =
vx − L vy + T ω, rightFront = vx + L vy + T ω, in length units per second)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from convert_support import assert_rates_equal, asymmetric_mecanum

from mecanum.convert import read_roadrunner, roadrunner_parameters, to_roadrunner
from mecanum.convert.roadrunner import LENGTH_UNITS
from mecanum.errors import ConfigError
from mecanum.geometry import mecanum_robot, preset
from mecanum.kinematics import KinematicModel

COUNTS = 42.0  # a NEO's hall encoder: 42 counts per motor revolution


def road_runner_wheel_rates(params: dict, twists: np.ndarray, units: str) -> np.ndarray:
    """Road Runner's inverse kinematics → mecanum's wheel order, as wheel rates [rad/s].

    Its kinematics takes lengths in ``units`` (twists converted); its wheel velocities are
    surface speeds, in ticks per second v / inPerTick, a wheel turning once per
    ticksPerWheelRev ticks.
    """
    unit = LENGTH_UNITS[units]
    track = params["inPerTick"] * params["trackWidthTicks"]
    lateral = params["inPerTick"] / params["lateralInPerTick"]
    vx, vy, w = twists[:, 0] / unit, twists[:, 1] / unit, twists[:, 2]
    left_front = vx - vy * lateral - w * track
    left_back = vx + vy * lateral - w * track
    right_back = vx - vy * lateral + w * track
    right_front = vx + vy * lateral + w * track
    ticks = np.stack([left_front, right_front, left_back, right_back], axis=1) / params["inPerTick"]
    return ticks * 2 * math.pi / params["ticksPerWheelRev"]


ROBOTS = {
    "competition": preset("competition"),
    "thesis": preset("thesis"),
    "30 deg rollers": mecanum_robot(
        l1=0.2, l2=0.2, d1=0.15, d2=0.15, radius=0.05, roller_angles_deg=(30, -30, -30, 30)
    ),
}


@pytest.mark.parametrize("units", ["in", "m"])
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_road_runner_formulas_reproduce_mecanums_rates(name, units, twists):
    robot = ROBOTS[name]
    p = roadrunner_parameters(robot, COUNTS, units)
    got = road_runner_wheel_rates(p, twists, units)
    assert_rates_equal(got, KinematicModel(robot).inverse(twists), f"{name} {units}")


def test_lateral_multiplier_is_the_roller_angle():
    """L = cot δ and T = l L + d: δ = atan(1/L) reproduces a measured multiplier exactly."""
    p = roadrunner_parameters(ROBOTS["30 deg rollers"], COUNTS, "m")
    assert p["lateralMultiplier"] == pytest.approx(math.sqrt(3), rel=1e-15)
    assert p["trackWidth"] == pytest.approx(0.2 * math.sqrt(3) + 0.15, rel=1e-15)
    assert roadrunner_parameters(preset("competition"), COUNTS)["lateralMultiplier"] == 1.0


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_round_trip(name, twists):
    robot = ROBOTS[name]
    ratio = robot.motor.gear_ratio if robot.motor else 1.0
    back = read_roadrunner(to_roadrunner(robot, COUNTS), ticks_per_wheel_rev=COUNTS * ratio)
    assert_rates_equal(KinematicModel(back).inverse(twists),
                       KinematicModel(robot).inverse(twists), name)  # fmt: skip


def test_feedforward_in_ticks():
    """kV [V per tick/s] times the free speed in ticks/s is the nominal voltage."""
    p = roadrunner_parameters(preset("competition"), COUNTS)
    assert p["kV"] * p["maxWheelVel"] / p["inPerTick"] == pytest.approx(12.0, rel=1e-14)
    assert p["kS"] == 0.0 and p["kA"] > 0


@pytest.mark.parametrize(
    ("robot", "words"),
    [
        (asymmetric_mecanum(), "Road Runner assumes the centre of mass G midway"),
        (asymmetric_mecanum(radii=(0.05, 0.06, 0.05, 0.05)), "Road Runner takes one wheel"),
        (preset("kiwi"), "four Mecanum wheels"),
    ],
)
def test_robots_road_runner_cannot_represent_are_refused(robot, words):
    with pytest.raises(ConfigError, match=words):
        roadrunner_parameters(robot, COUNTS)


@pytest.mark.parametrize(("counts", "units"), [(0.0, "in"), (-5.0, "in"), (42.0, "ft")])
def test_bad_options(counts, units):
    with pytest.raises(ConfigError):
        roadrunner_parameters(preset("competition"), counts, units)
