"""What an interactive plot shows on the page: its panels' geometry, rows, labels and colours.

:class:`~mecanum.report.interactive.InteractiveFigure` asks this module four things:

* :func:`panel_boxes` — where each panel, its title and its legend go, in pixels of the
  page's content width (:data:`PAGE_WIDTH_PX`): a band above each panel for its title and
  one below for its tick labels and axis title, so that a title never runs into the axis
  label of the panel above; the legend beside the axes, never over the data, the row made
  taller when a legend needs it;
* :func:`screen_rows` — the rows that draw the same lines at that size: every row whose
  omission would move a line by more than :data:`SCREEN_TOLERANCE_PX` (Ramer–Douglas–Peucker
  in screen pixels, written here because it has to choose rows that serve all of a
  figure's lines at once — they share one x column — which no library's simplification
  of one line does);
* :func:`steady` — whether a column is zero up to round-off (ψ ≈ 1e-16 rad beside
  wheel angles of tens of radians, :func:`roundoff_bound`) or constant up to it (a current
  of 0.6315… A ± 1e-15): such a line is drawn flat, its bound in its name, instead of
  being autoscaled into a fake oscillation;
* :func:`column_label`, :func:`series_colour` — what a column is called on an axis or in
  a legend (``phidot1_rad_s`` → ``φ̇1``, unit ``rad/s``), and one colour per wheel or per
  label across all panels of a page.

Examples
--------
>>> column_label("phidot3_rad_s"), column_label("t_s"), column_label("copper_loss_W")
('φ̇3', 't', 'copper loss')
>>> axis_title("xT_m")
'x_T [m]'
>>> roundoff_bound([1e-16, -2e-16], reference=30.0)
2e-16
>>> roundoff_bound([0.1, 0.2], reference=30.0) is None
True
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "PAGE_WIDTH_PX",
    "PALETTE",
    "ROUNDOFF_ABS",
    "ROUNDOFF_REL",
    "SCREEN_TOLERANCE_PX",
    "PanelBox",
    "axis_title",
    "column_label",
    "legend_fits",
    "panel_boxes",
    "pixel_lines",
    "roundoff_bound",
    "screen_rows",
    "series_colour",
    "steady",
]

#: Width of a figure on the page [px]: the content width of report.css (``main``,
#: 1100 px less 2 × 2 rem of padding). Wider windows do not make plots wider.
PAGE_WIDTH_PX = 1036
#: How far a line may move when rows are left out [px]: a quarter pixel, below what a
#: screen can show (lines are drawn 2 px wide).
SCREEN_TOLERANCE_PX = 0.25
#: A column is zero up to round-off when its largest magnitude is at most
#: max(ROUNDOFF_ABS, ROUNDOFF_REL × the largest magnitude of the table's columns of the same
#: unit): 1e-12 of an SI unit is below any physical meaning (a picometre, a pico-radian),
#: and 1e-9 relative is a million times double precision's 2.2e-16 — round-off that a long
#: integration accumulates, not a quantity.
ROUNDOFF_ABS = 1e-12
ROUNDOFF_REL = 1e-9
#: plotly's default colour sequence: wheel i is always colour i − 1 (mod 10).
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip

#: Bands around a panel's axes [px]: its title above; tick labels and axis title below;
#: the y tick labels and axis title left of a panel in the second column; the figure's
#: outer margins (plotly's margin.l, r, t, b).
TITLE_PX = 26
AXIS_PX = 52
COLUMN_GAP_PX = 86
MARGIN = {"l": 72, "r": 8, "t": 8, "b": 8}
#: A legend entry's height, and its width per character and for the line sample [px]
#: (plotly at font size 10); a legend takes at most this share of its column.
LEGEND_ENTRY_PX = 17
LEGEND_CHAR_PX = 5.6
LEGEND_SAMPLE_PX = 46
LEGEND_MAX_SHARE = 0.45

# -- labels ----------------------------------------------------------------------------------

_SYMBOLS = {"t": "t", "x": "x", "y": "y", "psi": "ψ", "xdot": "ẋ", "ydot": "ẏ",
            "psidot": "ψ̇", "beta": "β", "theta": "θ", "xT": "x_T", "yT": "y_T"}  # fmt: skip
_INDEXED = {"phi": "φ", "phidot": "φ̇", "M": "M", "U": "U", "I": "I", "lambda": "λ"}
_UNITS = ("u_mm2_s2", "u_mm_s2", "rad_s2", "rad_s", "m_s2", "mm_s", "m_s", "Nm", "rad", "deg",
          "mm", "m", "V", "A", "N", "J", "W", "s")  # fmt: skip
_UNIT_TEXT = {"rad_s": "rad/s", "rad_s2": "rad/s²", "m_s": "m/s", "m_s2": "m/s²",
              "mm_s": "mm/s", "Nm": "N·m", "deg": "°", "u_mm2_s2": "u·mm²/s²",
              "u_mm_s2": "u·mm/s²"}  # fmt: skip
_INDEXED_RE = re.compile(r"^(phidot|phi|M|U|I|lambda)(\d+)$")
_WHEEL_RE = re.compile(r"^(?:[A-Za-z][A-Za-z0-9]*_)*?(?:phidot|phi|M|U|I|lambda)(\d+)_")


def _split(name: str) -> tuple[str, str]:
    """(name without its unit suffix, unit) of a column (``phidot1_rad_s`` → phidot1, rad_s)."""
    for unit in _UNITS:
        if name.endswith("_" + unit) and len(name) > len(unit) + 1:
            return name[: -len(unit) - 1], unit
    return name, ""


def unit_text(unit: str) -> str:
    """How a unit suffix is printed (``rad_s`` → ``rad/s``)."""
    return _UNIT_TEXT.get(unit, unit)


def column_label(name: str) -> str:
    """A column's name as a reader says it, without its unit: ``M2_Nm`` → ``M2``.

    The contract's columns (``docs/formats.md``) get their symbols (ψ, φ̇i, λi, x_T); a
    run prefix stays in front (``si: φ̇1``); any other column its words
    (``copper_loss_W`` → ``copper loss``).
    """
    base, _ = _split(str(name))
    parts = base.split("_")
    for k in range(len(parts)):  # the longest tail that is a symbol, with its prefix
        tail = "_".join(parts[k:])
        prefix = " ".join(parts[:k])
        symbol = _SYMBOLS.get(tail)
        m = _INDEXED_RE.match(tail)
        if m:
            symbol = f"{_INDEXED[m[1]]}{m[2]}"
        if symbol is not None:
            return f"{prefix}: {symbol}" if prefix else symbol
    return base.replace("_", " ")


def axis_title(name: str) -> str:
    """A column's label and unit for an axis: ``t_s`` → ``t [s]``."""
    _, unit = _split(str(name))
    label = column_label(name)
    return f"{label} [{unit_text(unit)}]" if unit else label


def series_colour(column: str, label: str, others: dict[str, int]) -> str:
    """The colour of a line: wheel i's columns colour i − 1; any other label its own.

    A line with a label of its own (``label`` is not its column: ``δ = 30°`` for
    ``phi4_delta30_rad``) is coloured by the label, not by the wheel it belongs to.

    ``others`` maps the labels seen so far in the figure to their colour index (the caller
    keeps it for the whole figure, so that the same label — ``δ = 30°`` — is the same colour
    in every panel); new labels take the colours after the wheels'.
    """
    m = _WHEEL_RE.match(str(column))
    if m and label == column and "closed_form" not in column:
        return PALETTE[(int(m[1]) - 1) % len(PALETTE)]
    if label not in others:
        others[label] = len(others)
    return PALETTE[(others[label] + 4) % len(PALETTE)]


# -- round-off -------------------------------------------------------------------------------


def roundoff_bound(values, *, reference: float) -> float | None:
    """The bound max|v| of a column that is zero up to round-off, else None.

    Parameters
    ----------
    values : array_like, shape (N,)
    reference : float
        The largest magnitude among the table's columns of the same unit (``values``
        included) — what the column is small against.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    peak = float(np.max(np.abs(v)))
    limit = max(ROUNDOFF_ABS, ROUNDOFF_REL * abs(float(reference)))
    return peak if peak <= limit else None


def steady(values, *, reference: float) -> tuple[float, float] | None:
    """(value, bound) of a column that is constant up to round-off, else None.

    Zero (:func:`roundoff_bound`): (0, max|v|). Else constant when the column varies by at
    most :data:`ROUNDOFF_REL` of its size (a current of 0.63153869969040 A ± 1e-15):
    (its median, its range). Autoscaled, either would draw round-off as a signal.

    Examples
    --------
    >>> steady([0.5, 0.5 + 1e-16, 0.5], reference=1.0)
    (0.5, 1.1102230246251565e-16)
    >>> steady([0.5, 0.6], reference=1.0) is None
    True
    """
    bound = roundoff_bound(values, reference=reference)
    if bound is not None:
        return 0.0, bound
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    span = float(np.ptp(v))
    if span <= ROUNDOFF_REL * float(np.max(np.abs(v))):
        return float(np.median(v)), span
    return None


# -- geometry --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class PanelBox:
    """Where a panel goes: paper fractions of its axes, their size in pixels, its legend.

    Attributes
    ----------
    x0, x1, y0, y1 : float
        The axes' domain (plotly paper coordinates, 0–1, y up).
    width_px, height_px : float
        The axes' size on the page.
    legend_x : float or None
        The legend's left edge (paper x), None for a panel without a legend.
    """

    x0: float
    x1: float
    y0: float
    y1: float
    width_px: float
    height_px: float
    legend_x: float | None


def _legend_px(labels: Sequence[str]) -> float:
    if len(labels) < 2:
        return 0.0
    return LEGEND_SAMPLE_PX + LEGEND_CHAR_PX * max(len(s) for s in labels)


def legend_fits(labels: Sequence[str], *, ncols: int) -> bool:
    """Whether a legend of these texts fits beside axes in rows of ``ncols`` panels."""
    paper_w = PAGE_WIDTH_PX - MARGIN["l"] - MARGIN["r"]
    col_w = (paper_w - COLUMN_GAP_PX * (ncols - 1)) / ncols
    return _legend_px(labels) <= LEGEND_MAX_SHARE * col_w


def panel_boxes(
    labels: Sequence[Sequence[str]], *, ncols: int, row_px: float, path: bool = False
) -> tuple[list[PanelBox], int]:
    """The boxes of panels with these legend labels, in rows of ``ncols``, and the height.

    Parameters
    ----------
    labels : sequence of sequence of str
        Per panel, its lines' legend texts (one line: no legend).
    ncols : int
    row_px : float
        The least height of a row of panels [px]; a row whose legend is longer is taller.
    path : bool
        One panel of equal axis scales: no legend column is taken from its width.

    Returns
    -------
    (list of PanelBox, int)
        The boxes in panel order and the figure's height [px].
    """
    n = len(labels)
    nrows = math.ceil(n / ncols)
    paper_w = PAGE_WIDTH_PX - MARGIN["l"] - MARGIN["r"]
    col_w = (paper_w - COLUMN_GAP_PX * (ncols - 1)) / ncols
    heights = []
    for r in range(nrows):
        entries = max(len(labels[k]) for k in range(r * ncols, min(n, (r + 1) * ncols)))
        legend = entries * LEGEND_ENTRY_PX + 12 if entries > 1 else 0
        heights.append(max(row_px, TITLE_PX + AXIS_PX + legend))
    paper_h = sum(heights)
    boxes = []
    for k, lab in enumerate(labels):
        r, c = divmod(k, ncols)
        left = c * (col_w + COLUMN_GAP_PX)
        legend = 0.0 if path and n == 1 else min(_legend_px(lab), LEGEND_MAX_SHARE * col_w)
        right = left + col_w - legend
        top = sum(heights[:r]) + TITLE_PX
        bottom = sum(heights[: r + 1]) - AXIS_PX
        boxes.append(
            PanelBox(
                x0=left / paper_w,
                x1=right / paper_w,
                y0=1 - bottom / paper_h,
                y1=1 - top / paper_h,
                width_px=right - left,
                height_px=bottom - top,
                legend_x=(right + 8) / paper_w if len(lab) > 1 else None,
            )
        )
    return boxes, math.ceil(paper_h + MARGIN["t"] + MARGIN["b"])


# -- the rows a screen needs -----------------------------------------------------------------


def _shared_rdp(px: np.ndarray, py: np.ndarray, tol: float) -> np.ndarray:
    """Rows that keep every line (px[k], py[k]) within ``tol`` of itself (bool mask).

    Ramer–Douglas–Peucker on several lines at once that share their rows (the figure's
    one x column): a span between two kept rows is split at the row farthest from its
    chord (as a segment) in the line where that distance is largest, while it is more than
    ``tol``; all spans of one level at a time (vectorised). Lines split the same spans, so
    the rows serve them all — kept per line and joined, 40 smooth lines would keep 7 times
    as many. Rows where any line is not finite, and their neighbours, are always kept.

    Parameters
    ----------
    px, py : ndarray, shape (L, N)
        The lines in screen pixels.
    """
    n = px.shape[1]
    keep = np.zeros(n, dtype=bool)
    if n == 0:
        return keep
    finite = np.all(np.isfinite(px) & np.isfinite(py), axis=0)
    keep[0] = keep[-1] = True
    bad = np.flatnonzero(~finite)
    for shift in (-1, 0, 1):
        keep[np.clip(bad + shift, 0, n - 1)] = True
    kept = np.flatnonzero(keep)
    a, b = kept[:-1], kept[1:]
    ok = finite[a] & finite[b] & (b - a > 1)
    a, b = a[ok], b[ok]
    while a.size:
        lengths = b - a - 1
        starts = np.cumsum(lengths) - lengths
        seg = np.repeat(np.arange(a.size), lengths)
        idx = np.arange(lengths.sum()) - starts[seg] + a[seg] + 1
        ax, ay, bx, by = px[:, a[seg]], py[:, a[seg]], px[:, b[seg]], py[:, b[seg]]
        dx, dy = bx - ax, by - ay
        len2 = dx * dx + dy * dy
        rx, ry = px[:, idx] - ax, py[:, idx] - ay
        u = np.clip((rx * dx + ry * dy) / np.where(len2 > 0, len2, 1.0), 0.0, 1.0)
        dist = np.hypot(rx - u * dx, ry - u * dy).max(axis=0)  # the worst line per row
        order = np.lexsort((-dist, seg))  # per span, its farthest row first
        far = order[starts]
        split = dist[far] > tol
        mid = idx[far][split]
        keep[mid] = True
        a, b = np.concatenate([a[split], mid]), np.concatenate([mid, b[split]])
        more = b - a > 1
        a, b = a[more], b[more]
    return keep


def _span(values: np.ndarray) -> tuple[float, float]:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return 0.0, 1.0
    lo, hi = float(v.min()), float(v.max())
    return (lo, hi) if hi > lo else (lo - 0.5, lo + 0.5)


def pixel_lines(
    x: np.ndarray, ys: Sequence[np.ndarray], box: PanelBox, *, equal: bool = False
) -> list[tuple[np.ndarray, np.ndarray]]:
    """A panel's lines in screen pixels: (px, py) per y column, at the axes' autorange.

    The axes' ranges are the data's (plotly's autorange less its 5 % padding: the scale
    taken is the larger, so a test of pixels is the stricter). ``equal``: one scale for
    both axes (a path).
    """
    x = np.asarray(x, dtype=float)
    if not ys:
        return []
    y_all = np.concatenate([np.asarray(y, dtype=float) for y in ys])
    (x_lo, x_hi), (y_lo, y_hi) = _span(x), _span(y_all)
    sx = box.width_px / (x_hi - x_lo)
    sy = box.height_px / (y_hi - y_lo)
    if equal:
        sx = sy = min(sx, sy)
    px = (x - x_lo) * sx
    return [(px, (np.asarray(y, dtype=float) - y_lo) * sy) for y in ys]


def screen_rows(
    lines: Sequence[tuple[np.ndarray, np.ndarray]],
    n_rows: int,
    *,
    width_px: float = PAGE_WIDTH_PX,
    tolerance: float = SCREEN_TOLERANCE_PX,
) -> np.ndarray:
    """The rows (bool mask) that draw all ``lines`` within ``tolerance`` pixels.

    Parameters
    ----------
    lines : sequence of (ndarray, ndarray), shape (N,) each
        The figure's lines in screen pixels (:func:`pixel_lines`), sharing their rows.
    n_rows : int
        N.
    width_px : float
        The widest axes: a table of more than 4 rows per pixel is first cut to each line's
        pixel envelope (:func:`_envelope`), which draws it the same.
    tolerance : float
        Pixels a line may move.
    """
    keep = np.zeros(n_rows, dtype=bool)
    if n_rows:
        keep[0] = keep[-1] = True
    if not lines:
        return keep
    rows = np.arange(n_rows)
    if n_rows > 4 * width_px:
        rows = np.unique(np.concatenate([_envelope(px, py, width_px) for px, py in lines]))
    px = np.stack([px[rows] for px, _ in lines])
    py = np.stack([py[rows] for _, py in lines])
    keep[rows[_shared_rdp(px, py, tolerance)]] = True
    return keep


def _envelope(px: np.ndarray, py: np.ndarray, width_px: float) -> np.ndarray:
    """Rows of a long line that draw it to the pixel: per pixel column (of x, or of the row
    index for a path, whose x goes back and forth) its first, last, lowest and highest row
    (the "M4" envelope of a rasterised line); non-finite rows are kept."""
    n = px.size
    monotonic = bool(np.all(np.diff(px[np.isfinite(px)]) >= 0))
    key = px if monotonic else np.arange(n) * (width_px / n)
    bucket = np.floor(np.nan_to_num(key, nan=-1.0)).astype(np.int64)
    rows = [np.flatnonzero(~(np.isfinite(px) & np.isfinite(py)))]
    edges = np.flatnonzero(np.diff(bucket)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [n]]) - 1
    rows += [starts, ends]
    for pick in (np.fmin, np.fmax):
        best = pick.reduceat(py, starts)
        rows.append(np.flatnonzero(py == np.repeat(best, ends - starts + 1)))
    return np.unique(np.concatenate(rows))
