"""The fields several jobs share: the robot, the output time grid, the integrator.

Each is a frozen keyword-only dataclass a job inherits from, with the checks of its own
fields (:meth:`Timed.grid_problems`, :meth:`Integrated.integration_problems`); and the
result every simulated run's job returns (:func:`run_result`, :func:`final_pose`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mecanum.jobs._inputs import MIN_RTOL, finite, too_many_rows
from mecanum.jobs.base import Job, JobResult, Problem
from mecanum.jobs.summary import fmt

if TYPE_CHECKING:
    from mecanum.geometry import RobotSpec

__all__ = ["SECONDS", "Integrated", "RobotJob", "Timed", "final_pose", "run_result"]


@dataclass(frozen=True, kw_only=True)
class RobotJob(Job):
    """A job on one robot.

    Parameters
    ----------
    robot : RobotSpec or None
        The robot, loaded (:func:`mecanum.io.robot_file.load_robot`). None when it could
        not be (the front end says why): :meth:`problems` then reports what does not
        depend on it, and that it is missing.
    robot_source : str, default ""
        Where it came from (a preset name or a file), for messages and the sidecar's
        ``robot_source``.
    """

    robot: RobotSpec | None
    robot_source: str = ""

    def robot_problems(self) -> list[Problem]:
        """That there is no robot, if there is none."""
        if self.robot is None:
            return [Problem.about("{robot}: no robot (it could not be loaded)")]
        return []

    def start_sidecar(self, robot=None) -> dict[str, Any]:
        """The sidecar entries every run records first: command, robot source and robot."""
        from mecanum.io.results import robot_to_dict

        return {
            "subcommand": self.command,
            "robot_source": self.robot_source,
            "robot": robot_to_dict(self.robot if robot is None else robot),
        }


#: The metadata of a field in seconds.
SECONDS = {"unit": "s"}


@dataclass(frozen=True, kw_only=True)
class Timed(Job):
    """A job on the output grid t_start, t_start + dt, ..., t_end.

    Parameters
    ----------
    t_end : float
        End time [s], > t_start.
    dt : float
        Output sampling interval [s], > 0: rows at t_start, t_start + dt, ..., t_end.
    t_start : float, default 0
        Start time [s].
    """

    t_end: float = field(metadata=SECONDS)
    dt: float = field(metadata=SECONDS)
    t_start: float = field(default=0.0, metadata=SECONDS)

    def grid_ok(self) -> bool:
        """Whether the grid itself is valid (the integrator's checks compare with dt)."""
        return not self.grid_problems()

    def grid_problems(self) -> list[Problem]:
        """The problems of t_start, t_end and dt."""
        from mecanum.simulate import MAX_OUTPUT_ROWS

        found = []
        t_start, t_end, dt = self.t_start, self.t_end, self.dt
        if finite(dt) and not dt > 0:
            found.append(Problem.about("{dt} must be > 0 s, got {dt!v}", self))
        if finite(t_start, t_end) and not t_end > t_start:
            found.append(
                Problem.about(
                    "{t_end} ({t_end!v} s) must be greater than {t_start} ({t_start!v} s)", self
                )
            )
        if found or not finite(t_start, t_end, dt):
            return found
        ratio = (t_end - t_start) / dt
        if too_many_rows(ratio):
            from mecanum.jobs.output import nice_dt

            found.append(
                Problem.about(
                    f"{{t_end}}, {{t_start}}, {{dt}}: (t_end - t_start)/dt = {ratio:.4g} would "
                    f"give more than {MAX_OUTPUT_ROWS:,} rows; choose a larger {{dt}} (at "
                    f"least {nice_dt(t_end - t_start, MAX_OUTPUT_ROWS):g} s)"
                )
            )
        return found


@dataclass(frozen=True, kw_only=True)
class Integrated(Timed):
    """A job integrated in time: the grid and the integrator's options.

    Parameters
    ----------
    method : {"adaptive", "rk4"}, default "adaptive"
        adaptive: DOP853 to ``rtol``; rk4: the thesis' fixed-step Runge–Kutta, needs ``step``.
    step : float, optional
        The RK4 integration step [s], 0 < step <= dt; rk4 only.
    rtol : float, optional
        Relative tolerance of the adaptive method, in [100 ε, 1); default
        :data:`mecanum.simulate.DEFAULT_RTOL` (1e-12). Adaptive only.
    """

    method: str = "adaptive"
    step: float | None = field(default=None, metadata=SECONDS)
    rtol: float | None = None

    def solver_options(self) -> dict[str, Any]:
        """The integrator keywords of the library's simulate functions."""
        from mecanum.simulate import DEFAULT_RTOL

        if self.method == "rk4":
            return {"method": "rk4", "step": self.step}
        return {"method": self.method, "rtol": DEFAULT_RTOL if self.rtol is None else self.rtol}

    def solver_problems(self, grid_ok: bool) -> list[Problem]:
        """The problems of method, step and rtol (``grid_ok``: dt may be compared with)."""
        from mecanum.simulate._integrate import MAX_RK4_STEPS

        found = []
        step, rtol, dt = self.step, self.rtol, self.dt
        if self.method not in ("adaptive", "rk4"):
            found.append(
                Problem.about("{method} must be 'adaptive' or 'rk4', got {method!v}", self)
            )
        elif self.method == "rk4":
            if step is None:
                found.append(
                    Problem.about(
                        "{method} rk4 needs {step} S, the fixed integration step [s], 0 < S <= {dt}"
                    )
                )
            elif finite(step):
                if not step > 0:
                    found.append(Problem.about("{step} must be > 0 s, got {step!v}", self))
                elif grid_ok and step > dt:
                    found.append(
                        Problem.about("{step} ({step!v} s) must be <= {dt} ({dt!v} s)", self)
                    )
            if rtol is not None:
                found.append(
                    Problem.about("{rtol} applies to {method} adaptive only; rk4 takes {step}")
                )
            span = self.t_end - self.t_start if finite(self.t_end, self.t_start) else math.nan
            if finite(step) and step > 0 and math.isfinite(span) and span > 0:
                if span / step > MAX_RK4_STEPS:
                    found.append(
                        Problem.about(
                            f"{{step}} {{step!v}}: (t_end - t_start)/step = {span / step:.4g} "
                            f"would take more than {MAX_RK4_STEPS:,} RK4 steps; choose a "
                            "larger {step}",
                            self,
                        )
                    )
        else:
            if step is not None:
                found.append(
                    Problem.about(
                        "{step} applies to {method} rk4 only; the adaptive method chooses its "
                        "own steps (use {rtol})"
                    )
                )
            if finite(rtol) and not MIN_RTOL <= rtol < 1:
                found.append(
                    Problem.about(f"{{rtol}} must be in [{MIN_RTOL:.3g}, 1), got {{rtol!v}}", self)
                )
        return found

    def integration_problems(self) -> list[Problem]:
        """The grid's problems, then the integrator's."""
        grid = self.grid_problems()
        ok = not grid and finite(self.t_start, self.t_end, self.dt)
        return grid + self.solver_problems(ok)


def final_pose(run) -> str:
    """``final pose x=... m, y=... m, psi=... rad`` of a run's last row."""
    x, y, psi = run.pose[-1]
    return f"final pose x={fmt(x)} m, y={fmt(y)} m, psi={fmt(psi)} rad"


def run_result(
    job,
    run,
    inputs: dict[str, Any],
    *,
    summary: tuple[str, ...],
    columns: dict | None = None,
    extra: dict[str, Any] | None = None,
    warnings: tuple[str, ...] = (),
) -> JobResult:
    """The result of a simulated run: its columns and its sidecar, in the contract's order.

    The sidecar is the robot entries, ``inputs``, the grid, the solver, then ``extra``.
    The solver record leaves out ``engine`` (plain floats or the compiled kernel, which give
    the same numbers bit for bit): which one ran depends on what the process loaded before,
    and the sidecar records what was computed, so that the same command writes the same
    bytes in any process (``DynamicRun.solver["engine"]`` still says it).
    """
    sidecar = {
        **job.start_sidecar(run.robot),
        **inputs,
        "t_start_s": job.t_start,
        "t_end_s": job.t_end,
        "dt_s": job.dt,
        "solver": {k: v for k, v in run.solver.items() if k != "engine"},
        **(extra or {}),
    }
    return JobResult(
        job=job,
        value=run,
        columns=run.columns() if columns is None else columns,
        sidecar=sidecar,
        summary=summary,
        warnings=warnings,
    )
