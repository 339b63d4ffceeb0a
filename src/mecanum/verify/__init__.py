"""Verification against measured runs: comparison, calibration, the mounting check and a
roller-level virtual testbed (MuJoCo, optional).

Modules: :mod:`~mecanum.verify.measured` (the run every source produces).
"""
