"""A roller-level virtual testbed: the robot as a MuJoCo model with K passive rollers per wheel.

The kinematic and dynamic models of mecanum treat a Mecanum wheel as an ideal constraint:
no slip along the axis of the roller in ground contact, free motion across it
(``docs/conventions.md``, the roller constraint). A real wheel has a finite number K of
barrel-shaped rollers; the one touching the ground changes as the wheel turns, and its
axis is tilted out of the ground plane except at the middle of its contact. This module
builds that wheel in MuJoCo — chassis, wheels, K hinged rollers each, contact with a floor —
drives it with wheel-rate or wheel-torque commands and records a :class:`MeasuredRun`, the
same form a real robot's log takes. Comparison and calibration then run on it as on
measured data (``docs/testbed.md``).

MuJoCo is an optional extra (``pip install mecanum[mujoco]``); it is imported inside the
functions that need it, never at import time.

Geometry of one wheel (wheel frame: x = e1 rolling direction, y = e2 axle, z up)::

    roller k = 0..K−1 (MJCF name roller{k+1}) sits at γ_k = 2πk/K about the axle, its centre
    at distance ρ from it;
    its axis is  Ry(γ_k) · s,   s = (sin δ, −cos δ, 0)   (the contact roller's s_i at γ = 0)

    each roller is a chain of spheres centred on its axis at u_j ∈ [−u_e, u_e]:
        D(u) = sqrt(ρ² + u² sin²δ)      distance of the sphere centre from the axle
        r(u) = R − D(u)                 sphere radius: every sphere touches the circle R
        u_e sin δ = ρ · tan(c·π/K)      the ends reach half-way to the next roller (c = coverage)

A roller whose centre sits at γ from the bottom constrains slip along the ground
projection of its tilted axis, so its effective roller angle is tan δ_eff = tan δ cos γ.
Averaged over one roller passage (γ uniform in [−π/K, π/K]) a strafe at a fixed wheel
rate therefore reaches sin(π/K)/(π/K) of the ideal speed, while driving forward is
unaffected: the strafe-to-forward ratio of a K-roller wheel is below 1 and tends to 1
as K grows (:func:`strafe_ratio`, ``docs/testbed.md``).
"""

from __future__ import annotations

from mecanum.verify.testbed_model import DRIVES as DRIVES
from mecanum.verify.testbed_model import MIN_END_RADIUS_RATIO as MIN_END_RADIUS_RATIO
from mecanum.verify.testbed_model import MIN_ROLLERS as MIN_ROLLERS
from mecanum.verify.testbed_model import RollerLayout as RollerLayout
from mecanum.verify.testbed_model import mjcf, roller_layout
from mecanum.verify.testbed_run import Command as Command
from mecanum.verify.testbed_run import Testbed, realtime_factor
from mecanum.verify.testbed_settings import TestbedSettings
from mecanum.verify.testbed_strafe import STRAFE_SPEED as STRAFE_SPEED
from mecanum.verify.testbed_strafe import (
    StrafeRatioRow,
    kinematic_strafe_ratio,
    roller_strafe_factor,
    strafe_ratio,
    strafe_ratio_table,
)

__all__ = [
    "StrafeRatioRow",
    "Testbed",
    "TestbedSettings",
    "kinematic_strafe_ratio",
    "mjcf",
    "realtime_factor",
    "roller_layout",
    "roller_strafe_factor",
    "strafe_ratio",
    "strafe_ratio_table",
]
# The testbed lives in testbed_settings, testbed_model (roller layout, MJCF), testbed_run
# (Testbed, realtime_factor) and testbed_strafe; every public name stays importable here
# (DRIVES, MIN_ROLLERS, MIN_END_RADIUS_RATIO, STRAFE_SPEED, Command, RollerLayout too).
