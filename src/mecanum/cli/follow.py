"""The ``follow`` command: a plan followed closed loop, or a trailer steered along a path.

Flags become a :class:`mecanum.jobs.FollowJob`; the CSV is the tracking error over time
(``docs/formats.md``), the sidecar the plant, the controller and the figures.
"""

from __future__ import annotations

import argparse

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    Translation,
    add_out,
    add_robot,
    flags,
    write_csv,
)

__all__ = ["add_parser", "run_follow"]

_NUMBERS = (
    "t_end",
    "rate",
    "step",
    "settle",
    "mass_error",
    "radius_error",
    "motor_error",
    "resistance_error",
    "seed",
    "mu",
    "damping",
    "max_voltage",
)


def add_parser(commands: Commands) -> None:
    """Add ``follow``."""
    f = commands.add(
        "follow",
        "follow a planned trajectory closed loop, or steer a trailer along a path",
        "Follow a planned trajectory (the contract CSV of `mecanum plan` or `mecanum allocate`) "
        "with the holonomic tracking controller — the plan's voltages as feedforward, PD "
        "feedback on pose and twist, saturation-aware — at a control rate, on a plant that "
        "differs from the robot file (mass, wheel radius, motor constants), with sensor noise "
        "and wheel slip where traction runs out, or on the MuJoCo roller testbed; or, with "
        "--trailer, derive the robot motion that puts a trailer's axle on a path (forwards or "
        "reversing), refuse it where it would jackknife or exceed the motors, and steer the "
        "axle along it closed loop (docs/theory/following.md).",
    )
    add_robot(f)
    f.one("--plan", metavar="F.csv", help="the planned trajectory (contract CSV) to follow")
    f.one("--trailer", metavar="T.toml", help="trailer file: steer its axle along a path")
    f.one("--axle-x", metavar="E", help="with --trailer: axle x(t) [m]")
    f.one("--axle-y", metavar="E", help="with --trailer: axle y(t) [m]")
    f.one("--t-end", metavar="T", help="with --trailer: end of the path [s]")
    f.switch("--reverse", help="with --trailer: push the trailer backwards along the path")
    f.one(
        "--heading",
        default="aligned",
        metavar="H",
        help="with --trailer: the robot's heading, aligned (with the trailer) or fixed",
    )
    f.one(
        "--model",
        metavar="M",
        help="plant: dynamic (default) or testbed with --plan; dynamic or kinematic with --trailer",
    )
    f.one("--rate", default="50", metavar="HZ", help="control rate [Hz]; default 50")
    f.one("--step", metavar="S", help="RK4 step between ticks [s]; default 0.001 (0.01 trailer)")
    f.one("--settle", default="0.5", metavar="S", help="run on after the plan [s]; default 0.5")
    f.one("--mass-error", default="1", metavar="F", help="plant mass / robot file's; default 1")
    f.one("--radius-error", default="1", metavar="F", help="plant wheel radius factor")
    f.one("--motor-error", default="1", metavar="F", help="plant k_t and k_e factor")
    f.one("--resistance-error", default="1", metavar="F", help="plant R_a factor")
    f.switch("--no-noise", help="measure pose and twist exactly (default: seeded noise)")
    f.one("--seed", default="0", metavar="N", help="noise seed; default 0")
    f.one("--mu", metavar="MU", help="plant friction coefficient; default the robot file's")
    f.switch("--no-slip", help="wheels never slip (rigid rolling)")
    f.many(
        "--frequency",
        metavar="WN",
        help="controller natural frequencies of x, y, psi [rad/s]; default 9 9 12",
    )
    f.one("--damping", default="1", metavar="Z", help="controller damping ratio; default 1")
    f.one("--max-voltage", metavar="V", help="controller voltage limit [V]")
    f.one(
        "--feedforward",
        default="auto",
        metavar="FF",
        help="auto (the plan's voltages, else inverse dynamics), plan, inverse-dynamics, none",
    )
    add_out(f, help="tracking CSV")
    f.parser.set_defaults(handler=run_follow)


def run_follow(args: argparse.Namespace) -> int:
    """``mecanum follow``: run the closed loop and write the tracking error."""
    from mecanum.jobs import FollowJob

    names = flags(
        "robot",
        "plan",
        "trailer",
        "axle_x",
        "axle_y",
        "heading",
        "model",
        "frequency",
        "feedforward",
        "reverse",
        *_NUMBERS,
        noise="--no-noise",
        slip="--no-slip",
    )
    cli = Translation(args, names)
    out = cli.out()
    robot = cli.robot()
    trailer = cli.trailer() if args.trailer is not None else None
    values = {k: cli.number(k) for k in _NUMBERS}
    result = cli.run(
        lambda: FollowJob(
            robot=robot,
            robot_source=args.robot,
            plan=args.plan,
            trailer=trailer,
            trailer_source=args.trailer or "",
            axle_x=args.axle_x,
            axle_y=args.axle_y,
            reverse=bool(args.reverse),
            heading=args.heading,
            model=args.model,
            noise=not args.no_noise,
            slip=not args.no_slip,
            frequency=cli.numbers("frequency"),
            feedforward=args.feedforward,
            **{
                k: v
                for k, v in values.items()
                if v is not None or k in ("t_end", "step", "mu", "max_voltage")
            },
        )
    )
    write_csv(out, result, args)
    print(f"wrote {out}: {result.summary[0]}")
    return EXIT_OK
