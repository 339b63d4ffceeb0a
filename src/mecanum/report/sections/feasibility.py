"""Demo section of §2.5, beyond the thesis: feasibility on the Maxon DCX 16 S at 6 V.

The Lissajous on 100 mm wheels within the motor's nominal voltage
(:func:`~mecanum.studies.thesis.feasibility.feasibility_study`): the feasibility report,
the time scaling, the slow-down each gear ratio needs, the power bound and the closed loop.
"""

from __future__ import annotations

import numpy as np

from mecanum.io.results import robot_to_dict
from mecanum.plotting import figure_png, new_figure, plot_voltages
from mecanum.report.sections.allocation_style import (
    _allocation_sidecar,
    _columns,
    _legend_on_top,
    _violations_table,
    _worst_violation,
)
from mecanum.report.sections.piece import Piece, _g
from mecanum.studies.thesis.allocation import GEAR_RATIOS, LISSAJOUS_PERIOD
from mecanum.studies.thesis.feasibility import feasibility_study


def _feasibility_piece(dt: float, dpi: int) -> Piece:
    study = feasibility_study(dt)
    robot, traj, t = study.robot, study.trajectory, study.t
    u_max = study.u_max
    direct, scaled, scan, ks = study.direct, study.scaled, study.scan, study.ks
    at_speed, best, chosen, near = study.at_speed, study.best, study.chosen, study.near
    geared_robot, geared, geared_scaled = study.geared_robot, study.geared, study.geared_scaled
    loop, rep, n_bad, u_start = study.loop, study.report, study.infeasible, study.u_start
    p_mech, p_peak = study.mechanical_power, study.peak_power
    p_cap, k_power = study.power_cap, study.k_power
    w1 = robot.wheels[0]
    m, spin, m_eff, R = study.masses
    u_pi2, geared_peak = study.u_pi2, study.geared_peak
    m_thesis, k_thesis = study.thesis_mass, study.thesis_k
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
        f"{_g(study.torque_pi2, 4)} N·m (m_eff = m + 4J_w33/R² = {_g(m)} + {_g(spin)} kg): U = "
        f"M/C_u = {_g(u_pi2, 5)} V. (The 'roughly 86 V' quoted for this example is 3 kg · "
        f"4 m/s² · R/4 / C_u = {_g(study.u_x_only, 4)} V: the x-acceleration at t = 0 "
        "alone, on a 3 kg robot with massless wheels.) Every run of samples over the limit is "
        "in the table.",
        f"Time scaling (A14): traversed k times slower the torques fall as 1/k² and the back-EMF "
        f"as 1/k; the smallest feasible slow-down is k = {_g(scaled.k, 5)}: the duration "
        f"{_g(LISSAJOUS_PERIOD, 5)} s becomes {_g(scaled.duration, 5)} s, and the peak voltage "
        f"is then {_g(study.scaled_peak, 6)} V, the limit reached. (The "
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
