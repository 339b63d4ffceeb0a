"""A self-contained, offline HTML report assembled from sections.

A :class:`Report` is a list of sections, each with a title, paragraphs, figures
(PNG bytes, inlined as ``data:`` URIs — or, where the section draws the same figure
interactively and the PNG is a file beside the page, linked unless ``embed_png``),
tables (whose cells may link to a section), links to local files and, optionally,
interactive plotly figures and robot animations (:mod:`mecanum.report.interactive`);
later parts of the project (dynamics, allocation, trailers, verification) append their
own sections. :meth:`Report.render` returns one HTML page with its style sheet and
scripts inline and no external resource at all (no CDN, no web fonts): plotly.js is
read from the installed ``plotly`` package and inlined gzipped (``report.js`` unpacks it
after the page has loaded, then draws the figures lazily), our scripts from
``mecanum/report/static/``; so it opens anywhere, offline, and can be mailed as one
file. A page without interactive parts has no script at all. With interactive figures
but without ``plotly`` installed the page says it is static and shows the PNGs. All
text is HTML-escaped, all embedded data escaped for its ``<script>`` element.

Examples
--------
>>> report = Report("Demo")
>>> _ = report.add_section("Results", ["x < y & y > z"],
...                        tables=[ReportTable(("a", "b"), [("1", "2")])])
>>> page = report.render()
>>> "x &lt; y &amp; y &gt; z" in page, page.count("<table")
(True, 1)
"""

from __future__ import annotations

import base64
import html
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from mecanum.io.atomic import atomic_write_text
from mecanum.report.interactive import (
    AnimationBlock,
    InteractiveFigure,
    inline_script,
    plotly_gzip_base64,
    plotly_source,
    static_text,
)

__all__ = ["Report", "ReportFigure", "ReportSection", "ReportTable"]

_NUMBER = re.compile(r"^[\s+\-−]*[0-9.,]+(e[+\-−]?[0-9]+)?\s*%?$", re.IGNORECASE)


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def _slug(text: str, taken: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"
    slug, k = base, 2
    while slug in taken:
        slug, k = f"{base}-{k}", k + 1
    taken.add(slug)
    return slug


@dataclass(frozen=True, slots=True)
class ReportFigure:
    """A figure: PNG bytes, inlined into the page, with a caption.

    Attributes
    ----------
    png : bytes
        The image (PNG).
    caption : str
        Text under the figure.
    alt : str
        Text for readers that cannot see the image; default the caption.
    file : str, optional
        Relative path of the same image next to the report, linked from the caption.
    """

    png: bytes
    caption: str
    alt: str = ""
    file: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.png, bytes) or not self.png.startswith(b"\x89PNG\r\n\x1a\n"):
            raise ValueError("ReportFigure.png must be the bytes of a PNG image")

    def render_link(self) -> str:
        """A line linking the PNG file beside the page, for a figure the page also draws."""
        return (
            f'<p class="static-link">Static figure: <a href="{_esc(_relative(self.file))}">'
            f"{_esc(self.file)}</a> — {_esc(self.caption)} (the PNG beside this page, for "
            "printing and slides)</p>"
        )

    def render(self) -> str:
        """The ``<figure>`` element."""
        data = base64.b64encode(self.png).decode("ascii")
        link = ""
        if self.file:
            link = f' (<a href="{_esc(_relative(self.file))}">{_esc(self.file)}</a>)'
        alt = _esc(self.alt or self.caption)
        return (
            f'<figure><img src="data:image/png;base64,{data}" alt="{alt}">'
            f"<figcaption>{_esc(self.caption)}{link}</figcaption></figure>"
        )


@dataclass(frozen=True, slots=True)
class ReportTable:
    """A table of already formatted cells.

    Attributes
    ----------
    header : sequence of str
        Column headings (with units).
    rows : sequence of sequence of str
        Cells; numbers are right-aligned.
    caption : str
        Table caption.
    marked : iterable of (int, int)
        (row, column) indices, 0-based over ``rows``, of cells to highlight (e.g. the
        entries in which two versions of a matrix differ); say in the caption what the
        highlight means.
    links : mapping of (int, int) to str
        (row, column) → where the cell links to: ``#anchor`` (a section of the page) or a
        relative path beside it.

    Examples
    --------
    >>> ReportTable(("a", "b"), [("1", "2")], marked=[(0, 1)]).render().count('class="num marked"')
    1
    >>> linked = ReportTable(("a",), [("Fig 2.4",)], links={(0, 0): "#fig-2-4"})
    >>> linked.render().count('<a href="#fig-2-4">Fig 2.4</a>')
    1
    """

    header: Sequence[str]
    rows: Sequence[Sequence[str]]
    caption: str = ""
    marked: frozenset[tuple[int, int]] = frozenset()
    links: Mapping[tuple[int, int], str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "header", tuple(str(h) for h in self.header))
        rows = tuple(tuple(str(c) for c in r) for r in self.rows)
        bad = [i for i, r in enumerate(rows) if len(r) != len(self.header)]
        if bad:
            raise ValueError(
                f"table {self.caption!r}: rows {bad} do not have {len(self.header)} cells"
            )
        object.__setattr__(self, "rows", rows)
        marked = frozenset((int(i), int(j)) for i, j in self.marked)
        outside = sorted(
            (i, j) for i, j in marked if not (0 <= i < len(rows) and 0 <= j < len(self.header))
        )
        if outside:
            raise ValueError(
                f"table {self.caption!r}: marked cells {outside} are outside its "
                f"{len(rows)} × {len(self.header)} cells"
            )
        object.__setattr__(self, "marked", marked)
        links = {(int(i), int(j)): str(h) for (i, j), h in dict(self.links).items()}
        for (i, j), href in links.items():
            if not (0 <= i < len(rows) and 0 <= j < len(self.header)):
                raise ValueError(f"table {self.caption!r}: link of cell {(i, j)} is outside it")
            if not href.startswith("#"):
                _relative(href)
        object.__setattr__(self, "links", links)

    def render(self) -> str:
        """The ``<table>`` element."""
        parts = ["<table>"]
        if self.caption:
            parts.append(f"<caption>{_esc(self.caption)}</caption>")
        parts.append(
            "<thead><tr>"
            + "".join(f"<th>{_esc(h)}</th>" for h in self.header)
            + "</tr></thead><tbody>"
        )
        for i, row in enumerate(self.rows):
            cells = []
            for j, c in enumerate(row):
                classes = ["num"] if _NUMBER.match(c) else []
                if (i, j) in self.marked:
                    classes.append("marked")
                cls = f' class="{" ".join(classes)}"' if classes else ""
                text = _esc(c)
                if (i, j) in self.links:
                    text = f'<a href="{_esc(self.links[(i, j)])}">{text}</a>'
                cells.append(f"<td{cls}>{text}</td>")
            parts.append("<tr>" + "".join(cells) + "</tr>")
        parts.append("</tbody></table>")
        return "".join(parts)


def _relative(path: str) -> str:
    p = str(path).replace(os.sep, "/")
    if re.match(r"^[a-z][a-z0-9+.\-]*:", p, re.IGNORECASE) or p.startswith(("/", "//")):
        raise ValueError(f"report links must be relative paths next to the report, got {path!r}")
    return p


@dataclass(frozen=True, slots=True)
class ReportSection:
    """One section of a :class:`Report` (see :meth:`Report.add_section`)."""

    title: str
    anchor: str
    paragraphs: tuple[str, ...] = ()
    figures: tuple[ReportFigure, ...] = ()
    tables: tuple[ReportTable, ...] = ()
    files: tuple[tuple[str, str], ...] = field(default=())
    plots: tuple[InteractiveFigure, ...] = ()
    animations: tuple[AnimationBlock, ...] = ()

    def render(self, *, interactive: bool = False, embed_png: bool = False) -> str:
        """The ``<section>`` element.

        With ``interactive`` the plotly figures come first; a PNG that is a file beside the
        page (``ReportFigure.file``) is then linked, not inlined — it would repeat the
        interactive figure — unless ``embed_png``; the other PNGs fold into a "static
        figure" box (opened for printing). Without ``interactive`` the plotly figures are
        left out and the PNGs shown.
        """
        parts = [f'<section id="{_esc(self.anchor)}"><h2>{_esc(self.title)}</h2>']
        parts += [f"<p>{_esc(p)}</p>" for p in self.paragraphs]
        parts += [t.render() for t in self.tables]
        parts += [a.render(f"{self.anchor}--anim{k}") for k, a in enumerate(self.animations)]
        if interactive and self.plots:
            parts += [p.render(f"{self.anchor}--plot{k}") for k, p in enumerate(self.plots)]
            linked = [f for f in self.figures if f.file and not embed_png]
            parts += [f.render_link() for f in linked]
            folded = [f for f in self.figures if f not in linked]
            if folded:
                parts.append(
                    '<details class="static"><summary>Static figure (PNG, also used for '
                    "printing)</summary>"
                )
                parts += [f.render() for f in folded]
                parts.append("</details>")
        else:
            parts += [f.render() for f in self.figures]
        if self.files:
            parts.append('<p>Data:</p><ul class="files">')
            parts += [
                f'<li><a href="{_esc(_relative(path))}">{_esc(label)}</a></li>'
                for label, path in self.files
            ]
            parts.append("</ul>")
        parts.append("</section>")
        return "\n".join(parts)


class Report:
    """An HTML report built section by section.

    Parameters
    ----------
    title : str
        Page title and heading.
    subtitle : str
        A line under the heading.
    footer : str
        Small print at the end (e.g. the version that made the report).
    embed_png : bool
        Inline every PNG, also those the page draws interactively and links beside it
        (the page then prints without the files beside it, at ~250 kB a figure).

    Examples
    --------
    >>> r = Report("Run", subtitle="made offline")
    >>> s = r.add_section("First", ["one"], files=[("data", "run.csv")])
    >>> s.anchor, '<a href="run.csv">data</a>' in r.render()
    ('first', True)
    """

    def __init__(
        self, title: str, *, subtitle: str = "", footer: str = "", embed_png: bool = False
    ) -> None:
        self.title = str(title)
        self.embed_png = bool(embed_png)
        self.subtitle = str(subtitle)
        self.footer = str(footer)
        self._sections: list[ReportSection] = []
        self._anchors: set[str] = set()

    @property
    def sections(self) -> tuple[ReportSection, ...]:
        """The sections so far, in order."""
        return tuple(self._sections)

    def add_section(
        self,
        title: str,
        paragraphs: Iterable[str] = (),
        figures: Iterable[ReportFigure] = (),
        tables: Iterable[ReportTable] = (),
        *,
        files: Iterable[tuple[str, str]] = (),
        anchor: str | None = None,
        plots: Iterable[InteractiveFigure] = (),
        animations: Iterable[AnimationBlock] = (),
    ) -> ReportSection:
        """Append a section: paragraphs, tables, animations, plots, figures, file links.

        Parameters
        ----------
        title : str
        paragraphs : iterable of str
            Plain text (escaped), one ``<p>`` each.
        figures : iterable of ReportFigure
        tables : iterable of ReportTable
        files : iterable of (label, relative path)
            Links to data files next to the report.
        anchor : str, optional
            The section's id; default derived from the title (unique).
        plots : iterable of InteractiveFigure
            Interactive versions of the figures (plotly), drawn before the PNGs.
        animations : iterable of AnimationBlock
            Canvas animations of the robot driving its path.

        Returns
        -------
        ReportSection
        """
        slug = _slug(anchor or title, self._anchors)
        files = tuple((str(a), _relative(str(b))) for a, b in files)
        section = ReportSection(
            title=str(title),
            anchor=slug,
            paragraphs=tuple(str(p) for p in paragraphs),
            figures=tuple(figures),
            tables=tuple(tables),
            files=files,
            plots=tuple(plots),
            animations=tuple(animations),
        )
        self._sections.append(section)
        return section

    @property
    def interactive(self) -> bool:
        """Whether the page draws its plotly figures: it has some, and plotly is installed."""
        return any(s.plots for s in self._sections) and plotly_source() is not None

    def render(self) -> str:
        """The whole page, as one self-contained HTML document."""
        has_plots = any(s.plots for s in self._sections)
        has_animations = any(s.animations for s in self._sections)
        interactive = self.interactive
        head = (
            '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{_esc(self.title)}</title>\n<style>{static_text('report.css')}</style>\n"
            "</head>\n<body>\n<main>\n"
        )
        parts = [head, f"<h1>{_esc(self.title)}</h1>"]
        if self.subtitle:
            parts.append(f'<p class="subtitle">{_esc(self.subtitle)}</p>')
        if has_plots and not interactive:
            parts.append(
                '<p class="notice" id="static-notice">Static report: the Python package '
                "plotly is not installed (pip install mecanum[report]), so the figures are "
                "PNG images, without zoom or values on hover."
                + (" The animations work without it." if has_animations else "")
                + "</p>"
            )
        if self._sections:
            parts.append("<nav><ol>")
            parts += [
                f'<li><a href="#{_esc(s.anchor)}">{_esc(s.title)}</a></li>' for s in self._sections
            ]
            parts.append("</ol></nav>")
        parts += [
            s.render(interactive=interactive, embed_png=self.embed_png) for s in self._sections
        ]
        if self.footer:
            parts.append(f"<footer>{_esc(self.footer)}</footer>")
        parts.append("</main>")
        if interactive:
            parts.append(f'<script>window.mecanumPlotlyGzip = "{plotly_gzip_base64()}";</script>')
            parts.append(inline_script(static_text("report.js")))
        if has_animations:
            parts.append(inline_script(static_text("animation.js")))
        parts.append("</body>\n</html>\n")
        return "\n".join(parts)

    def write(self, path: str | os.PathLike) -> Path:
        """Render and write the page atomically (the complete file or no change)."""
        p = Path(path)
        atomic_write_text(p, self.render())
        return p
