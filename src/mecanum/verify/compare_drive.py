"""The voltage-driven model of a measured run: (D7) under the logged voltages, with friction.

The right-hand side is the simulator's (:mod:`mecanum.simulate._equations`, the one of
:func:`mecanum.simulate.simulate_dynamics`), the drive law :class:`mecanum.motor.DriveGains`
and the wheel friction :class:`mecanum.motor.DriveFriction`; the integrator is
:func:`mecanum.simulate.ivp.solve` (RK4). Only the inputs are the verification's own: the
logged voltages, held from one sample to the next.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, DataFormatError, SimulationError
from mecanum.geometry import RobotSpec
from mecanum.motor import DriveFriction, DriveGains
from mecanum.simulate._equations import drive_rhs
from mecanum.simulate.ivp import RK4, solve

__all__ = ["VoltageDriveRun", "drive_gains", "drive_torques", "simulate_voltage_drive"]

#: RK4 substeps per sample interval of the voltage drive (see simulate_voltage_drive).
_SUBSTEPS = 4


def drive_gains(robot: RobotSpec, friction: DriveFriction | None = None) -> DriveGains:
    """The drive law of every wheel, τ = a U − c φ̇ − τ_f(φ̇) (:class:`DriveGains`).

    Raises
    ------
    ConfigError
        If a wheel has no motor, naming the wheels.
    """
    missing = [w.name for i, w in enumerate(robot.wheels) if robot.motor_of(i) is None]
    if missing:
        raise ConfigError(
            f"robot {robot.name!r}: the voltage drive needs a motor for every wheel; "
            f"wheels {', '.join(missing)} have none (add [motor] to the robot file)"
        )
    return DriveGains.of(robot, friction)


def drive_torques(robot: RobotSpec, voltages, rates, friction: DriveFriction | None = None):
    """Wheel torques [N·m] τ = η N (C_u U − C_v N φ̇) − τ_f(φ̇), shape (..., n).

    Parameters
    ----------
    voltages, rates : array_like, shape (..., n)
        U [V] and φ̇ [rad/s].
    friction : DriveFriction, optional
    """
    return drive_gains(robot, friction).torque(voltages, rates)


@dataclass(frozen=True, slots=True)
class VoltageDriveRun:
    """The dynamic model driven by sampled voltages (time-major arrays).

    Attributes
    ----------
    t : ndarray (N,)
    pose : ndarray (N, 3)
        (x [m], y [m], ψ [rad]).
    twist_body : ndarray (N, 3)
        (vx [m/s], vy [m/s], ω [rad/s]).
    wheel_rates, wheel_angles : ndarray (N, n)
    kinetic_energy : ndarray (N,)
        ½ νᵀ M_r ν [J].
    motor_work, friction_work : ndarray (N,)
        ∫ τ_motor·φ̇ dt and ∫ τ_f·φ̇ dt [J]; T − T0 = motor_work − friction_work.
    """

    t: np.ndarray
    pose: np.ndarray
    twist_body: np.ndarray
    wheel_rates: np.ndarray
    wheel_angles: np.ndarray
    kinetic_energy: np.ndarray
    motor_work: np.ndarray
    friction_work: np.ndarray


def simulate_voltage_drive(
    robot: RobotSpec,
    t,
    voltages,
    *,
    initial_pose=(0.0, 0.0, 0.0),
    initial_twist_body=(0.0, 0.0, 0.0),
    friction: DriveFriction | None = None,
    substeps: int = _SUBSTEPS,
) -> VoltageDriveRun:
    """Integrate the reduced dynamics (D7) under sampled motor voltages, with wheel friction.

    M_r ν̇ + c(ν) = J_Bᵀ τ,  τ = η N (C_u U − C_v N φ̇) − τ_c tanh(φ̇/ω_s) − b φ̇,  φ̇ = J_B ν.

    The voltage of sample k is held until sample k + 1 (zero-order hold, as a motor
    controller applies its command). The right-hand side therefore jumps at every
    sample, which would make an adaptive integrator restart at each one; the classical
    RK4 with ``substeps`` equal steps per interval integrates each smooth piece instead
    (error O(h⁴), checked against :func:`mecanum.simulate.simulate_dynamics` in the tests).

    Parameters
    ----------
    robot : RobotSpec
        Needs ``[body]`` and a motor for every wheel.
    t : array_like (N,)
        Sample times [s], increasing.
    voltages : array_like (N, n)
        U_i [V] at each sample.
    initial_pose : 3 floats
    initial_twist_body : 3 floats
        ν at t[0] (vx [m/s], vy [m/s], ω [rad/s]).
    friction : DriveFriction, optional
    substeps : int

    Returns
    -------
    VoltageDriveRun

    Raises
    ------
    SimulationError
        If the state becomes non-finite, with the time reached.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> t = np.linspace(0.0, 0.2, 3)
    >>> run = simulate_voltage_drive(preset("thesis"), t, np.zeros((3, 4)))
    >>> run.pose[-1].tolist()
    [0.0, 0.0, 0.0]
    """
    model = DynamicModel(robot)
    J = model.kinematics.jacobian
    gains = drive_gains(robot)
    tt = np.asarray(t, dtype=float)
    u = np.asarray(voltages, dtype=float)
    n = robot.n_wheels
    if u.shape != (tt.size, n):
        raise DataFormatError(f"voltages must have shape ({tt.size}, {n}), got {u.shape}")
    rhs = drive_rhs(model, voltage_drive=True, gains=gains, friction=friction)
    # The simulator's state: pose, φ, ν, the motors' work, (no) electrical energy, friction.
    y = np.concatenate(
        [
            np.asarray(initial_pose, float),
            np.zeros(n),
            np.asarray(initial_twist_body, float),
            [0.0, 0.0] if friction is None else [0.0, 0.0, 0.0],
        ]
    )
    out = np.empty((tt.size, y.size))
    out[0] = y
    for k in range(tt.size - 1):
        span = tt[k + 1] - tt[k]
        if span > 0:  # the voltage of sample k, held over [t_k, t_k+1]
            sol = solve(rhs, y, tt[k : k + 2], solver=RK4(span / substeps), args=(u[k],))
            y = sol.y[-1]
        if not np.all(np.isfinite(y)):
            raise SimulationError(
                f"the voltage-driven model became non-finite at t = {tt[k + 1]:.9g} s",
                t=tt[k + 1],
                state=y,
                kind="non-finite",
            )
        out[k + 1] = y
    nu = out[:, 3 + n : 6 + n]
    return VoltageDriveRun(
        t=tt,
        pose=out[:, :3],
        twist_body=nu,
        wheel_rates=nu @ J.T,
        wheel_angles=out[:, 3 : 3 + n],
        kinetic_energy=model.kinetic_energy(nu),
        motor_work=out[:, 6 + n],
        friction_work=out[:, 8 + n] if friction is not None else np.zeros(tt.size),
    )
