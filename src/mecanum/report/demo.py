"""``mecanum demo``: thesis chapter 2 (§2.2–2.5) reproduced with the corrected model.

:func:`build_demo` runs the thesis' kinematic examples — Fig 2.4 and 2.5 (forward
kinematics from three wheel rates), Figs 2.6–2.8 (inverse kinematics of
trajectories), Table 2.1 and Fig 2.9 (the roller-angle test) — and its dynamics —
Figs 2.10 and 2.11 (equal torques, in the thesis' own units and in SI), the printed
equations (8)–(10) against the corrected ones on an off-centre robot (ERRATA
D9–D11), and the thesis robot driven by voltages through its motors — and its
inverse dynamics (§2.5) — 'Figure 11' and Figs 2.12–2.14 (energy-optimal torques and
voltages, ERRATA S1–S12), the energy of other allocations, and the feasibility of the
Lissajous on a 100 mm-wheel robot within the DCX 16 S's 6 V (time scaling, gear ratios,
closed loop) — checks each against its closed form or the power balance, and writes
into one directory

* ``report.html``: one self-contained offline page (figures inlined, no external
  resources) with, per figure, what the thesis printed, what the model gives and
  the closed-form checks computed in this run, the robot's parameters and Table 2.1
  beside the model;
* ``<figure>.png``: the same figures as files;
* ``<figure>.csv`` + ``<figure>.csv.json``: the data behind each figure, in the
  time-series format of ``docs/formats.md``.

Everything is computed and rendered in memory first; the files are then written
atomically (``mecanum.io``), the CSVs first and the report last, so a failure never
leaves a half-written report.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import cumulative_simpson

from mecanum import __version__
from mecanum.allocation import (
    ActuatorLimits,
    allocate,
    closed_loop,
    compare_allocations,
    time_scaling,
)
from mecanum.dynamics.printed import PrintedThesisModel, simulate_printed
from mecanum.dynamics.traction import static_normal_loads
from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot, preset
from mecanum.io.atomic import write_together
from mecanum.io.results import robot_to_dict, write_timeseries_csv
from mecanum.kinematics import KinematicModel
from mecanum.motor import MAXON_DCX16S
from mecanum.plotting import (
    DEFAULT_DPI,
    ROW_MARGINS,
    figure_png,
    new_figure,
    plot_allocation_comparison,
    plot_currents,
    plot_energy,
    plot_path,
    plot_paths_compared,
    plot_pose,
    plot_power,
    plot_roller_study,
    plot_run,
    plot_torques,
    plot_tracking_error,
    plot_traction,
    plot_voltages,
    plot_wheel_rates,
)
from mecanum.report.html import Report, ReportFigure, ReportTable
from mecanum.simulate import (
    KinematicRun,
    inverse_trajectory,
    simulate_dynamics,
    simulate_forward,
)
from mecanum.studies.roller_angle import (
    PRINTED_TABLE_2_1,
    RollerStudyResult,
    roller_study,
)
from mecanum.trajectory import ExpressionTrajectory, circle, diagonal_line, thesis_lissajous

__all__ = [
    "D11_TORQUES",
    "DEMO_DT",
    "DEMO_T_END",
    "DIAGONAL_CASES",
    "DRIVE_VOLTAGE",
    "GEAR_RATIOS",
    "LISSAJOUS_PERIOD",
    "LISSAJOUS_YAW",
    "SI_TORQUE",
    "TURNING_RATE",
    "build_demo",
    "dcx16s_robot",
    "off_centre_robot",
    "thesis_unit_robot",
]

#: Output interval of every run of the demo [s].
DEMO_DT = 0.01
#: Time span of every figure [s]; the thesis' Table 2.1 uses 10 s, its figures do not say.
DEMO_T_END = 10.0
#: Speed of each coordinate on the Fig 2.6 diagonal, dx/dt = dy/dt [m/s] (our choice).
DIAGONAL_SPEED = 0.02
#: Circle of Fig 2.7 (our choice): radius [m], one revolution in the span of the figure [s].
CIRCLE_RADIUS, CIRCLE_PERIOD = 0.1, 10.0
#: Times at which Fig 2.4 is compared with x = y = R t²/4 [s].
FIG_2_4_CHECK_TIMES = (1.0, 2.0, 5.0, 10.0)
#: Roller angles the thesis shows in Fig 2.9 [deg].
FIG_2_9_DELTAS = (10.0, 30.0, 45.0, 60.0)
#: Times at which Figs 2.10/2.11 are compared with their closed forms [s].
FIG_2_10_CHECK_TIMES = (1.0, 2.0, 5.0, 10.0)
#: The thesis' torque unit "N·mm" read in SI, for the SI twins of Figs 2.10/2.11 [N·m].
SI_TORQUE = 1e-3
#: The off-centre case of docs/theory/dynamics.md §12 (ERRATA D11): torques M_i(t) [N·m] of
#: wheels 1–4 and the time span [s].
D11_TORQUES = ("-0.5 + 0.5*sin(t)", "1", "-0.3*t", "0.8 + 0.4*cos(t)")
D11_T_END = 5.0
#: The voltage step of the voltage-driven example, on every motor [V] (the DCX 16 S's U_n).
DRIVE_VOLTAGE = 6.0
#: Yaw rate ψ̇ of the turning variant of x = y = t [rad/s].
TURNING_RATE = 0.5
#: x = y = t and its two variants that need torque: (key, label, x, y, ψ).
DIAGONAL_CASES = (
    ("uniform", "x = y = t", "t", "t", "0"),
    ("turning", f"x = y = t, ψ = {TURNING_RATE:g} t", "t", "t", f"{TURNING_RATE!r}*t"),
    ("accelerating", "x = y = t²/2", "0.5*t**2", "0.5*t**2", "0"),
)
#: §2.5 trajectories are sampled over one period of the Lissajous, 2π s, or DEMO_T_END.
LISSAJOUS_PERIOD = 2 * math.pi
#: Thesis Fig 2.12 with a yaw ψ = 0.3 sin t: ψ̈ ≠ 0 exercises every term of (A18).
LISSAJOUS_YAW = ("cos(2*t)", "sin(t)", "0.3*sin(t)")
#: Gear ratios tried for the DCX 16 S feasibility example (ideal gearbox, η = 1).
GEAR_RATIOS = tuple(range(1, 61))
_COMMAND = ["mecanum", "demo"]


@dataclass
class _Piece:
    """One figure of the demo, computed and rendered, not yet written."""

    key: str
    title: str
    paragraphs: list[str]
    png: bytes
    caption: str
    csv_columns: dict[str, np.ndarray]
    sidecar: dict
    tables: list[ReportTable] = field(default_factory=list)


def _g(x: float, digits: int = 6) -> str:
    """A number for the text: ``digits`` significant digits, −0 shown as 0."""
    x = float(x)
    return f"{x + 0.0:.{digits}g}"


def _e(x: float) -> str:
    """An error for the text, 1 significant digit in e-notation (0 stays 0)."""
    x = float(x)
    return "0" if x == 0 else f"{x:.1e}"


def _rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b) if b != 0 else abs(a - b)


def _expr_rates(texts: Sequence[str]) -> list:
    return [parse_expression(t, name=f"phidot{i + 1}") for i, t in enumerate(texts)]


def _render(run: KinematicRun, title: str, dpi: int) -> bytes:
    return figure_png(plot_run(run, title=title), dpi=dpi)


def _sidecar(robot: RobotSpec, run: KinematicRun, figure: str, inputs: dict) -> dict:
    return {
        "command": _COMMAND,
        "generator": "mecanum.report.demo.build_demo",
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "known_wheels": None if run.known is None else [k + 1 for k in run.known],
        "solver": run.solver,
    }


def _row_at(run: KinematicRun, t: float) -> int:
    i = int(np.argmin(np.abs(run.t - t)))
    if abs(run.t[i] - t) > 1e-9:
        raise RuntimeError(f"no output row at t = {t} s")
    return i


# -- forward kinematics: Figs 2.4, 2.5 ----------------------------------------------------


def _fig_2_4(robot: RobotSpec, dt: float, dpi: int) -> _Piece:
    R = robot.wheels[0].radius
    run = simulate_forward(
        robot, _expr_rates(["0", "t", "t"]), known=(0, 1, 2), t_end=DEMO_T_END, dt=dt
    )
    rows, worst = [], 0.0
    for tc in FIG_2_4_CHECK_TIMES:
        i = _row_at(run, tc)
        x, y = run.pose[i, :2]
        exact = R * run.t[i] ** 2 / 4
        ex, ey = _rel(x, exact), _rel(y, exact)
        worst = max(worst, ex, ey)
        rows.append([_g(tc), _g(x, 12), _g(y, 12), _g(exact, 12), _e(ex), _e(ey)])
    x10 = run.pose[-1, 0]
    paragraphs = [
        "Thesis: Fig 2.4 shows the path of G for φ̇1 = 0, φ̇2 = φ̇3 = t (thesis robot, "
        "rollers (45°, −45°, −45°, 45°)) as a plot without numbers.",
        "Model: wheels 1–3 give the body twist ν = (R t/2, R t/2, 0), so the robot moves "
        "along the diagonal without turning: x = y = R t²/4, ψ = 0, and wheel 4 stands still "
        "(φ̇4 = φ̇2 − φ̇3 + φ̇1 = 0, the compatibility relation of the layout).",
        f"Check in this run: x(10 s) = {_g(x10, 12)} m, closed form R t²/4 = "
        f"{_g(R * 100 / 4, 12)} m, relative error {_e(_rel(x10, R * 25))}; the largest relative "
        f"error of x and y at t = 1, 2, 5, 10 s is {_e(worst)}. max |ψ| = "
        f"{_e(np.abs(run.pose[:, 2]).max())} rad, max |φ4| = "
        f"{_e(np.abs(run.wheel_angles[:, 3]).max())} rad.",
    ]
    table = ReportTable(
        ["t [s]", "x [m]", "y [m]", "R t²/4 [m]", "rel. error x", "rel. error y"],
        rows,
        caption="Fig 2.4: the simulated position against the closed form",
    )
    return _Piece(
        key="fig2_4",
        title="Fig 2.4 — φ̇1 = 0, φ̇2 = φ̇3 = t",
        paragraphs=paragraphs,
        png=_render(run, "Fig 2.4: φ̇1 = 0, φ̇2 = φ̇3 = t", dpi),
        caption="Fig 2.4 reproduced: path with the robot every 2.5 s, pose, wheel angles and "
        "rates (wheels 1–3 given).",
        csv_columns=run.columns(),
        sidecar=_sidecar(robot, run, "Fig 2.4", {"phidot1": "0", "phidot2": "t", "phidot3": "t"}),
        tables=[table],
    )


def _fig_2_5(robot: RobotSpec, dt: float, dpi: int) -> _Piece:
    w = robot.wheels[0]
    R, lever = w.radius, abs(w.x) + abs(w.y)  # l + d
    run = simulate_forward(
        robot, _expr_rates(["0", "sin(t)", "cos(t)"]), known=(0, 1, 2), t_end=DEMO_T_END, dt=dt
    )
    t = run.t
    psi_exact = R * (1 - np.cos(t) - np.sin(t)) / (2 * lever)
    err_psi = np.abs(run.pose[:, 2] - psi_exact).max()
    phi4_exact = 1 - np.cos(t) - np.sin(t)  # φ̇4 = φ̇1 + φ̇2 − φ̇3 integrated
    err_phi4 = np.abs(run.wheel_angles[:, 3] - phi4_exact).max()
    xy = run.pose[:, :2]
    paragraphs = [
        "Thesis: Fig 2.5 shows the path for φ̇1 = 0, φ̇2 = sin t, φ̇3 = cos t as a plot "
        "without numbers.",
        "Model: the yaw rate is ω = R(φ̇2 − φ̇3)/(2(l + d)), so ψ(t) = R(1 − cos t − sin t)/"
        "(2(l + d)) exactly (the heading is holonomic, ERRATA K3), and wheel 4 turns at "
        "φ̇4 = φ̇1 + φ̇2 − φ̇3 = sin t − cos t. The path is a small loop: the wheel rates "
        "are at most 1 rad/s on 10 mm wheels, far smaller than the 0.2 m × 0.1 m robot, so "
        "the path panel is zoomed and arrows show the heading.",
        f"Check in this run: ψ(10 s) = {_g(run.pose[-1, 2], 10)} rad, closed form "
        f"{_g(psi_exact[-1], 10)} rad; max |ψ − closed form| over 0–10 s = {_e(err_psi)} rad "
        f"(relative to max |ψ| = {_g(np.abs(psi_exact).max(), 4)} rad: "
        f"{_e(err_psi / np.abs(psi_exact).max())}); max |φ4 − (1 − cos t − sin t)| = "
        f"{_e(err_phi4)} rad. The path stays within x ∈ [{_g(xy[:, 0].min(), 3)}, "
        f"{_g(xy[:, 0].max(), 3)}] m, y ∈ [{_g(xy[:, 1].min(), 3)}, {_g(xy[:, 1].max(), 3)}] m.",
    ]
    return _Piece(
        key="fig2_5",
        title="Fig 2.5 — φ̇1 = 0, φ̇2 = sin t, φ̇3 = cos t",
        paragraphs=paragraphs,
        png=_render(run, "Fig 2.5: φ̇1 = 0, φ̇2 = sin t, φ̇3 = cos t", dpi),
        caption="Fig 2.5 reproduced: path (zoomed), pose, wheel angles and rates.",
        csv_columns=run.columns(),
        sidecar=_sidecar(
            robot, run, "Fig 2.5", {"phidot1": "0", "phidot2": "sin(t)", "phidot3": "cos(t)"}
        ),
    )


# -- inverse kinematics: Figs 2.6–2.8 ------------------------------------------------------


class _TrajectoryRates:
    """Wheel rates φ̇(t) that make G follow a trajectory, as rate functions of t.

    Used to drive the forward model with the inverse solution (the round trip). One
    evaluation serves all wheels at the same t.
    """

    def __init__(self, robot: RobotSpec, trajectory) -> None:
        self._model = KinematicModel.of(robot)
        self._traj = trajectory
        self._last: tuple[float, np.ndarray] | None = None

    def _rates(self, t):
        if np.ndim(t) == 0:
            tf = float(t)
            if self._last is not None and self._last[0] == tf:
                return self._last[1]
            r = self._model.inverse_world(self._traj.velocity(tf), self._traj.pose(tf)[2])
            self._last = (tf, r)
            return r
        t = np.asarray(t, dtype=float)
        return self._model.inverse_world(self._traj.velocity(t), self._traj.pose(t)[..., 2])

    def wheel(self, i: int) -> Callable:
        return lambda t: self._rates(t)[..., i]


def _inverse_piece(
    robot: RobotSpec,
    trajectory,
    *,
    key: str,
    figure: str,
    title: str,
    thesis: str,
    choice: str,
    dt: float,
    dpi: int,
    extra: str = "",
) -> _Piece:
    run = inverse_trajectory(robot, trajectory, t_end=DEMO_T_END, dt=dt)
    J = KinematicModel.of(robot).jacobian
    # With ψ ≡ 0 the rates are J_B·(ẋ, ẏ, 0) with constant J_B, so φ_i(t) = J_B,i·Δp(t).
    dp = run.pose - run.pose[0]
    phi_exact = dp @ J.T
    err_phi = np.abs(run.wheel_angles - phi_exact).max()
    scale_phi = max(np.abs(phi_exact).max(), 1e-300)
    rates = _TrajectoryRates(robot, trajectory)
    back = simulate_forward(
        robot,
        [rates.wheel(i) for i in range(3)],
        known=(0, 1, 2),
        t_end=DEMO_T_END,
        dt=dt,
        initial_pose=run.pose[0],
    )
    err_pos = np.hypot(*(back.pose[:, :2] - run.pose[:, :2]).T).max()
    err_psi = np.abs(back.pose[:, 2] - run.pose[:, 2]).max()
    err_4 = np.abs(back.wheel_rates[:, 3] - run.wheel_rates[:, 3]).max()
    peak = np.abs(run.wheel_rates).max(axis=0)
    paragraphs = [
        thesis,
        choice,
        "Model: inverse kinematics (K5) gives the wheel rates at every instant, and the "
        "angles φ_i(t) follow by integration. Peak |φ̇_i| = "
        + ", ".join("0" if p < 1e-12 * peak.max() else _g(p, 4) for p in peak)
        + " rad/s (wheels 1–4)."
        + extra,
        f"Checks in this run: ψ ≡ 0 here, so φ_i(t) = J_B,i·(x − x0, y − y0, 0) in closed "
        f"form; max |φ − closed form| = {_e(err_phi)} rad (relative {_e(err_phi / scale_phi)}). "
        f"Round trip: driving wheels 1–3 of the forward model with these rates retraces the "
        f"trajectory to {_e(err_pos)} m (heading {_e(err_psi)} rad) and reproduces φ̇4 to "
        f"{_e(err_4)} rad/s.",
    ]
    return _Piece(
        key=key,
        title=f"{figure} — {title}",
        paragraphs=paragraphs,
        png=_render(run, f"{figure}: {title}", dpi),
        caption=f"{figure} reproduced (inverse kinematics of {title}): path with the robot, "
        "pose, wheel angles and rates.",
        csv_columns=run.columns(),
        sidecar=_sidecar(robot, run, figure, {"trajectory": str(trajectory)}),
    )


def _fig_2_6(robot: RobotSpec, dt: float, dpi: int) -> _Piece:
    v = DIAGONAL_SPEED
    R = robot.wheels[0].radius
    return _inverse_piece(
        robot,
        diagonal_line(v),
        key="fig2_6",
        figure="Fig 2.6",
        title=f"the diagonal x = y = {_g(v)}·t m",
        dt=dt,
        dpi=dpi,
        thesis="Thesis: Fig 2.6 shows a path of G and the resulting φ2 and φ3 only; the "
        "trajectory itself is not stated.",
        choice=f"Our choice (the thesis does not say): the straight diagonal x = y = {_g(v)}·t "
        "m, ψ = 0, for 10 s. It explains why the thesis shows φ2 and φ3 only: on the "
        "45° diagonal wheels 1 and 4 do not turn.",
        extra=f" Closed form: φ̇1 = φ̇4 = 0 and φ̇2 = φ̇3 = 2v/R = {_g(2 * v / R)} rad/s, "
        f"so φ2(10 s) = {_g(20 * v / R)} rad.",
    )


def _fig_2_7(robot: RobotSpec, dt: float, dpi: int) -> _Piece:
    return _inverse_piece(
        robot,
        circle(CIRCLE_RADIUS, CIRCLE_PERIOD),
        key="fig2_7",
        figure="Fig 2.7",
        title=f"a circle of radius {_g(CIRCLE_RADIUS)} m in {_g(CIRCLE_PERIOD)} s",
        dt=dt,
        dpi=dpi,
        thesis="Thesis: Fig 2.7 shows a path of G and the resulting φ1 to φ4; the trajectory "
        "is not stated.",
        choice=f"Our choice (the thesis does not say): a counter-clockwise circle of radius "
        f"{_g(CIRCLE_RADIUS)} m about the origin, one revolution in {_g(CIRCLE_PERIOD)} "
        "s, starting at (r, 0), heading fixed (ψ = 0): the robot translates around "
        "the circle, so every wheel angle returns to its start.",
    )


def _fig_2_8(robot: RobotSpec, dt: float, dpi: int) -> _Piece:
    return _inverse_piece(
        robot,
        thesis_lissajous(),
        key="fig2_8",
        figure="Fig 2.8",
        title="x = cos 2t, y = sin t",
        dt=dt,
        dpi=dpi,
        thesis="Thesis: Fig 2.8 shows a path of G and the resulting φ1 to φ4; the trajectory "
        "is not stated.",
        choice="Our choice (the thesis does not say): the trajectory the thesis uses later "
        "(Fig 2.12), x = cos 2t m, y = sin t m, ψ = 0, for 10 s from (1, 0). Its "
        "speed reaches about 2 m/s, so the 10 mm wheels turn fast.",
    )


# -- Table 2.1, Fig 2.9 and the roller study -----------------------------------------------


def _mm(x: float, digits: int = 2) -> str:
    return f"{float(x) * 1e3 + 0.0:.{digits}f}"


def _table_2_1(result: RollerStudyResult) -> ReportTable:
    rp = result.replay
    rows = []
    for i in range(len(rp.delta_deg)):
        rows.append(
            [
                f"{rp.delta_deg[i]:g}",
                f"{rp.a2[i]:g}",
                f"{rp.a3[i]:g}",
                _mm(rp.printed_x_end[i]),
                _mm(rp.x_end[i]),
                _mm(rp.y_end[i]),
                _mm(rp.max_abs_x_minus_y[i]),
                _mm(rp.body_forward[i]),
                f"{rp.printed_over_body_forward[i]:.4f}",
                f"{rp.a2[i] / rp.a3[i]:.3f}",
                f"{math.tan(math.radians(rp.delta_deg[i])):.3f}",
                f"{rp.phidot4_slope[i]:+.4f}",
            ]
        )
    return ReportTable(
        [
            "δ [°]",
            "a2 [rad/s²]",
            "a3 [rad/s²]",
            "printed x = y [mm]",
            "model x(10 s) [mm]",
            "model y(10 s) [mm]",
            "max |x − y| [mm]",
            "R·a2·t²/4 [mm]",
            "printed / (R·a2·t²/4)",
            "a2/a3",
            "tan δ",
            "φ̇4/t [rad/s²]",
        ],
        rows,
        caption="Table 2.1: the printed inputs run through the model (t = 10 s)",
    )


def _fits_table(result: RollerStudyResult) -> ReportTable:
    ft = result.fits
    rows = []
    for i in range(len(ft.delta_deg)):
        bound = " (bound)" if ft.at_bound[i] else ""
        rows.append(
            [
                f"{ft.delta_deg[i]:g}",
                f"{math.degrees(result.straight_angle[i]):.2f}",
                f"{ft.a2[i]:.4f}{bound}",
                f"{ft.a3[i]:.4f}",
                _mm(ft.rms[i], 3),
                f"{ft.a2_tangent[i]:.4f}",
                f"{ft.a3_tangent[i]:.4f}",
                _mm(ft.rms_tangent[i], 3),
            ]
        )
    return ReportTable(
        [
            "δ [°]",
            "travel angle for a2 = a3 [°]",
            "LSQ a2",
            "LSQ a3",
            "LSQ RMS(x − y) [mm]",
            "tangent a2",
            "tangent a3",
            "tangent RMS(x − y) [mm]",
        ],
        rows,
        caption="Inputs with a2 + a3 = 1 [rad/s²] for the line x = y over 0–10 s: least "
        "squares (min ∫(x − y)² dt) and initial tangent (a2/a3 = tan δ)",
    )


def _rates_table(result: RollerStudyResult) -> ReportTable:
    rt = result.rates
    n = rt.peak.shape[1]
    rows = [
        [
            f"{rt.delta_deg[i]:g}",
            *(f"{rt.peak[i, j]:.3f}" for j in range(n)),
            f"{rt.peak_overall[i]:.3f}",
            f"{rt.rms_overall[i]:.3f}",
            f"{rt.travel[i]:.2f}",
        ]
        for i in range(len(rt.delta_deg))
    ]
    return ReportTable(
        [
            "δ [°]",
            *(f"peak |φ̇{j + 1}| [rad/s]" for j in range(n)),
            "peak [rad/s]",
            "RMS [rad/s]",
            "travel ∫Σ|φ̇| dt [rad]",
        ],
        rows,
        caption=f"Wheel rates needed to follow {rt.trajectory} exactly (inverse kinematics)",
    )


def _table_2_1_piece(result: RollerStudyResult, robot: RobotSpec, dpi: int) -> _Piece:
    rp = result.replay
    others = np.abs(rp.delta_deg - 45.0) > 1e-9
    dev = rp.max_abs_x_minus_y[others]
    ratio = rp.printed_over_body_forward
    sums = rp.a2 + rp.a3
    i45 = int(np.argmin(np.abs(rp.delta_deg - 45.0)))
    paragraphs = [
        "Thesis: Table 2.1 tunes a2, a3 in φ̇1 = 0, φ̇2 = a2 t, φ̇3 = a3 t for each roller "
        "angle δ (rollers (δ, −δ, −δ, δ)) so that G follows the line x − y = 0, and prints "
        "x(10 s) = y(10 s).",
        "Model (ERRATA R1): rows 1–3 of J_B give the body twist ν(t) = t·(R a2/2, R tan δ·a3/2, "
        "R sin δ (a2 − a3)/(2k)), k = l cos δ + d sin δ, and φ̇4 = (a2 − a3) t for every δ. "
        "The body-frame direction of travel is therefore fixed; the world direction stays at "
        "45° only if ψ stays constant, which needs a2 = a3, and then the robot travels at the "
        "angle δ in the body frame. So x ≡ y is impossible for every δ ≠ 45°.",
        f"Replay (R2): run through the model, the printed pairs miss the line by "
        f"max |x − y| = {_mm(dev.min())} to {_mm(dev.max())} mm for δ ≠ 45°. The 45° row gives "
        f"exactly {_mm(rp.x_end[i45])} mm (printed {_mm(rp.printed_x_end[i45])} mm, a "
        f"{abs(1 - ratio[i45]) * 100:.1f} % numerical error in the thesis). The simulated poses "
        f"agree with the closed form of R1 to {_e(rp.closed_form_deviation.max())} m.",
        "Where the printed numbers come from (R3): printed x(10) / (R a2 t²/4) = "
        + ", ".join(f"{r:.4f}" for r in ratio)
        + ": the table reports the body-frame forward distance R a2 t²/4 = 250·a2 mm, which is "
        "world x only if ψ ≡ 0, as if the thesis' solver did not propagate ψ. Even then x = y "
        "would need a2/a3 = tan δ, which the printed pairs do not satisfy (columns a2/a3 and "
        "tan δ).",
        "Normalisation (R4): a2 + a3 = "
        + ", ".join(f"{s:.4g}" for s in sums)
        + " — within 1 % of 1 except at "
        + ", ".join(f"{d:g}°" for d in rp.delta_deg[np.abs(sums - 1) > 0.011])
        + " (a typo is likely). Wheel 4 (R5): "
        f"φ̇4 = (a2 − a3) t, confirmed to {_e(rp.phidot4_deviation.max())} rad/s; so the "
        "thesis' remark that 45° does not require wheel 4 to move is right.",
    ]
    # Fig 2.9: φ4(t) for the thesis' four angles, from the replay runs.
    fig = new_figure(figsize=(10.0, 4.0), layout=None)
    fig.subplots_adjust(**ROW_MARGINS)
    a_phi, a_rate = fig.subplots(1, 2)
    for run, delta, a2, a3 in zip(rp.runs, rp.delta_deg, rp.a2, rp.a3, strict=True):
        if not any(abs(delta - d) < 1e-9 for d in FIG_2_9_DELTAS):
            continue
        a_phi.plot(run.t, run.wheel_angles[:, 3], lw=1.5, label=f"δ = {delta:g}°")
        a_rate.plot(
            run.t,
            run.wheel_rates[:, 3],
            lw=1.5,
            label=f"δ = {delta:g}°: (a2 − a3) t = {a2 - a3:+.3f} t",
        )
    for ax, sym, unit in ((a_phi, "φ4", "rad"), (a_rate, "φ̇4", "rad/s")):
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{sym} [{unit}]")
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(loc="best", fontsize="small")
    a_phi.set_title("wheel 4 angle, Table 2.1 inputs", fontsize="medium")
    a_rate.set_title("wheel 4 rate", fontsize="medium")
    fig.suptitle("Fig 2.9: φ4(t) for δ = 10°, 30°, 45°, 60°")
    cols: dict[str, np.ndarray] = {"t_s": rp.runs[0].t}
    for run, delta in zip(rp.runs, rp.delta_deg, strict=True):
        cols[f"x_delta{delta:g}_m"] = run.pose[:, 0]
        cols[f"y_delta{delta:g}_m"] = run.pose[:, 1]
        cols[f"psi_delta{delta:g}_rad"] = run.pose[:, 2]
        cols[f"phi4_delta{delta:g}_rad"] = run.wheel_angles[:, 3]
        cols[f"phidot4_delta{delta:g}_rad_s"] = run.wheel_rates[:, 3]
    sidecar = {
        "command": _COMMAND,
        "generator": "mecanum.report.demo.build_demo",
        "figure": "Table 2.1 / Fig 2.9",
        "inputs": [
            {
                "delta_deg": r.delta_deg,
                "phidot1": "0",
                "phidot2": f"{r.a2!r}*t",
                "phidot3": f"{r.a3!r}*t",
            }
            for r in PRINTED_TABLE_2_1
        ],
        "robot": robot_to_dict(rp.runs[0].robot),
        "solver": rp.runs[0].solver,
        "known_wheels": [1, 2, 3],
    }
    return _Piece(
        key="fig2_9",
        title="Table 2.1 and Fig 2.9 — the roller-angle test",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Fig 2.9 reproduced: wheel 4 under the printed Table 2.1 inputs.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=[_table_2_1(result), _fits_table(result)],
    )


def _roller_piece(result: RollerStudyResult, robot: RobotSpec, dpi: int) -> _Piece:
    rt, ft = result.rates, result.fits
    i45 = int(np.argmin(np.abs(rt.delta_deg - 45.0)))
    paragraphs = [
        "The question of §2.3 — how the roller angle changes the wheel rates needed for a "
        "given path — is answered directly by inverse kinematics: give the trajectory, and "
        "each δ has exactly one set of wheel rates. We use x = y = 0.00125 t² m (the motion "
        f"of the 45° row, x(10 s) = 0.125 m) for δ = {rt.delta_deg[0]:g}° to "
        f"{rt.delta_deg[-1]:g}°; `mecanum roller-study` runs it for any robot, angles and "
        "trajectory.",
        "Result: on the diagonal (speed v per axis, ψ = 0) the rates are φ̇1 = φ̇4 = "
        "v(1 − cot δ)/R and φ̇2 = φ̇3 = v(1 + cot δ)/R. The peak rate falls steadily as δ "
        f"grows ({rt.peak_overall[0]:.2f} rad/s at {rt.delta_deg[0]:g}°, "
        f"{rt.peak_overall[i45]:.2f} at 45°, {rt.peak_overall[-1]:.2f} at "
        f"{rt.delta_deg[-1]:g}°), the RMS rate is ∝ 1/sin δ, and the total wheel travel "
        f"∫Σ|φ̇| dt falls to {rt.travel[i45]:.1f} rad at 45° and stays there for every larger "
        "δ. At 45° wheels 1 and 4 stand still.",
        "Best inputs of the thesis' form (a2 + a3 = 1) for the line: the least-squares pair "
        f"still leaves an RMS distance from the line of up to {_mm(ft.rms.max(), 1)} mm over "
        "0–10 s (zero only at 45°), less than the initial-tangent pair a2/a3 = tan δ at every "
        "δ. "
        + (
            "For δ ≥ "
            f"{ft.delta_deg[ft.at_bound].min():g}° the optimum lies on the bound a2 = 1, a3 = 0. "
            if ft.at_bound.any()
            else ""
        ),
    ]
    fig = plot_roller_study(result)[0].figure
    fig.suptitle("Roller-angle study: rates needed for x = y, and the Table 2.1 replay")
    sidecar = {
        "command": _COMMAND,
        "generator": "mecanum.report.demo.build_demo",
        "figure": "roller-angle study",
        "trajectory": rt.trajectory,
        "robot": robot_to_dict(robot),
        "rollers": "(delta, -delta, -delta, delta)",
    }
    return _Piece(
        key="roller_study",
        title="The roller-angle study, done right",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Left: peak and RMS wheel rates needed to follow x = y = 0.00125 t², against "
        "δ. Right: Table 2.1 as printed beside the model's x(10 s), y(10 s) for the "
        "printed inputs and the body-frame distance R a2 t²/4.",
        csv_columns=result.columns(),
        sidecar=sidecar,
        tables=[_rates_table(result)],
    )


# -- dynamics: Figs 2.10, 2.11, the printed equations, voltage drive -------------------------

#: Thesis units (ERRATA D12): the numbers of Figs 2.10/2.11 plugged in as printed — lengths
#: in mm, masses in a unit "u", torques in u·mm²/s². Axis labels and CSV suffixes.
_THESIS_LABELS = {
    "x [m]": "x [mm]",
    "y [m]": "y [mm]",
    "x, y [m]": "x, y [mm]",
    "M [N·m]": "M [u·mm²/s²]",
    "λ [N]": "λ [u·mm/s²]",
    "energy [J]": "energy [u·mm²/s²]",
}
_THESIS_SUFFIXES = (
    ("_m_s", "_mm_s"),
    ("_m", "_mm"),
    ("_Nm", "_u_mm2_s2"),
    ("_N", "_u_mm_s2"),
    ("_J", "_u_mm2_s2"),
)
_THESIS_UNITS_NOTE = (
    "thesis units (ERRATA D12): the numbers of Figs 2.10/2.11 as printed, lengths in mm, "
    "masses in the thesis' unit of mass u, inertias in u·mm², torques and energies in "
    "u·mm²/s², forces in u·mm/s²; the robot's *_m, *_kg and *_kg_m2 entries hold these "
    "numbers (mm, u, u·mm²)"
)
#: Closed forms are drawn as markers on every this many output rows.
_MARK_EVERY = 50


def thesis_unit_robot() -> RobotSpec:
    """The robot of Figs 2.10/2.11 in thesis units (ERRATA D12).

    l = 100, d = 50, R = 10 (the thesis' millimetres, taken as numbers), every mass and
    inertia 1 (the thesis' "all the inertial parameters … are taken as the unit").

    Examples
    --------
    >>> r = thesis_unit_robot()
    >>> float(r.wheels[0].radius), float(r.body.mass + sum(w.mass for w in r.wheels))
    (10.0, 5.0)
    """
    return mecanum_robot(
        l1=100,
        l2=100,
        d1=50,
        d2=50,
        radius=10,
        name="thesis-units",
        body=BodySpec(mass=1, inertia=1),
        wheel_mass=1,
        wheel_inertia_axle=1,
        wheel_inertia_vertical=1,
        description=_THESIS_UNITS_NOTE,
    )


def off_centre_robot() -> RobotSpec:
    """The off-centre case of ``docs/theory/dynamics.md`` §12 (ERRATA D11), in SI.

    (m_G, J_Gzz, m_w, J_w22, J_w33) = (2, 3, 0.5, 0.2, 0.3) on l1 = 2.4, l2 = 1.6,
    d1 = 1.2, d2 = 0.8, R = 1.0 m: G is 0.4 m ahead of and 0.2 m left of the wheels'
    centre; rollers (45°, −45°, −45°, 45°).

    Examples
    --------
    >>> [(w.x, w.y) for w in off_centre_robot().wheels][::3]
    [(2.4, 1.2), (-1.6, -0.8)]
    """
    return mecanum_robot(
        l1=2.4,
        l2=1.6,
        d1=1.2,
        d2=0.8,
        radius=1.0,
        name="off-centre (ERRATA D11)",
        body=BodySpec(mass=2.0, inertia=3.0),
        wheel_mass=0.5,
        wheel_inertia_vertical=0.2,
        wheel_inertia_axle=0.3,
    )


def _effective_mass(robot: RobotSpec) -> tuple[float, float, float, float]:
    """(m, 4 J_w33 / R², m + 4 J_w33 / R², R) of a symmetric four-wheel robot."""
    w = robot.wheels[0]
    m = robot.body.mass + sum(x.mass for x in robot.wheels)
    spin = sum(x.inertia_axle / x.radius**2 for x in robot.wheels)
    return m, spin, m + spin, w.radius


def _thesis_units(ax) -> None:
    """Relabel an axes drawn by mecanum.plotting (SI labels) in thesis units."""
    for get, put in ((ax.get_xlabel, ax.set_xlabel), (ax.get_ylabel, ax.set_ylabel)):
        label = get()
        if label in _THESIS_LABELS:
            put(_THESIS_LABELS[label])


def _thesis_unit_columns(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = {}
    for name, values in columns.items():
        for si, tu in _THESIS_SUFFIXES:
            if name.endswith(si):
                name = name[: -len(si)] + tu
                break
        out[name] = values
    return out


def _dynamic_sidecar(robot: RobotSpec, run, figure: str, inputs: dict, **extra) -> dict:
    side = {
        "command": _COMMAND,
        "generator": "mecanum.report.demo.build_demo",
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "solver": run.solver,
    }
    if hasattr(run, "checks"):
        side["checks"] = run.checks
    side.update(extra)
    return side


def _closed_form_marks(ax, t, values, label: str) -> None:
    ax.plot(
        t[::_MARK_EVERY],
        values[::_MARK_EVERY],
        "o",
        ms=4.5,
        mfc="none",
        mec="k",
        mew=1.0,
        label=label,
    )


def _relative_error(x: np.ndarray, exact: np.ndarray) -> np.ndarray:
    """|x − exact| / |exact| where exact ≠ 0 (NaN elsewhere; exact zeros show as gaps)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        err = np.abs(x - exact) / np.abs(exact)
    return np.where((exact != 0) & (err > 0), err, np.nan)


def _equal_torques_piece(
    *, key: str, figure: str, power: int, dt: float, dpi: int, first: bool
) -> _Piece:
    """Fig 2.10 (M = 1, power 0) or Fig 2.11 (M = t, power 1), thesis units and SI."""
    tu_robot, si_robot = thesis_unit_robot(), preset("thesis")
    tu_text = "1" if power == 0 else "t"
    si_text = f"{SI_TORQUE!r}" if power == 0 else f"{SI_TORQUE!r}*t"
    tu_torque = parse_expression(tu_text, name="M")
    si_torque = parse_expression(si_text, name="M")
    run = simulate_dynamics(tu_robot, torques=[tu_torque] * 4, t_end=DEMO_T_END, dt=dt)
    si = simulate_dynamics(si_robot, torques=[si_torque] * 4, t_end=DEMO_T_END, dt=dt)
    printed = simulate_printed(tu_robot, [tu_torque] * 4, t_end=DEMO_T_END, dt=dt)
    t = run.t
    # (D10): ẍ (m + 4J/R²) = 4M/R with M = M0 t^p, so x = (4 M0/R) t^(p+2) / ((p+1)(p+2) m_eff).
    fact = (power + 1) * (power + 2)
    m, spin, m_eff, R = _effective_mass(tu_robot)
    force = 4.0 / R  # per unit torque
    x_cf = force * t ** (power + 2) / (fact * m_eff)
    m_si, spin_si, m_eff_si, R_si = _effective_mass(si_robot)
    x_si_cf = 4.0 * SI_TORQUE / R_si * t ** (power + 2) / (fact * m_eff_si)
    x, x_si = run.pose[:, 0], si.pose[:, 0]
    err, err_si = _relative_error(x, x_cf), _relative_error(x_si, x_si_cf)
    worst, worst_si = float(np.nanmax(err)), float(np.nanmax(err_si))
    off_axis = float(np.abs(run.pose[:, 1:]).max())
    printed_gap = float(np.abs(printed.pose - run.pose).max())
    rows = []
    for tc in FIG_2_10_CHECK_TIMES:
        i = _row_at(run, tc)
        rows.append(
            [
                _g(tc),
                _g(x[i], 10),
                _g(x_cf[i], 10),
                _e(_rel(x[i], x_cf[i])),
                _g(x_si[i], 10),
                _g(x_si_cf[i], 10),
                _e(_rel(x_si[i], x_si_cf[i])),
            ]
        )
    formula = f"0.4 t{'²' if power == 0 else '³'}/({fact}·5.04)"
    si_formula = "2M t²/(R (m + 4J_w33/R²))" if power == 0 else "2 t³·10⁻³/(3R (m + 4J_w33/R²))"
    torque_label = "M = 1" if power == 0 else "M = t"
    table = ReportTable(
        [
            "t [s]",
            "x, thesis units [mm]",
            f"{formula} [mm]",
            "rel. error",
            "x, SI preset [m]",
            "SI closed form [m]",
            "rel. error",
        ],
        rows,
        caption=f"{figure}: the simulated x against the closed forms",
    )
    rate_end = float(si.wheel_rates[-1, 0])
    motor = si_robot.motor
    torque_end = float(si.torques[-1, 0])
    motor_limit = (
        motor.torque_constant_per_volt * motor.nominal_voltage - torque_end
    ) / motor.speed_constant
    motor_note = (
        f"At 10 s the wheels turn at {_g(rate_end, 4)} rad/s; the preset's Maxon DCX 16 S "
        f"delivers {_g(torque_end * 1e3, 3)} mN·m at 6 V only below "
        f"{_g(motor_limit, 3)} rad/s"
        + (
            ", so a real drive could not follow: torque-driven runs know no motor limit "
            "(the voltage-driven section below has one)."
            if rate_end > motor_limit
            else ", so the motor could supply this run."
        )
    )
    paragraphs: list[str] = []
    if first:
        paragraphs += [
            "Thesis §2.4 derives the dynamics by Lagrange's equations with multipliers and "
            'shows two runs, Fig 2.10 (M1 = M2 = M3 = M4 = 1 "N·mm") and Fig 2.11 (M_i = t '
            '"N·mm"), with "all the inertial parameters (mass and moment of inertia) taken '
            'as the unit", as plots without numbers. mecanum integrates the corrected '
            "equations, (D7) of docs/theory/dynamics.md (ERRATA D1–D13).",
            "Model: equal torques from rest on the symmetric 45° robot drive it straight ahead. "
            "By symmetry ψ̈ = ÿ = 0, so ψ ≡ 0, y ≡ 0, and one equation is left, (D10): "
            "ẍ (m + 4J_w33/R²) = 4M/R — each wheel's torque pushes G forward with M/R (its "
            "roller force λ_i = M/(R sin 45°) at 45°), and the spinning wheels add 4J_w33/R² "
            "to the mass m = m_G + 4m_w. With the thesis' numbers: m = "
            f"{_g(tu_robot.body.mass)} + 4·{_g(tu_robot.wheels[0].mass)} = {_g(m)}, "
            f"4J/R² = 4·{_g(tu_robot.wheels[0].inertia_axle)}/{_g(R)}² = {_g(spin)}, so "
            f"m + 4J/R² = {_g(m_eff)}, and the drive force is 4M/R = {_g(force)}·M: "
            "x = 0.4 t²/(2·5.04) for M = 1 and x = 0.4 t³/(6·5.04) for M = t. "
            "The errors of the printed equations (ERRATA D9, D10) act only when ψ̇ or ψ̈ ≠ 0, "
            "so they do not touch these two figures (D11).",
            "Units (ERRATA D12): the robot of these runs is in thesis units — the numbers "
            "plugged in as the thesis gives them, l = 100, d = 50, R = 10 (mm), every mass "
            "and inertia 1, torque 1 — built as mecanum_robot(l1=100, l2=100, d1=50, d2=50, "
            "radius=10, body=BodySpec(mass=1, inertia=1), wheel_mass=1, "
            "wheel_inertia_axle=1, wheel_inertia_vertical=1). No consistent unit system puts "
            "1 kg wheels with 1 kg·m² of inertia on a 10 mm radius; the numbers only make "
            "sense as they stand, with lengths in mm, a unit of mass u and torques in "
            "u·mm²/s² (not N·mm). Then x is in mm. The SI twin beside it uses the `thesis` "
            "preset (SI masses) and reads the torque unit N·mm as 10⁻³ N·m.",
        ]
    else:
        paragraphs.append(
            f'Thesis: Fig 2.11 is Fig 2.10 with M1 = … = M4 = t "N·mm", thesis units as '
            f"above. Model: ẍ = 0.4 t/5.04, so x = {formula}; y = ψ = 0."
        )
    paragraphs += [
        f"Check in this run (thesis units): x(10 s) = {_g(x[-1], 10)} mm, closed form "
        f"{formula} = {_g(x_cf[-1], 10)} mm, relative error {_e(_rel(x[-1], x_cf[-1]))}; the "
        f"largest relative error of x over 0–10 s is {_e(worst)}; max |y|, |ψ| = "
        f"{_e(off_axis)}. Power balance: ΔT = {_g(run.kinetic_energy[-1] - run.kinetic_energy[0])}"
        f" u·mm²/s² against W = {_g(run.input_work[-1])} (relative error "
        f"{_e(run.checks['power_balance_error'])}). The printed equations (8)–(10) give the "
        f"same run to {_e(printed_gap)} (ψ ≡ 0).",
        f"SI twin ({torque_label} N·mm = {si_text.replace('*', '·')} N·m on the `thesis` preset, "
        f"m = {_g(m_si)} kg, 4J_w33/R² = {_g(spin_si)} kg, so m + 4J_w33/R² = {_g(m_eff_si)} kg): "
        f"x = {si_formula} = {_g(x_si_cf[-1], 10)} m at 10 s; the run gives "
        f"{_g(x_si[-1], 10)} m (largest relative error over the run {_e(worst_si)}). " + motor_note,
    ]
    # The figure: 2 × 4 panels, thesis units except the last.
    fig = new_figure(figsize=(15.0, 7.4), layout=None)
    fig.subplots_adjust(left=0.05, right=0.93, bottom=0.07, top=0.87, wspace=0.3, hspace=0.4)
    # The pose panel (with its ψ twin axis) sits at the right edge, above the error panel.
    (a_path, a_rate, a_tq, a_pose), (a_lam, a_en, a_si, a_err) = fig.subplots(2, 4)
    plot_path(run, ax=a_path)
    centres = np.array([(w.x, w.y) for w in tu_robot.wheels])
    size = float(np.ptp(centres, axis=0).max())
    a_path.set_title(
        f"path of G, zoomed: the {_g(size)} mm robot\nis outside the view", fontsize="medium"
    )
    a_pose, a_psi = plot_pose(run, ax=a_pose)
    _closed_form_marks(a_pose, t, x_cf, f"x = {formula}")
    lines = a_pose.get_lines() + a_psi.get_lines()
    a_pose.legend(lines, [ln.get_label() for ln in lines], loc="upper left", fontsize="small")
    a_err.semilogy(t, err, lw=1.2, label="thesis units")
    a_err.semilogy(t, err_si, lw=1.2, ls="--", label="SI twin")
    a_err.axhline(np.finfo(float).eps, color="0.5", lw=0.8, ls=":", label="2.2e-16 (ε)")
    a_err.axhline(1e-9, color="tab:red", lw=0.8, ls=":", label="1e-9 (the tests' bound)")
    a_err.set_ylim(1e-17, 1e-7)
    a_err.set_xlabel("t [s]")
    a_err.set_ylabel("relative error of x [1]")
    a_err.set_title("|x − closed form| / closed form")
    a_err.grid(True, lw=0.4, alpha=0.5)
    a_err.legend(loc="upper right", fontsize="small")
    plot_wheel_rates(run, ax=a_rate)
    plot_torques(run, ax=a_tq)
    plot_traction(run, ax=a_lam)
    plot_energy(run, ax=a_en)
    for ax in (a_path, a_pose, a_tq, a_lam, a_en):
        _thesis_units(ax)
    a_si.plot(t, x_si, color="tab:blue", lw=1.8, label="x (SI run)")
    _closed_form_marks(a_si, t, x_si_cf, "x = " + si_formula)
    a_si.set_xlabel("t [s]")
    a_si.set_ylabel("x [m]")
    a_si.set_title(f"SI twin: 'thesis' preset, {torque_label} N·mm", fontsize="medium")
    a_si.grid(True, lw=0.4, alpha=0.5)
    a_si.legend(loc="upper left", fontsize="small")
    fig.suptitle(
        f"{figure}: M1 = M2 = M3 = M4 = {tu_text} (thesis units: mm, u, u·mm²/s²), "
        "corrected dynamics"
    )
    cols = _thesis_unit_columns(run.columns())
    cols["x_closed_form_mm"] = x_cf
    for name, values in si.columns().items():
        if name != "t_s":
            cols[f"si_{name}"] = values
    cols["si_x_closed_form_m"] = x_si_cf
    sidecar = _dynamic_sidecar(
        tu_robot,
        run,
        figure,
        {"torques": [tu_text] * 4, "si_torques_Nm": [si_text] * 4},
        units=_THESIS_UNITS_NOTE + "; columns si_* are SI (the `thesis` preset)",
        si_robot=robot_to_dict(si_robot),
        si_solver=si.solver,
        si_checks=si.checks,
        closed_forms={
            "x_closed_form_mm": f"0.4*t**{power + 2}/({fact}*5.04)",
            "si_x_closed_form_m": f"4*M0/R*t**{power + 2}/({fact}*(m + 4*J_w33/R**2)), "
            f"M0 = {SI_TORQUE!r} N·m",
        },
    )
    tables = [table]
    if first:
        tables.insert(0, _mass_table(tu_robot, si_robot))
    return _Piece(
        key=key,
        title=f"{figure} — equal torques M = {tu_text} (dynamics, thesis units and SI)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption=f"{figure} reproduced in thesis units: path of G, wheel rates, torques, pose "
        "with the closed form; traction forces λ_i, kinetic energy against input work, the SI "
        "twin (x against its closed form) and the relative error of x in both runs.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=tables,
    )


def _mass_values(robot: RobotSpec) -> list[float]:
    w = robot.wheels[0]
    return [
        w.x,
        w.y,
        w.radius,
        robot.body.mass,
        robot.body.inertia,
        w.mass,
        w.inertia_vertical,
        w.inertia_axle,
        _effective_mass(robot)[2],
    ]


def _mass_table(tu_robot: RobotSpec, si_robot: RobotSpec) -> ReportTable:
    names = [
        ("l = l1 = l2", "mm", "m"),
        ("d = d1 = d2", "mm", "m"),
        ("R", "mm", "m"),
        ("m_G", "u", "kg"),
        ("J_Gzz", "u·mm²", "kg·m²"),
        ("m_w", "u", "kg"),
        ("J_w22", "u·mm²", "kg·m²"),
        ("J_w33", "u·mm²", "kg·m²"),
        ("m + 4 J_w33/R²", "u", "kg"),
    ]
    rows = [
        [name, f"{_g(a)} {unit_tu}", f"{_g(b, 4)} {unit_si}"]
        for (name, unit_tu, unit_si), a, b in zip(
            names, _mass_values(tu_robot), _mass_values(si_robot), strict=True
        )
    ]
    return ReportTable(
        ["quantity", "thesis units (Figs 2.10/2.11)", "`thesis` preset (SI)"],
        rows,
        caption="The two robots of the equal-torque runs (u: the thesis' unit of mass)",
    )


def _printed_piece(dt: float, dpi: int) -> _Piece:
    robot = off_centre_robot()
    torques = _expr_torques(D11_TORQUES)
    bad = simulate_printed(robot, torques, t_end=D11_T_END, dt=dt, corrected=False)
    fixed = simulate_printed(robot, torques, t_end=D11_T_END, dt=dt, corrected=True)
    good = simulate_dynamics(robot, torques=torques, t_end=D11_T_END, dt=dt)
    t = good.t
    agree_pose = float(np.abs(fixed.pose - good.pose).max())
    agree_vel = float(np.abs(fixed.velocity_world - good.velocity_world).max())
    travelled = float(np.sum(np.hypot(*np.diff(good.pose[:, :2], axis=0).T)))
    gap = float(math.hypot(*(bad.pose[-1, :2] - good.pose[-1, :2])))
    dpsi = float(bad.pose[-1, 2] - good.pose[-1, 2])

    def balance(run) -> tuple[float, float, float]:
        dT = float(run.kinetic_energy[-1] - run.kinetic_energy[0])
        W = float(run.input_work[-1])
        return dT, W, abs(dT - W) / max(abs(dT), abs(W))

    dT_bad, W_bad, err_bad = balance(bad)
    dT_good, W_good, err_good = balance(good)
    # Where the energy comes from. With the printed accelerations in the true T = ½ q̇ᵀ A_c q̇,
    # dT/dt − Σ M_i φ̇_i = q̇ᵀ[(A_c − A_p) q̈ + (B_c − B_p)(ẋψ̇, ẏψ̇, ψ̇²)]
    #                   = ψ̇ Δa33 ψ̈ − ψ̇² (Δa34 ẋ + Δa35 ẏ),
    # Δa33 the D9 term, Δa34 = a34_p − a34_c, Δa35 = a35_p − a35_c the D10 parts.
    printed_model = PrintedThesisModel(robot)
    corrected_model = PrintedThesisModel(robot, corrected=True)
    psi, vel = bad.pose[:, 2], bad.velocity_world
    A_p, B_p = printed_model.coefficients(psi)
    A_c, B_c = corrected_model.coefficients(psi)
    d_a33 = float(A_c[0, 2, 2] - A_p[0, 2, 2])
    w = vel[:, 2]
    created_d9 = 0.5 * d_a33 * (w**2 - w[0] ** 2)
    d10_power = -(w**2) * ((B_p - B_c)[:, 2, 0] * vel[:, 0] + (B_p - B_c)[:, 2, 1] * vel[:, 1])
    created_d10 = cumulative_simpson(d10_power, x=bad.t, initial=0.0)
    residual = bad.energy_residual
    split_err = float(np.abs(created_d9 + created_d10 - residual).max()) / float(
        np.abs(residual).max()
    )
    p = printed_model.parameters
    wheel_yaw = 2 * p.wheel_mass * (p.l1**2 + p.l2**2 + p.d1**2 + p.d2**2)

    def fmt_pose(q) -> str:
        return f"({_g(q[0], 5)}, {_g(q[1], 5)}) m, ψ = {_g(q[2], 5)} rad"

    paragraphs = [
        "Thesis: §2.4 eliminates the multipliers and writes the dynamics as the system "
        "(8)–(10), A(ψ)(ẍ, ÿ, ψ̈) + B(ψ)(ẋψ̇, ẏψ̇, ψ̇²) = f(t, ψ), integrated by RK4. On the "
        "symmetric robot under equal torques it is right (above); off-centre it is not. Here "
        "it is integrated exactly as printed (mecanum.dynamics.printed, only the lost bracket "
        "of ERRATA D3 read as intended) beside the corrected equations (simulate_dynamics, "
        "(D7)).",
        "The case is the one worked out in docs/theory/dynamics.md §12 (ERRATA D11) and "
        "tests/test_dynamics_printed.py: (m_G, J_Gzz, m_w, J_w22, J_w33) = (2, 3, 0.5, 0.2, "
        "0.3) in SI on l1 = 2.4, l2 = 1.6, d1 = 1.2, d2 = 0.8, R = 1.0 m — G 0.4 m ahead of "
        "and 0.2 m left of the wheels' centre — from rest, torques M = ("
        + ", ".join(x.replace("*", "·").replace("-", "−") for x in D11_TORQUES)
        + f") N·m, 0–{_g(D11_T_END)} s.",
        f"Result at t = {_g(D11_T_END)} s: printed G at {fmt_pose(bad.pose[-1])}; corrected "
        f"{fmt_pose(good.pose[-1])}. The end points are {_g(gap, 3)} m apart — "
        f"{_g(100 * gap / travelled, 3)} % of the {_g(travelled, 3)} m travelled — and the "
        f"headings {_g(abs(dpsi), 3)} rad. Power balance (D8): corrected ΔT = "
        f"{_g(dT_good, 5)} J, W = ∫ΣM_i φ̇_i dt = {_g(W_good, 5)} J (relative error "
        f"{_e(err_good)}); printed ΔT = {_g(dT_bad, 5)} J but W = {_g(W_bad, 4)} J (relative "
        f"error {_g(err_bad, 2)}): the printed equations create {_g(dT_bad - W_bad, 4)} J "
        "from nothing.",
        "Which errata: put the printed accelerations into the true kinetic energy and "
        "dT/dt − Σ M_i φ̇_i = ψ̇ Δa33 ψ̈ − ψ̇² (Δa34 ẋ + Δa35 ẏ). Δa33 = 2m_w(l1² + l2² + "
        f"d1² + d2²) = {_g(wheel_yaw, 4)} kg·m² is what D9 drops from a33 (printed "
        f"{_g(A_p[0, 2, 2], 4)} against {_g(A_c[0, 2, 2], 4)} kg·m²); Δa34, Δa35 are the "
        "spurious 2m_w parts of D10 (the ẋψ̇, ẏψ̇ terms of eq (3) that cancel against "
        f"−∂T/∂ψ, D2/D4). Along the printed run D9 creates ½Δa33 ψ̇(5)² = "
        f"{_g(created_d9[-1], 4)} J and D10 {_g(created_d10[-1], 3)} J; together they are the "
        f"measured gap ΔT − W to {_e(split_err)} (relative). D9 dominates.",
        "Cross-check: the printed system with D9 and D10 applied, simulate_printed(…, "
        "corrected=True) — (D9a) in world coordinates — retraces simulate_dynamics to "
        f"{_e(agree_pose)} in the pose and {_e(agree_vel)} in the velocity over the run.",
    ]
    fig = new_figure(figsize=(15.0, 5.0), layout=None)
    fig.subplots_adjust(left=0.05, right=0.98, bottom=0.11, top=0.83, wspace=0.28)
    a_path, a_en, a_gap = fig.subplots(1, 3)
    plot_paths_compared(
        [bad, good],
        ["printed (8)–(10)", "corrected (D7)"],
        ax=a_path,
        draw_robots=False,
        heading_every=0.5,
    )
    plot_energy(bad, ax=a_en, label_prefix="printed: ", color="tab:red")
    plot_energy(good, ax=a_en, label_prefix="corrected: ", color="tab:blue")
    a_en.set_title("kinetic energy gained ΔT and input work W")
    a_gap.plot(t, residual, color="tab:red", lw=2.2, label="printed: ΔT − W")
    a_gap.plot(t, created_d9, color="tab:orange", lw=1.4, ls="--", label="D9 part: ½ Δa33 ψ̇²")
    a_gap.plot(
        t,
        created_d10,
        color="tab:purple",
        lw=1.4,
        ls="-.",
        label="D10 part: −∫ψ̇²(Δa34 ẋ + Δa35 ẏ)dt",
    )
    a_gap.plot(
        t,
        good.kinetic_energy - good.kinetic_energy[0] - good.input_work,
        color="tab:blue",
        lw=1.4,
        label="corrected: ΔT − W",
    )
    a_gap.set_xlabel("t [s]")
    a_gap.set_ylabel("energy created ΔT − W [J]")
    a_gap.set_title("energy from nothing, and its sources")
    a_gap.grid(True, lw=0.4, alpha=0.5)
    a_gap.legend(loc="upper left", fontsize="small")
    fig.suptitle(
        "The printed equations (8)–(10) against the corrected ones: off-centre robot "
        "(ERRATA D9–D11)"
    )
    cols: dict[str, np.ndarray] = {"t_s": t}
    names = ("x_m", "y_m", "psi_rad", "xdot_m_s", "ydot_m_s", "psidot_rad_s")
    for prefix, run in (("printed", bad), ("printed_corrected", fixed)):
        data = np.column_stack([run.pose, run.velocity_world])
        for j, name in enumerate(names):
            cols[f"{prefix}_{name}"] = data[:, j]
        cols[f"{prefix}_kinetic_energy_J"] = run.kinetic_energy
        cols[f"{prefix}_input_work_J"] = run.input_work
    cols["printed_created_D9_J"] = created_d9
    cols["printed_created_D10_J"] = created_d10
    for name, values in good.columns().items():
        if name != "t_s":
            cols[f"corrected_{name}"] = values
    sidecar = _dynamic_sidecar(
        robot,
        good,
        "§2.4 (8)–(10) printed vs corrected",
        {"torques": list(D11_TORQUES)},
        printed_solver=bad.solver,
        runs={
            "printed": "simulate_printed(corrected=False): the thesis' (8)-(10) as printed",
            "printed_corrected": "simulate_printed(corrected=True): (8)-(10) with D9, D10",
            "corrected": "simulate_dynamics: the reduced form (D7)",
        },
        comparison={
            "final_position_gap_m": gap,
            "distance_travelled_m": travelled,
            "printed_power_balance_error": err_bad,
            "corrected_power_balance_error": err_good,
            "printed_corrected_vs_simulate_dynamics_max_pose_diff": agree_pose,
            "a33_printed_kg_m2": float(A_p[0, 2, 2]),
            "a33_corrected_kg_m2": float(A_c[0, 2, 2]),
        },
    )
    return _Piece(
        key="printed_vs_corrected",
        title="The printed equations (8)–(10) against the corrected ones — an off-centre robot",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Left: the paths of G under the printed and the corrected equations, with "
        "arrows along the body x axis every 0.5 s (the robot itself, 4.8 m × 2.4 m on 1 m "
        "wheels, would hide the paths). Middle: ΔT and W of each run. Right: "
        "the energy the printed equations create, split into its D9 and D10 parts.",
        csv_columns=cols,
        sidecar=sidecar,
    )


def _expr_torques(texts: Sequence[str]) -> list:
    return [parse_expression(t, name=f"M{i + 1}") for i, t in enumerate(texts)]


def _voltage_piece(dt: float, dpi: int) -> _Piece:
    robot = preset("thesis")
    motor = robot.motor
    U = DRIVE_VOLTAGE
    volts = [parse_expression(f"{U!r}", name=f"U{i + 1}") for i in range(4)]
    run = simulate_dynamics(robot, voltages=volts, t_end=DEMO_T_END, dt=dt)
    t = run.t
    m, spin, m_eff, R = _effective_mass(robot)
    cu, cv = motor.torque_constant_per_volt, motor.speed_constant
    ke, ra = motor.back_emf_constant, motor.resistance
    # m_eff v̇ = 4 (C_u U − C_v v/R)/R: v = v_ss (1 − e^(−t/T)).
    v_ss = R * cu * U / cv
    tau = m_eff * R**2 / (4 * cv)
    decay = np.exp(-t / tau)
    v_cf = v_ss * (1 - decay)
    x_cf = v_ss * (t - tau * (1 - decay))
    i_cf = U / ra * decay
    v = run.twist_body[:, 0]
    err_v = float(np.nanmax(_relative_error(v, v_cf)))
    err_x = float(np.nanmax(_relative_error(run.pose[:, 0], x_cf)))
    err_i = float(np.abs(run.currents - i_cf[:, None]).max() / (U / ra))
    copper = cumulative_simpson(ra * np.sum(run.currents**2, axis=1), x=t, initial=0.0)
    mech = run.input_work
    e_el = run.electrical_energy
    err_e = float(np.abs(e_el - mech - copper).max() / np.abs(e_el).max())
    half = 0.5 * m_eff * v_ss**2
    loads = static_normal_loads(robot)
    lam0 = float(np.abs(run.traction[0]).max())
    mu_needed = lam0 / float(loads.min())
    paragraphs = [
        "Thesis §2.5 models each drive as M = C_u U − C_v φ̇, with the Maxon DCX 16 S data "
        f"(units corrected in ERRATA S7): C_u = M_stall/U_n = {_g(cu, 4)} N·m/V, "
        f"C_v = (M_stall − M_n)/ω_n = {_g(cv, 5)} N·m·s/rad; so k_e = C_v/C_u = "
        f"{_g(ke * 1e3, 4)} mV·s/rad, R_a = k_e/C_u = {_g(ra, 4)} Ω and the no-load speed at "
        f"{_g(U)} V is U/k_e = {_g(U / ke, 4)} rad/s. Here the `thesis` preset (SI masses, "
        f"direct drive) gets {_g(U)} V on all four motors from rest, for {_g(DEMO_T_END)} s.",
        "Closed form: the robot drives straight (ψ ≡ 0, y ≡ 0) and "
        "m_eff v̇ = 4(C_u U − C_v v/R)/R with m_eff = m + 4J_w33/R² = "
        f"{_g(m)} + {_g(spin)} = {_g(m_eff)} kg — a first-order lag, v(t) = v_ss(1 − e^(−t/T)), "
        f"v_ss = R C_u U/C_v = {_g(v_ss, 5)} m/s (R times the no-load speed), T = "
        f"m_eff R²/(4C_v) = {_g(tau, 5)} s; x(t) = v_ss(t − T(1 − e^(−t/T))); each current "
        f"falls as I = (U/R_a) e^(−t/T) from {_g(U / ra, 4)} A.",
        f"Check in this run: v(10 s) = {_g(v[-1], 10)} m/s ({_g(100 * v[-1] / v_ss, 4)} % of "
        f"v_ss), closed form {_g(v_cf[-1], 10)} m/s; the largest relative error of v over "
        f"the run is {_e(err_v)}, of x {_e(err_x)}; of the currents {_e(err_i)} of U/R_a.",
        f"Energy: the electrical energy drawn, E = ∫ΣU_i I_i dt = {_g(e_el[-1], 5)} J, is the "
        f"mechanical work W = ∫ΣM_i φ̇_i dt = ΔT = {_g(mech[-1], 5)} J plus the copper loss "
        f"∫ΣR_a I_i² dt = {_g(copper[-1], 5)} J (mismatch {_e(err_e)} of E). From rest a "
        "voltage step loses as much in the windings as it stores: both approach "
        f"½ m_eff v_ss² = {_g(half, 5)} J.",
        f"Traction: the rollers must transmit λ = {_g(lam0, 3)} N at the start, against a "
        f"static load of {_g(loads.min(), 3)} N per wheel, so the no-slip model holds here "
        f"only for a friction coefficient μ ≥ {_g(mu_needed, 2)} (mecanum.dynamics.traction).",
    ]
    fig = new_figure(figsize=(14.0, 7.4), layout=None)
    fig.subplots_adjust(left=0.055, right=0.98, bottom=0.07, top=0.89, wspace=0.3, hspace=0.38)
    (a_v, a_rate, a_i), (a_tq, a_lam, a_en) = fig.subplots(2, 3)
    a_v.plot(t, v, color="tab:blue", lw=1.8, label="v = ẋ (run)")
    _closed_form_marks(a_v, t, v_cf, "v_ss (1 − e^(−t/T))")
    a_v.axhline(v_ss, color="0.4", lw=0.9, ls="--", label=f"v_ss = {_g(v_ss, 4)} m/s")
    a_v.axvline(tau, color="0.6", lw=0.8, ls=":", label=f"T = {_g(tau, 4)} s")
    a_v.set_xlabel("t [s]")
    a_v.set_ylabel("forward speed [m/s]")
    a_v.set_title("speed against the closed form")
    a_v.grid(True, lw=0.4, alpha=0.5)
    a_v.legend(loc="lower right", fontsize="small")
    plot_wheel_rates(run, ax=a_rate)
    a_rate.axhline(U / ke, color="0.4", lw=0.9, ls="--")
    a_rate.text(0.2, U / ke * 0.94, f"no-load speed {_g(U / ke, 4)} rad/s", fontsize="small")
    for i in range(run.currents.shape[1]):
        a_i.plot(
            t,
            run.currents[:, i],
            lw=2.2 - 0.35 * i,
            ls=("-", "--", "-.", ":")[i % 4],
            label=f"I{i + 1} ({robot.wheels[i].name})",
        )
    _closed_form_marks(a_i, t, i_cf, "(U/R_a) e^(−t/T)")
    a_i.set_xlabel("t [s]")
    a_i.set_ylabel("I [A]")
    a_i.set_title("motor currents")
    a_i.grid(True, lw=0.4, alpha=0.5)
    a_i.legend(loc="upper right", fontsize="small")
    plot_torques(run, ax=a_tq)
    plot_traction(run, ax=a_lam)
    plot_energy(run, ax=a_en)
    a_en.plot(t, copper, color="0.45", lw=1.2, ls=":", label="copper loss ∫ΣR_a I² dt")
    _closed_form_marks(a_en, t, mech + copper, "W + copper loss")
    a_en.set_title("electrical energy = work + copper loss")
    a_en.set_ylim(top=1.5 * float(e_el[-1]))  # room for the legend above the curves
    a_en.legend(loc="upper left", ncol=2, fontsize="x-small")
    fig.suptitle(
        f"Voltage drive: the 'thesis' preset on four Maxon DCX 16 S at {_g(U)} V from rest"
    )
    cols = run.columns()
    cols["xdot_closed_form_m_s"] = v_cf
    cols["x_closed_form_m"] = x_cf
    cols["copper_loss_J"] = copper
    sidecar = _dynamic_sidecar(
        robot,
        run,
        "voltage drive (§2.5 motor model)",
        {"voltages_V": [f"{U!r}"] * 4},
        closed_forms={
            "xdot_closed_form_m_s": "v_ss*(1 - exp(-t/T))",
            "x_closed_form_m": "v_ss*(t - T*(1 - exp(-t/T)))",
            "v_ss_m_s": v_ss,
            "T_s": tau,
            "m_eff_kg": m_eff,
        },
    )
    return _Piece(
        key="voltage_drive",
        title=f"Voltage drive — {_g(U)} V on the Maxon DCX 16 S (dynamics with the motor model)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="The thesis robot on 6 V: forward speed with its closed form, wheel rates "
        "approaching the no-load speed, motor currents, torques, traction forces λ_i, and the "
        "electrical energy against mechanical work plus copper loss.",
        csv_columns=cols,
        sidecar=sidecar,
    )


# -- thesis §2.5: inverse dynamics, energy-optimal torques and voltages, motor limits ---------


def dcx16s_robot(gear_ratio: float = 1.0) -> RobotSpec:
    """A 100 mm-wheel robot on the Maxon DCX 16 S of thesis §2.5, in SI.

    The `nexus100` geometry and masses (l = d = 0.15 m, R = 0.05 m; a 3 kg chassis with
    J_Gzz = 0.05 kg·m² and four 0.3 kg wheels with J_w33 = 3.75e-4, J_w22 = 2.275e-4
    kg·m²: 4.2 kg in all) with the thesis' 6 V motor behind an ideal gearbox (η = 1) of
    ratio ``gear_ratio``; direct drive by default. The robot of the 171 V feasibility
    example of ``docs/theory/allocation.md`` §3 and ``tests/test_allocation.py``.

    Examples
    --------
    >>> r = dcx16s_robot(5.0)
    >>> r.wheels[0].radius, r.motor.gear_ratio, r.body.mass + sum(w.mass for w in r.wheels)
    (0.05, 5.0, 4.2)
    """
    return mecanum_robot(
        l1=0.15,
        l2=0.15,
        d1=0.15,
        d2=0.15,
        radius=0.05,
        name="nexus100-dcx16s" if gear_ratio == 1 else f"nexus100-dcx16s-N{gear_ratio:g}",
        body=BodySpec(mass=3.0, inertia=0.05),
        motor=dataclasses.replace(MAXON_DCX16S, gear_ratio=float(gear_ratio)),
        wheel_mass=0.3,
        wheel_inertia_axle=3.75e-4,
        wheel_inertia_vertical=2.275e-4,
    )


def _grid(t_end: float, dt: float) -> np.ndarray:
    """Sample times 0 … t_end [s] at (about) dt: the grid of a section's allocation."""
    return np.linspace(0.0, t_end, max(round(t_end / dt), 4) + 1)


def _closed_form_torques(robot: RobotSpec, trajectory, t: np.ndarray) -> np.ndarray:
    """M_i,min of thesis §2.5, corrected (ERRATA S4, S5), (A18) of docs/theory/allocation.md.

    For the symmetric 45° robot: A = M2 + M3, B = M1 + M4, C = −M1 + M2 − M3 + M4 from
    (14)–(16) with double dots (S4) and C = R/(l + d) ψ̈ (J_c + 4J(l + d)²/R²) (S5), and
    M1 = B/2 − C/4, M2 = A/2 + C/4, M3 = A/2 − C/4, M4 = B/2 + C/4 (S6). Shape (N, 4) [N·m].
    """
    w = robot.wheels[0]
    R, l, d = w.radius, abs(w.x), abs(w.y)
    m = robot.body.mass + 4 * w.mass
    J = w.inertia_axle
    Jc = robot.body.inertia + 4 * w.inertia_vertical + 4 * w.mass * (l**2 + d**2)  # S1
    pose, vel, acc = trajectory.pose(t), trajectory.velocity(t), trajectory.acceleration(t)
    (xd, yd, psd), (xdd, ydd, psdd), psi = vel.T, acc.T, pose[:, 2]
    k = 4 * J / R**2
    X = xdd * (m + k) + k * yd * psd
    Y = ydd * (m + k) - k * xd * psd
    cp, sp = np.cos(psi + np.pi / 4), np.sin(psi + np.pi / 4)
    A = R * math.sqrt(2) / 2 * (X * cp + Y * sp)
    B = R * math.sqrt(2) / 2 * (X * sp - Y * cp)
    C = R / (l + d) * psdd * (Jc + 4 * J * (l + d) ** 2 / R**2)
    return np.stack([B / 2 - C / 4, A / 2 + C / 4, A / 2 - C / 4, B / 2 + C / 4], axis=1)


def _voltage_formula(robot: RobotSpec, torques: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """U = (M/(η N) + C_v N φ̇)/C_u [V] (ERRATA S9), identical motors."""
    m = robot.motor
    n = m.gear_ratio
    return (torques / (m.efficiency * n) + m.speed_constant * n * rates) / (
        m.torque_constant_per_volt
    )


def _allocation_sidecar(robot: RobotSpec, figure: str, inputs: dict, **extra) -> dict:
    side = {
        "command": _COMMAND,
        "generator": "mecanum.report.demo.build_demo",
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "solver": "mecanum.allocation (docs/theory/allocation.md (A1)-(A18))",
    }
    side.update(extra)
    return side


def _columns(result, prefix: str, keys: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    """``result.columns()`` without t_s, names prefixed; only names starting with ``keys``."""
    out = {}
    for name, values in result.columns().items():
        if name == "t_s" or (keys is not None and not name.startswith(tuple(keys))):
            continue
        out[f"{prefix}{name}"] = values
    return out


def _per_wheel(values: np.ndarray, digits: int = 5, scale: float = 1.0) -> str:
    return "(" + ", ".join(_g(v * scale + 0.0, digits) for v in values) + ")"


def _legend_on_top(ax, *, room: float = 0.4, ncol: int = 3) -> None:
    """Raise the top of ``ax`` by ``room`` of its height and put the legend there."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + room * (hi - lo))
    ax.legend(loc="upper center", fontsize="x-small", ncol=ncol)


def _sci_torques(ax) -> None:
    """Torque axes of the small thesis robot: mN·m-sized ticks with a shared exponent."""
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2), useMathText=True)


def _diagonal_piece(dt: float, dpi: int) -> _Piece:
    robot = preset("thesis")
    motor = robot.motor
    t = _grid(DEMO_T_END, dt)
    R = robot.wheels[0].radius
    cu, cv, ke, kt = (
        motor.torque_constant_per_volt,
        motor.speed_constant,
        motor.back_emf_constant,
        motor.torque_constant,
    )
    res, vres = {}, {}
    for key, _, x, y, psi in DIAGONAL_CASES:
        traj = ExpressionTrajectory(x, y, psi)
        res[key] = allocate(robot, traj, t)
        vres[key] = allocate(robot, traj, t, objective="voltage")
    uni, turn, acc = res["uniform"], res["turning"], res["accelerating"]
    si = allocate(dcx16s_robot(), diagonal_line(1.0), t, objective="voltage")
    si_rate = float(si.wheel_rates[0, 1])
    si_volt = float(si.voltages[0, 1])
    max_m = float(np.max(np.abs(uni.torques)))
    rates0 = uni.wheel_rates[0]
    volts0 = vres["uniform"].voltages[0]
    # J_B of 45° rollers holds 1/tan(π/4) = 1.0000000000000002: wheels 1, 4 turn at ~1e-14.
    idle_rate = float(np.max(np.abs(uni.wheel_rates[:, [0, 3]])))
    idle_volt = float(np.max(np.abs(vres["uniform"].voltages[:, [0, 3]])))
    max_i = float(np.max(np.abs(uni.currents)))
    max_p = float(np.max(np.abs(uni.electrical_power)))
    # Closed forms of the two variants, from (A18).
    m, spin, m_eff, _ = _effective_mass(robot)
    J = robot.wheels[0].inertia_axle
    amp = 2 * J * TURNING_RATE / R  # M1 = M4 = (2J ψ̇/R) cos ψ, M2 = M3 = −(2J ψ̇/R) sin ψ
    err_turn = float(np.max(np.abs(turn.torques - _closed_form_torques(robot, turn.trajectory, t))))
    m_acc = R * m_eff / 2  # M2 = M3 = R m_eff ẍ/2 with ẍ = ÿ = 1 m/s²
    err_acc = float(np.max(np.abs(acc.torques - _closed_form_torques(robot, acc.trajectory, t))))
    u0, du = m_acc / cu, ke * 2 / R  # U2 = U3 = M/C_u + k_e·2t/R
    t_6v = (motor.nominal_voltage - u0) / du
    v_turn = vres["turning"].peak_voltage
    paragraphs = [
        "Thesis: the torques M1–M4 for x = y = t are shown in a figure numbered 'Figure 11' "
        "(between Figs 2.11 and 2.12, ERRATA S11), the voltages U1–U4 in Fig 2.13 (the text "
        "prints no values), with C_u = 1,75 N/V and C_v = 0,013 N·s — in SI C_u = "
        f"{_g(cu * 1e3, 4)}·10⁻³ N·m/V and C_v = {_g(cv * 1e5, 5)}·10⁻⁵ N·m·s/rad (ERRATA S7). "
        "Here: the `thesis` preset (SI masses, the DCX 16 S in direct drive), 0–"
        f"{_g(DEMO_T_END)} s; torques are the min-ΣM² allocation, voltages the min-ΣU² one.",
        "Model (ERRATA S12): with ψ ≡ 0 and a uniform velocity the body twist is the constant "
        "ν = (1, 1, 0) m/s, so ν̇ = 0 and ω = 0, and the generalized force b = M_r ν̇ + c(ν) "
        "of (A3) vanishes — every term of c(ν) carries a factor ω. The min-ΣM² torques are "
        "therefore M_i ≡ 0: the model has no friction (no rolling resistance, no roller or "
        "bearing losses), and a robot coasting at constant velocity on a flat floor needs no "
        "torque at all. Whatever the thesis' Figure 11 shows, its own equations (14)–(16) give "
        f"zero here. In this run max |M_i| = {_g(max_m)} N·m, exactly (b is zero in "
        "floating point, not merely to round-off).",
        "Voltages (Fig 2.13): U_i = (M_i/(ηN) + C_v N φ̇_i)/C_u with M_i = 0 is pure back-EMF, "
        f"U_i = k_e N φ̇_i, k_e = C_v/C_u = {_g(ke * 1e3, 5)} mV·s/rad. The wheel rates are "
        f"φ̇ = J_B ν = (0, 2/R, 2/R, 0) = (0, {_g(rates0[1], 6)}, {_g(rates0[2], 6)}, 0) "
        f"rad/s, so U = (0, {_g(volts0[1], 5)}, {_g(volts0[2], 5)}, 0) V, constant in time "
        f"(wheels 1 and 4: |φ̇| ≤ {_e(idle_rate)} rad/s and |U| ≤ {_e(idle_volt)} V, the "
        "round-off of tan 45° in floating point). The currents are zero to round-off (max "
        f"|I| = {_e(max_i)} A) and so is the electrical power (max |P_el| = {_e(max_p)} W): "
        "each motor turns at the no-load speed of its voltage. On the SI robot with 100 mm wheels "
        f"(dcx16s_robot(): R = 50 mm, same motor) φ̇2 = φ̇3 = {_g(si_rate, 6)} rad/s and U2 = "
        f"U3 = {_g(si_volt, 4)} V (ERRATA S12).",
        f"A variant that needs torque, x = y = t with ψ = {TURNING_RATE:g} t: G still moves "
        "uniformly (for the rigid body m ω E v cancels m ν̇), but the wheel rates change as the "
        "body turns, and spinning the wheels up and down takes torque — the gyroscopic terms "
        "±(4J/R²)ẏψ̇ of (14), (15) (ERRATA S2). (A18) with ẍ = ÿ = ψ̈ = 0 gives M1 = M4 = "
        f"(2J_w33 ψ̇/R) cos ψ, M2 = M3 = −(2J_w33 ψ̇/R) sin ψ, amplitude {_g(amp * 1e3, 6)} "
        f"mN·m; the allocation peaks at {_g(np.max(np.abs(turn.torques)) * 1e3, 6)} mN·m and "
        f"meets the closed form to {_e(err_turn)} N·m. The voltages are still mostly back-EMF: "
        f"peak |U| = {_per_wheel(v_turn, 4)} V.",
        "And an accelerating diagonal, x = y = t²/2 (ẍ = ÿ = 1 m/s²): b = m_eff (1, 1, 0) with "
        f"m_eff = m + 4J_w33/R² = {_g(m)} + {_g(spin)} = {_g(m_eff)} kg; wheels 1 and 4 stay "
        f"idle (B = 0) and M2 = M3 = A/2 = R m_eff/2 = {_g(m_acc * 1e3, 4)} mN·m (the "
        f"allocation: {_g(acc.torques[-1, 1] * 1e3, 6)} mN·m, closed form to {_e(err_acc)} "
        f"N·m). Their voltages rise linearly, U2 = U3 = M/C_u + k_e·2t/R = {_g(u0, 5)} + "
        f"{_g(du, 5)}·t V, past the motor's {_g(motor.nominal_voltage)} V nominal at t = "
        f"{_g(t_6v, 4)} s; the currents stay at M/k_t = {_g(m_acc / kt, 4)} A.",
    ]
    fig = new_figure(figsize=(15.0, 7.4), layout=None)
    fig.subplots_adjust(left=0.055, right=0.985, bottom=0.07, top=0.88, wspace=0.3, hspace=0.42)
    axes = fig.subplots(2, 3)
    for col, (key, label, *_) in enumerate(DIAGONAL_CASES):
        a_m, a_u = axes[0, col], axes[1, col]
        plot_torques(res[key], ax=a_m)
        a_m.set_title(f"{label}: torques, min ΣM²", fontsize="medium")
        plot_voltages(vres[key], ax=a_u, limit=motor.nominal_voltage)
        a_u.set_title(f"{label}: voltages, min ΣU²", fontsize="medium")
    axes[0, 0].set_ylim(-1e-3, 1e-3)
    for ax in axes[0]:
        _sci_torques(ax)
    axes[0, 0].text(
        0.5,
        0.62,
        "M1 = M2 = M3 = M4 ≡ 0\n(uniform motion, no friction)",
        transform=axes[0, 0].transAxes,
        ha="center",
        fontsize="medium",
        bbox={"facecolor": "white", "edgecolor": "0.7"},
    )
    axes[1, 0].set_ylim(-7.0, 7.0)
    axes[1, 2].set_ylim(-1.0, 1.05 * float(np.max(vres["accelerating"].voltages)))
    _closed_form_marks(axes[0, 1], t, amp * np.cos(TURNING_RATE * t), "(2J ψ̇/R) cos ψ")
    _closed_form_marks(axes[0, 2], t, np.full_like(t, m_acc), "R m_eff/2")
    _closed_form_marks(axes[1, 2], t, u0 + du * t, "M/C_u + 2k_e t/R")
    axes[0, 0].legend(loc="lower center", fontsize="x-small", ncol=2)
    for ax in (axes[0, 1], axes[0, 2], *axes[1]):
        _legend_on_top(ax, room=0.45)
    fig.suptitle(
        "Thesis 'Figure 11' and Fig 2.13: x = y = t needs no torque (pure back-EMF); "
        "two variants that need torque ('thesis' preset)"
    )
    cols: dict[str, np.ndarray] = dict(uni.columns())
    for i in range(4):
        cols[f"minU_U{i + 1}_V"] = vres["uniform"].voltages[:, i]
    motor_keys = ("phidot", "M", "U", "I", "P_el")
    for key in ("turning", "accelerating"):
        cols.update(_columns(res[key], f"{key}_", ("psi", *motor_keys)))
        for i in range(4):
            cols[f"{key}_minU_U{i + 1}_V"] = vres[key].voltages[:, i]
    cols.update(_columns(si, "dcx16s_robot_", ("phidot", "M", "U")))
    sidecar = _allocation_sidecar(
        robot,
        "thesis 'Figure 11' and Fig 2.13 (x = y = t)",
        {
            "trajectory": str(uni.trajectory),
            "objective": "torque (M*, U*, I*); voltage (minU_*)",
            **{f"{k}_trajectory": str(res[k].trajectory) for k in ("turning", "accelerating")},
            "dcx16s_robot_trajectory": str(si.trajectory),
        },
        dcx16s_robot=robot_to_dict(si.robot),
        checks={
            "max_abs_torque_uniform_Nm": max_m,
            "turning_closed_form_max_diff_Nm": err_turn,
            "accelerating_closed_form_max_diff_Nm": err_acc,
        },
        closed_forms={
            "uniform": "M_i = 0; U_i = k_e*N*phidot_i with phidot = (0, 2/R, 2/R, 0)",
            "turning": "M1 = M4 = (2*J_w33*psidot/R)*cos(psi), M2 = M3 = -(2*J_w33*psidot/R)*"
            "sin(psi)",
            "accelerating": "M1 = M4 = 0, M2 = M3 = R*m_eff/2; U2 = U3 = M/C_u + 2*k_e*t/R",
        },
    )
    return _Piece(
        key="fig2_13",
        title="'Figure 11' and Fig 2.13 — x = y = t: no torque, pure back-EMF (§2.5)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Top: min-ΣM² torques; bottom: min-ΣU² voltages with the 6 V nominal (dashed). "
        "Left: x = y = t (zero torque, constant back-EMF on wheels 2 and 3); middle: the same "
        f"path while turning, ψ = {TURNING_RATE:g} t; right: the accelerating diagonal "
        "x = y = t²/2. Circles: the closed forms.",
        csv_columns=cols,
        sidecar=sidecar,
    )


def _lissajous_piece(dt: float, dpi: int) -> _Piece:
    robot = preset("thesis")
    motor = robot.motor
    traj = thesis_lissajous()
    t = _grid(LISSAJOUS_PERIOD, dt)
    res = allocate(robot, traj, t)
    vres = allocate(robot, traj, t, objective="voltage")
    closed = _closed_form_torques(robot, traj, t)
    peak_m = float(np.max(np.abs(res.torques)))
    err_cf = float(np.max(np.abs(res.torques - closed)))
    yaw = allocate(robot, ExpressionTrajectory(*LISSAJOUS_YAW), t)
    yaw_closed = _closed_form_torques(robot, yaw.trajectory, t)
    err_yaw = float(np.max(np.abs(yaw.torques - yaw_closed)))
    peak_yaw = float(np.max(np.abs(yaw.torques)))
    formula = _voltage_formula(robot, res.torques, res.wheel_rates)
    err_u = float(np.max(np.abs(vres.voltages - formula)))
    err_tq = float(np.max(np.abs(vres.torques - res.torques)))
    peak_u = vres.peak_voltage
    loop_t = closed_loop(robot, res)
    loop_v = closed_loop(robot, vres)
    limits = ActuatorLimits()
    bounded = allocate(robot, traj, t, objective="voltage", limits=limits)
    scaled = time_scaling(robot, traj, t, limits=limits, objective="voltage")
    copper_wheel = cumulative_simpson(motor.resistance * res.currents**2, x=t, axis=0, initial=0)
    e_el, e_cu, work = res.electrical_energy[-1], res.copper_energy[-1], res.input_work[-1]
    n_bad = int(np.count_nonzero(~bounded.feasibility.feasible))
    paragraphs = [
        "Thesis: Fig 2.12 shows the torques M1–M4 and Fig 2.14 the voltages U1–U4 for the "
        "Lissajous path (the text prints no values). Fig 2.14's caption says x = cos t, y = "
        "sin t; we use x = cos 2t, y = sin t as in Fig 2.12 (ERRATA S11). Here: the `thesis` "
        f"preset, one period 0–2π s ({t.size} samples), ψ ≡ 0.",
        "The thesis' closed form, corrected (ERRATA S4: double dots in A and B; S5: the lever "
        "4J(l + d)²/R² in C; (A18)): M1 = B/2 − C/4, M2 = A/2 + C/4, M3 = A/2 − C/4, M4 = "
        "B/2 + C/4 is exactly the minimum-norm allocation M = J_B(J_BᵀJ_B)⁻¹b (S6): the largest "
        f"difference over the run is {_e(err_cf)} N·m ({_e(err_cf / peak_m)} of the "
        f"{_g(peak_m * 1e3, 4)} mN·m peak). ψ ≡ 0 makes C = 0 here, so the same check with "
        f"ψ = 0.3 sin t (ψ̈ ≠ 0, every term of (A18) active): {_e(err_yaw)} N·m "
        f"({_e(err_yaw / peak_yaw)} of its {_g(peak_yaw * 1e3, 4)} mN·m peak). The yaw "
        "combination is C = −M1 + M2 − M3 + M4, the thesis' own definition of C; eq (16) as "
        "printed, M2 − M1 + M3 − M4, is A − B, the body-y force, and cannot fix the yaw (S3).",
        "Voltages (Fig 2.14): the min-ΣU² allocation is the min-ΣM² torques through the motor "
        "model, U = (M/(ηN) + C_v N φ̇)/C_u (ERRATA S9, stronger than the thesis' 'the solution "
        "is similar'; its 'equations (*), (**) and (***)' are the A, B, C equations, S10): "
        f"the two differ by at most {_e(err_u)} V, and the torques of the "
        f"min-ΣU² allocation from the min-ΣM² ones by {_e(err_tq)} N·m. Peaks per wheel: |M| = "
        f"{_per_wheel(res.peak_torque, 4, 1e3)} mN·m, |U| = {_per_wheel(peak_u, 4)} V, |I| = "
        f"{_per_wheel(res.peak_current, 4)} A.",
        f"Energy over the period: the motors draw E = ∫ΣU_i I_i dt = {_g(e_el, 5)} J, of which "
        f"the copper loss ∫ΣR_a I_i² dt is {_g(e_cu, 5)} J; the mechanical work W = "
        f"∫ΣM_i φ̇_i dt is zero to round-off ({_e(work)} J: the robot ends where it started, "
        "at the same speed, ΔT = 0), and E − copper loss = W (S8: k_t = k_e, η = 1). The "
        f"mean electrical power is {_g(e_el / LISSAJOUS_PERIOD, 4)} W; peak P_el = "
        f"{_g(np.max(res.electrical_power), 4)} W. Quadrature check: the power balance W = ΔT "
        f"holds to {_e(res.checks['power_balance_error'])} (Simpson on the samples).",
        (
            f"Within the motor: at its {_g(motor.nominal_voltage)} V nominal the thesis' own "
            f"example is infeasible at {n_bad} of {t.size} samples; the worst samples "
            f"need {_worst_violation(bounded.feasibility)}. time_scaling slows it down by k = "
            f"{_g(scaled.k, 5)} (duration {_g(scaled.duration, 5)} s) to fit."
            if n_bad
            else f"Within the motor: feasible at {_g(motor.nominal_voltage)} V."
        ),
        "Closed loop (A15): the allocation fed into the forward dynamics (simulate_dynamics, "
        f"DOP853) from the trajectory's initial state tracks it to: {loop_t.describe()}; "
        f"{loop_v.describe()}. This is feed-forward, with no feedback: the error measures "
        "the allocation's consistency with the forward model plus the integration error.",
    ]
    fig = new_figure(figsize=(15.0, 7.6), layout=None)
    fig.subplots_adjust(left=0.055, right=0.985, bottom=0.07, top=0.9, wspace=0.3, hspace=0.38)
    (a_m, a_u, a_i), (a_p, a_e, a_cl) = fig.subplots(2, 3)
    plot_torques(res, ax=a_m)
    _closed_form_marks(a_m, t, closed[:, 0], "closed form (A18)")
    a_m.set_title("Fig 2.12: torques, min ΣM²")
    _sci_torques(a_m)
    _legend_on_top(a_m, room=0.45)
    plot_voltages(vres, ax=a_u, limit=motor.nominal_voltage)
    _closed_form_marks(a_u, t, formula[:, 0], "formula of S9")
    a_u.set_title("Fig 2.14: voltages, min ΣU²")
    _legend_on_top(a_u, room=0.4)
    plot_currents(res, ax=a_i)
    _legend_on_top(a_i, room=0.35, ncol=2)
    plot_power(res, ax=a_p)
    _legend_on_top(a_p, room=0.35, ncol=2)
    plot_energy(res, ax=a_e)
    a_e.set_title("energy")
    a_e.legend(loc="upper left", fontsize="x-small")
    plot_tracking_error(loop_t, ax=a_cl, label="torque drive")
    plot_tracking_error(loop_v, ax=a_cl, label="voltage drive")
    fig.suptitle(
        "Figs 2.12 and 2.14: x = cos 2t, y = sin t on the 'thesis' preset — torques, voltages, "
        "currents, power, energy and the closed loop"
    )
    cols: dict[str, np.ndarray] = dict(res.columns())
    for i in range(4):
        cols[f"minU_U{i + 1}_V"] = vres.voltages[:, i]
    for i in range(4):
        cols[f"closed_form_M{i + 1}_Nm"] = closed[:, i]
    cols["yaw_psi_rad"] = yaw.pose[:, 2]
    for i in range(4):
        cols[f"yaw_M{i + 1}_Nm"] = yaw.torques[:, i]
    for i in range(4):
        cols[f"yaw_closed_form_M{i + 1}_Nm"] = yaw_closed[:, i]
    for name, loop in (("torque", loop_t), ("voltage", loop_v)):
        if loop.run.t.shape == t.shape and np.allclose(loop.run.t, t, rtol=0, atol=1e-12):
            cols[f"closed_loop_{name}_position_error_m"] = loop.position_error
            cols[f"closed_loop_{name}_heading_error_rad"] = loop.heading_error
    sidecar = _allocation_sidecar(
        robot,
        "Figs 2.12 and 2.14 (x = cos 2t, y = sin t)",
        {
            "trajectory": str(traj),
            "yaw_trajectory": str(yaw.trajectory),
            "objective": "torque (M*, U*, I*); voltage (minU_*)",
        },
        checks={
            **res.checks,
            "closed_form_max_diff_Nm": err_cf,
            "yaw_closed_form_max_diff_Nm": err_yaw,
            "voltage_identity_max_diff_V": err_u,
            "closed_loop_torque_max_position_error_m": loop_t.max_position_error,
            "closed_loop_voltage_max_position_error_m": loop_v.max_position_error,
        },
        energy_J={
            "electrical": float(e_el),
            "copper": float(e_cu),
            "mechanical_work": float(work),
            "copper_per_wheel": [float(v) for v in copper_wheel[-1]],
        },
        time_scaling_at_nominal_voltage={"k": scaled.k, "duration_s": scaled.duration},
        closed_forms={
            "closed_form_M": "(A18): M1 = B/2 - C/4, M2 = A/2 + C/4, M3 = A/2 - C/4, "
            "M4 = B/2 + C/4",
            "minU_U": "U = (M/(eta*N) + C_v*N*phidot)/C_u (ERRATA S9)",
        },
    )
    rows = [
        [
            f"{i + 1} ({robot.wheels[i].name})",
            _g(res.peak_torque[i] * 1e3, 5),
            _g(t[np.argmax(np.abs(res.torques[:, i]))], 4),
            _g(peak_u[i], 5),
            _g(t[np.argmax(np.abs(vres.voltages[:, i]))], 4),
            _g(res.peak_current[i], 5),
            _g(copper_wheel[-1, i], 5),
        ]
        for i in range(4)
    ]
    table = ReportTable(
        [
            "wheel",
            "peak |M| [mN·m]",
            "at t [s]",
            "peak |U| [V]",
            "at t [s]",
            "peak |I| [A]",
            "copper loss ∫R_a I² dt [J]",
        ],
        rows,
        caption="Figs 2.12/2.14: per wheel, over 0–2π s (min ΣM² = min ΣU², ERRATA S9)",
    )
    return _Piece(
        key="fig2_12",
        title="Figs 2.12 and 2.14 — x = cos 2t, y = sin t: energy-optimal torques and "
        "voltages (§2.5)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Top: min-ΣM² torques with the corrected closed form (circles, wheel 1), "
        "min-ΣU² voltages with the formula of ERRATA S9 (circles) and the 6 V nominal, "
        "currents. Bottom: electrical power, copper loss and mechanical power; energies; the "
        "closed-loop position error of the torque- and voltage-driven runs.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=[table],
    )


def _slug_name(name: str) -> str:
    return name.replace("-", "_")


def _energy_piece(dt: float, dpi: int) -> _Piece:
    robot = preset("thesis")
    motor = robot.motor
    traj = thesis_lissajous()
    t = _grid(LISSAJOUS_PERIOD, dt)
    cmp = compare_allocations(robot, traj, t)
    base = cmp.rows[0]
    # I = M/(η N k_t) for these motors; copper loss Σ R_a I² per sample.
    gain = motor.efficiency * motor.gear_ratio * motor.torque_constant
    copper_power = {
        r.name: np.sum(motor.resistance * (r.torques / gain) ** 2, axis=1) for r in cmp.rows
    }

    def ratio(v, b):
        return f"{v / b:.4f}" if b else "—"

    rows = [
        [
            r.name,
            r.description,
            _g(r.torque_cost, 5),
            _g(r.copper_energy, 5),
            _g(r.electrical_energy, 5),
            ratio(r.copper_energy, base.copper_energy),
            _g(r.peak_torque * 1e3, 4),
            _g(r.peak_current, 4),
        ]
        for r in cmp.rows
    ]
    table = ReportTable(
        [
            "allocation",
            "what it is",
            "Σ∫M² dt [N²·m²·s]",
            "copper loss [J]",
            "electrical energy [J]",
            "× min-norm",
            "peak |M| [mN·m]",
            "peak |I| [A]",
        ],
        rows,
        caption="Allocations that all meet the same dynamics, x = cos 2t, y = sin t over 2π s "
        "(compare_allocations)",
    )
    by = {r.name: r for r in cmp.rows}
    pre, idle = by.get("preload"), by.get("idle-wheel")
    savings = []
    for r in (pre, idle):
        if r is not None:
            d = r.electrical_energy - base.electrical_energy
            savings.append(
                f"{_g(d, 5)} J ({_g(100 * d / r.electrical_energy, 3)} % of its "
                f"{_g(r.electrical_energy, 5)} J) against {r.name}"
            )
    same = [
        r.name
        for r in cmp.rows[1:]
        if abs(r.copper_energy - base.copper_energy) <= 1e-9 * base.copper_energy
    ]
    z0 = float(np.max(np.abs(pre.torques - base.torques))) if pre is not None else 0.0
    ra_kt2 = motor.resistance / gain**2
    paragraphs = [
        "Thesis §2.5 minimises ΣM_i² and argues 'P ∝ U², hence P ∝ M²'. The right reason "
        "(ERRATA S8, (A7)): the copper loss is (R_a/(ηNk_t)²) ΣM_i² = "
        f"{_g(ra_kt2, 5)} W/(N·m)² · ΣM_i², and the electrical power ΣU_i I_i exceeds it by "
        "Σ(k_e/(ηk_t)) M_i φ̇_i = bᵀν, the same for every allocation that meets the dynamics. "
        "So min ΣM² minimises both, exactly, for identical motors.",
        "Every other allocation adds a step z(t) along the null space of J_Bᵀ (the wheels "
        "pushing against each other, w ∝ (1, 1, −1, −1) here) and, by Pythagoras (A4), costs "
        "exactly |z|² more in ΣM². On the Fig 2.12 trajectory the minimum-norm allocation "
        "(the thesis' choice) saves "
        + "; ".join(savings)
        + ". "
        + (f"{', '.join(same).capitalize()} cost the same as min-norm: " if same else "")
        + "the WPILib-style proportional split τ = J_B u lies in range(J_B) and so is the "
        "min-norm allocation; min ΣU² is the same allocation for identical motors (S9); and "
        "with ψ ≡ 0 the min-norm torques already pair up (M1 = M4, M2 = M3), so any step "
        "along w raises one of each pair and min-max cannot lower the peak either.",
        f"The preload row adds a constant internal torque z₀ w/|w| with z₀ = "
        f"{_g(2 * z0 * 1e3, 4)} mN·m (half the {_g(base.peak_torque * 1e3, 4)} mN·m peak), "
        f"±{_g(z0 * 1e3, 4)} mN·m on each wheel: the fighting of a badly tuned drive or a "
        "cross-coupled controller. It costs "
        + (
            f"{_g(pre.copper_energy - base.copper_energy, 5)} J of extra copper loss over the "
            f"{_g(LISSAJOUS_PERIOD, 4)} s period, exactly (R_a/(ηNk_t)²) z₀² · 2π = "
            f"{_g(ra_kt2 * (2 * z0) ** 2 * LISSAJOUS_PERIOD, 5)} J. "
            if pre is not None
            else ""
        )
        + (
            "The idle-wheel row is the thesis' own elimination with M4 = 0 before it imposes "
            "the energy condition: three wheels carry the load, at "
            f"{_g(idle.copper_energy / base.copper_energy, 4)}× the copper loss."
            if idle is not None
            else ""
        ),
    ]
    fig = new_figure(figsize=(14.0, 4.6), layout=None)
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.13, top=0.85, wspace=0.3)
    a_bar, a_pow = fig.subplots(1, 2)
    plot_allocation_comparison(cmp, ax=a_bar)
    styles = ("-", "--", "-.", ":", "-", "--")
    for k, r in enumerate(cmp.rows):
        a_pow.plot(
            t,
            copper_power[r.name],
            lw=2.4 - 0.3 * k,
            ls=styles[k % len(styles)],
            label=r.name,
        )
    a_pow.set_xlabel("t [s]")
    a_pow.set_ylabel("copper loss Σ R_a I_i² [W]")
    a_pow.set_title("copper loss of each allocation")
    a_pow.grid(True, lw=0.4, alpha=0.5)
    a_pow.legend(loc="upper right", fontsize="small", ncol=2)
    fig.suptitle(
        "Energy: the min-ΣM² allocation against other splits of the same dynamics "
        "(x = cos 2t, y = sin t, 'thesis' preset)"
    )
    cols: dict[str, np.ndarray] = {"t_s": t}
    for r in cmp.rows:
        s = _slug_name(r.name)
        for i in range(4):
            cols[f"{s}_M{i + 1}_Nm"] = r.torques[:, i]
        cols[f"{s}_copper_loss_W"] = copper_power[r.name]
    sidecar = _allocation_sidecar(
        robot,
        "§2.5 energy: compare_allocations",
        {"trajectory": str(traj)},
        allocations=[
            {
                "name": r.name,
                "description": r.description,
                "torque_cost_N2m2s": r.torque_cost,
                "copper_energy_J": r.copper_energy,
                "electrical_energy_J": r.electrical_energy,
                "input_work_J": r.input_work,
                "peak_torque_Nm": r.peak_torque,
                "peak_current_A": r.peak_current,
                "dynamics_residual": r.dynamics_residual,
            }
            for r in cmp.rows
        ],
    )
    return _Piece(
        key="allocation_energy",
        title="Energy — the min-ΣM² allocation against other splits (§2.5, ERRATA S8)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Left: copper-loss energy over the period of each allocation (all meet the same "
        "dynamics), with the ratio to min-norm. Right: the copper loss of each against t.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=[table],
    )


def _worst_violation(report) -> str:
    """The largest excess of a feasibility report in words, naming every wheel that reaches it."""
    top = max(v.excess_percent for v in report.violations)
    worst = [v for v in report.violations if v.excess_percent >= top * (1 - 1e-9)]
    v0 = worst[0]
    unit, quantity = v0.unit, {"voltage": "|U|", "current": "|I|"}.get(v0.limit, v0.limit)
    where = {}
    for v in worst:
        where.setdefault(round(v.peak_time, 9), []).append(v.wheel)
    places = " and ".join(
        ("on wheels " + ", ".join(map(str, sorted(ws))) if len(ws) > 1 else f"on wheel {ws[0]}")
        + f" at t = {_g(tp, 4)} s"
        for tp, ws in where.items()
    )
    return (
        f"{quantity} = {_g(v0.peak_value, 5)} {unit}, {_g(v0.excess, 5)} {unit} "
        f"({_g(v0.excess_percent, 4)} %) over the {_g(v0.limit_value, 4)} {unit} limit, {places}"
    )


def _violations_table(report, caption: str) -> ReportTable:
    rows = [
        [
            f"{v.wheel} ({v.wheel_name})",
            v.limit,
            f"{_g(v.t_start, 4)}–{_g(v.t_end, 4)}",
            _g(v.peak_time, 4),
            _g(v.peak_value, 5),
            _g(v.limit_value, 4),
            _g(v.excess, 5),
            _g(v.excess_percent, 4),
        ]
        for v in sorted(report.violations, key=lambda v: (v.t_start, v.wheel))
    ]
    return ReportTable(
        [
            "wheel",
            "limit",
            "over t [s]",
            "peak at t [s]",
            "peak |U| [V]",
            "limit [V]",
            "excess [V]",
            "excess [%]",
        ],
        rows,
        caption=caption,
    )


def _feasibility_piece(dt: float, dpi: int) -> _Piece:
    robot = dcx16s_robot()
    motor = robot.motor
    traj = thesis_lissajous()
    t = _grid(LISSAJOUS_PERIOD, dt)
    limits = ActuatorLimits()  # the motor's nominal voltage, 6 V; the DCX 16 S gives no more
    u_max = motor.nominal_voltage
    direct = allocate(robot, traj, t, objective="voltage", limits=limits)
    scaled = time_scaling(robot, traj, t, limits=limits, objective="voltage")
    scan = {
        n: time_scaling(dcx16s_robot(n), traj, t, limits=limits, objective="voltage")
        for n in GEAR_RATIOS
    }
    ks = np.array([scan[n].k for n in GEAR_RATIOS])
    at_speed = [n for n in GEAR_RATIOS if scan[n].k == 1.0]
    best = GEAR_RATIOS[int(np.argmin(ks))]
    chosen = at_speed[0] if at_speed else best
    geared_robot = dcx16s_robot(chosen)
    geared = allocate(geared_robot, traj, t, objective="voltage", limits=limits)
    geared_scaled = scan[chosen]
    loop = closed_loop(geared_robot, geared_scaled.allocation)
    rep = direct.feasibility
    n_bad = int(np.count_nonzero(~rep.feasible))
    u_start = float(np.max(np.abs(direct.voltages[0])))
    # The power bound: Σ M_i φ̇_i = bᵀν is fixed by the motion; a motor at |U| ≤ U_max delivers
    # at most U_max²/(4 R_a) at any speed and gear ratio (η ≤ 1 only lowers it).
    p_mech = direct.mechanical_power
    p_peak = float(np.max(p_mech))
    p_cap = robot.n_wheels * u_max**2 / (4 * motor.resistance)
    k_power = max(1.0, (p_peak / p_cap) ** (1 / 3))
    w1 = robot.wheels[0]
    m, spin, m_eff, R = _effective_mass(robot)
    cu = motor.torque_constant_per_volt
    u_pi2 = R * m_eff * 5.0 / 4 / cu  # t = π/2: ẍ = 4, ÿ = −1, at rest: M1 = R m_eff (ẍ − ÿ)/4
    geared_peak = float(np.max(geared.peak_voltage))
    thesis = preset("thesis")
    m_thesis = _effective_mass(thesis)[0]
    k_thesis = time_scaling(thesis, traj, t, limits=limits).k
    near = [n for n in (best - 1, best + 1) if n in scan]
    if at_speed:
        gear_text = (
            f"The smallest integer gear ratio that makes the original speed feasible is N = "
            f"{chosen} (tried N = {GEAR_RATIOS[0]}…{GEAR_RATIOS[-1]}, ideal gearbox η = 1)."
        )
    else:
        gear_text = (
            f"A gearbox of ratio N divides the torque part of U by N and multiplies the back-EMF "
            f"by N: U = (M/(ηN) + C_v N φ̇)/C_u. Trying every integer N = {GEAR_RATIOS[0]}…"
            f"{GEAR_RATIOS[-1]} (ideal gearbox, η = 1): none makes the trajectory feasible at "
            f"its original speed. The least slow-down is k = {_g(scan[best].k, 5)} at N = "
            f"{best} (duration {_g(scan[best].duration, 5)} s"
            + "".join(f"; N = {n} needs k = {_g(scan[n].k, 5)}" for n in near)
            + f"); at the original speed even N = {best} needs {_g(geared_peak, 4)} V (the "
            "least-violating allocation). No ratio can do it, for a reason that does not "
            "depend on the allocation or the gearbox: the motion asks for a mechanical power "
            f"ΣM_i φ̇_i = bᵀν of up to {_g(p_peak, 4)} W, while a DC motor at |U| ≤ "
            f"{_g(u_max)} V delivers at most U²/(4R_a) = {_g(p_cap / robot.n_wheels, 4)} W at "
            f"any speed and ratio, {_g(p_cap, 4)} W for four. Slowing down by k divides the "
            f"power by k³, so every gearbox needs k ≥ ({_g(p_peak, 4)}/{_g(p_cap, 4)})^(1/3) "
            f"= {_g(k_power, 4)}."
        )
    paragraphs = [
        "The thesis never asks whether its motor can deliver what it computes. Its trajectory "
        "in metres, x = cos 2t, y = sin t, on a robot of the physical robot's size: "
        f"dcx16s_robot() — l = d = {_g(abs(w1.x))} m, R = {_g(w1.radius * 1e3)} mm wheels, a "
        f"{_g(robot.body.mass)} kg chassis (J_Gzz = {_g(robot.body.inertia)} kg·m²) and four "
        f"{_g(w1.mass)} kg wheels (J_w33 = {_g(w1.inertia_axle)}, J_w22 = "
        f"{_g(w1.inertia_vertical)} kg·m²), {_g(m)} kg in all — on four Maxon DCX 16 S at their "
        f"{_g(u_max)} V nominal voltage, without a gearbox.",
        f"Feasibility report (min ΣU², |U| ≤ {_g(u_max)} V): infeasible at {n_bad} of {t.size} "
        f"samples, i.e. everywhere — already at t = 0 the least-violating allocation needs "
        f"{_g(u_start, 5)} V; the worst samples need {_worst_violation(rep)}. At t = π/2 the robot "
        "is at rest (ẋ = ẏ = 0, no back-EMF) with ẍ = 4, ÿ = −1 m/s², and wheels 1 and 4 carry M = "
        f"R m_eff (ẍ − ÿ)/4 = {_g(R)} m · {_g(m_eff)} kg · 5 m/s²/4 = "
        f"{_g(R * m_eff * 5 / 4, 4)} N·m (m_eff = m + 4J_w33/R² = {_g(m)} + {_g(spin)} kg): U = "
        f"M/C_u = {_g(u_pi2, 5)} V. (The 'roughly 86 V' quoted for this example is 3 kg · "
        f"4 m/s² · R/4 / C_u = {_g(3.0 * 4.0 * R / 4 / cu, 4)} V: the x-acceleration at t = 0 "
        "alone, on a 3 kg robot with massless wheels.) Every run of samples over the limit is "
        "in the table.",
        f"Time scaling (A14): traversed k times slower the torques fall as 1/k² and the back-EMF "
        f"as 1/k; the smallest feasible slow-down is k = {_g(scaled.k, 5)}: the duration "
        f"{_g(LISSAJOUS_PERIOD, 5)} s becomes {_g(scaled.duration, 5)} s, and the peak voltage "
        f"is then {_g(np.max(scaled.allocation.peak_voltage), 6)} V, the limit reached. (The "
        f"`thesis` preset, with 10 mm wheels and {_g(m_thesis)} kg, needs only k = "
        f"{_g(k_thesis, 5)} on the same motor: previous section.)",
        gear_text,
        f"Closed loop: the slowed allocation with N = {chosen} (k = {_g(geared_scaled.k, 5)}), "
        f"fed to the forward dynamics as voltages within ±{_g(u_max)} V, tracks the slowed "
        f"trajectory: {loop.describe()}.",
    ]
    fig = new_figure(figsize=(15.0, 7.8), layout=None)
    fig.subplots_adjust(left=0.055, right=0.985, bottom=0.07, top=0.89, wspace=0.3, hspace=0.42)
    (a_d0, a_d1, a_k), (a_g0, a_g1, a_p) = fig.subplots(2, 3)
    plot_voltages(direct, ax=a_d0, limit=u_max)
    a_d0.set_title(f"direct drive, original speed ({_g(LISSAJOUS_PERIOD, 3)} s)", fontsize="medium")
    plot_voltages(scaled.allocation, ax=a_d1, limit=u_max)
    a_d1.set_title(
        f"direct drive, slowed by k = {_g(scaled.k, 5)} ({_g(scaled.duration, 4)} s)",
        fontsize="medium",
    )
    plot_voltages(geared, ax=a_g0, limit=u_max)
    a_g0.set_title(f"gearbox N = {chosen}, original speed", fontsize="medium")
    plot_voltages(geared_scaled.allocation, ax=a_g1, limit=u_max)
    a_g1.set_title(
        f"gearbox N = {chosen}, slowed by k = {_g(geared_scaled.k, 5)} "
        f"({_g(geared_scaled.duration, 4)} s)",
        fontsize="medium",
    )
    for ax in (a_d1, a_g1):
        ax.set_ylim(-1.25 * u_max, 1.25 * u_max)
        _legend_on_top(ax, room=0.4)
    for ax in (a_d0, a_g0):
        _legend_on_top(ax, room=0.4)
    a_k.plot(GEAR_RATIOS, ks, "o-", ms=3, color="tab:blue", lw=1.4, label="k(N) from time_scaling")
    a_k.axhline(1.0, color="tab:green", lw=1.0, ls="--", label="k = 1: original speed")
    a_k.axhline(k_power, color="tab:red", lw=1.0, ls=":", label=f"power bound k ≥ {_g(k_power, 4)}")
    a_k.plot(
        [best],
        [scan[best].k],
        "s",
        color="k",
        ms=7,
        label=f"best: N = {best}, k = {_g(scan[best].k, 4)}",
    )
    a_k.set_xlabel("gear ratio N [1]")
    a_k.set_ylabel("slow-down k [1]")
    a_k.set_title("the slow-down each gear ratio needs", fontsize="medium")
    a_k.grid(True, which="both", lw=0.4, alpha=0.5)
    a_k.set_ylim(0.8, 1.15 * float(ks.max()))
    a_k.legend(loc="upper center", fontsize="x-small")
    s = t / t[-1]
    a_p.plot(s, p_mech, color="0.3", lw=1.8, label=f"original speed (peak {_g(p_peak, 3)} W)")
    a_p.plot(
        s,
        p_mech / scaled.k**3,
        color="tab:blue",
        lw=1.4,
        ls="--",
        label=f"slowed, k = {_g(scaled.k, 4)}",
    )
    a_p.plot(
        s,
        p_mech / geared_scaled.k**3,
        color="tab:purple",
        lw=1.4,
        ls="-.",
        label=f"slowed, k = {_g(geared_scaled.k, 4)} (N = {chosen})",
    )
    a_p.axhline(p_cap, color="tab:red", lw=1.0, ls=":", label=f"4 U²/(4R_a) = {_g(p_cap, 4)} W")
    a_p.set_xlabel("fraction of the trajectory t/T [1]")
    a_p.set_ylabel("mechanical power Σ M_i φ̇_i [W]")
    a_p.set_title("power needed against what the motors can give", fontsize="medium")
    a_p.grid(True, lw=0.4, alpha=0.5)
    _legend_on_top(a_p, room=0.5, ncol=2)
    fig.suptitle(
        f"Feasibility: x = cos 2t, y = sin t [m] on 100 mm wheels and four Maxon DCX 16 S at "
        f"{_g(u_max)} V — time scaling and gearing"
    )
    cols: dict[str, np.ndarray] = dict(direct.columns())
    cols["feasible"] = rep.feasible
    cols["relative_excess"] = rep.relative_excess
    cols["scaled_t_s"] = scaled.allocation.t
    cols.update(_columns(scaled.allocation, "scaled_", ("phidot", "M", "U", "I")))
    cols["geared_feasible"] = geared.feasibility.feasible
    cols.update(_columns(geared, "geared_", ("phidot", "M", "U", "I")))
    cols["geared_scaled_t_s"] = geared_scaled.allocation.t
    cols.update(_columns(geared_scaled.allocation, "geared_scaled_", ("U", "I")))
    sidecar = _allocation_sidecar(
        robot,
        "§2.5 feasibility on the Maxon DCX 16 S (6 V)",
        {"trajectory": str(traj), "objective": "voltage", "limits": rep.limits.describe()},
        time_scaling={
            "k": scaled.k,
            "duration_s": scaled.duration,
            "monotone_from": scaled.monotone_from,
        },
        gear_scan={
            "gear_ratio": list(GEAR_RATIOS),
            "k": ks.tolist(),
            "feasible_at_original_speed": at_speed,
            "best_gear_ratio": best,
            "efficiency": 1.0,
        },
        geared_robot=robot_to_dict(geared_robot),
        geared_time_scaling={"k": geared_scaled.k, "duration_s": geared_scaled.duration},
        power_bound={
            "peak_mechanical_power_W": p_peak,
            "motors_max_power_W": p_cap,
            "k_lower_bound": k_power,
        },
        closed_loop={
            "drive": loop.drive,
            "max_position_error_m": loop.max_position_error,
            "relative_position_error": loop.relative_position_error,
            "max_heading_error_rad": loop.max_heading_error,
        },
        columns_note="feasible: 1 where every limit is met (to 1e-9 relative); "
        "relative_excess: the largest |U|/U_max - 1 over the wheels (dimensionless, <= 0 where "
        "feasible); scaled_* and geared_scaled_* rows are the same points of the path as the "
        "row's t_s, reached at scaled_t_s = k t_s and geared_scaled_t_s",
    )
    return _Piece(
        key="feasibility",
        title="Feasibility on the Maxon DCX 16 S — 100 mm wheels at 6 V, time scaling and a "
        "gearbox (§2.5, beyond the thesis)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption=f"Voltages (min ΣU², least-violating where no allocation fits) against the "
        f"±{_g(u_max)} V limit: direct drive at the original speed and slowed by k; the "
        f"slow-down k each gear ratio needs; gearbox N = {chosen} at the original speed and "
        "slowed; the mechanical power against the most four motors can deliver at 6 V.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=[
            _violations_table(
                rep,
                "Feasibility report, direct drive at the original speed: "
                "every run of samples over the limit",
            )
        ],
    )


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
            "torques and voltages §2.5) with mecanum's model and corrections (ERRATA K1–K6, "
            "R1–R5, D1–D13, S1–S12), and asks what the thesis does not: whether its motor can "
            "deliver what it computes. Every number quoted below was computed in the run that "
            "made this page.",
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
            f"thesis' printed (8)–(10) are integrated with DOP853 at rtol 1e-11. Every figure "
            f"spans {_g(DEMO_T_END)} s (the off-centre comparison {_g(D11_T_END)} s), sampled "
            f"every {_g(DEMO_DT)} s.",
        ],
        tables=[_robot_table(robot)],
    )


def _compute(dt: float, dpi: int) -> tuple[RobotSpec, list[_Piece]]:
    robot = preset("thesis")
    pieces = [
        _fig_2_4(robot, dt, dpi),
        _fig_2_5(robot, dt, dpi),
        _fig_2_6(robot, dt, dpi),
        _fig_2_7(robot, dt, dpi),
        _fig_2_8(robot, dt, dpi),
    ]
    study = roller_study(robot, dt=dt)
    pieces.append(_table_2_1_piece(study, robot, dpi))
    pieces.append(_roller_piece(study, robot, dpi))
    pieces.append(
        _equal_torques_piece(key="fig2_10", figure="Fig 2.10", power=0, dt=dt, dpi=dpi, first=True)
    )
    pieces.append(
        _equal_torques_piece(key="fig2_11", figure="Fig 2.11", power=1, dt=dt, dpi=dpi, first=False)
    )
    pieces.append(_printed_piece(dt, dpi))
    pieces.append(_voltage_piece(dt, dpi))
    pieces.append(_diagonal_piece(dt, dpi))
    pieces.append(_lissajous_piece(dt, dpi))
    pieces.append(_energy_piece(dt, dpi))
    pieces.append(_feasibility_piece(dt, dpi))
    return robot, pieces


def build_demo(out_dir: str | os.PathLike, *, dt: float = DEMO_DT, dpi: int = DEFAULT_DPI) -> Path:
    """Reproduce thesis chapter 2 (§2.2–2.5) with the corrected model into ``out_dir``.

    Writes ``report.html`` (self-contained, offline), one PNG and one CSV with its
    JSON sidecar per figure: ``fig2_4`` … ``fig2_8``, ``fig2_9`` (Table 2.1 runs and
    wheel 4), ``roller_study``, ``fig2_10`` and ``fig2_11`` (equal torques; thesis
    units, with ``si_*`` columns of the SI twin), ``printed_vs_corrected`` (thesis
    (8)–(10) against (D7), ERRATA D11), ``voltage_drive`` (6 V on the DCX 16 S), and of
    §2.5 ``fig2_13`` ('Figure 11' and Fig 2.13, x = y = t), ``fig2_12`` (Figs 2.12/2.14,
    the Lissajous), ``allocation_energy`` (compare_allocations) and ``feasibility`` (the
    DCX 16 S at 6 V on 100 mm wheels: time scaling and gear ratios). Each CSV of §2.5 holds
    :meth:`~mecanum.allocation.AllocationResult.columns` and the section's extra columns.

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
        "'Figure 11', Figs 2.12–2.14)",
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
