"""The dynamics commands: ``simulate`` and ``equations`` (``docs/cli.md``).

sympy (about a second to import) is loaded by ``equations`` only; numba only by the
compiled RK4 of ``simulate --method rk4``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_force,
    add_initial_pose,
    add_initial_velocity,
    add_out,
    add_robot,
    add_solver,
    add_times,
    expression,
    fmt,
    friction,
    initial_pose,
    initial_velocity,
    load_robot,
    mass_properties,
    out_path,
    solver,
    times,
    wheels_without_motor,
    write_run,
)

__all__ = ["add_parser", "run_equations", "run_simulate"]


def add_parser(commands: Commands) -> None:
    """Add ``simulate`` and ``equations``."""
    f = commands.add(
        "simulate",
        "drive with wheel torques or motor voltages, integrate the dynamics",
        "Give the torque on every wheel, or the voltage of every motor, as expressions in "
        "t; integrate the robot's dynamics (docs/theory/dynamics.md (D7)) with the no-slip "
        "roller constraints, and report the traction forces against the friction limit.",
    )
    add_robot(f)
    f.many(
        "--torques",
        metavar="E",
        help="torque [N·m] on each wheel 1..n, an expression in t (e.g. 1e-4, 1e-4*t)",
    )
    f.many(
        "--voltages",
        metavar="E",
        help="voltage [V] of each wheel's motor 1..n, an expression in t; needs [motor]",
    )
    add_times(f)
    add_initial_pose(f)
    add_initial_velocity(f)
    add_solver(f)
    f.one(
        "--mu",
        metavar="MU",
        help="friction coefficient between rollers and ground, > 0, for the slip check; "
        "default the robot file's friction_coefficient (none: no check)",
    )
    add_out(f)
    f.parser.set_defaults(handler=run_simulate)

    f = commands.add(
        "equations",
        "print the equations of motion, derived symbolically",
        "Derive the robot's equations of motion with Lagrange's method and multipliers "
        "(thesis §2.4, corrected: ERRATA D1-D4) and print them as Markdown or LaTeX.",
    )
    add_robot(f)
    f.one(
        "--format",
        default="markdown",
        choices=("markdown", "latex"),
        help="markdown (default: headings and $$...$$ maths) or latex (a document body)",
    )
    f.one("--out", metavar="FILE", help="write to FILE instead of printing")
    add_force(f)
    f.parser.set_defaults(handler=run_equations)


def _drive(args: argparse.Namespace, robot, problems: list[str]):
    """(drive, parsed expressions) of --torques / --voltages, checked against the robot."""
    flags = (("--torques", args.torques), ("--voltages", args.voltages))
    given = [(flag, texts) for flag, texts in flags if texts]
    if len(given) != 1:
        problems.append(
            "give either --torques E... (N·m) or --voltages E... (V), one expression per wheel"
            + (", not both" if given else "")
        )
        return None
    ((flag, texts),) = given
    exprs = [expression(text, f"{flag}[{i}]", problems) for i, text in enumerate(texts, 1)]
    drive = "torque" if flag == "--torques" else "voltage"
    if robot is not None:
        if len(texts) != robot.n_wheels:
            problems.append(
                f"{flag} gives {len(texts)} expression(s) but robot {robot.name!r} has "
                f"{robot.n_wheels} wheels; give one per wheel, in the order 1..{robot.n_wheels}"
            )
        if drive == "voltage":
            missing = wheels_without_motor(robot)
            if missing:
                problems.append(
                    f"--voltages: robot {robot.name!r} has no motor for wheel(s) "
                    f"{', '.join(missing)}: add [motor] (or [wheels.motor]) to the robot file "
                    "(docs/formats.md), or drive with --torques"
                )
    return drive, exprs


def _slip_warnings(robot, report, run) -> list[str]:
    """One line per slipping wheel: from when, and how far beyond the friction limit."""
    import numpy as np

    lines = []
    for i, wheel in enumerate(robot.wheels):
        slipping = report.slipping[:, i]
        if not slipping.any():
            continue
        first = int(np.argmax(slipping))
        peak = float(np.max(report.utilisation[:, i]))
        limit = report.friction_coefficient * float(report.normal_loads[i])
        lines.append(
            f"wheel {i + 1} ({wheel.name}) slips from t = {fmt(run.t[first])} s: "
            f"|λ| reaches {peak:.3g} μN ({np.max(np.abs(run.traction[:, i])):.3g} N > "
            f"μN = {limit:.3g} N)"
        )
    return lines


def _traction_summary(robot, report, run, source: str) -> dict[str, Any]:
    """The sidecar's ``traction`` entry: μ, loads, first slip, per-wheel peaks."""
    import numpy as np

    wheels = []
    for i, wheel in enumerate(robot.wheels):
        slipping = report.slipping[:, i]
        wheels.append(
            {
                "wheel": i + 1,
                "name": wheel.name,
                "normal_load_N": float(report.normal_loads[i]),
                "peak_traction_N": float(np.max(np.abs(run.traction[:, i]))),
                "peak_utilisation": float(np.max(report.utilisation[:, i])),
                "first_slip_time_s": float(run.t[np.argmax(slipping)]) if slipping.any() else None,
                "slip_fraction": float(np.mean(slipping)),
            }
        )
    return {
        "friction_coefficient": report.friction_coefficient,
        "friction_source": source,
        "normal_loads_N": [float(v) for v in report.normal_loads],
        "first_slip_time_s": report.first_slip_time,
        "wheels": wheels,
    }


def run_simulate(args: argparse.Namespace) -> int:
    """``mecanum simulate``: integrate the dynamics under wheel torques or motor voltages."""
    problems: list[str] = []
    args.times = times(args, problems)
    options = solver(args, args.times[2] if args.times else None, problems)
    pose0 = initial_pose(args, problems)
    vel0 = initial_velocity(args, problems)
    out = out_path(args.out, "--out", problems, force=args.force)
    robot = load_robot(args.robot, problems)
    drive = _drive(args, robot, problems)
    if robot is not None:
        mass_properties(robot, problems, args.robot)
    mu = friction(args, robot, problems)
    if problems:
        raise UsageError(problems=problems)
    kind, exprs = drive

    from mecanum.simulate import simulate_dynamics

    t_start, t_end, dt = args.times
    run = simulate_dynamics(
        robot,
        **{"torques" if kind == "torque" else "voltages": exprs},
        t_end=t_end,
        dt=dt,
        t_start=t_start,
        initial_pose=tuple(pose0),
        initial_velocity_world=tuple(vel0),
        **options,
    )
    columns = run.columns()
    traction = None
    warnings: list[str] = []
    if mu is not None:
        from mecanum.dynamics.traction import check_traction

        coefficient, source = mu
        report = check_traction(robot, run.t, run.traction, friction_coefficient=coefficient)
        for i in range(robot.n_wheels):
            columns[f"slip{i + 1}"] = report.slipping[:, i]
        traction = _traction_summary(robot, report, run, source)
        warnings = _slip_warnings(robot, report, run)
    inputs = {
        "drive": kind,
        "torques" if kind == "torque" else "voltages": [e.text for e in exprs],
        "initial_pose": {"x_m": pose0[0], "y_m": pose0[1], "psi_rad": pose0[2]},
        "initial_velocity_world": {
            "xdot_m_s": vel0[0],
            "ydot_m_s": vel0[1],
            "psidot_rad_s": vel0[2],
        },
    }
    extra = {"checks": run.checks, "traction": traction}
    write_run(run, out, args, inputs, columns=columns, extra=extra)
    x, y, psi = run.pose[-1]
    print(
        f"wrote {out} ({run.t.size} rows, {len(columns)} columns); final pose "
        f"x={fmt(x)} m, y={fmt(y)} m, psi={fmt(psi)} rad; power balance error "
        f"{run.checks['power_balance_error']:.2g}"
        + ("" if mu is None else f"; slip check with μ = {fmt(mu[0])}")
    )
    for line in warnings:
        print(f"mecanum: warning: {line}", file=sys.stderr)
    return EXIT_OK


def run_equations(args: argparse.Namespace) -> int:
    """``mecanum equations``: print or write the symbolically derived equations of motion."""
    problems: list[str] = []
    out = (
        out_path(args.out, "--out", problems, force=args.force, sidecar=False) if args.out else None
    )
    robot = load_robot(args.robot, problems)
    if robot is not None:
        mass_properties(robot, problems, args.robot)
    if problems:
        raise UsageError(problems=problems)
    # sympy (~1 s to import) is loaded here only.
    from mecanum.dynamics.symbolic import derive_equations, format_equations

    text = format_equations(derive_equations(robot), style=args.format)
    if not text.endswith("\n"):
        text += "\n"
    if out is None:
        sys.stdout.write(text)
        return EXIT_OK
    from mecanum.io.atomic import atomic_write_text

    try:
        atomic_write_text(out, text)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    print(f"wrote {out} ({args.format}, {text.count(chr(10))} lines)")
    return EXIT_OK
