"""Figures: a new figure on no backend, the shared axes helpers, and PNG and file output.

Figures are built with :class:`~matplotlib.figure.Figure` directly (no pyplot); rendering
goes through the Agg canvas that ``savefig`` picks for PNG. :func:`figure_png` returns the
bytes, :func:`save_figure` writes a file atomically.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mecanum.geometry import RobotSpec
from mecanum.io.atomic import atomic_write_bytes

__all__ = ["DEFAULT_DPI", "ROW_MARGINS", "figure_png", "new_figure", "save_figure"]

#: Resolution of saved figures [dots per inch]: sharp on screen, small files.
DEFAULT_DPI = 110

#: Fixed margins of a 1 × 2 row of panels (10 × 4 in) with a title.
ROW_MARGINS = dict(left=0.07, right=0.98, bottom=0.12, top=0.85, wspace=0.22)


def new_figure(
    *, figsize: tuple[float, float] = (6.4, 4.8), layout: str | None = "constrained"
) -> Figure:
    """A new figure on no backend (PNG output through Agg), constrained layout by default.

    Multi-panel figures of fixed design (:func:`plot_run`, :func:`plot_roller_study`)
    use ``layout=None`` and fixed margins instead: constrained layout measures every
    text and would take about half the rendering time.

    Examples
    --------
    >>> new_figure().get_size_inches().tolist()
    [6.4, 4.8]
    """
    return Figure(figsize=figsize, layout=layout)


def _axes(ax: Axes | None) -> Axes:
    return new_figure().add_subplot() if ax is None else ax


def _wheel_label(run_or_robot, i: int) -> str:
    robot = run_or_robot if isinstance(run_or_robot, RobotSpec) else run_or_robot.robot
    return f"{i + 1} ({robot.wheels[i].name})"


#: Letters with a combining dot (U+0307), which Agg draws without the dot, and their
#: mathtext forms. Labels keep the Unicode (for users and tests); only the rendered
#: image uses mathtext.
_DOTTED = {
    "φ̇": r"$\dot{\varphi}$",
    "ψ̇": r"$\dot{\psi}$",
    "θ̇": r"$\dot{\theta}$",
    "β̇": r"$\dot{\beta}$",
    "ẋ": r"$\dot{x}$",
    "ẏ": r"$\dot{y}$",
}


def _render_dots(fig: Figure) -> None:
    """Replace dotted letters in every text of ``fig`` by their mathtext forms."""
    for text in fig.findobj(lambda a: hasattr(a, "get_text") and hasattr(a, "set_text")):
        value = text.get_text()
        if isinstance(value, str) and "\u0307" in value and "$" not in value:
            for plain, mathtext in _DOTTED.items():
                value = value.replace(plain, mathtext)
            text.set_text(value)


def figure_png(fig: Figure, *, dpi: int = DEFAULT_DPI) -> bytes:
    """The figure rendered as PNG bytes (Agg), without touching the file system.

    Examples
    --------
    >>> figure_png(new_figure(figsize=(1, 1)), dpi=10)[:8]
    b'\\x89PNG\\r\\n\\x1a\\n'
    """
    buf = io.BytesIO()
    _render_dots(fig)
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def save_figure(fig: Figure, path: str | os.PathLike, *, dpi: int = DEFAULT_DPI) -> Path:
    """Write the figure to ``path`` atomically (``mecanum.io.atomic``): whole or not at all.

    The format follows the suffix (``.png``, ``.svg``, ``.pdf``). The figure is
    rendered in memory first, so a rendering error leaves no file behind.

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = save_figure(new_figure(figsize=(1, 1)), pathlib.Path(tempfile.mkdtemp()) / "f.png",
    ...                 dpi=10)
    >>> p.read_bytes()[:4]
    b'\\x89PNG'
    """
    p = Path(path)
    fmt = p.suffix.lstrip(".").lower() or "png"
    buf = io.BytesIO()
    _render_dots(fig)
    fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(p, buf.getvalue())
    return p
