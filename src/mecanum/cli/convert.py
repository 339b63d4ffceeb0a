"""The converter commands: ``export`` (a robot for another tool) and ``import`` (a URDF).

Each handler translates its command line into a job (:class:`~mecanum.jobs.ExportJob`,
:class:`~mecanum.jobs.ImportJob`), runs it and writes the text it returns: to ``--out``
atomically, or (``export`` without ``--out``) to standard output.
"""

from __future__ import annotations

import argparse
import sys

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    Translation,
    UsageError,
    add_force,
    add_robot,
    flags,
    out_path,
)

__all__ = ["add_parser", "run_export", "run_import"]

_TARGETS = ("wpilib", "roadrunner", "ros2-mecanum", "ros2-omni", "urdf")


def add_parser(commands: Commands) -> None:
    """Add ``export`` and ``import``."""
    f = commands.add(
        "export",
        "write a robot for WPILib, Road Runner, ROS 2 or as a URDF",
        "Write the robot's kinematics (and, with motors, its feedforward) in another tool's "
        "format: WPILib constants (Python or Java), Road Runner 1.0 MecanumDrive.Params, "
        "ros2_controllers mecanum_drive_controller or omni_wheel_drive_controller YAML, or a "
        "URDF of the chassis, wheel joints and rollers. A robot the tool cannot represent is "
        "refused with every reason (docs/conventions.md, 'Converting to other tools').",
    )
    f.one("--to", required=True, choices=_TARGETS, help="the target tool")
    add_robot(f)
    f.one("--out", metavar="F", help="output file; default standard output")
    add_force(f)
    f.one("--lang", default="python", choices=("python", "java"),
          help="wpilib: the language of the constants; default python")  # fmt: skip
    f.one("--counts-per-rev", metavar="N",
          help="roadrunner: drive-encoder ticks per motor revolution (required)")  # fmt: skip
    f.one("--units", default="in", choices=("in", "m", "mm", "cm"),
          help="roadrunner: the length unit of the parameters; default in")  # fmt: skip
    f.many("--base-frame", metavar="X Y THETA",
           help="ros2-mecanum: the pose of the ROS base frame in the body frame, from the "
           "centre of mass G [m m rad]; default 0 0 0 (base frame at G)")  # fmt: skip
    f.parser.set_defaults(handler=run_export)

    f = commands.add(
        "import",
        "read a URDF (or an exported parameter file) into a robot file",
        "Read the wheel joints of a URDF (continuous joints with a horizontal axis), their "
        "radii, roller angles (from the roller joints on each wheel) and the links' inertials "
        "into a mecanum robot file (docs/formats.md); or read back the kinematics of WPILib "
        "constants, Road Runner parameters or ros2_controllers YAML.",
    )
    f.many("--from", required=True, dest="source", metavar="FORMAT FILE",
           help="the format (urdf, wpilib, roadrunner, ros2-mecanum, ros2-omni) and the "
           "file")  # fmt: skip
    f.one("--counts-per-rev", metavar="N",
          help="roadrunner: drive-encoder ticks per motor revolution (required)")  # fmt: skip
    f.one("--units", default="in", choices=("in", "m", "mm", "cm"),
          help="roadrunner: the length unit of the parameters; default in")  # fmt: skip
    f.one("--out", required=True, metavar="F.toml", help="the robot file to write")
    add_force(f)
    f.many("--roller-angles", metavar="DEG",
           help="roller angle of each wheel [deg], in wheel order, for a URDF without roller "
           "joints")  # fmt: skip
    f.one("--wheel-radius", metavar="R",
          help="wheel radius [m] for wheel links without a cylinder or sphere")  # fmt: skip
    f.one("--motor", metavar="PRESET", help="a motor preset for [motor] (e.g. neo)")
    f.one(
        "--gear-ratio",
        metavar="N",
        help="the motor's gear ratio (with --motor; roadrunner: motor turns per wheel turn)",
    )
    f.one("--name", metavar="NAME", help="the robot's name; default the URDF's")
    f.parser.set_defaults(handler=run_import)


_EXPORT = flags("robot", "target", "counts_per_rev", "units", "base_frame", target="--to",
                language="--lang")  # fmt: skip
_IMPORT = flags("roller_angles", "wheel_radius", "motor", "gear_ratio", "name",
                "counts_per_rev", "units", fmt="--from", source="--from")  # fmt: skip


def _write(path, text: str, flag: str) -> None:
    from mecanum.io.atomic import atomic_write_text

    try:
        atomic_write_text(path, text)
    except OSError as exc:
        raise UsageError(f"{flag} {path}: cannot write: {exc.strerror or exc}") from exc


def run_export(args: argparse.Namespace) -> int:
    """``mecanum export``: the robot in the target tool's format."""
    from mecanum.jobs import ExportJob

    cli = Translation(args, _EXPORT)
    out = None
    if args.out is not None and args.out != "-":
        out = out_path(args.out, "--out", cli.problems, force=args.force, sidecar=False)
        if out is None:
            cli.unreadable("out")
    counts = cli.number("counts_per_rev")
    base = cli.numbers("base_frame", " [m m rad]")
    if base is not None and len(base) != 3:
        cli.problems.append(f"--base-frame takes 3 values X Y THETA, got {len(base)}")
        cli.unreadable("base_frame")
        base = None
    robot = cli.robot()
    result = cli.run(lambda: ExportJob(
        robot=robot, robot_source=args.robot, target=args.to, language=args.lang,
        counts_per_rev=counts, units=args.units,
        base_frame=(0.0, 0.0, 0.0) if base is None else base))  # fmt: skip
    if out is None:
        sys.stdout.write(result.value)
        return EXIT_OK
    _write(out, result.value, "--out")
    print(f"wrote {out}: {result.summary[0]}")
    return EXIT_OK


def run_import(args: argparse.Namespace) -> int:
    """``mecanum import``: a URDF's wheel joints (or an exported parameter file) as a robot."""
    from mecanum.jobs import ImportJob

    cli = Translation(args, _IMPORT)
    fmt, source = "urdf", ""
    if len(args.source) != 2:
        cli.problems.append(f"--from takes 2 values, FORMAT FILE (e.g. --from urdf robot.urdf); "
                            f"got {len(args.source)}")  # fmt: skip
        cli.unreadable("fmt")
    else:
        fmt, source = args.source
        from pathlib import Path

        if not Path(source).is_file():
            cli.problems.append(f"--from {fmt} {source}: no such file")
    out = out_path(args.out, "--out", cli.problems, force=args.force, sidecar=False)
    counts = cli.number("counts_per_rev")
    angles = cli.numbers("roller_angles", " [deg]")
    radius = cli.number("wheel_radius", " [m]")
    ratio = cli.number("gear_ratio")
    result = cli.run(lambda: ImportJob(
        source=source, fmt=fmt, counts_per_rev=counts, units=args.units, roller_angles=angles,
        wheel_radius=radius, motor=args.motor, gear_ratio=ratio, name=args.name))  # fmt: skip
    for line in result.warnings:
        print(f"mecanum: warning: {line}", file=sys.stderr)
    _write(out, result.files["robot"].decode("utf-8"), "--out")
    print(f"wrote {out}: {result.summary[0]}")
    return EXIT_OK
