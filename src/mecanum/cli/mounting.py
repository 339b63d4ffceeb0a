"""The ``mounting`` command: swapped wheels, inverted motors, mirrored rollers (``docs/cli.md``)."""

from __future__ import annotations

import argparse
import json

from mecanum.cli._common import EXIT_OK, Commands, UsageError, add_robot, load_robot, positive

__all__ = ["add_parser", "run_mounting"]

#: The flags that apply to ROS 2 bags only, with the read_rosbag option each sets.
_BAG_FLAGS = {
    "--joints": "joints",
    "--joint-topic": "joint_topic",
    "--pose-topic": "pose_topic",
    "--tf-frames": "tf_frames",
}


def add_parser(commands: Commands) -> None:
    """Add ``mounting``."""
    f = commands.add(
        "mounting",
        "check a logged run for swapped wheels, inverted motors and mirrored rollers",
        "From a short logged run (forward, sideways, turning) with a ground-truth pose, "
        "test whether wheels are swapped, motors turn the wrong way or the rollers are "
        "mounted in O instead of X, and say what to change (docs/mounting.md). The log is "
        "a measured-run CSV or a ROS 2 bag (docs/formats.md). Writes nothing; exit 0 when "
        "the check ran, whatever it found.",
    )
    add_robot(f)
    f.one("--log", required=True, metavar="FILE", help="measured-run CSV or ROS 2 bag")
    f.many(
        "--joints",
        metavar="NAME",
        help="bags: the JointState names of wheels 1..n, in wheel order "
        "(default: the robot file's wheel names)",
    )
    f.one("--joint-topic", metavar="T", help="bags: the sensor_msgs/JointState topic")
    f.one(
        "--pose-topic",
        metavar="T",
        help="bags: the ground truth, a nav_msgs/Odometry or geometry_msgs/PoseStamped "
        "topic, /tf, or none (read no ground truth)",
    )
    f.many("--tf-frames", metavar="FRAME", help="bags: PARENT CHILD of the ground truth in /tf")
    f.one(
        "--window",
        metavar="S",
        help="length of the windows compared [s]; default 0.1 (shorter for short runs)",
    )
    f.switch("--json", help="print the report as JSON")
    f.parser.set_defaults(handler=run_mounting)


def run_mounting(args: argparse.Namespace) -> int:
    """``mecanum mounting``: run the mounting check on a log and print what it found."""
    from pathlib import Path

    problems: list[str] = []
    robot = load_robot(args.robot, problems)
    window = positive(args.window, "--window", problems, "s") if args.window else None
    if args.tf_frames is not None and len(args.tf_frames) != 2:
        problems.append(
            f"--tf-frames takes 2 frames, PARENT CHILD; got {len(args.tf_frames)}: "
            + " ".join(args.tf_frames)
        )
    from mecanum.io.measured import is_rosbag

    log = Path(args.log)
    given = {flag: getattr(args, opt) for flag, opt in _BAG_FLAGS.items()}
    given = {flag: v for flag, v in given.items() if v is not None}
    if not log.exists():
        problems.append(f"--log {args.log}: no such file or bag")
    elif given and not is_rosbag(log):
        problems.append(
            f"{', '.join(given)}: apply to ROS 2 bags only; --log {args.log} is not a bag"
        )
    if problems:
        raise UsageError(problems=problems)

    from mecanum.io.measured import load_measured_run
    from mecanum.verify.mounting import DEFAULT_WINDOW, check_mounting

    options = {_BAG_FLAGS[flag]: v for flag, v in given.items()}
    if "tf_frames" in options:
        options["tf_frames"] = tuple(options["tf_frames"])
    run = load_measured_run(log, robot, **options)
    report = check_mounting(robot, run, window=DEFAULT_WINDOW if window is None else window)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2, allow_nan=False))
        return EXIT_OK
    truth = "against the ground-truth pose" if report.ground_truth else "without ground truth"
    print(
        f"mounting check of {args.log} ({report.windows} windows, {truth}), robot "
        f"{robot.name!r}: {report.verdict}"
    )
    for line in report.findings:
        print(f"  - {line}")
    return EXIT_OK
