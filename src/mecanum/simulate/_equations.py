"""The right-hand side of a driven robot's reduced dynamics (D7): drive law, friction, energies.

One definition for :func:`mecanum.simulate.simulate_dynamics` (inputs as functions of
time) and the verification's voltage drive (:func:`mecanum.verify.compare.simulate_voltage_drive`,
voltages held between samples). The state is

    y = (x, y, ψ, φ_1..φ_n, vx, vy, ω, W, E[, D])

with the body twist ν = (vx, vy, ω), the drive's input work W = ∫ τ_d·φ̇ dt, the
electrical energy E = ∫ Σ U_i I_i dt (0 without motors) and, with wheel friction, its
work D = ∫ τ_f·φ̇ dt (so that T − T0 = W − D). The wheel torques are
τ = τ_d − τ_f(φ̇), τ_d the given torques or the motors' a U − c φ̇
(:class:`mecanum.motor.DriveGains`).
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.dynamics.reduced import DynamicModel
from mecanum.motor import DriveFriction, DriveGains

__all__ = ["drive_rhs", "state_size"]


def state_size(n: int, friction: DriveFriction | None) -> int:
    """Length of y for n wheels: 8 + n, one more with friction."""
    return 8 + n + (friction is not None)


def drive_rhs(
    model: DynamicModel,
    *,
    voltage_drive: bool,
    gains: DriveGains | None,
    motors=None,
    friction: DriveFriction | None = None,
):
    """y' = rhs(t, y, u) of (D7) for the inputs u (n,) at t: torques [N·m] or voltages [V].

    Parameters
    ----------
    model : DynamicModel
    voltage_drive : bool
        u are motor voltages (through ``gains``), else wheel torques.
    gains : DriveGains or None
        The drive law τ_d = a U − c φ̇; needed with ``voltage_drive``.
    motors : sequence of MotorSpec, optional
        With motors the electrical power Σ U I is integrated (E), else E stays 0.
    friction : DriveFriction, optional
        Wheel friction τ_f(φ̇), subtracted from the drive's torques; adds D to the state.
    """
    kin = model.kinematics
    n = model.n_wheels
    J = kin.jacobian
    Minv = model.reduced_mass_inv
    m_tot, (bx, by) = model.mass.mass, model.beta
    if voltage_drive:
        cu, cv = gains.a, gains.c

    def electrical_power(tau, rates):
        if motors is None:
            return 0.0
        volts = np.array(
            [m.voltage_for(tq, r) for m, tq, r in zip(motors, tau, rates, strict=True)]
        )
        amps = np.array([m.current(v, r) for m, v, r in zip(motors, volts, rates, strict=True)])
        return float(volts @ amps)

    def rhs(tt, y, u):
        psi = y[2]
        vx, vy, w = y[3 + n], y[4 + n], y[5 + n]
        rates = J @ y[3 + n : 6 + n]
        tau_d = cu * u - cv * rates if voltage_drive else u
        if friction is None:
            tau = tau_d
        else:
            f_tau = friction.torque(rates)
            tau = tau_d - f_tau
        gen = tau @ J
        c = np.array(
            [-m_tot * w * vy - w * w * by, m_tot * w * vx + w * w * bx, w * (by * vx - bx * vy)]
        )
        dy = np.empty_like(y)
        cp, sp = math.cos(psi), math.sin(psi)
        dy[0] = cp * vx - sp * vy
        dy[1] = sp * vx + cp * vy
        dy[2] = w
        dy[3 : 3 + n] = rates
        dy[3 + n : 6 + n] = Minv @ (gen - c)
        dy[6 + n] = tau_d @ rates
        dy[7 + n] = electrical_power(tau_d, rates)
        if friction is not None:
            dy[8 + n] = f_tau @ rates
        return dy

    return rhs
