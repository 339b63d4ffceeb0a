"""mecanum: exact models of omnidirectional wheeled robots and the trailers they tow.

Robots with Mecanum or omni wheels of any roller angle and any layout: their kinematics,
dynamics, energy-optimal actuation within real motor limits, robot–trailer systems, and
their verification against logged runs — each checked against closed forms, independent
derivations and other tools. The command line ``mecanum`` (``docs/cli.md``) runs the same
library; ``docs/api.md`` lists every public name.

The main entry points are importable from here:

* robots: :func:`load_robot` (a preset name or a robot file, as ``--robot`` takes it),
  :func:`preset`, :func:`preset_names`, :class:`RobotSpec`, :class:`WheelSpec`,
  :class:`BodySpec`, :class:`MotorSpec`, :func:`mecanum_robot`, :func:`kiwi`, :func:`x_drive`;
* kinematics: :class:`KinematicModel`, :func:`inverse_kinematics`,
  :func:`inverse_kinematics_world`, :func:`forward_kinematics`, :func:`least_squares_forward`;
* motion in time: :func:`simulate_forward`, :func:`inverse_trajectory`,
  :func:`simulate_dynamics`, :class:`DynamicModel`, :class:`ExpressionTrajectory`,
  :func:`parse_expression`;
* actuation: :func:`allocate`, :func:`compare_allocations`, :class:`ActuatorLimits`;
* trailers: :func:`load_trailer`, :class:`TrailerSpec`, :func:`simulate_trailer`;
* files and verification: :func:`read_timeseries_csv`, :func:`write_timeseries_csv`,
  :func:`load_measured_run`, :func:`check_mounting`;
* errors: :class:`MecanumError` and its subclasses (input problems are
  :class:`InputError`, failed computations :class:`ComputationError`).

Importing :mod:`mecanum` is light: numpy and scipy's linear algebra only. Every entry point
above outside the kinematics is loaded on first use (module ``__getattr__``); plotting,
the report, sympy and numba are imported by the functions that need them.

>>> import mecanum
>>> robot = mecanum.load_robot("thesis")          # or a robot file: "my-robot.toml"
>>> mecanum.inverse_kinematics(robot, [0.1, 0.0, 0.0]).round(9)   # 0.1 m/s forward
array([10., 10., 10., 10.])
>>> run = mecanum.simulate_forward(robot, [lambda t: 0.0, lambda t: t, lambda t: t],
...                                t_end=10.0, dt=5.0)
>>> run.pose[-1, 0].round(12)                     # thesis Fig 2.4: x = R t²/4
np.float64(0.25)
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

from mecanum.errors import (
    ComputationError,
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
from mecanum.geometry import (
    BodySpec,
    RobotSpec,
    WheelSpec,
    kiwi,
    mecanum_robot,
    preset,
    preset_names,
    x_drive,
)
from mecanum.kinematics import (
    KinematicModel,
    forward_kinematics,
    inverse_kinematics,
    inverse_kinematics_world,
    least_squares_forward,
)
from mecanum.motor import MotorSpec

if TYPE_CHECKING:  # the lazy names, for type checkers and editors
    from mecanum.allocation import ActuatorLimits, allocate, compare_allocations
    from mecanum.articulated import TrailerSpec, simulate_trailer
    from mecanum.dynamics import DynamicModel
    from mecanum.expressions import parse_expression
    from mecanum.io import read_timeseries_csv, write_timeseries_csv
    from mecanum.io.measured import load_measured_run
    from mecanum.io.robot_file import load_robot
    from mecanum.io.trailer_file import load_trailer
    from mecanum.simulate import inverse_trajectory, simulate_dynamics, simulate_forward
    from mecanum.trajectory import ExpressionTrajectory
    from mecanum.verify.mounting import check_mounting

#: The entry points loaded on first use: name → the module that defines it.
_LAZY = {
    "ActuatorLimits": "mecanum.allocation",
    "allocate": "mecanum.allocation",
    "compare_allocations": "mecanum.allocation",
    "TrailerSpec": "mecanum.articulated",
    "simulate_trailer": "mecanum.articulated",
    "DynamicModel": "mecanum.dynamics",
    "parse_expression": "mecanum.expressions",
    "read_timeseries_csv": "mecanum.io",
    "write_timeseries_csv": "mecanum.io",
    "load_measured_run": "mecanum.io.measured",
    "load_robot": "mecanum.io.robot_file",
    "load_trailer": "mecanum.io.trailer_file",
    "inverse_trajectory": "mecanum.simulate",
    "simulate_dynamics": "mecanum.simulate",
    "simulate_forward": "mecanum.simulate",
    "ExpressionTrajectory": "mecanum.trajectory",
    "check_mounting": "mecanum.verify.mounting",
}


def __getattr__(name: str) -> Any:
    """A lazy entry point (:data:`_LAZY`), imported on first use and kept."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mecanum' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "ActuatorLimits",
    "BodySpec",
    "ComputationError",
    "ConfigError",
    "DataFormatError",
    "DomainError",
    "DynamicModel",
    "ExpressionError",
    "ExpressionTrajectory",
    "InputError",
    "KinematicModel",
    "MecanumError",
    "MotorSpec",
    "RobotSpec",
    "ShapeError",
    "SimulationError",
    "SingularConfigurationError",
    "TrailerSpec",
    "WheelSpec",
    "__version__",
    "allocate",
    "check_mounting",
    "compare_allocations",
    "forward_kinematics",
    "inverse_kinematics",
    "inverse_kinematics_world",
    "inverse_trajectory",
    "kiwi",
    "least_squares_forward",
    "load_measured_run",
    "load_robot",
    "load_trailer",
    "mecanum_robot",
    "parse_expression",
    "preset",
    "preset_names",
    "read_timeseries_csv",
    "simulate_dynamics",
    "simulate_forward",
    "simulate_trailer",
    "write_timeseries_csv",
    "x_drive",
]
