"""Converters: a robot to the files of WPILib, Road Runner, ROS 2 and URDF, and a URDF back.

:func:`export_robot` writes a robot for a target tool (``mecanum export --to T``); each
target's module documents the tool's formulas and how mecanum's model maps onto them, and
refuses, naming every reason, a robot the tool cannot represent. :func:`from_urdf` reads a
URDF's wheel joints into a robot (``mecanum import --from urdf``). Each export has a reader
(``read_*``) that gives the robot back, so that the round trip is tested.
"""

from __future__ import annotations

from mecanum.convert.feedforward import FeedforwardGains, feedforward_gains
from mecanum.convert.roadrunner import read_roadrunner, roadrunner_parameters, to_roadrunner
from mecanum.convert.ros2 import (
    read_ros2_mecanum,
    read_ros2_omni,
    ros2_mecanum_parameters,
    to_ros2_mecanum,
    to_ros2_omni,
)
from mecanum.convert.urdf import UrdfImport, from_urdf, to_urdf
from mecanum.convert.wpilib import (
    read_wpilib_java,
    read_wpilib_python,
    to_wpilib_java,
    to_wpilib_python,
)
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec

__all__ = [
    "TARGETS",
    "FeedforwardGains",
    "UrdfImport",
    "export_robot",
    "feedforward_gains",
    "from_urdf",
    "read_roadrunner",
    "read_ros2_mecanum",
    "read_ros2_omni",
    "read_wpilib_java",
    "read_wpilib_python",
    "roadrunner_parameters",
    "ros2_mecanum_parameters",
    "to_roadrunner",
    "to_ros2_mecanum",
    "to_ros2_omni",
    "to_urdf",
    "to_wpilib_java",
    "to_wpilib_python",
]

#: The targets of :func:`export_robot`, with what each writes.
TARGETS = {
    "wpilib": "WPILib MecanumDriveKinematics constants and a feedforward (Python or Java)",
    "roadrunner": "Road Runner 1.0 MecanumDrive.Params (Java fields)",
    "ros2-mecanum": "ros2_controllers mecanum_drive_controller parameters (YAML)",
    "ros2-omni": "ros2_controllers omni_wheel_drive_controller parameters (YAML)",
    "urdf": "a URDF of the chassis, the wheel joints and their rollers",
}


def export_robot(
    robot: RobotSpec,
    target: str,
    *,
    language: str = "python",
    counts_per_rev: float | None = None,
    units: str = "in",
    base_frame: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> str:
    """The text of ``robot`` for ``target`` (a key of :data:`TARGETS`).

    Parameters
    ----------
    robot : RobotSpec
    target : str
    language : {"python", "java"}
        wpilib only.
    counts_per_rev : float
        roadrunner only, required: encoder ticks per motor revolution.
    units : {"in", "m", "mm", "cm"}
        roadrunner only: the length unit.
    base_frame : (x, y, θ)
        ros2-mecanum only: the ROS base frame's pose in the body frame, from G [m, rad].

    Raises
    ------
    ConfigError
        For an unknown target or option, or a robot the target cannot represent (every
        reason).
    """
    if target == "wpilib":
        if language not in ("python", "java"):
            raise ConfigError(f"language must be 'python' or 'java', got {language!r}")
        return to_wpilib_python(robot) if language == "python" else to_wpilib_java(robot)
    if target == "roadrunner":
        if counts_per_rev is None:
            raise ConfigError(
                "Road Runner's parameters need the encoder counts per motor revolution"
            )
        return to_roadrunner(robot, counts_per_rev, units)
    if target == "ros2-mecanum":
        return to_ros2_mecanum(robot, base_frame)
    if target == "ros2-omni":
        return to_ros2_omni(robot)
    if target == "urdf":
        return to_urdf(robot)
    raise ConfigError(f"unknown export target {target!r} (targets: {', '.join(TARGETS)})")
