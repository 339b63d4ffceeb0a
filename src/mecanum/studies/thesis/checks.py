"""Comparing a run with its closed form: relative differences and errors, the row at a time."""

from __future__ import annotations

import numpy as np

__all__ = ["relative_difference", "relative_error", "row_at"]


def relative_difference(a: float, b: float) -> float:
    """|a − b| / |b| of two numbers, or |a − b| where b = 0.

    Examples
    --------
    >>> relative_difference(1.5, 1.0), relative_difference(0.5, 0.0)
    (0.5, 0.5)
    """
    return abs(a - b) / abs(b) if b != 0 else abs(a - b)


def relative_error(x: np.ndarray, exact: np.ndarray) -> np.ndarray:
    """|x − exact| / |exact| where exact ≠ 0 (NaN elsewhere; exact zeros show as gaps).

    Examples
    --------
    >>> relative_error(np.array([1.0, 2.0, 0.0]), np.array([1.0, 1.0, 0.0])).tolist()
    [nan, 1.0, nan]
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        err = np.abs(x - exact) / np.abs(exact)
    return np.where((exact != 0) & (err > 0), err, np.nan)


def row_at(run, t: float) -> int:
    """The output row of ``run`` at time ``t`` [s] (exactly on the grid, else an error).

    Raises
    ------
    RuntimeError
        If no row of ``run.t`` lies within 1e-9 s of ``t``.
    """
    i = int(np.argmin(np.abs(run.t - t)))
    if abs(run.t[i] - t) > 1e-9:
        raise RuntimeError(f"no output row at t = {t} s")
    return i
