"""ROS 2 bags in: the topics of a bag chosen, read and decoded into a MeasuredRun.

Read with the ``rosbags`` library (no ROS installation): ``sensor_msgs/JointState``
for the wheels, ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or TF for the
ground truth, ``sensor_msgs/Imu`` for the yaw rate and ``std_msgs/Float64MultiArray``
for voltages and currents; the streams are aligned by
:mod:`mecanum.io.rosbag_streams`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import RobotSpec
from mecanum.io.rosbag_streams import _BagStreams
from mecanum.verify.measured import MeasuredRun

__all__ = ["BAG_SUFFIXES", "is_rosbag", "read_rosbag"]


#: Storage files rosbags reads on their own (a bag directory holds one with its metadata.yaml).
BAG_SUFFIXES = (".mcap", ".db3")
_JOINT_STATE = "sensor_msgs/msg/JointState"
_POSE_TYPES = (
    "nav_msgs/msg/Odometry",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
)
_TF_TYPE = "tf2_msgs/msg/TFMessage"
_IMU = "sensor_msgs/msg/Imu"
_ARRAYS = ("std_msgs/msg/Float64MultiArray", "std_msgs/msg/Float32MultiArray")


def is_rosbag(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a ROS 2 bag: a directory with metadata.yaml, or an .mcap/.db3 file."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").is_file()
    return p.suffix.lower() in BAG_SUFFIXES and p.is_file()


def _rosbags():
    try:
        from rosbags.rosbag2 import Reader, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - the extra is part of the development install
        raise InputError(
            "reading ROS 2 bags needs the rosbags library: pip install mecanum[rosbags]"
        ) from None
    return Reader, Writer, get_typestore(Stores.ROS2_HUMBLE)


def _topics_text(topics: Mapping[str, str]) -> str:
    return ", ".join(f"{t} ({m})" for t, m in sorted(topics.items())) or "none"


def _pick_topic(
    topics: Mapping[str, str],
    types: Sequence[str],
    given: str | None,
    what: str,
    where: str,
    *,
    required: bool,
) -> str | None:
    if given is not None:
        if given not in topics:
            raise DataFormatError(
                f"{where}: no topic {given!r} ({what}); the bag has: {_topics_text(topics)}"
            )
        if topics[given] not in types:
            raise DataFormatError(
                f"{where}: topic {given!r} is {topics[given]}, expected {' or '.join(types)} "
                f"({what})"
            )
        return given
    found = sorted(t for t, m in topics.items() if m in types)
    if len(found) == 1:
        return found[0]
    if not found:
        if required:
            raise DataFormatError(
                f"{where}: no {what} topic ({' or '.join(types)}); the bag has: "
                f"{_topics_text(topics)}"
            )
        return None
    raise DataFormatError(
        f"{where}: {len(found)} {what} topics ({', '.join(found)}); say which one to use"
    )


def read_rosbag(
    path: str | os.PathLike,
    robot: RobotSpec,
    *,
    joints: Sequence[str] | None = None,
    joint_topic: str | None = None,
    pose_topic: str | None = None,
    tf_frames: tuple[str, str] | None = None,
    imu_topic: str | None = None,
    voltage_topic: str | None = None,
    current_topic: str | None = None,
    stamps: str = "header",
    unwrap_joints: bool = False,
) -> MeasuredRun:
    """Read a ROS 2 bag (directory, ``.mcap`` or ``.db3``) into a measured run.

    Parameters
    ----------
    path : path
        The bag: a directory with ``metadata.yaml``, or an ``.mcap`` / ``.db3`` file.
    robot : RobotSpec
        Its wheel names map the joints (``name``, ``name_joint``, ``name_wheel_joint``
        or ``name_wheel``, the first that exists), unless ``joints`` is given.
    joints : sequence of str, optional
        The JointState names of wheels 1..n, in wheel order.
    joint_topic : str, optional
        The ``sensor_msgs/JointState`` topic; default the only one in the bag.
        ``position`` [rad] gives the wheel angles, ``velocity`` [rad/s] the rates (each
        where every message carries it for the wheel joints); ``effort`` (a torque) is
        not used.
    pose_topic : str, optional
        The ground truth: a ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or
        ``geometry_msgs/PoseWithCovarianceStamped`` topic, or ``"/tf"``. Default the only
        such topic; TF when there is none and ``/tf`` has a unique parent → child pair
        (or ``tf_frames``). ``"none"``: no ground truth. A bag without one is read
        without it; a topic asked for and missing is an error.
    tf_frames : (str, str), optional
        (parent, child) frames of the ground-truth transform in ``/tf``.
    imu_topic : str, optional
        A ``sensor_msgs/Imu`` topic; ``angular_velocity.z`` is the yaw rate (the IMU
        mounted z up). Default the only one, if any.
    voltage_topic, current_topic : str, optional
        ``std_msgs/Float64MultiArray`` (or ``Float32MultiArray``) topics carrying one
        value per wheel, wheel 1 first, in V and A, time-stamped by the bag.
    stamps : {"header", "bag"}
        Time stamps: the messages' header stamps (default; a topic whose header stamps
        are all zero uses the bag's) or the bag's receive times.
    unwrap_joints : bool
        Treat joint positions as wrapped into (−π, π] and unwrap them.

    Returns
    -------
    MeasuredRun
        On the joint states' stamps inside the time range every stream covers; time
        ``t`` [s] from the first of them (``meta["t0_ns"]`` is its absolute stamp). The
        other streams are interpolated linearly; the heading is unwrapped before.

    Raises
    ------
    DataFormatError
        Naming the bag and the topic: a topic missing (listing the bag's topics), a
        joint missing (listing the topic's joints), no time overlap, a message with
        the wrong number of values.
    """
    where = os.fspath(path)
    p = Path(path)
    if stamps not in ("header", "bag"):
        raise InputError(f"stamps must be 'header' or 'bag', got {stamps!r}")
    if not p.exists():
        raise DataFormatError(f"{where}: no such bag")
    if not is_rosbag(p):
        raise DataFormatError(
            f"{where}: not a ROS 2 bag (a directory with metadata.yaml, or an "
            f"{' or '.join(BAG_SUFFIXES)} file)"
        )
    Reader, _, store = _rosbags()
    try:
        reader = Reader(p)
        reader.open()
    except Exception as exc:  # rosbags raises its own errors for unreadable bags
        reason = " ".join(str(exc).split())  # one line: rosbags quotes YAML over several
        raise DataFormatError(f"{where}: cannot read the bag: {reason}") from None
    try:
        topics = {t: info.msgtype for t, info in reader.topics.items()}
        chosen = _choose_topics(
            topics,
            where,
            joint_topic,
            pose_topic,
            tf_frames,
            imu_topic,
            voltage_topic,
            current_topic,
        )
        raw = _messages(reader, store, chosen, where)
    finally:
        reader.close()

    bag = _BagStreams(where, stamps, topics)
    phi, phidot = bag.joints(raw[chosen["joints"]], chosen["joints"], robot, joints)
    if phi is not None and unwrap_joints:
        phi = np.unwrap(phi, axis=0)
    if chosen["tf"]:
        bag.transforms(raw["/tf"], tf_frames)
    elif chosen["pose"] is not None:
        bag.poses(raw[chosen["pose"]], chosen["pose"])
    else:
        bag.meta["notes"].append("no ground-truth pose in the bag")
    if chosen["imu"] is not None:
        bag.yaw_rates(raw[chosen["imu"]], chosen["imu"])
    for what in ("voltage", "current"):
        if chosen[what] is not None:
            bag.arrays(raw[chosen[what]], chosen[what], what, robot.n_wheels)
    return bag.run(phi, phidot)


def _choose_topics(
    topics, where, joint_topic, pose_topic, tf_frames, imu_topic, voltage_topic, current_topic
) -> dict[str, Any]:
    """The topic of each stream (None where not read); ``tf``: the ground truth is in /tf."""
    tf = pose_topic in ("/tf", "tf") or (pose_topic is None and tf_frames is not None)
    pose = None
    if not tf and pose_topic != "none":
        pose = _pick_topic(
            topics, _POSE_TYPES, pose_topic, "ground-truth pose", where, required=False
        )
        tf = pose is None and pose_topic is None and topics.get("/tf") == _TF_TYPE
    if tf and topics.get("/tf") != _TF_TYPE:
        raise DataFormatError(
            f"{where}: no /tf topic ({_TF_TYPE}) for the ground truth; the bag has: "
            f"{_topics_text(topics)}"
        )

    def optional(given: str | None, types, what: str) -> str | None:
        return _pick_topic(topics, types, given, what, where, required=False) if given else None

    return {
        "joints": _pick_topic(
            topics, (_JOINT_STATE,), joint_topic, "joint-state", where, required=True
        ),
        "pose": pose,
        "tf": tf,
        "imu": _pick_topic(topics, (_IMU,), imu_topic, "IMU", where, required=False),
        "voltage": optional(voltage_topic, _ARRAYS, "voltage"),
        "current": optional(current_topic, _ARRAYS, "current"),
    }


def _messages(reader, store, chosen: dict[str, Any], where: str) -> dict[str, list]:
    """(receive time [ns], message) of every chosen topic, deserialised."""
    wanted = {t for k, t in chosen.items() if k != "tf" and t}
    if chosen["tf"]:
        wanted.add("/tf")
    connections = [c for c in reader.connections if c.topic in wanted]
    raw: dict[str, list[tuple[int, Any]]] = {t: [] for t in wanted}
    try:
        for con, receive, data in reader.messages(connections=connections):
            raw[con.topic].append((receive, store.deserialize_cdr(data, con.msgtype)))
    except Exception as exc:  # a corrupt bag or a definition rosbags does not know
        raise DataFormatError(f"{where}: cannot decode the bag's messages: {exc}") from None
    return raw
