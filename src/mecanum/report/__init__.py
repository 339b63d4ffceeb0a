"""Reports: self-contained offline HTML pages of figures, tables and text.

* :mod:`mecanum.report.html` — the page builder (:class:`Report`), which later parts
  of the project extend section by section;
* :mod:`mecanum.report.demo` — :func:`~mecanum.report.demo.build_demo`, the thesis
  reproduced with the corrected model (``mecanum demo``). It imports matplotlib, so
  it is not imported here.
"""

from __future__ import annotations

from mecanum.report.html import Report, ReportFigure, ReportSection, ReportTable

__all__ = ["Report", "ReportFigure", "ReportSection", "ReportTable"]
