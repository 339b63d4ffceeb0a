"""ROS 1 and ROS 2 bags in: the topics of a bag chosen, read and decoded into a MeasuredRun.

Read with the ``rosbags`` library's ``AnyReader`` (no ROS installation; ROS 1 ``.bag``
files and ROS 2 bags, sqlite3 or mcap): ``sensor_msgs/JointState``
for the wheels, ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or TF for the
ground truth, ``sensor_msgs/Imu`` for the yaw rate and ``std_msgs/Float64MultiArray``
for voltages and currents; the streams are aligned by
:mod:`mecanum.io.rosbag_streams`.
"""

from __future__ import annotations

import math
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


#: Storage files rosbags reads on their own (a ROS 2 bag directory holds one with its
#: metadata.yaml; ``.bag`` is a ROS 1 bag).
BAG_SUFFIXES = (".mcap", ".db3", ".bag")
#: Units of JointState velocities (``velocity_unit``, ``--velocity-unit``): factor to rad/s,
#: None for motor rpm (divided by each wheel's gear ratio too).
VELOCITY_UNITS = {"rad_s": 1.0, "rpm": math.pi / 30, "rad_min": 1 / 60, "motor_rpm": None}
#: Joint positions or velocities read as rad and rad/s whose wheels' rims would move
#: faster than this [m/s] (36 km/h; no omnidirectional robot drives that fast) are in
#: another unit.
IMPLAUSIBLE_SPEED = 10.0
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
    """Whether ``path`` is a bag: a directory with metadata.yaml, an .mcap/.db3 file or a
    ROS 1 .bag file."""
    p = Path(path)
    if p.is_dir():
        return (p / "metadata.yaml").is_file()
    return p.suffix.lower() in BAG_SUFFIXES and p.is_file()


def _rosbags():
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - the extra is part of the development install
        raise InputError(
            "reading ROS bags needs the rosbags library: pip install mecanum[rosbags]"
        ) from None
    return AnyReader, Writer, get_typestore(Stores.ROS2_HUMBLE)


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
    counts_per_rev: float | None = None,
    velocity_unit: str = "rad_s",
    time_source: str | None = None,
) -> MeasuredRun:
    """Read a ROS 2 bag (directory, ``.mcap`` or ``.db3``) or a ROS 1 ``.bag`` into a run.

    Parameters
    ----------
    path : path
        The bag: a directory with ``metadata.yaml``, an ``.mcap`` / ``.db3`` file or a
        ROS 1 ``.bag`` file.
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
    counts_per_rev : float, optional
        The joint positions are encoder counts, this many per wheel revolution
        (``--counts-per-rev``). Without it, positions that change faster than
        :data:`IMPLAUSIBLE_SPEED` at the rims, read as radians, are an error that asks for it.
    velocity_unit : {"rad_s", "rpm", "rad_min", "motor_rpm"}
        Unit of the joint velocities (``--velocity-unit``); ``motor_rpm`` divides by
        each wheel's gear ratio (the robot's motors).
    time_source : {"header", "receive"}, optional
        ``--time-source``: the header stamps or the receive (bag) times; the same as
        ``stamps`` ``"header"`` / ``"bag"``, which it overrides.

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
    if time_source is not None:
        if time_source not in ("header", "receive"):
            raise InputError(
                f"time source must be 'header' or 'receive' (--time-source), got {time_source!r}"
            )
        stamps = "header" if time_source == "header" else "bag"
    if stamps not in ("header", "bag"):
        raise InputError(f"stamps must be 'header' or 'bag', got {stamps!r}")
    if velocity_unit not in VELOCITY_UNITS:
        raise InputError(
            f"velocity unit {velocity_unit!r} cannot be read (--velocity-unit); known: "
            f"{', '.join(VELOCITY_UNITS)}"
        )
    if counts_per_rev is not None and not (
        isinstance(counts_per_rev, int | float) and math.isfinite(counts_per_rev)
        and counts_per_rev > 0
    ):  # fmt: skip
        raise InputError(
            f"counts per revolution must be a number > 0 (--counts-per-rev), got {counts_per_rev!r}"
        )
    if not p.exists():
        raise DataFormatError(f"{where}: no such bag")
    if not is_rosbag(p):
        raise DataFormatError(
            f"{where}: not a ROS 2 bag (a directory with metadata.yaml, or an "
            f"{' or '.join(BAG_SUFFIXES)} file)"
        )
    AnyReader, _, store = _rosbags()
    try:
        reader = AnyReader([p], default_typestore=store)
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
        raw = _messages(reader, chosen, where)
    finally:
        reader.close()

    bag = _BagStreams(where, stamps, topics)
    bag.meta["format"] = "rosbag1" if p.suffix.lower() == ".bag" else "rosbag2"
    phi, phidot = bag.joints(raw[chosen["joints"]], chosen["joints"], robot, joints)
    if phi is not None and unwrap_joints:
        phi = np.unwrap(phi, axis=0)
    t_joint = bag.streams["joints"][0] / 1e9
    topic = chosen["joints"]
    if phi is not None:
        if counts_per_rev is not None:
            phi = phi * (2 * math.pi / counts_per_rev)
            bag.meta["counts_per_rev"] = float(counts_per_rev)
        else:
            _plausible(phi, t_joint, robot, where, topic, "position", "--counts-per-rev N")
    if phidot is not None:
        factor = VELOCITY_UNITS[velocity_unit]
        if factor is None:
            ratio = _gear_ratios(robot, where)
            phidot = phidot * (math.pi / 30) / ratio
        else:
            phidot = phidot * factor
        bag.meta["velocity_unit"] = velocity_unit
        if velocity_unit == "rad_s":
            _plausible(
                phidot, None, robot, where, topic, "velocity", "--velocity-unit rpm|motor_rpm"
            )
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


def _gear_ratios(robot: RobotSpec, where: str) -> np.ndarray:
    missing = robot.wheels_without_motor()
    if missing:
        raise InputError(
            f"{where}: velocities in motor rpm (--velocity-unit motor_rpm) need the gear ratio "
            f"of every wheel's motor; robot {robot.name!r} has no motor for wheel(s) "
            f"{', '.join(str(i + 1) for i in missing)}"
        )
    return np.array([robot.motor_of(i).gear_ratio for i in range(robot.n_wheels)])


def _plausible(values, t, robot, where: str, topic: str, what: str, flag: str) -> None:
    """Refuse joint positions (t given) or velocities that no wheel makes in rad, rad/s."""
    if t is not None:
        rate = np.abs(np.diff(values, axis=0)) / np.maximum(np.diff(t), 1e-9)[:, None]
    else:
        rate = np.abs(values)
    if rate.size == 0:
        return
    radius = np.array([w.radius for w in robot.wheels])
    speed = np.percentile(rate, 99, axis=0) * radius
    k = int(np.argmax(speed))
    peak = float(np.percentile(rate, 99, axis=0)[k])
    if speed[k] > IMPLAUSIBLE_SPEED:
        counts = bool(np.all(values == np.round(values)))
        looks = "encoder counts" if counts and t is not None else "another unit"
        raise DataFormatError(
            f"{where}: topic {topic!r}: the joint {what} values read as "
            f"{'radians' if t is not None else 'rad/s'} make the wheels turn at "
            f"{peak:.4g} rad/s ({peak * 30 / math.pi:.4g} rpm; wheel {k + 1}'s rim at "
            f"{speed[k]:.4g} m/s, > {IMPLAUSIBLE_SPEED:g} m/s); they look like {looks}: "
            f"give {flag}"
        )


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


def _messages(reader, chosen: dict[str, Any], where: str) -> dict[str, list]:
    """(receive time [ns], message) of every chosen topic, deserialised."""
    wanted = {t for k, t in chosen.items() if k != "tf" and t}
    if chosen["tf"]:
        wanted.add("/tf")
    connections = [c for c in reader.connections if c.topic in wanted]
    raw: dict[str, list[tuple[int, Any]]] = {t: [] for t in wanted}
    try:
        for con, receive, data in reader.messages(connections=connections):
            raw[con.topic].append((receive, reader.deserialize(data, con.msgtype)))
    except Exception as exc:  # a corrupt bag or a definition rosbags does not know
        raise DataFormatError(f"{where}: cannot decode the bag's messages: {exc}") from None
    return raw
