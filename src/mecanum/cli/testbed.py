"""The ``testbed`` command: a run of the roller-level MuJoCo testbed as a measured-run CSV.

``docs/testbed.md`` describes the model; the CSV it writes is the measured-run schema of
``docs/formats.md``, so that ``mecanum verify`` and ``mecanum mounting`` read it like a
real robot's log.
"""

from __future__ import annotations

import argparse

from mecanum.cli._common import (
    EXIT_OK,
    POSE,
    Commands,
    Translation,
    add_force,
    add_initial_pose,
    add_robot,
    flags,
    write_csv,
)

__all__ = ["add_parser", "run_testbed"]


def add_parser(commands: Commands) -> None:
    """Add ``testbed``."""
    f = commands.add(
        "testbed",
        "drive the roller-level MuJoCo testbed and record a measured run",
        "Build the robot's roller-level MuJoCo model (K passive rollers per wheel at the "
        "wheel's roller angle), drive it with wheel-rate or torque commands and write what "
        "its encoders and a motion-capture system record, as a measured-run CSV "
        "(docs/testbed.md, docs/formats.md). Needs mecanum[mujoco].",
    )
    add_robot(f)
    f.many(
        "--rates", metavar="E", help="wheel-rate commands [rad/s], one expression in t per wheel"
    )
    f.many("--torques", metavar="E", help="wheel torques [N·m], one expression in t per wheel")
    f.one("--rollers", default="8", metavar="K", help="passive rollers per wheel; default 8")
    f.one("--mu", metavar="MU", help="roller-floor friction; default the robot's, else 1")
    f.one("--t-end", required=True, metavar="T", help="duration [s]")
    f.one(
        "--dt",
        required=True,
        metavar="DT",
        help="sample interval [s], a whole number of 1 ms physics steps",
    )
    add_initial_pose(f)
    f.one("--out", required=True, metavar="F.csv", help="measured-run CSV; sidecar F.csv.json")
    f.one("--mjcf", metavar="F.xml", help="also write the generated MJCF model")
    add_force(f)
    f.parser.set_defaults(handler=run_testbed)


def run_testbed(args: argparse.Namespace) -> int:
    """``mecanum testbed``: run the testbed and write the measured run."""
    from mecanum.jobs import TestbedJob

    cli = Translation(
        args, {**flags("robot", "rates", "torques", "rollers", "mu", "t_end", "dt"), **POSE}
    )
    out = cli.out()
    xml_out = cli.out(flag="--mjcf", sidecar=False) if args.mjcf else None
    robot = cli.robot()
    rollers = cli.number("rollers")
    mu = cli.number("mu")
    t_end = cli.number("t_end", " [s]")
    dt = cli.number("dt", " [s]")
    pose = {k: cli.number(k) for k in POSE}
    result = cli.run(
        lambda: TestbedJob(
            robot=robot,
            robot_source=args.robot,
            rates=None if args.rates is None else tuple(args.rates),
            torques=None if args.torques is None else tuple(args.torques),
            rollers=rollers,
            mu=mu,
            t_end=t_end,
            dt=dt,
            **pose,
        )
    )
    if xml_out is not None:
        from mecanum.io.atomic import atomic_write_bytes

        atomic_write_bytes(xml_out, result.files["model.xml"])
    write_csv(out, result, args)
    print(f"wrote {out}: {result.summary[0]}")
    return EXIT_OK
