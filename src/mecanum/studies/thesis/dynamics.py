"""The dynamic examples of thesis §2.4, run and checked against closed forms and the power balance.

* Figs 2.10 and 2.11 (:func:`equal_torques`): equal torques M = 1 and M = t on the robot of
  the figures in thesis units (:func:`thesis_unit_robot`, ERRATA D12) and on its SI twin,
  against x = 4M/R t^(p+2)/((p+1)(p+2) m_eff), (D10);
* the printed equations (8)–(10) against the corrected ones on an off-centre robot
  (:func:`printed_vs_corrected`, :func:`off_centre_robot`, ERRATA D9–D11), with the energy
  they create split into its D9 and D10 parts;
* the thesis robot driven by a voltage step through its motors (:func:`voltage_drive`):
  the first-order lag v = v_ss (1 − e^(−t/T)) and the energy balance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_simpson

from mecanum.dynamics.printed import PrintedThesisModel, simulate_printed
from mecanum.dynamics.traction import static_normal_loads
from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot, preset
from mecanum.simulate import DynamicRun, simulate_dynamics
from mecanum.studies.thesis import DEMO_T_END
from mecanum.studies.thesis.checks import relative_difference, relative_error, row_at

__all__ = [
    "D11_TORQUES",
    "D11_T_END",
    "DRIVE_VOLTAGE",
    "FIG_2_10_CHECK_TIMES",
    "SI_TORQUE",
    "THESIS_UNITS_NOTE",
    "EqualTorquesResult",
    "PrintedComparison",
    "VoltageDriveResult",
    "effective_mass",
    "equal_torques",
    "off_centre_robot",
    "printed_vs_corrected",
    "thesis_unit_robot",
    "voltage_drive",
]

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
#: What the numbers of the thesis-unit robot mean (ERRATA D12).
THESIS_UNITS_NOTE = (
    "thesis units (ERRATA D12): the numbers of Figs 2.10/2.11 as printed, lengths in mm, "
    "masses in the thesis' unit of mass u, inertias in u·mm², torques and energies in "
    "u·mm²/s², forces in u·mm/s²; the robot's *_m, *_kg and *_kg_m2 entries hold these "
    "numbers (mm, u, u·mm²)"
)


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
        description=THESIS_UNITS_NOTE,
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


def effective_mass(robot: RobotSpec) -> tuple[float, float, float, float]:
    """(m, 4 J_w33 / R², m + 4 J_w33 / R², R) of a symmetric four-wheel robot.

    Examples
    --------
    >>> effective_mass(thesis_unit_robot())
    (5, 0.04, 5.04, 10)
    """
    w = robot.wheels[0]
    m = robot.body.mass + sum(x.mass for x in robot.wheels)
    spin = sum(x.inertia_axle / x.radius**2 for x in robot.wheels)
    return m, spin, m + spin, w.radius


def mass_values(robot: RobotSpec) -> list[float]:
    """l, d, R, m_G, J_Gzz, m_w, J_w22, J_w33 and m + 4 J_w33/R² of a symmetric robot."""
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
        effective_mass(robot)[2],
    ]


# -- Figs 2.10, 2.11 ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class EqualTorquesResult:
    """Fig 2.10 (power 0) or 2.11 (power 1): M = M0 t^p on every wheel, from rest.

    Attributes
    ----------
    power : int
    tu_robot, si_robot : RobotSpec
        :func:`thesis_unit_robot` and the ``thesis`` preset.
    tu_text, si_text : str
        The torque of each run, in thesis units and in SI [N·m].
    run, si, printed : DynamicRun
        The thesis-unit run, its SI twin, and the printed (8)–(10) on the thesis-unit robot.
    fact : int
        (p + 1)(p + 2).
    masses, si_masses : tuple of 4 floats
        :func:`effective_mass` of each robot.
    force : float
        4/R, the drive force per unit torque [1/mm].
    x_closed_form, si_x_closed_form : ndarray, shape (N,)
        x of (D10) [mm], [m].
    error, si_error : ndarray, shape (N,)
        Relative error of x (NaN where x = 0).
    worst, si_worst : float
        Their largest values.
    end_error : float
        Relative difference of the thesis-unit x and its closed form at the end.
    off_axis : float
        max |y|, |ψ| of the thesis-unit run.
    printed_gap : float
        max |pose of the printed run − pose of the run|.
    rows : tuple of 7-tuples
        (t, x, closed form, rel. error, SI x, SI closed form, rel. error) at
        :data:`FIG_2_10_CHECK_TIMES`.
    rate_end, torque_end, motor_limit : float
        The SI run's wheel rate [rad/s] and torque [N·m] at the end, and the wheel rate
        below which the preset's motor delivers that torque at its nominal voltage [rad/s].
    robot_size : float
        The largest extent of the thesis-unit robot's wheel centres [mm].
    """

    power: int
    tu_robot: RobotSpec
    si_robot: RobotSpec
    tu_text: str
    si_text: str
    run: DynamicRun
    si: DynamicRun
    printed: object
    fact: int
    masses: tuple[float, float, float, float]
    si_masses: tuple[float, float, float, float]
    force: float
    x_closed_form: np.ndarray
    si_x_closed_form: np.ndarray
    error: np.ndarray
    si_error: np.ndarray
    worst: float
    si_worst: float
    end_error: float
    off_axis: float
    printed_gap: float
    rows: tuple[tuple[float, ...], ...]
    rate_end: float
    torque_end: float
    motor_limit: float
    robot_size: float


def equal_torques(power: int, dt: float) -> EqualTorquesResult:
    """Fig 2.10 (``power`` 0, M = 1) or Fig 2.11 (``power`` 1, M = t), thesis units and SI."""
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
    m, spin, m_eff, R = effective_mass(tu_robot)
    force = 4.0 / R  # per unit torque
    x_cf = force * t ** (power + 2) / (fact * m_eff)
    m_si, spin_si, m_eff_si, R_si = effective_mass(si_robot)
    x_si_cf = 4.0 * SI_TORQUE / R_si * t ** (power + 2) / (fact * m_eff_si)
    x, x_si = run.pose[:, 0], si.pose[:, 0]
    err, err_si = relative_error(x, x_cf), relative_error(x_si, x_si_cf)
    rows = []
    for tc in FIG_2_10_CHECK_TIMES:
        i = row_at(run, tc)
        rows.append(
            (
                tc,
                x[i],
                x_cf[i],
                relative_difference(x[i], x_cf[i]),
                x_si[i],
                x_si_cf[i],
                relative_difference(x_si[i], x_si_cf[i]),
            )
        )
    motor = si_robot.motor
    torque_end = float(si.torques[-1, 0])
    centres = np.array([(w.x, w.y) for w in tu_robot.wheels])
    return EqualTorquesResult(
        power=power,
        tu_robot=tu_robot,
        si_robot=si_robot,
        tu_text=tu_text,
        si_text=si_text,
        run=run,
        si=si,
        printed=printed,
        fact=fact,
        masses=(m, spin, m_eff, R),
        si_masses=(m_si, spin_si, m_eff_si, R_si),
        force=force,
        x_closed_form=x_cf,
        si_x_closed_form=x_si_cf,
        error=err,
        si_error=err_si,
        worst=float(np.nanmax(err)),
        si_worst=float(np.nanmax(err_si)),
        end_error=relative_difference(x[-1], x_cf[-1]),
        off_axis=float(np.abs(run.pose[:, 1:]).max()),
        printed_gap=float(np.abs(printed.pose - run.pose).max()),
        rows=tuple(rows),
        rate_end=float(si.wheel_rates[-1, 0]),
        torque_end=torque_end,
        motor_limit=(motor.torque_constant_per_volt * motor.nominal_voltage - torque_end)
        / motor.speed_constant,
        robot_size=float(np.ptp(centres, axis=0).max()),
    )


# -- the printed (8)–(10) against the corrected equations (ERRATA D9–D11) -------------------


@dataclass(frozen=True, slots=True, eq=False)
class PrintedComparison:
    """The printed equations (8)–(10) against the corrected ones on :func:`off_centre_robot`.

    Attributes
    ----------
    robot : RobotSpec
    bad, fixed : run
        :func:`~mecanum.dynamics.printed.simulate_printed` as printed and with D9, D10.
    good : DynamicRun
        :func:`~mecanum.simulate.simulate_dynamics`, the reduced form (D7).
    agree_pose, agree_velocity : float
        max |fixed − good| of the pose and the world velocity.
    travelled : float
        Length of the corrected path [m].
    gap, heading_gap : float
        Distance of the printed end point from the corrected one [m], and ψ difference
        [rad] (printed − corrected).
    balance_printed, balance_corrected : tuple of 3 floats
        (ΔT, W, |ΔT − W| / max(|ΔT|, |W|)) [J, J, 1] of each run.
    a33_printed, a33_corrected : float
        a33 of the printed and the corrected A(ψ) [kg·m²].
    created_d9, created_d10 : ndarray, shape (N,)
        The energy the printed run creates through D9, ½ Δa33 (ψ̇² − ψ̇0²), and D10,
        −∫ψ̇²(Δa34 ẋ + Δa35 ẏ) dt [J].
    residual : ndarray, shape (N,)
        ΔT − W of the printed run [J].
    split_error : float
        max |D9 + D10 parts − residual| / max |residual|.
    wheel_yaw : float
        2 m_w (l1² + l2² + d1² + d2²) [kg·m²], what D9 drops from a33.
    """

    robot: RobotSpec
    bad: object
    fixed: object
    good: DynamicRun
    agree_pose: float
    agree_velocity: float
    travelled: float
    gap: float
    heading_gap: float
    balance_printed: tuple[float, float, float]
    balance_corrected: tuple[float, float, float]
    a33_printed: float
    a33_corrected: float
    created_d9: np.ndarray
    created_d10: np.ndarray
    residual: np.ndarray
    split_error: float
    wheel_yaw: float


def _expr_torques(texts: Sequence[str]) -> list:
    return [parse_expression(t, name=f"M{i + 1}") for i, t in enumerate(texts)]


def _balance(run) -> tuple[float, float, float]:
    dT = float(run.kinetic_energy[-1] - run.kinetic_energy[0])
    W = float(run.input_work[-1])
    return dT, W, abs(dT - W) / max(abs(dT), abs(W))


def printed_vs_corrected(dt: float) -> PrintedComparison:
    """The D11 case: :data:`D11_TORQUES` for :data:`D11_T_END` s on :func:`off_centre_robot`."""
    robot = off_centre_robot()
    torques = _expr_torques(D11_TORQUES)
    bad = simulate_printed(robot, torques, t_end=D11_T_END, dt=dt, corrected=False)
    fixed = simulate_printed(robot, torques, t_end=D11_T_END, dt=dt, corrected=True)
    good = simulate_dynamics(robot, torques=torques, t_end=D11_T_END, dt=dt)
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
    p = printed_model.parameters
    return PrintedComparison(
        robot=robot,
        bad=bad,
        fixed=fixed,
        good=good,
        agree_pose=float(np.abs(fixed.pose - good.pose).max()),
        agree_velocity=float(np.abs(fixed.velocity_world - good.velocity_world).max()),
        travelled=float(np.sum(np.hypot(*np.diff(good.pose[:, :2], axis=0).T))),
        gap=float(math.hypot(*(bad.pose[-1, :2] - good.pose[-1, :2]))),
        heading_gap=float(bad.pose[-1, 2] - good.pose[-1, 2]),
        balance_printed=_balance(bad),
        balance_corrected=_balance(good),
        a33_printed=float(A_p[0, 2, 2]),
        a33_corrected=float(A_c[0, 2, 2]),
        created_d9=created_d9,
        created_d10=created_d10,
        residual=residual,
        split_error=float(np.abs(created_d9 + created_d10 - residual).max())
        / float(np.abs(residual).max()),
        wheel_yaw=2 * p.wheel_mass * (p.l1**2 + p.l2**2 + p.d1**2 + p.d2**2),
    )


# -- the voltage drive ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class VoltageDriveResult:
    """The ``thesis`` preset on :data:`DRIVE_VOLTAGE` from rest, against its closed form.

    Attributes
    ----------
    robot : RobotSpec
    run : DynamicRun
    voltage : float
        U [V] on every motor.
    masses : tuple of 4 floats
        :func:`effective_mass` (m, 4J_w33/R², m_eff, R).
    v_ss, time_constant : float
        v_ss = R C_u U / C_v [m/s] and T = m_eff R²/(4 C_v) [s].
    speed_closed_form, x_closed_form, current_closed_form : ndarray, shape (N,)
        v_ss (1 − e^(−t/T)) [m/s], v_ss (t − T(1 − e^(−t/T))) [m], (U/R_a) e^(−t/T) [A].
    speed : ndarray, shape (N,)
        The run's forward speed [m/s].
    speed_error, x_error, current_error : float
        Largest relative errors of v and x, and of the currents relative to U/R_a.
    copper : ndarray, shape (N,)
        ∫ Σ R_a I² dt [J].
    energy_error : float
        max |E − W − copper| / max |E|.
    half_energy : float
        ½ m_eff v_ss² [J].
    loads : ndarray, shape (n,)
        Static normal loads [N].
    traction_start : float
        max |λ_i| at t = 0 [N].
    mu_needed : float
        The friction coefficient the start needs.
    """

    robot: RobotSpec
    run: DynamicRun
    voltage: float
    masses: tuple[float, float, float, float]
    v_ss: float
    time_constant: float
    speed_closed_form: np.ndarray
    x_closed_form: np.ndarray
    current_closed_form: np.ndarray
    speed: np.ndarray
    speed_error: float
    x_error: float
    current_error: float
    copper: np.ndarray
    energy_error: float
    half_energy: float
    loads: np.ndarray
    traction_start: float
    mu_needed: float


def voltage_drive(dt: float) -> VoltageDriveResult:
    """:data:`DRIVE_VOLTAGE` on every motor of the ``thesis`` preset, sampled every ``dt``."""
    robot = preset("thesis")
    motor = robot.motor
    U = DRIVE_VOLTAGE
    volts = [parse_expression(f"{U!r}", name=f"U{i + 1}") for i in range(4)]
    run = simulate_dynamics(robot, voltages=volts, t_end=DEMO_T_END, dt=dt)
    t = run.t
    m, spin, m_eff, R = effective_mass(robot)
    cu, cv = motor.torque_constant_per_volt, motor.speed_constant
    ra = motor.resistance
    # m_eff v̇ = 4 (C_u U − C_v v/R)/R: v = v_ss (1 − e^(−t/T)).
    v_ss = R * cu * U / cv
    tau = m_eff * R**2 / (4 * cv)
    decay = np.exp(-t / tau)
    v_cf = v_ss * (1 - decay)
    x_cf = v_ss * (t - tau * (1 - decay))
    i_cf = U / ra * decay
    v = run.twist_body[:, 0]
    copper = cumulative_simpson(ra * np.sum(run.currents**2, axis=1), x=t, initial=0.0)
    e_el = run.electrical_energy
    loads = static_normal_loads(robot)
    lam0 = float(np.abs(run.traction[0]).max())
    return VoltageDriveResult(
        robot=robot,
        run=run,
        voltage=U,
        masses=(m, spin, m_eff, R),
        v_ss=v_ss,
        time_constant=tau,
        speed_closed_form=v_cf,
        x_closed_form=x_cf,
        current_closed_form=i_cf,
        speed=v,
        speed_error=float(np.nanmax(relative_error(v, v_cf))),
        x_error=float(np.nanmax(relative_error(run.pose[:, 0], x_cf))),
        current_error=float(np.abs(run.currents - i_cf[:, None]).max() / (U / ra)),
        copper=copper,
        energy_error=float(np.abs(e_el - run.input_work - copper).max() / np.abs(e_el).max()),
        half_energy=0.5 * m_eff * v_ss**2,
        loads=loads,
        traction_start=lam0,
        mu_needed=lam0 / float(loads.min()),
    )
