"""The kinematic jobs: forward (known wheel rates), inverse (a trajectory) and the layout."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from mecanum.jobs._inputs import (
    expression_problems,
    known_wheel_problems,
    nonfinite_problems,
    parse,
)
from mecanum.jobs.base import JobResult, Naming, Problem, literal
from mecanum.jobs.bases import Integrated, RobotJob, final_pose, run_result
from mecanum.jobs.summary import fmt
from mecanum.kinematics import layout_relations  # the layout report shows them

__all__ = ["ForwardJob", "InverseJob", "LayoutJob", "layout_data", "layout_relations"]


def _pose(x0: float, y0: float, psi0: float) -> dict[str, float]:
    return {"x_m": x0, "y_m": y0, "psi_rad": psi0}


@dataclass(frozen=True, kw_only=True)
class ForwardJob(Integrated, RobotJob):
    """Drive with the rates of known wheels; integrate the pose (``mecanum forward``).

    Parameters
    ----------
    robot : RobotSpec
    robot_source : str, default ""
        The robot and where it came from (:class:`~mecanum.jobs.bases.RobotJob`).
    rates : tuple of str
        The rate [rad/s] of each known wheel, an expression in t.
    known : tuple of int, optional
        The 1-based numbers of the known wheels, one per rate; default the first
        ``len(rates)`` wheels.
    t_end, dt, t_start : float
        The output grid [s] (:class:`~mecanum.jobs.bases.Timed`).
    method, step, rtol
        The integrator (:class:`~mecanum.jobs.bases.Integrated`).
    x0, y0 : float, default 0
        Initial position of G [m], world frame.
    psi0 : float, default 0
        Initial heading [rad].

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> job = ForwardJob(robot=preset("thesis"), rates=("1", "1", "1"), t_end=1.0, dt=0.5)
    >>> job.problems()
    []
    >>> list(job.run().columns)[:4]
    ['t_s', 'x_m', 'y_m', 'psi_rad']
    """

    kind = "forward"
    command = "forward"

    rates: tuple[str, ...]
    known: tuple[int, ...] | None = None
    x0: float = 0.0
    y0: float = 0.0
    psi0: float = 0.0

    def known_wheels(self) -> tuple[int, ...]:
        """The 1-based known wheels (the default filled in)."""
        return tuple(range(1, len(self.rates) + 1)) if self.known is None else self.known

    def problems(self) -> list[Problem]:
        """Grid, integrator, rate expressions, known wheels; then whether they determine the
        motion (a known set that cannot is bad input, decided before integrating)."""
        found = self.robot_problems() + nonfinite_problems(self) + self.integration_problems()
        for i, text in enumerate(self.rates, 1):
            found += expression_problems(text, f"{{rates}}[{i}]")
        robot = self.robot
        if self.known is None:
            if robot is not None and len(self.rates) > robot.n_wheels:
                found.append(
                    Problem.about(
                        f"{{rates}} gives {len(self.rates)} expressions but robot "
                        f"{literal(repr(robot.name))} has {robot.n_wheels} wheels"
                    )
                )
        else:
            found += known_wheel_problems(robot, self.known, len(self.rates))
        if found:
            return found
        from mecanum.errors import SingularConfigurationError
        from mecanum.kinematics import KinematicModel

        known = self.known_wheels()
        try:
            KinematicModel.of(robot).solver(tuple(k - 1 for k in known))
        except SingularConfigurationError as exc:
            words = " ".join(str(k) for k in known)
            return [Problem(f"{{known}} {words}: {literal(str(exc))}", ("known",))]
        return []

    def _run(self, naming: Naming) -> JobResult:
        from mecanum import simulate

        known = self.known_wheels()
        rates = [parse(text, naming("{rates}") + f"[{i}]") for i, text in enumerate(self.rates, 1)]
        run = simulate.simulate_forward(
            self.robot,
            rates,
            known=tuple(k - 1 for k in known),
            t_end=self.t_end,
            dt=self.dt,
            t_start=self.t_start,
            initial_pose=(self.x0, self.y0, self.psi0),
            **self.solver_options(),
        )
        inputs = {
            "rates": list(self.rates),
            "known_wheels": list(known),
            "initial_pose": _pose(self.x0, self.y0, self.psi0),
        }
        if len(known) <= 3:  # a square known set is solved exactly: no residual
            return run_result(self, run, inputs, summary=(final_pose(run),))
        columns, record, warnings = _residual(run, rates, known, naming("{rates}"))
        return run_result(
            self,
            run,
            inputs,
            summary=(final_pose(run),),
            columns=columns,
            extra={"residual": record},
            warnings=warnings,
        )


#: A relative residual above this says the known rates are no rigid motion: a consistent set
#: leaves round-off only (~1e-15 relative), an inconsistent one typed by hand leaves ≳ 1e-3.
RESIDUAL_WARNING = 1e-9


def _residual(run, rates, known: tuple[int, ...], flag: str):
    """The least-squares residual of an over-determined forward run ((K7)).

    Returns the columns with ``residual_rad_s`` (per row, the norm of given minus fitted
    rates of the known wheels) appended, the sidecar record, and the warning when the
    given rates are no rigid motion.
    """
    import numpy as np

    from mecanum.kinematics import KinematicModel

    given = np.column_stack(
        [np.broadcast_to(np.asarray(f(run.t), dtype=float), run.t.shape) for f in rates]
    )
    fit = KinematicModel.of(run.robot).forward(given, tuple(k - 1 for k in known))
    norm = np.linalg.norm(fit.residual, axis=1)
    row = int(np.argmax(norm))
    relative = fit.relative_residual
    record = {
        "solved": "least squares, docs/theory/kinematics.md (K7)",
        "max_rad_s": float(norm[row]),
        "relative": relative,
        "t_max_s": float(run.t[row]),
    }
    columns = {**run.columns(), "residual_rad_s": norm}
    warnings: tuple[str, ...] = ()
    if relative > RESIDUAL_WARNING:
        wheels = " ".join(str(k) for k in known)
        warnings = (
            f"{flag} of wheels {wheels} are no rigid motion (relative residual {fmt(relative)}, "
            f"largest {fmt(norm[row])} rad/s at t={fmt(run.t[row])} s): solved for the "
            "least-squares twist ((K7), docs/theory/kinematics.md); the CSV holds the fitted "
            "rates, not the given ones, and the residual per row in residual_rad_s",
        )
    return columns, record, warnings


@dataclass(frozen=True, kw_only=True)
class InverseJob(Integrated, RobotJob):
    """Follow a trajectory of G: the wheel rates and angles (``mecanum inverse``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`).
    x, y : str
        x(t), y(t) of the centre of mass [m], world frame, expressions in t.
    psi : str, default "0"
        The heading ψ(t) [rad], an expression in t.
    t_end, dt, t_start, method, step, rtol
        The grid [s] and the integrator of the wheel angles.
    """

    kind = "inverse"
    command = "inverse"

    x: str
    y: str
    psi: str = "0"

    def problems(self) -> list[Problem]:
        """Grid, integrator, and every bad expression (not just the first)."""
        found = self.robot_problems() + nonfinite_problems(self) + self.integration_problems()
        for name in ("x", "y", "psi"):
            found += expression_problems(getattr(self, name), f"{{{name}}}")
        return found

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.simulate import inverse_trajectory

        run = inverse_trajectory(
            self.robot,
            trajectory(self, naming),
            t_end=self.t_end,
            dt=self.dt,
            t_start=self.t_start,
            **self.solver_options(),
        )
        rates = abs(run.wheel_rates)
        row, wheel = divmod(int(rates.argmax()), rates.shape[1])
        summary = (
            f"max |wheel rate| {fmt(rates[row, wheel])} rad/s (wheel {wheel + 1} at "
            f"t={fmt(run.t[row])} s)",
        )
        inputs = {"trajectory": {"x": self.x, "y": self.y, "psi": self.psi}}
        return run_result(self, run, inputs, summary=summary)


def trajectory(job, naming: Naming, names: tuple[str, str, str] = ("x", "y", "psi")):
    """The ExpressionTrajectory of a job's x, y, psi texts, named in ``naming``'s words."""
    from mecanum.trajectory import ExpressionTrajectory

    texts = [getattr(job, n) for n in names]
    return ExpressionTrajectory.from_strings(
        *texts, names=tuple(naming(f"{{{n}}}") for n in ("x", "y", "psi"))
    )


@dataclass(frozen=True, kw_only=True)
class LayoutJob(RobotJob):
    """What a wheel layout can do: degrees of freedom, conditioning (``mecanum layout``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`).

    The result's value is the :class:`~mecanum.kinematics.KinematicReport`; its summary the
    description in words; :func:`layout_data` gives it as JSON-ready data.
    """

    kind = "layout"
    command = "layout"

    def problems(self) -> list[Problem]:
        """Only that the robot is missing: every robot has a layout."""
        return self.robot_problems()

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.kinematics import KinematicModel

        model = KinematicModel.of(self.robot)
        report = model.report()
        text = report.describe()
        n_rel = report.compatibility.shape[0]
        if n_rel:
            # The report's relations are an orthonormal basis (arbitrary for n > 4); show
            # the simplest basis instead, as `trailer --analyze` names a dependence.
            head = text.splitlines()[:-n_rel]
            text = "\n".join(head + ["    " + t for _, t in layout_relations(model)])
        summary = (f"robot {self.robot.name!r}: {text}",)
        return JobResult(job=self, value=report, summary=summary)


def layout_data(result: JobResult) -> dict[str, Any]:
    """The layout report of a :class:`LayoutJob` result as JSON-ready data."""
    from mecanum.kinematics import KinematicModel

    report = result.value
    return {
        "robot": result.job.robot.name,
        "n_wheels": report.n_wheels,
        "degrees_of_freedom": report.dof,
        "rank": report.rank,
        "singular_values": list(report.singular_values),
        "condition_number": report.condition_number
        if math.isfinite(report.condition_number)
        else None,
        "length_scale_m": report.length_scale,
        "uncontrolled_twists": [list(v) for v in report.uncontrolled],
        "compatibility": [[float(c) for c in row] for row in report.compatibility],
        "relations": [
            {"coefficients": coef, "text": text}
            for coef, text in layout_relations(KinematicModel.of(result.job.robot))
        ],
        "description": result.summary[0].split(": ", 1)[1],
    }
