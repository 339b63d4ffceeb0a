"""The ``report`` and ``animate`` commands: a result CSV as a page or a video (``docs/cli.md``).

* ``mecanum report RESULT.csv… --out F.html`` — one interactive, offline HTML page of
  any result CSVs the commands wrote (:func:`mecanum.report.results.build_results_report`);
* ``mecanum animate RESULT.csv --out F.gif|F.mp4`` — the robot (and trailer) driving the
  run as a GIF or MP4 (:func:`mecanum.animation.write_animation`).

Both check their inputs and flags before any work, refuse an existing output unless
``--force``, and write atomically: a failure leaves no file.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from mecanum.cli._common import EXIT_OK, Commands, UsageError, add_force, out_path, positive

__all__ = ["add_parser", "run_animate", "run_report"]

#: Default length of a video when the run is longer [s]: real time up to this.
MAX_DEFAULT_DURATION = 30.0
#: At most this many video frames (fps × duration): rendering takes ~0.05 s a frame.
MAX_VIDEO_FRAMES = 10_000


def add_parser(commands: Commands) -> None:
    """Add ``report`` and ``animate``."""
    f = commands.add(
        "report",
        "an interactive HTML report of result CSVs",
        "Write one self-contained, offline HTML page with interactive plots of the columns "
        "of each result CSV and an animation of the robot driving it (from the CSV's "
        "sidecar).",
    )
    f.parser.add_argument("results", nargs="+", metavar="RESULT.csv", help="result CSV files")
    f.one("--out", required=True, metavar="F.html", help="the HTML file to write")
    f.one("--title", metavar="TEXT", help="page title; default from the file names")
    add_force(f)
    f.parser.set_defaults(handler=run_report)

    f = commands.add(
        "animate",
        "the robot driving a result, as a GIF or MP4",
        "Render the robot (and trailer) driving the run of a result CSV, with its path, "
        "wheel-rate arrows and slip/limit highlights, to a GIF (Pillow) or an MP4 (the "
        "ffmpeg of imageio-ffmpeg).",
    )
    f.parser.add_argument("result", metavar="RESULT.csv", help="a result CSV with its sidecar")
    f.one("--out", required=True, metavar="F.gif|F.mp4", help="the video file (by suffix)")
    f.one("--fps", default="20", metavar="N", help="frames per second; default 20")
    f.one(
        "--duration",
        metavar="S",
        help=f"length of the video [s]; default the run's span (real time), at most "
        f"{MAX_DEFAULT_DURATION:g} s",
    )
    f.one("--dpi", default="100", metavar="DPI", help="resolution of the 6.4 × 4.8 in frames")
    add_force(f)
    f.parser.set_defaults(handler=run_animate)


def _input_file(text: str, what: str, problems: list[str]) -> Path | None:
    p = Path(text)
    if not p.exists():
        problems.append(f"{what} {text}: no such file")
        return None
    if not p.is_file():
        problems.append(f"{what} {text}: not a file")
        return None
    return p


def run_report(args: argparse.Namespace) -> int:
    """``mecanum report``: write the HTML report of the result CSVs."""
    problems: list[str] = []
    paths = [_input_file(t, "RESULT.csv", problems) for t in args.results]
    out = out_path(args.out, "--out", problems, force=args.force, sidecar=False)
    if out is not None and out.suffix.lower() not in (".html", ".htm"):
        problems.append(f"--out {args.out}: expected an .html file, got {out.suffix or 'none'!r}")
    if problems:
        raise UsageError(problems=problems)
    assert out is not None
    from mecanum.report.results import build_results_report

    path = build_results_report(paths, out, title=args.title)
    print(f"wrote {path}")
    return EXIT_OK


def run_animate(args: argparse.Namespace) -> int:
    """``mecanum animate``: write the GIF or MP4 of a result CSV."""
    problems: list[str] = []
    src = _input_file(args.result, "RESULT.csv", problems)
    out = out_path(args.out, "--out", problems, force=args.force, sidecar=False)
    if out is not None and out.suffix.lower() not in (".gif", ".mp4"):
        problems.append(
            f"--out {args.out}: expected a .gif or .mp4 file (the format follows the "
            f"suffix), got {out.suffix or 'none'!r}"
        )
    fps = positive(args.fps, "--fps", problems, "frames/s")
    duration = positive(args.duration, "--duration", problems, "s") if args.duration else None
    dpi = positive(args.dpi, "--dpi", problems)
    if fps is not None and duration is not None and fps * duration > MAX_VIDEO_FRAMES:
        problems.append(
            f"--fps {args.fps} × --duration {args.duration} = {fps * duration:g} frames; "
            f"at most {MAX_VIDEO_FRAMES}"
        )
    if out is not None and out.suffix.lower() == ".mp4":
        from mecanum.animation import ffmpeg_path
        from mecanum.errors import InputError

        try:  # before any work: a missing extra is input to fix, exit 2
            ffmpeg_path()
        except InputError as exc:
            problems.append(f"--out {args.out}: {exc}")
    if problems:
        raise UsageError(problems=problems)
    assert src is not None and out is not None and fps is not None and dpi is not None
    from mecanum.animation import load_scene, write_animation

    scene = load_scene(src)
    if duration is None:
        span = float(scene.t[-1] - scene.t[0])
        duration = min(span, MAX_DEFAULT_DURATION) if span > 0 else 1.0
        if fps * duration > MAX_VIDEO_FRAMES:
            duration = MAX_VIDEO_FRAMES / fps
    frames = max(2, round(fps * duration))
    write_animation(scene, out, fps=fps, duration=duration, dpi=math.ceil(dpi))
    print(f"wrote {out} ({frames} frames at {fps:g} frames/s)")
    return EXIT_OK
