"""The streams of one ROS 2 bag, aligned on the joint states' time stamps.

Each topic's messages become a stream of integer time stamps [ns] and rows of
values (:class:`_Stream`); :class:`_BagStreams` maps the wheel joints, collects the
ground truth, the yaw rate, voltages and currents, and resamples them all linearly
onto the joint states' stamps inside the time range every stream covers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import RobotSpec
from mecanum.verify.measured import MeasuredRun

#: Joint names tried for a wheel named ``w`` when no ``joints`` are given, in this order.
_JOINT_PATTERNS = ("{}", "{}_joint", "{}_wheel_joint", "{}_wheel")


def _stamp_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _yaw(q) -> float:
    """Yaw [rad] of a quaternion (x, y, z, w), the heading of a body whose z stays up."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class _Stream:
    """Samples of one topic: integer time stamps [ns] and rows of values."""

    def __init__(self, topic: str, *, has_header: bool = True):
        self.topic = topic
        self.has_header = has_header  # False: the message type has no header; bag times
        self.stamps: list[int] = []
        self.rows: list[Sequence[float]] = []
        self.header_zero = 0
        self.receive: list[int] = []

    def add(self, stamp: int | None, receive: int, row: Sequence[float]) -> None:
        if stamp is None or stamp == 0:
            self.header_zero += 1
        self.stamps.append(stamp or 0)
        self.receive.append(receive)
        self.rows.append(row)

    def arrays(self, stamps: str) -> tuple[np.ndarray, np.ndarray, int]:
        """(stamps [ns] sorted, values, number of repeated stamps dropped)."""
        use_receive = stamps == "bag" or self.header_zero == len(self.stamps)
        ns = np.array(self.receive if use_receive else self.stamps, dtype=np.int64)
        values = np.array(self.rows, dtype=float).reshape(len(self.rows), -1)
        order = np.argsort(ns, kind="stable")
        ns, values = ns[order], values[order]
        keep = np.concatenate([[True], np.diff(ns) > 0])
        return ns[keep], values[keep], int((~keep).sum())


def _wheel_joints(
    robot: RobotSpec, joints: Sequence[str] | None, names: set[str], where: str, topic: str
) -> list[str]:
    n = robot.n_wheels
    if joints is not None:
        joints = [str(j) for j in joints]
        if len(joints) != n:
            raise InputError(
                f"joints: {len(joints)} names given, but robot {robot.name!r} has {n} wheels; "
                "give one joint name per wheel, wheel 1 first"
            )
        missing = [j for j in joints if j not in names]
        if missing:
            raise DataFormatError(
                f"{where}: topic {topic!r} has no joint(s) {', '.join(map(repr, missing))}; "
                f"its joints: {', '.join(sorted(names)) or 'none'}"
            )
        return joints
    chosen = []
    for i, w in enumerate(robot.wheels, start=1):
        match = next((p.format(w.name) for p in _JOINT_PATTERNS if p.format(w.name) in names), None)
        if match is None:
            tried = ", ".join(repr(p.format(w.name)) for p in _JOINT_PATTERNS)
            raise DataFormatError(
                f"{where}: topic {topic!r} has no joint for wheel {i} ({w.name}): tried {tried}; "
                f"its joints: {', '.join(sorted(names)) or 'none'}; give the joint names in "
                "wheel order (joints=..., --joints)"
            )
        chosen.append(match)
    return chosen


class _BagStreams:
    """The streams read from one bag, then aligned on the joint states' stamps."""

    def __init__(self, where: str, stamps: str, topics: dict[str, str]):
        self.where, self.stamps = where, stamps
        self.streams: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.meta: dict[str, Any] = {"format": "rosbag2", "topics": topics, "notes": []}

    def _finish(self, stream: _Stream, what: str) -> None:
        if len(stream.stamps) < 2:
            raise DataFormatError(
                f"{self.where}: topic {stream.topic!r} ({what}) has {len(stream.stamps)} "
                "message(s); needs at least 2"
            )
        ns, values, dropped = stream.arrays(self.stamps)
        self._stats(stream, what)
        all_zero = stream.header_zero == len(stream.stamps)
        if self.stamps == "header" and all_zero and stream.has_header:
            self.meta["notes"].append(
                f"{stream.topic}: header stamps are zero; used the bag's times"
            )
        if dropped:
            self.meta["notes"].append(
                f"{stream.topic}: {dropped} message(s) with a repeated stamp dropped"
            )
        self.streams[what] = (ns, values)

    def _stats(self, stream: _Stream, what: str) -> None:
        """Rates, gaps and stamp order of the stream as recorded (before sorting)."""
        from mecanum.verify.diagnostics import stream_stats

        use_receive = self.stamps == "bag" or stream.header_zero == len(stream.stamps)
        ns = np.array(stream.receive if use_receive else stream.stamps, dtype=np.int64)
        entry = stream_stats((ns - ns.min()) / 1e9)
        entry["topic"] = stream.topic
        entry["first_ns"] = int(ns.min())
        if stream.has_header and stream.header_zero < len(stream.stamps):
            lag = np.array(stream.receive, dtype=np.int64) - np.array(stream.stamps, np.int64)
            entry["receive_minus_header_s"] = float(np.median(lag)) / 1e9
        self.meta.setdefault("streams", {})[what] = entry

    def joints(self, msgs, topic: str, robot: RobotSpec, joints):
        """(phi, phidot) on the joint stamps, each None where the messages lack it."""
        if not msgs:
            raise DataFormatError(f"{self.where}: topic {topic!r} (joint states) has no messages")
        names = set().union(*(m.name for _, m in msgs))
        wheel_joints = _wheel_joints(robot, joints, names, self.where, topic)
        n = robot.n_wheels
        pos, vel = _Stream(topic), _Stream(topic)
        has_pos = has_vel = True
        for receive, m in msgs:  # names map to values; their order may change per message
            index = {name: k for k, name in enumerate(m.name)}
            if not all(j in index for j in wheel_joints):
                continue  # a message of other joints on the same topic
            ks = [index[j] for j in wheel_joints]
            has_pos &= len(m.position) == len(m.name)
            has_vel &= len(m.velocity) == len(m.name)
            stamp = _stamp_ns(m.header.stamp)
            pos.add(stamp, receive, [float(m.position[k]) for k in ks] if has_pos else [0.0] * n)
            vel.add(stamp, receive, [float(m.velocity[k]) for k in ks] if has_vel else [0.0] * n)
        if not (has_pos or has_vel):
            raise DataFormatError(
                f"{self.where}: topic {topic!r}: the joint states carry neither position nor "
                f"velocity for every message of joints {', '.join(wheel_joints)}"
            )
        self._finish(pos, "joints")
        phi = self.streams["joints"][1] if has_pos else None
        phidot = None
        if has_vel:
            self._finish(vel, "joint rates")
            phidot = self.streams.pop("joint rates")[1]
            self.meta["streams"].pop("joint rates", None)
        fields = [f for f, ok in (("position", has_pos), ("velocity", has_vel)) if ok]
        self.meta.update(joint_topic=topic, joints=wheel_joints, joint_fields=fields)
        return phi, phidot

    def transforms(self, msgs, tf_frames) -> None:
        """The ground truth from /tf: the transform (parent, child), given or the only one."""
        pairs: dict[tuple[str, str], _Stream] = {}
        for receive, m in msgs:
            for tr in m.transforms:
                key = (tr.header.frame_id.lstrip("/"), tr.child_frame_id.lstrip("/"))
                s = pairs.setdefault(key, _Stream("/tf"))
                q, v = tr.transform.rotation, tr.transform.translation
                s.add(_stamp_ns(tr.header.stamp), receive, (v.x, v.y, _yaw(q)))
        have = ", ".join(f"{a} -> {b}" for a, b in sorted(pairs)) or "none"
        if tf_frames is not None:
            key = (str(tf_frames[0]).lstrip("/"), str(tf_frames[1]).lstrip("/"))
            if key not in pairs:
                raise DataFormatError(
                    f"{self.where}: topic '/tf' has no transform {key[0]} -> {key[1]}; "
                    f"it has: {have}"
                )
        elif len(pairs) == 1:
            key = next(iter(pairs))
        else:
            raise DataFormatError(
                f"{self.where}: topic '/tf' has {len(pairs)} transforms ({have}); say which is "
                "the ground truth (tf_frames=(parent, child), --tf-frames PARENT CHILD), or "
                "read none (pose_topic='none', --pose-topic none)"
            )
        self._finish(pairs[key], "pose")
        self.meta.update(pose_topic="/tf", tf_frames=list(key))

    def poses(self, msgs, topic: str) -> None:
        """The ground truth from Odometry, PoseStamped or PoseWithCovarianceStamped."""
        s = _Stream(topic)
        for receive, m in msgs:
            pose = m.pose.pose if hasattr(m.pose, "pose") else m.pose
            xy_yaw = (pose.position.x, pose.position.y, _yaw(pose.orientation))
            s.add(_stamp_ns(m.header.stamp), receive, xy_yaw)
        self._finish(s, "pose")
        self.meta.update(pose_topic=topic)

    def yaw_rates(self, msgs, topic: str) -> None:
        s = _Stream(topic)
        for receive, m in msgs:
            s.add(_stamp_ns(m.header.stamp), receive, (m.angular_velocity.z,))
        self._finish(s, "yaw rate")
        self.meta.update(imu_topic=topic)

    def arrays(self, msgs, topic: str, what: str, n: int) -> None:
        """Voltages or currents, one value per wheel; these messages have no header."""
        s = _Stream(topic, has_header=False)
        for receive, m in msgs:
            if len(m.data) != n:
                raise DataFormatError(
                    f"{self.where}: topic {topic!r} ({what}): a message has {len(m.data)} "
                    f"values, expected {n} (one per wheel, wheel 1 first)"
                )
            s.add(None, receive, [float(x) for x in m.data])
        self._finish(s, what)
        self.meta[f"{what}_topic"] = topic

    def run(self, phi, phidot) -> MeasuredRun:
        """The run on the joint stamps inside the range every stream covers."""
        t_ns = self.streams["joints"][0]
        lo = max(int(ns[0]) for ns, _ in self.streams.values())
        hi = min(int(ns[-1]) for ns, _ in self.streams.values())
        inside = (t_ns >= lo) & (t_ns <= hi)
        if inside.sum() < 2:
            first = min(int(ns[0]) for ns, _ in self.streams.values())
            ranges = ", ".join(
                f"{what} {(ns[0] - first) / 1e9:.6g}..{(ns[-1] - first) / 1e9:.6g} s"
                for what, (ns, _) in self.streams.items()
            )
            raise DataFormatError(
                f"{self.where}: the topics do not overlap in time (fewer than 2 joint states "
                f"inside the common range); from the first stamp: {ranges}"
            )
        t0 = int(t_ns[inside][0])
        t = (t_ns[inside] - t0) / 1e9  # an int64 difference, then one correctly rounded division

        def resample(what: str) -> np.ndarray:
            ns, values = self.streams[what]
            x = (ns - t0) / 1e9
            return np.column_stack([np.interp(t, x, v) for v in values.T])

        fields: dict[str, Any] = {
            "phi": None if phi is None else phi[inside],
            "phidot": None if phidot is None else phidot[inside],
        }
        if "pose" in self.streams:
            values = self.streams["pose"][1]
            values[:, 2] = np.unwrap(values[:, 2])  # before interpolating across a wrap
            fields["pose"] = resample("pose")
        if "yaw rate" in self.streams:
            fields["yaw_rate"] = resample("yaw rate")[:, 0]
        for what in ("voltage", "current"):
            if what in self.streams:
                fields[what] = resample(what)
        for entry in self.meta.get("streams", {}).values():  # times from the run's start
            shift = (entry.pop("first_ns") - t0) / 1e9
            entry["gaps_s"] = [[a + shift, b + shift] for a, b in entry["gaps_s"]]
        self.meta.update(t0_ns=t0, dropped_outside_overlap=int((~inside).sum()))
        return MeasuredRun(t=t, source=self.where, meta=self.meta, **fields)
