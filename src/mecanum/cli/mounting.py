"""The ``mounting`` command: swapped wheels, inverted motors, mirrored rollers (``docs/cli.md``)."""

from __future__ import annotations

import argparse
import json

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_bag_flags,
    add_robot,
    load_log,
    load_robot,
    positive,
)

__all__ = ["add_parser", "run_mounting"]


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
    add_bag_flags(
        f,
        pose_help="bags: the ground truth, a nav_msgs/Odometry or geometry_msgs/PoseStamped "
        "topic, /tf, or none (read no ground truth)",
    )
    f.one(
        "--window",
        metavar="S",
        help="length of the windows compared [s]; default 0.1 (shorter for short runs)",
    )
    f.switch("--json", help="print the report as JSON")
    f.parser.set_defaults(handler=run_mounting)


def run_mounting(args: argparse.Namespace) -> int:
    """``mecanum mounting``: run the mounting check on a log and print what it found."""
    problems: list[str] = []
    robot = load_robot(args.robot, problems)
    window = positive(args.window, "--window", problems, "s") if args.window else None
    run = load_log(args, robot, problems)
    if problems:
        raise UsageError(problems=problems)

    from mecanum.verify.mounting import DEFAULT_WINDOW, check_mounting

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
