"""WPILib export: the generated Python runs with robotpy-wpimath and gives mecanum's rates."""

from __future__ import annotations

import numpy as np
import pytest
from convert_support import assert_rates_equal, asymmetric_mecanum

from mecanum.convert import read_wpilib_java, read_wpilib_python, to_wpilib_java, to_wpilib_python
from mecanum.errors import ConfigError
from mecanum.geometry import preset
from mecanum.kinematics import KinematicModel

wpimath = pytest.importorskip("wpimath")
from wpimath.kinematics import ChassisSpeeds  # noqa: E402

ROBOTS = {
    "competition": preset("competition"),
    "thesis": preset("thesis"),
    "asymmetric": asymmetric_mecanum(),
    "unequal radii": asymmetric_mecanum(radii=(0.05, 0.051, 0.049, 0.0505)),
}


def _run(text: str) -> dict:
    namespace: dict = {}
    exec(compile(text, "<exported>", "exec"), namespace)  # the file a user would import
    return namespace


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_exported_kinematics_reproduce_mecanums_rates(name, twists):
    robot = ROBOTS[name]
    ns = _run(to_wpilib_python(robot))
    kin, radius = ns["KINEMATICS"], np.broadcast_to(ns["WHEEL_RADIUS_M"], 4)
    speeds = np.array([
        [s.frontLeft, s.frontRight, s.rearLeft, s.rearRight]
        for s in (kin.toWheelSpeeds(ChassisSpeeds(*t)) for t in twists)])  # fmt: skip
    assert_rates_equal(speeds / radius, KinematicModel(robot).inverse(twists), name)


def test_exported_feedforward_is_wpilibs_class_with_the_models_gains():
    from mecanum.convert import feedforward_gains

    robot = preset("competition")
    ns = _run(to_wpilib_python(robot))
    ff = ns["FEEDFORWARD"]
    g = feedforward_gains(robot)
    assert ff.getKv() == pytest.approx(g.kV[0], rel=1e-15)
    assert ff.getKa() == pytest.approx(g.kA[0], rel=1e-15)
    assert ns["MAX_WHEEL_SPEED_M_S"] == pytest.approx(g.free_speed[0], rel=1e-15)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_round_trips(name, twists):
    robot = ROBOTS[name]
    expected = KinematicModel(robot).inverse(twists)
    back = read_wpilib_python(to_wpilib_python(robot))
    assert_rates_equal(KinematicModel(back).inverse(twists), expected, "python")
    back = read_wpilib_java(to_wpilib_java(robot))
    assert_rates_equal(KinematicModel(back).inverse(twists), expected, "java")


def test_java_has_the_same_numbers_as_python():
    py, java = to_wpilib_python(ROBOTS["asymmetric"]), to_wpilib_java(ROBOTS["asymmetric"])
    assert "new Translation2d(0.23, 0.21)" in java and "Translation2d(0.23, 0.21)" in py
    assert "public final class MecanumConstants" in java
    # G off the wheels' centre: the wheels need different torques, one kA each
    assert java.count("new SimpleMotorFeedforward(kS, kV, k") == 4
    assert py.count("FEEDFORWARD = SimpleMotorFeedforwardMeters(") == 4
    ns = _run(py)
    assert ns["FRONT_LEFT_KA_V_S2_PER_M"] != ns["REAR_RIGHT_KA_V_S2_PER_M"]
    central = to_wpilib_java(ROBOTS["competition"])
    assert central.count("new SimpleMotorFeedforward(kS, kV, kA)") == 1


def test_without_motor_or_body_no_feedforward():
    text = to_wpilib_python(
        preset("competition").__class__(name="bare", wheels=preset("competition").wheels)
    )
    assert "FEEDFORWARD" not in text and "No motor constants" in text
    _run(text)


@pytest.mark.parametrize(
    ("robot", "words"),
    [
        (preset("kiwi"), "WPILib takes four Mecanum wheels; robot 'kiwi' has 3"),
        (preset("x-drive"), "wheel 1 (front_left): heading_deg must be 0 for WPILib, got 135"),
        (asymmetric_mecanum(delta=30.0), "WPILib assumes roller angles (45°, -45°, -45°, 45°)"),
    ],
)
def test_robots_wpilib_cannot_represent_are_refused(robot, words):
    with pytest.raises(ConfigError, match=words.replace("(", r"\(").replace(")", r"\)")):
        to_wpilib_python(robot)
