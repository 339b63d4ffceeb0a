"""The roller-angle study of thesis §2.3 (Table 2.1), replayed, explained and done right.

The thesis asks how the roller angle δ changes the wheel rates a robot needs to
follow a given path. Its test: the thesis robot (l = 0.1 m, d = 0.05 m,
R = 0.01 m) with rollers (δ, −δ, −δ, δ), the wanted path x − y = 0, and the inputs

    φ̇1 = 0,  φ̇2 = a2 t,  φ̇3 = a3 t,   t ∈ [0, 10] s,

with (a2, a3) tuned per δ. Table 2.1 prints the pairs and x(10) = y(10).

What the model says (``ERRATA.md`` R1–R5, derivation in ``docs/theory/kinematics.md``,
section on the roller-angle study). With J_B of (K4) for these rollers, wheels 1–3
give the body twist (with k = l cos δ + d sin δ)

    ν(t) = t · (R a2 / 2,  R tan δ · a3 / 2,  R sin δ (a2 − a3) / (2k))     (R1)

and wheel 4 turns at φ̇4 = (a2 − a3) t for every δ. The body twist grows along a
fixed direction, so the pose has a closed form (:func:`ramp_pose`). Staying on the
line x = y for all t needs the world velocity at 45° all the time; the body-frame
direction of travel is fixed, so ψ must stay constant, hence a2 = a3, and then the
robot travels at the angle δ in the body frame (:func:`straight_line_angle`): the
line x = y is reachable only for δ = 45°. The printed x(10) agree to 0.05–0.46 %
with the body-frame forward distance R a2 t²/4 = 250·a2 mm — the world x only if
ψ ≡ 0 — which suggests the thesis' solver did not propagate ψ.

This module provides

* :data:`PRINTED_TABLE_2_1` and :func:`replay_printed_rows`: the printed inputs run
  through the model;
* :func:`ramp_twist_closed_form`, :func:`ramp_twist_coefficients`, :func:`ramp_pose`,
  :func:`straight_line_inputs`, :func:`straight_line_angle`: the closed forms behind
  the impossibility;
* :func:`fit_line_inputs`: the best (a2, a3) with a2 + a3 = 1 in the least-squares
  sense, and the initial-tangent choice a2/a3 = tan δ;
* :func:`required_rates`: the study the table was after — the wheel rates each δ
  needs to follow a given trajectory exactly (inverse kinematics);
* :func:`roller_study`, :class:`RollerStudyResult` and :func:`format_table`: all of
  it together.

The package: :mod:`~mecanum.studies.roller_angle.closed_forms`,
:mod:`~mecanum.studies.roller_angle.replay`, :mod:`~mecanum.studies.roller_angle.fits`,
:mod:`~mecanum.studies.roller_angle.required` and
:mod:`~mecanum.studies.roller_angle.study`; every name is importable from
``mecanum.studies.roller_angle``.

Units: SI inside (m, s, rad); δ is given in degrees as in the thesis (``*_deg``);
a2, a3 in rad/s².
"""

from __future__ import annotations

from mecanum.studies.roller_angle.closed_forms import (
    DEFAULT_DELTAS_DEG,
    TABLE_T_END,
    line_error_integral,
    ramp_pose,
    ramp_twist_closed_form,
    ramp_twist_coefficients,
    straight_line_angle,
    straight_line_inputs,
    study_robot,
)
from mecanum.studies.roller_angle.fits import LineFitResult, fit_line_inputs
from mecanum.studies.roller_angle.replay import (
    PRINTED_TABLE_2_1,
    PrintedRow,
    ReplayResult,
    replay_printed_rows,
)
from mecanum.studies.roller_angle.required import (
    RequiredRatesResult,
    default_trajectory,
    required_rates,
)
from mecanum.studies.roller_angle.study import RollerStudyResult, format_table, roller_study

__all__ = [
    "DEFAULT_DELTAS_DEG",
    "PRINTED_TABLE_2_1",
    "TABLE_T_END",
    "LineFitResult",
    "PrintedRow",
    "ReplayResult",
    "RequiredRatesResult",
    "RollerStudyResult",
    "default_trajectory",
    "fit_line_inputs",
    "format_table",
    "line_error_integral",
    "ramp_pose",
    "ramp_twist_closed_form",
    "ramp_twist_coefficients",
    "replay_printed_rows",
    "required_rates",
    "roller_study",
    "straight_line_angle",
    "straight_line_inputs",
    "study_robot",
]
