"""Running parameter sweeps: each point a job, chunks of points on a backend.

A sweep is specified by :class:`mecanum.studies.sweep.SweepSpec` (the base robot, the
parameters, the scenarios, the objectives; the run list and the chunks are pure functions
of it, :mod:`mecanum.studies.sweep`). This package runs it: each run builds the job of its
scenario's analysis (:func:`point_job`, :mod:`mecanum.jobs`) and reads its objectives from
the result; :func:`run_chunk` — a pure function of the spec and the chunk number, the only
function any backend executes — evaluates one chunk, so a chunk gives bit-identical numbers
in this process (:class:`InlineBackend`), in local worker processes
(:class:`ProcessBackend`) and on a Dask cluster (:class:`DaskBackend`). :func:`run_sweep`
drives a backend over the chunks not finished yet, handing each to a callback as it
arrives (the command line stores it: an interrupted sweep resumes).

Layers: above the job layer (``mecanum.jobs``), below the front ends (the command line's
``mecanum sweep``, the benchmarks); :mod:`mecanum.studies.sweep` below both.

Examples
--------
>>> from mecanum.geometry import preset
>>> from mecanum.studies.sweep import ParameterSpec, ScenarioSpec, SweepSpec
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

from mecanum.sweeps.backends import DaskBackend, InlineBackend, ProcessBackend, run_sweep
from mecanum.sweeps.points import evaluate_run, point_job, run_chunk

__all__ = [
    "DaskBackend",
    "InlineBackend",
    "ProcessBackend",
    "evaluate_run",
    "point_job",
    "run_chunk",
    "run_sweep",
]
