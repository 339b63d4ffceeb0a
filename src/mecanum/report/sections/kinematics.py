"""Demo sections of thesis §2.2–2.3: kinematics and the roller-angle test.

Fig 2.4 and 2.5 (forward kinematics from three wheel rates, against their closed
forms), Figs 2.6–2.8 (inverse kinematics of trajectories, with the round trip through
the forward model), Table 2.1 and Fig 2.9 (the printed roller-angle inputs replayed,
ERRATA R1–R5) and the roller-angle study done right. The runs and their checks are
computed in :mod:`mecanum.studies.thesis.kinematics` and
:mod:`mecanum.studies.roller_angle`; this module renders them.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.io.results import robot_to_dict
from mecanum.plotting import ROW_MARGINS, figure_png, new_figure, plot_roller_study, plot_run
from mecanum.report.html import ReportTable
from mecanum.report.sections.piece import COMMAND, GENERATOR, Piece, _e, _g
from mecanum.simulate import KinematicRun
from mecanum.studies.roller_angle import PRINTED_TABLE_2_1, RollerStudyResult, roller_study
from mecanum.studies.thesis.kinematics import (
    CIRCLE_PERIOD,
    CIRCLE_RADIUS,
    DIAGONAL_SPEED,
    FIG_2_4_CHECK_TIMES,
    RoundTripResult,
    forward_ramp,
    forward_sine,
    inverse_round_trip,
)
from mecanum.trajectory import circle, diagonal_line, thesis_lissajous

__all__ = [
    "CIRCLE_PERIOD",
    "CIRCLE_RADIUS",
    "DIAGONAL_SPEED",
    "FIG_2_4_CHECK_TIMES",
    "FIG_2_9_DELTAS",
    "pieces",
]

#: Roller angles the thesis shows in Fig 2.9 [deg].
FIG_2_9_DELTAS = (10.0, 30.0, 45.0, 60.0)


def _render(run: KinematicRun, title: str, dpi: int) -> bytes:
    return figure_png(plot_run(run, title=title), dpi=dpi)


def _sidecar(robot: RobotSpec, run: KinematicRun, figure: str, inputs: dict) -> dict:
    return {
        "command": COMMAND,
        "generator": GENERATOR,
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "known_wheels": None if run.known is None else [k + 1 for k in run.known],
        "solver": run.solver,
    }


# -- forward kinematics: Figs 2.4, 2.5 ----------------------------------------------------


def _fig_2_4(robot: RobotSpec, dt: float, dpi: int) -> Piece:
    res = forward_ramp(robot, dt)
    run = res.run
    rows = [
        [_g(tc), _g(x, 12), _g(y, 12), _g(exact, 12), _e(ex), _e(ey)]
        for tc, x, y, exact, ex, ey in res.rows
    ]
    paragraphs = [
        "Thesis: Fig 2.4 shows the path of G for φ̇1 = 0, φ̇2 = φ̇3 = t (thesis robot, "
        "rollers (45°, −45°, −45°, 45°)) as a plot without numbers.",
        "Model: wheels 1–3 give the body twist ν = (R t/2, R t/2, 0), so the robot moves "
        "along the diagonal without turning: x = y = R t²/4, ψ = 0, and wheel 4 stands still "
        "(φ̇4 = φ̇2 − φ̇3 + φ̇1 = 0, the compatibility relation of the layout).",
        f"Check in this run: x(10 s) = {_g(res.x_end, 12)} m, closed form R t²/4 = "
        f"{_g(res.x_end_closed_form, 12)} m, relative error {_e(res.x_end_error)}; the largest "
        f"relative error of x and y at t = 1, 2, 5, 10 s is {_e(res.worst)}. max |ψ| = "
        f"{_e(res.max_abs_psi)} rad, max |φ4| = {_e(res.max_abs_phi4)} rad.",
    ]
    table = ReportTable(
        ["t [s]", "x [m]", "y [m]", "R t²/4 [m]", "rel. error x", "rel. error y"],
        rows,
        caption="Fig 2.4: the simulated position against the closed form",
    )
    return Piece(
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


def _fig_2_5(robot: RobotSpec, dt: float, dpi: int) -> Piece:
    res = forward_sine(robot, dt)
    run, psi_exact, err_psi = res.run, res.psi_closed_form, res.psi_error
    (x_lo, x_hi), (y_lo, y_hi) = res.x_range, res.y_range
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
        f"(relative to max |ψ| = {_g(res.max_abs_psi, 4)} rad: "
        f"{_e(err_psi / res.max_abs_psi)}); max |φ4 − (1 − cos t − sin t)| = "
        f"{_e(res.phi4_error)} rad. The path stays within x ∈ [{_g(x_lo, 3)}, "
        f"{_g(x_hi, 3)}] m, y ∈ [{_g(y_lo, 3)}, {_g(y_hi, 3)}] m.",
    ]
    return Piece(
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
) -> Piece:
    res: RoundTripResult = inverse_round_trip(robot, trajectory, dt)
    run, peak = res.run, res.peak_rates
    err_phi, scale_phi = res.phi_error, res.phi_scale
    err_pos, err_psi, err_4 = res.position_error, res.heading_error, res.phidot4_error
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
    return Piece(
        key=key,
        title=f"{figure} — {title}",
        paragraphs=paragraphs,
        png=_render(run, f"{figure}: {title}", dpi),
        caption=f"{figure} reproduced (inverse kinematics of {title}): path with the robot, "
        "pose, wheel angles and rates.",
        csv_columns=run.columns(),
        sidecar=_sidecar(robot, run, figure, {"trajectory": str(trajectory)}),
    )


def _fig_2_6(robot: RobotSpec, dt: float, dpi: int) -> Piece:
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


def _fig_2_7(robot: RobotSpec, dt: float, dpi: int) -> Piece:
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


def _fig_2_8(robot: RobotSpec, dt: float, dpi: int) -> Piece:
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


def _table_2_1_piece(result: RollerStudyResult, robot: RobotSpec, dpi: int) -> Piece:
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
        "command": COMMAND,
        "generator": GENERATOR,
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
    return Piece(
        key="fig2_9",
        title="Table 2.1 and Fig 2.9 — the roller-angle test",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Fig 2.9 reproduced: wheel 4 under the printed Table 2.1 inputs.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=[_table_2_1(result), _fits_table(result)],
    )


def _roller_piece(result: RollerStudyResult, robot: RobotSpec, dpi: int) -> Piece:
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
        "command": COMMAND,
        "generator": GENERATOR,
        "figure": "roller-angle study",
        "trajectory": rt.trajectory,
        "robot": robot_to_dict(robot),
        "rollers": "(delta, -delta, -delta, delta)",
    }
    return Piece(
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


def pieces(robot: RobotSpec, dt: float, dpi: int) -> list[Piece]:
    """The sections of §2.2–2.3, in page order: Figs 2.4–2.8, Table 2.1/Fig 2.9, the study."""
    out = [
        _fig_2_4(robot, dt, dpi),
        _fig_2_5(robot, dt, dpi),
        _fig_2_6(robot, dt, dpi),
        _fig_2_7(robot, dt, dpi),
        _fig_2_8(robot, dt, dpi),
    ]
    study = roller_study(robot, dt=dt)
    out.append(_table_2_1_piece(study, robot, dpi))
    out.append(_roller_piece(study, robot, dpi))
    return out
