"""Demo sections of thesis §2.5: inverse dynamics, energy-optimal torques and voltages.

'Figure 11' and Fig 2.13 (x = y = t needs no torque: pure back-EMF, ERRATA S12, and two
variants that need torque), Figs 2.12 and 2.14 (the Lissajous: the corrected closed form
is the minimum-norm allocation, S4–S6, and the voltage identity S9), the energy of other
allocations, and the feasibility of the Lissajous on a 100 mm-wheel robot within the
Maxon DCX 16 S's 6 V (time scaling, gear ratios, closed loop).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from scipy.integrate import cumulative_simpson

from mecanum.allocation import (
    ActuatorLimits,
    allocate,
    closed_loop,
    compare_allocations,
    time_scaling,
)
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot, preset
from mecanum.io.results import robot_to_dict
from mecanum.motor import MAXON_DCX16S
from mecanum.plotting import (
    figure_png,
    new_figure,
    plot_allocation_comparison,
    plot_currents,
    plot_energy,
    plot_power,
    plot_torques,
    plot_tracking_error,
    plot_voltages,
)
from mecanum.report.html import ReportTable
from mecanum.report.sections.dynamics import _closed_form_marks, _effective_mass
from mecanum.report.sections.piece import COMMAND, DEMO_T_END, GENERATOR, Piece, _e, _g
from mecanum.trajectory import ExpressionTrajectory, diagonal_line, thesis_lissajous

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


def dcx16s_robot(gear_ratio: float = 1.0) -> RobotSpec:
    """A 100 mm-wheel robot on the Maxon DCX 16 S of thesis §2.5, in SI.

    The `nexus100` geometry and masses (l = d = 0.15 m, R = 0.05 m; a 3 kg chassis with
    J_Gzz = 0.05 kg·m² and four 0.3 kg wheels with J_w33 = 3.75e-4, J_w22 = 2.275e-4
    kg·m²: 4.2 kg in all) with the thesis' 6 V motor behind an ideal gearbox (η = 1) of
    ratio ``gear_ratio``; direct drive by default. The robot of the 171 V feasibility
    example of ``docs/theory/allocation.md`` §3 and ``tests/allocation/test_allocation.py``.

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
        "command": COMMAND,
        "generator": GENERATOR,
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


def _diagonal_piece(dt: float, dpi: int) -> Piece:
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


def _slug_name(name: str) -> str:
    return name.replace("-", "_")


def _energy_piece(dt: float, dpi: int) -> Piece:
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
    return Piece(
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


def _feasibility_piece(dt: float, dpi: int) -> Piece:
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
    return Piece(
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


def pieces(dt: float, dpi: int) -> list[Piece]:
    """The sections of §2.5, in page order: 'Figure 11'/2.13, 2.12/2.14, energy, feasibility."""
    return [
        _diagonal_piece(dt, dpi),
        _lissajous_piece(dt, dpi),
        _energy_piece(dt, dpi),
        _feasibility_piece(dt, dpi),
    ]
