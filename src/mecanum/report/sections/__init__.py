"""The sections of ``mecanum demo``, one module per part of thesis chapter 2.

* :mod:`~mecanum.report.sections.piece` — a section as data (:class:`Piece`) and the
  number formatting of its text;
* :mod:`~mecanum.report.sections.kinematics` — §2.2–2.3 (Figs 2.4–2.9, Table 2.1);
* :mod:`~mecanum.report.sections.dynamics` — §2.4 (Figs 2.10, 2.11, the printed (8)–(10));
* :mod:`~mecanum.report.sections.allocation` — §2.5 ('Figure 11', Figs 2.12–2.14);
* :mod:`~mecanum.report.sections.trailers` — §2.6: the runs (scenario 1's singular
  configuration, Figs 2.16–2.21) and the section order;
  :mod:`~mecanum.report.sections.trailer_matrices` its constraint-matrix section, with
  the printed rows transcribed in :mod:`~mecanum.report.sections.trailer_rows` and the
  inputs the thesis does not give in :mod:`~mecanum.report.sections.trailer_inputs`.

Each section module computes and renders its :class:`~mecanum.report.sections.piece.Piece`
objects in memory; :func:`mecanum.report.demo.build_demo` assembles and writes them.
"""
