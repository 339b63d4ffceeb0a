"""mecanum: exact models of omnidirectional wheeled robots.

Kinematics of robots with Mecanum or omni wheels of any roller angle and any
layout (and, in later releases, their dynamics, energy-optimal actuation and
robot-trailer systems), checked against closed forms, independent derivations
and other tools.

Importing :mod:`mecanum` is light: numpy and scipy only. Plotting, the report,
sympy and numba are imported by the functions that need them.

>>> import mecanum
>>> robot = mecanum.preset("thesis")
>>> mecanum.inverse_kinematics(robot, [0.1, 0.0, 0.0]).round(9)   # 0.1 m/s forward
array([10., 10., 10., 10.])
"""

from __future__ import annotations

__version__ = "0.1.0"

from mecanum.errors import (
    ConfigError,
    DataFormatError,
    DomainError,
    ExpressionError,
    InputError,
    MecanumError,
    ShapeError,
    SimulationError,
    SingularConfigurationError,
)
from mecanum.geometry import RobotSpec, WheelSpec, preset, preset_names
from mecanum.kinematics import (
    KinematicModel,
    forward_kinematics,
    inverse_kinematics,
    inverse_kinematics_world,
    least_squares_forward,
)

__all__ = [
    "ConfigError",
    "DataFormatError",
    "DomainError",
    "ExpressionError",
    "InputError",
    "KinematicModel",
    "MecanumError",
    "RobotSpec",
    "ShapeError",
    "SimulationError",
    "SingularConfigurationError",
    "WheelSpec",
    "__version__",
    "forward_kinematics",
    "inverse_kinematics",
    "inverse_kinematics_world",
    "least_squares_forward",
    "preset",
    "preset_names",
]
