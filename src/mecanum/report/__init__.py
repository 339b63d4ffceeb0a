"""Reports: self-contained offline HTML pages of figures, tables, plots and animations.

* :mod:`mecanum.report.html` — the page builder (:class:`Report`), which later parts
  of the project extend section by section;
* :mod:`mecanum.report.interactive` — interactive plotly figures of result columns and
  the canvas animation of the robot (plotly.js from the installed ``plotly`` package and
  our scripts in ``mecanum/report/static/``, all inlined), laid out and cut to what the
  screen shows by :mod:`mecanum.report.screen`; the animation's page data in
  :mod:`mecanum.report.scene`;
* :mod:`mecanum.report.results` — :func:`~mecanum.report.results.build_results_report`,
  the page of any result CSVs (``mecanum report``);
* :mod:`mecanum.report.demo` — :func:`~mecanum.report.demo.build_demo`, the thesis
  reproduced with the corrected model (``mecanum demo``), assembled from the sections
  in :mod:`mecanum.report.sections` (one module per part of thesis chapter 2). It and
  :mod:`~mecanum.report.results` import matplotlib, so they are not imported here.
"""

from __future__ import annotations

from mecanum.report.html import Report, ReportFigure, ReportSection, ReportTable

__all__ = ["Report", "ReportFigure", "ReportSection", "ReportTable"]
