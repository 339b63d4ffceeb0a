"""Parameter sweeps: one analysis per point of a grid or of a seeded random sample.

A sweep (:class:`SweepSpec`) takes a base robot, a list of parameters in the robot
file's vocabulary (``roller_angle_deg``, ``l1_m``, ``body.mass_kg``, ``motor``, …,
:data:`PARAMETER_HELP`), one or more scenarios (an analysis per run: ``allocate``,
``simulate`` or ``inverse``, :class:`ScenarioSpec`) and the objectives to record per
run (:data:`OBJECTIVES`). The run list is a pure function of the spec
(:func:`run_list`): a grid is the Cartesian product of the parameters' values, the
last parameter varying fastest; a random sample draws ``samples`` values per parameter
from ``numpy.random.default_rng(seed)``, parameter after parameter in the order given.

Runs are cut into chunks of ``chunk_size`` consecutive runs; :func:`run_chunk` — a pure
function of the spec and the chunk number, the only function any backend executes —
evaluates one chunk. The same chunk therefore gives bit-identical numbers in this
process (:class:`InlineBackend`), in local worker processes (:class:`ProcessBackend`)
and on a Dask cluster (:class:`DaskBackend`). A run that fails (an invalid robot drawn
at random, a singular layout, a diverging simulation) is recorded in its row — NaN
objectives and the error message — and the sweep goes on.

:func:`run_sweep` drives a backend over the chunks not finished yet and hands each
finished chunk to a callback as it arrives, so that the caller can store it (the
command line writes it atomically to ``OUT_DIR/chunks/``: an interrupted sweep resumes
where it stopped). This package computes only: it reads and writes no file.

Modules: :mod:`~mecanum.studies.sweep.vocabulary` (analyses, objectives, parameter
names), :mod:`~mecanum.studies.sweep.spec` (the specs), :mod:`~mecanum.studies.sweep.runs`
(the run list and the chunks), :mod:`~mecanum.studies.sweep.parameters` (one run's robot),
:mod:`~mecanum.studies.sweep.objectives` (an objective's value),
:mod:`~mecanum.studies.sweep.evaluate` (one run, one chunk),
:mod:`~mecanum.studies.sweep.results` (the chunk and sweep results),
:mod:`~mecanum.studies.sweep.backends` (where chunks run, and :func:`run_sweep`).

Examples
--------
>>> from mecanum.geometry import preset
>>> spec = SweepSpec(
...     robot=preset("thesis"),
...     parameters=(ParameterSpec(name="roller_angle_deg", values=(30.0, 45.0)),),
...     scenarios=(ScenarioSpec(name="line", analysis="inverse", x="0.1*t", y="0",
...                             t_end=1.0, dt=0.5),),
...     objectives=("peak_wheel_rate_rad_s",),
... )
>>> run_sweep(spec).objectives[:, 0].round(9).tolist()  # forward at v: φ̇ = v/R, any δ
[10.0, 10.0]
"""

from __future__ import annotations

from mecanum.studies.sweep.backends import DaskBackend, InlineBackend, ProcessBackend, run_sweep
from mecanum.studies.sweep.evaluate import evaluate_run, run_chunk
from mecanum.studies.sweep.parameters import apply_parameter, apply_parameters
from mecanum.studies.sweep.results import ChunkResult, SweepResult, assemble
from mecanum.studies.sweep.runs import chunk_bounds, run_list, run_rows
from mecanum.studies.sweep.spec import ParameterSpec, ScenarioSpec, SweepSpec, default_chunk_size
from mecanum.studies.sweep.vocabulary import (
    ANALYSES,
    DISTRIBUTIONS,
    OBJECTIVES,
    PARAMETER_HELP,
    canonical_name,
    check_objective,
    check_parameter_name,
)

__all__ = [
    "ANALYSES",
    "DISTRIBUTIONS",
    "OBJECTIVES",
    "PARAMETER_HELP",
    "ChunkResult",
    "DaskBackend",
    "InlineBackend",
    "ParameterSpec",
    "ProcessBackend",
    "ScenarioSpec",
    "SweepResult",
    "SweepSpec",
    "apply_parameter",
    "apply_parameters",
    "assemble",
    "canonical_name",
    "check_objective",
    "check_parameter_name",
    "chunk_bounds",
    "default_chunk_size",
    "evaluate_run",
    "run_chunk",
    "run_list",
    "run_rows",
    "run_sweep",
]
