"""Demo sections of thesis §2.5: inverse dynamics, energy-optimal torques and voltages.

'Figure 11' and Fig 2.13 (x = y = t needs no torque: pure back-EMF, ERRATA S12, and two
variants that need torque), Figs 2.12 and 2.14 (the Lissajous: the corrected closed form
is the minimum-norm allocation, S4–S6, and the voltage identity S9), the energy of other
allocations, and the feasibility of the Lissajous on a 100 mm-wheel robot within the
Maxon DCX 16 S's 6 V (time scaling, gear ratios, closed loop). The allocations and their
checks are computed in :mod:`mecanum.studies.thesis.allocation`; this module renders
them; the energy and feasibility sections are in
:mod:`~mecanum.report.sections.allocation_energy` and
:mod:`~mecanum.report.sections.feasibility`.
"""

from __future__ import annotations

import numpy as np

from mecanum.io.results import robot_to_dict
from mecanum.plotting import (
    figure_png,
    new_figure,
    plot_currents,
    plot_energy,
    plot_power,
    plot_torques,
    plot_tracking_error,
    plot_voltages,
)
from mecanum.report.html import ReportTable
from mecanum.report.sections.allocation_energy import _energy_piece
from mecanum.report.sections.allocation_style import (
    _allocation_sidecar,
    _columns,
    _legend_on_top,
    _per_wheel,
    _sci_torques,
    _worst_violation,
)
from mecanum.report.sections.feasibility import _feasibility_piece
from mecanum.report.sections.piece import DEMO_T_END, Piece, _closed_form_marks, _e, _g
from mecanum.studies.thesis.allocation import (
    DIAGONAL_CASES,
    GEAR_RATIOS,
    LISSAJOUS_PERIOD,
    LISSAJOUS_YAW,
    TURNING_RATE,
    dcx16s_robot,
    diagonal_study,
    lissajous_study,
)

__all__ = [
    "DIAGONAL_CASES",
    "GEAR_RATIOS",
    "LISSAJOUS_PERIOD",
    "LISSAJOUS_YAW",
    "TURNING_RATE",
    "dcx16s_robot",
    "pieces",
]


def _diagonal_piece(dt: float, dpi: int) -> Piece:
    study = diagonal_study(dt)
    robot, t = study.robot, study.t
    motor = robot.motor
    cu, cv, ke, kt = (
        motor.torque_constant_per_volt,
        motor.speed_constant,
        motor.back_emf_constant,
        motor.torque_constant,
    )
    res, vres, si = study.torque, study.voltage, study.si
    uni, acc = res["uniform"], res["accelerating"]
    si_rate, si_volt, max_m = study.si_rate, study.si_voltage, study.max_torque
    rates0, volts0 = study.rates_start, study.volts_start
    idle_rate, idle_volt = study.idle_rate, study.idle_voltage
    max_i, max_p = study.max_current, study.max_power
    m, spin, m_eff, _ = study.masses
    amp, err_turn = study.amplitude, study.turning_error
    m_acc, err_acc = study.accelerating_torque, study.accelerating_error
    u0, du, t_6v = study.u0, study.du, study.t_nominal
    v_turn = study.turning_peak_voltage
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
        f"mN·m; the allocation peaks at {_g(study.turning_peak * 1e3, 6)} mN·m and "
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
    return Piece(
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


def _lissajous_piece(dt: float, dpi: int) -> Piece:
    study = lissajous_study(dt)
    robot, traj, t = study.robot, study.trajectory, study.t
    motor = robot.motor
    res, vres, closed = study.torque, study.voltage, study.closed_form
    peak_m, err_cf = study.peak_torque, study.closed_form_error
    yaw, yaw_closed = study.yaw, study.yaw_closed_form
    err_yaw, peak_yaw = study.yaw_error, study.yaw_peak
    formula, err_u, err_tq = study.formula, study.voltage_error, study.torque_gap
    peak_u = vres.peak_voltage
    loop_t, loop_v = study.loop_torque, study.loop_voltage
    bounded, scaled, copper_wheel = study.bounded, study.scaled, study.copper_per_wheel
    e_el, e_cu, work = study.electrical_energy, study.copper_energy, study.work
    n_bad = study.infeasible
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
        f"{_g(study.peak_electrical_power, 4)} W. Quadrature check: the power balance W = ΔT "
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
            _g(study.torque_peak_times[i], 4),
            _g(peak_u[i], 5),
            _g(study.voltage_peak_times[i], 4),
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
    return Piece(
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


def pieces(dt: float, dpi: int) -> list[Piece]:
    """The sections of §2.5, in page order: 'Figure 11'/2.13, 2.12/2.14, energy, feasibility."""
    return [
        _diagonal_piece(dt, dpi),
        _lissajous_piece(dt, dpi),
        _energy_piece(dt, dpi),
        _feasibility_piece(dt, dpi),
    ]
