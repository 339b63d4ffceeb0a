"""The dynamic jobs: a robot driven by wheel torques or motor voltages, and its equations."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mecanum.jobs._inputs import (
    expression_problems,
    friction_problems,
    mass_problems,
    motor_problem,
    nonfinite_problems,
    parse,
    wheel_count_problem,
)
from mecanum.jobs.base import JobResult, Naming, Problem
from mecanum.jobs.bases import Integrated, RobotJob, final_pose, run_result
from mecanum.jobs.summary import fmt

__all__ = ["EquationsJob", "SimulateJob", "drive_problems"]


def drive_problems(robot, torques, voltages, whose: str = "wheel") -> list[Problem]:
    """The problems of a torque or voltage drive: exactly one, one expression per wheel,
    a motor on every wheel for voltages (``{torques}``, ``{voltages}``)."""
    given = [
        (name, texts) for name, texts in (("torques", torques), ("voltages", voltages)) if texts
    ]
    if len(given) != 1:
        return [
            Problem.about(
                "give either {torques} E... (N·m) or {voltages} E... (V), one expression per "
                "wheel" + (", not both" if given else "")
            )
        ]
    ((name, texts),) = given
    found = []
    for i, text in enumerate(texts, 1):
        found += expression_problems(text, f"{{{name}}}[{i}]")
    count = wheel_count_problem(robot, name, len(texts), whose)
    if count is not None:
        found.append(count)
    if name == "voltages":
        motors = motor_problem(robot, "{voltages}", "drive with {torques}")
        if motors is not None:
            found.append(motors)
    return found


@dataclass(frozen=True, kw_only=True)
class SimulateJob(Integrated, RobotJob):
    """Integrate the dynamics under wheel torques or motor voltages (``mecanum simulate``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`); it needs [body], and a motor
        on every wheel for a voltage drive.
    torques : tuple of str, optional
        The torque [N·m] on each wheel 1..n, expressions in t.
    voltages : tuple of str, optional
        The voltage [V] of each wheel's motor 1..n, expressions in t. Exactly one of
        ``torques`` and ``voltages``.
    t_end, dt, t_start, method, step, rtol
        The grid [s] and the integrator.
    x0, y0, psi0 : float, default 0
        Initial pose [m, m, rad], world frame.
    xdot0, ydot0, psidot0 : float, default 0
        Initial velocity [m/s, m/s, rad/s], world frame.
    mu : float, optional
        Friction coefficient for the slip check, > 0; default the robot's
        ``friction_coefficient`` (none: no check).

    The result's columns add ``slip{i}`` (0/1) with a friction coefficient; its warnings
    name every wheel that slips.
    """

    kind = "simulate"
    command = "simulate"

    torques: tuple[str, ...] | None = None
    voltages: tuple[str, ...] | None = None
    x0: float = 0.0
    y0: float = 0.0
    psi0: float = 0.0
    xdot0: float = 0.0
    ydot0: float = 0.0
    psidot0: float = 0.0
    mu: float | None = None

    @property
    def drive(self) -> str:
        """``"torque"`` or ``"voltage"``."""
        return "voltage" if self.voltages and not self.torques else "torque"

    def problems(self) -> list[Problem]:
        """Grid, integrator, the drive, the robot's [body], the friction coefficient."""
        found = self.robot_problems() + nonfinite_problems(self) + self.integration_problems()
        found += drive_problems(self.robot, self.torques, self.voltages)
        found += mass_problems(self.robot, self.robot_source)
        found += friction_problems(self, self.robot, self.mu)[0]
        return found

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.simulate import simulate_dynamics

        robot = self.robot
        name = "torques" if self.drive == "torque" else "voltages"
        texts = getattr(self, name)
        exprs = [parse(text, naming(f"{{{name}}}") + f"[{i}]") for i, text in enumerate(texts, 1)]
        pose0 = (self.x0, self.y0, self.psi0)
        vel0 = (self.xdot0, self.ydot0, self.psidot0)
        run = simulate_dynamics(
            robot,
            **{name: exprs},
            t_end=self.t_end,
            dt=self.dt,
            t_start=self.t_start,
            initial_pose=pose0,
            initial_velocity_world=vel0,
            **self.solver_options(),
        )
        columns = run.columns()
        traction = None
        warnings: list[str] = []
        mu = friction_problems(self, robot, self.mu)[1]
        if mu is not None:
            from mecanum.dynamics.traction import check_traction

            coefficient, source = mu
            report = check_traction(robot, run.t, run.traction, friction_coefficient=coefficient)
            for i in range(robot.n_wheels):
                columns[f"slip{i + 1}"] = report.slipping[:, i]
            traction = _traction_summary(robot, report, run, source)
            warnings = _slip_warnings(robot, report, run)
        inputs = {
            "drive": self.drive,
            name: [e.text for e in exprs],
            "initial_pose": {"x_m": pose0[0], "y_m": pose0[1], "psi_rad": pose0[2]},
            "initial_velocity_world": {
                "xdot_m_s": vel0[0],
                "ydot_m_s": vel0[1],
                "psidot_rad_s": vel0[2],
            },
        }
        # the job passes no friction: one that acted is the robot file's [wheel_friction]
        wf = robot.wheel_friction if run.friction_work is not None else None
        summary = (
            f"{final_pose(run)}; power balance error {run.checks['power_balance_error']:.2g}"
            + ("" if mu is None else f"; slip check with μ = {fmt(mu[0])}")
            + (
                ""
                if wf is None
                else f"; wheel friction of the robot file (Coulomb {fmt(wf.coulomb)} N·m, "
                f"viscous {fmt(wf.viscous)} N·m·s/rad)"
            ),
        )
        return run_result(
            self,
            run,
            inputs,
            summary=summary,
            columns=columns,
            extra={"checks": run.checks, "traction": traction},
            warnings=tuple(warnings),
        )


def _slip_warnings(robot, report, run) -> list[str]:
    """One line per slipping wheel: from when, and how far beyond the friction limit."""
    import numpy as np

    lines = []
    for i, wheel in enumerate(robot.wheels):
        slipping = report.slipping[:, i]
        if not slipping.any():
            continue
        first = int(np.argmax(slipping))
        peak = float(np.max(report.utilisation[:, i]))
        limit = report.friction_coefficient * float(report.normal_loads[i])
        lines.append(
            f"wheel {i + 1} ({wheel.name}) slips from t = {fmt(run.t[first])} s: "
            f"|λ| reaches {peak:.3g} μN ({np.max(np.abs(run.traction[:, i])):.3g} N > "
            f"μN = {limit:.3g} N)"
        )
    return lines


def _traction_summary(robot, report, run, source: str) -> dict[str, Any]:
    """The sidecar's ``traction`` entry: μ, loads, first slip, per-wheel peaks."""
    import numpy as np

    wheels = []
    for i, wheel in enumerate(robot.wheels):
        slipping = report.slipping[:, i]
        wheels.append(
            {
                "wheel": i + 1,
                "name": wheel.name,
                "normal_load_N": float(report.normal_loads[i]),
                "peak_traction_N": float(np.max(np.abs(run.traction[:, i]))),
                "peak_utilisation": float(np.max(report.utilisation[:, i])),
                "first_slip_time_s": float(run.t[np.argmax(slipping)]) if slipping.any() else None,
                "slip_fraction": float(np.mean(slipping)),
            }
        )
    return {
        "friction_coefficient": report.friction_coefficient,
        "friction_source": source,
        "normal_loads_N": [float(v) for v in report.normal_loads],
        "first_slip_time_s": report.first_slip_time,
        "wheels": wheels,
    }


@dataclass(frozen=True, kw_only=True)
class EquationsJob(RobotJob):
    """The equations of motion, derived symbolically (``mecanum equations``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`); it needs [body].
    format : {"markdown", "latex"}, default "markdown"
        Markdown (headings and $$...$$ maths) or LaTeX (a document body).

    The result's value is the text, ending with a newline. sympy (about a second to
    import) is loaded when the job runs.
    """

    kind = "equations"
    command = "equations"

    format: str = "markdown"

    def problems(self) -> list[Problem]:
        """The format, and the robot's [body]."""
        found = self.robot_problems()
        if self.format not in ("markdown", "latex"):
            found.append(
                Problem.about("{format} must be 'markdown' or 'latex', got {format!v}", self)
            )
        return found + mass_problems(self.robot, self.robot_source)

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.dynamics.symbolic import derive_equations, format_equations

        text = format_equations(derive_equations(self.robot), style=self.format)
        if not text.endswith("\n"):
            text += "\n"
        return JobResult(job=self, value=text)
