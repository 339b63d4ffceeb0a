"""The examples of thesis chapter 2 (§2.2–2.6) and beyond, computed for ``mecanum demo``.

One module per part of the chapter; each runs the examples and checks them against their
closed forms, the power balance or a second formulation, and returns immutable results
that :mod:`mecanum.report.sections` renders (text, tables, figures, CSVs):

* :mod:`~mecanum.studies.thesis.kinematics` — §2.2, Figs 2.4–2.8 (the roller-angle test of
  §2.3 is :mod:`mecanum.studies.roller_angle`);
* :mod:`~mecanum.studies.thesis.dynamics` — §2.4, Figs 2.10, 2.11, the printed (8)–(10) and
  the voltage drive;
* :mod:`~mecanum.studies.thesis.allocation` — §2.5, 'Figure 11', Figs 2.12–2.14 and the
  energy of other allocations; :mod:`~mecanum.studies.thesis.feasibility` — the
  feasibility on the Maxon DCX 16 S;
* :mod:`~mecanum.studies.thesis.trailer_inputs`, :mod:`~mecanum.studies.thesis.trailer_rows`,
  :mod:`~mecanum.studies.thesis.trailer_model_rows`,
  :mod:`~mecanum.studies.thesis.trailer_matrices` and :mod:`~mecanum.studies.thesis.trailers`
  — §2.6, the robot towing a trailer;
* :mod:`~mecanum.studies.thesis.towing_example` — a dynamic towing example beyond the thesis;
* :mod:`~mecanum.studies.thesis.checks` — how a run is compared with its closed form.

The time span and output interval of every run are :data:`DEMO_T_END` and :data:`DEMO_DT`.
"""

from __future__ import annotations

__all__ = ["DEMO_DT", "DEMO_T_END"]

#: Output interval of every run of the demo [s].
DEMO_DT = 0.01
#: Time span of every figure [s]; the thesis' Table 2.1 uses 10 s, its figures do not say.
DEMO_T_END = 10.0
