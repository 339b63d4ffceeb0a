"""Writing a job's result: the CSV and its JSON sidecar, in one place for every front end."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from mecanum.jobs.base import JobResult

__all__ = ["WARN_CSV_BYTES", "csv_size_warning", "nice_dt", "write_result"]

#: A CSV larger than this [bytes] is announced, with the output interval that keeps it
#: smaller: 100 MB is ~10 s to write and more than a spreadsheet or a plot wants.
WARN_CSV_BYTES = 100_000_000
#: Rows formatted to measure the bytes per row of a result's CSV.
_SAMPLE_ROWS = 200


def nice_dt(span: float, rows: int) -> float:
    """The smallest of 1, 2, 5 × 10^k [s] that gives at most ``rows`` rows over ``span``.

    Examples
    --------
    >>> nice_dt(3600.0, 1_000_000), nice_dt(10.0, 101)
    (0.005, 0.1)
    """
    import math

    need = span / max(rows - 2, 1)  # k + 1 grid rows, and t_end when off the grid
    exponent = math.floor(math.log10(need))
    for mantissa in (1, 2, 5, 10):
        dt = float(f"{mantissa}e{exponent}")
        if dt >= need * (1 - 1e-12):
            return dt
    return float(f"1e{exponent + 1}")  # pragma: no cover - 10 × 10^k always suffices


def csv_size_warning(result: JobResult, dt_name: str = "--dt") -> str | None:
    """A line announcing a CSV above :data:`WARN_CSV_BYTES`, with the ``dt`` that keeps it
    below; None for a smaller one (or a result without a time grid).

    The size is measured: the first rows are formatted as the CSV writes them.
    """
    rows = result.rows
    if not rows or not result.columns:
        return None
    import numpy as np

    from mecanum.io.results import format_float_rows

    sample = min(rows, _SAMPLE_ROWS)
    block = np.column_stack([np.asarray(c, dtype=float)[:sample] for c in result.columns.values()])
    per_row = len(format_float_rows(block)) / sample
    size = per_row * rows
    if size <= WARN_CSV_BYTES:
        return None
    job = result.job
    span = getattr(job, "t_end", None), getattr(job, "t_start", None), getattr(job, "dt", None)
    advice = ""
    if all(isinstance(v, float | int) for v in span):
        dt = nice_dt(float(span[0] - span[1]), int(WARN_CSV_BYTES / per_row))
        advice = f"; {dt_name} {dt:g} keeps it under {_size(WARN_CSV_BYTES)}"
    return f"the CSV is {_size(size)} ({rows:,} rows × {len(result.columns)} columns){advice}"


def _size(n: float) -> str:
    """``2.2 GB``, ``274 MB``: a size in three digits."""
    return f"{n / 1e9:.3g} GB" if n >= 1e9 else f"{n / 1e6:.3g} MB"


def write_result(
    result: JobResult, path: str | os.PathLike, *, command: Sequence[str] | None = None
) -> Path:
    """Write ``result``'s columns to ``path`` and its sidecar to ``path + ".json"``, atomically.

    Parameters
    ----------
    result : JobResult
        A result with columns (:attr:`JobResult.columns`).
    path : path
        The CSV file; its directory must exist.
    command : sequence of str, optional
        The command line that made it (``["mecanum", "forward", ...]``), the sidecar's
        ``command``; None when it was not a command line.

    Returns
    -------
    Path
        The sidecar's path.

    Raises
    ------
    OSError
        If the files cannot be written; nothing is left behind
        (:func:`mecanum.io.results.write_timeseries_csv`).
    """
    from mecanum.io.results import write_timeseries_csv

    sidecar = {"command": None if command is None else list(command), **result.sidecar}
    return write_timeseries_csv(path, result.columns, sidecar)
