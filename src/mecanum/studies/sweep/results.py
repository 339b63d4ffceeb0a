"""What a sweep computed: the runs of one chunk, and the results table of the whole sweep."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from mecanum.errors import InputError
from mecanum.studies.sweep.spec import ParameterSpec, SweepSpec
from mecanum.studies.sweep.vocabulary import canonical_name

__all__ = ["ChunkResult", "SweepResult", "assemble"]


@dataclass(frozen=True, slots=True)
class ChunkResult:
    """The runs of one chunk: run numbers, parameter values, objectives and errors.

    Attributes
    ----------
    index : int
        The chunk number, 0-based.
    runs : tuple of int
        The 0-based run numbers (consecutive).
    values : tuple of tuples
        Each run's parameter values, in the order of the spec's parameters.
    objectives : tuple of tuples of float
        Each run's objectives, in the order of the spec's objectives; NaN where it failed.
    errors : tuple of str
        Each run's error message, "" where it succeeded.
    """

    index: int
    runs: tuple[int, ...]
    values: tuple[tuple[float | str, ...], ...]
    objectives: tuple[tuple[float, ...], ...]
    errors: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class SweepResult:
    """The results table of a sweep: one row per run, in run order.

    Attributes
    ----------
    spec : SweepSpec
    values : tuple of tuples
        Each run's parameter values.
    objectives : ndarray, shape (n_runs, n_objectives)
        NaN where a run failed.
    errors : tuple of str
        "" where a run succeeded.
    computed_chunks, reused_chunks : int
        Chunks evaluated now, and chunks taken from an earlier, interrupted run.
    """

    spec: SweepSpec
    values: tuple[tuple[float | str, ...], ...]
    objectives: np.ndarray
    errors: tuple[str, ...]
    computed_chunks: int = 0
    reused_chunks: int = 0

    @property
    def n_failed(self) -> int:
        """How many runs failed."""
        return sum(1 for e in self.errors if e)

    def columns(self) -> dict[str, list | np.ndarray]:
        """The table's columns: ``run`` (0-based), the parameters, the objectives, ``error``.

        Parameter columns are float arrays, or lists of str for ``motor`` and ``scenario``.
        """
        cols: dict[str, list | np.ndarray] = {"run": np.arange(len(self.values))}
        for k, p in enumerate(self.spec.parameters):
            column = [row[k] for row in self.values]
            cols[p.name] = column if _is_text(p) else np.array(column, dtype=float)
        for k, name in enumerate(self.spec.objectives):
            cols[name] = self.objectives[:, k]
        cols["error"] = list(self.errors)
        return cols

    def best(self) -> dict[str, int | None]:
        """For each objective the run with the smallest value (first of equals), or None."""
        out: dict[str, int | None] = {}
        for k, name in enumerate(self.spec.objectives):
            column = self.objectives[:, k]
            ok = np.isfinite(column)
            out[name] = int(np.flatnonzero(ok)[np.argmin(column[ok])]) if ok.any() else None
        return out


def _is_text(p: ParameterSpec) -> bool:
    return canonical_name(p.name) in ("motor", "scenario")


def assemble(spec: SweepSpec, chunks: Mapping[int, ChunkResult], *, computed: int = 0,
             reused: int = 0) -> SweepResult:  # fmt: skip
    """The results table from every chunk of the sweep."""
    missing = [i for i in range(spec.n_chunks) if i not in chunks]
    if missing:
        raise InputError(f"chunks {missing[:5]} of the sweep are missing")
    ordered = [chunks[i] for i in range(spec.n_chunks)]
    values = tuple(v for c in ordered for v in c.values)
    objectives = np.array([o for c in ordered for o in c.objectives], dtype=float)
    objectives = objectives.reshape(spec.n_runs, len(spec.objectives))
    errors = tuple(e for c in ordered for e in c.errors)
    return SweepResult(spec, values, objectives, errors, computed, reused)
