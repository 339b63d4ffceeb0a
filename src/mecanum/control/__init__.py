"""Driving a robot: following a plan (the tracking controller, the plant it is tested on, the
trailer steering) and limiting the commands sent.

=================  ====================================================================
 module             its one job
=================  ====================================================================
 ``reference``      the contract CSV as a reference in time: :class:`PlannedTrajectory`
 ``follower``       the holonomic tracking controller: :class:`TrajectoryFollower`
 ``plant``          the driven robot with model error, slip and noise: :class:`SlipPlant`
 ``closed_loop``    controller + plant at a control rate: :func:`follow`, :class:`FollowRun`
 ``testbed_loop``   the same on the MuJoCo roller testbed: :func:`follow_on_testbed`
 ``trailer_path``   an axle path made drivable (flatness), or refused: :func:`plan_trailer_path`
 ``trailer_follow`` the axle steered along it, closed loop: :class:`TrailerSteering`
 ``limiter``        one axis' speed, acceleration and jerk limits: :class:`SpeedLimiter`
=================  ====================================================================
"""

from __future__ import annotations

from mecanum.control.closed_loop import FollowRun, follow, tracking_figures
from mecanum.control.follower import FollowerGains, TrajectoryFollower, scale_to_limit
from mecanum.control.limiter import SpeedLimiter
from mecanum.control.plant import ModelError, SensorNoise, SlipPlant, perturbed
from mecanum.control.reference import REQUIRED_COLUMNS, PlannedTrajectory, ReferenceSample
from mecanum.control.testbed_loop import follow_on_testbed
from mecanum.control.trailer_follow import TrailerFollowRun, TrailerSteering, steer_trailer
from mecanum.control.trailer_path import (
    DEFAULT_JACKKNIFE_ANGLE,
    TrailerPathRefused,
    TrailerPlan,
    plan_trailer_path,
)

__all__ = [
    "DEFAULT_JACKKNIFE_ANGLE",
    "REQUIRED_COLUMNS",
    "FollowRun",
    "FollowerGains",
    "ModelError",
    "PlannedTrajectory",
    "ReferenceSample",
    "SensorNoise",
    "SlipPlant",
    "SpeedLimiter",
    "TrailerFollowRun",
    "TrailerPathRefused",
    "TrailerPlan",
    "TrailerSteering",
    "TrajectoryFollower",
    "follow",
    "follow_on_testbed",
    "perturbed",
    "plan_trailer_path",
    "scale_to_limit",
    "steer_trailer",
    "tracking_figures",
]
