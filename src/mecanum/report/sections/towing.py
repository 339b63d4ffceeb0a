"""Demo section beyond the thesis: a dynamic towing example — where does the trailer go?

The thesis leaves the trailer's dynamics as future work; :mod:`mecanum.trailer_dynamics`
supplies them (docs/theory/trailers.md §6). The thesis robot drives a prescribed circle
towing the scenario-1 trailer (conventional wheels, free joint) with the masses stated
below, in two cases: the hitch pin at the trailer's axle centre (c = 0), where the rod
cannot steer the trailer and it jams, and a drawbar (c = 0.1 m) with bearing friction,
where it settles at a steady hitch angle. For the drawbar case the section shows the swept
path (:func:`mecanum.studies.towing.swept_path`), the hitch angle, the hitch force and the
power balance of the run. The runs are computed in
:mod:`mecanum.studies.thesis.towing_example`; this module renders them.
"""

from __future__ import annotations

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.plotting import figure_png, new_figure, plot_hitch_angle, plot_swept_path
from mecanum.report.sections.piece import Piece, _deg, _e, _g
from mecanum.report.sections.trailer_inputs import (
    HALF_TRACK,
    ROD_LENGTH,
    TRAILER_WHEEL_RADIUS,
    trailer_sidecar,
)
from mecanum.studies.thesis.towing_example import (
    CIRCLE_PERIOD,
    CIRCLE_RADIUS,
    DRAWBAR,
    FRICTION,
    JAM_RTOL,
    START,
    SWEPT_FROM,
    TOWING_DT,
    TOWING_MASSES,
    TOWING_T_END,
    last_lap,
    towing_example,
    towing_trailer,
)

__all__ = [
    "CIRCLE_PERIOD",
    "CIRCLE_RADIUS",
    "DRAWBAR",
    "FRICTION",
    "SWEPT_FROM",
    "TOWING_DT",
    "TOWING_MASSES",
    "TOWING_T_END",
    "last_lap",
    "pieces",
    "towing_trailer",
]


def _towing_piece(robot: RobotSpec, dpi: int) -> Piece:
    res = towing_example(robot)
    message, t_jam, trailer, run, swept = res.message, res.jam_time, res.trailer, res.run, res.swept
    angles, gamma = res.angles, res.angles.at_trailer
    gamma_peak, gamma_end, gamma_spread = res.gamma_peak, res.gamma_end, res.gamma_spread
    radius_t, force, pull = res.trailer_radius, res.force, res.pull
    energy, balance, power_error = res.energy, res.balance, res.power_error
    k, spread_w, speed = swept.max_index, res.width_spread, res.speed
    m = TOWING_MASSES
    paragraphs = [
        "Beyond the thesis, which leaves the trailer's dynamics as future work: where does a "
        "passive trailer go when the robot drives? Kinematics cannot say — scenario 1 has 4 "
        "degrees of freedom against the robot's 3 — the masses decide "
        "(mecanum.trailer_dynamics, docs/theory/trailers.md §6).",
        f"The set-up: the thesis robot (0.88 kg) drives a prescribed circle of radius "
        f"{_g(CIRCLE_RADIUS)} m, counter-clockwise, period {_g(CIRCLE_PERIOD)} s "
        f"({_g(speed, 4)} m/s), heading along the tangent (robot_trajectory: the robot is a "
        f"motion source and the trailer follows from dynamics). It tows the scenario-1 "
        f"trailer: l = {_g(ROD_LENGTH)} m, p = {_g(HALF_TRACK)} m, R_t = "
        f"{_g(TRAILER_WHEEL_RADIUS)} m, conventional wheels, free rod–trailer joint; masses "
        f"(our choice, the thesis gives none) m_T = {_g(m['mass'])} kg, J_T = "
        f"{_g(m['inertia'])} kg·m² about T, rod m_r = {_g(m['rod_mass'])} kg with "
        f"J_r = m_r l²/12 = {_g(m['rod_inertia'], 4)} kg·m², wheel spin J_t33 = "
        f"{_g(m['wheel_inertia_axle'])} kg·m². Adaptive DOP853 at rtol 1e-12 (the c = 0 run "
        f"at {_g(JAM_RTOL)}: the jam time of 1e-10 to its 8 digits).",
        f"Hitch pin at the axle centre (c = 0; β0 = ψ0 + 0.2 rad, θ0 = ψ0): the rod pulls "
        "through the axle centre and exerts no moment about it, so it cannot steer the "
        "trailer; the trailer does not turn with the robot, the rod swings onto the axle and "
        f"the trailer jams at t = {t_jam} s. simulate_towing stops with "
        "SingularConfigurationError:",
        message,
        f"A drawbar (c = {_g(DRAWBAR)} m: the pin {_g(DRAWBAR)} m ahead of the axle) with "
        f"bearing friction b = {_g(FRICTION)} N·m·s/rad, from an aligned start (β0 = θ0 = ψ0), "
        f"for {_g(TOWING_T_END)} s (four laps): the rod now has a lever arm about the axle, "
        "and against the bearings' drag it steers the trailer in behind the robot. It "
        f"settles at the hitch angle β − θ = {_deg(gamma_end, 4)} (spread over the last lap "
        f"{_deg(gamma_spread, 2)}; on the way it overshoots to {_deg(gamma_peak, 3)}), "
        f"β − ψ = {_deg(angles.at_robot[-1], 4)}, with T on a "
        f"circle of radius {_g(radius_t, 3)} m inside the robot's {_g(CIRCLE_RADIUS)} m. "
        "Without friction nothing settles (the system is conservative, §6).",
        f"Its swept path over the last lap ({_g(SWEPT_FROM)}–{_g(TOWING_T_END)} s, settled): "
        f"{swept.describe()}. The largest width, {_g(swept.max_width, 4)} m, lies at G = "
        f"({_g(swept.centre[k, 0], 3)}, {_g(swept.centre[k, 1], 3)}) m, from "
        f"{_g(swept.right_offset[k], 3)} m (outside the turn) to {_g(swept.left_offset[k], 3)} m "
        f"(inside) across G's path; the width varies by {_g(spread_w, 2)} m around the lap "
        f"(settled, the band is a ring). The robot is {_g(swept.footprints.robot_width, 3)} m "
        f"wide and the trailer {_g(swept.footprints.trailer_width, 3)} m across its axle, "
        "which, turned to the hitch angle, sets the band.",
        f"The hitch force (robot on rod at H): up to {_g(np.max(force), 3)} N, "
        f"{_g(force[-1], 3)} N at the end, of which {_g(pull[-1], 3)} N pulls along the rod. "
        f"Power balance (T-D11), T(t) − T(0) = W − D: W(end) = {_g(run.input_work[-1], 4)} J "
        f"of robot work, D(end) = {_g(run.dissipated_energy[-1], 4)} J dissipated in the "
        f"bearings, T = {_g(run.kinetic_energy[-1], 4)} J; largest relative error "
        f"{_e(power_error)} (run.checks), constraint residual "
        f"{_e(run.checks['constraint_residual_m_s'])} m/s.",
    ]
    fig = new_figure(figsize=(14.0, 8.6), layout=None)
    fig.subplots_adjust(left=0.05, right=0.98, bottom=0.07, top=0.9, wspace=0.2, hspace=0.42)
    grid = fig.add_gridspec(3, 2, width_ratios=(1.15, 1.0))
    a_path = fig.add_subplot(grid[:, 0])
    a_gamma = fig.add_subplot(grid[0, 1])
    a_force = fig.add_subplot(grid[1, 1], sharex=a_gamma)
    a_power = fig.add_subplot(grid[2, 1], sharex=a_gamma)
    plot_swept_path(swept, ax=a_path)
    a_path.legend(loc="center", fontsize="small")
    a_path.set_title(
        f"swept path of the last lap ({_g(SWEPT_FROM)}–{_g(TOWING_T_END)} s), drawbar "
        f"c = {_g(DRAWBAR)} m",
        fontsize="medium",
    )
    plot_hitch_angle(
        run, ax=a_gamma, reference=[(gamma_end, f"settled β − θ = {_deg(gamma_end, 4)}")]
    )
    a_gamma.set_xlabel("")
    a_gamma.set_title("hitch angles", fontsize="medium")
    a_gamma.legend(loc="center right", fontsize="small")
    a_force.plot(run.t, force, color="tab:red", lw=1.6, label="|F| at the hitch")
    a_force.plot(run.t, pull, color="tab:blue", lw=1.2, ls="--", label="pull along the rod")
    a_force.set_ylabel("F [N]")
    a_force.set_title("hitch force, robot on rod", fontsize="medium")
    a_force.grid(True, lw=0.4, alpha=0.5)
    a_force.legend(loc="upper right", fontsize="small")
    a_power.plot(run.t, 1e3 * run.input_work, color="tab:blue", lw=1.6, label="W (robot work)")
    a_power.plot(
        run.t,
        1e3 * run.dissipated_energy,
        color="tab:orange",
        lw=1.6,
        ls="--",
        label="D (bearings)",
    )
    a_power.plot(run.t, 1e3 * energy, color="tab:green", lw=1.2, label="T(t) − T(0)")
    a_power.set_xlabel("t [s]")
    a_power.set_ylabel("energy [mJ]")
    a_power.set_title(
        f"power balance: |ΔT − W + D| ≤ {_e(np.max(np.abs(balance)))} J", fontsize="medium"
    )
    a_power.grid(True, lw=0.4, alpha=0.5)
    a_power.legend(loc="upper left", fontsize="small")
    fig.suptitle(
        f"Towing on a {_g(CIRCLE_RADIUS)} m circle: a drawbar (c = {_g(DRAWBAR)} m, "
        f"b = {_g(FRICTION)}) settles at β − θ = {_deg(gamma_end, 4)}; with the pin at the "
        f"axle centre (c = 0) the trailer jams at t = {t_jam} s"
    )
    cols = run.columns()
    cols["beta_minus_theta_rad"] = gamma
    cols["beta_minus_psi_rad"] = angles.at_robot
    cols["hitch_force_N"] = force
    cols["hitch_pull_N"] = pull
    if len(swept.t) == len(run.t):
        cols["swept_station_m"] = swept.station
        cols["swept_left_offset_m"] = swept.left_offset
        cols["swept_right_offset_m"] = swept.right_offset
        cols["swept_width_m"] = swept.width
    sidecar = trailer_sidecar(
        robot,
        trailer,
        "beyond the thesis: dynamic towing on a circle (docs/theory/trailers.md §6)",
        {
            "robot_trajectory": {
                "circle_radius_m": CIRCLE_RADIUS,
                "period_s": CIRCLE_PERIOD,
                "heading": "tangent",
            },
            "beta0_rad": START,
            "theta0_rad": START,
            "bearing_friction_N_m_s_rad": FRICTION,
            "t_end_s": TOWING_T_END,
            "dt_s": TOWING_DT,
        },
        solver=run.solver,
        checks=dict(run.checks),
        steady_state={"beta_minus_theta_rad": gamma_end, "trailer_circle_radius_m": radius_t},
        swept_path={
            "t_from_s": SWEPT_FROM,
            "max_width_m": swept.max_width,
            "max_width_station_m": swept.max_width_station,
            "max_width_time_s": swept.max_width_time,
            "area_m2": swept.area,
            "bin_width_m": swept.bin_width,
        },
        pin_at_axle_centre={
            "trailer_hitch_m": 0.0,
            "beta0_rad": START + 0.2,
            "theta0_rad": START,
            "rtol": JAM_RTOL,
            "message": message,
            "jam_time_s": float(t_jam),
        },
    )
    return Piece(
        key="towing",
        title="A dynamic towing example: where does the trailer go? (beyond the thesis)",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="Left: the swept path of the drawbar case — robot (blue) and trailer (green) "
        "footprints, G's circle (dotted), the band's left and right (outer) boundaries and the "
        "largest width (red), over the last, settled lap. Right: the hitch angles, the hitch "
        "force and the energy balance over the four laps.",
        csv_columns=cols,
        sidecar=sidecar,
    )


def pieces(robot: RobotSpec, dpi: int) -> list[Piece]:
    """The towing section (one piece)."""
    return [_towing_piece(robot, dpi)]
