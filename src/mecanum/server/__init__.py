"""``mecanum serve``: the interactive explorer, a local web app (``docs/explorer.md``).

A user loads a robot file or a preset, adds and removes wheels, edits their layout,
headings and roller angles, the masses and the motor, and a trajectory, and sees the wheel
rates, torques and an animation of the robot update. Requests are checked on
the server by the command line's own checks (:mod:`mecanum.server.api`); the HTTP side,
its limits and routes are in :mod:`mecanum.server.http`.
"""

from mecanum.server.api import Limits, RequestError, explore, preset_robot, robot_file
from mecanum.server.http import ExplorerServer, make_server

__all__ = [
    "ExplorerServer",
    "Limits",
    "RequestError",
    "explore",
    "make_server",
    "preset_robot",
    "robot_file",
]
