"""One run of a sweep, and one chunk of runs: the analysis of each run and its objectives.

:func:`run_chunk` — a pure function of the spec and the chunk number, the only function
any backend executes — evaluates one chunk, so the same chunk gives bit-identical numbers
wherever it runs. A run that fails (an invalid robot drawn at random, a singular layout,
a diverging simulation) is recorded in its row — NaN objectives and the error message —
and the sweep goes on.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Sequence

import numpy as np

from mecanum.errors import MecanumError
from mecanum.geometry import RobotSpec
from mecanum.studies.sweep.objectives import objective_value
from mecanum.studies.sweep.parameters import apply_parameters
from mecanum.studies.sweep.results import ChunkResult
from mecanum.studies.sweep.runs import chunk_bounds, run_rows
from mecanum.studies.sweep.spec import ScenarioSpec, SweepSpec

__all__ = ["evaluate_run", "run_chunk"]


@functools.lru_cache(maxsize=32)
def _trajectory(x: str, y: str, psi: str):
    from mecanum.trajectory import ExpressionTrajectory

    return ExpressionTrajectory.from_strings(x, y, psi, names=("x", "y", "psi"))


@functools.lru_cache(maxsize=32)
def _functions(texts: tuple[str, ...], what: str):
    from mecanum.expressions import parse_expression

    return tuple(
        parse_expression(text, name=f"{what}[{i}]") for i, text in enumerate(texts, start=1)
    )


def _analyse(robot: RobotSpec, s: ScenarioSpec):
    """The result object of the scenario's analysis for ``robot``."""
    from mecanum.simulate import output_times

    if s.analysis == "allocate":
        from mecanum.allocation import allocate

        t = output_times(s.t_start, s.t_end, s.dt)
        return allocate(robot, _trajectory(s.x, s.y, s.psi), t, objective=s.objective)
    if s.analysis == "inverse":
        from mecanum.simulate import inverse_trajectory

        return inverse_trajectory(robot, _trajectory(s.x, s.y, s.psi), t_start=s.t_start,
                                  t_end=s.t_end, dt=s.dt, rtol=s.rtol)  # fmt: skip
    from mecanum.simulate import simulate_dynamics

    drive = "torques" if s.torques is not None else "voltages"
    funcs = _functions(s.torques if s.torques is not None else s.voltages, drive)
    return simulate_dynamics(
        robot, **{drive: funcs}, t_start=s.t_start, t_end=s.t_end, dt=s.dt,
        initial_pose=s.initial_pose, initial_velocity_world=s.initial_velocity_world,
        rtol=s.rtol,
    )  # fmt: skip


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
            result = _analyse(robot, scenario)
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
