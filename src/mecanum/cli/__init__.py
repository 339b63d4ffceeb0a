"""The ``mecanum`` command line (``docs/cli.md``).

The command line only translates: each command parses its text (numbers, files, flag
names) into a job of :mod:`mecanum.jobs`, which checks its inputs and calls the library,
and writes what the job returns (CSV, sidecar, summary lines). Exit codes:

* 0 — success;
* 2 — invalid input: one ``mecanum: error: ...`` line per problem on stderr;
* 1 — a computation on valid input failed (integrator failure, divergence), with
  the time reached.

No traceback is printed unless ``--debug`` is given. Outputs are written only
after the computation succeeded, atomically (``mecanum.io.atomic``): a failed run
leaves no file behind.

Expressions and numbers may begin with a minus sign (``--rates -0.02+0.01*t 0.5``,
``--x0 -0.5``): every token after a flag that takes values is a value, up to the
next flag this command knows (:func:`mecanum.cli._common.join_values`).

This package assembles the parser from one module per group of commands —
:mod:`~mecanum.cli.kinematics` (forward, inverse, layout), :mod:`~mecanum.cli.dynamics`
(simulate, equations), :mod:`~mecanum.cli.allocate`, :mod:`~mecanum.cli.trailer`,
:mod:`~mecanum.cli.studies` (roller-study), :mod:`~mecanum.cli.verify`, ... — each with
``add_parser(commands)`` and its handlers; what they share is in
:mod:`mecanum.cli._parser` (the parser), :mod:`mecanum.cli._options` (the shared options)
and :mod:`mecanum.cli._translate` (text to jobs and back), all importable from
:mod:`mecanum.cli._common`.

Start-up stays light: a run of one command imports that command's module only
(:data:`_COMMAND_MODULES` names the modules, :data:`_COMMANDS` the module of each command
not named like its module); these modules import the standard library, :mod:`mecanum.errors`
and the job classes only; each command imports what it needs when it runs:
``forward``, ``inverse`` and ``simulate`` never import matplotlib or sympy (sympy is
for ``equations`` only), and numba is loaded only by the compiled RK4 of
``simulate --method rk4``.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import sys
from collections.abc import Callable, Sequence
from importlib import import_module
from types import ModuleType

from mecanum.cli._parser import (
    EXIT_COMPUTATION,
    EXIT_INPUT,
    EXIT_OK,
    SWITCH,
    Commands,
    Flags,
    Parser,
    join_values,
    lines,
    missing_extra,
)
from mecanum.errors import ComputationError, InputError

__all__ = ["EXIT_COMPUTATION", "EXIT_INPUT", "EXIT_OK", "console", "main"]

#: The command modules of :mod:`mecanum.cli` by name, in the order of ``mecanum --help``.
#: Imported only when needed: a run of one command imports its own module only (see
#: :data:`_COMMANDS`), ``mecanum --help`` and anything else all of them.
_COMMAND_MODULES = (
    "kinematics",
    "dynamics",
    "allocate",
    "plan",
    "follow",
    "trailer",
    "studies",
    "sweep",
    "run",
    "mounting",
    "verify",
    "odometry",
    "testbed",
    "demo",
    "report",
    "serve",
    "bench",
    "convert",
)

#: The module of each command whose name is not its module's (``simulate`` is in
#: ``dynamics``); a command named like its module needs no entry. A command found in
#: neither still runs, through the parser of every module (only slower to start);
#: ``tests/cli/test_lazy_commands.py`` checks that every command is found.
_COMMANDS = {
    "forward": "kinematics",
    "inverse": "kinematics",
    "layout": "kinematics",
    "simulate": "dynamics",
    "equations": "dynamics",
    "check": "plan",
    "roller-study": "studies",
    "animate": "report",
    "export": "convert",
    "import": "convert",
}


def _module(name: str) -> ModuleType:
    """The command module ``mecanum.cli.<name>``, imported on first use."""
    return import_module(f"{__name__}.{name}")


def _build_parser(
    modules: Sequence[str] | None = None,
) -> tuple[Parser, dict[str, dict[str, str]]]:
    """The parser, and for each command the kind of each of its options.

    ``modules`` (names of :data:`_COMMAND_MODULES`) limits the commands to those
    modules' (a run of one command); default: every command.
    """
    kinds: dict[str, dict[str, str]] = {"": {}}
    parser = Parser(
        prog="mecanum",
        description="Model, simulate and verify omnidirectional (Mecanum / omni-wheel) robots.",
        epilog="Exit codes: 0 success, 2 invalid input, 1 computation failed. "
        "Details: docs/cli.md.",
        allow_abbrev=False,
    )
    top = Flags(parser, kinds[""])
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    top.kinds["--version"] = SWITCH
    from mecanum import __version__

    parser.add_argument("--version", action="version", version=f"mecanum {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=Parser
    )
    commands = Commands(sub, kinds)
    for name in _COMMAND_MODULES if modules is None else modules:
        _module(name).add_parser(commands)
    return parser, kinds


def _command_module(argv: Sequence[str]) -> str | None:
    """The module of the command ``argv`` runs, where the parser of that module alone
    parses it as the whole parser would: the command is the first token, after
    ``--debug`` only (``--help`` and ``--version`` before it need every command)."""
    for token in argv:
        if token == "--debug":
            continue
        if token.startswith("-"):
            return None
        name = _COMMANDS.get(token, token)
        return name if name in _COMMAND_MODULES else None
    return None


def _parser_for(argv: Sequence[str]) -> tuple[Parser, dict[str, dict[str, str]]]:
    """The parser of the command ``argv`` runs: of its module only where that is known
    (start-up imports one command module, not all), else of every command."""
    name = _command_module(argv)
    if name is not None:
        command = next(t for t in argv if t != "--debug")
        parser, kinds = _build_parser((name,))
        if command in kinds:
            return parser, kinds
    return _build_parser()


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
    parser, kinds = _parser_for(argv)
    try:
        try:
            args = parser.parse_args(join_values(argv, kinds))
        except SystemExit as exc:  # --help, --version
            return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_INPUT
        args.argv = argv
        handler: Callable[[argparse.Namespace], int] = args.handler
        if getattr(args, "out", None) == "-":  # the CSV on stdout, every other line on stderr
            args.csv_stream = sys.stdout
            with contextlib.redirect_stdout(sys.stderr):
                return handler(args)
        return handler(args)
    except InputError as exc:
        if debug:
            raise
        for line in lines(exc):
            _error(line)
        return EXIT_INPUT
    except ComputationError as exc:
        if debug:
            raise
        for line in lines(exc):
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
        extra = missing_extra(exc)  # a missing optional extra is input to fix: exit 2
        if extra is not None:
            _error(extra)
            return EXIT_INPUT
        _error(
            f"internal error: {type(exc).__name__}: {exc} (run with --debug for the "
            "traceback, and please report it)"
        )
        return EXIT_COMPUTATION


def console() -> int:
    """The ``mecanum`` program (its console script, ``python -m mecanum``): :func:`main` of
    ``sys.argv[1:]``, with what start-up loaded kept out of the cyclic garbage collector.

    A command loads about 23,000 objects that live until the process ends (modules, classes,
    functions, numpy's type objects). The collector traverses them again in each collection
    of its oldest generation, and the interpreter's exit collects once more, though the
    process is about to end: about 16 ms of a one-shot ``mecanum simulate`` on the 2-core
    machine (``docs/performance.md``). :func:`gc.freeze` moves the objects alive at that
    moment out of the collector's sight: here once when the program starts (after the
    imports of its script) and once before it exits. Reference counting still frees
    everything, and cyclic garbage made while the command runs is still collected.
    :func:`main` itself does not freeze: the library, and tests that call it in-process,
    keep the collector as it was.

    Returns
    -------
    int
        The exit code of :func:`main`.
    """
    gc.freeze()
    try:
        return main()
    finally:
        gc.freeze()
