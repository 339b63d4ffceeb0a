"""ROS 2 bags out: a MeasuredRun written as a bag directory that read_rosbag reads back."""

from __future__ import annotations

import itertools
import math
import os
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mecanum.errors import InputError
from mecanum.io.rosbag_read import _ARRAYS, _IMU, _JOINT_STATE, _TF_TYPE, _rosbags
from mecanum.verify.measured import MeasuredRun

__all__ = ["write_rosbag"]


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def write_rosbag(
    path: str | os.PathLike,
    run: MeasuredRun,
    *,
    joints: Sequence[str],
    joint_topic: str = "/joint_states",
    pose_topic: str = "/ground_truth",
    pose_type: str = "odometry",
    frames: tuple[str, str] = ("world", "base_link"),
    imu_topic: str = "/imu",
    voltage_topic: str = "/wheel_voltages",
    current_topic: str = "/wheel_currents",
    storage: str = "sqlite3",
    start_ns: int = 1_700_000_000_000_000_000,
) -> Path:
    """Write ``run`` as a ROS 2 bag directory that :func:`read_rosbag` reads back.

    Every sample becomes one message per stream, stamped ``start_ns + round(t·1e9)``
    (header and bag time alike): ``sensor_msgs/JointState`` on ``joint_topic`` (names
    ``joints``, wheel order; position and/or velocity), the pose on ``pose_topic`` as
    ``nav_msgs/Odometry`` (``pose_type="odometry"``), ``geometry_msgs/PoseStamped``
    (``"pose"``) or a TF transform on ``/tf`` (``"tf"``), both between ``frames``
    (parent, child); the yaw rate as ``sensor_msgs/Imu``; voltages and currents as
    ``std_msgs/Float64MultiArray``.

    Parameters
    ----------
    path : path
        The bag directory to create; it must not exist, its parent must.
    storage : {"sqlite3", "mcap"}
        The storage plugin.

    Returns
    -------
    Path
        The bag directory. It appears complete or not at all (written beside it under a
        temporary name, then renamed).
    """
    _, Writer, store = _rosbags()
    from rosbags.rosbag2 import StoragePlugin

    p = Path(path)
    joints = [str(j) for j in joints]
    if len(joints) != run.n_wheels:
        raise InputError(f"joints: {len(joints)} names for a run of {run.n_wheels} wheels")
    if pose_type not in ("odometry", "pose", "tf"):
        raise InputError(f"pose_type must be 'odometry', 'pose' or 'tf', got {pose_type!r}")
    plugins = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}
    if storage not in plugins:
        raise InputError(f"storage must be 'sqlite3' or 'mcap', got {storage!r}")
    if p.exists():
        raise InputError(f"{p}: exists already; a bag is never overwritten")
    if not p.parent.is_dir():
        raise InputError(f"{p}: directory {p.parent} does not exist")
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    JointState = T[_JOINT_STATE]
    P = T["geometry_msgs/msg/Point"]
    Q = T["geometry_msgs/msg/Quaternion"]
    V3 = T["geometry_msgs/msg/Vector3"]
    Pose = T["geometry_msgs/msg/Pose"]
    empty = np.zeros(0)
    cov36, cov9 = np.zeros(36), np.zeros(9)
    ns = [start_ns + round(float(t) * 1e9) for t in run.t]
    if any(b <= a for a, b in itertools.pairwise(ns)):
        raise InputError("run times closer than 1 ns cannot be written to a bag")

    tmp = Path(tempfile.mkdtemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp"))
    try:
        with Writer(tmp / p.name, version=9, storage_plugin=plugins[storage]) as w:

            def conn(topic: str, msgtype: str):
                return w.add_connection(topic, msgtype, typestore=store)

            cj = conn(joint_topic, _JOINT_STATE)
            cp = None
            if run.pose is not None:
                cp = conn(
                    "/tf" if pose_type == "tf" else pose_topic,
                    {
                        "odometry": "nav_msgs/msg/Odometry",
                        "pose": "geometry_msgs/msg/PoseStamped",
                        "tf": _TF_TYPE,
                    }[pose_type],
                )
            ci = conn(imu_topic, _IMU) if run.yaw_rate is not None else None
            cv = conn(voltage_topic, _ARRAYS[0]) if run.voltage is not None else None
            cc = conn(current_topic, _ARRAYS[0]) if run.current is not None else None
            layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)

            def write(c, stamp: int, msg) -> None:
                w.write(c, stamp, store.serialize_cdr(msg, msg.__msgtype__))

            for k, stamp in enumerate(ns):
                header = Header(
                    stamp=Time(sec=stamp // 10**9, nanosec=stamp % 10**9), frame_id=frames[0]
                )
                write(
                    cj,
                    stamp,
                    JointState(
                        header=header,
                        name=joints,
                        position=empty if run.phi is None else run.phi[k].copy(),
                        velocity=empty if run.phidot is None else run.phidot[k].copy(),
                        effort=empty,
                    ),
                )
                if cp is not None:
                    x, y, psi = (float(v) for v in run.pose[k])
                    qx, qy, qz, qw = _quaternion(psi)
                    q = Q(x=qx, y=qy, z=qz, w=qw)
                    if pose_type == "tf":
                        tr = T["geometry_msgs/msg/TransformStamped"](
                            header=header,
                            child_frame_id=frames[1],
                            transform=T["geometry_msgs/msg/Transform"](
                                translation=V3(x=x, y=y, z=0.0), rotation=q
                            ),
                        )
                        msg = T[_TF_TYPE](transforms=[tr])
                    else:
                        pose = Pose(position=P(x=x, y=y, z=0.0), orientation=q)
                        if pose_type == "pose":
                            msg = T["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)
                        else:
                            twist = T["geometry_msgs/msg/Twist"](
                                linear=V3(x=0.0, y=0.0, z=0.0), angular=V3(x=0.0, y=0.0, z=0.0)
                            )
                            msg = T["nav_msgs/msg/Odometry"](
                                header=header,
                                child_frame_id=frames[1],
                                pose=T["geometry_msgs/msg/PoseWithCovariance"](
                                    pose=pose, covariance=cov36
                                ),
                                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                                    twist=twist, covariance=cov36
                                ),
                            )
                    write(cp, stamp, msg)
                if ci is not None:
                    zero = V3(x=0.0, y=0.0, z=0.0)
                    write(
                        ci,
                        stamp,
                        T[_IMU](
                            header=header,
                            orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0),
                            orientation_covariance=cov9,
                            angular_velocity=V3(x=0.0, y=0.0, z=float(run.yaw_rate[k])),
                            angular_velocity_covariance=cov9,
                            linear_acceleration=zero,
                            linear_acceleration_covariance=cov9,
                        ),
                    )
                for c, values in ((cv, run.voltage), (cc, run.current)):
                    if c is not None:
                        write(c, stamp, T[_ARRAYS[0]](layout=layout, data=values[k].copy()))
        # rosbags writes a directory; mecanum.io.atomic renames files only, so the
        # directory is renamed here (atomic on POSIX within one file system).
        os.rename(tmp / p.name, p)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return p
