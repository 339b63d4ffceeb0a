"""The study commands: ``roller-study`` (thesis §2.3, Table 2.1; ``docs/cli.md``)."""

from __future__ import annotations

import argparse

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    UsageError,
    add_out,
    add_robot,
    base_sidecar,
    keep_result,
    load_robot,
    number,
    out_path,
    write_csv,
)

__all__ = ["add_parser", "run_roller_study"]


def add_parser(commands: Commands) -> None:
    """Add ``roller-study``."""
    f = commands.add(
        "roller-study",
        "the effect of the roller angle (thesis Table 2.1, corrected)",
        "Sweep the roller angle delta of the robot's wheels and tabulate its effect "
        "(thesis §2.3, Table 2.1; see ERRATA).",
    )
    add_robot(f)
    f.many("--deltas-deg", metavar="D", help="roller angles to study [deg]")
    add_out(f, required=False, help="write the table as CSV")
    f.one("--figure", metavar="F.png", help="write a figure of the study")
    f.parser.set_defaults(handler=run_roller_study)


def run_roller_study(args: argparse.Namespace) -> int:
    """``mecanum roller-study``: print the table; write it as CSV and as a figure if asked."""
    problems: list[str] = []
    robot = load_robot(args.robot, problems)
    deltas = None
    if args.deltas_deg is not None:
        deltas = [number(d, "--deltas-deg", problems, " [deg]") for d in args.deltas_deg]
        for text, delta in zip(args.deltas_deg, deltas, strict=True):
            if delta is not None and not 0 < delta < 90:  # the study's own range, named here
                problems.append(
                    f"--deltas-deg {text}: roller angles must lie strictly between 0 and 90 deg "
                    "(0 cannot drive, 90 cannot move sideways with rollers (δ, −δ, −δ, δ))"
                )
    out = out_path(args.out, "--out", problems, force=args.force) if args.out else None
    figure = (
        out_path(args.figure, "--figure", problems, force=args.force, sidecar=False)
        if args.figure
        else None
    )
    if figure is not None and figure.suffix.lower() not in (".png", ".svg", ".pdf"):
        problems.append(f"--figure {figure}: give a .png, .svg or .pdf file")
    if problems:
        raise UsageError(problems=problems)

    from mecanum.studies.roller_angle import format_table, roller_study

    result = roller_study(robot, **({} if deltas is None else {"deltas_deg": deltas}))
    keep_result(args, result)
    image = None
    if figure is not None:  # rendered before any file is written
        import io

        import matplotlib

        from mecanum.plotting import plot_roller_study

        fig = plot_roller_study(result)[0].figure
        buffer = io.BytesIO()
        kind = figure.suffix.lower().lstrip(".")
        # No creation date and fixed SVG ids: the same study gives the same bytes.
        metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(kind, {})
        with matplotlib.rc_context({"svg.hashsalt": "mecanum"}):
            fig.savefig(buffer, format=kind, metadata=metadata)
        image = buffer.getvalue()
    written = []
    if out is not None:
        sidecar = {
            **base_sidecar(args, robot),
            "rollers": "(delta, -delta, -delta, delta)",
            "deltas_deg": list(result.rates.delta_deg),
        }
        write_csv(out, result.columns(), sidecar)
        written.append(str(out))
    if image is not None:
        from mecanum.io.atomic import atomic_write_bytes

        try:
            atomic_write_bytes(figure, image)
        except OSError as exc:
            raise UsageError(f"--figure {figure}: cannot write: {exc.strerror or exc}") from exc
        written.append(str(figure))
    print(format_table(result))
    if written:
        print(f"wrote {', '.join(written)}")
    return EXIT_OK
