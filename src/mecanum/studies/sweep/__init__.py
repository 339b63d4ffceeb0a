"""Parameter sweeps specified: one analysis per point of a grid or of a seeded random sample.

A sweep (:class:`SweepSpec`) takes a base robot, a list of parameters in the robot
file's vocabulary (``roller_angle_deg``, ``l1_m``, ``body.mass_kg``, ``motor``, …,
:data:`PARAMETER_HELP`), one or more scenarios (an analysis per run: ``allocate``,
``simulate`` or ``inverse``, :class:`ScenarioSpec`) and the objectives to record per
run (:data:`OBJECTIVES`). The run list is a pure function of the spec
(:func:`run_list`): a grid is the Cartesian product of the parameters' values, the
last parameter varying fastest; a random sample draws ``samples`` values per parameter
from ``numpy.random.default_rng(seed)``, parameter after parameter in the order given.

Runs are cut into chunks of ``chunk_size`` consecutive runs (:func:`chunk_bounds`); a run
that fails is recorded in its row (NaN objectives and the error message) and the sweep goes
on. A chunk's results are a :class:`ChunkResult`, the sweep's table a :class:`SweepResult`
(:func:`assemble`). This package specifies and tabulates only: it runs nothing, reads and
writes no file. Running a sweep — each point a job of :mod:`mecanum.jobs`, the chunks on
a backend — is :mod:`mecanum.sweeps` (``run_sweep``, ``run_chunk``, ``evaluate_run``,
``InlineBackend``, ``ProcessBackend``, ``DaskBackend``), a layer above the jobs.

Modules: :mod:`~mecanum.studies.sweep.vocabulary` (analyses, objectives, parameter
names), :mod:`~mecanum.studies.sweep.spec` (the specs), :mod:`~mecanum.studies.sweep.runs`
(the run list and the chunks), :mod:`~mecanum.studies.sweep.parameters` (one run's robot),
:mod:`~mecanum.studies.sweep.objectives` (an objective's value),
:mod:`~mecanum.studies.sweep.results` (the chunk and sweep results).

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
>>> run_list(spec), spec.n_chunks
([(30.0,), (45.0,)], 2)
"""

from __future__ import annotations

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
    "ParameterSpec",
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
    "run_list",
    "run_rows",
]
