"""The robot–trailer command: ``trailer`` (``docs/cli.md``, thesis §2.6).

``mecanum trailer --analyze`` describes a scenario in words (degrees of freedom, the sets of
known wheels that determine the motion, where they stop doing so); without it the command
drives robot and trailer with the rates of the known wheels and writes the motion
(:func:`mecanum.articulated.simulate_trailer`). The known set is checked at the initial
configuration before anything is integrated: a set that never works, or does not work
there, is invalid input (exit 2); a singular configuration reached during the run is a
failed computation (exit 1) with the time and the angles. With ``--dynamics`` the command
integrates the dynamics of robot and trailer (:func:`mecanum.trailer_dynamics.simulate_towing`)
under robot wheel torques, motor voltages or a prescribed robot motion.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_initial_pose,
    add_initial_velocity,
    add_out,
    add_robot,
    add_solver,
    expression,
    fmt,
    initial_pose,
    initial_velocity,
    lines,
    load_robot,
    number,
    out_path,
    solver,
    times,
    wheels_without_motor,
    write_run,
)
from mecanum.errors import InputError, SingularConfigurationError

__all__ = ["add_parser", "run_trailer"]

#: What a run needs that --analyze does not take.
_RUN_FLAGS = ("--rates", "--known", "--t-end", "--dt", "--out")
#: Flags of a run only: --analyze refuses them (it computes nothing in time).
_RUN_ONLY = (
    "--rates",
    "--t-end",
    "--dt",
    "--t-start",
    "--x0",
    "--y0",
    "--psi0",
    "--beta0",
    "--theta0",
    "--method",
    "--step",
    "--rtol",
    "--out",
)
#: Flags of a dynamics run only: a kinematic run and --analyze refuse them.
_DYNAMICS_ONLY = (
    "--torques",
    "--voltages",
    "--x",
    "--y",
    "--psi",
    "--bearing-friction",
    "--xdot0",
    "--ydot0",
    "--psidot0",
)
#: Flags of a kinematic run only: a dynamics run refuses them.
_KINEMATIC_ONLY = ("--rates", "--known")


def add_parser(commands: Commands) -> None:
    """Add ``trailer``."""
    f = commands.add(
        "trailer",
        "a robot towing a trailer: describe a scenario, or drive it with known wheel rates",
        "A robot towing a two-wheel trailer on a rod (thesis §2.6, docs/theory/trailers.md). "
        "With --analyze: the degrees of freedom and which known wheels determine the motion. "
        "Otherwise: give the rates of the known wheels as expressions in t; integrate the "
        "robot's pose, the rod angle beta, the trailer heading theta and every wheel angle.",
    )
    add_robot(f)
    f.one(
        "--trailer",
        required=True,
        metavar="F.toml",
        help="trailer TOML file: rod length, half track, wheel radius, wheel type, joint "
        "(keys: docs/cli.md, mecanum trailer)",
    )
    f.one(
        "--scenario",
        metavar="N",
        help="1 conventional/free, 2 conventional/fixed, 3 Mecanum/free, 4 Mecanum/fixed; "
        "optional, must agree with the trailer file",
    )
    f.switch(
        "--analyze",
        help="describe the scenario in words (degrees of freedom, the known sets that work "
        "and where they fail) and exit; takes --robot, --trailer, --scenario, --known",
    )
    f.many(
        "--rates",
        metavar="E",
        help="rate [rad/s] of each known wheel, an expression in t, in the order of --known",
    )
    f.many(
        "--known",
        metavar="I",
        help="1-based numbers of the known wheels: robot 1..n, trailer n+1 (left), n+2 "
        "(right); as many as the scenario has degrees of freedom",
    )
    f.one("--t-end", metavar="T", help="end time [s] (a run needs it)")
    f.one(
        "--dt",
        metavar="DT",
        help="output sampling interval [s]: rows at t_start, t_start + DT, ..., t_end "
        "(a run needs it)",
    )
    f.one("--t-start", default="0", metavar="T0", help="start time [s]; default 0")
    add_initial_pose(f)
    f.one(
        "--beta0",
        metavar="B",
        help="initial rod direction beta [rad], from the trailer joint towards the robot "
        "hitch; default psi0 (the rod straight behind the robot)",
    )
    f.one(
        "--theta0",
        metavar="TH",
        help="initial trailer heading theta [rad]; default beta0 (trailer aligned with the "
        "rod); with a fixed joint (beta = theta) give this one",
    )
    f.switch(
        "--dynamics",
        help="integrate the dynamics of robot and trailer (needs the trailer's mass_kg and "
        "inertia_kg_m2) under --torques, --voltages or a prescribed robot motion --x, --y",
    )
    f.many(
        "--torques",
        metavar="E",
        help="--dynamics: torque [N·m] on each robot wheel 1..n, an expression in t",
    )
    f.many(
        "--voltages",
        metavar="E",
        help="--dynamics: voltage [V] of each robot wheel's motor 1..n, an expression in t",
    )
    f.one("--x", metavar="E", help="--dynamics: prescribed robot x(t) [m] of G, world frame")
    f.one("--y", metavar="E", help="--dynamics: prescribed robot y(t) [m] of G, world frame")
    f.one("--psi", metavar="E", help="--dynamics: prescribed robot heading psi(t) [rad]; default 0")
    f.one(
        "--bearing-friction",
        default="0",
        metavar="B",
        help="--dynamics: viscous friction of the trailer wheel bearings [N·m·s/rad], >= 0; "
        "default 0",
    )
    add_initial_velocity(f)
    add_solver(f)
    add_out(f, required=False, help="output CSV file (a run needs it)")
    f.parser.set_defaults(handler=run_trailer)


# -- checks ---------------------------------------------------------------------------------


def _trailer(args: argparse.Namespace, problems: list[str]):
    """The trailer of --trailer, checked against --scenario; None with problems recorded."""
    scenario = None
    if args.scenario is not None:
        text = args.scenario.strip()
        if text in ("1", "2", "3", "4"):
            scenario = int(text)
        else:
            problems.append(f"--scenario must be 1, 2, 3 or 4, got {args.scenario!r}")
    from mecanum.io import trailer_file

    try:
        spec = trailer_file.load_trailer(args.trailer)
    except InputError as exc:
        found = lines(exc)
        if len(found) == 1 and not Path(args.trailer).is_file():  # not found: say which flag
            found = [f"--trailer {found[0]}"]
        problems.extend(found)
        return None
    if args.scenario is not None and scenario is None:
        return None
    try:
        trailer_file.check_scenario(spec, scenario, source=args.trailer)
    except InputError as exc:
        # The user meant another trailer: checks of the known set against this one's
        # degrees of freedom would only add noise.
        problems.extend(lines(exc))
        return None
    return spec


def _known(
    args: argparse.Namespace, model, problems: list[str], *, n_rates: int | None
) -> tuple[int, ...] | None:
    """0-based known wheels of --known (1-based), checked against the model and --rates.

    ``model`` may be None (robot or trailer invalid): then only the syntax, repeats and the
    count against --rates are checked. ``n_rates`` None: no --rates to match (--analyze).
    """
    wheels: list[int] = []
    ok = True
    for token in args.known:
        try:
            wheels.append(int(token))
        except ValueError:
            problems.append(f"--known: {token!r} is not a wheel number (1, 2, ...)")
            ok = False
    if model is not None:
        n = model.robot.n_wheels
        for w in wheels:
            if not 1 <= w <= model.n_wheels:
                problems.append(
                    f"--known: wheel {w} does not exist; robot {model.robot.name!r} has wheels "
                    f"1..{n} and the trailer wheels {n + 1} (left) and {n + 2} (right)"
                )
                ok = False
    for w in sorted({w for w in wheels if wheels.count(w) > 1}):
        problems.append(f"--known: wheel {w} is given {wheels.count(w)} times")
        ok = False
    if n_rates is not None and len(args.known) != n_rates:
        problems.append(
            f"--rates gives {n_rates} expression(s) but --known names "
            f"{len(args.known)} wheel(s); give one rate per known wheel"
        )
        ok = False
    if model is not None and len(args.known) != model.dof:
        problems.append(
            f"--known {' '.join(args.known)}: scenario {model.scenario} has {model.dof} "
            f"degrees of freedom: give {model.dof} known wheels (--analyze lists the sets "
            "that work)"
        )
        ok = False
    return tuple(w - 1 for w in wheels) if ok else None


def _model(robot, trailer):
    if robot is None or trailer is None:
        return None
    from mecanum.articulated import ArticulatedModel

    return ArticulatedModel.of(robot, trailer)


def _given(args: argparse.Namespace) -> set[str]:
    """The options written on the command line (``--flag`` or ``--flag=value``)."""
    return {token.split("=", 1)[0] for token in args.argv if token.startswith("--")}


# -- the command ----------------------------------------------------------------------------


def run_trailer(args: argparse.Namespace) -> int:
    """``mecanum trailer``: describe a scenario (--analyze), or drive robot and trailer."""
    if args.analyze:
        return _run_analyze(args)
    if args.dynamics:
        return _run_dynamics(args)
    problems: list[str] = []
    extra = [flag for flag in _DYNAMICS_ONLY if flag in _given(args)]
    if extra:
        problems.append(
            f"{', '.join(extra)} belong to a dynamics run: give --dynamics (and drop "
            "--rates, --known), or drop them"
        )
    missing = [flag for flag in _RUN_FLAGS if getattr(args, flag[2:].replace("-", "_")) is None]
    if missing:
        problems.append(
            f"a run needs {', '.join(_RUN_FLAGS)}; missing: {', '.join(missing)} "
            "(or give --analyze to describe the scenario)"
        )
    args.times = times(args, problems) if args.t_end is not None and args.dt is not None else None
    options = solver(args, args.times[2] if args.times else None, problems)
    pose0 = initial_pose(args, problems)
    beta0 = number(args.beta0, "--beta0", problems, " [rad]")
    theta0 = number(args.theta0, "--theta0", problems, " [rad]")
    out = out_path(args.out, "--out", problems, force=args.force) if args.out is not None else None
    robot = load_robot(args.robot, problems)
    trailer = _trailer(args, problems)
    model = _model(robot, trailer)
    rates = [
        expression(text, f"--rates[{i}]", problems) for i, text in enumerate(args.rates or (), 1)
    ]
    known = None
    if args.known is not None:
        n_rates = None if args.rates is None else len(args.rates)  # missing: reported above
        known = _known(args, model, problems, n_rates=n_rates)
    if (
        model is not None
        and model.fixed
        and beta0 is not None
        and theta0 is not None
        and beta0 != theta0
    ):
        problems.append(
            f"--beta0 {args.beta0} differs from --theta0 {args.theta0}, but the rod–trailer "
            f"joint of {args.trailer} is fixed (β = θ): give --theta0 only"
        )
    if problems:
        raise UsageError(problems=problems)

    # The known set is checked where the run starts: one that never determines the motion,
    # or not in the initial configuration, is bad input, decided before integrating.
    x0, y0, psi0 = pose0
    q0 = model.configuration(x=x0, y=y0, psi=psi0, beta=beta0, theta=theta0)
    try:
        model.check_known_set(known, q0)
    except SingularConfigurationError as exc:
        raise UsageError(f"--known {' '.join(args.known)}: {exc}") from exc

    from mecanum.articulated import simulate_trailer
    from mecanum.io.trailer_file import trailer_to_dict

    t_start, t_end, dt = args.times
    run = simulate_trailer(
        robot,
        trailer,
        rates,
        known=known,
        t_end=t_end,
        dt=dt,
        t_start=t_start,
        initial_pose=(x0, y0, psi0),
        beta0=beta0,
        theta0=theta0,
        **options,
    )
    psi_0, beta_0, theta_0 = (float(v) for v in model.angles(q0))
    inputs = {
        "trailer_source": args.trailer,
        "trailer": trailer_to_dict(trailer),
        "scenario": model.scenario,
        "rates": list(args.rates),
        "known_wheels": [k + 1 for k in known],
        "initial_state": {
            "x_m": x0,
            "y_m": y0,
            "psi_rad": psi_0,
            "beta_rad": beta_0,
            "theta_rad": theta_0,
        },
    }
    columns = run.columns()
    write_run(run, out, args, inputs, columns=columns)
    print(_summary(out, run, len(columns), fixed=model.fixed))
    return EXIT_OK


def _summary(out: Path, run, n_columns: int, *, fixed: bool) -> str:
    """The one line a run prints: rows, final pose and angles, the largest hitch angles."""
    import numpy as np

    def largest(a) -> float:  # the largest |angle| wrapped to (−π, π]
        return float(np.max(np.abs(np.angle(np.exp(1j * a)))))

    x, y, psi = run.pose[-1]
    hitch = f"|β − ψ| {fmt(largest(run.beta - run.pose[:, 2]))} rad"
    if not fixed:
        hitch += f", |β − θ| {fmt(largest(run.beta - run.theta))} rad"
    return (
        f"wrote {out} ({run.t.size} rows, {n_columns} columns); final pose x={fmt(x)} m, "
        f"y={fmt(y)} m, psi={fmt(psi)} rad; beta={fmt(run.beta[-1])} rad, "
        f"theta={fmt(run.theta[-1])} rad; max hitch angle {hitch}"
    )


def _run_analyze(args: argparse.Namespace) -> int:
    """``mecanum trailer --analyze``: the scenario in words."""
    problems: list[str] = []
    extra = [flag for flag in (*_RUN_ONLY, "--dynamics", *_DYNAMICS_ONLY) if flag in _given(args)]
    if extra:
        problems.append(
            f"--analyze describes the scenario and runs nothing: {', '.join(extra)} "
            "belong to a run (drop them, or drop --analyze)"
        )
    robot = load_robot(args.robot, problems)
    trailer = _trailer(args, problems)
    model = _model(robot, trailer)
    known = None if args.known is None else _known(args, model, problems, n_rates=None)
    if problems:
        raise UsageError(problems=problems)
    print(model.analyze(known))
    return EXIT_OK


# -- dynamics -------------------------------------------------------------------------------


def _dynamic_drive(args: argparse.Namespace, robot, problems: list[str]):
    """(kind, texts, inputs) of --torques / --voltages / --x --y [--psi], checked; or None."""
    given = _given(args)
    drives = [
        flag
        for flag, value in (
            ("--torques", args.torques),
            ("--voltages", args.voltages),
            ("--x/--y", args.x is not None or args.y is not None or args.psi is not None),
        )
        if value
    ]
    if len(drives) != 1:
        problems.append(
            "--dynamics needs exactly one drive: --torques E... (N·m), --voltages E... (V), "
            "one per robot wheel, or a prescribed robot motion --x E --y E [--psi E]"
            + (f"; got {', '.join(drives)}" if drives else "")
        )
        return None
    (drive,) = drives
    if drive == "--x/--y":
        missing = [f for f, v in (("--x", args.x), ("--y", args.y)) if v is None]
        if missing:
            problems.append(
                f"a prescribed robot motion needs --x E and --y E; missing: {', '.join(missing)}"
            )
        velocity = [f for f in ("--xdot0", "--ydot0", "--psidot0") if f in given]
        if velocity:
            problems.append(
                f"{', '.join(velocity)}: a prescribed robot motion gives its own initial "
                "velocity; drop them"
            )
        texts = {"--x": args.x, "--y": args.y, "--psi": "0" if args.psi is None else args.psi}
        for flag, text in texts.items():
            if text is not None:
                expression(text, flag, problems)
        return "trajectory", texts, None
    flag = drive
    texts = args.torques if flag == "--torques" else args.voltages
    exprs = [expression(text, f"{flag}[{i}]", problems) for i, text in enumerate(texts, 1)]
    kind = "torque" if flag == "--torques" else "voltage"
    if robot is not None:
        if len(texts) != robot.n_wheels:
            problems.append(
                f"{flag} gives {len(texts)} expression(s) but robot {robot.name!r} has "
                f"{robot.n_wheels} wheels; give one per robot wheel, in the order "
                f"1..{robot.n_wheels}"
            )
        if kind == "voltage":
            missing = wheels_without_motor(robot)
            if missing:
                problems.append(
                    f"--voltages: robot {robot.name!r} has no motor for wheel(s) "
                    f"{', '.join(missing)}: add [motor] (or [wheels.motor]) to the robot file "
                    "(docs/formats.md), or drive with --torques"
                )
    return kind, list(texts), exprs


def _run_dynamics(args: argparse.Namespace) -> int:
    """``mecanum trailer --dynamics``: robot and trailer under torques, voltages or a motion."""
    problems: list[str] = []
    given = _given(args)
    extra = [flag for flag in _KINEMATIC_ONLY if flag in given]
    if extra:
        problems.append(
            f"{', '.join(extra)} belong to a kinematic run (known wheel rates): drop them with "
            "--dynamics, which is driven by --torques, --voltages or --x/--y"
        )
    missing = [
        f for f in ("--t-end", "--dt", "--out") if getattr(args, f[2:].replace("-", "_")) is None
    ]
    if missing:
        problems.append(f"a dynamics run needs --t-end, --dt, --out; missing: {', '.join(missing)}")
    args.times = times(args, problems) if args.t_end is not None and args.dt is not None else None
    options = solver(args, args.times[2] if args.times else None, problems)
    pose0 = initial_pose(args, problems)
    vel0 = initial_velocity(args, problems)
    beta0 = number(args.beta0, "--beta0", problems, " [rad]")
    theta0 = number(args.theta0, "--theta0", problems, " [rad]")
    friction = number(args.bearing_friction, "--bearing-friction", problems, " [N·m·s/rad]")
    if friction is not None and not friction >= 0:
        problems.append(f"--bearing-friction must be >= 0 N·m·s/rad, got {args.bearing_friction}")
    out = out_path(args.out, "--out", problems, force=args.force) if args.out is not None else None
    robot = load_robot(args.robot, problems)
    trailer = _trailer(args, problems)
    drive = _dynamic_drive(args, robot, problems)
    model = None
    if robot is not None and trailer is not None:
        from mecanum.trailer_dynamics import TowingModel

        try:  # the masses the dynamics needs, in the library's words (the trailer's keys)
            model = TowingModel.of(robot, trailer)
        except InputError as exc:
            problems.extend(lines(exc))
    if (
        model is not None
        and model.kinematics.fixed
        and beta0 is not None
        and theta0 is not None
        and beta0 != theta0
    ):
        problems.append(
            f"--beta0 {args.beta0} differs from --theta0 {args.theta0}, but the rod–trailer "
            f"joint of {args.trailer} is fixed (β = θ): give --theta0 only"
        )
    if problems:
        raise UsageError(problems=problems)

    from mecanum.io.trailer_file import trailer_to_dict
    from mecanum.trailer_dynamics import simulate_towing

    kind, texts, exprs = drive
    t_start, t_end, dt = args.times
    keywords: dict = {}
    if kind == "trajectory":
        from mecanum.trajectory import ExpressionTrajectory

        keywords["robot_trajectory"] = ExpressionTrajectory.from_strings(
            texts["--x"], texts["--y"], texts["--psi"], names=tuple(texts)
        )
        if any(flag in given for flag in ("--x0", "--y0", "--psi0")):
            _check_initial_pose(keywords["robot_trajectory"], t_start, pose0, given)
            keywords["initial_pose"] = tuple(pose0)  # a check: it must match the motion
    else:
        keywords["torques" if kind == "torque" else "voltages"] = exprs
        keywords["initial_pose"] = tuple(pose0)
        keywords["initial_velocity_world"] = tuple(vel0)
    run = simulate_towing(
        robot,
        trailer,
        t_end=t_end,
        dt=dt,
        t_start=t_start,
        beta0=beta0,
        theta0=theta0,
        bearing_friction=friction,
        **keywords,
        **options,
    )
    x0, y0, psi_0 = (float(v) for v in run.pose[0])
    xd0, yd0, psid0 = (float(v) for v in run.velocity_world[0])
    inputs = {
        "trailer_source": args.trailer,
        "trailer": trailer_to_dict(trailer),
        "scenario": model.kinematics.scenario,
        "drive": kind,
        {"torque": "torques", "voltage": "voltages", "trajectory": "robot_trajectory"}[kind]: (
            {"x": texts["--x"], "y": texts["--y"], "psi": texts["--psi"]}
            if kind == "trajectory"
            else texts
        ),
        "bearing_friction_N_m_s_rad": friction,
        "initial_state": {
            "x_m": x0,
            "y_m": y0,
            "psi_rad": psi_0,
            "beta_rad": float(run.beta[0]),
            "theta_rad": float(run.theta[0]),
            "xdot_m_s": xd0,
            "ydot_m_s": yd0,
            "psidot_rad_s": psid0,
        },
    }
    columns = run.columns()
    write_run(run, out, args, inputs, columns=columns, extra={"checks": run.checks})
    x, y, psi = run.pose[-1]
    print(
        f"wrote {out} ({run.t.size} rows, {len(columns)} columns); final pose x={fmt(x)} m, "
        f"y={fmt(y)} m, psi={fmt(psi)} rad; beta={fmt(run.beta[-1])} rad, "
        f"theta={fmt(run.theta[-1])} rad; power balance error "
        f"{run.checks['power_balance_error']:.2g}"
    )
    return EXIT_OK


def _check_initial_pose(trajectory, t_start: float, pose0, given) -> None:
    """A prescribed motion fixes the initial pose: the --x0/--y0/--psi0 given must agree."""
    import numpy as np

    start = np.asarray(trajectory.pose(t_start), dtype=float)
    problems = [
        f"{flag} {value:g} differs from {source} at t = {t_start:g} s ({float(expected):g}): a "
        f"prescribed motion gives its own initial pose; leave {flag} out or make them agree"
        for flag, source, value, expected in zip(
            ("--x0", "--y0", "--psi0"), ("--x", "--y", "--psi"), pose0, start, strict=True
        )
        if flag in given and not np.isclose(value, expected, rtol=1e-12, atol=1e-12)
    ]
    if problems:
        raise UsageError(problems=problems)
