"""The ``bench`` command: the project's benchmarks, each beside its yardstick (``docs/cli.md``)."""

from __future__ import annotations

import argparse

from mecanum.cli._common import EXIT_OK, Commands, UsageError, add_force, out_path

__all__ = ["add_parser", "run_bench"]


def add_parser(commands: Commands) -> None:
    """Add ``bench``."""
    f = commands.add(
        "bench",
        "run the benchmarks: each timing beside its yardstick, as ratios",
        "Run mecanum's benchmarks (kinematics, dynamics, batch dynamics) with their yardsticks "
        "in one run on this machine and print the table (or, with --json, one JSON object of "
        "every metric; null where a peer such as robotpy-wpimath or MuJoCo is not installed). "
        "Takes minutes; --quick takes fewer repeats. See docs/performance.md.",
    )
    f.switch("--quick", help="fewer repeats and shorter runs (a smoke run, about a minute)")
    f.switch("--json", help="print one JSON object of all metrics instead of the table")
    f.one(
        "--out",
        metavar="FILE.md",
        help="also write the run into FILE between its bench markers, keeping the rest of "
        "the file (docs/performance.md); an existing FILE needs --force",
    )
    add_force(f)
    f.parser.set_defaults(handler=run_bench)


def run_bench(args: argparse.Namespace) -> int:
    """``mecanum bench``: run every benchmark, print it, and write FILE if asked."""
    problems: list[str] = []
    out = None
    if args.out is not None:
        out = out_path(args.out, "--out", problems, force=args.force, sidecar=False)
        if out is not None and out.suffix.lower() != ".md":
            problems.append(f"--out {out}: give a Markdown file (.md)")
    if problems:
        raise UsageError(problems=problems)
    import json
    import os

    from mecanum.benchmarks import runner  # numpy, numba and the peers: only when run

    start = os.getloadavg()
    results = runner.run(args.quick)
    info = runner.machine(start)
    if args.json:
        print(json.dumps(runner.metrics(results, info, args.quick), indent=2, ensure_ascii=False))
    else:
        print(runner.to_text(results))
    if out is not None:
        try:
            runner.write_markdown(out, runner.to_markdown(results, info, args.quick))
        except OSError as exc:
            raise UsageError(f"--out {out}: cannot write: {exc.strerror or exc}") from exc
        if not args.json:
            print(f"wrote {out}")
    return EXIT_OK
