"""The file edge of mecanum: robot files, time-series CSV with JSON sidecars, atomic output.

Formats are specified in ``docs/formats.md``. Nothing in the core imports this
package; it imports the core.
"""

from __future__ import annotations

from mecanum.io.atomic import (
    atomic_write_bytes,
    atomic_write_text,
    check_output_path,
    write_together,
)
from mecanum.io.results import (
    read_sidecar,
    read_timeseries_csv,
    sidecar_path,
    write_timeseries_csv,
)
from mecanum.io.robot_file import (
    ROBOT_KEYS,
    RobotKey,
    load_robot,
    parse_robot_toml,
    robot_file_keys,
    robot_from_dict,
    robot_to_dict,
    robot_to_toml,
)

__all__ = [
    "ROBOT_KEYS",
    "RobotKey",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_output_path",
    "load_robot",
    "parse_robot_toml",
    "read_sidecar",
    "read_timeseries_csv",
    "robot_file_keys",
    "robot_from_dict",
    "robot_to_dict",
    "robot_to_toml",
    "sidecar_path",
    "write_timeseries_csv",
    "write_together",
]
