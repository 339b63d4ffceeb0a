"""Measured runs in and out: a CSV file or a ROS 2 bag, chosen by what the path is.

A measured run — what a robot's encoders, motors, an IMU and a ground-truth system
(motion capture, a total station, ...) recorded — reaches mecanum as a
:class:`~mecanum.verify.measured.MeasuredRun`, from either

* a **CSV file** (:func:`read_measured_csv`, :mod:`mecanum.io.measured_csv`): ``t_s``,
  wheel angles ``phi{i}_rad`` and/or rates ``phidot{i}_rad_s``, the pose ``x_m``,
  ``y_m``, ``psi_rad`` and optionally ``U{i}_V``, ``I{i}_A``, ``imu_psidot_rad_s``;
  common other units (``t_ms``, ``phi1_deg``, ``phidot1_rpm``, ``x_mm``, ``psi_deg``,
  ...) are converted;
* a **ROS 2 bag** (:func:`read_rosbag`, :mod:`mecanum.io.rosbag_read`), read with the
  ``rosbags`` library (no ROS installation): ``sensor_msgs/JointState`` for the wheels,
  ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or TF for the ground truth,
  resampled onto the joint states' time stamps (:mod:`mecanum.io.rosbag_streams`).

:func:`load_measured_run` chooses by what the path is. :func:`write_measured_csv` and
:func:`write_rosbag` (:mod:`mecanum.io.rosbag_write`) write runs (atomically: a failed
write leaves nothing behind).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import RobotSpec
from mecanum.io.measured_csv import CSV_UNITS, read_measured_csv, write_measured_csv
from mecanum.io.rosbag_read import BAG_SUFFIXES, is_rosbag, read_rosbag
from mecanum.io.rosbag_write import write_rosbag
from mecanum.verify.measured import MeasuredRun

__all__ = [
    "BAG_SUFFIXES",
    "CSV_UNITS",
    "is_rosbag",
    "load_measured_run",
    "read_measured_csv",
    "read_rosbag",
    "write_measured_csv",
    "write_rosbag",
]


_BAG_OPTIONS = frozenset(
    (
        "joints",
        "joint_topic",
        "pose_topic",
        "tf_frames",
        "imu_topic",
        "voltage_topic",
        "current_topic",
        "stamps",
        "unwrap_joints",
        "velocity_unit",
        "time_source",
    )
)
#: Options that apply to CSV files and bags alike.
_LOG_OPTIONS = frozenset(("counts_per_rev",))


def load_measured_run(path: str | os.PathLike, robot: RobotSpec, **options: Any) -> MeasuredRun:
    """A measured run from a CSV file or a ROS 2 bag, chosen by what ``path`` is.

    A directory with ``metadata.yaml``, an ``.mcap`` / ``.db3`` file or a ROS 1 ``.bag``
    file is a bag, read by :func:`read_rosbag` with ``options``; anything else is a
    measured-run CSV, read by :func:`read_measured_csv` with ``n_wheels =
    robot.n_wheels`` (the bag options do not apply to it; ``counts_per_rev`` applies to
    both).

    Raises
    ------
    InputError
        For a missing path, a directory that is not a bag, options a CSV does not
        take, and every problem :func:`read_measured_csv` and :func:`read_rosbag` report.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> load_measured_run("/no/such/log.csv", preset("thesis"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mecanum.errors.DataFormatError: /no/such/log.csv: no such file
    """
    unknown = sorted(set(options) - _BAG_OPTIONS - _LOG_OPTIONS)
    if unknown:
        raise InputError(
            f"load_measured_run: unknown option(s) {', '.join(unknown)}; known: "
            f"{', '.join(sorted(_BAG_OPTIONS | _LOG_OPTIONS))}"
        )
    p = Path(path)
    where = os.fspath(path)
    if not p.exists():
        raise DataFormatError(f"{where}: no such file")
    if is_rosbag(p):
        return read_rosbag(p, robot, **options)
    if p.is_dir():
        raise DataFormatError(
            f"{where}: is a directory without metadata.yaml: neither a ROS 2 bag nor a CSV file"
        )
    counts = options.pop("counts_per_rev", None)
    given = sorted(
        k
        for k, v in options.items()
        if v is not None
        and v is not False
        and not (k == "time_source" and v == "header")
        and not (k == "velocity_unit" and v == "rad_s")
    )
    if given:
        raise InputError(f"{where}: {', '.join(given)} apply to ROS 2 bags only, not to a CSV file")
    return read_measured_csv(p, n_wheels=robot.n_wheels, counts_per_rev=counts)
