"""Demo sections of thesis §2.4: dynamics.

Figs 2.10 and 2.11 (equal torques, in the thesis' own units and in SI, against their
closed forms and the power balance), the printed equations (8)–(10) against the
corrected ones on an off-centre robot (ERRATA D9–D11), and the thesis robot driven by
voltages through its motors (the first-order lag of the motor model). The runs and their
checks are computed in :mod:`mecanum.studies.thesis.dynamics`; this module renders them.
"""

from __future__ import annotations

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.io.results import robot_to_dict
from mecanum.plotting import (
    figure_png,
    new_figure,
    plot_energy,
    plot_path,
    plot_paths_compared,
    plot_pose,
    plot_torques,
    plot_traction,
    plot_wheel_rates,
)
from mecanum.report.html import ReportTable
from mecanum.report.sections.piece import COMMAND, GENERATOR, Piece, _closed_form_marks, _e, _g
from mecanum.studies.thesis import DEMO_T_END
from mecanum.studies.thesis.dynamics import (
    D11_T_END,
    D11_TORQUES,
    DRIVE_VOLTAGE,
    SI_TORQUE,
    THESIS_UNITS_NOTE,
    equal_torques,
    mass_values,
    off_centre_robot,
    printed_vs_corrected,
    thesis_unit_robot,
    voltage_drive,
)

__all__ = [
    "D11_TORQUES",
    "D11_T_END",
    "DRIVE_VOLTAGE",
    "SI_TORQUE",
    "off_centre_robot",
    "pieces",
    "thesis_unit_robot",
]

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
_THESIS_UNITS_NOTE = THESIS_UNITS_NOTE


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
        "command": COMMAND,
        "generator": GENERATOR,
        "figure": figure,
        "inputs": inputs,
        "robot": robot_to_dict(robot),
        "solver": run.solver,
    }
    if hasattr(run, "checks"):
        side["checks"] = run.checks
    side.update(extra)
    return side


def _equal_torques_piece(
    *, key: str, figure: str, power: int, dt: float, dpi: int, first: bool
) -> Piece:
    """Fig 2.10 (M = 1, power 0) or Fig 2.11 (M = t, power 1), thesis units and SI."""
    res = equal_torques(power, dt)
    tu_robot, si_robot = res.tu_robot, res.si_robot
    tu_text, si_text = res.tu_text, res.si_text
    run, si, t = res.run, res.si, res.run.t
    fact, force = res.fact, res.force
    m, spin, m_eff, R = res.masses
    m_si, spin_si, m_eff_si, _ = res.si_masses
    x_cf, x_si_cf = res.x_closed_form, res.si_x_closed_form
    x, x_si = run.pose[:, 0], si.pose[:, 0]
    err, err_si = res.error, res.si_error
    worst, worst_si = res.worst, res.si_worst
    off_axis, printed_gap = res.off_axis, res.printed_gap
    rows = [
        [_g(tc), _g(a, 10), _g(b, 10), _e(ab), _g(c, 10), _g(d, 10), _e(cd)]
        for tc, a, b, ab, c, d, cd in res.rows
    ]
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
    rate_end, torque_end, motor_limit = res.rate_end, res.torque_end, res.motor_limit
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
        f"{formula} = {_g(x_cf[-1], 10)} mm, relative error {_e(res.end_error)}; the "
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
    size = res.robot_size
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
    return Piece(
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
            names, mass_values(tu_robot), mass_values(si_robot), strict=True
        )
    ]
    return ReportTable(
        ["quantity", "thesis units (Figs 2.10/2.11)", "`thesis` preset (SI)"],
        rows,
        caption="The two robots of the equal-torque runs (u: the thesis' unit of mass)",
    )


def _printed_piece(dt: float, dpi: int) -> Piece:
    res = printed_vs_corrected(dt)
    robot, bad, fixed, good = res.robot, res.bad, res.fixed, res.good
    t = good.t
    agree_pose, agree_vel = res.agree_pose, res.agree_velocity
    travelled, gap, dpsi = res.travelled, res.gap, res.heading_gap
    dT_bad, W_bad, err_bad = res.balance_printed
    dT_good, W_good, err_good = res.balance_corrected
    created_d9, created_d10, residual = res.created_d9, res.created_d10, res.residual
    split_err, wheel_yaw = res.split_error, res.wheel_yaw
    a33_printed, a33_corrected = res.a33_printed, res.a33_corrected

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
        "tests/dynamics/test_dynamics_printed.py: (m_G, J_Gzz, m_w, J_w22, J_w33) = "
        "(2, 3, 0.5, 0.2, "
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
        f"{_g(a33_printed, 4)} against {_g(a33_corrected, 4)} kg·m²); Δa34, Δa35 are the "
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
            "a33_printed_kg_m2": a33_printed,
            "a33_corrected_kg_m2": a33_corrected,
        },
    )
    return Piece(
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


def _voltage_piece(dt: float, dpi: int) -> Piece:
    res = voltage_drive(dt)
    robot, run = res.robot, res.run
    motor = robot.motor
    U = res.voltage
    t = run.t
    m, spin, m_eff, _ = res.masses
    cu, cv = motor.torque_constant_per_volt, motor.speed_constant
    ke, ra = motor.back_emf_constant, motor.resistance
    v_ss, tau = res.v_ss, res.time_constant
    v_cf, x_cf, i_cf = res.speed_closed_form, res.x_closed_form, res.current_closed_form
    v = res.speed
    err_v, err_x, err_i = res.speed_error, res.x_error, res.current_error
    copper, mech, e_el = res.copper, run.input_work, run.electrical_energy
    err_e, half = res.energy_error, res.half_energy
    loads, lam0, mu_needed = res.loads, res.traction_start, res.mu_needed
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
    return Piece(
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


def pieces(dt: float, dpi: int) -> list[Piece]:
    """The sections of §2.4, in page order: Figs 2.10, 2.11, (8)–(10), the voltage drive."""
    return [
        _equal_torques_piece(key="fig2_10", figure="Fig 2.10", power=0, dt=dt, dpi=dpi, first=True),
        _equal_torques_piece(
            key="fig2_11", figure="Fig 2.11", power=1, dt=dt, dpi=dpi, first=False
        ),
        _printed_piece(dt, dpi),
        _voltage_piece(dt, dpi),
    ]
