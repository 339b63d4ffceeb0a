"""One point of a sweep as a job, one run, and one chunk of runs with their objectives.

Each run applies its parameter values to the base robot
(:func:`~mecanum.studies.sweep.apply_parameters`), builds the job of its scenario's
analysis (:func:`point_job`: an :class:`~mecanum.jobs.AllocateJob`,
:class:`~mecanum.jobs.SimulateJob` or :class:`~mecanum.jobs.InverseJob`, the same job the
command of that name builds), runs it, and reads the objectives from the library's result
(:func:`~mecanum.studies.sweep.objectives.objective_value`).

:func:`run_chunk` — a pure function of the spec and the chunk number, the only function
any backend executes — evaluates one chunk, so the same chunk gives bit-identical numbers
wherever it runs. A run that fails (an invalid robot drawn at random, a singular layout,
a diverging simulation) is recorded in its row — NaN objectives and the error message —
and the sweep goes on.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np

from mecanum.errors import MecanumError
from mecanum.geometry import RobotSpec
from mecanum.jobs import Job, job_for
from mecanum.studies.sweep.objectives import objective_value
from mecanum.studies.sweep.parameters import apply_parameters
from mecanum.studies.sweep.results import ChunkResult
from mecanum.studies.sweep.runs import chunk_bounds, run_rows
from mecanum.studies.sweep.spec import ScenarioSpec, SweepSpec

__all__ = ["evaluate_run", "point_job", "run_chunk"]


def point_job(robot: RobotSpec, scenario: ScenarioSpec) -> Job:
    """The job of one sweep point: ``scenario``'s analysis of ``robot``.

    Parameters
    ----------
    robot : RobotSpec
        The run's robot (the base robot with the run's parameters applied).
    scenario : ScenarioSpec
        The run's scenario: ``allocate`` (the allocation without limits, as the thesis'),
        ``inverse`` or ``simulate``, on the grid t_start, t_start + dt, …, t_end [s].

    Returns
    -------
    mecanum.jobs.Job
        The job of kind ``scenario.analysis``, its fields the scenario's.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> s = ScenarioSpec(name="s", analysis="inverse", x="0.1*t", y="0", t_end=1.0, dt=0.5)
    >>> job = point_job(preset("thesis"), s)
    >>> job.kind, job.x, job.problems()
    ('inverse', '0.1*t', [])
    >>> job.run().value.wheel_rates[-1].round(9).tolist()  # φ̇ = v/R
    [10.0, 10.0, 10.0, 10.0]
    """
    s = scenario
    fields = {"robot": robot, "t_start": s.t_start, "t_end": s.t_end, "dt": s.dt}
    if s.analysis == "allocate":
        fields.update(x=s.x, y=s.y, psi=s.psi, objective=s.objective, limits=False, compare=False)
    elif s.analysis == "inverse":
        fields.update(x=s.x, y=s.y, psi=s.psi, rtol=s.rtol)
    else:
        (x0, y0, psi0), (xdot0, ydot0, psidot0) = s.initial_pose, s.initial_velocity_world
        fields.update(torques=s.torques, voltages=s.voltages, rtol=s.rtol)
        fields.update(x0=x0, y0=y0, psi0=psi0, xdot0=xdot0, ydot0=ydot0, psidot0=psidot0)
    return job_for(s.analysis, **fields)


#: What a failed run may raise and still be recorded in its row: mecanum's own errors and
#: the numerical failures numpy and the warnings filter raise.
_RUN_FAILURES = (MecanumError, ArithmeticError, np.linalg.LinAlgError, Warning)


def evaluate_run(spec: SweepSpec, values: Sequence[float | str]) -> tuple[tuple[float, ...], str]:
    """The objectives of one run, and "" — or NaN everywhere and the error message.

    Warnings are errors inside a run (a run that overflows fails, in every process
    alike, whatever the caller's warning filters).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.studies.sweep import ParameterSpec
    >>> spec = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="radius_m", values=(-1.0,)),),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="t", y="0",
    ...                             t_end=1.0, dt=1.0),))
    >>> evaluate_run(spec, (-1.0,))
    ((nan,), 'ConfigError: radius_m = -1.0: front_left: radius_m must be > 0, got -1.0')
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            robot, scenario = apply_parameters(spec, values)
            result = point_job(robot, scenario).run().value
            out = tuple(objective_value(name, result, scenario) for name in spec.objectives)
        return out, ""
    except _RUN_FAILURES as exc:
        message = "; ".join(str(exc).splitlines()) or type(exc).__name__
        return (math.nan,) * len(spec.objectives), f"{type(exc).__name__}: {message}"


def run_chunk(spec: SweepSpec, index: int) -> ChunkResult:
    """Evaluate chunk ``index`` of the sweep: a pure function of the spec and the index.

    Every backend runs exactly this function, so a chunk's numbers do not depend on
    where it ran.
    """
    start, stop = chunk_bounds(spec, index)
    rows = run_rows(spec, start, stop)
    evaluated = [evaluate_run(spec, values) for values in rows]
    return ChunkResult(
        index=index,
        runs=tuple(range(start, stop)),
        values=tuple(tuple(r) for r in rows),
        objectives=tuple(e[0] for e in evaluated),
        errors=tuple(e[1] for e in evaluated),
    )
