"""The robot–trailer jobs: the scenario in words, a kinematic run, and towing dynamics.

Thesis §2.6, ``docs/theory/trailers.md``. The known set of a kinematic run is checked at the
initial configuration before anything is integrated: a set that never works, or does not
work there, is an input problem; a singular configuration reached during the run is a
failed computation (:class:`~mecanum.errors.SingularConfigurationError`, with ``t``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mecanum.jobs._inputs import (
    expression_problems,
    finite,
    lines,
    nonfinite_problems,
    parse,
    rate_count_problem,
    repeat_problems,
)
from mecanum.jobs.base import JobResult, Naming, Problem, literal
from mecanum.jobs.bases import Integrated, RobotJob, final_pose, run_result
from mecanum.jobs.dynamic import drive_problems
from mecanum.jobs.kinematic import trajectory
from mecanum.jobs.summary import fmt

if TYPE_CHECKING:
    from mecanum.articulated import TrailerSpec

__all__ = ["TowingJob", "TrailerAnalysisJob", "TrailerJob"]

_RAD = {"unit": "rad"}


@dataclass(frozen=True, kw_only=True)
class _TrailerInputs(RobotJob):
    """The trailer of a robot–trailer job.

    Parameters
    ----------
    trailer : TrailerSpec or None
        The trailer, loaded (:func:`mecanum.io.trailer_file.load_trailer`); None when it
        could not be (the front end says why; then only what does not depend on it is
        checked).
    trailer_source : str, default ""
        Where it came from (a file), for messages and the sidecar.
    scenario : int, optional
        1 conventional/free, 2 conventional/fixed, 3 Mecanum/free, 4 Mecanum/fixed: must
        agree with the trailer when given.
    """

    trailer: TrailerSpec | None
    trailer_source: str = ""
    scenario: int | None = None

    def scenario_problems(self) -> list[Problem]:
        """That the robot or the trailer is missing; whether ``scenario`` is one and agrees
        with the trailer's wheels and joint."""
        from mecanum.articulated import scenario_of
        from mecanum.io.trailer_file import SCENARIO_WORDS as words

        found = self.robot_problems()
        if self.trailer is None:
            found.append(Problem.about("{trailer}: no trailer (it could not be loaded)"))
        s = self.scenario
        if found or s is None:
            return found
        if isinstance(s, bool) or not isinstance(s, int) or s not in words:
            return [Problem.about("{scenario} must be 1, 2, 3 or 4, got {scenario!v}", self)]
        actual = scenario_of(self.trailer)
        if s == actual:
            return []
        t = self.trailer
        return [
            Problem.about(
                f"{{scenario}} {s} ({words[s]}) disagrees with {literal(self.trailer_source)}: "
                f'wheel_type = "{literal(t.wheel_type)}", joint = "{literal(t.joint)}" is '
                f"scenario {actual} ({words[actual]})"
            )
        ]

    def model(self):
        """The ArticulatedModel of robot and trailer (None without both)."""
        from mecanum.articulated import ArticulatedModel

        if self.robot is None or self.trailer is None:
            return None
        return ArticulatedModel.of(self.robot, self.trailer)

    def known_problems(self, model, known: tuple[int, ...], n_rates: int | None) -> list[Problem]:
        """1-based known wheels against the model (None: only repeats and the rate count),
        the number of rates (None: none to match) and the degrees of freedom."""
        found = []
        if model is not None:
            n = model.robot.n_wheels
            for w in known:
                if not 1 <= w <= model.n_wheels:
                    found.append(
                        Problem.about(
                            f"{{known}}: wheel {w} does not exist; robot "
                            f"{literal(repr(model.robot.name))} has wheels 1..{n} and the "
                            f"trailer wheels {n + 1} (left) and {n + 2} (right)"
                        )
                    )
        found += repeat_problems(known)
        if n_rates is not None and len(known) != n_rates:
            found.append(rate_count_problem(n_rates, len(known)))
        if model is not None and len(known) != model.dof:
            found.append(
                Problem.about(
                    f"{{known}} {{known!v}}: scenario {model.scenario} has {model.dof} degrees "
                    f"of freedom: give {model.dof} known wheels ({{analyze}} lists the sets "
                    "that work)",
                    self,
                )
            )
        return found

    def trailer_entries(self, scenario: int) -> dict[str, Any]:
        """The sidecar's trailer entries."""
        from mecanum.io.trailer_file import trailer_to_dict

        return {
            "trailer_source": self.trailer_source,
            "trailer": trailer_to_dict(self.trailer),
            "scenario": scenario,
        }

    def fixed_joint_problems(self, fixed: bool, beta0, theta0) -> list[Problem]:
        """β0 ≠ θ0 with a fixed rod–trailer joint."""
        if fixed and finite(beta0, theta0) and beta0 != theta0:
            return [
                Problem.about(
                    "{beta0} {beta0!v} differs from {theta0} {theta0!v}, but the rod–trailer "
                    f"joint of {literal(self.trailer_source)} is fixed (β = θ): give {{theta0}} "
                    "only",
                    self,
                )
            ]
        return []


@dataclass(frozen=True, kw_only=True)
class TrailerAnalysisJob(_TrailerInputs):
    """The robot–trailer scenario in words (``mecanum trailer --analyze``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`).
    trailer, trailer_source, scenario
        The trailer (see :class:`TrailerJob`).
    known : tuple of int, optional
        1-based known wheels (robot 1..n, trailer n+1 left, n+2 right) to analyse; as many
        as the scenario has degrees of freedom.

    The summary is the analysis: degrees of freedom, the known sets that work and where
    they stop working.
    """

    kind = "trailer-analysis"
    command = "trailer"

    known: tuple[int, ...] | None = None

    def problems(self) -> list[Problem]:
        """The scenario, and the known wheels."""
        found = self.scenario_problems()
        model = None if found else self.model()
        if self.known is not None:
            found += self.known_problems(model, self.known, None)
        return found

    def _run(self, naming: Naming) -> JobResult:
        known = None if self.known is None else tuple(k - 1 for k in self.known)
        text = self.model().analyze(known)
        return JobResult(job=self, value=text, summary=(text,))


@dataclass(frozen=True, kw_only=True)
class TrailerJob(_TrailerInputs, Integrated):
    """Drive robot and trailer with the rates of known wheels (``mecanum trailer``).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`).
    trailer : TrailerSpec
    trailer_source : str, default ""
    scenario : int, optional
        The trailer, where it came from, and the scenario it must be (1..4).
    rates : tuple of str
        The rate [rad/s] of each known wheel, expressions in t, in the order of ``known``.
    known : tuple of int
        1-based known wheels: robot 1..n, trailer n+1 (left), n+2 (right); as many as the
        scenario has degrees of freedom.
    t_end, dt, t_start, method, step, rtol
        The grid [s] and the integrator.
    x0, y0, psi0 : float, default 0
        Initial pose of the robot [m, m, rad].
    beta0 : float, optional
        Initial rod direction β [rad], from the trailer joint towards the robot hitch;
        default psi0.
    theta0 : float, optional
        Initial trailer heading θ [rad]; default beta0. With a fixed joint (β = θ) give
        this one.

    Notes
    -----
    A wrong number of known wheels points to the analysis: its problem names ``{analyze}``
    (:class:`TrailerAnalysisJob`, ``--analyze`` on the command line); a front end names it
    in its :class:`~mecanum.jobs.Naming` like a field.
    """

    kind = "trailer"
    command = "trailer"

    rates: tuple[str, ...]
    known: tuple[int, ...]
    x0: float = 0.0
    y0: float = 0.0
    psi0: float = 0.0
    beta0: float | None = field(default=None, metadata=_RAD)
    theta0: float | None = field(default=None, metadata=_RAD)

    def problems(self) -> list[Problem]:
        """Grid, integrator, scenario, rates, known wheels, the fixed joint; then whether
        the known set determines the motion at the initial configuration."""
        found = nonfinite_problems(self) + self.integration_problems()
        scenario = self.scenario_problems()
        found += scenario
        model = None if scenario else self.model()
        for i, text in enumerate(self.rates, 1):
            found += expression_problems(text, f"{{rates}}[{i}]")
        found += self.known_problems(model, self.known, len(self.rates))
        if model is not None:
            found += self.fixed_joint_problems(model.fixed, self.beta0, self.theta0)
        if found:
            return found
        from mecanum.errors import SingularConfigurationError

        try:
            model.check_known_set(tuple(k - 1 for k in self.known), self._q0(model))
        except SingularConfigurationError as exc:
            return [Problem.about(f"{{known}} {{known!v}}: {literal(str(exc))}", self)]
        return []

    def _q0(self, model):
        return model.configuration(
            x=self.x0, y=self.y0, psi=self.psi0, beta=self.beta0, theta=self.theta0
        )

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.articulated import simulate_trailer

        model = self.model()
        rates = [parse(text, naming("{rates}") + f"[{i}]") for i, text in enumerate(self.rates, 1)]
        run = simulate_trailer(
            self.robot,
            self.trailer,
            rates,
            known=tuple(k - 1 for k in self.known),
            t_end=self.t_end,
            dt=self.dt,
            t_start=self.t_start,
            initial_pose=(self.x0, self.y0, self.psi0),
            beta0=self.beta0,
            theta0=self.theta0,
            **self.solver_options(),
        )
        psi_0, beta_0, theta_0 = (float(v) for v in model.angles(self._q0(model)))
        inputs = {
            **self.trailer_entries(model.scenario),
            "rates": list(self.rates),
            "known_wheels": list(self.known),
            "initial_state": {
                "x_m": self.x0,
                "y_m": self.y0,
                "psi_rad": psi_0,
                "beta_rad": beta_0,
                "theta_rad": theta_0,
            },
        }
        return run_result(self, run, inputs, summary=(_summary(run, fixed=model.fixed),))


def _summary(run, *, fixed: bool) -> str:
    """Final pose and angles, the largest hitch angles."""
    import numpy as np

    def largest(a) -> float:  # the largest |angle| wrapped to (−π, π]
        return float(np.max(np.abs(np.angle(np.exp(1j * a)))))

    hitch = f"|β − ψ| {fmt(largest(run.beta - run.pose[:, 2]))} rad"
    if not fixed:
        hitch += f", |β − θ| {fmt(largest(run.beta - run.theta))} rad"
    return (
        f"{final_pose(run)}; beta={fmt(run.beta[-1])} rad, theta={fmt(run.theta[-1])} rad; "
        f"max hitch angle {hitch}"
    )


@dataclass(frozen=True, kw_only=True)
class TowingJob(_TrailerInputs, Integrated):
    """The dynamics of robot and trailer (``mecanum trailer --dynamics``).

    Driven by exactly one of: torques on the robot wheels, voltages of their motors, or a
    prescribed robot motion x(t), y(t), ψ(t).

    Parameters
    ----------
    robot, robot_source
        The robot (:class:`~mecanum.jobs.bases.RobotJob`); it needs [body] (and motors
        for voltages).
    trailer, trailer_source, scenario
        The trailer (see :class:`TrailerJob`); it needs mass_kg and inertia_kg_m2.
    torques : tuple of str, optional
        Torque [N·m] on each robot wheel 1..n, expressions in t.
    voltages : tuple of str, optional
        Voltage [V] of each robot wheel's motor 1..n, expressions in t.
    x, y : str, optional
        A prescribed robot motion: x(t), y(t) of G [m], world frame (both or neither).
    psi : str, optional
        Its heading ψ(t) [rad]; default "0".
    t_end, dt, t_start, method, step, rtol
        The grid [s] and the integrator.
    x0, y0, psi0 : float, optional
        Initial pose [m, m, rad]; default 0. A prescribed motion gives its own: those given
        must agree with it at t_start.
    xdot0, ydot0, psidot0 : float, optional
        Initial world velocity [m/s, m/s, rad/s]; default 0; not with a prescribed motion.
    beta0, theta0 : float, optional
        Initial rod direction and trailer heading [rad] (see :class:`TrailerJob`).
    bearing_friction : float, default 0
        Viscous friction of the trailer wheel bearings [N·m·s/rad], >= 0.

    Notes
    -----
    The problem of a missing or double drive names the job itself as ``{dynamics}``
    (``--dynamics`` on the command line, ``kind = "towing"`` in a scenario).
    """

    kind = "towing"
    command = "trailer"

    torques: tuple[str, ...] | None = None
    voltages: tuple[str, ...] | None = None
    x: str | None = None
    y: str | None = None
    psi: str | None = None
    x0: float | None = None
    y0: float | None = None
    psi0: float | None = None
    xdot0: float | None = None
    ydot0: float | None = None
    psidot0: float | None = None
    beta0: float | None = field(default=None, metadata=_RAD)
    theta0: float | None = field(default=None, metadata=_RAD)
    bearing_friction: float = field(default=0.0, metadata={"unit": "N·m·s/rad"})

    @property
    def drive(self) -> str:
        """``"torque"``, ``"voltage"`` or ``"trajectory"``."""
        if self.torques:
            return "torque"
        return "voltage" if self.voltages else "trajectory"

    def _drive_problems(self) -> list[Problem]:
        motion = self.x is not None or self.y is not None or self.psi is not None
        drives = [
            name
            for name, given in (
                ("{torques}", bool(self.torques)),
                ("{voltages}", bool(self.voltages)),
                ("{x}/{y}", motion),
            )
            if given
        ]
        if len(drives) != 1:
            return [
                Problem.about(
                    "{dynamics} needs exactly one drive: {torques} E... (N·m), {voltages} E... "
                    "(V), one per robot wheel, or a prescribed robot motion {x} E {y} E [{psi} E]"
                    + (f"; got {', '.join(drives)}" if drives else "")
                )
            ]
        if not motion:
            return drive_problems(self.robot, self.torques, self.voltages, "robot wheel")
        found = []
        missing = [f"{{{n}}}" for n in ("x", "y") if getattr(self, n) is None]
        if missing:
            found.append(
                Problem.about(
                    "a prescribed robot motion needs {x} E and {y} E; missing: "
                    + ", ".join(missing)
                )
            )
        velocity = [
            f"{{{n}}}" for n in ("xdot0", "ydot0", "psidot0") if getattr(self, n) is not None
        ]
        if velocity:
            found.append(
                Problem.about(
                    f"{', '.join(velocity)}: a prescribed robot motion gives its own initial "
                    "velocity; drop them"
                )
            )
        for name in ("x", "y", "psi"):
            text = getattr(self, name) if name != "psi" or self.psi is not None else "0"
            if text is not None:
                found += expression_problems(text, f"{{{name}}}")
        return found

    def problems(self) -> list[Problem]:
        """Grid, integrator, bearing friction, scenario, the drive, the masses, the fixed
        joint; then a prescribed motion's initial pose against x0, y0, psi0."""
        found = nonfinite_problems(self) + self.integration_problems()
        if finite(self.bearing_friction) and not self.bearing_friction >= 0:
            found.append(
                Problem.about(
                    "{bearing_friction} must be >= 0 N·m·s/rad, got {bearing_friction!v}", self
                )
            )
        scenario = self.scenario_problems()
        found += scenario
        found += self._drive_problems()
        model = None
        if not scenario:  # (robot and trailer are there)
            from mecanum.errors import InputError
            from mecanum.trailer_dynamics import TowingModel

            try:  # the masses the dynamics needs, in the library's words (the trailer's keys)
                model = TowingModel.of(self.robot, self.trailer)
            except InputError as exc:
                found += [Problem(literal(line)) for line in lines(exc)]
        if model is not None:
            found += self.fixed_joint_problems(model.kinematics.fixed, self.beta0, self.theta0)
        if found or self.drive != "trajectory":
            return found
        return self._initial_pose_problems()

    def _pose0(self) -> tuple[float, float, float]:
        return tuple(0.0 if v is None else v for v in (self.x0, self.y0, self.psi0))

    def _initial_pose_problems(self) -> list[Problem]:
        """A prescribed motion fixes the initial pose: the x0, y0, psi0 given must agree."""
        import numpy as np

        start = np.asarray(trajectory(self._texts(), Naming()).pose(self.t_start), dtype=float)
        return [
            Problem.about(
                f"{{{name}}} {value:g} differs from {{{source}}} at t = {self.t_start:g} s "
                f"({float(expected):g}): a prescribed motion gives its own initial pose; leave "
                f"{{{name}}} out or make them agree"
            )
            for name, source, value, expected in zip(
                ("x0", "y0", "psi0"), ("x", "y", "psi"), self._pose0(), start, strict=True
            )
            if getattr(self, name) is not None
            and not np.isclose(value, expected, rtol=1e-12, atol=1e-12)
        ]

    def _texts(self):
        """x, y, psi with psi's default."""
        return _Motion(self.x, self.y, "0" if self.psi is None else self.psi)

    def _run(self, naming: Naming) -> JobResult:
        from mecanum.trailer_dynamics import simulate_towing

        kind = self.drive
        keywords: dict[str, Any] = {}
        if kind == "trajectory":
            keywords["robot_trajectory"] = trajectory(self._texts(), naming)
            if any(v is not None for v in (self.x0, self.y0, self.psi0)):
                keywords["initial_pose"] = self._pose0()  # a check: it must match the motion
            texts: Any = {"x": self.x, "y": self.y, "psi": self._texts().psi}
        else:
            name = "torques" if kind == "torque" else "voltages"
            texts = list(getattr(self, name))
            keywords[name] = [
                parse(text, naming(f"{{{name}}}") + f"[{i}]") for i, text in enumerate(texts, 1)
            ]
            keywords["initial_pose"] = self._pose0()
            keywords["initial_velocity_world"] = tuple(
                0.0 if v is None else v for v in (self.xdot0, self.ydot0, self.psidot0)
            )
        run = simulate_towing(
            self.robot,
            self.trailer,
            t_end=self.t_end,
            dt=self.dt,
            t_start=self.t_start,
            beta0=self.beta0,
            theta0=self.theta0,
            bearing_friction=self.bearing_friction,
            **keywords,
            **self.solver_options(),
        )
        from mecanum.trailer_dynamics import TowingModel

        model = TowingModel.of(self.robot, self.trailer)
        x0, y0, psi_0 = (float(v) for v in run.pose[0])
        xd0, yd0, psid0 = (float(v) for v in run.velocity_world[0])
        inputs = {
            **self.trailer_entries(model.kinematics.scenario),
            "drive": kind,
            {"torque": "torques", "voltage": "voltages", "trajectory": "robot_trajectory"}[
                kind
            ]: texts,
            "bearing_friction_N_m_s_rad": self.bearing_friction,
            "initial_state": {
                "x_m": x0,
                "y_m": y0,
                "psi_rad": psi_0,
                "beta_rad": float(run.beta[0]),
                "theta_rad": float(run.theta[0]),
                "xdot_m_s": xd0,
                "ydot_m_s": yd0,
                "psidot_rad_s": psid0,
            },
        }
        summary = (
            f"{final_pose(run)}; beta={fmt(run.beta[-1])} rad, theta={fmt(run.theta[-1])} rad; "
            f"power balance error {run.checks['power_balance_error']:.2g}",
        )
        return run_result(self, run, inputs, summary=summary, extra={"checks": run.checks})


@dataclass(frozen=True)
class _Motion:
    """The x, y, psi texts of a prescribed motion (as :func:`trajectory` reads them)."""

    x: str
    y: str
    psi: str
