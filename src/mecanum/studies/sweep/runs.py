"""The runs of a sweep: every run's parameter values, and the chunks the runs are cut into.

The run list is a pure function of the spec: a grid is the Cartesian product of the
parameters' values, the last parameter varying fastest; a random sample draws ``samples``
values per parameter from ``numpy.random.default_rng(seed)``, parameter after parameter in
the order given. Chunk ``k`` holds runs ``k·chunk_size`` to ``(k + 1)·chunk_size``.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

from mecanum.errors import ConfigError, InputError
from mecanum.studies.sweep.spec import SweepSpec
from mecanum.studies.sweep.vocabulary import DISTRIBUTIONS

__all__ = ["chunk_bounds", "run_list", "run_rows"]


def run_list(spec: SweepSpec) -> list[tuple[float | str, ...]]:
    """The parameter values of every run, in run order (one tuple per run).

    A grid: ``itertools.product`` of the parameters' values (the last varies fastest).
    A random sample: for each parameter in order, ``samples`` draws from
    ``numpy.random.default_rng(seed)`` — ``uniform(low, high)``, ``normal(mean, std)``,
    or ``values[integers(len(values))]`` for ``choice``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.studies.sweep import ParameterSpec, ScenarioSpec
    >>> grid = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="l_m", values=(0.1, 0.2)),
    ...                 ParameterSpec(name="d_m", values=(0.05, 0.06))),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> run_list(grid)
    [(0.1, 0.05), (0.1, 0.06), (0.2, 0.05), (0.2, 0.06)]
    """
    if spec.sampling == "grid":
        return list(itertools.product(*(p.values for p in spec.parameters)))
    return run_rows(spec, 0, spec.n_runs)


def run_rows(spec: SweepSpec, start: int, stop: int) -> list[tuple[float | str, ...]]:
    """Runs ``start`` to ``stop`` (exclusive) of :func:`run_list`, without building the rest.

    A grid row is found from its run number by mixed-radix digits (the last parameter is
    the fastest digit); a random sample is drawn once per process and kept.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.studies.sweep import ParameterSpec, ScenarioSpec
    >>> grid = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="l_m", values=(0.1, 0.2)),
    ...                 ParameterSpec(name="d_m", values=(0.05, 0.06, 0.07))),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> run_rows(grid, 2, 4)
    [(0.1, 0.07), (0.2, 0.05)]
    """
    if spec.sampling == "random":
        return list(zip(*(c[start:stop] for c in _random_columns(spec)), strict=True))
    sizes = [len(p.values) for p in spec.parameters]
    rows = []
    for run in range(start, stop):
        digits = []
        for size in reversed(sizes):
            run, digit = divmod(run, size)
            digits.append(digit)
        rows.append(tuple(p.values[d] for p, d in zip(spec.parameters, reversed(digits),
                                                       strict=True)))  # fmt: skip
    return rows


@functools.lru_cache(maxsize=2)
def _random_columns(spec: SweepSpec) -> tuple[list[float | str], ...]:
    """Every parameter's ``samples`` draws, in the order of the spec (cached per process)."""
    n = spec.n_runs
    rng = np.random.default_rng(spec.seed)
    columns: list[list[float | str]] = []
    for p in spec.parameters:
        if p.distribution == "uniform":
            columns.append(rng.uniform(p.low, p.high, n).tolist())
        elif p.distribution == "normal":
            columns.append(rng.normal(p.mean, p.std, n).tolist())
        elif p.distribution == "choice":
            columns.append([p.values[k] for k in rng.integers(len(p.values), size=n).tolist()])
        else:
            raise ConfigError(
                f"parameter {p.name!r}: random sampling needs a distribution "
                f"({', '.join(DISTRIBUTIONS)}), got {p.distribution!r}"
            )
    return tuple(columns)


def chunk_bounds(spec: SweepSpec, index: int) -> tuple[int, int]:
    """The runs [start, stop) of chunk ``index`` (0-based)."""
    size = spec.effective_chunk_size
    if not 0 <= index < spec.n_chunks:
        raise InputError(f"chunk {index} does not exist: the sweep has {spec.n_chunks} chunks")
    return index * size, min(spec.n_runs, (index + 1) * size)
