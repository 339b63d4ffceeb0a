"""WPILib's form of the pose estimator: odometry history and the corrections of late fixes.

:class:`GainHistory` keeps what :class:`~mecanum.estimation.PoseEstimator` needs for
WPILib's semantics (``docs/theory/estimation.md``, (E2)–(E4)): the odometry poses of the last
``history`` seconds and the corrections (t, corrected pose, odometry pose at t), from which
the estimate at any kept time is the latest correction applied to the odometry since.
"""

from __future__ import annotations

import bisect

from mecanum.estimation._plain import Pose, compose, interpolate, relative

__all__ = ["GainHistory"]

_COMPACT = 512  # compact the lists when this many dropped entries pile up at their front


class GainHistory:
    """Odometry poses of the last ``history`` seconds and the corrections, (E2)."""

    def __init__(self, pose: Pose, history: float) -> None:
        self.history = history
        self.times: list[float] = []
        self.poses: list[Pose] = []
        self.start = 0  # index of the oldest kept sample
        self.fixes: list[tuple[float, Pose, Pose]] = []  # (t, corrected pose, odometry pose)
        self.estimate: Pose = pose

    def advance(self, t: float, odom: Pose) -> Pose:
        """Keep the odometry pose at t; the estimate now."""
        times, poses = self.times, self.poses
        times.append(t)
        poses.append(odom)
        start = self.start
        while t - times[start] >= self.history:
            start += 1
        if start >= _COMPACT:
            del times[:start], poses[:start]
            start = 0
        self.start = start
        if self.fixes:
            _, corrected, at = self.fixes[-1]
            self.estimate = compose(corrected, relative(odom, at))
        else:
            self.estimate = odom
        return self.estimate

    def odometry_at(self, t: float) -> Pose:
        """The odometry at t, along the constant twist between samples, clamped."""
        times, start = self.times, self.start
        if t <= times[start]:
            return self.poses[start]
        if t >= times[-1]:
            return self.poses[-1]
        k = bisect.bisect_left(times, t, start)
        t0, t1 = times[k - 1], times[k]
        if t1 == t:
            return self.poses[k]
        return interpolate(self.poses[k - 1], self.poses[k], (t - t0) / (t1 - t0))

    def sample(self, t: float) -> Pose | None:
        """The estimate at t (clamped into the history), (E2); None without history."""
        if not self.times:
            return None
        t = min(max(t, self.times[self.start]), self.times[-1])
        odom = self.odometry_at(t)
        fixes = self.fixes
        if not fixes or t < fixes[0][0]:
            return odom
        k = bisect.bisect_right([f[0] for f in fixes], t) - 1
        _, corrected, at = fixes[k]
        return compose(corrected, relative(odom, at))

    def clean(self) -> None:
        """Drop the corrections no sample of the history needs any more (WPILib's clean-up)."""
        fixes = self.fixes
        if not fixes:
            return
        oldest = self.times[self.start]
        if oldest < fixes[0][0]:
            return
        k = bisect.bisect_right([f[0] for f in fixes], oldest) - 1
        if k > 0:
            del fixes[:k]

    def apply(self, t: float, corrected: Pose, odom_at_t: Pose, odom_now: Pose) -> Pose:
        """Record the correction at t (dropping those after t, replacing one at t); the estimate."""
        fixes = self.fixes
        while fixes and fixes[-1][0] > t:
            fixes.pop()
        if fixes and fixes[-1][0] == t:
            fixes.pop()
        fixes.append((t, corrected, odom_at_t))
        self.estimate = compose(corrected, relative(odom_now, odom_at_t))
        return self.estimate
