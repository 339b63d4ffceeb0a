"""The demo's sections as data, and how their text quotes numbers.

A :class:`Piece` is one section of ``report.html``: its paragraphs, tables, one figure
(PNG bytes) and the CSV columns and sidecar behind it, computed and rendered but not
yet written (:func:`mecanum.report.demo.build_demo` writes them all at the end, so a
failure leaves nothing half-written). The helpers format numbers for the text: ``_g``
to significant digits, ``_e`` an error in e-notation, ``_deg`` an angle in degrees,
``_set`` a set of known wheels 1-based; ``_closed_form_marks`` draws a closed form as
markers on a figure's axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mecanum.report.html import ReportTable
from mecanum.studies.thesis import DEMO_DT, DEMO_T_END

__all__ = ["COMMAND", "DEMO_DT", "DEMO_T_END", "GENERATOR", "Piece"]

#: Closed forms are drawn as markers on every this many output rows.
_MARK_EVERY = 50
#: The ``command`` of every sidecar, and the function that made the files.
COMMAND = ["mecanum", "demo"]
GENERATOR = "mecanum.report.demo.build_demo"


@dataclass
class Piece:
    """One figure of the demo, computed and rendered, not yet written."""

    key: str
    title: str
    paragraphs: list[str]
    png: bytes
    caption: str
    csv_columns: dict[str, np.ndarray]
    sidecar: dict
    tables: list[ReportTable] = field(default_factory=list)


def _g(x: float, digits: int = 6) -> str:
    """A number for the text: ``digits`` significant digits, −0 shown as 0."""
    x = float(x)
    return f"{x + 0.0:.{digits}g}"


def _e(x: float) -> str:
    """An error for the text, 1 significant digit in e-notation (0 stays 0)."""
    x = float(x)
    return "0" if x == 0 else f"{x:.1e}"


def _set(known) -> str:
    return "{" + ", ".join(str(k + 1) for k in known) + "}"


def _deg(a: float, digits: int = 5) -> str:
    d = math.degrees(float(a))
    return f"{_g(0.0 if abs(d) < 1e-9 else d, digits)}°"  # round-off around 0 shows as 0°


def _closed_form_marks(ax, t, values, label: str) -> None:
    ax.plot(
        t[::_MARK_EVERY],
        values[::_MARK_EVERY],
        "o",
        ms=4.5,
        mfc="none",
        mec="k",
        mew=1.0,
        label=label,
    )
