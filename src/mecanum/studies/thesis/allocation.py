"""The inverse-dynamics examples of thesis §2.5: energy-optimal torques and voltages, and limits.

* 'Figure 11' and Fig 2.13 (:func:`diagonal_study`): x = y = t needs no torque (pure
  back-EMF, ERRATA S12), and two variants that need torque, against (A18);
* Figs 2.12 and 2.14 (:func:`lissajous_study`): the corrected closed form is the
  minimum-norm allocation (S4–S6), the voltage identity (S9), the closed loop and the
  time scaling at the motor's nominal voltage;
* the energy of other allocations (:func:`energy_study`, S8);
* the feasibility of the Lissajous on a 100 mm-wheel robot within the Maxon DCX 16 S's
  6 V: :mod:`mecanum.studies.thesis.feasibility`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_simpson

from mecanum.allocation import (
    ActuatorLimits,
    AllocationComparison,
    AllocationResult,
    AllocationSummary,
    ClosedLoopResult,
    TimeScalingResult,
    allocate,
    closed_loop,
    compare_allocations,
    time_scaling,
)
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot, preset
from mecanum.motor import MAXON_DCX16S
from mecanum.studies.thesis import DEMO_T_END
from mecanum.studies.thesis.dynamics import effective_mass
from mecanum.trajectory import ExpressionTrajectory, diagonal_line, thesis_lissajous

__all__ = [
    "DIAGONAL_CASES",
    "GEAR_RATIOS",
    "LISSAJOUS_PERIOD",
    "LISSAJOUS_YAW",
    "TURNING_RATE",
    "DiagonalResult",
    "EnergyResult",
    "LissajousResult",
    "closed_form_torques",
    "dcx16s_robot",
    "diagonal_study",
    "energy_study",
    "lissajous_study",
    "sample_grid",
    "voltage_formula",
]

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


def sample_grid(t_end: float, dt: float) -> np.ndarray:
    """Sample times 0 … t_end [s] at (about) dt: the grid of a section's allocation.

    Examples
    --------
    >>> sample_grid(1.0, 0.5).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    return np.linspace(0.0, t_end, max(round(t_end / dt), 4) + 1)


def closed_form_torques(robot: RobotSpec, trajectory, t: np.ndarray) -> np.ndarray:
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


def voltage_formula(robot: RobotSpec, torques: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """U = (M/(η N) + C_v N φ̇)/C_u [V] (ERRATA S9), identical motors."""
    m = robot.motor
    n = m.gear_ratio
    return (torques / (m.efficiency * n) + m.speed_constant * n * rates) / (
        m.torque_constant_per_volt
    )


# -- 'Figure 11' and Fig 2.13 ----------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class DiagonalResult:
    """x = y = t and its variants (:data:`DIAGONAL_CASES`) on the ``thesis`` preset.

    Attributes
    ----------
    robot : RobotSpec
    t : ndarray, shape (N,)
    torque, voltage : dict of str to AllocationResult
        Per case key, the min-ΣM² and the min-ΣU² allocation.
    si : AllocationResult
        x = y = t, min ΣU², on :func:`dcx16s_robot`.
    si_rate, si_voltage : float
        φ̇2 [rad/s] and U2 [V] of ``si`` at t = 0.
    max_torque : float
        max |M_i| of the uniform case [N·m] (exactly 0).
    rates_start, volts_start : ndarray, shape (4,)
        φ̇ and U (min ΣU²) of the uniform case at t = 0.
    idle_rate, idle_voltage : float
        max |φ̇|, |U| of wheels 1 and 4 of the uniform case (round-off of tan 45°).
    max_current, max_power : float
        max |I| [A], max |P_el| [W] of the uniform case.
    masses : tuple of 4 floats
        :func:`~mecanum.studies.thesis.dynamics.effective_mass`.
    amplitude, turning_error, turning_peak : float
        2 J_w33 ψ̇/R of the turning case [N·m], its largest difference from (A18), and
        its peak |M| [N·m].
    accelerating_torque, accelerating_error : float
        M2 = M3 = R m_eff/2 of the accelerating case [N·m] and its difference from (A18).
    u0, du, t_nominal : float
        U2 = U3 = u0 + du·t of the accelerating case [V, V/s], and the time it reaches the
        motor's nominal voltage [s].
    turning_peak_voltage : ndarray, shape (4,)
        Peak |U_i| of the turning case (min ΣU²) [V].
    """

    robot: RobotSpec
    t: np.ndarray
    torque: dict[str, AllocationResult]
    voltage: dict[str, AllocationResult]
    si: AllocationResult
    si_rate: float
    si_voltage: float
    max_torque: float
    rates_start: np.ndarray
    volts_start: np.ndarray
    idle_rate: float
    idle_voltage: float
    max_current: float
    max_power: float
    masses: tuple[float, float, float, float]
    amplitude: float
    turning_error: float
    turning_peak: float
    accelerating_torque: float
    accelerating_error: float
    u0: float
    du: float
    t_nominal: float
    turning_peak_voltage: np.ndarray


def diagonal_study(dt: float) -> DiagonalResult:
    """'Figure 11' and Fig 2.13: the cases of :data:`DIAGONAL_CASES` over 0–DEMO_T_END s."""
    robot = preset("thesis")
    motor = robot.motor
    t = sample_grid(DEMO_T_END, dt)
    R = robot.wheels[0].radius
    cu, ke = motor.torque_constant_per_volt, motor.back_emf_constant
    res, vres = {}, {}
    for key, _, x, y, psi in DIAGONAL_CASES:
        traj = ExpressionTrajectory(x, y, psi)
        res[key] = allocate(robot, traj, t)
        vres[key] = allocate(robot, traj, t, objective="voltage")
    uni, turn, acc = res["uniform"], res["turning"], res["accelerating"]
    si = allocate(dcx16s_robot(), diagonal_line(1.0), t, objective="voltage")
    # Closed forms of the two variants, from (A18).
    masses = effective_mass(robot)
    m_eff = masses[2]
    J = robot.wheels[0].inertia_axle
    m_acc = R * m_eff / 2  # M2 = M3 = R m_eff ẍ/2 with ẍ = ÿ = 1 m/s²
    u0, du = m_acc / cu, ke * 2 / R  # U2 = U3 = M/C_u + k_e·2t/R
    return DiagonalResult(
        robot=robot,
        t=t,
        torque=res,
        voltage=vres,
        si=si,
        si_rate=float(si.wheel_rates[0, 1]),
        si_voltage=float(si.voltages[0, 1]),
        max_torque=float(np.max(np.abs(uni.torques))),
        rates_start=uni.wheel_rates[0],
        volts_start=vres["uniform"].voltages[0],
        # J_B of 45° rollers holds 1/tan(π/4) = 1.0000000000000002: wheels 1, 4 turn at ~1e-14.
        idle_rate=float(np.max(np.abs(uni.wheel_rates[:, [0, 3]]))),
        idle_voltage=float(np.max(np.abs(vres["uniform"].voltages[:, [0, 3]]))),
        max_current=float(np.max(np.abs(uni.currents))),
        max_power=float(np.max(np.abs(uni.electrical_power))),
        masses=masses,
        # M1 = M4 = (2J ψ̇/R) cos ψ, M2 = M3 = −(2J ψ̇/R) sin ψ
        amplitude=2 * J * TURNING_RATE / R,
        turning_error=float(
            np.max(np.abs(turn.torques - closed_form_torques(robot, turn.trajectory, t)))
        ),
        turning_peak=np.max(np.abs(turn.torques)),
        accelerating_torque=m_acc,
        accelerating_error=float(
            np.max(np.abs(acc.torques - closed_form_torques(robot, acc.trajectory, t)))
        ),
        u0=u0,
        du=du,
        t_nominal=(motor.nominal_voltage - u0) / du,
        turning_peak_voltage=vres["turning"].peak_voltage,
    )


# -- Figs 2.12 and 2.14 ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class LissajousResult:
    """Figs 2.12 and 2.14: x = cos 2t, y = sin t over one period on the ``thesis`` preset.

    Attributes
    ----------
    robot : RobotSpec
    trajectory : Trajectory
    t : ndarray, shape (N,)
    torque, voltage : AllocationResult
        min ΣM² and min ΣU².
    closed_form : ndarray, shape (N, 4)
        (A18) [N·m].
    peak_torque, closed_form_error : float
        max |M| and max |M − (A18)| [N·m].
    yaw : AllocationResult
        The same path with ψ = 0.3 sin t (:data:`LISSAJOUS_YAW`), min ΣM².
    yaw_closed_form : ndarray, shape (N, 4)
    yaw_error, yaw_peak : float
        max |M − (A18)| and max |M| of ``yaw`` [N·m].
    formula : ndarray, shape (N, 4)
        The voltages of S9 from the min-ΣM² torques [V].
    voltage_error, torque_gap : float
        max |U − formula| [V], max |M(min ΣU²) − M(min ΣM²)| [N·m].
    loop_torque, loop_voltage : ClosedLoopResult
        Each allocation fed into the forward dynamics.
    bounded : AllocationResult
        min ΣU² within the motor's nominal voltage.
    scaled : TimeScalingResult
        The slow-down that makes it feasible.
    copper_per_wheel : ndarray, shape (N, 4)
        ∫ R_a I_i² dt [J].
    electrical_energy, copper_energy, work : float
        At the end of the period [J].
    infeasible : int
        Samples of ``bounded`` that miss a limit.
    peak_electrical_power : float
        max P_el [W].
    torque_peak_times, voltage_peak_times : ndarray, shape (4,)
        When each wheel's |M| (min ΣM²) and |U| (min ΣU²) peak [s].
    """

    robot: RobotSpec
    trajectory: object
    t: np.ndarray
    torque: AllocationResult
    voltage: AllocationResult
    closed_form: np.ndarray
    peak_torque: float
    closed_form_error: float
    yaw: AllocationResult
    yaw_closed_form: np.ndarray
    yaw_error: float
    yaw_peak: float
    formula: np.ndarray
    voltage_error: float
    torque_gap: float
    loop_torque: ClosedLoopResult
    loop_voltage: ClosedLoopResult
    bounded: AllocationResult
    scaled: TimeScalingResult
    copper_per_wheel: np.ndarray
    electrical_energy: float
    copper_energy: float
    work: float
    infeasible: int
    peak_electrical_power: float
    torque_peak_times: np.ndarray
    voltage_peak_times: np.ndarray


def lissajous_study(dt: float) -> LissajousResult:
    """Figs 2.12 and 2.14 over one period of :func:`~mecanum.trajectory.thesis_lissajous`."""
    robot = preset("thesis")
    motor = robot.motor
    traj = thesis_lissajous()
    t = sample_grid(LISSAJOUS_PERIOD, dt)
    res = allocate(robot, traj, t)
    vres = allocate(robot, traj, t, objective="voltage")
    closed = closed_form_torques(robot, traj, t)
    yaw = allocate(robot, ExpressionTrajectory(*LISSAJOUS_YAW), t)
    yaw_closed = closed_form_torques(robot, yaw.trajectory, t)
    formula = voltage_formula(robot, res.torques, res.wheel_rates)
    limits = ActuatorLimits()
    bounded = allocate(robot, traj, t, objective="voltage", limits=limits)
    return LissajousResult(
        robot=robot,
        trajectory=traj,
        t=t,
        torque=res,
        voltage=vres,
        closed_form=closed,
        peak_torque=float(np.max(np.abs(res.torques))),
        closed_form_error=float(np.max(np.abs(res.torques - closed))),
        yaw=yaw,
        yaw_closed_form=yaw_closed,
        yaw_error=float(np.max(np.abs(yaw.torques - yaw_closed))),
        yaw_peak=float(np.max(np.abs(yaw.torques))),
        formula=formula,
        voltage_error=float(np.max(np.abs(vres.voltages - formula))),
        torque_gap=float(np.max(np.abs(vres.torques - res.torques))),
        loop_torque=closed_loop(robot, res),
        loop_voltage=closed_loop(robot, vres),
        bounded=bounded,
        scaled=time_scaling(robot, traj, t, limits=limits, objective="voltage"),
        copper_per_wheel=cumulative_simpson(
            motor.resistance * res.currents**2, x=t, axis=0, initial=0
        ),
        electrical_energy=res.electrical_energy[-1],
        copper_energy=res.copper_energy[-1],
        work=res.input_work[-1],
        infeasible=int(np.count_nonzero(~bounded.feasibility.feasible)),
        peak_electrical_power=np.max(res.electrical_power),
        torque_peak_times=np.array([t[np.argmax(np.abs(res.torques[:, i]))] for i in range(4)]),
        voltage_peak_times=np.array([t[np.argmax(np.abs(vres.voltages[:, i]))] for i in range(4)]),
    )


# -- the energy of other allocations ----------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class EnergyResult:
    """:func:`~mecanum.allocation.compare_allocations` on the Lissajous, and the copper loss.

    Attributes
    ----------
    robot : RobotSpec
    trajectory : Trajectory
    t : ndarray, shape (N,)
    comparison : AllocationComparison
    copper_power : dict of str to ndarray, shape (N,)
        Σ R_a I_i² of each allocation [W], with I = M/(η N k_t).
    loss_factor : float
        R_a/(η N k_t)² [W/(N·m)²].
    savings : tuple of (name, ΔE [J], ΔE/E [%], E [J])
        The electrical energy min-norm saves against the preload and idle-wheel rows.
    same : tuple of str
        The rows whose copper loss equals min-norm's (to 1e-9 relative).
    preload_torque : float
        z₀ of the preload row per wheel [N·m] (0 without one).
    preload_extra, preload_extra_closed_form : float or None
        Its extra copper loss over the period, and (R_a/(ηNk_t)²) (2z₀)² · 2π [J].
    idle_ratio : float or None
        Copper loss of the idle-wheel row over min-norm's.
    """

    robot: RobotSpec
    trajectory: object
    t: np.ndarray
    comparison: AllocationComparison
    copper_power: dict[str, np.ndarray]
    loss_factor: float
    savings: tuple[tuple[str, float, float, float], ...]
    same: tuple[str, ...]
    preload_torque: float
    preload_extra: float | None
    preload_extra_closed_form: float | None
    idle_ratio: float | None

    def row(self, name: str) -> AllocationSummary | None:
        """The comparison's row ``name``, or None."""
        return {r.name: r for r in self.comparison.rows}.get(name)


def energy_study(dt: float) -> EnergyResult:
    """The allocations of :func:`~mecanum.allocation.compare_allocations` on the Lissajous."""
    robot = preset("thesis")
    motor = robot.motor
    traj = thesis_lissajous()
    t = sample_grid(LISSAJOUS_PERIOD, dt)
    cmp = compare_allocations(robot, traj, t)
    base = cmp.rows[0]
    # I = M/(η N k_t) for these motors; copper loss Σ R_a I² per sample.
    gain = motor.efficiency * motor.gear_ratio * motor.torque_constant
    copper_power = {
        r.name: np.sum(motor.resistance * (r.torques / gain) ** 2, axis=1) for r in cmp.rows
    }
    by = {r.name: r for r in cmp.rows}
    pre, idle = by.get("preload"), by.get("idle-wheel")
    savings = []
    for r in (pre, idle):
        if r is not None:
            d = r.electrical_energy - base.electrical_energy
            savings.append((r.name, d, 100 * d / r.electrical_energy, r.electrical_energy))
    same = [
        r.name
        for r in cmp.rows[1:]
        if abs(r.copper_energy - base.copper_energy) <= 1e-9 * base.copper_energy
    ]
    z0 = float(np.max(np.abs(pre.torques - base.torques))) if pre is not None else 0.0
    ra_kt2 = motor.resistance / gain**2
    return EnergyResult(
        robot=robot,
        trajectory=traj,
        t=t,
        comparison=cmp,
        copper_power=copper_power,
        loss_factor=ra_kt2,
        savings=tuple(savings),
        same=tuple(same),
        preload_torque=z0,
        preload_extra=None if pre is None else pre.copper_energy - base.copper_energy,
        preload_extra_closed_form=None
        if pre is None
        else ra_kt2 * (2 * z0) ** 2 * LISSAJOUS_PERIOD,
        idle_ratio=None if idle is None else idle.copper_energy / base.copper_energy,
    )
