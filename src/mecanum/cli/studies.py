"""The study commands: ``roller-study`` (thesis §2.3, Table 2.1; ``docs/cli.md``)."""

from __future__ import annotations

import argparse

from mecanum.cli._common import (
    EXIT_OK,
    Commands,
    Translation,
    UsageError,
    add_out,
    add_robot,
    flags,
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
    from mecanum.jobs import RollerStudyJob

    cli = Translation(args, flags("robot", "deltas_deg"))
    robot = cli.robot()
    deltas = cli.numbers("deltas_deg", " [deg]")
    out = cli.out()
    figure = cli.out(flag="--figure", sidecar=False)
    if figure is not None and figure.suffix.lower() not in (".png", ".svg", ".pdf"):
        cli.problems.append(f"--figure {figure}: give a .png, .svg or .pdf file")
    result = cli.run(
        lambda: RollerStudyJob(robot=robot, robot_source=args.robot, deltas_deg=deltas)
    )
    image = None
    if figure is not None:  # rendered before any file is written
        import io

        import matplotlib

        from mecanum.plotting import plot_roller_study

        fig = plot_roller_study(result.value)[0].figure
        buffer = io.BytesIO()
        kind = figure.suffix.lower().lstrip(".")
        # No creation date and fixed SVG ids: the same study gives the same bytes.
        metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(kind, {})
        with matplotlib.rc_context({"svg.hashsalt": "mecanum"}):
            fig.savefig(buffer, format=kind, metadata=metadata)
        image = buffer.getvalue()
    written = []
    if out is not None:
        write_csv(out, result, args)
        written.append(str(out))
    if image is not None:
        from mecanum.io.atomic import atomic_write_bytes

        try:
            atomic_write_bytes(figure, image)
        except OSError as exc:
            raise UsageError(f"--figure {figure}: cannot write: {exc.strerror or exc}") from exc
        written.append(str(figure))
    print(result.summary[0])
    if written:
        print(f"wrote {', '.join(written)}")
    return EXIT_OK
