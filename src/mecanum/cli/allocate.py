"""The ``allocate`` command: wheel torques and motor voltages for a trajectory, within limits.

The trajectory x(t), y(t), ψ(t) fixes the force and moment the wheels must supply; the
library (:mod:`mecanum.allocation`, ``docs/theory/allocation.md``) splits it among the
wheels at least cost, within the motors' limits where it can and least-violating where
it cannot. This module translates the command line into an
:class:`~mecanum.jobs.AllocateJob` (which checks the inputs, builds the limits, calls the
library and, with ``--scale-to-limits``, slows the trajectory down) and writes the CSV, its
sidecar and a short summary. An infeasible trajectory is a result, not an error: exit 0
with the report.
"""

from __future__ import annotations

import argparse

from mecanum.cli._common import (
    EXIT_OK,
    GRID,
    Commands,
    Translation,
    add_out,
    add_robot,
    add_times,
    add_wheel_speeds,
    flags,
    write_csv,
    wrote,
)
from mecanum.jobs.allocation import LIMIT_FIELDS, OBJECTIVES

__all__ = ["OBJECTIVES", "add_parser", "run_allocate"]

#: The flag of each field of the job.
_NAMES = {
    **flags(
        "robot",
        "x",
        "y",
        "psi",
        "objective",
        "max_voltage",
        "max_current",
        "max_wheel_speed",
        "mu",
        "scale_to_limits",
        "closed_loop",
        limits="--no-limits",
    ),
    **GRID,
}


def add_parser(commands: Commands) -> None:
    """Add ``allocate``."""
    f = commands.add(
        "allocate",
        "wheel torques and motor voltages for a trajectory, within the motors' limits",
        "Give the pose x(t), y(t), psi(t) of the centre of mass as expressions in t; compute "
        "the wheel torques, motor voltages and currents that drive it at least cost "
        "(docs/theory/allocation.md (A4)-(A13)), check them against the motors' limits, and "
        "compare with other splits of the same forces.",
    )
    add_robot(f)
    f.one("--x", required=True, metavar="E", help="x(t) [m], an expression in t")
    f.one("--y", required=True, metavar="E", help="y(t) [m], an expression in t")
    f.one("--psi", default="0", metavar="E", help="psi(t) [rad], an expression in t; default 0")
    add_times(f)
    f.one(
        "--objective",
        default="torque",
        choices=OBJECTIVES,
        help="torque: min sum of M^2 (the thesis'; default); voltage: min sum of U^2; "
        "power: min electrical power sum of U*I",
    )
    f.one(
        "--max-voltage",
        metavar="V",
        help="|U| limit of every motor [V]; default each motor's nominal_voltage_V",
    )
    f.one(
        "--max-current",
        metavar="A",
        help="|I| limit of every motor [A]; default each motor's max_current_A (none if absent)",
    )
    f.one(
        "--max-wheel-speed",
        metavar="RAD_S",
        help="|wheel rate| limit [rad/s], checked, not allocated; default each motor's "
        "max_speed_rad_s / gear_ratio (none if absent)",
    )
    f.one(
        "--mu",
        metavar="MU",
        help="friction coefficient, > 0: keep every traction force within mu*N_i; default the "
        "robot file's friction_coefficient (none: no traction limit)",
    )
    f.switch("--no-limits", help="allocate without limits: the unbounded optimum")
    f.switch(
        "--scale-to-limits",
        help="slow the trajectory down by the smallest factor k that meets the limits and "
        "write that: k*(t_end - t_start) s at the same --dt",
    )
    f.switch(
        "--closed-loop",
        help="feed the allocated inputs back through the forward dynamics and report the "
        "tracking error",
    )
    add_out(f)
    add_wheel_speeds(f)
    f.parser.set_defaults(handler=run_allocate)


def run_allocate(args: argparse.Namespace) -> int:
    """``mecanum allocate``: torques, voltages and currents along a trajectory, checked."""
    from mecanum.jobs import AllocateJob

    cli = Translation(args, _NAMES)
    fields = cli.grid()
    limits = {name: cli.number(name, f" [{unit}]") for _, name, unit, _ in LIMIT_FIELDS}
    mu = cli.number("mu")
    out = cli.out()
    robot = cli.robot()
    result = cli.run(
        lambda: AllocateJob(
            robot=robot,
            robot_source=args.robot,
            x=args.x,
            y=args.y,
            psi=args.psi,
            objective=args.objective,
            mu=mu,
            limits=not args.no_limits,
            scale_to_limits=args.scale_to_limits,
            closed_loop=args.closed_loop,
            **limits,
            **fields,
        )
    )
    write_csv(out, result, args)
    for line in result.summary:
        print(line)
    print(wrote(out, result))
    return EXIT_OK
