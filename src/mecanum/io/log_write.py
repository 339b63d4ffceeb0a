"""Generated logs out: a RealisticLog as a measured-run CSV, a ROS 2 bag or a ROS 1 bag.

The writers of :mod:`mecanum.verify.logs`' logs, so that tests and users try the readers on
files with the defects of real ones. A CSV holds one time grid — the encoder stamps, with
the tracker interpolated onto them (rows inside a tracker dropout are left out, as a
logger that waits for both streams does); a bag keeps every stream with its own header
and receive stamps, written with rosbags' writers (``rosbags.rosbag2`` and
``rosbags.rosbag1``).
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from mecanum.errors import InputError
from mecanum.io.results import write_timeseries_csv
from mecanum.verify.logs import RealisticLog

__all__ = ["write_log_bag", "write_log_csv"]

_JOINT_STATE = "sensor_msgs/msg/JointState"
_POSE = "geometry_msgs/msg/PoseStamped"


def write_log_csv(
    path: str | os.PathLike, log: RealisticLog, *, time_source: str = "header"
) -> Path:
    """Write ``log`` as a measured-run CSV (``docs/formats.md``), with its sidecar.

    Columns ``t_s``, ``x_m``, ``y_m``, ``psi_rad`` (the tracker, interpolated onto the
    encoder stamps), ``phi{i}_counts`` (or ``phi{i}_rad`` without counts) and, with
    velocities, ``phidot{i}_rad_s`` / ``phidot{i}_rpm`` (motor rpm are written as wheel
    rpm, through the gear ratios). Time is ``time_source``'s stamps from the first row.

    Returns
    -------
    Path
    """
    if time_source not in ("header", "receive"):
        raise InputError(f"time_source must be 'header' or 'receive', got {time_source!r}")
    enc, trk = log.encoders, log.tracker
    te, tt = getattr(enc, time_source), getattr(trk, time_source)
    period = float(np.median(np.diff(log.tracker.header)))
    keep = (te >= tt[0]) & (te <= tt[-1])
    # A row needs a tracker sample within 3 periods on both sides (else: a dropout).
    k = np.clip(np.searchsorted(tt, te), 1, tt.size - 1)
    keep &= (tt[k] - tt[k - 1]) <= 3 * period
    keep &= np.concatenate([[True], np.diff(te) > 0])
    te = te[keep]
    pose = trk.values.copy()
    pose[:, 2] = np.unwrap(pose[:, 2])
    cols: dict[str, np.ndarray] = {"t_s": te - te[0]}
    for j, name in enumerate(("x_m", "y_m", "psi_rad")):
        cols[name] = np.interp(te, tt, pose[:, j])
    cols["psi_rad"] = (cols["psi_rad"] + math.pi) % (2 * math.pi) - math.pi
    unit = "counts" if log.counts_per_rev else "rad"
    for i in range(enc.values.shape[1]):
        cols[f"phi{i + 1}_{unit}"] = enc.values[keep, i]
    if enc.velocity is not None:
        velocity, unit = enc.velocity, log.velocity_unit
        if unit == "motor_rpm":  # the CSV has no motor rpm: wheel rpm, through the gears
            ratio = [log.robot.motor_of(i).gear_ratio for i in range(log.robot.n_wheels)]
            velocity, unit = velocity / np.array(ratio), "rpm"
        for i in range(velocity.shape[1]):
            cols[f"phidot{i + 1}_{unit}"] = velocity[keep, i]
    p = Path(path)
    write_timeseries_csv(
        p,
        cols,
        {
            "kind": "measured run",
            "source": "mecanum.verify.logs.realistic_log",
            "n_wheels": log.robot.n_wheels,
            "counts_per_rev": log.counts_per_rev,
            "time_source": time_source,
        },
    )
    return p


def _stamp(T, ns: int):
    return T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def write_log_bag(
    path: str | os.PathLike,
    log: RealisticLog,
    *,
    ros: int = 2,
    storage: str = "sqlite3",
    joint_topic: str = "/joint_states",
    pose_topic: str = "/mocap/pose",
    joints: list[str] | None = None,
    start_ns: int = 1_700_000_000_000_000_000,
) -> Path:
    """Write ``log`` as a ROS 2 bag directory (``ros=2``) or a ROS 1 ``.bag`` file (``ros=1``).

    ``sensor_msgs/JointState`` on ``joint_topic`` (names ``joints``, default
    ``<wheel>_joint``; ``position`` the counts or radians as logged, ``velocity`` the
    velocities in their unit) and ``geometry_msgs/PoseStamped`` on ``pose_topic``; each
    message's header carries the stream's header stamp and the bag its receive stamp
    (both ``start_ns`` + the log's times).

    Parameters
    ----------
    ros : {1, 2}
    storage : {"sqlite3", "mcap"}
        The ROS 2 storage plugin (ROS 1 bags have one format).

    Returns
    -------
    Path
        The bag (a directory for ROS 2, a file for ROS 1); it appears complete or not at all.
    """
    from mecanum.io.rosbag_read import _rosbags

    if ros not in (1, 2):
        raise InputError(f"ros must be 1 or 2, got {ros!r}")
    if storage not in ("sqlite3", "mcap"):
        raise InputError(f"storage must be 'sqlite3' or 'mcap', got {storage!r}")
    p = Path(path)
    if p.exists():
        raise InputError(f"{p}: exists already; a bag is never overwritten")
    if not p.parent.is_dir():
        raise InputError(f"{p}: directory {p.parent} does not exist")
    _rosbags()  # the install line if rosbags is missing
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC if ros == 1 else Stores.ROS2_HUMBLE)
    T = store.types
    names = joints or [f"{w.name}_joint" for w in log.robot.wheels]
    enc, trk = log.encoders, log.tracker
    messages = []  # (receive ns, stream, message)
    for k in range(enc.header.size):
        header = T["std_msgs/msg/Header"](
            **({"seq": k} if ros == 1 else {}),
            stamp=_stamp(T, start_ns + round(enc.header[k] * 1e9)),
            frame_id="base_link",
        )
        velocity = np.zeros(0) if enc.velocity is None else enc.velocity[k].astype(float)
        msg = T[_JOINT_STATE](
            header=header,
            name=list(names),
            position=enc.values[k].astype(float),
            velocity=velocity,
            effort=np.zeros(0),
        )
        messages.append((start_ns + round(enc.receive[k] * 1e9), 0, msg))
    for k in range(trk.header.size):
        header = T["std_msgs/msg/Header"](
            **({"seq": k} if ros == 1 else {}),
            stamp=_stamp(T, start_ns + round(trk.header[k] * 1e9)),
            frame_id="world",
        )
        x, y, psi = (float(v) for v in trk.values[k])
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](
                x=0.0, y=0.0, z=math.sin(psi / 2), w=math.cos(psi / 2)
            ),
        )
        messages.append(
            (start_ns + round(trk.receive[k] * 1e9), 1, T[_POSE](header=header, pose=pose))
        )
    messages.sort(key=lambda m: m[0])
    tmp = Path(tempfile.mkdtemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp"))
    try:
        target = tmp / p.name
        if ros == 1:
            from rosbags.rosbag1 import Writer

            with Writer(target) as w:
                conns = [
                    w.add_connection(joint_topic, _JOINT_STATE, typestore=store),
                    w.add_connection(pose_topic, _POSE, typestore=store),
                ]
                for ns, which, msg in messages:
                    w.write(conns[which], ns, store.serialize_ros1(msg, msg.__msgtype__))
        else:
            from rosbags.rosbag2 import StoragePlugin, Writer

            plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
            with Writer(target, version=9, storage_plugin=plugin) as w:
                conns = [
                    w.add_connection(joint_topic, _JOINT_STATE, typestore=store),
                    w.add_connection(pose_topic, _POSE, typestore=store),
                ]
                for ns, which, msg in messages:
                    w.write(conns[which], ns, store.serialize_cdr(msg, msg.__msgtype__))
        os.rename(target, p)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return p
