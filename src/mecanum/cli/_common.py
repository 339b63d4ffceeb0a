"""What the commands share, in one import: the parser, the options, the translation to jobs.

The pieces live in :mod:`mecanum.cli._parser` (sub-commands, option kinds, values that begin
with a minus sign), :mod:`mecanum.cli._options` (the options several commands take) and
:mod:`mecanum.cli._translate` (numbers, files and flag names between text and jobs). The
library is imported inside the helpers, on use, so that importing the command line stays
light.
"""

from __future__ import annotations

from mecanum.cli._options import (
    BAG_FLAGS,
    GRID,
    POSE,
    SOLVER,
    VELOCITY,
    add_bag_flags,
    add_force,
    add_initial_pose,
    add_initial_velocity,
    add_out,
    add_robot,
    add_solver,
    add_times,
    add_wheel_speeds,
    flags,
)
from mecanum.cli._parser import (
    EXIT_COMPUTATION,
    EXIT_FAULT,
    EXIT_INPUT,
    EXIT_OK,
    MANY,
    ONE,
    SWITCH,
    Commands,
    Flags,
    Parser,
    UsageError,
    join_values,
    lines,
    missing_extra,
)
from mecanum.cli._translate import (
    Translation,
    keep_result,
    load_log,
    load_robot,
    load_trailer,
    number,
    out_dir,
    out_path,
    positive,
    write_csv,
    wrote,
)
from mecanum.jobs._inputs import MIN_RTOL, too_many_rows
from mecanum.jobs.summary import at_most, fmt

__all__ = [
    "BAG_FLAGS",
    "EXIT_COMPUTATION",
    "EXIT_FAULT",
    "EXIT_INPUT",
    "EXIT_OK",
    "GRID",
    "MANY",
    "MIN_RTOL",
    "ONE",
    "POSE",
    "SOLVER",
    "SWITCH",
    "VELOCITY",
    "Commands",
    "Flags",
    "Parser",
    "Translation",
    "UsageError",
    "add_bag_flags",
    "add_force",
    "add_initial_pose",
    "add_initial_velocity",
    "add_out",
    "add_robot",
    "add_solver",
    "add_times",
    "add_wheel_speeds",
    "at_most",
    "flags",
    "fmt",
    "join_values",
    "keep_result",
    "lines",
    "load_log",
    "load_robot",
    "load_trailer",
    "missing_extra",
    "number",
    "out_dir",
    "out_path",
    "positive",
    "too_many_rows",
    "write_csv",
    "wrote",
]
