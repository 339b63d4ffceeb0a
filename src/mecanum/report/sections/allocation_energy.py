"""Demo section of thesis §2.5: the energy of the min-ΣM² allocation against other splits.

The allocations of :func:`~mecanum.studies.thesis.allocation.energy_study` side by side
(ERRATA S8): costs, copper loss and the electrical energy each draws.
"""

from __future__ import annotations

import numpy as np

from mecanum.plotting import figure_png, new_figure, plot_allocation_comparison
from mecanum.report.html import ReportTable
from mecanum.report.sections.allocation_style import _allocation_sidecar, _slug_name
from mecanum.report.sections.piece import Piece, _g
from mecanum.studies.thesis.allocation import LISSAJOUS_PERIOD, energy_study


def _energy_piece(dt: float, dpi: int) -> Piece:
    study = energy_study(dt)
    robot, traj, t = study.robot, study.trajectory, study.t
    cmp, copper_power = study.comparison, study.copper_power
    base = cmp.rows[0]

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
    pre, idle = study.row("preload"), study.row("idle-wheel")
    savings = [
        f"{_g(d, 5)} J ({_g(pct, 3)} % of its {_g(energy, 5)} J) against {name}"
        for name, d, pct, energy in study.savings
    ]
    same = list(study.same)
    z0, ra_kt2 = study.preload_torque, study.loss_factor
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
            f"{_g(study.preload_extra, 5)} J of extra copper loss over the "
            f"{_g(LISSAJOUS_PERIOD, 4)} s period, exactly (R_a/(ηNk_t)²) z₀² · 2π = "
            f"{_g(study.preload_extra_closed_form, 5)} J. "
            if pre is not None
            else ""
        )
        + (
            "The idle-wheel row is the thesis' own elimination with M4 = 0 before it imposes "
            "the energy condition: three wheels carry the load, at "
            f"{_g(study.idle_ratio, 4)}× the copper loss."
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
