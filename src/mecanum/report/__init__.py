"""Reports: self-contained offline HTML pages of figures, tables and text.

* :mod:`mecanum.report.html` — the page builder (:class:`Report`), which later parts
  of the project extend section by section;
* :mod:`mecanum.report.demo` — :func:`~mecanum.report.demo.build_demo`, the thesis
  reproduced with the corrected model (``mecanum demo``), assembled from the sections
  in :mod:`mecanum.report.sections` (one module per part of thesis chapter 2). Both
  import matplotlib, so they are not imported here.
"""

from __future__ import annotations

from mecanum.report.html import Report, ReportFigure, ReportSection, ReportTable

__all__ = ["Report", "ReportFigure", "ReportSection", "ReportTable"]
