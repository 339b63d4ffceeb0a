"""A sweep's results table in ``mecanum report``: its figures and its table, not a time series.

``mecanum sweep SPEC --out DIR`` writes ``DIR/results.csv`` (one row per run: ``run``, the
swept parameters, the objectives, ``error``), its sidecar (``subcommand = "sweep"``) and
one figure per objective, ``DIR/<objective>.png``. Given to ``mecanum report``, such a file
becomes a sweep section: what was swept, the sweep's own figures (and, for numeric
parameters, each objective against each parameter, interactive), and the table.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from mecanum.errors import DataFormatError
from mecanum.report.html import Report, ReportFigure, ReportTable
from mecanum.report.interactive import InteractiveFigure, PlotSpec

__all__ = ["MAX_TABLE_ROWS", "add_sweep_section", "is_sweep_table"]

#: Rows of the table shown in the page; the CSV beside it has them all.
MAX_TABLE_ROWS = 200


def _header(path: Path) -> list[str]:
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            return next(csv.reader(fh), [])
    except (OSError, UnicodeDecodeError):
        return []


def _sidecar(path: Path) -> dict[str, Any] | None:
    side = path.with_name(path.name + ".json")
    try:
        data = json.loads(side.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def is_sweep_table(path: str | Path) -> bool:
    """Whether ``path`` is a sweep's results table (its sidecar says so, or its columns).

    A sweep's table starts with ``run`` and ends with ``error``; its sidecar, when present,
    has ``subcommand = "sweep"``.
    """
    p = Path(path)
    side = _sidecar(p)
    if side is not None and side.get("subcommand") == "sweep":
        return True
    header = _header(p)
    return len(header) >= 3 and header[0] == "run" and header[-1] == "error"


def _read(path: Path) -> tuple[list[str], list[list[str]]]:
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise DataFormatError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(rows) < 2:
        raise DataFormatError(f"{path}: a sweep's results table without runs")
    header, body = rows[0], [r for r in rows[1:] if r]
    bad = [i + 2 for i, r in enumerate(body) if len(r) != len(header)]
    if bad:
        raise DataFormatError(
            f"{path}: line {bad[0]}: {len(body[bad[0] - 2])} cells, but the header has "
            f"{len(header)} columns"
        )
    return header, body


def _number(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        return math.nan


def add_sweep_section(report: Report, path: Path, files: list[tuple[str, str]]) -> None:
    """Add the section of a sweep's ``results.csv`` to ``report``.

    Parameters
    ----------
    report : Report
    path : Path
        The results table (:func:`is_sweep_table`).
    files : list of (label, relative path)
        Links to data files next to the report (the CSV itself).

    Raises
    ------
    DataFormatError
        If the table cannot be read or its rows do not match its header.
    """
    from mecanum.studies.sweep import OBJECTIVES

    header, body = _read(path)
    side = _sidecar(path) or {}
    objectives = [c for c in header if c in OBJECTIVES]
    parameters = [c for c in header[1:-1] if c not in OBJECTIVES]
    failed = [r for r in body if r[-1].strip()]
    paragraphs = [
        f"{path.name}: a parameter sweep of {len(body)} runs over "
        f"{', '.join(parameters) or 'no parameters'}, objectives "
        f"{', '.join(objectives) or 'none'}"
        + (f"; {len(failed)} run(s) failed (their error is in the table)." if failed else ".")
    ]
    command = side.get("command")
    if isinstance(command, list):
        paragraphs.append(
            f"Made by: {' '.join(map(str, command))} (mecanum "
            f"{side.get('mecanum_version', '?')}, {side.get('created_utc', 'time not recorded')})."
        )
    figures = []
    for name in objectives:  # the sweep's own figures, when they lie beside the table
        png = path.with_name(f"{name}.png")
        if png.is_file():
            data = png.read_bytes()
            if data.startswith(b"\x89PNG\r\n\x1a\n"):
                link = next((rel for _, rel in files), None)
                rel = None if link is None else str(Path(link).with_name(png.name))
                figures.append(ReportFigure(data, f"{name} against the swept parameters", file=rel))
    columns = {c: np.array([_number(r[k]) for r in body]) for k, c in enumerate(header)}
    numeric = [p for p in parameters if np.all(np.isfinite(columns[p]))]
    plots = []
    for p in numeric:
        order = np.argsort(columns[p], kind="stable")
        table = {c: columns[c][order] for c in (p, *objectives)}
        panels = tuple(PlotSpec(f"{o} against {p}", p, (o,)) for o in objectives)
        if panels:
            title = f"{path.name}: the objectives against {p}"
            plots.append(InteractiveFigure(title, panels, table))
    shown = body[:MAX_TABLE_ROWS]
    caption = f"The runs of {path.name}" + (
        f" (the first {MAX_TABLE_ROWS} of {len(body)}; all of them in the CSV)"
        if len(body) > MAX_TABLE_ROWS
        else ""
    )
    report.add_section(
        path.name,
        paragraphs,
        figures=figures,
        tables=[ReportTable(header, [list(r) for r in shown], caption=caption)],
        plots=plots,
        files=files,
    )
