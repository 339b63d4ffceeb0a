"""The sections of ``mecanum demo``, one module per part of thesis chapter 2.

* :mod:`~mecanum.report.sections.piece` — a section as data (:class:`Piece`) and the
  number formatting of its text;
* :mod:`~mecanum.report.sections.kinematics` — §2.2–2.3 (Figs 2.4–2.9, Table 2.1);
* :mod:`~mecanum.report.sections.dynamics` — §2.4 (Figs 2.10, 2.11, the printed (8)–(10));
* :mod:`~mecanum.report.sections.allocation` — §2.5 ('Figure 11', Figs 2.12–2.14), with
  :mod:`~mecanum.report.sections.allocation_energy` (other allocations),
  :mod:`~mecanum.report.sections.feasibility` (the DCX 16 S at 6 V) and the shared
  :mod:`~mecanum.report.sections.allocation_style`;
* :mod:`~mecanum.report.sections.trailers` — §2.6: the runs (scenario 1's singular
  configuration, Figs 2.16–2.21) and the section order;
  :mod:`~mecanum.report.sections.trailer_matrices` its constraint-matrix section, with
  the printed rows transcribed in :mod:`~mecanum.report.sections.trailer_rows` and the
  sidecars and inputs in :mod:`~mecanum.report.sections.trailer_inputs`;
* :mod:`~mecanum.report.sections.towing` — a dynamic towing example beyond the thesis.

The runs, fits and comparisons behind each section are computed in
:mod:`mecanum.studies.thesis` (and :mod:`mecanum.studies.roller_angle`); each section
module renders their results into :class:`~mecanum.report.sections.piece.Piece` objects
in memory, and :func:`mecanum.report.demo.build_demo` assembles and writes them.
"""
