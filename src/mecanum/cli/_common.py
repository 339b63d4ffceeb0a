"""What every command shares: option helpers, input checks, output writing, summary formats.

The options (robot, time grid, integrator, initial state, output file) are added through
:class:`Flags`, which remembers how many values each option takes so that
:func:`join_values` can attach values that begin with a minus sign to their flag. The
checks collect one line per problem in a list; a command raises :class:`UsageError`
with all of them at once. The library is imported inside the helpers, on use, so that
importing the command line stays light.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mecanum.errors import InputError

EXIT_OK = 0
EXIT_COMPUTATION = 1
EXIT_INPUT = 2

#: The smallest --rtol: scipy's solve_ivp raises smaller values to 100 machine epsilons.
MIN_RTOL = 100 * sys.float_info.epsilon

# Kinds of options, for join_values.
ONE = "one"  # takes exactly one value
MANY = "many"  # takes one or more values
SWITCH = "switch"  # takes none


class UsageError(InputError):
    """Invalid command-line input; ``problems`` holds one line per problem."""

    def __init__(self, message: str | None = None, *, problems: Sequence[str] = ()):
        self.problems = tuple(problems) if problems else (message or "",)
        super().__init__("\n".join(self.problems))


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are exceptions, printed as one line by ``main``."""

    def error(self, message: str):  # type: ignore[override]
        command = self.prog.removeprefix("mecanum").strip()
        where = f"{command}: " if command else ""
        hint = f"mecanum {command} --help" if command else "mecanum --help"
        raise UsageError(f"{where}{message} (see '{hint}')")

    def parse_args(self, args=None, namespace=None):  # type: ignore[override]
        # argparse reports unknown arguments from the top-level parser, without the
        # command they were given to: name it, and point to that command's --help.
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            command = getattr(parsed, "command", None)
            where = f"{command}: " if command else ""
            hint = f"mecanum {command} --help" if command else "mecanum --help"
            raise UsageError(f"{where}unrecognized arguments: {' '.join(extras)} (see '{hint}')")
        return parsed


# -- building the parser --------------------------------------------------------------------


class Flags:
    """Adds options to a parser and remembers how many values each takes."""

    def __init__(self, parser: argparse.ArgumentParser, kinds: dict[str, str]):
        self.parser = parser
        self.kinds = kinds
        kinds.update({"-h": SWITCH, "--help": SWITCH, "--debug": SWITCH})

    def one(self, flag: str, **kw: Any) -> None:
        self.parser.add_argument(flag, **kw)
        self.kinds[flag] = ONE

    def many(self, flag: str, **kw: Any) -> None:
        self.parser.add_argument(flag, nargs="+", action="extend", **kw)
        self.kinds[flag] = MANY

    def switch(self, flag: str, **kw: Any) -> None:
        self.parser.add_argument(flag, action="store_true", **kw)
        self.kinds[flag] = SWITCH


class Commands:
    """The sub-commands of the parser and, per command, the kind of each of its options."""

    def __init__(self, subparsers: Any, kinds: dict[str, dict[str, str]]):
        self.subparsers = subparsers
        self.kinds = kinds
        self.common = argparse.ArgumentParser(add_help=False)
        self.common.add_argument(
            "--debug",
            action="store_true",
            default=argparse.SUPPRESS,
            help="show tracebacks of errors",
        )

    def add(self, name: str, help: str, description: str) -> Flags:
        """A new command ``name``; its options are added through the returned :class:`Flags`."""
        p = self.subparsers.add_parser(
            name, help=help, description=description, parents=[self.common], allow_abbrev=False
        )
        self.kinds[name] = {}
        return Flags(p, self.kinds[name])


def add_robot(f: Flags) -> None:
    f.one(
        "--robot",
        default="thesis",
        metavar="R",
        help="a preset (thesis, nexus100, kiwi, x-drive) or a robot TOML file "
        "(docs/formats.md); default: thesis",
    )


def add_times(f: Flags) -> None:
    f.one("--t-end", required=True, metavar="T", help="end time [s]")
    f.one(
        "--dt",
        required=True,
        metavar="DT",
        help="output sampling interval [s]: rows at t_start, t_start + DT, ..., t_end",
    )
    f.one("--t-start", default="0", metavar="T0", help="start time [s]; default 0")


def add_initial_pose(f: Flags) -> None:
    f.one("--x0", default="0", metavar="X0", help="initial x [m]; default 0")
    f.one("--y0", default="0", metavar="Y0", help="initial y [m]; default 0")
    f.one("--psi0", default="0", metavar="PSI0", help="initial heading psi [rad]; default 0")


def add_initial_velocity(f: Flags) -> None:
    f.one("--xdot0", default="0", metavar="V", help="initial world velocity x' [m/s]; default 0")
    f.one("--ydot0", default="0", metavar="V", help="initial world velocity y' [m/s]; default 0")
    f.one("--psidot0", default="0", metavar="W", help="initial yaw rate psi' [rad/s]; default 0")


def add_solver(f: Flags) -> None:
    f.one(
        "--method",
        default="adaptive",
        choices=("adaptive", "rk4"),
        help="adaptive: DOP853, accurate to <= 1e-9 relative on smooth inputs (default); "
        "rk4: the thesis' fixed-step Runge-Kutta, needs --step",
    )
    f.one("--step", metavar="S", help="rk4 integration step [s], 0 < S <= DT")
    f.one("--rtol", metavar="RTOL", help="relative tolerance of the adaptive method; default 1e-12")


def add_out(f: Flags, *, required: bool = True, help: str = "output CSV file") -> None:
    f.one(
        "--out", required=required, metavar="F.csv", help=f"{help}; its JSON sidecar is F.csv.json"
    )
    add_force(f)


def add_force(f: Flags) -> None:
    """``--force``: outputs that exist already are replaced instead of refused."""
    if "--force" not in f.kinds:
        f.switch("--force", help="replace output files that exist already (default: refuse)")


# -- values that begin with a minus sign ----------------------------------------------------


def join_values(argv: Sequence[str], kinds: dict[str, dict[str, str]]) -> list[str]:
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
        if kind == ONE and i + 1 < len(argv) and not _is_flag(argv[i + 1], known):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        if kind == MANY:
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


# -- checks: each records its problems and returns None where the input is bad --------------


def number(text: str | None, flag: str, problems: list[str], unit: str = "") -> float | None:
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


def positive(text: str | None, flag: str, problems: list[str], unit: str = "") -> float | None:
    """``text`` as a finite float > 0 (``unit`` the bare unit, e.g. ``V``), or None."""
    value = number(text, flag, problems, f" [{unit}]" if unit else "")
    if value is not None and not value > 0:
        problems.append(f"{flag} must be > 0{' ' + unit if unit else ''}, got {text}")
        return None
    return value


def times(args: argparse.Namespace, problems: list[str]) -> tuple[float, float, float] | None:
    """(t_start, t_end, dt) from --t-start, --t-end, --dt, checked; None if bad."""
    from mecanum.simulate import MAX_OUTPUT_ROWS

    n = len(problems)
    t_start = number(args.t_start, "--t-start", problems, " [s]")
    t_end = number(args.t_end, "--t-end", problems, " [s]")
    dt = number(args.dt, "--dt", problems, " [s]")
    if dt is not None and not dt > 0:
        problems.append(f"--dt must be > 0 s, got {args.dt}")
    if t_start is not None and t_end is not None and not t_end > t_start:
        problems.append(
            f"--t-end ({args.t_end} s) must be greater than --t-start ({args.t_start} s)"
        )
    if len(problems) > n:
        return None
    ratio = (t_end - t_start) / dt
    if too_many_rows(ratio):
        problems.append(
            f"--t-end, --t-start, --dt: (t_end - t_start)/dt = {ratio:.4g} would "
            f"give more than {MAX_OUTPUT_ROWS:,} rows; choose a larger --dt"
        )
        return None
    return t_start, t_end, dt


def too_many_rows(ratio: float) -> bool:
    """Whether a grid of (t_end − t_start)/dt = ``ratio`` has more rows than a run may write."""
    from mecanum.simulate import MAX_OUTPUT_ROWS

    # Same count as mecanum.simulate.output_times: k + 1 grid rows, plus t_end if off-grid.
    return not math.isfinite(ratio) or math.floor(ratio * (1 + 1e-12)) + 2 > MAX_OUTPUT_ROWS


def solver(args: argparse.Namespace, dt: float | None, problems: list[str]) -> dict[str, Any]:
    """The integrator options of --method, --step, --rtol, checked against --dt."""
    from mecanum.simulate import DEFAULT_RTOL

    options: dict[str, Any] = {"method": args.method}
    step = number(args.step, "--step", problems, " [s]")
    rtol = number(args.rtol, "--rtol", problems)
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
        _check_rk4_steps(args, step, problems)
        options["step"] = step
    else:
        if args.step is not None:
            problems.append(
                "--step applies to --method rk4 only; the adaptive method "
                "chooses its own steps (use --rtol)"
            )
        if rtol is not None and not MIN_RTOL <= rtol < 1:
            problems.append(f"--rtol must be in [{MIN_RTOL:.3g}, 1), got {args.rtol}")
        options["rtol"] = DEFAULT_RTOL if rtol is None else rtol
    return options


def _check_rk4_steps(args: argparse.Namespace, step: float | None, problems: list[str]) -> None:
    """Refuse an RK4 run of more than MAX_RK4_STEPS steps: its cost is bounded like its rows."""
    from mecanum.simulate._integrate import MAX_RK4_STEPS

    try:  # the time flags themselves are checked (and reported) by times()
        span = float(args.t_end) - float(getattr(args, "t_start", 0) or 0)
    except (TypeError, ValueError):
        return
    if step is None or not step > 0 or not math.isfinite(span) or not span > 0:
        return
    if span / step > MAX_RK4_STEPS:
        problems.append(
            f"--step {args.step}: (t_end - t_start)/step = {span / step:.4g} would take more "
            f"than {MAX_RK4_STEPS:,} RK4 steps; choose a larger --step"
        )


def initial_pose(args: argparse.Namespace, problems: list[str]) -> list[float | None]:
    """[x0, y0, psi0] of --x0, --y0, --psi0."""
    return [number(getattr(args, k), f"--{k}", problems) for k in ("x0", "y0", "psi0")]


def initial_velocity(args: argparse.Namespace, problems: list[str]) -> list[float | None]:
    """[xdot0, ydot0, psidot0] of --xdot0, --ydot0, --psidot0 (world frame)."""
    return [number(getattr(args, k), f"--{k}", problems) for k in ("xdot0", "ydot0", "psidot0")]


def out_path(
    text: str,
    flag: str,
    problems: list[str],
    *,
    force: bool = False,
    sidecar: bool = True,
) -> Path | None:
    """The output path of ``flag``, if a file can be written there.

    An existing file (or, with ``sidecar``, an existing ``F.csv.json``) is refused
    unless ``force``: a run never replaces earlier results by accident.
    """
    from mecanum.io.atomic import check_not_existing, check_output_path

    if not text.strip():
        problems.append(f"{flag} is empty; give a file name")
        return None
    try:
        path = check_output_path(text, what=flag)
        if not force:
            extra = (path.with_name(path.name + ".json"),) if sidecar else ()
            check_not_existing(path, *extra, what=flag)
        return path
    except InputError as exc:
        problems.append(str(exc))
        return None


def out_dir(text: str, flag: str, problems: list[str], *, force: bool, names: Sequence[str]):
    """The output directory of ``flag``: created if missing (its parent must exist).

    Refused if any of ``names`` exists in it already, unless ``force``.
    """
    from mecanum.io.atomic import check_not_existing

    if not text.strip():
        problems.append(f"{flag} is empty; give a directory")
        return None
    d = Path(text)
    if d.exists() and not d.is_dir():
        problems.append(f"{flag} {d} is a file; give a directory")
        return None
    if not d.exists() and not d.parent.is_dir():
        problems.append(f"{flag} {d}: directory {d.parent} does not exist")
        return None
    if not force and d.is_dir():
        try:
            check_not_existing(*(d / n for n in names), what=flag)
        except InputError as exc:
            problems.append(str(exc))
            return None
    return d


#: The flags of a measured-run log that apply to ROS 2 bags only, with the read_rosbag option
#: each sets (``mecanum verify``, ``mecanum mounting``).
BAG_FLAGS = {
    "--joints": "joints",
    "--joint-topic": "joint_topic",
    "--pose-topic": "pose_topic",
    "--tf-frames": "tf_frames",
}


def add_bag_flags(f: Flags, *, pose_help: str) -> None:
    """The options of a ROS 2 bag given as ``--log`` (a CSV log takes none of them)."""
    f.many(
        "--joints",
        metavar="NAME",
        help="bags: the JointState names of wheels 1..n, in wheel order (default: the "
        "robot file's wheel names)",
    )
    f.one("--joint-topic", metavar="T", help="bags: the sensor_msgs/JointState topic")
    f.one("--pose-topic", metavar="T", help=pose_help)
    f.many("--tf-frames", metavar="FRAME", help="bags: PARENT CHILD of the ground truth in /tf")


def load_log(args: argparse.Namespace, robot, problems: list[str]):
    """The measured run of ``--log`` and the bag flags, or None with its problems recorded."""
    if robot is not None and args.joints is not None and len(args.joints) != robot.n_wheels:
        problems.append(
            f"--joints names {len(args.joints)} joint(s); robot {robot.name!r} has "
            f"{robot.n_wheels} wheels"
        )
    if args.tf_frames is not None and len(args.tf_frames) != 2:
        problems.append(
            f"--tf-frames takes 2 frames, PARENT CHILD; got "
            f"{len(args.tf_frames)}: {' '.join(args.tf_frames)}"
        )
    given = {flag: getattr(args, opt) for flag, opt in BAG_FLAGS.items()}
    given = {flag: v for flag, v in given.items() if v is not None}
    from mecanum.io.measured import is_rosbag, load_measured_run

    if not Path(args.log).exists():
        problems.append(f"--log {args.log}: no such file or bag")
    elif given and not is_rosbag(Path(args.log)):
        problems.append(
            f"{', '.join(given)}: apply to ROS 2 bags only; --log {args.log} is not a bag"
        )
    if robot is None or problems:
        return None
    options = {BAG_FLAGS[flag]: v for flag, v in given.items()}
    if "tf_frames" in options:
        options["tf_frames"] = tuple(options["tf_frames"])
    try:
        return load_measured_run(args.log, robot, **options)
    except InputError as exc:
        found = lines(exc)
        named = any(args.log in p for p in found)  # the reader's messages name the file
        problems.extend(found if named else [f"--log {args.log}: {p}" for p in found])
        return None


def load_robot(text: str, problems: list[str]):
    """The robot of --robot (a preset or a robot file), or None with its problems recorded."""
    from mecanum.io import robot_file

    try:
        return robot_file.load_robot(text)
    except InputError as exc:
        found = lines(exc)
        if len(found) == 1 and not Path(text).is_file():  # not found: say which flag
            found = [f"--robot {found[0]}"]
        problems.extend(found)
        return None


def mass_properties(robot, problems: list[str], source: str | None = None) -> None:
    """Record that dynamics cannot run without [body], in the library's words.

    ``source`` is the ``--robot`` value (a preset or a file): the message starts with it.
    """
    from mecanum.dynamics.reduced import MassProperties

    try:
        MassProperties.of(robot)
    except InputError as exc:
        where = f"--robot {source}: " if source else ""
        problems.extend(where + line for line in lines(exc))


def wheels_without_motor(robot) -> list[str]:
    """``"i (name)"`` of every wheel without a motor (1-based)."""
    return [f"{i + 1} ({w.name})" for i, w in enumerate(robot.wheels) if robot.motor_of(i) is None]


def expression(text: str, name: str, problems: list[str]):
    """``text`` parsed as an expression in t named ``name`` in messages, or None."""
    from mecanum.expressions import parse_expression

    try:
        return parse_expression(text, name=name)
    except InputError as exc:
        problems.extend(lines(exc))
        return None


def friction(args: argparse.Namespace, robot, problems: list[str]):
    """(μ, where it came from) of --mu or the robot file, or None; the loads checked."""
    mu = number(args.mu, "--mu", problems)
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
            problems.extend(lines(exc))
            return None
    return mu, source


# -- output ---------------------------------------------------------------------------------


def base_sidecar(args: argparse.Namespace, robot) -> dict[str, Any]:
    """The sidecar entries every command writes first: command line and robot."""
    from mecanum.io.results import robot_to_dict

    return {
        "command": ["mecanum", *args.argv],
        "subcommand": args.command,
        "robot_source": args.robot,
        "robot": robot_to_dict(robot),
    }


def write_csv(out: Path, columns: dict[str, Any], sidecar: dict[str, Any]) -> Path:
    """Write the CSV and its sidecar atomically; a failed write is exit 2 naming --out."""
    from mecanum.io.results import write_timeseries_csv

    try:
        write_timeseries_csv(out, columns, sidecar)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    return out


def keep_result(args: argparse.Namespace, result: Any) -> None:
    """Keep a command's computed result as ``args.result``, for callers that go on with it.

    ``mecanum run`` (:mod:`mecanum.cli.run`) calls a command's handler and then draws its
    figures and report from the result, instead of computing it a second time.
    """
    args.result = result


def write_run(
    run,
    out: Path,
    args: argparse.Namespace,
    inputs: dict[str, Any],
    *,
    columns: dict[str, Any] | None = None,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write a simulation's ``columns`` (default ``run.columns()``) and its sidecar.

    The run is kept as ``args.result`` (:func:`keep_result`).
    """
    keep_result(args, run)
    t_start, t_end, dt = args.times
    sidecar = {
        **base_sidecar(args, run.robot),
        **inputs,
        "t_start_s": t_start,
        "t_end_s": t_end,
        "dt_s": dt,
        "solver": run.solver,
        **(extra or {}),
    }
    return write_csv(out, run.columns() if columns is None else columns, sidecar)


# -- messages and summaries -----------------------------------------------------------------


def lines(exc: BaseException) -> list[str]:
    """The problems of an exception, one line each."""
    problems = getattr(exc, "problems", None)
    if problems:
        return [str(p) for p in problems]
    return str(exc).splitlines() or [type(exc).__name__]


def fmt(value: float) -> str:
    """A number for a summary line: 6 significant digits, no negative zero."""
    return f"{float(value) + 0.0:.6g}"


def at_most(items: Sequence[str], limit: int, indent: str = "  ") -> list[str]:
    """``items`` up to ``limit`` of them, then ``… and N more`` for the rest."""
    shown = list(items[:limit])
    if len(items) > limit:
        shown.append(f"{indent}… and {len(items) - limit} more")
    return shown
