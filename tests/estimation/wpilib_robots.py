"""WPILib's Mecanum kinematics as mecanum robots, for the ported WPILib tests.

WPILib's ``MecanumDriveKinematics`` takes four wheel positions in the order front-left,
front-right, rear-left, rear-right and gives each slot its roller pattern whatever the
position; wheel positions are surface distances [m]. The same robot in mecanum: wheel
radius 1 m (so an encoder angle in rad is WPILib's distance in m) and roller angles
+45°, −45°, −45°, +45° in that order (``docs/conventions.md``, "Converting to other tools").
"""

from __future__ import annotations

import math

from mecanum.geometry import RobotSpec, WheelSpec

_NAMES = ("front_left", "front_right", "rear_left", "rear_right")
_ROLLERS = (math.pi / 4, -math.pi / 4, -math.pi / 4, math.pi / 4)


def wpilib_robot(fl, fr, rl, rr) -> RobotSpec:
    """The robot of ``MecanumDriveKinematics(fl, fr, rl, rr)`` (positions in m)."""
    wheels = tuple(
        WheelSpec(name=n, x=float(p[0]), y=float(p[1]), radius=1.0, roller_angle=d)
        for n, p, d in zip(_NAMES, (fl, fr, rl, rr), _ROLLERS, strict=True)
    )
    return RobotSpec(name="wpilib", wheels=wheels)
