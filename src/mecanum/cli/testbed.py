"""The ``testbed`` command: a run of the roller-level MuJoCo testbed as a measured-run CSV.

``docs/testbed.md`` describes the model; the CSV it writes is the measured-run schema of
``docs/formats.md``, so that ``mecanum verify`` and ``mecanum mounting`` read it like a
real robot's log.
"""

from __future__ import annotations

import argparse

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_force,
    add_initial_pose,
    add_robot,
    base_sidecar,
    expression,
    fmt,
    initial_pose,
    load_robot,
    number,
    out_path,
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
    problems: list[str] = []
    out = out_path(args.out, "--out", problems, force=args.force)
    xml_out = None
    if args.mjcf:
        xml_out = out_path(args.mjcf, "--mjcf", problems, force=args.force, sidecar=False)
    robot = load_robot(args.robot, problems)
    if (args.rates is None) == (args.torques is None):
        problems.append("give either --rates or --torques (one expression per wheel)")
    flag, texts = ("--rates", args.rates) if args.rates is not None else ("--torques", args.torques)
    commands = []
    if texts is not None:
        if robot is not None and len(texts) != robot.n_wheels:
            problems.append(
                f"{flag} needs {robot.n_wheels} expressions, one per wheel, got {len(texts)}"
            )
        commands = [expression(text, f"{flag} #{i + 1}", problems) for i, text in enumerate(texts)]
    rollers = number(args.rollers, "--rollers", problems)
    if rollers is not None and not (rollers == int(rollers) and rollers >= 1):
        problems.append(f"--rollers must be a whole number >= 1, got {args.rollers}")
    mu = number(args.mu, "--mu", problems)
    if mu is not None and not mu > 0:
        problems.append(f"--mu must be > 0, got {args.mu}")
    t_end = number(args.t_end, "--t-end", problems, " [s]")
    dt = number(args.dt, "--dt", problems, " [s]")
    if t_end is not None and not t_end > 0:
        problems.append(f"--t-end must be > 0, got {args.t_end}")
    if dt is not None and not dt > 0:
        problems.append(f"--dt must be > 0, got {args.dt}")
    pose0 = initial_pose(args, problems)
    if problems:
        raise UsageError(problems=problems)

    from mecanum.errors import InputError
    from mecanum.verify.testbed import Testbed, TestbedSettings

    try:
        settings = TestbedSettings(friction=mu)
        bed = Testbed(
            robot,
            rollers=int(rollers),
            drive="rate" if flag == "--rates" else "torque",
            settings=settings,
        )
    except ImportError as exc:
        raise UsageError(f"testbed: {exc}") from None
    except InputError as exc:
        raise UsageError(problems=[f"testbed: {line}" for line in str(exc).splitlines()]) from None
    run = bed.run(commands, t_end=t_end, dt=dt, pose0=pose0)

    columns = run.columns()
    torque = run.meta.get("torque_Nm")
    if torque is not None:
        for i in range(run.n_wheels):
            columns[f"M{i + 1}_Nm"] = torque[:, i]
    sidecar = {
        **base_sidecar(args, robot),
        "kind": "measured run",
        "source": run.source,
        "n_wheels": run.n_wheels,
        "testbed": {
            "rollers": int(rollers),
            "drive": bed.drive,
            flag.removeprefix("--"): list(texts),
            "initial_pose": pose0,
            "settings": {k: v for k, v in run.meta.items() if k != "torque_Nm"},
        },
    }
    if xml_out is not None:
        from mecanum.io.atomic import atomic_write_text

        atomic_write_text(xml_out, bed.xml)
    write_csv(out, columns, sidecar)
    end = run.pose[-1]
    print(
        f"wrote {out}: {run.t.size} samples, {run.source}; final pose x = {fmt(end[0])} m, "
        f"y = {fmt(end[1])} m, psi = {fmt(end[2])} rad"
    )
    return EXIT_OK
