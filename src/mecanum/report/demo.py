"""``mecanum demo``: thesis chapter 2 (§2.2–2.6) reproduced with the corrected model.

:func:`build_demo` runs the thesis' kinematic examples — Fig 2.4 and 2.5 (forward
kinematics from three wheel rates), Figs 2.6–2.8 (inverse kinematics of
trajectories), Table 2.1 and Fig 2.9 (the roller-angle test) — and its dynamics —
Figs 2.10 and 2.11 (equal torques, in the thesis' own units and in SI), the printed
equations (8)–(10) against the corrected ones on an off-centre robot (ERRATA
D9–D11), and the thesis robot driven by voltages through its motors — and its
inverse dynamics (§2.5) — 'Figure 11' and Figs 2.12–2.14 (energy-optimal torques and
voltages, ERRATA S1–S12), the energy of other allocations, and the feasibility of the
Lissajous on a 100 mm-wheel robot within the DCX 16 S's 6 V (time scaling, gear ratios,
closed loop) — and the robot–trailer system (§2.6) — the constraint matrices as
printed beside the model's, degrees of freedom and solvable known sets (ERRATA
TR1–TR11), the singular configuration of scenario 1 (TR3), Figs 2.16–2.18 (scenario 2,
with the printed +l row's run, TR4) and Figs 2.19–2.21 (scenario 4) — checks each
against its closed form or the power balance, and writes into one directory

* ``report.html``: one self-contained offline page under 5 MB (scripts and data inlined,
  no external resources; the PNGs linked beside it unless ``embed_png``) with, per
  figure, what the thesis printed, what the model gives and the closed-form checks
  computed in this run, the robot's parameters and Table 2.1 beside the model; each
  section has the id of the thesis figure or table it reproduces (``fig-2-4`` …
  ``fig-2-21``, ``table-2-1``, :data:`THESIS_IDS`),
  interactive plotly versions of its figures (the thesis figures on their own, then
  every column of its CSV, drawn lazily: those on screen first, after the page has loaded)
  with a link to the PNG beside it, and, where the run has a pose,
  an animation of the robot (and trailer) driving it (:mod:`mecanum.report.interactive`);
* ``<figure>.png``: the same figures as files;
* ``<figure>.csv`` + ``<figure>.csv.json``: the data behind each figure, in the
  time-series format of ``docs/formats.md``.

The sections are computed in :mod:`mecanum.studies.thesis` and rendered in
:mod:`mecanum.report.sections` (one module per part of the thesis); this module
assembles the page. Everything is computed and rendered in
memory first; the files are then written atomically (``mecanum.io``), the CSVs first
and the report last, so a failure never leaves a half-written report.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

from mecanum import __version__
from mecanum.geometry import RobotSpec, preset
from mecanum.io.atomic import write_together
from mecanum.io.results import _cpus, write_timeseries_csv
from mecanum.plotting import DEFAULT_DPI
from mecanum.report.html import Report, ReportFigure, ReportTable
from mecanum.report.interactive import (
    AnimationBlock,
    InteractiveFigure,
    PlotSpec,
    figures_from_columns,
)
from mecanum.report.results import parameter_table, robot_table
from mecanum.report.sections import allocation, dynamics, kinematics, planning, towing, trailers
from mecanum.report.sections.piece import DEMO_DT, DEMO_T_END, Piece, _g
from mecanum.studies.thesis.allocation import (
    DIAGONAL_CASES,
    GEAR_RATIOS,
    LISSAJOUS_PERIOD,
    LISSAJOUS_YAW,
    TURNING_RATE,
    dcx16s_robot,
)
from mecanum.studies.thesis.dynamics import (
    D11_T_END,
    D11_TORQUES,
    DRIVE_VOLTAGE,
    SI_TORQUE,
    off_centre_robot,
    thesis_unit_robot,
)
from mecanum.studies.thesis.kinematics import CIRCLE_PERIOD, CIRCLE_RADIUS, DIAGONAL_SPEED
from mecanum.studies.thesis.trailer_inputs import thesis_trailer

__all__ = [
    "CIRCLE_PERIOD",
    "CIRCLE_RADIUS",
    "D11_TORQUES",
    "D11_T_END",
    "DEMO_ANIMATION_FRAMES",
    "DEMO_DT",
    "DEMO_T_END",
    "DIAGONAL_CASES",
    "DIAGONAL_SPEED",
    "DIFFERENCES",
    "DRIVE_VOLTAGE",
    "GEAR_RATIOS",
    "LISSAJOUS_PERIOD",
    "LISSAJOUS_YAW",
    "SI_TORQUE",
    "THESIS_IDS",
    "THESIS_SECTIONS",
    "TURNING_RATE",
    "build_demo",
    "dcx16s_robot",
    "off_centre_robot",
    "thesis_trailer",
    "thesis_unit_robot",
]

# -- the thesis' figure numbers: anchors and the interactive figures ------------------------

#: Frames of each animation in the demo (the page embeds them; 300 play smoothly).
DEMO_ANIMATION_FRAMES = 300


def _wheels(fmt: str, wheels) -> tuple[str, ...]:
    return tuple(fmt.format(i) for i in wheels)


def _path(title: str, x: str, y: str, label: str) -> PlotSpec:
    return PlotSpec(title, x, (y,), "path", (label,))


_DELTAS = (10, 30, 45, 60)
#: Per demo section (its key): the element id of the thesis figure or table it reproduces
#: (``fig-2-4``), and the thesis figures drawn on their own, as
#: (id or None when the section's id names it, title, panels).
THESIS_SECTIONS: dict[str, tuple[str, tuple[tuple[str | None, str, tuple[PlotSpec, ...]], ...]]]
THESIS_SECTIONS = {
    "fig2_4": ("fig-2-4", ()),
    "fig2_5": ("fig-2-5", ()),
    "fig2_6": (
        "fig-2-6",
        (
            (
                None,
                "Fig 2.6: φ2 and φ3",
                (PlotSpec("φ2, φ3 [rad]", "t_s", ("phi2_rad", "phi3_rad")),),
            ),
        ),
    ),
    "fig2_7": ("fig-2-7", ()),
    "fig2_8": ("fig-2-8", ()),
    "fig2_9": (
        "table-2-1",
        (
            (
                "fig-2-9",
                "Fig 2.9: φ4(t) for δ = 10°, 30°, 45°, 60° (Table 2.1 inputs)",
                (
                    PlotSpec(
                        "wheel 4 angle φ4 [rad]",
                        "t_s",
                        tuple(f"phi4_delta{d}_rad" for d in _DELTAS),
                        labels=tuple(f"δ = {d}°" for d in _DELTAS),
                    ),
                    PlotSpec(
                        "wheel 4 rate φ̇4 [rad/s]",
                        "t_s",
                        tuple(f"phidot4_delta{d}_rad_s" for d in _DELTAS),
                        labels=tuple(f"δ = {d}°" for d in _DELTAS),
                    ),
                ),
            ),
        ),
    ),
    "fig2_10": ("fig-2-10", ()),
    "fig2_11": ("fig-2-11", ()),
    "fig2_13": (
        "fig-2-13",
        (
            (
                None,
                "Fig 2.13: voltages U_i for x = y = t (min ΣU²)",
                (PlotSpec("U_i [V]", "t_s", _wheels("minU_U{}_V", range(1, 5))),),
            ),
        ),
    ),
    "fig2_12": (
        "fig-2-12",
        (
            (
                None,
                "Fig 2.12: torques M_i for x = cos 2t, y = sin t (min ΣM²)",
                (
                    PlotSpec(
                        "M_i [N·m], closed form (A18) of wheel 1",
                        "t_s",
                        (*_wheels("M{}_Nm", range(1, 5)), "closed_form_M1_Nm"),
                    ),
                ),
            ),
            (
                "fig-2-14",
                "Fig 2.14: voltages U_i for x = cos 2t, y = sin t (min ΣU²)",
                (PlotSpec("U_i [V]", "t_s", _wheels("minU_U{}_V", range(1, 5))),),
            ),
        ),
    ),
    "fig2_16": (
        "fig-2-16",
        (
            (None, "Fig 2.16: path of the robot's G", (_path("G", "x_m", "y_m", "G"),)),
            (
                "fig-2-17",
                "Fig 2.17: path of the trailer's centre T",
                (_path("T", "xT_m", "yT_m", "T"),),
            ),
            (
                "fig-2-18",
                "Fig 2.18: wheel rates φ̇5 (left) and φ̇6 (right)",
                (PlotSpec("φ̇5, φ̇6 [rad/s]", "t_s", ("phidot5_rad_s", "phidot6_rad_s")),),
            ),
        ),
    ),
    "fig2_19": (
        "fig-2-19",
        (
            (None, "Fig 2.19: path of the robot's G", (_path("G", "x_m", "y_m", "G"),)),
            (
                "fig-2-20",
                "Fig 2.20: path of the trailer's centre T",
                (_path("T", "xT_m", "yT_m", "T"),),
            ),
            (
                "fig-2-21",
                "Fig 2.21: wheel rate φ̇4 of the robot",
                (PlotSpec("φ̇4 [rad/s]", "t_s", ("phidot4_rad_s",)),),
            ),
        ),
    ),
}
#: The thesis figure and table ids of chapter 2 the demo has an element for.
THESIS_IDS = (
    *(f"fig-2-{k}" for k in range(4, 9)),
    "table-2-1",
    *(f"fig-2-{k}" for k in (9, *range(10, 15), *range(16, 22))),
)


def _plots(p: Piece) -> list[InteractiveFigure]:
    """The interactive figures of a section: its thesis figures, then all its columns."""
    _, thesis = THESIS_SECTIONS.get(p.key, (None, ()))
    cols = p.csv_columns
    out = [
        InteractiveFigure(title, panels, cols, element_id=ident) for ident, title, panels in thesis
    ]
    has_path = any(panel.kind == "path" for _, _, panels in thesis for panel in panels)
    skip = ("path of G", "path of the trailer centre T") if has_path else ()
    return out + figures_from_columns(cols, skip=skip)


def _animations(p: Piece) -> list[AnimationBlock]:
    """The robot driving the section's run, when its columns have a pose and its sidecar a robot."""
    from mecanum.animation import robot_and_trailer, scene_from_columns

    cols, side = p.csv_columns, p.sidecar
    for prefix, robot_key in (("", "robot"), ("si_", "si_robot")):
        if all(f"{prefix}{c}" in cols for c in ("x_m", "y_m", "psi_rad")) and robot_key in side:
            robot, trailer = robot_and_trailer(
                {"robot": side[robot_key], "trailer": side.get("trailer")}, p.key
            )
            scene = scene_from_columns(
                cols, robot, trailer, max_frames=DEMO_ANIMATION_FRAMES, prefix=prefix
            )
            what = "the robot towing its trailer" if trailer else "the robot"
            units = " (the SI twin of the run)" if prefix else ""
            return [AnimationBlock(scene, f"Animation: {what} driving this run{units}")]
    return []


# -- the page --------------------------------------------------------------------------------


#: Where the printed thesis differs from the corrected model, figure by figure:
#: (thesis figures, what differs, ERRATA ids, the id of the section that shows it).
DIFFERENCES = (
    ("Figs 2.4–2.8", "Nothing in the kinematics: the constraints and matrices are correct. The "
     "heading is holonomic (ψ follows from the wheel angles); the trajectories of Figs 2.6–2.8 "
     "are not stated (each section states our choice).", "K1–K5", "fig-2-4"),
    ("Table 2.1, Fig 2.9", "x ≡ y cannot be reached for δ ≠ 45° with φ̇2 = a2 t, φ̇3 = a3 t; the "
     "printed pairs miss the line; the printed x(10 s) is the body-frame distance R a2 t²/4; "
     "the 45° row is 0.2 % off; the normalisation a2 + a3 = 1 fails at 10° and 30°.",
     "R1–R5", "table-2-1"),
    ("Figs 2.10, 2.11", "Units inconsistent (mm with unit masses); the printed equations (8)–(10) "
     "(a33, a34, a35) break the power balance on an off-centre robot.", "D9–D12",
     "printed-vs-corrected"),
    ("'Figure 11', Fig 2.13", "Uniform motion x = y = t needs no torque at all (M ≡ 0): the "
     "voltages are pure back-EMF.", "S12", "fig-2-13"),
    ("Figs 2.12, 2.14", "Eq. (16) and C have the wrong lever and sign; C_u and C_v are printed "
     "with wrong units; the Fig 2.14 caption says cos t for the cos 2t run; min ΣU² is the "
     "motor model of min ΣM² in any geometry.", "S3, S5, S7, S9, S11", "fig-2-12"),
    ("Figs 2.16–2.18", "The printed lateral row of scenario 2 (+l) pushes the trailer away; "
     "the corrected row has −l.", "TR4", "fig-2-16"),
    ("Figs 2.19–2.21", "Initial angles, δ5, δ6, l, p and φ̇6(t) are not given (our choices are "
     "stated).", "TR9, TR11", "fig-2-19"),
    ("§2.6 matrices", "Scenario 1 wheel-5 sign, scenario 3 θ̇ entries; the conclusions' "
     "'three' known rates contradict the degrees of freedom 4, 3, 5, 4.",
     "TR1, TR6–TR8, TR10", "trailer-matrices"),
)  # fmt: skip


def _anchor(p: Piece) -> str:
    """The section id of a piece: its thesis figure's (``fig-2-4``), else its key with hyphens."""
    return THESIS_SECTIONS.get(p.key, (p.key.replace("_", "-"),))[0]


def _differences(report: Report, pieces: list[Piece]) -> None:
    titles = {_anchor(p): p.title for p in pieces}
    rows = [[fig, what, ids, titles.get(anchor, anchor)] for fig, what, ids, anchor in DIFFERENCES]
    links = {(i, 3): f"#{anchor}" for i, (*_, anchor) in enumerate(DIFFERENCES)}
    report.add_section(
        "Where the printed thesis differs — a summary",
        [
            "Each section below shows in detail, with the numbers of this run, where the "
            "thesis' printed equations or results differ from the corrected model (ERRATA.md). "
            "In short:"
        ],
        tables=[
            ReportTable(
                ["thesis", "what differs", "ERRATA", "section"],
                rows,
                caption="The printed thesis against the corrected model (the section "
                "column links to the section that shows it)",
                links=links,
            )
        ],
        anchor="differences",
    )


def _intro(report: Report, robot: RobotSpec) -> None:
    w = robot.wheels[0]
    report.add_section(
        "The robot and the conventions",
        [
            "This page reruns the examples of the thesis (chapter 2: kinematics §2.2, the "
            "roller-angle test §2.3, dynamics §2.4, inverse dynamics and energy-optimal "
            "torques and voltages §2.5, the robot towing a trailer §2.6) with mecanum's model "
            "and corrections (ERRATA K1–K6, R1–R5, D1–D13, S1–S12, TR1–TR11), and asks what the "
            "thesis does not: whether its motor can deliver what it computes, and where the "
            "trailer's known wheel rates stop determining the motion. Every number quoted "
            "below was computed in the run that made this page.",
            f"The thesis' simulation robot: l1 = l2 = {abs(w.x):g} m, d1 = d2 = {abs(w.y):g} m, "
            f"wheel radius R = {w.radius:g} m, rollers (45°, −45°, −45°, 45°). Only the wheel "
            "geometry enters kinematics. The thesis gives no SI masses; the preset's (chassis "
            "0.8 kg, wheels 0.02 kg, table in the Fig 2.10 section) are illustrative and enter "
            "the dynamics sections only, as does its motor, the Maxon DCX 16 S of §2.5.",
            "Conventions: world frame fixed; body frame at the centre of mass G, x forward, y "
            "left; angles counter-clockwise; wheel 1 front-left, 2 front-right, 3 rear-left, 4 "
            "rear-right; a positive wheel rate rolls the wheel forward; δ is the angle between "
            "the wheel axle and the roller axis. Units are SI (lengths in m, angles in rad) "
            "unless a column says mm or degrees.",
            "Reading this page: each section has the id of the thesis figure or table it "
            "reproduces (report.html#fig-2-12); its interactive plots zoom when you drag, show "
            "values when you hover and reset on a double-click; the PNG linked under each "
            "('Static figure', beside this page) is what prints. The animations show the "
            "robot (and trailer) driving the run, to "
            "scale, with each wheel's rolling speed as an arrow and the wheels that slip or "
            "whose motor is at its limit highlighted: play, pause, drag the slider, change the "
            "speed, or follow the robot (docs/report.md). The page needs no network.",
            f"Numerics: forward runs integrate x, y, ψ and the wheel angles with adaptive "
            f"DOP853 (rtol 1e-12, the thesis' unspecified '50 iterations' replaced, ERRATA K4); "
            f"inverse runs take the wheel rates exactly from (K5) and integrate the angles. "
            f"Dynamic runs integrate the corrected equations of motion, the reduced form (D7) "
            f"of docs/theory/dynamics.md, with DOP853 at rtol 1e-12 (the thesis used RK4); the "
            f"thesis' printed (8)–(10) are integrated with DOP853 at rtol 1e-11. Robot–trailer "
            f"runs integrate q̇ = P(q) φ̇_K (T10) with DOP853 at rtol 1e-12 and stop at a "
            f"singular configuration. Every figure spans {_g(DEMO_T_END)} s (the off-centre "
            f"comparison {_g(D11_T_END)} s), sampled every {_g(DEMO_DT)} s.",
        ],
        tables=[robot_table(robot), parameter_table(robot)],
    )


#: The stages of :func:`build_demo`, in order, as its ``progress`` callback names them.
STAGES = (
    "§2.2–2.3 kinematics",
    "§2.4 dynamics",
    "§2.5 allocation",
    "§2.6 trailers",
    "towing",
    "planning",
    "report",
)


def _stage_calls(robot: RobotSpec, dt: float, dpi: int) -> tuple:
    """(function, arguments, seconds) of each stage of :data:`STAGES` but the report, in its
    order; the seconds are what the stage took in one process on the 2-core machine
    (2026-12-25, the default ``dt`` and ``dpi``), so that the processes start the longest first.
    """
    return (
        (kinematics.pieces, (robot, dt, dpi), 4.9),
        (dynamics.pieces, (dt, dpi), 3.3),
        (allocation.pieces, (dt, dpi), 8.1),
        (trailers.pieces, (robot, dt, dpi), 6.2),
        (towing.pieces, (robot, dpi), 2.7),
        (planning.pieces, (dpi,), 0.8),
    )


def _compute(dt: float, dpi: int, progress, workers: int | None) -> tuple[RobotSpec, list[Piece]]:
    """The robot and every section's pieces, in the order of :data:`STAGES`.

    The stages do not depend on one another, so with more than one worker they run in a pool
    of processes (``forkserver`` where it exists, else ``spawn``: fresh interpreters, not forks
    of a process that may hold threads), the longest first; each stage computes the same
    numbers in any process (its inputs are its arguments). ``progress`` is called as each
    stage's pieces are awaited, in order. A stage that raises stops the others that have not
    started, and its error is raised here. Where no pool of processes can be started (some
    containers have no POSIX semaphores or no /dev/shm, and CPython then raises at the pool's
    creation or its first processes' start), the stages run in this process, as with one
    worker: the same bytes, in the time of one process.
    """
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    robot = preset("thesis")
    calls = _stage_calls(robot, dt, dpi)
    workers = min(len(calls), _cpus() if workers is None else workers)
    submitted = _submitted(calls, workers) if workers > 1 else None
    pieces: list[Piece] = []
    if submitted is None:
        for stage, (func, args, _) in zip(STAGES, calls, strict=False):
            progress(stage)
            pieces.extend(func(*args))
        return robot, pieces
    pool, futures = submitted
    try:
        for k, stage in enumerate(STAGES[: len(calls)]):
            progress(stage)
            pieces.extend(futures[k].result())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return robot, pieces


def _submitted(calls, workers: int):
    """A pool of ``workers`` processes with every call submitted to it, the longest first, and
    the futures by the calls' indices; None where the pool cannot start here."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    try:
        # NotImplementedError: a Python without named semaphores (no sem_open), which
        # concurrent.futures checks first; OSError: semaphores or pipes refused (ENOSYS where
        # /dev/shm is missing, EMFILE without file descriptors to spare)
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    except (NotImplementedError, OSError):
        return None
    try:
        futures = {}
        for k in sorted(range(len(calls)), key=lambda k: -calls[k][2]):
            futures[k] = pool.submit(calls[k][0], *calls[k][1])  # starts the processes
    except BaseException as exc:  # Ctrl-C too: no process is left behind
        pool.shutdown(wait=True, cancel_futures=True)
        if isinstance(exc, OSError):
            return None
        raise
    return pool, futures


def build_demo(
    out_dir: str | os.PathLike,
    *,
    dt: float = DEMO_DT,
    dpi: int = DEFAULT_DPI,
    progress: Callable[[str], None] | None = None,
    embed_png: bool = False,
    workers: int | None = None,
) -> Path:
    """Reproduce thesis chapter 2 (§2.2–2.6) with the corrected model into ``out_dir``.

    Writes ``report.html`` (self-contained, offline), one PNG and one CSV with its
    JSON sidecar per figure: ``fig2_4`` … ``fig2_8``, ``fig2_9`` (Table 2.1 runs and
    wheel 4), ``roller_study``, ``fig2_10`` and ``fig2_11`` (equal torques; thesis
    units, with ``si_*`` columns of the SI twin), ``printed_vs_corrected`` (thesis
    (8)–(10) against (D7), ERRATA D11), ``voltage_drive`` (6 V on the DCX 16 S), and of
    §2.5 ``fig2_13`` ('Figure 11' and Fig 2.13, x = y = t), ``fig2_12`` (Figs 2.12/2.14,
    the Lissajous), ``allocation_energy`` (compare_allocations) and ``feasibility`` (the
    DCX 16 S at 6 V on 100 mm wheels: time scaling and gear ratios), and of §2.6
    ``trailer_matrices`` (the printed constraint matrices beside the model's, DOF and known
    sets; its CSV holds the determinant sweeps), ``trailer_singularity`` (scenario 1 at
    β − θ = −90°, ERRATA TR3), ``fig2_16`` (Figs 2.16–2.18, scenario 2, with ``printed_*``
    columns of the printed +l row, TR4) and ``fig2_19`` (Figs 2.19–2.21, scenario 4). Each
    CSV of §2.5 holds :meth:`~mecanum.allocation.AllocationResult.columns`, each trailer run's
    :meth:`~mecanum.articulated.TrailerRun.columns`, and the section's extra columns.

    Parameters
    ----------
    out_dir : path
        Output directory; created (with its parents) if missing. Existing files of the
        same names are replaced.
    dt : float
        Output interval of every run [s].
    dpi : int
        Resolution of the PNGs.
    progress : callable, optional
        Called with the name of each stage (:data:`STAGES`), in order, as the build waits for
        it (the command line shows a progress bar with it).
    embed_png : bool
        Also inline the PNGs in the page (``mecanum demo --embed-png``); by default the
        page links them beside it, as it draws every figure interactively (the page stays
        under 5 MB; with the PNGs ~10 MB).
    workers : int, optional
        Processes that compute the sections side by side (default: the CPUs this process may
        use, at most one a stage; 1 computes them in this process). The files are the same
        bytes for any number.

    Returns
    -------
    Path
        The report, ``out_dir / "report.html"``.

    Raises
    ------
    ValueError
        If ``workers`` is below 1.
    OSError
        If the files cannot be written (no report is left half-written).
    """
    start = time.perf_counter()
    out = Path(out_dir)
    progress = progress or (lambda stage: None)
    robot, pieces = _compute(dt, dpi, progress, workers)
    progress(STAGES[-1])
    report = Report(
        "mecanum demo: thesis chapter 2 reproduced with the corrected model",
        subtitle="Kinematics of the four-wheel Mecanum robot (§2.2), the roller-angle "
        "study (§2.3, Table 2.1), its dynamics (§2.4, Figs 2.10–2.11) and its inverse "
        "dynamics with energy-optimal torques and voltages within the motor's limits (§2.5, "
        "'Figure 11', Figs 2.12–2.14), and the robot towing a trailer (§2.6, Figs 2.16–2.21)",
        embed_png=embed_png,
    )
    _intro(report, robot)
    _differences(report, pieces)
    for p in pieces:
        report.add_section(
            p.title,
            p.paragraphs,
            figures=[ReportFigure(p.png, p.caption, file=f"{p.key}.png")],
            tables=p.tables,
            files=[
                (
                    f"{p.key}.csv (the data of this section; sidecar {p.key}.csv.json)",
                    f"{p.key}.csv",
                )
            ],
            anchor=_anchor(p),
            plots=_plots(p),
            animations=_animations(p),
        )
    out.mkdir(parents=True, exist_ok=True)
    for p in pieces:
        write_timeseries_csv(out / f"{p.key}.csv", p.csv_columns, p.sidecar)
    elapsed = time.perf_counter() - start
    report.footer = (
        f"Made by mecanum {__version__} (mecanum.report.demo.build_demo) in "
        f"{elapsed:.1f} s. No external resources: this page works offline."
    )
    files = {out / f"{p.key}.png": p.png for p in pieces}
    path = out / "report.html"
    files[path] = report.render().encode("utf-8")
    write_together(files)
    return path
