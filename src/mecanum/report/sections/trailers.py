"""Demo sections of thesis §2.6: the robot towing a trailer on a rod.

* the constraint matrices (:mod:`~mecanum.report.sections.trailer_matrices`);
* scenario 1 driven into its singular configuration, the rod along the trailer axle
  (ERRATA TR3);
* Figs 2.16–2.18, scenario 2 towed from a misaligned start, against the closed form
  tan(θ/2) = tan(θ0/2) e^(−x_G/l), beside the run of the printed +l row (TR4);
* Figs 2.19–2.21, scenario 4 with wheel 6 given, against its closed form.

The thesis gives no simulation inputs (TR11): ours are in
:mod:`~mecanum.studies.thesis.trailer_inputs`, and every section states them. The runs
and their checks are computed in :mod:`mecanum.studies.thesis.trailers`; this module
renders them.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.plotting import figure_png, new_figure, plot_hitch_angle, plot_trailer_paths
from mecanum.report.sections.piece import Piece, _closed_form_marks, _deg, _e, _g, _set
from mecanum.report.sections.trailer_inputs import (
    SCENARIO_4_PHIDOT6,
    TOW_RATE,
    TOWED_THETA0,
    TR3_BETA0,
    TR3_MARGIN,
    TR3_PHIDOT5,
    TR3_T_END,
    TR3_THETA0,
    TRAILER_ROLLERS_DEG,
    TRAILER_WHEEL_RADIUS,
    run_columns,
    trailer_sidecar,
)
from mecanum.report.sections.trailer_matrices import matrices_piece
from mecanum.studies.thesis.trailers import scenario_2_run, scenario_4_run, singularity_run

__all__ = ["pieces"]


# -- scenario 1: the singular configuration (TR3) ---------------------------------------------


def _singularity_piece(robot: RobotSpec, dt: float, dpi: int) -> Piece:
    res = singularity_run(robot, dt)
    trailer, texts, known = res.trailer, list(res.texts), res.known
    message, t_star, run = res.message, res.t_star, res.run
    gamma, tau, spread = res.gamma, res.tau, res.spread
    window, slope_cos, slope_rate = res.window, res.slope_cos, res.slope_rate
    paragraphs = [
        "Thesis (§2.6 a., scenario 1: conventional trailer wheels, free joint): DOF = 4, and "
        "{1, 2, 3, 4} cannot be given ('an angular velocity other than φ̇4 should be chosen'). "
        "True, and incomplete (ERRATA TR3): every other 4-set is generically solvable, but "
        "three robot wheels with one trailer wheel are singular where the rod lies along "
        "the trailer axle — det A_U = −l p cos(β − θ) up to the robot block's constant. The "
        f"model says: {res.description}.",
        f"The run of TR3: φ̇1 = φ̇2 = φ̇3 = {TOW_RATE.replace('*', ' ')} (the thesis' scenario-2 "
        f"input; TR3 does not give the robot's rates), φ̇5 = {TR3_PHIDOT5.replace('*', ' ')} "
        f"rad/s, β0 = {TR3_BETA0:g} rad, θ0 = {TR3_THETA0:g} rad, ψ0 = 0, to "
        f"{_g(TR3_T_END)} s, adaptive DOP853 (rtol 1e-12). The robot drives straight ahead; "
        "wheel 5 drives the trailer round, θ grows, and the rod folds onto the axle. "
        "simulate_trailer stops with SingularConfigurationError:",
        message,
        f"So t* = {t_star:.8f} s. The run drawn here stops {TR3_MARGIN:g} s earlier, at "
        f"β − θ = {_deg(gamma[-1], 7)} (ψ = {_deg(run.pose[-1, 2], 3)}, β = "
        f"{_deg(run.beta[-1], 5)}, θ = {_deg(run.theta[-1], 5)}). Along it det A_U / cos(β − θ) "
        f"is constant to {_e(spread)} (relative), as the closed form says. The motion meets "
        f"the singular set at a fold (T14): over the last {_g(window, 3)} s, "
        f"cos(β − θ) ∝ (t* − t)^"
        f"{_g(slope_cos, 3)} and |β̇| ∝ (t* − t)^{_g(slope_rate, 3)} (fits; 1/2 and −1/2 in "
        f"the limit), β̇ reaching {_g(run.beta_rate[-1], 4)} rad/s at the last sample. The "
        "motion cannot be continued past t*: there the known rates no longer determine it (a "
        "fixed-step integrator without error control only steps over the fold, "
        "docs/theory/trailers.md §5).",
    ]
    fig = new_figure(figsize=(15.0, 4.8), layout=None)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.12, top=0.84, wspace=0.27)
    a_path, a_gamma, a_fold = fig.subplots(1, 3)
    plot_trailer_paths(run, ax=a_path, outline_every=float(run.t[-1]) / 3)
    plot_hitch_angle(run, ax=a_gamma, reference=[(-math.pi / 2, "β − θ = −90°: singular")])
    a_gamma.axvline(t_star, color="tab:red", lw=0.9, ls=":", label=f"t* = {t_star:.6f} s")
    a_gamma.legend(loc="lower left", fontsize="small")
    a_gamma.set_title("the rod folds onto the trailer axle", fontsize="medium")
    ok = tau > 0
    a_fold.loglog(tau[ok], np.cos(gamma[ok]), color="tab:blue", lw=1.8, label="cos(β − θ)")
    a_fold.loglog(
        tau[ok], np.abs(run.beta_rate[ok]), color="tab:red", lw=1.8, ls="--", label="|β̇| [rad/s]"
    )
    ref = np.array([TR3_MARGIN, 10.0])
    a_fold.loglog(ref, np.sqrt(ref), color="0.5", lw=0.9, ls=":", label="slopes ±1/2")
    a_fold.loglog(ref, 0.1 / np.sqrt(ref), color="0.5", lw=0.9, ls=":")
    a_fold.set_ylim(1e-3, None)
    a_fold.invert_xaxis()
    a_fold.set_xlabel("time to the singularity t* − t [s]")
    a_fold.set_ylabel("cos(β − θ) [1], |β̇| [rad/s]")
    a_fold.set_title("a fold (T14): cos(β − θ) ∝ √(t* − t)", fontsize="medium")
    a_fold.grid(True, which="both", lw=0.3, alpha=0.5)
    a_fold.legend(loc="upper left", fontsize="small")
    fig.suptitle(
        f"Scenario 1, known {_set(known)}: the run stops at t* = {t_star:.8f} s, β − θ = −90° "
        "(ERRATA TR3)"
    )
    cols = run.columns()
    cols["beta_minus_theta_rad"] = gamma
    cols["t_star_minus_t_s"] = tau
    sidecar = trailer_sidecar(
        robot,
        trailer,
        "§2.6 scenario 1, singular configuration (ERRATA TR3)",
        {
            "known_wheels": [k + 1 for k in known],
            "rates": dict(zip(("phidot1", "phidot2", "phidot3", "phidot5"), texts, strict=True)),
            "beta0_rad": TR3_BETA0,
            "theta0_rad": TR3_THETA0,
            "t_end_s": TR3_T_END,
        },
        solver=run.solver,
        singular_configuration={
            "message": message,
            "t_star_s": t_star,
            "rows_end_before_t_star_s": TR3_MARGIN,
            "det_over_cos_relative_spread": spread,
            "fold_slope_cos": slope_cos,
            "fold_slope_beta_rate": slope_rate,
        },
    )
    return Piece(
        key="trailer_singularity",
        title="Scenario 1 — the rod folds onto the trailer axle: a singular configuration "
        "(ERRATA TR3)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Left: the robot drives ahead while wheel 5 turns the trailer (robot, rod and "
        "trailer to scale). Middle: the hitch angles; β − θ reaches −90° at t*. Right: the "
        "approach on logarithmic axes, time running to the right.",
        csv_columns=cols,
        sidecar=sidecar,
    )


# -- scenario 2: Figs 2.16–2.18 and the printed +l (TR4) ---------------------------------------


def _same_view(*axes) -> None:
    """Give every axes the union of their views (equal-aspect paths side by side)."""
    xs = [a.get_xlim() for a in axes]
    ys = [a.get_ylim() for a in axes]
    for a in axes:
        a.set_aspect("equal", adjustable="box")
        a.set_xlim(min(x[0] for x in xs), max(x[1] for x in xs))
        a.set_ylim(min(y[0] for y in ys), max(y[1] for y in ys))


def _scenario_2_piece(robot: RobotSpec, dt: float, dpi: int) -> Piece:
    res = scenario_2_run(robot, dt)
    trailer, texts, run, printed = res.trailer, list(res.texts), res.run, res.printed
    t, x = run.t, run.pose[:, 0]
    x_cf, th_cf, th_pr_cf = res.x_closed_form, res.theta_closed_form, res.printed_theta_closed_form
    err_x, err_th, err_pr = res.x_error, res.theta_error, res.printed_theta_error
    xd, rates_cf, err_rates, rolling = (
        res.speed,
        res.rates_closed_form,
        res.rates_error,
        res.rolling,
    )
    Rt = TRAILER_WHEEL_RADIUS
    paragraphs = [
        "Thesis (§2.6 b., scenario 2: conventional trailer wheels, the rod fixed "
        "perpendicular to the axle): DOF = 3, 'φ1 through φ3 can still be chosen', and with "
        "φ̇1 = φ̇2 = φ̇3 = 0,5t Figs 2.16–2.18 show the robot's path, the trailer's path and "
        "the rates of wheels 5 and 6, as plots without numbers or initial conditions.",
        f"Here: the same input, φ̇1 = φ̇2 = φ̇3 = {TOW_RATE.replace('*', ' ')} rad/s, so the "
        "robot drives straight ahead, x_G = R t²/4, ψ ≡ 0 (and φ̇4 = 0.5 t); the trailer starts "
        f"misaligned, θ0 = {TOWED_THETA0:g} rad (our choice), and swings in behind. With the "
        "hitch at G the no-side-slip row gives l θ̇ = −ẋ_G sin θ, so (T13) "
        "tan(θ/2) = tan(θ0/2) e^(−x_G/l), and the rolling rows φ̇5,6 = ẋ_G (cos θ ± (p/l) "
        "sin θ)/R_t.",
        f"Checks in this run: x_G(10 s) = {_g(x[-1], 10)} m (R t²/4 = {_g(x_cf[-1], 10)} m, "
        f"largest relative error {_e(err_x)}); θ(10 s) = {_g(run.theta[-1], 6)} rad against the "
        f"closed form {_g(th_cf[-1], 6)} rad (largest relative error over the run "
        f"{_e(err_th)}); φ̇5, φ̇6 meet theirs to {_e(err_rates)} rad/s and end at "
        f"{_g(run.wheel_rates[-1, 4], 5)} and {_g(run.wheel_rates[-1, 5], 5)} rad/s, "
        f"approaching the rolling rate ẋ_G/R_t = {_g(rolling, 5)} rad/s as the trailer "
        f"aligns. The trailer centre ends at ({_g(run.trailer_centre[-1, 0], 5)}, "
        f"{_g(run.trailer_centre[-1, 1], 5)}) m.",
        "As printed (ERRATA TR4): the lateral row [−sin θ, cos θ, 0, +l] makes the trailer "
        "obey l θ̇ = +ẋ_G sin θ — the hitch pushes it away instead of towing it: "
        f"tan(θ/2) grows like e^(+x_G/l), and θ(10 s) = {_g(printed.theta[-1], 6)} rad "
        f"(closed form {_g(th_pr_cf[-1], 6)} rad, largest relative error {_e(err_pr)}) instead "
        f"of {_g(run.theta[-1], 6)} rad. Same input, same start; the printed-row run is "
        "mecanum's model with that one entry flipped to +l.",
    ]
    fig = new_figure(figsize=(13.0, 9.4), layout=None)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06, top=0.91, wspace=0.22, hspace=0.3)
    (a_path, a_pr), (a_rates, a_theta) = fig.subplots(2, 2)
    plot_trailer_paths(run, ax=a_path)
    a_path.set_title("Figs 2.16, 2.17: paths of G and T, model (−l): towed", fontsize="medium")
    plot_trailer_paths(printed, ax=a_pr)
    a_pr.set_title("the printed +l row: the trailer is pushed away", fontsize="medium")
    _same_view(a_path, a_pr)
    for k, (label, ls) in enumerate((("φ̇5 (left)", "-"), ("φ̇6 (right)", "--"))):
        a_rates.plot(t, run.wheel_rates[:, 4 + k], lw=2.0, ls=ls, label=f"{label}, model")
        a_rates.plot(
            t,
            printed.wheel_rates[:, 4 + k],
            lw=1.2,
            ls=ls,
            color="tab:red" if k == 0 else "tab:pink",
            label=f"{label}, printed +l",
        )
    _closed_form_marks(a_rates, t, rates_cf[:, 0], "φ̇5,6 = ẋ_G (cos θ ± (p/l) sin θ)/R_t")
    _closed_form_marks(a_rates, t, rates_cf[:, 1], "_φ̇6 closed form")
    a_rates.plot(t, xd / Rt, color="0.5", lw=0.9, ls=":", label="rolling rate ẋ_G/R_t")
    a_rates.set_xlabel("t [s]")
    a_rates.set_ylabel("φ̇ [rad/s]")
    a_rates.set_title("Fig 2.18: trailer wheel rates", fontsize="medium")
    a_rates.grid(True, lw=0.4, alpha=0.5)
    a_rates.legend(loc="upper left", fontsize="small")
    plot_hitch_angle(run, ax=a_theta, degrees=False, label_prefix="model −l: ", color="tab:blue")
    plot_hitch_angle(
        printed, ax=a_theta, degrees=False, label_prefix="printed +l: ", color="tab:red"
    )
    _closed_form_marks(a_theta, t, th_cf, "tan(θ/2) = tan(θ0/2) e^(−x_G/l)")
    _closed_form_marks(a_theta, t, th_pr_cf, "tan(θ/2) = tan(θ0/2) e^(+x_G/l)")
    a_theta.set_ylabel("θ − ψ = θ [rad] (ψ ≡ 0)")
    a_theta.set_title("the trailer heading: towed in, or pushed away (TR4)", fontsize="medium")
    a_theta.legend(loc="upper left", fontsize="small")
    fig.suptitle(
        f"Figs 2.16–2.18, scenario 2: φ̇1 = φ̇2 = φ̇3 = 0.5 t, θ0 = {TOWED_THETA0:g} rad — the "
        "model beside the printed lateral row"
    )
    cols = run.columns()
    cols["x_closed_form_m"] = x_cf
    cols["theta_closed_form_rad"] = th_cf
    cols.update(
        run_columns(printed, "printed_", ("x_m", "phidot5", "phidot6", "theta", "xT", "yT"))
    )
    cols["printed_theta_closed_form_rad"] = th_pr_cf
    sidecar = trailer_sidecar(
        robot,
        trailer,
        "Figs 2.16-2.18 (§2.6 scenario 2) and ERRATA TR4",
        {
            "known_wheels": [1, 2, 3],
            "rates": dict(zip(("phidot1", "phidot2", "phidot3"), texts, strict=True)),
            "theta0_rad": TOWED_THETA0,
        },
        solver=run.solver,
        printed_solver=printed.solver,
        runs={
            "": "the model: the no-side-slip row [-sin θ, cos θ, 0, -l]",
            "printed_": "the same with the row as printed, [-sin θ, cos θ, 0, +l] (TR4)",
        },
        closed_forms={
            "x_closed_form_m": "R*t**2/4",
            "theta_closed_form_rad": "2*atan(tan(theta0/2)*exp(-x/l))",
            "printed_theta_closed_form_rad": "2*atan(tan(theta0/2)*exp(+x/l))",
        },
        checks={
            "theta_relative_error": err_th,
            "printed_theta_relative_error": err_pr,
            "theta_end_rad": float(run.theta[-1]),
            "printed_theta_end_rad": float(printed.theta[-1]),
        },
    )
    return Piece(
        key="fig2_16",
        title="Figs 2.16–2.18 — scenario 2: conventional trailer, fixed joint, towed in from a "
        "misaligned start; the printed +l row pushes it away (ERRATA TR4)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Top: the paths of G (robot) and T (trailer) with the robot, the rod and the "
        "trailer drawn to scale every 2.5 s — the model, and the printed lateral row. Bottom: "
        "the trailer wheel rates (Fig 2.18) and the trailer heading with the closed forms "
        "(circles).",
        csv_columns=cols,
        sidecar=sidecar,
    )


# -- scenario 4: Figs 2.19–2.21 ----------------------------------------------------------------


def _scenario_4_piece(robot: RobotSpec, dt: float, dpi: int) -> Piece:
    res = scenario_4_run(robot, dt)
    trailer, texts, known, run = res.trailer, list(res.texts), res.known, res.run
    t = run.t
    a, k6, th_cf, th_inf, err_th = (
        res.a,
        res.k6,
        res.theta_closed_form,
        res.theta_inf,
        res.theta_error,
    )
    r4, r5, err_4, err_5 = res.rate4, res.rate5, res.rate4_error, res.rate5_error
    rolling = res.rolling
    paragraphs = [
        "Thesis (§2.6 b., scenario 4: Mecanum trailer wheels, fixed joint): DOF = 4; with "
        "φ̇1, φ̇2, φ̇3 and φ̇6 given, Figs 2.19–2.21 show the robot's path, the trailer's path "
        "and φ̇4, without the inputs (ERRATA TR11).",
        f"Here: φ̇1 = φ̇2 = φ̇3 = {TOW_RATE.replace('*', ' ')} rad/s as in scenario 2, and "
        f"φ̇6 = {SCENARIO_4_PHIDOT6.replace('*', ' ')} rad/s (our choice), trailer rollers "
        f"({TRAILER_ROLLERS_DEG[0]:g}°, {TRAILER_ROLLERS_DEG[1]:g}°), starting aligned, θ0 = 0. "
        f"A wheel 6 rolling behind the robot would turn at (R/R_t)·0.5 t = {_g(rolling, 4)} t "
        "rad/s; held slower, it turns the trailer, which then crabs on its rollers. The robot's "
        "rows do not involve the trailer, so the robot drives straight ahead as before.",
        "Closed form: with ψ ≡ 0 and ẋ_G ∝ t ∝ φ̇6, row 6 is autonomous in s = x_G, "
        "dθ/ds = (a − sin(θ + δ6))/k6 with a = 2c R_t sin δ6 / R = "
        f"{_g(a, 6)} (φ̇6 = c t) and k6 = l cos δ6 + p sin δ6 = {_g(k6, 6)} m: θ approaches "
        f"the crab angle θ∞ = asin a − δ6 = {_g(th_inf, 6)} rad ({_deg(th_inf, 4)}), and "
        "(w − w1)/(w − w2) = (w0 − w1)/(w0 − w2) e^(√(1 − a²) x_G/k6) with w = tan((θ + δ6)/2), "
        "w1,2 = (1 ± √(1 − a²))/a.",
        f"Checks in this run: θ(10 s) = {_g(run.theta[-1], 6)} rad, closed form "
        f"{_g(th_cf[-1], 6)} rad (largest difference over the run {_e(err_th)} rad); φ̇5 "
        f"follows from row 5, R_t sin δ5 φ̇5 = ẋ_G sin(θ + δ5) + θ̇ (l cos δ5 − p sin δ5), to "
        f"{_e(err_5)} rad/s and ends at {_g(run.wheel_rates[-1, 4], 5)} rad/s. Fig 2.21: "
        "φ̇4 does not depend on the trailer at all — the robot's four rows fix it, "
        f"φ̇4 = φ̇1 + φ̇2 − φ̇3 = 0.5 t (to {_e(err_4)} rad/s), whatever φ̇6 is.",
    ]
    fig = new_figure(figsize=(13.0, 9.0), layout=None)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06, top=0.91, wspace=0.22, hspace=0.3)
    (a_path, a_theta), (a_4, a_56) = fig.subplots(2, 2)
    plot_trailer_paths(run, ax=a_path)
    a_path.set_title("Figs 2.19, 2.20: paths of G and T", fontsize="medium")
    plot_hitch_angle(
        run, ax=a_theta, degrees=False, reference=[(th_inf, f"crab angle θ∞ = {_g(th_inf, 4)} rad")]
    )
    _closed_form_marks(a_theta, t, th_cf, "closed form (row 6 in s = x_G)")
    a_theta.set_ylabel("θ − ψ = θ [rad] (ψ ≡ 0)")
    a_theta.set_title("the trailer turns to its crab angle", fontsize="medium")
    a_theta.legend(loc="lower right", fontsize="small")
    a_4.plot(t, run.wheel_rates[:, 3], color="tab:blue", lw=1.8, label="φ̇4 (rear_right)")
    _closed_form_marks(a_4, t, r4, "φ̇1 + φ̇2 − φ̇3")
    a_4.set_xlabel("t [s]")
    a_4.set_ylabel("φ̇4 [rad/s]")
    a_4.set_title("Fig 2.21: φ̇4, fixed by the robot's rows alone", fontsize="medium")
    a_4.grid(True, lw=0.4, alpha=0.5)
    a_4.legend(loc="upper left", fontsize="small")
    a_56.plot(t, run.wheel_rates[:, 4], color="tab:purple", lw=1.8, label="φ̇5 (left)")
    _closed_form_marks(a_56, t, r5, "from row 5")
    a_56.plot(
        t, run.wheel_rates[:, 5], color="tab:green", lw=1.8, ls="--", label="φ̇6 (right, given)"
    )
    a_56.plot(t, rolling * t, color="0.5", lw=0.9, ls=":", label="rolling rate (R/R_t)·0.5 t")
    a_56.set_xlabel("t [s]")
    a_56.set_ylabel("φ̇ [rad/s]")
    a_56.set_title("trailer wheel rates", fontsize="medium")
    a_56.grid(True, lw=0.4, alpha=0.5)
    a_56.legend(loc="upper left", fontsize="small")
    fig.suptitle(
        f"Figs 2.19–2.21, scenario 4: φ̇1 = φ̇2 = φ̇3 = 0.5 t, φ̇6 = "
        f"{SCENARIO_4_PHIDOT6.replace('*', ' ')}, Mecanum trailer (45°, −45°), fixed joint"
    )
    cols = run.columns()
    cols["theta_closed_form_rad"] = th_cf
    sidecar = trailer_sidecar(
        robot,
        trailer,
        "Figs 2.19-2.21 (§2.6 scenario 4)",
        {
            "known_wheels": [k + 1 for k in known],
            "rates": dict(zip(("phidot1", "phidot2", "phidot3", "phidot6"), texts, strict=True)),
            "theta0_rad": 0.0,
        },
        solver=run.solver,
        closed_forms={
            "theta_closed_form_rad": "(w - w1)/(w - w2) = (w0 - w1)/(w0 - w2)*exp(sqrt(1 - a**2)"
            "*x/k6), w = tan((theta + delta6)/2), w1,2 = (1 +- sqrt(1 - a**2))/a",
            "a": a,
            "k6_m": k6,
            "theta_inf_rad": th_inf,
        },
        checks={"theta_max_abs_diff_rad": err_th, "phidot4_max_abs_diff": err_4},
    )
    return Piece(
        key="fig2_19",
        title="Figs 2.19–2.21 — scenario 4: Mecanum trailer, fixed joint, wheel 6 given",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Top: the paths of G and T with robot, rod and trailer (rollers in orange) to "
        "scale every 2.5 s, and the trailer heading against its closed form. Bottom: φ̇4 "
        "(Fig 2.21) against the robot's compatibility relation, and the trailer wheel rates.",
        csv_columns=cols,
        sidecar=sidecar,
    )


def pieces(robot: RobotSpec, dt: float, dpi: int) -> list[Piece]:
    """The sections of §2.6, in page order: matrices, scenario 1 (TR3), Figs 2.16–2.21."""
    return [
        matrices_piece(robot, dpi),
        _singularity_piece(robot, dt, dpi),
        _scenario_2_piece(robot, dt, dpi),
        _scenario_4_piece(robot, dt, dpi),
    ]
