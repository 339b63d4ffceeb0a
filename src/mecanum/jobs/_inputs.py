"""The input checks several jobs share, each written once: expressions, wheels, motors.

Every check returns :class:`~mecanum.jobs.base.Problem` objects naming the job fields
(``{t_end}``, ``{step}``, ...), so that each front end renders them in its own words. The
library is imported inside the checks, on use: importing the job layer stays light.
"""

from __future__ import annotations

import math
import sys
from dataclasses import fields
from typing import Any

from mecanum.errors import InputError
from mecanum.jobs.base import Job, Problem, literal

__all__ = [
    "MIN_RTOL",
    "expression_problems",
    "finite",
    "friction_problems",
    "known_wheel_problems",
    "lines",
    "mass_problems",
    "missing_motors",
    "motor_problem",
    "nonfinite_problems",
    "parse",
    "rate_count_problem",
    "repeat_problems",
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


def motor_problem(
    robot, lead: str, remedy: str, *, reason: str = "", job: Job | None = None
) -> Problem | None:
    """The one message of a drive or limit that needs a motor on every wheel; None if it has.

    ``lead`` says what needs the motors (``"{voltages}"``), ``reason`` why (optional),
    ``remedy`` the other choice (``"drive with {torques}"``); all three are Problem texts,
    whose ``{field!v}`` values are ``job``'s. Every "no motor" message of the jobs is this
    one: simulate and towing voltages, the allocation's objectives and limits.
    """
    missing = [] if robot is None else missing_motors(robot)
    if not missing:
        return None
    return Problem.about(
        f"{lead}: robot {literal(repr(robot.name))} has no motor for wheel(s) "
        f"{literal(', '.join(missing))}: {reason}add [motor] (or [wheels.motor]) to the robot "
        f"file (docs/formats.md), or {remedy}",
        job,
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
