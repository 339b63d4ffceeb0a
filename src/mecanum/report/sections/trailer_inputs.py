"""The sidecar and columns of the demo's robot–trailer CSVs, and the inputs of the runs.

The inputs, which the thesis does not give (ERRATA TR11), are those of
:mod:`mecanum.studies.thesis.trailer_inputs`, re-exported here; every section states them.
"""

from __future__ import annotations

import numpy as np

from mecanum.articulated import TrailerRun, TrailerSpec
from mecanum.geometry import RobotSpec
from mecanum.io.results import robot_to_dict
from mecanum.io.trailer_file import trailer_to_dict
from mecanum.report.sections.piece import COMMAND, GENERATOR
from mecanum.studies.thesis.trailer_inputs import (
    HALF_TRACK,
    PHIDOT6_SLOPE,
    ROD_LENGTH,
    SCENARIO_4_PHIDOT6,
    TOW_RATE,
    TOW_SLOPE,
    TOWED_THETA0,
    TR3_BETA0,
    TR3_MARGIN,
    TR3_PHIDOT5,
    TR3_T_END,
    TR3_THETA0,
    TRAILER_ROLLERS_DEG,
    TRAILER_WHEEL_RADIUS,
    rate_functions,
    thesis_trailer,
)

__all__ = [
    "HALF_TRACK",
    "PHIDOT6_SLOPE",
    "ROD_LENGTH",
    "SCENARIO_4_PHIDOT6",
    "TOWED_THETA0",
    "TOW_RATE",
    "TOW_SLOPE",
    "TR3_BETA0",
    "TR3_MARGIN",
    "TR3_PHIDOT5",
    "TR3_THETA0",
    "TR3_T_END",
    "TRAILER_ROLLERS_DEG",
    "TRAILER_WHEEL_RADIUS",
    "rate_functions",
    "run_columns",
    "thesis_trailer",
    "trailer_sidecar",
]


def trailer_sidecar(
    robot: RobotSpec, trailer: TrailerSpec, figure: str, inputs: dict, **extra
) -> dict:
    """The sidecar of a §2.6 CSV: how it was made, the robot and the trailer."""
    side = {
        "command": COMMAND,
        "generator": GENERATOR,
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "trailer": trailer_to_dict(trailer),
    }
    side.update(extra)
    return side


def run_columns(run: TrailerRun, prefix: str, keys) -> dict[str, np.ndarray]:
    """``run.columns()`` without ``t_s``, only names starting with ``keys``, prefixed."""
    return {
        f"{prefix}{name}": values
        for name, values in run.columns().items()
        if name != "t_s" and name.startswith(tuple(keys))
    }
