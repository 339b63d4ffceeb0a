"""``mecanum demo``: thesis chapter 2 (§2.2–2.4) reproduced with the corrected model.

:func:`build_demo` runs the thesis' kinematic examples — Fig 2.4 and 2.5 (forward
kinematics from three wheel rates), Figs 2.6–2.8 (inverse kinematics of
trajectories), Table 2.1 and Fig 2.9 (the roller-angle test) — and its dynamics —
Figs 2.10 and 2.11 (equal torques, in the thesis' own units and in SI), the printed
equations (8)–(10) against the corrected ones on an off-centre robot (ERRATA
D9–D11), and the thesis robot driven by voltages through its motors — checks each
against its closed form or the power balance, and writes into one directory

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

import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import cumulative_simpson

from mecanum import __version__
from mecanum.dynamics.printed import PrintedThesisModel, simulate_printed
from mecanum.dynamics.traction import static_normal_loads
from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot, preset
from mecanum.io.atomic import write_together
from mecanum.io.results import robot_to_dict, write_timeseries_csv
from mecanum.kinematics import KinematicModel
from mecanum.plotting import (
    DEFAULT_DPI,
    ROW_MARGINS,
    figure_png,
    new_figure,
    plot_energy,
    plot_path,
    plot_paths_compared,
    plot_pose,
    plot_roller_study,
    plot_run,
    plot_torques,
    plot_traction,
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
from mecanum.trajectory import circle, diagonal_line, thesis_lissajous

__all__ = [
    "D11_TORQUES",
    "DEMO_DT",
    "DEMO_T_END",
    "DRIVE_VOLTAGE",
    "SI_TORQUE",
    "build_demo",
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
            "roller-angle test §2.3, dynamics §2.4) with mecanum's model and corrections "
            "(ERRATA K1–K6, R1–R5, D1–D13, S7). Every number quoted below was computed in "
            "the run that made this page.",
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
    return robot, pieces


def build_demo(out_dir: str | os.PathLike, *, dt: float = DEMO_DT, dpi: int = DEFAULT_DPI) -> Path:
    """Reproduce thesis chapter 2 (§2.2–2.4) with the corrected model into ``out_dir``.

    Writes ``report.html`` (self-contained, offline), one PNG and one CSV with its
    JSON sidecar per figure: ``fig2_4`` … ``fig2_8``, ``fig2_9`` (Table 2.1 runs and
    wheel 4), ``roller_study``, ``fig2_10`` and ``fig2_11`` (equal torques; thesis
    units, with ``si_*`` columns of the SI twin), ``printed_vs_corrected`` (thesis
    (8)–(10) against (D7), ERRATA D11) and ``voltage_drive`` (6 V on the DCX 16 S).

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
        "study (§2.3, Table 2.1) and its dynamics (§2.4, Figs 2.10–2.11; the motors of §2.5)",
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
