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

* ``report.html``: one self-contained offline page (figures inlined, no external
  resources) with, per figure, what the thesis printed, what the model gives and
  the closed-form checks computed in this run, the robot's parameters and Table 2.1
  beside the model;
* ``<figure>.png``: the same figures as files;
* ``<figure>.csv`` + ``<figure>.csv.json``: the data behind each figure, in the
  time-series format of ``docs/formats.md``.

The sections are computed in :mod:`mecanum.report.sections` (one module per part of
the thesis); this module assembles the page. Everything is computed and rendered in
memory first; the files are then written atomically (``mecanum.io``), the CSVs first
and the report last, so a failure never leaves a half-written report.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

from mecanum import __version__
from mecanum.geometry import RobotSpec, preset
from mecanum.io.atomic import write_together
from mecanum.io.results import write_timeseries_csv
from mecanum.plotting import DEFAULT_DPI
from mecanum.report.html import Report, ReportFigure, ReportTable
from mecanum.report.sections import allocation, dynamics, kinematics, towing, trailers
from mecanum.report.sections.allocation import (
    DIAGONAL_CASES,
    GEAR_RATIOS,
    LISSAJOUS_PERIOD,
    LISSAJOUS_YAW,
    TURNING_RATE,
    dcx16s_robot,
)
from mecanum.report.sections.dynamics import (
    D11_T_END,
    D11_TORQUES,
    DRIVE_VOLTAGE,
    SI_TORQUE,
    off_centre_robot,
    thesis_unit_robot,
)
from mecanum.report.sections.kinematics import CIRCLE_PERIOD, CIRCLE_RADIUS, DIAGONAL_SPEED
from mecanum.report.sections.piece import DEMO_DT, DEMO_T_END, Piece, _g
from mecanum.report.sections.trailer_inputs import thesis_trailer

__all__ = [
    "CIRCLE_PERIOD",
    "CIRCLE_RADIUS",
    "D11_TORQUES",
    "D11_T_END",
    "DEMO_DT",
    "DEMO_T_END",
    "DIAGONAL_CASES",
    "DIAGONAL_SPEED",
    "DRIVE_VOLTAGE",
    "GEAR_RATIOS",
    "LISSAJOUS_PERIOD",
    "LISSAJOUS_YAW",
    "SI_TORQUE",
    "TURNING_RATE",
    "build_demo",
    "dcx16s_robot",
    "off_centre_robot",
    "thesis_trailer",
    "thesis_unit_robot",
]

# -- the page --------------------------------------------------------------------------------


def _robot_table(robot: RobotSpec) -> ReportTable:
    rows = [
        [
            str(i + 1),
            w.name,
            f"{w.x:+.3f}",
            f"{w.y:+.3f}",
            f"{w.radius:.3f}",
            f"{math.degrees(w.roller_angle):+.0f}",
            f"{math.degrees(w.heading):.0f}",
        ]
        for i, w in enumerate(robot.wheels)
    ]
    return ReportTable(
        ["wheel", "name", "x [m]", "y [m]", "R [m]", "δ [°]", "heading [°]"],
        rows,
        caption=f"Robot {robot.name!r}: wheel centres in the body frame at G",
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
        tables=[_robot_table(robot)],
    )


def _compute(dt: float, dpi: int) -> tuple[RobotSpec, list[Piece]]:
    robot = preset("thesis")
    pieces = [
        *kinematics.pieces(robot, dt, dpi),
        *dynamics.pieces(dt, dpi),
        *allocation.pieces(dt, dpi),
        *trailers.pieces(robot, dt, dpi),
        *towing.pieces(robot, dpi),
    ]
    return robot, pieces


def build_demo(out_dir: str | os.PathLike, *, dt: float = DEMO_DT, dpi: int = DEFAULT_DPI) -> Path:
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

    Returns
    -------
    Path
        The report, ``out_dir / "report.html"``.

    Raises
    ------
    OSError
        If the files cannot be written (no report is left half-written).
    """
    start = time.perf_counter()
    out = Path(out_dir)
    robot, pieces = _compute(dt, dpi)
    report = Report(
        "mecanum demo: thesis chapter 2 reproduced with the corrected model",
        subtitle="Kinematics of the four-wheel Mecanum robot (§2.2), the roller-angle "
        "study (§2.3, Table 2.1), its dynamics (§2.4, Figs 2.10–2.11) and its inverse "
        "dynamics with energy-optimal torques and voltages within the motor's limits (§2.5, "
        "'Figure 11', Figs 2.12–2.14), and the robot towing a trailer (§2.6, Figs 2.16–2.21)",
    )
    _intro(report, robot)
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
