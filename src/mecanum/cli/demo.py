"""The ``demo`` command: the thesis reproduced, corrected, as a report (``docs/cli.md``)."""

from __future__ import annotations

import argparse
import sys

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
    f.switch(
        "--embed-png",
        help="also inline the PNGs in the page (they are beside it anyway; ~10 MB instead of 5)",
    )
    f.parser.set_defaults(handler=run_demo)


def _progress_bar(total: int):
    """A tqdm bar of the demo's stages on stderr; silent when stderr is not a terminal."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        unit="stage",
        file=sys.stderr,
        disable=not sys.stderr.isatty(),
        dynamic_ncols=True,
        bar_format="{desc:<22} {bar} {n_fmt}/{total_fmt} [{elapsed}]",
    )


def run_demo(args: argparse.Namespace) -> int:
    """``mecanum demo``: write DIR/report.html with its figures and CSV files."""
    problems: list[str] = []
    out = out_dir(args.out, "--out", problems, force=args.force, names=("report.html",))
    if problems:
        raise UsageError(problems=problems)
    assert out is not None
    # Imported here, not at start-up: the report needs matplotlib. build_demo creates the
    # directory and writes every file atomically.
    from mecanum.report.demo import STAGES, build_demo

    started: list[str] = []
    with _progress_bar(len(STAGES)) as bar:

        def progress(stage: str) -> None:
            if started:  # the stage before this one has finished
                bar.update()
            started.append(stage)
            bar.set_description_str(stage)

        report = build_demo(out, progress=progress, embed_png=args.embed_png)
        bar.update()
    print(f"wrote {report}")
    return EXIT_OK
