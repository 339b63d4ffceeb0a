"""The kinematic commands: ``forward``, ``inverse`` and ``layout`` (``docs/cli.md``).

Each handler translates its command line into a job (:class:`~mecanum.jobs.ForwardJob`,
:class:`~mecanum.jobs.InverseJob`, :class:`~mecanum.jobs.LayoutJob`), runs it and writes
what it returns.
"""

from __future__ import annotations

import argparse
import sys

from mecanum.cli._common import (
    EXIT_OK,
    GRID,
    POSE,
    SOLVER,
    Commands,
    Translation,
    add_initial_pose,
    add_out,
    add_robot,
    add_solver,
    add_times,
    add_wheel_speeds,
    flags,
    write_csv,
    wrote,
)

__all__ = ["add_parser", "run_forward", "run_inverse", "run_layout"]


def add_parser(commands: Commands) -> None:
    """Add ``forward``, ``inverse`` and ``layout``."""
    f = commands.add(
        "forward",
        "drive with known wheel rates, integrate the motion",
        "Give the rates of the known wheels as expressions in t; integrate the pose and "
        "the other wheels' angles (forward kinematics, thesis §2.2).",
    )
    add_robot(f)
    f.many(
        "--rates",
        required=True,
        metavar="E",
        help="rate [rad/s] of each known wheel, an expression in t (e.g. 0.5*t, sin(t))",
    )
    f.many(
        "--known",
        metavar="I",
        help="1-based numbers of the known wheels, one per --rates; default the first "
        "len(--rates) wheels",
    )
    add_times(f)
    add_initial_pose(f)
    add_solver(f)
    add_out(f)
    add_wheel_speeds(f)
    f.parser.set_defaults(handler=run_forward)

    f = commands.add(
        "inverse",
        "follow a trajectory, compute the wheel rates and angles",
        "Give the pose x(t), y(t), psi(t) of the centre of mass as expressions in t; "
        "compute the wheel rates (inverse kinematics) and integrate the wheel angles.",
    )
    add_robot(f)
    f.one("--x", required=True, metavar="E", help="x(t) [m], an expression in t")
    f.one("--y", required=True, metavar="E", help="y(t) [m], an expression in t")
    f.one("--psi", default="0", metavar="E", help="psi(t) [rad], an expression in t; default 0")
    add_times(f)
    add_solver(f)
    add_out(f)
    add_wheel_speeds(f)
    f.parser.set_defaults(handler=run_inverse)

    f = commands.add(
        "layout",
        "what a wheel layout can do: degrees of freedom, conditioning",
        "Describe the robot's kinematics in words: the motions its wheels control, the "
        "conditioning of the wheel Jacobian, uncontrolled motions and the compatibility "
        "relations among the wheel rates (docs/theory/kinematics.md (K10)).",
    )
    add_robot(f)
    f.switch("--json", help="print the report as JSON")
    f.parser.set_defaults(handler=run_layout)


#: The flag of each field of the jobs.
_FORWARD = {**flags("robot", "rates", "known"), **GRID, **SOLVER, **POSE}
_INVERSE = {**flags("robot", "x", "y", "psi"), **GRID, **SOLVER}


def _pose(cli: Translation) -> dict:
    return {k: cli.number(k) for k in ("x0", "y0", "psi0")}


def run_forward(args: argparse.Namespace) -> int:
    """``mecanum forward``: integrate the motion driven by the known wheels' rates."""
    from mecanum.jobs import ForwardJob

    cli = Translation(args, _FORWARD)
    fields = {**cli.integration(), **_pose(cli)}
    out = cli.out()
    robot = cli.robot()
    known = cli.wheels("known")
    result = cli.run(
        lambda: ForwardJob(
            robot=robot, robot_source=args.robot, rates=tuple(args.rates), known=known, **fields
        )
    )
    write_csv(out, result, args)
    print(f"{wrote(out, result)}; {result.summary[0]}")
    for line in result.warnings:
        print(f"mecanum: warning: {line}", file=sys.stderr)
    return EXIT_OK


def run_inverse(args: argparse.Namespace) -> int:
    """``mecanum inverse``: wheel rates and angles that follow a trajectory."""
    from mecanum.jobs import InverseJob

    cli = Translation(args, _INVERSE)
    fields = cli.integration()
    out = cli.out()
    robot = cli.robot()
    result = cli.run(
        lambda: InverseJob(
            robot=robot, robot_source=args.robot, x=args.x, y=args.y, psi=args.psi, **fields
        )
    )
    write_csv(out, result, args)
    print(f"{wrote(out, result)}; {result.summary[0]}")
    return EXIT_OK


def run_layout(args: argparse.Namespace) -> int:
    """``mecanum layout``: what the wheel layout can do, in words or as JSON."""
    from mecanum.jobs import LayoutJob

    cli = Translation(args, flags("robot"))
    robot = cli.robot()
    result = cli.run(lambda: LayoutJob(robot=robot, robot_source=args.robot))
    if not args.json:
        print(result.summary[0])
        return EXIT_OK
    import json

    from mecanum.jobs.kinematic import layout_data

    print(json.dumps(layout_data(result), indent=2, ensure_ascii=False, allow_nan=False))
    return EXIT_OK
