"""The ``odometry`` command: dead reckoning and estimation over an encoder log (``docs/cli.md``)."""

from __future__ import annotations

import argparse
import sys

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    Translation,
    add_bag_flags,
    add_out,
    add_robot,
    flags,
    load_log,
    write_csv,
    wrote,
)

__all__ = ["add_parser", "run_odometry"]

_FLAGS = flags(
    "robot", "log", "fixes", "x0", "y0", "psi0", "state_std", "fix_std", "gate",
    "encoder_std", "gyro_std", "process_std",
)  # fmt: skip


def add_parser(commands: Commands) -> None:
    """Add ``odometry``."""
    f = commands.add(
        "odometry",
        "dead reckoning (and estimation with fixes) from an encoder log",
        "The pose of the robot along an encoder log without ground truth: the wheels' "
        "angles (least squares over all wheels, exact SE(2) steps), the heading from a gyro "
        "when the log has one (a gyro_psi_rad column, or the IMU yaw rate integrated), "
        "wheels that slip detected and left out, and absolute fixes (--fixes) fused as "
        "they arrive, late ones included (docs/theory/estimation.md). The log is a "
        "measured-run CSV or a ROS 2 bag (docs/formats.md).",
    )
    add_robot(f)
    f.one("--log", required=True, metavar="FILE", help="measured-run CSV or ROS 2 bag")
    add_bag_flags(
        f,
        pose_help="bags: the ground truth (for the errors), a nav_msgs/Odometry or "
        "geometry_msgs/PoseStamped topic, /tf, or none",
    )
    f.one(
        "--fixes",
        metavar="F.csv",
        help="absolute fixes: t_s, x_m, y_m, psi_rad [, t_received_s] [, std_x_m, std_y_m, "
        "std_psi_rad] (docs/formats.md)",
    )
    f.one("--x0", metavar="X0", help="start x [m]; default the log's ground truth, else 0")
    f.one("--y0", metavar="Y0", help="start y [m]; default the log's ground truth, else 0")
    f.one("--psi0", metavar="PSI0", help="start heading [rad]; default the log's, else 0")
    f.many(
        "--state-std",
        metavar="S",
        help="odometry σ: X [m] Y [m] PSI [rad]; default 0.01 0.01 0.005",
    )
    f.many("--fix-std", metavar="S", help="fix σ: X [m] Y [m] PSI [rad]; default 0.05 0.05 0.05")
    f.many(
        "--process-std",
        metavar="S",
        help="the Kalman form: process noise per √m [m], per √s [m] and of the heading per "
        "√s [rad] (--state-std is then the start pose's σ); default: WPILib's fixed gain",
    )
    f.one("--gate", metavar="SIGMA", help="reject fixes beyond SIGMA σ; default 4")
    f.switch("--no-gate", help="use every fix (WPILib's behaviour)")
    f.switch("--no-gyro", help="ignore a gyro in the log (heading from the wheels)")
    f.switch("--no-slip", help="no slip detection (every wheel always used)")
    f.one("--encoder-std", metavar="RAD", help="σ of one encoder reading [rad]; default the "
          "quantisation seen in the log, else 0.001")  # fmt: skip
    f.one("--gyro-std", metavar="RAD", help="σ of one gyro reading [rad]; default 0.001")
    add_out(f, help="output CSV (t_s, x_m, y_m, psi_rad, ...)")
    f.parser.set_defaults(handler=run_odometry)


def run_odometry(args: argparse.Namespace) -> int:
    """``mecanum odometry``: the pose along a log, written as a CSV with its sidecar."""
    from mecanum.errors import InputError
    from mecanum.jobs import OdometryJob

    cli = Translation(args, _FLAGS)
    out = cli.out()
    robot = cli.robot()
    start = {k: cli.number(k, " [rad]" if k == "psi0" else " [m]") for k in ("x0", "y0", "psi0")}
    stds = {}
    for name in ("state_std", "fix_std", "process_std"):
        values = cli.numbers(name)
        if values is not None:
            stds[name] = values
    gate = None if args.no_gate else cli.number("gate")
    if args.no_gate and args.gate is not None:
        cli.problems.append("--gate and --no-gate exclude each other")
    options = {"gate": 4.0 if gate is None and not args.no_gate else gate}
    for name in ("encoder_std", "gyro_std"):
        v = cli.number(name, " [rad]")
        if v is not None:
            options[name] = v
    fixes = None
    if args.fixes is not None:
        from mecanum.io.encoder_log import read_fixes

        try:
            fixes = read_fixes(args.fixes)
        except InputError as exc:
            cli.problems.extend(
                f"--fixes {p}" if p.startswith(args.fixes) else f"--fixes {args.fixes}: {p}"
                for p in str(exc).splitlines()
            )
            cli.unreadable("fixes")
    log = load_log(args, robot, cli.problems)
    gyro, gyro_source = None, ""
    if log is None:
        cli.unreadable("log")
    elif not args.no_gyro:
        from mecanum.io.encoder_log import gyro_angles

        try:
            gyro, gyro_source = gyro_angles(args.log, log)
        except InputError as exc:
            cli.problems.extend(str(exc).splitlines())
    result = cli.run(
        lambda: OdometryJob(
            robot=robot,
            robot_source=args.robot,
            log=log,
            log_source=args.log,
            gyro=gyro,
            gyro_source=gyro_source,
            fixes=fixes,
            fixes_source=args.fixes or "",
            slip=not args.no_slip,
            **{k: v for k, v in start.items() if v is not None},
            **stds,
            **options,
        )
    )
    write_csv(out, result, args)
    print(f"{wrote(out, result)}; {result.summary[0]}")
    for line in result.summary[1:]:
        print(f"  {line}")
    for line in result.warnings:
        print(f"mecanum: warning: {line}", file=sys.stderr)
    return EXIT_OK
