"""The robot–trailer command: ``trailer`` (``docs/cli.md``, thesis §2.6).

``mecanum trailer --analyze`` describes a scenario in words (degrees of freedom, the sets of
known wheels that determine the motion, where they stop doing so); without it the command
drives robot and trailer with the rates of the known wheels and writes the motion
(:func:`mecanum.articulated.simulate_trailer`). The known set is checked at the initial
configuration before anything is integrated: a set that never works, or does not work
there, is invalid input (exit 2); a singular configuration reached during the run is a
failed computation (exit 1) with the time and the angles. With ``--dynamics`` the command
integrates the dynamics of robot and trailer (:func:`mecanum.trailer_dynamics.simulate_towing`)
under robot wheel torques, motor voltages or a prescribed robot motion. The handlers
translate the command line into :class:`~mecanum.jobs.TrailerAnalysisJob`,
:class:`~mecanum.jobs.TrailerJob` or :class:`~mecanum.jobs.TowingJob`; which flags belong
to which of the three is the command line's to say.
"""

from __future__ import annotations

import argparse
import math

from mecanum.cli._common import (
    EXIT_OK,
    GRID,
    POSE,
    SOLVER,
    VELOCITY,
    Commands,
    Translation,
    add_initial_pose,
    add_initial_velocity,
    add_out,
    add_robot,
    add_solver,
    add_wheel_speeds,
    flags,
    write_csv,
    wrote,
)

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
    add_wheel_speeds(f)
    f.parser.set_defaults(handler=run_trailer)


#: The flag of each field of the jobs.
_NAMES = {
    **flags(
        "robot",
        "trailer",
        "scenario",
        "rates",
        "known",
        "beta0",
        "theta0",
        "torques",
        "voltages",
        "x",
        "y",
        "psi",
        "bearing_friction",
        "analyze",
        "dynamics",
    ),
    **GRID,
    **SOLVER,
    **POSE,
    **VELOCITY,
}


def _scenario(cli: Translation) -> int | None:
    """The scenario number of --scenario (None if not given or not 1..4)."""
    text = cli.args.scenario
    if text is None:
        return None
    if text.strip() in ("1", "2", "3", "4"):
        return int(text.strip())
    cli.problems.append(f"--scenario must be 1, 2, 3 or 4, got {text!r}")
    return None


def _trailer(cli: Translation) -> dict:
    """The trailer fields: the trailer, its file, the scenario it must be."""
    scenario = _scenario(cli)
    trailer = cli.trailer()
    if cli.args.scenario is not None and scenario is None:
        # The user meant another trailer: checks against this one would only add noise.
        trailer = cli.unreadable("trailer")
    return {"trailer": trailer, "trailer_source": cli.args.trailer, "scenario": scenario}


def _integration(cli: Translation) -> dict:
    """The grid and the integrator; a missing --t-end or --dt (reported) is NaN to the job."""
    fields = cli.integration()
    return {k: math.nan if v is None and k in ("t_end", "dt") else v for k, v in fields.items()}


def _robot(cli: Translation) -> dict:
    return {"robot": cli.robot(), "robot_source": cli.args.robot}


def run_trailer(args: argparse.Namespace) -> int:
    """``mecanum trailer``: describe a scenario (--analyze), or drive robot and trailer."""
    if args.analyze:
        return _run_analyze(args)
    if args.dynamics:
        return _run_dynamics(args)
    from mecanum.jobs import TrailerJob

    cli = Translation(args, _NAMES)
    given = cli.given()
    extra = [flag for flag in _DYNAMICS_ONLY if flag in given]
    if extra:
        cli.problems.append(
            f"{', '.join(extra)} belong to a dynamics run: give --dynamics (and drop "
            "--rates, --known), or drop them"
        )
    missing = [flag for flag in _RUN_FLAGS if getattr(args, flag[2:].replace("-", "_")) is None]
    if missing:
        cli.problems.append(
            f"a run needs {', '.join(_RUN_FLAGS)}; missing: {', '.join(missing)} "
            "(or give --analyze to describe the scenario)"
        )
        cli.failed |= {flag[2:].replace("-", "_") for flag in missing}
    fields = _integration(cli)
    pose = {k: cli.number(k) for k in POSE}
    angles = {k: cli.number(k, " [rad]") for k in ("beta0", "theta0")}
    out = cli.out()
    robot = _robot(cli)
    trailer = _trailer(cli)
    known = cli.wheels("known")
    result = cli.run(
        lambda: TrailerJob(
            **robot,
            **trailer,
            rates=tuple(args.rates or ()),
            known=known or (),
            **fields,
            **pose,
            **angles,
        )
    )
    write_csv(out, result, args)
    print(f"{wrote(out, result)}; {result.summary[0]}")
    return EXIT_OK


def _run_analyze(args: argparse.Namespace) -> int:
    """``mecanum trailer --analyze``: the scenario in words."""
    from mecanum.jobs import TrailerAnalysisJob

    cli = Translation(args, _NAMES)
    given = cli.given()
    extra = [flag for flag in (*_RUN_ONLY, "--dynamics", *_DYNAMICS_ONLY) if flag in given]
    if extra:
        cli.problems.append(
            f"--analyze describes the scenario and runs nothing: {', '.join(extra)} "
            "belong to a run (drop them, or drop --analyze)"
        )
    robot = _robot(cli)
    trailer = _trailer(cli)
    known = cli.wheels("known")
    result = cli.run(lambda: TrailerAnalysisJob(**robot, **trailer, known=known))
    print(result.summary[0])
    return EXIT_OK


def _run_dynamics(args: argparse.Namespace) -> int:
    """``mecanum trailer --dynamics``: robot and trailer under torques, voltages or a motion."""
    from mecanum.jobs import TowingJob

    cli = Translation(args, _NAMES)
    given = cli.given()
    extra = [flag for flag in _KINEMATIC_ONLY if flag in given]
    if extra:
        cli.problems.append(
            f"{', '.join(extra)} belong to a kinematic run (known wheel rates): drop them with "
            "--dynamics, which is driven by --torques, --voltages or --x/--y"
        )
    missing = [
        f for f in ("--t-end", "--dt", "--out") if getattr(args, f[2:].replace("-", "_")) is None
    ]
    if missing:
        cli.problems.append(
            f"a dynamics run needs --t-end, --dt, --out; missing: {', '.join(missing)}"
        )
        cli.failed |= {flag[2:].replace("-", "_") for flag in missing}
    fields = _integration(cli)
    # Given or not matters: a prescribed motion brings its own initial pose and velocity.
    state = {k: cli.number(k) if _NAMES[k] in given else None for k in (*POSE, *VELOCITY)}
    angles = {k: cli.number(k, " [rad]") for k in ("beta0", "theta0")}
    friction = cli.number("bearing_friction", " [N·m·s/rad]")
    out = cli.out()
    robot = _robot(cli)
    trailer = _trailer(cli)
    result = cli.run(
        lambda: TowingJob(
            **robot,
            **trailer,
            torques=None if args.torques is None else tuple(args.torques),
            voltages=None if args.voltages is None else tuple(args.voltages),
            x=args.x,
            y=args.y,
            psi=args.psi,
            bearing_friction=friction,
            **fields,
            **state,
            **angles,
        )
    )
    write_csv(out, result, args)
    print(f"{wrote(out, result)}; {result.summary[0]}")
    return EXIT_OK
