"""The robot file's key vocabulary, where the file readers find it (:mod:`mecanum.robot_keys`).

The table is pure data and lives in the core so that every layer can read it (a sweep's
parameter names in :mod:`mecanum.studies.sweep` sit below :mod:`mecanum.io`); this module
keeps its names importable from here.
"""

from __future__ import annotations

from mecanum.robot_keys import ROBOT_KEYS, RobotKey, robot_file_keys

__all__ = ["ROBOT_KEYS", "RobotKey", "robot_file_keys"]
