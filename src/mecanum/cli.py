"""The ``mecanum`` command line (``docs/cli.md``).

The command line only parses, checks, calls the library and writes files; the
physics lives in the library. Exit codes:

* 0 — success;
* 2 — invalid input: one ``mecanum: error: ...`` line per problem on stderr;
* 1 — a computation on valid input failed (integrator failure, divergence), with
  the time reached.

No traceback is printed unless ``--debug`` is given. Outputs are written only
after the computation succeeded, atomically (``mecanum.io.atomic``): a failed run
leaves no file behind.

Expressions and numbers may begin with a minus sign (``--rates -0.02+0.01*t 0.5``,
``--x0 -0.5``): every token after a flag that takes values is a value, up to the
next flag this command knows (:func:`_join_values`).

Start-up stays light: this module imports the standard library and
:mod:`mecanum.errors` only; each command imports what it needs when it runs:
``forward``, ``inverse`` and ``simulate`` never import matplotlib or sympy (sympy is
for ``equations`` only), and numba is loaded only by the compiled RK4 of
``simulate --method rk4``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from mecanum.errors import ComputationError, InputError, SingularConfigurationError

__all__ = ["EXIT_COMPUTATION", "EXIT_INPUT", "EXIT_OK", "main"]

EXIT_OK = 0
EXIT_COMPUTATION = 1
EXIT_INPUT = 2

#: The smallest --rtol: scipy's solve_ivp raises smaller values to 100 machine epsilons.
_MIN_RTOL = 100 * sys.float_info.epsilon

# Kinds of options, for _join_values.
_ONE = "one"  # takes exactly one value
_MANY = "many"  # takes one or more values
_SWITCH = "switch"  # takes none


class _UsageError(InputError):
    """Invalid command-line input; ``problems`` holds one line per problem."""

    def __init__(self, message: str | None = None, *, problems: Sequence[str] = ()):
        self.problems = tuple(problems) if problems else (message or "",)
        super().__init__("\n".join(self.problems))


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are exceptions, printed as one line by :func:`main`."""

    def error(self, message: str):  # type: ignore[override]
        command = self.prog.removeprefix("mecanum").strip()
        where = f"{command}: " if command else ""
        hint = f"mecanum {command} --help" if command else "mecanum --help"
        raise _UsageError(f"{where}{message} (see '{hint}')")


# -- the parser -----------------------------------------------------------------------------


class _Flags:
    """Adds options to a parser and remembers how many values each takes."""

    def __init__(self, parser: argparse.ArgumentParser, kinds: dict[str, str]):
        self.parser = parser
        self.kinds = kinds
        kinds.update({"-h": _SWITCH, "--help": _SWITCH, "--debug": _SWITCH})

    def one(self, flag: str, **kw: Any) -> None:
        self.parser.add_argument(flag, **kw)
        self.kinds[flag] = _ONE

    def many(self, flag: str, **kw: Any) -> None:
        self.parser.add_argument(flag, nargs="+", action="extend", **kw)
        self.kinds[flag] = _MANY


def _add_robot(f: _Flags) -> None:
    f.one(
        "--robot",
        default="thesis",
        metavar="R",
        help="a preset (thesis, nexus100, kiwi, x-drive) or a robot TOML file "
        "(docs/formats.md); default: thesis",
    )


def _add_times(f: _Flags) -> None:
    f.one("--t-end", required=True, metavar="T", help="end time [s]")
    f.one(
        "--dt",
        required=True,
        metavar="DT",
        help="output sampling interval [s]: rows at t_start, t_start + DT, ..., t_end",
    )
    f.one("--t-start", default="0", metavar="T0", help="start time [s]; default 0")


def _add_solver(f: _Flags) -> None:
    f.one(
        "--method",
        default="adaptive",
        choices=("adaptive", "rk4"),
        help="adaptive: DOP853, accurate to <= 1e-9 relative on smooth inputs (default); "
        "rk4: the thesis' fixed-step Runge-Kutta, needs --step",
    )
    f.one("--step", metavar="S", help="rk4 integration step [s], 0 < S <= DT")
    f.one("--rtol", metavar="RTOL", help="relative tolerance of the adaptive method; default 1e-12")


def _add_out(f: _Flags, *, required: bool = True, help: str = "output CSV file") -> None:
    f.one(
        "--out", required=required, metavar="F.csv", help=f"{help}; its JSON sidecar is F.csv.json"
    )


def _build_parser() -> tuple[_Parser, dict[str, dict[str, str]]]:
    """The parser, and for each command the kind of each of its options."""
    kinds: dict[str, dict[str, str]] = {"": {}}
    parser = _Parser(
        prog="mecanum",
        description="Model, simulate and verify omnidirectional (Mecanum / omni-wheel) robots.",
        epilog="Exit codes: 0 success, 2 invalid input, 1 computation failed. "
        "Details: docs/cli.md.",
        allow_abbrev=False,
    )
    top = _Flags(parser, kinds[""])
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    top.kinds["--version"] = _SWITCH
    from mecanum import __version__

    parser.add_argument("--version", action="version", version=f"mecanum {__version__}")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks of errors"
    )
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )

    def command(name: str, help: str, description: str) -> _Flags:
        p = sub.add_parser(
            name, help=help, description=description, parents=[common], allow_abbrev=False
        )
        kinds[name] = {}
        return _Flags(p, kinds[name])

    f = command(
        "forward",
        "drive with known wheel rates, integrate the motion",
        "Give the rates of the known wheels as expressions in t; integrate the pose and "
        "the other wheels' angles (forward kinematics, thesis §2.2).",
    )
    _add_robot(f)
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
    _add_times(f)
    f.one("--x0", default="0", metavar="X0", help="initial x [m]; default 0")
    f.one("--y0", default="0", metavar="Y0", help="initial y [m]; default 0")
    f.one("--psi0", default="0", metavar="PSI0", help="initial heading psi [rad]; default 0")
    _add_solver(f)
    _add_out(f)
    f.parser.set_defaults(handler=_cmd_forward)

    f = command(
        "inverse",
        "follow a trajectory, compute the wheel rates and angles",
        "Give the pose x(t), y(t), psi(t) of the centre of mass as expressions in t; "
        "compute the wheel rates (inverse kinematics) and integrate the wheel angles.",
    )
    _add_robot(f)
    f.one("--x", required=True, metavar="E", help="x(t) [m], an expression in t")
    f.one("--y", required=True, metavar="E", help="y(t) [m], an expression in t")
    f.one("--psi", default="0", metavar="E", help="psi(t) [rad], an expression in t; default 0")
    _add_times(f)
    _add_solver(f)
    _add_out(f)
    f.parser.set_defaults(handler=_cmd_inverse)

    f = command(
        "simulate",
        "drive with wheel torques or motor voltages, integrate the dynamics",
        "Give the torque on every wheel, or the voltage of every motor, as expressions in "
        "t; integrate the robot's dynamics (docs/theory/dynamics.md (D7)) with the no-slip "
        "roller constraints, and report the traction forces against the friction limit.",
    )
    _add_robot(f)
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
    _add_times(f)
    f.one("--x0", default="0", metavar="X0", help="initial x [m]; default 0")
    f.one("--y0", default="0", metavar="Y0", help="initial y [m]; default 0")
    f.one("--psi0", default="0", metavar="PSI0", help="initial heading psi [rad]; default 0")
    f.one("--xdot0", default="0", metavar="V", help="initial world velocity x' [m/s]; default 0")
    f.one("--ydot0", default="0", metavar="V", help="initial world velocity y' [m/s]; default 0")
    f.one("--psidot0", default="0", metavar="W", help="initial yaw rate psi' [rad/s]; default 0")
    _add_solver(f)
    f.one(
        "--mu",
        metavar="MU",
        help="friction coefficient between rollers and ground, > 0, for the slip check; "
        "default the robot file's friction_coefficient (none: no check)",
    )
    _add_out(f)
    f.parser.set_defaults(handler=_cmd_simulate)

    f = command(
        "equations",
        "print the equations of motion, derived symbolically",
        "Derive the robot's equations of motion with Lagrange's method and multipliers "
        "(thesis §2.4, corrected: ERRATA D1-D4) and print them as Markdown or LaTeX.",
    )
    _add_robot(f)
    f.one(
        "--format",
        default="markdown",
        choices=("markdown", "latex"),
        help="markdown (default: headings and $$...$$ maths) or latex (a document body)",
    )
    f.one("--out", metavar="FILE", help="write to FILE instead of printing")
    f.parser.set_defaults(handler=_cmd_equations)

    f = command(
        "layout",
        "what a wheel layout can do: degrees of freedom, conditioning",
        "Describe the robot's kinematics in words: the motions its wheels control, the "
        "conditioning of the wheel Jacobian, uncontrolled motions and the compatibility "
        "relations among the wheel rates (docs/theory/kinematics.md (K10)).",
    )
    _add_robot(f)
    f.kinds["--json"] = _SWITCH
    f.parser.add_argument("--json", action="store_true", help="print the report as JSON")
    f.parser.set_defaults(handler=_cmd_layout)

    f = command(
        "demo",
        "reproduce the thesis, corrected: report, figures and CSV",
        "Run the thesis' examples with the corrected physics and write DIR/report.html "
        "with its figures and CSV files.",
    )
    f.one("--out", default="out", metavar="DIR", help="output directory; default out")
    f.parser.set_defaults(handler=_cmd_demo)

    f = command(
        "roller-study",
        "the effect of the roller angle (thesis Table 2.1, corrected)",
        "Sweep the roller angle delta of the robot's wheels and tabulate its effect "
        "(thesis §2.3, Table 2.1; see ERRATA).",
    )
    _add_robot(f)
    f.many("--deltas-deg", metavar="D", help="roller angles to study [deg]")
    _add_out(f, required=False, help="write the table as CSV")
    f.one("--figure", metavar="F.png", help="write a figure of the study")
    f.parser.set_defaults(handler=_cmd_roller_study)
    return parser, kinds


def _join_values(argv: Sequence[str], kinds: dict[str, dict[str, str]]) -> list[str]:
    """argv with every option value attached to its flag (``--x0=-0.5``).

    argparse takes a token that starts with ``-`` for an option unless it looks
    like a plain negative number, so ``--rates -0.02+0.01*t`` or ``--x -t`` would
    fail. Here every token after a flag that takes values is a value, up to the
    next flag the command knows (or ``--``); each becomes ``--flag=value``, which
    argparse never misreads. A flag without a value is left alone for argparse
    to report.
    """
    out: list[str] = []
    known = kinds[""]
    in_command = False
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--":
            out.extend(argv[i:])
            break
        if not in_command and not token.startswith("-") and token in kinds:
            known = kinds[token]
            in_command = True
            out.append(token)
            i += 1
            continue
        kind = known.get(token)
        if kind == _ONE and i + 1 < len(argv) and not _is_flag(argv[i + 1], known):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        if kind == _MANY:
            j = i + 1
            while j < len(argv) and not _is_flag(argv[j], known):
                out.append(f"{token}={argv[j]}")
                j += 1
            if j > i + 1:
                i = j
                continue
        out.append(token)
        i += 1
    return out


def _is_flag(token: str, known: dict[str, str]) -> bool:
    """Whether ``token`` is ``--`` or an option of the command (``--out`` or ``--out=F``)."""
    return token == "--" or token in known or token.split("=", 1)[0] in known


# -- checks ---------------------------------------------------------------------------------


def _number(text: str | None, flag: str, problems: list[str], unit: str = "") -> float | None:
    """``text`` as a finite float, or None with a problem recorded."""
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        problems.append(f"{flag} must be a number{unit}, got {text!r}")
        return None
    if not math.isfinite(value):
        problems.append(f"{flag} must be a finite number{unit}, got {text!r}")
        return None
    return value


def _times(args: argparse.Namespace, problems: list[str]) -> tuple[float, float, float] | None:
    from mecanum.simulate import MAX_OUTPUT_ROWS

    n = len(problems)
    t_start = _number(args.t_start, "--t-start", problems, " [s]")
    t_end = _number(args.t_end, "--t-end", problems, " [s]")
    dt = _number(args.dt, "--dt", problems, " [s]")
    if dt is not None and not dt > 0:
        problems.append(f"--dt must be > 0 s, got {args.dt}")
    if t_start is not None and t_end is not None and not t_end > t_start:
        problems.append(
            f"--t-end ({args.t_end} s) must be greater than --t-start ({args.t_start} s)"
        )
    if len(problems) > n:
        return None
    ratio = (t_end - t_start) / dt
    # Same count as mecanum.simulate.output_times: k + 1 grid rows, plus t_end if off-grid.
    if not math.isfinite(ratio) or math.floor(ratio * (1 + 1e-12)) + 2 > MAX_OUTPUT_ROWS:
        problems.append(
            f"--t-end, --t-start, --dt: (t_end - t_start)/dt = {ratio:.4g} would "
            f"give more than {MAX_OUTPUT_ROWS:,} rows; choose a larger --dt"
        )
        return None
    return t_start, t_end, dt


def _solver(args: argparse.Namespace, dt: float | None, problems: list[str]) -> dict[str, Any]:
    from mecanum.simulate import DEFAULT_RTOL

    options: dict[str, Any] = {"method": args.method}
    step = _number(args.step, "--step", problems, " [s]")
    rtol = _number(args.rtol, "--rtol", problems)
    if args.method == "rk4":
        if args.step is None:
            problems.append(
                "--method rk4 needs --step S, the fixed integration step [s], 0 < S <= --dt"
            )
        elif step is not None:
            if not step > 0:
                problems.append(f"--step must be > 0 s, got {args.step}")
            elif dt is not None and step > dt:
                problems.append(f"--step ({args.step} s) must be <= --dt ({args.dt} s)")
        if args.rtol is not None:
            problems.append("--rtol applies to --method adaptive only; rk4 takes --step")
        options["step"] = step
    else:
        if args.step is not None:
            problems.append(
                "--step applies to --method rk4 only; the adaptive method "
                "chooses its own steps (use --rtol)"
            )
        if rtol is not None and not _MIN_RTOL <= rtol < 1:
            problems.append(f"--rtol must be in [{_MIN_RTOL:.3g}, 1), got {args.rtol}")
        options["rtol"] = DEFAULT_RTOL if rtol is None else rtol
    return options


def _out_path(text: str, flag: str, problems: list[str]) -> Path | None:
    from mecanum.io.atomic import check_output_path

    try:
        return check_output_path(text, what=flag)
    except InputError as exc:
        problems.append(str(exc))
        return None


def _robot(text: str, problems: list[str]):
    from mecanum.io.robot_file import load_robot

    try:
        return load_robot(text)
    except InputError as exc:
        lines = _lines(exc)
        if len(lines) == 1 and not Path(text).is_file():  # not found: say which flag
            lines = [f"--robot {lines[0]}"]
        problems.extend(lines)
        return None


def _expression(text: str, name: str, problems: list[str]):
    from mecanum.expressions import parse_expression

    try:
        return parse_expression(text, name=name)
    except InputError as exc:
        problems.extend(_lines(exc))
        return None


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


def _lines(exc: BaseException) -> list[str]:
    problems = getattr(exc, "problems", None)
    if problems:
        return [str(p) for p in problems]
    return str(exc).splitlines() or [type(exc).__name__]


def _fmt(value: float) -> str:
    return f"{float(value) + 0.0:.6g}"


# -- commands -------------------------------------------------------------------------------


def _write_run(
    run,
    out: Path,
    args: argparse.Namespace,
    inputs: dict[str, Any],
    *,
    columns: dict[str, Any] | None = None,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write ``columns`` (default ``run.columns()``) and the sidecar; exit 2 if it fails."""
    from mecanum.io.results import robot_to_dict, write_timeseries_csv

    t_start, t_end, dt = args.times
    sidecar = {
        "command": ["mecanum", *args.argv],
        "subcommand": args.command,
        "robot_source": args.robot,
        "robot": robot_to_dict(run.robot),
        **inputs,
        "t_start_s": t_start,
        "t_end_s": t_end,
        "dt_s": dt,
        "solver": run.solver,
        **(extra or {}),
    }
    try:
        write_timeseries_csv(out, run.columns() if columns is None else columns, sidecar)
    except OSError as exc:
        raise _UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    return out


def _cmd_forward(args: argparse.Namespace) -> int:
    problems: list[str] = []
    args.times = _times(args, problems)
    solver = _solver(args, args.times[2] if args.times else None, problems)
    pose0 = [_number(getattr(args, k), f"--{k}", problems) for k in ("x0", "y0", "psi0")]
    out = _out_path(args.out, "--out", problems)
    robot = _robot(args.robot, problems)
    rates = [_expression(text, f"--rates[{i}]", problems) for i, text in enumerate(args.rates, 1)]
    known = _known(args, robot, problems)
    if problems:
        raise _UsageError(problems=problems)
    # A known set that cannot determine the motion is bad input, decided before integrating.
    from mecanum.kinematics import KinematicModel

    try:
        KinematicModel.of(robot).solver(known)
    except SingularConfigurationError as exc:
        raise _UsageError(f"--known {' '.join(str(k + 1) for k in known)}: {exc}") from exc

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
        **solver,
    )
    inputs = {
        "rates": list(args.rates),
        "known_wheels": [k + 1 for k in known],
        "initial_pose": {"x_m": pose0[0], "y_m": pose0[1], "psi_rad": pose0[2]},
    }
    _write_run(run, out, args, inputs)
    x, y, psi = run.pose[-1]
    print(
        f"wrote {out} ({run.t.size} rows, {len(run.columns())} columns); final pose "
        f"x={_fmt(x)} m, y={_fmt(y)} m, psi={_fmt(psi)} rad"
    )
    return EXIT_OK


def _cmd_inverse(args: argparse.Namespace) -> int:
    problems: list[str] = []
    args.times = _times(args, problems)
    solver = _solver(args, args.times[2] if args.times else None, problems)
    out = _out_path(args.out, "--out", problems)
    robot = _robot(args.robot, problems)
    texts = {"--x": args.x, "--y": args.y, "--psi": args.psi}
    for flag, text in texts.items():
        _expression(text, flag, problems)  # every bad expression reported, not just the first
    if problems:
        raise _UsageError(problems=problems)

    from mecanum.simulate import inverse_trajectory
    from mecanum.trajectory import ExpressionTrajectory

    trajectory = ExpressionTrajectory.from_strings(args.x, args.y, args.psi, names=tuple(texts))
    t_start, t_end, dt = args.times
    run = inverse_trajectory(robot, trajectory, t_end=t_end, dt=dt, t_start=t_start, **solver)
    _write_run(run, out, args, {"trajectory": {"x": args.x, "y": args.y, "psi": args.psi}})
    rates = abs(run.wheel_rates)
    row, wheel = divmod(int(rates.argmax()), rates.shape[1])
    print(
        f"wrote {out} ({run.t.size} rows, {len(run.columns())} columns); max |wheel rate| "
        f"{_fmt(rates[row, wheel])} rad/s (wheel {wheel + 1} at t={_fmt(run.t[row])} s)"
    )
    return EXIT_OK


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
    exprs = [_expression(text, f"{flag}[{i}]", problems) for i, text in enumerate(texts, 1)]
    drive = "torque" if flag == "--torques" else "voltage"
    if robot is not None:
        if len(texts) != robot.n_wheels:
            problems.append(
                f"{flag} gives {len(texts)} expression(s) but robot {robot.name!r} has "
                f"{robot.n_wheels} wheels; give one per wheel, in the order 1..{robot.n_wheels}"
            )
        if drive == "voltage":
            missing = [
                f"{i + 1} ({w.name})"
                for i, w in enumerate(robot.wheels)
                if robot.motor_of(i) is None
            ]
            if missing:
                problems.append(
                    f"--voltages: robot {robot.name!r} has no motor for wheel(s) "
                    f"{', '.join(missing)}: add [motor] (or [wheels.motor]) to the robot file "
                    "(docs/formats.md), or drive with --torques"
                )
    return drive, exprs


def _mass_properties(robot, problems: list[str]) -> None:
    """Record that dynamics cannot run without [body], in the library's words."""
    from mecanum.dynamics.reduced import MassProperties

    try:
        MassProperties.of(robot)
    except InputError as exc:
        problems.extend(_lines(exc))


def _friction(args: argparse.Namespace, robot, problems: list[str]):
    """(μ, where it came from) for the slip check, or None; the loads checked beforehand."""
    mu = _number(args.mu, "--mu", problems)
    if mu is not None and not mu > 0:
        problems.append(f"--mu must be > 0 (the friction coefficient), got {args.mu}")
        return None
    if args.mu is not None and mu is None:
        return None
    if mu is not None:
        source = "--mu"
    elif robot is not None and robot.friction_coefficient is not None:
        mu, source = robot.friction_coefficient, "robot"
    else:
        return None
    if robot is not None and robot.body is not None:
        from mecanum.dynamics.traction import static_normal_loads

        try:
            static_normal_loads(robot)
        except InputError as exc:
            problems.extend(_lines(exc))
            return None
    return mu, source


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
            f"wheel {i + 1} ({wheel.name}) slips from t = {_fmt(run.t[first])} s: "
            f"|λ| reaches {peak:.3g} μN ({np.max(np.abs(run.traction[:, i])):.3g} N > "
            f"μN = {limit:.3g} N)"
        )
    return lines


def _cmd_simulate(args: argparse.Namespace) -> int:
    problems: list[str] = []
    args.times = _times(args, problems)
    solver = _solver(args, args.times[2] if args.times else None, problems)
    pose0 = [_number(getattr(args, k), f"--{k}", problems) for k in ("x0", "y0", "psi0")]
    vel0 = [_number(getattr(args, k), f"--{k}", problems) for k in ("xdot0", "ydot0", "psidot0")]
    out = _out_path(args.out, "--out", problems)
    robot = _robot(args.robot, problems)
    drive = _drive(args, robot, problems)
    if robot is not None:
        _mass_properties(robot, problems)
    friction = _friction(args, robot, problems)
    if problems:
        raise _UsageError(problems=problems)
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
        **solver,
    )
    columns = run.columns()
    traction = None
    warnings: list[str] = []
    if friction is not None:
        from mecanum.dynamics.traction import check_traction

        mu, source = friction
        report = check_traction(robot, run.t, run.traction, friction_coefficient=mu)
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
    _write_run(run, out, args, inputs, columns=columns, extra=extra)
    x, y, psi = run.pose[-1]
    print(
        f"wrote {out} ({run.t.size} rows, {len(columns)} columns); final pose "
        f"x={_fmt(x)} m, y={_fmt(y)} m, psi={_fmt(psi)} rad; power balance error "
        f"{run.checks['power_balance_error']:.2g}"
        + ("" if friction is None else f"; slip check with μ = {_fmt(friction[0])}")
    )
    for line in warnings:
        print(f"mecanum: warning: {line}", file=sys.stderr)
    return EXIT_OK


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


def _cmd_equations(args: argparse.Namespace) -> int:
    problems: list[str] = []
    out = _out_path(args.out, "--out", problems) if args.out else None
    robot = _robot(args.robot, problems)
    if robot is not None:
        _mass_properties(robot, problems)
    if problems:
        raise _UsageError(problems=problems)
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
        raise _UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    print(f"wrote {out} ({args.format}, {text.count(chr(10))} lines)")
    return EXIT_OK


def _cmd_layout(args: argparse.Namespace) -> int:
    problems: list[str] = []
    robot = _robot(args.robot, problems)
    if problems:
        raise _UsageError(problems=problems)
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


def _cmd_demo(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if not out.parent.is_dir():
        raise _UsageError(f"--out {out}: directory {out.parent} does not exist")
    if out.exists() and not out.is_dir():
        raise _UsageError(f"--out {out} is a file; give a directory")
    # Imported here, not at start-up: the report needs matplotlib. build_demo creates the
    # directory and writes every file atomically.
    from mecanum.report.demo import build_demo

    report = build_demo(out)
    print(f"wrote {report}")
    return EXIT_OK


def _cmd_roller_study(args: argparse.Namespace) -> int:
    problems: list[str] = []
    robot = _robot(args.robot, problems)
    deltas = None
    if args.deltas_deg is not None:
        deltas = [_number(d, "--deltas-deg", problems, " [deg]") for d in args.deltas_deg]
    out = _out_path(args.out, "--out", problems) if args.out else None
    figure = _out_path(args.figure, "--figure", problems) if args.figure else None
    if figure is not None and figure.suffix.lower() not in (".png", ".svg", ".pdf"):
        problems.append(f"--figure {figure}: give a .png, .svg or .pdf file")
    if problems:
        raise _UsageError(problems=problems)

    from mecanum.studies.roller_angle import format_table, roller_study

    result = roller_study(robot, **({} if deltas is None else {"deltas_deg": deltas}))
    image = None
    if figure is not None:  # rendered before any file is written
        import io

        from mecanum.plotting import plot_roller_study

        fig = plot_roller_study(result)[0].figure
        buffer = io.BytesIO()
        fig.savefig(buffer, format=figure.suffix.lower().lstrip("."), metadata={})
        image = buffer.getvalue()
    written = []
    if out is not None:
        from mecanum.io.results import robot_to_dict, write_timeseries_csv

        sidecar = {
            "command": ["mecanum", *args.argv],
            "subcommand": args.command,
            "robot_source": args.robot,
            "robot": robot_to_dict(robot),
            "rollers": "(delta, -delta, -delta, delta)",
            "deltas_deg": list(result.rates.delta_deg),
        }
        write_timeseries_csv(out, result.columns(), sidecar)
        written.append(str(out))
    if image is not None:
        from mecanum.io.atomic import atomic_write_bytes

        atomic_write_bytes(figure, image)
        written.append(str(figure))
    print(format_table(result))
    if written:
        print(f"wrote {', '.join(written)}")
    return EXIT_OK


# -- entry point ----------------------------------------------------------------------------


def _error(line: str) -> None:
    print(f"mecanum: error: {line}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name.

    Returns
    -------
    int
        0 success, 2 invalid input, 1 a computation that failed.

    Examples
    --------
    >>> main(["forward", "--rates", "0", "t", "--t-end", "1", "--dt", "0.5", "--out", "/no/x.csv"])
    2
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv[: argv.index("--")] if "--" in argv else "--debug" in argv
    parser, kinds = _build_parser()
    try:
        try:
            args = parser.parse_args(_join_values(argv, kinds))
        except SystemExit as exc:  # --help, --version
            return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_INPUT
        args.argv = argv
        handler: Callable[[argparse.Namespace], int] = args.handler
        return handler(args)
    except InputError as exc:
        if debug:
            raise
        for line in _lines(exc):
            _error(line)
        return EXIT_INPUT
    except ComputationError as exc:
        if debug:
            raise
        for line in _lines(exc):
            _error(line)
        return EXIT_COMPUTATION
    except KeyboardInterrupt:
        if debug:
            raise
        _error("interrupted")
        return 130
    except Exception as exc:  # a bug: say so in one line, never a traceback without --debug
        if debug:
            raise
        _error(
            f"internal error: {type(exc).__name__}: {exc} (run with --debug for the "
            "traceback, and please report it)"
        )
        return EXIT_COMPUTATION


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
