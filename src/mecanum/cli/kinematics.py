"""The kinematic commands: ``forward``, ``inverse`` and ``layout`` (``docs/cli.md``)."""

from __future__ import annotations

import argparse
import math

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_initial_pose,
    add_out,
    add_robot,
    add_solver,
    add_times,
    expression,
    fmt,
    initial_pose,
    load_robot,
    out_path,
    solver,
    times,
    write_run,
)
from mecanum.errors import SingularConfigurationError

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


def _known(args: argparse.Namespace, robot, problems: list[str]) -> tuple[int, ...] | None:
    """0-based known wheels from --known (1-based), checked against --rates and the robot."""
    n_rates = len(args.rates)
    if args.known is None:
        if robot is not None and n_rates > robot.n_wheels:
            problems.append(
                f"--rates gives {n_rates} expressions but robot {robot.name!r} has "
                f"{robot.n_wheels} wheels"
            )
            return None
        return tuple(range(n_rates))
    wheels: list[int] = []
    ok = True
    for token in args.known:
        try:
            wheels.append(int(token))
        except ValueError:
            problems.append(f"--known: {token!r} is not a wheel number (1, 2, ...)")
            ok = False
    if robot is not None:
        for w in wheels:
            if not 1 <= w <= robot.n_wheels:
                problems.append(
                    f"--known: wheel {w} does not exist; robot {robot.name!r} has "
                    f"wheels 1..{robot.n_wheels}"
                )
                ok = False
    for w in sorted({w for w in wheels if wheels.count(w) > 1}):
        problems.append(f"--known: wheel {w} is given {wheels.count(w)} times")
        ok = False
    if len(args.known) != n_rates:
        problems.append(
            f"--rates gives {n_rates} expression(s) but --known names "
            f"{len(args.known)} wheel(s); give one rate per known wheel"
        )
        ok = False
    return tuple(w - 1 for w in wheels) if ok else None


def run_forward(args: argparse.Namespace) -> int:
    """``mecanum forward``: integrate the motion driven by the known wheels' rates."""
    problems: list[str] = []
    args.times = times(args, problems)
    options = solver(args, args.times[2] if args.times else None, problems)
    pose0 = initial_pose(args, problems)
    out = out_path(args.out, "--out", problems, force=args.force)
    robot = load_robot(args.robot, problems)
    rates = [expression(text, f"--rates[{i}]", problems) for i, text in enumerate(args.rates, 1)]
    known = _known(args, robot, problems)
    if problems:
        raise UsageError(problems=problems)
    # A known set that cannot determine the motion is bad input, decided before integrating.
    from mecanum.kinematics import KinematicModel

    try:
        KinematicModel.of(robot).solver(known)
    except SingularConfigurationError as exc:
        raise UsageError(f"--known {' '.join(str(k + 1) for k in known)}: {exc}") from exc

    from mecanum.simulate import simulate_forward

    t_start, t_end, dt = args.times
    run = simulate_forward(
        robot,
        rates,
        known=known,
        t_end=t_end,
        dt=dt,
        t_start=t_start,
        initial_pose=tuple(pose0),
        **options,
    )
    inputs = {
        "rates": list(args.rates),
        "known_wheels": [k + 1 for k in known],
        "initial_pose": {"x_m": pose0[0], "y_m": pose0[1], "psi_rad": pose0[2]},
    }
    write_run(run, out, args, inputs)
    x, y, psi = run.pose[-1]
    print(
        f"wrote {out} ({run.t.size} rows, {len(run.columns())} columns); final pose "
        f"x={fmt(x)} m, y={fmt(y)} m, psi={fmt(psi)} rad"
    )
    return EXIT_OK


def run_inverse(args: argparse.Namespace) -> int:
    """``mecanum inverse``: wheel rates and angles that follow a trajectory."""
    problems: list[str] = []
    args.times = times(args, problems)
    options = solver(args, args.times[2] if args.times else None, problems)
    out = out_path(args.out, "--out", problems, force=args.force)
    robot = load_robot(args.robot, problems)
    texts = {"--x": args.x, "--y": args.y, "--psi": args.psi}
    for flag, text in texts.items():
        expression(text, flag, problems)  # every bad expression reported, not just the first
    if problems:
        raise UsageError(problems=problems)

    from mecanum.simulate import inverse_trajectory
    from mecanum.trajectory import ExpressionTrajectory

    trajectory = ExpressionTrajectory.from_strings(args.x, args.y, args.psi, names=tuple(texts))
    t_start, t_end, dt = args.times
    run = inverse_trajectory(robot, trajectory, t_end=t_end, dt=dt, t_start=t_start, **options)
    write_run(run, out, args, {"trajectory": {"x": args.x, "y": args.y, "psi": args.psi}})
    rates = abs(run.wheel_rates)
    row, wheel = divmod(int(rates.argmax()), rates.shape[1])
    print(
        f"wrote {out} ({run.t.size} rows, {len(run.columns())} columns); max |wheel rate| "
        f"{fmt(rates[row, wheel])} rad/s (wheel {wheel + 1} at t={fmt(run.t[row])} s)"
    )
    return EXIT_OK


def run_layout(args: argparse.Namespace) -> int:
    """``mecanum layout``: what the wheel layout can do, in words or as JSON."""
    problems: list[str] = []
    robot = load_robot(args.robot, problems)
    if problems:
        raise UsageError(problems=problems)
    from mecanum.kinematics import KinematicModel

    report = KinematicModel.of(robot).report()
    text = report.describe()
    if not args.json:
        print(f"robot {robot.name!r}: {text}")
        return EXIT_OK
    import json

    data = {
        "robot": robot.name,
        "n_wheels": report.n_wheels,
        "degrees_of_freedom": report.dof,
        "rank": report.rank,
        "singular_values": list(report.singular_values),
        "condition_number": report.condition_number
        if math.isfinite(report.condition_number)
        else None,
        "length_scale_m": report.length_scale,
        "uncontrolled_twists": [list(v) for v in report.uncontrolled],
        "compatibility": [[float(c) for c in row] for row in report.compatibility],
        "description": text,
    }
    print(json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False))
    return EXIT_OK
