"""The ``demo`` command: the thesis reproduced, corrected, as a report (``docs/cli.md``)."""

from __future__ import annotations

import argparse

from mecanum.cli._common import EXIT_OK, Commands, UsageError, add_force, out_dir

__all__ = ["add_parser", "run_demo"]


def add_parser(commands: Commands) -> None:
    """Add ``demo``."""
    f = commands.add(
        "demo",
        "reproduce the thesis, corrected: report, figures and CSV",
        "Run the thesis' examples with the corrected physics and write DIR/report.html "
        "with its figures and CSV files.",
    )
    f.one("--out", default="out", metavar="DIR", help="output directory; default out")
    add_force(f)
    f.parser.set_defaults(handler=run_demo)


def run_demo(args: argparse.Namespace) -> int:
    """``mecanum demo``: write DIR/report.html with its figures and CSV files."""
    problems: list[str] = []
    out = out_dir(args.out, "--out", problems, force=args.force, names=("report.html",))
    if problems:
        raise UsageError(problems=problems)
    assert out is not None
    # Imported here, not at start-up: the report needs matplotlib. build_demo creates the
    # directory and writes every file atomically.
    from mecanum.report.demo import build_demo

    report = build_demo(out)
    print(f"wrote {report}")
    return EXIT_OK
