"""Feasibility beyond thesis §2.5: the Lissajous on 100 mm wheels within the DCX 16 S's 6 V.

The robot of :func:`~mecanum.studies.thesis.allocation.dcx16s_robot` cannot follow the
thesis' Lissajous (in metres) within its motors' nominal voltage: :func:`feasibility_study`
finds the slow-down that makes it feasible, scans the gear ratios of :data:`GEAR_RATIOS`,
states the power bound no gearbox can beat, and feeds the slowed allocation of the chosen
ratio back through the forward dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecanum.allocation import (
    ActuatorLimits,
    AllocationResult,
    ClosedLoopResult,
    FeasibilityReport,
    TimeScalingResult,
    allocate,
    closed_loop,
    time_scaling,
)
from mecanum.geometry import RobotSpec, preset
from mecanum.studies.thesis.allocation import (
    GEAR_RATIOS,
    LISSAJOUS_PERIOD,
    dcx16s_robot,
    sample_grid,
)
from mecanum.studies.thesis.dynamics import effective_mass
from mecanum.trajectory import thesis_lissajous

__all__ = ["FeasibilityResult", "feasibility_study"]


# -- feasibility on the Maxon DCX 16 S ----------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class FeasibilityResult:
    """The Lissajous [m] on :func:`dcx16s_robot` within the DCX 16 S's nominal voltage.

    Attributes
    ----------
    robot : RobotSpec
    trajectory : Trajectory
    t : ndarray, shape (N,)
    u_max : float
        The limit, the motor's nominal voltage [V].
    direct : AllocationResult
        min ΣU² within ±u_max, direct drive, at the original speed.
    scaled : TimeScalingResult
        The slow-down that makes it feasible.
    scan : dict of int to TimeScalingResult
        The slow-down each gear ratio of :data:`GEAR_RATIOS` needs.
    ks : ndarray, shape (len(GEAR_RATIOS),)
        Their k.
    at_speed : list of int
        The ratios feasible at the original speed.
    best, chosen : int
        The ratio of least k, and the ratio shown (the first at speed, else ``best``).
    near : list of int
        The ratios next to ``best``.
    geared_robot : RobotSpec
    geared : AllocationResult
        The chosen ratio at the original speed.
    loop : ClosedLoopResult
        The slowed allocation of the chosen ratio, fed into the forward dynamics.
    report : FeasibilityReport
        ``direct.feasibility``.
    infeasible : int
        Its infeasible samples.
    u_start : float
        max |U_i| of ``direct`` at t = 0 [V].
    mechanical_power : ndarray, shape (N,)
        Σ M_i φ̇_i of ``direct`` [W].
    peak_power, power_cap, k_power : float
        Its peak [W], what four motors deliver at most, 4 U²/(4 R_a) [W], and the slow-down
        that bound needs, (peak/cap)^(1/3).
    masses : tuple of 4 floats
        :func:`~mecanum.studies.thesis.dynamics.effective_mass` (m, 4J/R², m_eff, R).
    torque_pi2, u_pi2 : float
        M of wheels 1 and 4 at t = π/2, R m_eff (ẍ − ÿ)/4 [N·m], and U = M/C_u [V].
    u_x_only : float
        3 kg · 4 m/s² · R/4 / C_u [V]: the x-acceleration at t = 0 alone on massless wheels.
    geared_peak, scaled_peak : float
        max |U| of ``geared`` and of the slowed direct drive [V].
    thesis_mass, thesis_k : float
        The ``thesis`` preset's mass [kg] and the slow-down it needs on the same motor.
    """

    robot: RobotSpec
    trajectory: object
    t: np.ndarray
    u_max: float
    direct: AllocationResult
    scaled: TimeScalingResult
    scan: dict[int, TimeScalingResult]
    ks: np.ndarray
    at_speed: list[int]
    best: int
    chosen: int
    near: list[int]
    geared_robot: RobotSpec
    geared: AllocationResult
    loop: ClosedLoopResult
    report: FeasibilityReport
    infeasible: int
    u_start: float
    mechanical_power: np.ndarray
    peak_power: float
    power_cap: float
    k_power: float
    masses: tuple[float, float, float, float]
    torque_pi2: float
    u_pi2: float
    u_x_only: float
    geared_peak: float
    scaled_peak: float
    thesis_mass: float
    thesis_k: float

    @property
    def geared_scaled(self) -> TimeScalingResult:
        """The slow-down of the chosen gear ratio."""
        return self.scan[self.chosen]


def feasibility_study(dt: float) -> FeasibilityResult:
    """The Lissajous [m] on :func:`dcx16s_robot` at 6 V: time scaling, gear ratios, power."""
    robot = dcx16s_robot()
    motor = robot.motor
    traj = thesis_lissajous()
    t = sample_grid(LISSAJOUS_PERIOD, dt)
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
    loop = closed_loop(geared_robot, scan[chosen].allocation)
    rep = direct.feasibility
    # The power bound: Σ M_i φ̇_i = bᵀν is fixed by the motion; a motor at |U| ≤ U_max delivers
    # at most U_max²/(4 R_a) at any speed and gear ratio (η ≤ 1 only lowers it).
    p_mech = direct.mechanical_power
    p_peak = float(np.max(p_mech))
    p_cap = robot.n_wheels * u_max**2 / (4 * motor.resistance)
    masses = effective_mass(robot)
    _, _, m_eff, R = masses
    cu = motor.torque_constant_per_volt
    thesis = preset("thesis")
    return FeasibilityResult(
        robot=robot,
        trajectory=traj,
        t=t,
        u_max=u_max,
        direct=direct,
        scaled=scaled,
        scan=scan,
        ks=ks,
        at_speed=at_speed,
        best=best,
        chosen=chosen,
        near=[n for n in (best - 1, best + 1) if n in scan],
        geared_robot=geared_robot,
        geared=geared,
        loop=loop,
        report=rep,
        infeasible=int(np.count_nonzero(~rep.feasible)),
        u_start=float(np.max(np.abs(direct.voltages[0]))),
        mechanical_power=p_mech,
        peak_power=p_peak,
        power_cap=p_cap,
        k_power=max(1.0, (p_peak / p_cap) ** (1 / 3)),
        masses=masses,
        torque_pi2=R * m_eff * 5 / 4,
        # t = π/2: ẍ = 4, ÿ = −1, at rest: M1 = R m_eff (ẍ − ÿ)/4
        u_pi2=R * m_eff * 5.0 / 4 / cu,
        u_x_only=3.0 * 4.0 * R / 4 / cu,
        geared_peak=float(np.max(geared.peak_voltage)),
        scaled_peak=np.max(scaled.allocation.peak_voltage),
        thesis_mass=effective_mass(thesis)[0],
        thesis_k=time_scaling(thesis, traj, t, limits=limits).k,
    )
