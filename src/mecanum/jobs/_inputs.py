"""The input checks several jobs share, each written once: grid, integrator, wheels, motors.

Every check returns :class:`~mecanum.jobs.base.Problem` objects naming the job fields
(``{t_end}``, ``{step}``, ...), so that each front end renders them in its own words. The
library is imported inside the checks, on use: importing the job layer stays light.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

from mecanum.errors import InputError
from mecanum.jobs.base import Job, Problem, literal

if TYPE_CHECKING:
    from mecanum.geometry import RobotSpec

__all__ = [
    "MIN_RTOL",
    "Integrated",
    "RobotJob",
    "Timed",
    "expression_problems",
    "friction_problems",
    "known_wheel_problems",
    "lines",
    "mass_problems",
    "missing_motors",
    "motor_problem",
    "nonfinite_problems",
    "too_many_rows",
    "wheel_count_problem",
]

#: The smallest rtol: scipy's solve_ivp raises smaller values to 100 machine epsilons.
MIN_RTOL = 100 * sys.float_info.epsilon
#: Marks where a library message names the expression being checked.
_MARK = "\ue000"


def lines(exc: BaseException) -> list[str]:
    """The problems of an exception, one line each."""
    problems = getattr(exc, "problems", None)
    if problems:
        return [str(p) for p in problems]
    return str(exc).splitlines() or [type(exc).__name__]


def nonfinite_problems(job: Job) -> list[Problem]:
    """A problem for every float field of ``job`` that is NaN or infinite.

    The unit of a field is its ``unit`` metadata (``dataclasses.field(metadata=...)``),
    shown as `` [s]``; a tuple of floats is checked element by element. (The command
    line refuses such numbers as it parses them, with the same words.)
    """
    found = []
    for f in fields(job):
        value = getattr(job, f.name)
        unit = f.metadata.get("unit")
        where = f" [{unit}]" if unit else ""
        if isinstance(value, float) and not math.isfinite(value):
            found.append(
                Problem.about(
                    f"{{{f.name}}} must be a finite number{where}, got '{{{f.name}!v}}'", job
                )
            )
        elif isinstance(value, tuple):
            found += [
                Problem(f"{{{f.name}}} must be a finite number{where}, got {v!r}", (f.name,))
                for v in value
                if isinstance(v, float) and not math.isfinite(v)
            ]
    return found


def finite(*values: Any) -> bool:
    """Whether every value is a finite float (None is not)."""
    return all(isinstance(v, int | float) and math.isfinite(v) for v in values)


def too_many_rows(ratio: float) -> bool:
    """Whether a grid of (t_end − t_start)/dt = ``ratio`` has more rows than a run may write."""
    from mecanum.simulate import MAX_OUTPUT_ROWS

    # Same count as mecanum.simulate.output_times: k + 1 grid rows, plus t_end if off-grid.
    return not math.isfinite(ratio) or math.floor(ratio * (1 + 1e-12)) + 2 > MAX_OUTPUT_ROWS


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
            found.append(
                Problem.about(
                    f"{{t_end}}, {{t_start}}, {{dt}}: (t_end - t_start)/dt = {ratio:.4g} would "
                    f"give more than {MAX_OUTPUT_ROWS:,} rows; choose a larger {{dt}}"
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


# -- expressions ------------------------------------------------------------------------------


def expression_problems(text: str, placeholder: str) -> list[Problem]:
    """The problems of an expression text, named ``placeholder`` (e.g. ``"{rates}[2]"``)."""
    from mecanum.expressions import parse_expression

    try:
        parse_expression(text, name=_MARK)
    except InputError as exc:
        name = placeholder[1 : placeholder.index("}")]
        return [Problem(literal(line).replace(_MARK, placeholder), (name,)) for line in lines(exc)]
    return []


def parse(text: str, name: str):
    """The expression ``text``, named ``name`` in the messages of later evaluations."""
    from mecanum.expressions import parse_expression

    return parse_expression(text, name=name)


# -- the robot --------------------------------------------------------------------------------


def missing_motors(robot) -> list[str]:
    """``"i (name)"`` of every wheel without a motor (1-based)."""
    return [f"{i + 1} ({w.name})" for i, w in enumerate(robot.wheels) if robot.motor_of(i) is None]


def motor_problem(robot, lead: str, remedy: str, *, reason: str = "") -> Problem | None:
    """The one message of a drive or limit that needs a motor on every wheel; None if it has.

    ``lead`` says what needs the motors (``"{voltages}"``), ``reason`` why (optional),
    ``remedy`` the other choice (``"drive with {torques}"``); all three are Problem texts.
    """
    missing = [] if robot is None else missing_motors(robot)
    if not missing:
        return None
    return Problem.about(
        f"{lead}: robot {literal(repr(robot.name))} has no motor for wheel(s) "
        f"{literal(', '.join(missing))}: {reason}add [motor] (or [wheels.motor]) to the robot "
        f"file (docs/formats.md), or {remedy}"
    )


def wheel_count_problem(robot, flag: str, n: int, whose: str = "wheel") -> Problem | None:
    """One expression per wheel: ``{flag} gives n expression(s) but robot ... has N wheels``."""
    if robot is None or n == robot.n_wheels:
        return None
    return Problem.about(
        f"{{{flag}}} gives {n} expression(s) but robot {literal(repr(robot.name))} has "
        f"{robot.n_wheels} wheels; give one per {whose}, in the order 1..{robot.n_wheels}"
    )


def mass_problems(robot, robot_source: str | None) -> list[Problem]:
    """That dynamics cannot run without [body], in the library's words, after the robot."""
    from mecanum.dynamics.reduced import MassProperties

    if robot is None:
        return []
    try:
        MassProperties.of(robot)
    except InputError as exc:
        where = f"{{robot}} {literal(robot_source)}: " if robot_source else ""
        return [Problem(where + literal(line), ("robot",) if where else ()) for line in lines(exc)]
    return []


def friction_problems(job: Job, robot, mu: float | None) -> tuple[list[Problem], Any]:
    """(problems, (μ, its source) or None) of the ``mu`` field or the robot file's μ.

    The source is ``"--mu"`` when μ is given (the sidecar's ``friction_source`` names a
    given coefficient by the command line's flag, ``docs/formats.md``) and ``"robot"``
    when it comes from the robot file. With a [body], the static normal loads are checked.
    """
    if mu is not None and not finite(mu):
        return [], None
    if mu is not None and not mu > 0:
        return [Problem.about("{mu} must be > 0 (the friction coefficient), got {mu!v}", job)], None
    if robot is None:
        return [], None
    if mu is not None:
        chosen = (mu, "--mu")
    elif robot.friction_coefficient is not None:
        chosen = (robot.friction_coefficient, "robot")
    else:
        return [], None
    if robot.body is not None:
        from mecanum.dynamics.traction import static_normal_loads

        try:
            static_normal_loads(robot)
        except InputError as exc:
            return [Problem(literal(line)) for line in lines(exc)], None
    return [], chosen


def known_wheel_problems(robot, known: tuple[int, ...], n_rates: int) -> list[Problem]:
    """The problems of 1-based known wheels against the robot (None: not checked) and the
    number of rates."""
    found = []
    for w in known if robot is not None else ():
        if not 1 <= w <= robot.n_wheels:
            found.append(
                Problem.about(
                    f"{{known}}: wheel {w} does not exist; robot {literal(repr(robot.name))} "
                    f"has wheels 1..{robot.n_wheels}"
                )
            )
    found += repeat_problems(known)
    if len(known) != n_rates:
        found.append(rate_count_problem(n_rates, len(known)))
    return found


def repeat_problems(known: tuple[int, ...]) -> list[Problem]:
    """``{known}: wheel w is given k times`` for every wheel named more than once."""
    return [
        Problem.about(f"{{known}}: wheel {w} is given {known.count(w)} times")
        for w in sorted({w for w in known if known.count(w) > 1})
    ]


def rate_count_problem(n_rates: int, n_known: int) -> Problem:
    """One rate per known wheel."""
    return Problem.about(
        f"{{rates}} gives {n_rates} expression(s) but {{known}} names {n_known} wheel(s); "
        "give one rate per known wheel"
    )
