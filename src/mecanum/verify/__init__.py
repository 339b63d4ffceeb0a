"""Verification against measured runs: comparison, calibration, the mounting check and a
roller-level virtual testbed (MuJoCo, optional).

Modules: :mod:`~mecanum.verify.measured` (the run every source produces);
:mod:`~mecanum.verify.testbed` (the roller-level MuJoCo testbed: MJCF model, runs as
measured runs, the strafe ratio against the number of rollers).
"""
