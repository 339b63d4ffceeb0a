"""The command line's parser: sub-commands, option kinds, values that begin with a minus sign.

Options are added through :class:`Flags`, which remembers how many values each option takes
so that :func:`join_values` can attach values that begin with a minus sign to their flag.
Errors of the parser are :class:`UsageError` exceptions, printed as one line by ``main``.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Sequence
from typing import Any

from mecanum.errors import InputError

__all__ = [
    "EXIT_COMPUTATION",
    "EXIT_FAULT",
    "EXIT_INPUT",
    "EXIT_OK",
    "MANY",
    "ONE",
    "SWITCH",
    "Commands",
    "Flags",
    "Parser",
    "UsageError",
    "join_values",
    "lines",
    "missing_extra",
]

EXIT_OK = 0
EXIT_COMPUTATION = 1
EXIT_INPUT = 2
#: A check that ran and found a fault in the robot (``mounting``): not an error of mecanum's.
EXIT_FAULT = 3

# Kinds of options, for join_values.
ONE = "one"  # takes exactly one value
MANY = "many"  # takes one or more values
SWITCH = "switch"  # takes none

#: The similarity (difflib's ratio of the flags' letters) from which an unknown flag is
#: suggested its likely meaning: "tend" → "t-end" (1.0), "voltage" → "voltages" (0.93),
#: "robto" → "robot" (0.8); "speed" is not "step" (0.67).
SUGGEST_CUTOFF = 0.7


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


def join_values(argv: Sequence[str], kinds: dict[str, dict[str, str]]) -> list[str]:
    """argv with every option value attached to its flag (``--x0=-0.5``).

    argparse takes a token that starts with ``-`` for an option unless it looks
    like a plain negative number, so ``--rates -0.02+0.01*t`` or ``--x -t`` would
    fail. Here every token after a flag that takes values is a value, up to the
    next flag the command knows, a token shaped like a flag that no expression can be
    (``--tend``; ``--t`` is the expression −(−t)) or ``--``; each becomes
    ``--flag=value``, which argparse never misreads. A flag without a value is left
    alone for argparse to report.

    Raises
    ------
    UsageError
        For an option the command does not know (``--tend``), one line each, with the
        likely one (``did you mean --t-end?``): reported before argparse would report
        the flag that then seems missing.
    """
    out: list[str] = []
    known = kinds[""]
    in_command = False
    command = ""
    unknown: list[list[str]] = []  # each: the unknown flag and the plain tokens after it
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--":
            out.extend(argv[i:])
            break
        if not in_command and not token.startswith("-") and token in kinds:
            known = kinds[token]
            in_command = True
            command = token
            out.append(token)
            i += 1
            continue
        if in_command and token.startswith("--") and token.split("=", 1)[0] not in known:
            unknown.append([token])
            out.append(token)
            i += 1
            continue
        kind = known.get(token)
        if kind in (ONE, MANY):
            j = i + 1
            while j < len(argv) and not _is_flag(argv[j], known) and (kind == MANY or j == i + 1):
                out.append(f"{token}={argv[j]}")
                j += 1
            if j > i + 1:
                i = j
                continue
        if unknown and not token.startswith("-") and _after_unknown(out, unknown):
            unknown[-1].append(token)
        out.append(token)
        i += 1
    if unknown:
        raise UsageError(problems=[_unknown_flag(command, group, known) for group in unknown])
    return out


def _after_unknown(out: list[str], unknown: list[list[str]]) -> bool:
    """Whether the tokens since the last unknown flag are all its plain values."""
    last = len(out) - 1 - out[::-1].index(unknown[-1][0])
    return all(not t.startswith("-") for t in out[last + 1 :])


def _unknown_flag(command: str, group: list[str], known: dict[str, str]) -> str:
    """``forward: unrecognized arguments: --tend 1; did you mean --t-end? (see ...)``."""
    import difflib

    def bare(f: str) -> str:  # "--tend" is "--t-end" mistyped: compare the letters
        return f.lstrip("-").replace("-", "").replace("_", "")

    flags = {bare(f): f for f in known if f.startswith("--")}
    flag = group[0].split("=", 1)[0]
    close = difflib.get_close_matches(bare(flag), list(flags), n=1, cutoff=SUGGEST_CUTOFF)
    guess = f"; did you mean {flags[close[0]]}?" if close else ""
    return (
        f"{command}: unrecognized arguments: {' '.join(group)}{guess} "
        f"(see 'mecanum {command} --help')"
    )


#: The optional extras of pyproject.toml: an importable module → (extra, distribution).
OPTIONAL_MODULES = {
    "wpimath": ("wpimath", "robotpy-wpimath"),
    "mujoco": ("mujoco", "mujoco"),
    "rosbags": ("rosbags", "rosbags"),
    "dask": ("dask", "dask[distributed]"),
    "distributed": ("dask", "dask[distributed]"),
    "pyarrow": ("parquet", "pyarrow"),
    "plotly": ("report", "plotly"),
    "imageio_ffmpeg": ("video", "imageio-ffmpeg"),
    "yourdfpy": ("urdf", "yourdfpy"),
    "casadi": ("bench", "casadi"),
    "toppra": ("bench", "toppra"),
    "pathplannerlib": ("bench", "robotpy-pathplannerlib"),
}


def missing_extra(exc: BaseException) -> str | None:
    """The install line of an optional extra that ``exc`` says is missing, else None.

    A missing extra is input to fix (exit 2 with the install line), never an internal
    error: the command line's last line of defence for an import of an extra that no
    message of its own covers.

    Examples
    --------
    >>> missing_extra(ModuleNotFoundError("No module named 'imageio_ffmpeg'",
    ...                                   name="imageio_ffmpeg"))
    "this needs the optional extra 'video' (imageio-ffmpeg): pip install 'mecanum[video]'"
    >>> missing_extra(ModuleNotFoundError("No module named 'numpy'", name="numpy")) is None
    True
    """
    if not isinstance(exc, ImportError):
        return None
    root = (exc.name or "").split(".")[0]
    if root in OPTIONAL_MODULES:
        extra, dist = OPTIONAL_MODULES[root]
        return f"this needs the optional extra {extra!r} ({dist}): pip install 'mecanum[{extra}]'"
    text = str(exc)
    return text if "pip install" in text else None


#: The names an expression may consist of after ``--`` (``--t`` is −(−t), a value).
_EXPRESSION_NAMES = frozenset({"t", "pi", "e", "tau"})
_FLAG_SHAPE = re.compile(r"--([A-Za-z][A-Za-z0-9_-]*)(=.*)?\Z", re.DOTALL)


def _is_flag(token: str, known: dict[str, str]) -> bool:
    """Whether ``token`` is ``--``, an option of the command (``--out`` or ``--out=F``), or
    shaped like an option no expression can be (``--tend``: a misspelt flag)."""
    if token == "--" or token in known or token.split("=", 1)[0] in known:
        return True
    shaped = _FLAG_SHAPE.match(token)
    return shaped is not None and shaped.group(1) not in _EXPRESSION_NAMES


def lines(exc: BaseException) -> list[str]:
    """The problems of an exception, one line each."""
    problems = getattr(exc, "problems", None)
    if problems:
        return [str(p) for p in problems]
    return str(exc).splitlines() or [type(exc).__name__]
