"""Following a plan: the tracking controller, the plant it is tested on, the trailer steering.

=================  ====================================================================
 module             its one job
=================  ====================================================================
 ``reference``      the contract CSV as a reference in time: :class:`PlannedTrajectory`
 ``follower``       the holonomic tracking controller: :class:`TrajectoryFollower`
 ``plant``          the driven robot with model error, slip and noise: :class:`SlipPlant`
 ``closed_loop``    controller + plant at a control rate: :func:`follow`, :class:`FollowRun`
=================  ====================================================================
"""

from __future__ import annotations

from mecanum.control.closed_loop import FollowRun, follow, tracking_figures
from mecanum.control.follower import FollowerGains, TrajectoryFollower, scale_to_limit
from mecanum.control.plant import ModelError, SensorNoise, SlipPlant, perturbed
from mecanum.control.reference import REQUIRED_COLUMNS, PlannedTrajectory, ReferenceSample

__all__ = [
    "REQUIRED_COLUMNS",
    "FollowRun",
    "FollowerGains",
    "ModelError",
    "PlannedTrajectory",
    "ReferenceSample",
    "SensorNoise",
    "SlipPlant",
    "TrajectoryFollower",
    "follow",
    "perturbed",
    "scale_to_limit",
    "tracking_figures",
]
