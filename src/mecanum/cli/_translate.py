"""From command-line text to a job: numbers, files and flag names (and back, for messages).

A command parses its text here — numbers with their messages (``--t-end must be a number
[s], got 'ten'``), wheel numbers, the robot and trailer files, the output paths — builds
its job (:mod:`mecanum.jobs`) and runs it through :meth:`Translation.run`: the job's
problems are rendered with the command's flag names and the values as the user wrote them,
together with the command's own, one line each. Everything else is the job's.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from mecanum.cli._parser import UsageError, lines
from mecanum.errors import InputError

__all__ = [
    "Translation",
    "keep_result",
    "load_log",
    "load_robot",
    "number",
    "out_dir",
    "out_path",
    "positive",
    "write_csv",
]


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


#: ``--out -``: the CSV goes to standard output (no file named ``-`` is ever created).
STDOUT = Path("-")


def out_path(
    text: str,
    flag: str,
    problems: list[str],
    *,
    force: bool = False,
    sidecar: bool = True,
    stdout: bool = False,
) -> Path | None:
    """The output path of ``flag``, if a file can be written there.

    An existing file (or, with ``sidecar``, an existing ``F.csv.json``) is refused
    unless ``force``: a run never replaces earlier results by accident. ``-`` is
    :data:`STDOUT` where ``stdout`` allows it (a command's CSV), else refused: no file
    is ever named ``-``.
    """
    from mecanum.io.atomic import check_not_existing, check_output_path

    if not text.strip():
        problems.append(f"{flag} is empty; give a file name")
        return None
    if text == "-":
        if stdout:
            return STDOUT
        problems.append(
            f"{flag} -: only a command's CSV (--out) can go to standard output; give a file name"
        )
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
    if text == "-":
        problems.append(f"{flag} -: this command writes several files; give a directory")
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


def load_robot(text: str, problems: list[str]):
    """The robot of --robot (a preset or a robot file), or None with its problems recorded.

    A file's values that look like unit slips (:mod:`mecanum.io.plausibility`) are printed
    as ``mecanum: warning:`` lines on stderr; the robot loads as written.
    """
    from mecanum.io import robot_file

    try:
        robot = robot_file.load_robot(text)
    except InputError as exc:
        found = lines(exc)
        if len(found) == 1 and not Path(text).is_file():  # not found: say which flag
            found = [f"--robot {found[0]}"]
        problems.extend(found)
        return None
    from mecanum.geometry import preset_names

    if text not in preset_names():
        from mecanum.io.plausibility import plausibility_warnings

        for line in plausibility_warnings(robot, text):
            print(f"mecanum: warning: {line}", file=sys.stderr)
    return robot


def load_trailer(text: str, problems: list[str]):
    """The trailer of --trailer, or None with its problems recorded."""
    from mecanum.io import trailer_file

    try:
        return trailer_file.load_trailer(text)
    except InputError as exc:
        found = lines(exc)
        if len(found) == 1 and not Path(text).is_file():  # not found: say which flag
            found = [f"--trailer {found[0]}"]
        problems.extend(found)
        return None


def load_log(args: argparse.Namespace, robot, problems: list[str]):
    """The measured run of ``--log`` and the bag flags, or None with its problems recorded."""
    from mecanum.cli._options import BAG_FLAGS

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
    given = {flag: getattr(args, opt, None) for flag, opt in BAG_FLAGS.items()}
    given = {flag: v for flag, v in given.items() if v is not None}
    from mecanum.io.measured import is_rosbag, load_measured_run
    from mecanum.io.rosbag_read import VELOCITY_UNITS

    unit = given.get("--velocity-unit")
    if unit is not None and unit not in VELOCITY_UNITS:
        problems.append(
            f"--velocity-unit {unit!r} cannot be read; known: {', '.join(VELOCITY_UNITS)}"
        )
    source = given.get("--time-source")
    if source is not None and source not in ("header", "receive"):
        problems.append(f"--time-source must be header or receive, got {source!r}")
    counts = positive(getattr(args, "counts_per_rev", None), "--counts-per-rev", problems)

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
    if counts is not None:
        options["counts_per_rev"] = counts
    try:
        return load_measured_run(args.log, robot, **options)
    except InputError as exc:
        found = lines(exc)
        named = any(args.log in p for p in found)  # the reader's messages name the file
        problems.extend(found if named else [f"--log {args.log}: {p}" for p in found])
        return None


class Translation:
    """One command line on its way to a job: the values parsed, the problems found.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    names : mapping of str to str
        The flag of each job field the command sets (``{"t_end": "--t-end"}``).

    A number that cannot be read is recorded as a problem and given to the job as NaN, a
    robot, trailer or log that cannot be read as None; the job's own problems about such a
    field are left out (the reader's message says what is wrong with it).
    """

    def __init__(self, args: argparse.Namespace, names: Mapping[str, str]):
        self.args = args
        self.names = dict(names)
        self.problems: list[str] = []
        self.failed: set[str] = set()

    def given(self) -> set[str]:
        """The options written on the command line (``--flag`` or ``--flag=value``)."""
        return {token.split("=", 1)[0] for token in self.args.argv if token.startswith("--")}

    def text(self, name: str) -> Any:
        """The command line's value of field ``name`` (its flag's argparse value)."""
        return getattr(self.args, self.names[name][2:].replace("-", "_"))

    def texts(self) -> dict[str, Any]:
        """Each field's value as the user wrote it (several values as a tuple)."""
        out = {}
        for name in self.names:
            try:
                value = self.text(name)
            except AttributeError:
                continue
            if isinstance(value, list):
                out[name] = tuple(value)
            elif isinstance(value, str):
                out[name] = value
        return out

    def number(self, name: str, unit: str = "") -> float | None:
        """Field ``name`` as a float (None if not given, NaN if unreadable)."""
        text = self.text(name)
        value = number(text, self.names[name], self.problems, unit)
        if text is not None and value is None:
            self.failed.add(name)
            return math.nan
        return value

    def numbers(self, name: str, unit: str = "") -> tuple[float, ...] | None:
        """Field ``name`` (several values) as floats (None if not given)."""
        texts = self.text(name)
        if texts is None:
            return None
        values = [number(t, self.names[name], self.problems, unit) for t in texts]
        if any(v is None for v in values):
            self.failed.add(name)
        return tuple(math.nan if v is None else v for v in values)

    def grid(self) -> dict[str, float | None]:
        """The time grid t_start, t_end, dt as job fields [s]."""
        return {name: self.number(name, " [s]") for name in ("t_start", "t_end", "dt")}

    def integration(self) -> dict[str, Any]:
        """The time grid and the integrator's options (method, step, rtol) as job fields."""
        return {
            **self.grid(),
            "method": self.args.method,
            "step": self.number("step", " [s]"),
            "rtol": self.number("rtol"),
        }

    def wheels(self, name: str = "known") -> tuple[int, ...] | None:
        """Field ``name`` as 1-based wheel numbers (None if not given)."""
        texts = self.text(name)
        if texts is None:
            return None
        wheels = []
        for token in texts:
            try:
                wheels.append(int(token))
            except ValueError:
                self.problems.append(
                    f"{self.names[name]}: {token!r} is not a wheel number (1, 2, ...)"
                )
                self.failed.add(name)
        return tuple(wheels)

    def out(self, *, flag: str = "--out", sidecar: bool = True) -> Path | None:
        """The output file of ``flag``, checked (None if not given or refused)."""
        text = getattr(self.args, flag[2:].replace("-", "_"))
        if text is None:
            return None
        return out_path(
            text,
            flag,
            self.problems,
            force=self.args.force,
            sidecar=sidecar,
            stdout=flag == "--out" and sidecar,
        )

    def robot(self):
        """The robot of ``--robot``; None (recorded) if it cannot be loaded."""
        robot = load_robot(self.args.robot, self.problems)
        return self.unreadable("robot") if robot is None else robot

    def trailer(self):
        """The trailer of ``--trailer``; None (recorded) if it cannot be loaded."""
        trailer = load_trailer(self.args.trailer, self.problems)
        return self.unreadable("trailer") if trailer is None else trailer

    def unreadable(self, name: str) -> None:
        """Record that field ``name`` could not be read (its problem is recorded already)."""
        self.failed.add(name)

    def check(self, build: Callable[[], Any]):
        """The job ``build()`` returns, if neither the command line nor the job has a problem.

        Raises
        ------
        UsageError
            With the command line's problems, then the job's in the command's words.
        """
        job = build()
        texts = self.texts()
        found = self.problems + [
            p.render(self.names, texts=texts)
            for p in job.problems()
            if not self.failed & set(p.fields)
        ]
        if found:
            raise UsageError(problems=found)
        return job

    def run(self, build: Callable[[], Any]):
        """Check the job (:meth:`check`), run it, keep the result (``args.result``)."""
        from mecanum.jobs import Naming

        job = self.check(build)
        result = job.run(naming=Naming(self.names, self.texts()))
        keep_result(self.args, result.value)
        if getattr(self.args, "wheel_speeds", False) and result.columns:
            result = _with_wheel_speeds(result)
        return result


def keep_result(args: argparse.Namespace, result: Any) -> None:
    """Keep a command's computed result as ``args.result``, for callers that go on with it.

    ``mecanum run`` (:mod:`mecanum.cli.run`) calls a command's handler and then draws its
    figures and report from the result, instead of computing it a second time.
    """
    args.result = result


def write_csv(out: Path, result, args: argparse.Namespace) -> Path:
    """Write a job result's CSV and sidecar atomically; a failed write is exit 2 naming --out.

    ``out`` :data:`STDOUT` writes the CSV alone to standard output (``args.csv_stream``,
    which :func:`mecanum.cli.main` sets while the command's own lines go to stderr), the
    same bytes a file would hold, and no sidecar.
    """
    from mecanum.jobs import write_result
    from mecanum.jobs.output import csv_size_warning

    big = csv_size_warning(result)
    if big is not None:  # before the write, which takes a while at this size
        print(f"mecanum: warning: {big}", file=sys.stderr)
    if out == STDOUT:
        import tempfile

        with tempfile.TemporaryDirectory(prefix="mecanum-") as tmp:
            path = Path(tmp) / "out.csv"
            write_result(result, path, command=["mecanum", *args.argv])
            text = path.read_text(encoding="ascii")
        stream = getattr(args, "csv_stream", None) or sys.stdout
        stream.write(text)
        stream.flush()
        return out
    try:
        write_result(result, out, command=["mecanum", *args.argv])
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
    return out


def _with_wheel_speeds(result):
    """The result with its robot's wheel surface speeds and rpm after the wheel rates
    (``--wheel-speeds``, :func:`mecanum._columns.with_wheel_speeds`); the sidecar says so."""
    import dataclasses

    from mecanum._columns import with_wheel_speeds

    robot = result.job.robot
    motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
    ratios = None if None in motors else [m.gear_ratio for m in motors]
    columns = with_wheel_speeds(result.columns, [w.radius for w in robot.wheels], ratios)
    sidecar = {**result.sidecar, "wheel_speed_columns": True}
    return dataclasses.replace(result, columns=columns, sidecar=sidecar)


def wrote(out: Path, result) -> str:
    """``wrote F (N rows, M columns)``: the start of a run's summary line."""
    where = "standard output" if out == STDOUT else out
    return f"wrote {where} ({result.rows} rows, {len(result.columns)} columns)"
