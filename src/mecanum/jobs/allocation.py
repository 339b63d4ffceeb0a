"""The allocation job: wheel torques and motor voltages for a trajectory, within limits.

The trajectory x(t), y(t), ψ(t) fixes the force and moment the wheels must supply; the
library (:mod:`mecanum.allocation`, ``docs/theory/allocation.md``) splits it among the
wheels at least cost, within the motors' limits where it can and least-violating where it
cannot. An infeasible trajectory is a result, not an error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mecanum.jobs._inputs import (
    expression_problems,
    friction_problems,
    mass_problems,
    missing_motors,
    motor_problem,
    nonfinite_problems,
)
from mecanum.jobs._sidecar_allocation import (
    closed_loop_entry,
    comparison_entry,
    energy_entry,
    feasibility_entry,
    limits_entry,
    peaks_entry,
    saving,
    summary_lines,
)
from mecanum.jobs.base import JobResult, Naming, Problem
from mecanum.jobs.bases import RobotJob, Timed
from mecanum.jobs.kinematic import trajectory

__all__ = ["LIMIT_FIELDS", "OBJECTIVES", "AllocateJob"]

#: The objectives, as :data:`mecanum.allocation.OBJECTIVES` (not imported: start-up stays light).
OBJECTIVES = ("torque", "voltage", "power")
#: The limit fields: (ActuatorLimits keyword, job field, unit, the sidecar's name of a given
#: limit — the command line's flag, ``docs/formats.md``).
LIMIT_FIELDS = (
    ("voltage", "max_voltage", "V", "--max-voltage"),
    ("current", "max_current", "A", "--max-current"),
    ("wheel_speed", "max_wheel_speed", "rad/s", "--max-wheel-speed"),
)


@dataclass(frozen=True, kw_only=True)
class AllocateJob(Timed, RobotJob):
    """Wheel torques, motor voltages and currents along a trajectory (``mecanum allocate``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`); it needs [body], and motors
        for the voltage and power objectives and for voltage and current limits.
    x, y : str
        x(t), y(t) of the centre of mass [m], world frame, expressions in t.
    psi : str, default "0"
        The heading ψ(t) [rad], an expression in t.
    t_end, dt, t_start : float
        The grid [s] (:class:`~mecanum.jobs.bases.Timed`).
    objective : {"torque", "voltage", "power"}, default "torque"
        Minimise Σ M² (the thesis'), Σ U², or the electrical power Σ U I.
    max_voltage : float, optional
        |U| limit of every motor [V], > 0; default each motor's nominal voltage.
    max_current : float, optional
        |I| limit of every motor [A], > 0; default each motor's max_current_A (none if absent).
    max_wheel_speed : float, optional
        |wheel rate| limit [rad/s], > 0, checked, not allocated; default each motor's
        max_speed_rad_s / gear_ratio (none if absent).
    mu : float, optional
        Friction coefficient, > 0: every traction force within μ N_i; default the robot's
        friction_coefficient (none: no traction limit).
    limits : bool, default True
        False: allocate without limits, the unbounded optimum (then no max_*, mu or
        scale_to_limits).
    scale_to_limits : bool, default False
        Slow the trajectory down by the smallest factor k that meets the limits:
        k (t_end − t_start) s at the same dt.
    closed_loop : bool, default False
        Feed the allocated inputs back through the forward dynamics; report the tracking
        error.
    compare : bool, default True
        Compare with the other splits of the same forces (proportional, preload, idle
        wheel: the sidecar's ``comparison`` and the saving line). A sweep point or an
        explorer request needs only the allocation and sets it False (the comparison
        costs about ten allocations); ``comparison`` and ``saving_vs_proportional`` are
        then None and the saving line is left out.
    """

    kind = "allocate"
    command = "allocate"

    x: str
    y: str
    psi: str = "0"
    objective: str = "torque"
    max_voltage: float | None = field(default=None, metadata={"unit": "V"})
    max_current: float | None = field(default=None, metadata={"unit": "A"})
    max_wheel_speed: float | None = field(default=None, metadata={"unit": "rad/s"})
    mu: float | None = None
    limits: bool = True
    scale_to_limits: bool = False
    closed_loop: bool = False
    compare: bool = True

    def problems(self) -> list[Problem]:
        """Grid, expressions, what the objective needs of the robot, the limits."""
        found = self.robot_problems() + nonfinite_problems(self) + self.grid_problems()
        for name in ("x", "y", "psi"):
            found += expression_problems(getattr(self, name), f"{{{name}}}")
        found += mass_problems(self.robot, self.robot_source)
        if self.objective not in OBJECTIVES:
            found.append(
                Problem.about(
                    "{objective} must be one of " + ", ".join(OBJECTIVES) + ", got {objective!v}",
                    self,
                )
            )
        elif self.objective != "torque":
            motors = motor_problem(
                self.robot, "{objective} {objective!v}", "use {objective} torque", job=self
            )
            if motors is not None:
                found.append(motors)
        found += self._limit_options()[0]
        return found

    def _limit_options(self) -> tuple[list[Problem], Any]:
        """(problems, (ActuatorLimits keywords, where each limit comes from) or None).

        A max_* field sets its limit for every wheel; without it the limit is the motors'
        own ("motor"), and a robot without motors has no voltage or current limit.
        """
        found = []
        for _, name, unit, _ in LIMIT_FIELDS:
            value = getattr(self, name)
            if value is not None and value == value and abs(value) != float("inf"):
                if not value > 0:
                    found.append(
                        Problem.about(f"{{{name}}} must be > 0 {unit}, got {{{name}!v}}", self)
                    )
        if not self.limits:
            clash = [
                f"{{{name}}}" for _, name, _, _ in LIMIT_FIELDS if getattr(self, name) is not None
            ]
            clash += ["{mu}"] if self.mu is not None else []
            clash += ["{scale_to_limits}"] if self.scale_to_limits else []
            if clash:
                found.append(
                    Problem.about(f"{{limits}} cannot be combined with {', '.join(clash)}")
                )
            return found, None
        friction, mu = friction_problems(self, self.robot, self.mu)
        found += friction
        if self.robot is None:
            return found, None
        missing = missing_motors(self.robot)
        options: dict[str, Any] = {}
        sources: dict[str, str | None] = {}
        for key, name, _, flag in LIMIT_FIELDS:
            through_motor = key != "wheel_speed"  # U and I limits need the motor's model
            value = getattr(self, name)
            if value is not None:
                options[key], sources[key] = value, flag
                if through_motor:
                    motors = motor_problem(
                        self.robot,
                        f"{{{name}}}",
                        f"leave out {{{name}}}",
                        reason=f"a {key} limit acts through the motor; ",
                    )
                    if motors is not None:
                        found.append(motors)
            elif through_motor and missing:
                options[key], sources[key] = None, None
            else:
                options[key], sources[key] = "motor", "motor"
        options["friction_coefficient"] = None if mu is None else mu[0]
        sources["friction_coefficient"] = None if mu is None else mu[1]
        return found, (options, sources)

    def _run(self, naming: Naming) -> JobResult:
        import mecanum.allocation as allocation
        from mecanum.simulate import output_times

        robot = self.robot
        path = trajectory(self, naming)
        limits = sources = None
        options = self._limit_options()[1]
        if options is not None:
            keywords, sources = options
            limits = allocation.ActuatorLimits(**keywords)
        t = output_times(self.t_start, self.t_end, self.dt)
        # Input problems of the trajectory (not twice differentiable) surface here.
        result = allocation.allocate(robot, path, t, objective=self.objective, limits=limits)
        scaling = None
        if self.scale_to_limits:
            from mecanum.jobs._time_scaling import scale_to_limits

            scaling, result = scale_to_limits(
                robot, path, result, self.dt, limits, self.objective, naming
            )
        comparison = (
            allocation.compare_allocations(robot, result.trajectory, result.t)
            if self.compare
            else None
        )
        loop = allocation.closed_loop(robot, result) if self.closed_loop else None

        columns = result.columns()
        if result.feasibility is not None:
            columns["feasible"] = result.feasibility.feasible
        saved = None if comparison is None else saving(result, comparison)
        sidecar = {
            **self.start_sidecar(),
            "trajectory": {"x": self.x, "y": self.y, "psi": self.psi},
            "t_start_s": float(result.t[0]),
            "t_end_s": float(result.t[-1]),
            "dt_s": self.dt,
            "objective": self.objective,
            "limits": limits_entry(result, sources),
            "feasibility": feasibility_entry(result.feasibility),
            "time_scaling": scaling,
            "checks": result.checks,
            "peaks": peaks_entry(result),
            "energy": energy_entry(result, saved),
            "comparison": None if comparison is None else comparison_entry(comparison),
            "closed_loop": closed_loop_entry(loop),
        }
        return JobResult(
            job=self,
            value=result,
            columns=columns,
            sidecar=sidecar,
            summary=tuple(summary_lines(result, scaling, saved, loop)),
        )
