"""Writing a job's result: the CSV and its JSON sidecar, in one place for every front end."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from mecanum.jobs.base import JobResult

__all__ = ["write_result"]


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
