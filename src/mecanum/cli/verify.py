"""The ``verify`` command: a measured run against the model, and calibration (``docs/cli.md``).

``mecanum verify --robot R --log FILE [--calibrate] --out DIR`` reads the log (a
measured-run CSV or a ROS 2 bag, :func:`mecanum.io.measured.load_measured_run`),
compares the model with it (:func:`mecanum.verify.compare.compare`), runs the mounting
check (:func:`mecanum.verify.mounting.check_mounting`) and, with ``--calibrate``,
identifies the effective parameters (:func:`mecanum.verify.calibrate.calibrate`). It
writes ``DIR/report.html``, ``DIR/metrics.json``, the figures and, with ``--calibrate``,
``DIR/calibrated_robot.toml``, all together and atomically, after everything succeeded.
"""

from __future__ import annotations

import argparse
import math

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_bag_flags,
    add_force,
    fmt,
    lines,
    load_log,
    load_robot,
    out_dir,
    positive,
)
from mecanum.errors import InputError

__all__ = ["add_parser", "run_verify"]

#: The files verify may write (report.verify.FIGURES and CALIBRATED_ROBOT; repeated here so
#: that the output check runs before the library is imported).
_OUTPUTS = ("report.html", "metrics.json", "error.png", "path.png", "slip.png", "dynamic.png")
_CALIBRATED = "calibrated_robot.toml"


def add_parser(commands: Commands) -> None:
    """Add ``verify``."""
    f = commands.add(
        "verify",
        "compare the model with a measured run; calibrate the robot from it",
        "Drive the model with the measured wheel angles (odometry; the dynamics with the "
        "measured voltages where logged), compare it with the ground truth, check the "
        "mounting and, with --calibrate, identify the effective radii, roller angles, lever "
        "arms, strafe efficiency and motor constants. Writes DIR/report.html, "
        "DIR/metrics.json and the figures (docs/verification.md).",
    )
    f.one(
        "--robot",
        required=True,
        metavar="R",
        help="the nominal robot: a preset (thesis, nexus100, kiwi, x-drive) or a robot "
        "TOML file (docs/formats.md)",
    )
    f.one(
        "--log",
        required=True,
        metavar="FILE",
        help="the measured run: a CSV (docs/formats.md) or a ROS 2 bag (directory, .mcap or .db3)",
    )
    f.switch(
        "--calibrate",
        help="identify the effective parameters; also writes DIR/calibrated_robot.toml",
    )
    f.many(
        "--parameters",
        metavar="P",
        help="what --calibrate fits: groups radius, roller_angle, lever_arms, "
        "strafe_efficiency, motor, or single names (radius_2, l1, ...); default radius, "
        "lever_arms, strafe_efficiency and, with voltages, motor",
    )
    add_bag_flags(
        f,
        pose_help="bags: the ground truth, a nav_msgs/Odometry or geometry_msgs/PoseStamped "
        "topic, or /tf",
    )
    f.one(
        "--window",
        default="0.25",
        metavar="S",
        help="window length of the segment statistics and the calibration [s]; default 0.25",
    )
    f.one("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    add_force(f)
    f.switch("--json", help="print metrics.json on stdout instead of the summary")
    f.parser.set_defaults(handler=run_verify)


def _summary(comparison, calibration, mounting, mounting_error, out, names) -> list[str]:
    c = comparison
    out_lines = [
        f"log {c.source}: {c.t.size} samples, {fmt(c.t[-1] - c.t[0])} s, path "
        f"{fmt(c.path_length_m)} m, rotation {fmt(c.rotation_rad)} rad",
        f"nominal model: position RMSE {fmt(c.position_rmse_m * 1e3)} mm, heading RMSE "
        f"{fmt(math.degrees(c.heading_rmse_rad))} deg, drift {fmt(c.drift_per_metre * 100)} % "
        "of the distance travelled",
    ]
    seg = [
        f"{k} {fmt(v['speed_ratio'])}"
        for k, v in c.segments.items()
        if v["speed_ratio"] is not None
    ]
    if seg:
        out_lines.append("achieved/model speed per segment: " + ", ".join(seg))
    if c.slip.shape[1]:
        rms = c.to_dict()["slip"]["rms_rad_s"]
        out_lines.append("slip signal RMS: " + ", ".join(f"{fmt(v)} rad/s" for v in rms))
    if c.dynamic is not None and "error" not in c.dynamic:
        out_lines.append(
            f"voltage-driven model: wheel-rate RMSE {fmt(c.dynamic['wheel_rate_rmse_rad_s'])} rad/s"
        )
    if mounting is not None:
        out_lines.append(
            f"mounting: {mounting.verdict}"
            + (f": {mounting.findings[0]}" if mounting.findings else "")
        )
    else:
        out_lines.append(f"mounting: not checked: {mounting_error}")
    if calibration is not None:
        for p, v in calibration.values.items():
            s = calibration.sigma[p]
            sig = "" if s is None else f" ± {fmt(s)}"
            out_lines.append(
                f"calibrated {p} = {fmt(v)}{sig} (nominal "
                f"{fmt(calibration.nominal_values[p])}; {calibration.status[p]})"
            )
        if calibration.motor is not None:
            for k, v in calibration.motor.values.items():
                out_lines.append(f"calibrated {k} = {fmt(v)} ± {fmt(calibration.motor.sigma[k])}")
        if mounting is not None and mounting.verdict == "fault":
            out_lines.append(
                "warning: the mounting check found a fault; the calibration "
                "assumes the robot file's wiring: fix it and log a new run first"
            )
        for w in calibration.warnings:
            out_lines.append(f"warning: {w}")
        a = calibration.after
        out_lines.append(
            f"calibrated model: position RMSE {fmt(a.position_rmse_m * 1e3)} mm, "
            f"heading RMSE {fmt(math.degrees(a.heading_rmse_rad))} deg, drift "
            f"{fmt(a.drift_per_metre * 100)} %"
        )
    out_lines.append(f"wrote {', '.join(str(out / n) for n in names)}")
    return out_lines


def run_verify(args: argparse.Namespace) -> int:
    """``mecanum verify``: compare, check the mounting, calibrate; write the report."""
    problems: list[str] = []
    window = positive(args.window, "--window", problems, "s")
    names = _OUTPUTS + ((_CALIBRATED,) if args.calibrate else ())
    out = out_dir(args.out, "--out", problems, force=args.force, names=names)
    if args.parameters and not args.calibrate:
        problems.append("--parameters needs --calibrate")
    robot = load_robot(args.robot, problems)
    run = load_log(args, robot, problems)
    if run is not None and run.pose is None:
        problems.append(
            f"--log {args.log}: has no ground-truth pose (columns x_m, y_m, "
            "psi_rad); verify compares the model with it"
        )
    if run is not None and args.calibrate and not problems:
        from mecanum.verify.calibrate import parameter_names

        try:
            parameter_names(robot, args.parameters, run)
        except InputError as exc:
            problems.extend(f"--parameters: {p}" for p in lines(exc))
    if problems:
        raise UsageError(problems=problems)

    from mecanum.verify.compare import compare
    from mecanum.verify.mounting import check_mounting

    try:
        comparison = compare(robot, run, window=window)
    except InputError as exc:
        raise UsageError(
            problems=[f"--log {args.log}: {p}" if args.log not in p else p for p in lines(exc)]
        ) from exc
    mounting, mounting_error = None, None
    try:
        mounting = check_mounting(robot, run)
    except InputError as exc:
        mounting_error = "; ".join(lines(exc))
    calibration = None
    if args.calibrate:
        from mecanum.verify.calibrate import calibrate

        try:
            calibration = calibrate(robot, run, parameters=args.parameters, window=window)
        except InputError as exc:
            raise UsageError(problems=[f"--log {args.log}: {p}" for p in lines(exc)]) from exc

    from mecanum.io.atomic import write_together
    from mecanum.report.verify import verify_files

    extra = {"command": ["mecanum", *args.argv], "robot_source": args.robot, "log": args.log}
    files = verify_files(
        robot,
        run,
        comparison,
        mounting=mounting,
        mounting_error=mounting_error,
        calibration=calibration,
        log=args.log,
        extra=extra,
    )
    out.mkdir(exist_ok=True)
    try:
        write_together({out / name: data for name, data in files.items()})
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    if args.json:
        print(files["metrics.json"].decode("utf-8"), end="")
    else:
        for line in _summary(comparison, calibration, mounting, mounting_error, out, sorted(files)):
            print(line)
    return EXIT_OK
