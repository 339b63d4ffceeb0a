"""The dynamics commands: ``simulate`` and ``equations`` (``docs/cli.md``).

Each handler translates its command line into a job (:class:`~mecanum.jobs.SimulateJob`,
:class:`~mecanum.jobs.EquationsJob`), runs it and writes what it returns. sympy (about a
second to import) is loaded by ``equations`` only; numba only by the compiled RK4 of
``simulate --method rk4``.
"""

from __future__ import annotations

import argparse
import sys

from mecanum.cli._common import (
    EXIT_OK,
    GRID,
    POSE,
    SOLVER,
    VELOCITY,
    Commands,
    Translation,
    UsageError,
    add_force,
    add_initial_pose,
    add_initial_velocity,
    add_out,
    add_robot,
    add_solver,
    add_times,
    add_wheel_speeds,
    flags,
    write_csv,
    wrote,
)

__all__ = ["add_parser", "run_equations", "run_simulate"]


def add_parser(commands: Commands) -> None:
    """Add ``simulate`` and ``equations``."""
    f = commands.add(
        "simulate",
        "drive with wheel torques or motor voltages, integrate the dynamics",
        "Give the torque on every wheel, or the voltage of every motor, as expressions in "
        "t; integrate the robot's dynamics (docs/theory/dynamics.md (D7)) with the no-slip "
        "roller constraints, and report the traction forces against the friction limit.",
    )
    add_robot(f)
    f.many(
        "--torques",
        metavar="E",
        help="torque [N·m] on each wheel 1..n, an expression in t (e.g. 1e-4, 1e-4*t)",
    )
    f.many(
        "--voltages",
        metavar="E",
        help="voltage [V] of each wheel's motor 1..n, an expression in t; needs [motor]",
    )
    add_times(f)
    add_initial_pose(f)
    add_initial_velocity(f)
    add_solver(f)
    f.one(
        "--mu",
        metavar="MU",
        help="friction coefficient between rollers and ground, > 0, for the slip check; "
        "default the robot file's friction_coefficient (none: no check)",
    )
    add_out(f)
    add_wheel_speeds(f)
    f.parser.set_defaults(handler=run_simulate)

    f = commands.add(
        "equations",
        "print the equations of motion, derived symbolically",
        "Derive the robot's equations of motion with Lagrange's method and multipliers "
        "(thesis §2.4, corrected: ERRATA D1-D4) and print them as Markdown or LaTeX.",
    )
    add_robot(f)
    f.one(
        "--format",
        default="markdown",
        choices=("markdown", "latex"),
        help="markdown (default: headings and $$...$$ maths) or latex (a document body)",
    )
    f.one("--out", metavar="FILE", help="write to FILE instead of printing")
    add_force(f)
    f.parser.set_defaults(handler=run_equations)


#: The flag of each field of the jobs.
_SIMULATE = {**flags("robot", "torques", "voltages", "mu"), **GRID, **SOLVER, **POSE, **VELOCITY}


def run_simulate(args: argparse.Namespace) -> int:
    """``mecanum simulate``: integrate the dynamics under wheel torques or motor voltages."""
    from mecanum.jobs import SimulateJob

    cli = Translation(args, _SIMULATE)
    fields = {**cli.integration(), **{k: cli.number(k) for k in (*POSE, *VELOCITY)}}
    mu = cli.number("mu")
    out = cli.out()
    robot = cli.robot()
    result = cli.run(
        lambda: SimulateJob(
            robot=robot,
            robot_source=args.robot,
            torques=None if args.torques is None else tuple(args.torques),
            voltages=None if args.voltages is None else tuple(args.voltages),
            mu=mu,
            **fields,
        )
    )
    write_csv(out, result, args)
    print(f"{wrote(out, result)}; {result.summary[0]}")
    for line in result.warnings:
        print(f"mecanum: warning: {line}", file=sys.stderr)
    return EXIT_OK


def run_equations(args: argparse.Namespace) -> int:
    """``mecanum equations``: print or write the symbolically derived equations of motion."""
    from mecanum.jobs import EquationsJob

    cli = Translation(args, flags("robot", "format"))
    out = cli.out(sidecar=False)
    robot = cli.robot()
    result = cli.run(lambda: EquationsJob(robot=robot, robot_source=args.robot, format=args.format))
    text = result.value
    if out is None:
        sys.stdout.write(text)
        return EXIT_OK
    from mecanum.io.atomic import atomic_write_text

    try:
        atomic_write_text(out, text)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    print(f"wrote {out} ({args.format}, {text.count(chr(10))} lines)")
    return EXIT_OK
