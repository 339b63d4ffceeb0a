"""Feedforward gains kS, kV, kA of a wheel, derived from the robot model.

WPILib's ``SimpleMotorFeedforward`` and Road Runner's ``MotorFeedforward`` give the voltage
of a wheel's motor as U = kS sgn(v) + kV v + kA a, with v and a the wheel's surface speed
and acceleration. The DC-motor model (:mod:`mecanum.motor`) and the reduced dynamics
(:mod:`mecanum.dynamics.reduced`, (D7)) give these gains without a characterisation run
(``docs/theory/feedforward.md``):

* kV = k_e N / R: the back-EMF of the motor at surface speed v (φ̇ = v/R, motor at N φ̇);
* kA = R_a / (η N k_t) · τ_a / (R φ̈): the voltage that drives the torque τ_a the wheel
  needs to accelerate the robot, per unit surface acceleration. τ_a is the least-norm
  torque split J_B (J_Bᵀ J_B)⁻¹ M_r ν̇ (every motor alike) of the acceleration ν̇ along a
  direction; kA is given for driving forward (the gain WPILib and Road Runner use),
  sideways and turning on the spot, which differ because mass and inertia differ;
* kS = R_a τ_c / (η N k_t) from a Coulomb friction τ_c at the wheel, when one is known
  (the robot file carries none: kS is then 0, the model's own value, and a user measures
  the voltage at which a wheel starts to turn).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec
from mecanum.motor import DriveFriction

__all__ = ["FeedforwardGains", "drive_feedforward", "feedforward_gains"]


@dataclass(frozen=True, slots=True)
class FeedforwardGains:
    """The gains of every wheel, in SI: voltage per surface speed and acceleration.

    Attributes
    ----------
    kS : ndarray, shape (n,)
        [V].
    kV : ndarray, shape (n,)
        [V·s/m].
    kA : ndarray, shape (n,)
        [V·s²/m], driving forward (body +x).
    kA_strafe, kA_turn : ndarray, shape (n,)
        [V·s²/m], driving sideways (+y) and turning on the spot; NaN for a wheel that
        does not turn in that motion.
    free_speed : ndarray, shape (n,)
        Surface speed at the nominal voltage without load, U_n R / (k_e N) [m/s].
    nominal_voltage : ndarray, shape (n,)
        U_n [V].
    """

    kS: np.ndarray
    kV: np.ndarray
    kA: np.ndarray
    kA_strafe: np.ndarray
    kA_turn: np.ndarray
    free_speed: np.ndarray
    nominal_voltage: np.ndarray

    def common(self) -> dict[str, float] | None:
        """The gains as single numbers when every wheel has the same, else None."""
        out = {}
        for name in ("kS", "kV", "kA", "free_speed", "nominal_voltage"):
            values = getattr(self, name)
            if not np.allclose(values, values[0], rtol=1e-12, atol=0):
                return None
            out[name] = float(values[0])
        return out


def feedforward_gains(robot: RobotSpec, friction: DriveFriction | None = None) -> FeedforwardGains:
    """The feedforward gains of every wheel of ``robot`` (its motors, mass and inertia).

    Parameters
    ----------
    robot : RobotSpec
        Needs a motor for every wheel and ``[body]`` (kA needs the mass and inertia).
    friction : DriveFriction, optional
        Coulomb friction τ_c at each wheel [N·m], for kS (0 without).

    Returns
    -------
    FeedforwardGains

    Raises
    ------
    ConfigError
        When a wheel has no motor or the robot has no body.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> g = feedforward_gains(preset("competition"))
    >>> round(float(g.kV[0]), 4), round(float(g.kA[0]), 4)   # V·s/m, V·s²/m
    (3.1248, 0.3004)
    """
    missing = robot.wheels_without_motor()
    if missing:
        raise ConfigError(
            f"robot {robot.name!r}: feedforward gains need a motor for every "
            f"wheel; wheels {', '.join(map(str, missing))} have none"
        )
    dyn = DynamicModel(robot)
    J = dyn.kinematics.jacobian
    motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
    radius = np.array([w.radius for w in robot.wheels])
    n_ratio = np.array([m.gear_ratio for m in motors])
    eta = np.array([m.efficiency for m in motors])
    kt = np.array([m.torque_constant for m in motors])
    ra = np.array([m.resistance for m in motors])
    ke = np.array([m.back_emf_constant for m in motors])
    volts_per_torque = ra / (eta * n_ratio * kt)  # U per wheel torque [V/(N·m)]
    kv = ke * n_ratio / radius
    tau_c = 0.0 if friction is None else friction.coulomb
    ks = volts_per_torque * tau_c
    split = J @ np.linalg.pinv(J.T @ J)  # least-norm τ of J_Bᵀ τ = b

    def ka(direction) -> np.ndarray:
        nu_dot = np.asarray(direction, dtype=float)
        tau = split @ (dyn.reduced_mass @ nu_dot)
        surface = radius * (J @ nu_dot)  # R φ̈ [m/s²]
        with np.errstate(divide="ignore", invalid="ignore"):
            out = volts_per_torque * tau / surface
        return np.where(np.abs(surface) > 1e-12 * np.abs(surface).max(), out, np.nan)

    return FeedforwardGains(
        kS=ks, kV=kv, kA=ka([1.0, 0.0, 0.0]), kA_strafe=ka([0.0, 1.0, 0.0]),
        kA_turn=ka([0.0, 0.0, 1.0]),
        free_speed=np.array([m.nominal_voltage for m in motors]) / ke / n_ratio * radius,
        nominal_voltage=np.array([m.nominal_voltage for m in motors]))  # fmt: skip


def drive_feedforward(robot: RobotSpec) -> dict | None:
    """The drive's constants as the exports write them, or None when they are not one drive.

    Parameters
    ----------
    robot : RobotSpec

    Returns
    -------
    dict or None
        ``gear_ratio``, ``nominal_voltage`` [V], ``free_speed`` [m/s at the wheel surface],
        ``kS`` [V], ``kV`` [V·s/m] as single numbers and ``kA`` [V·s²/m] one per wheel (they
        differ when G is off the wheels' centre); None unless every wheel has the same motor
        and radius and the robot has a ``[body]``.
    """
    motors = {robot.motor_of(i) for i in range(robot.n_wheels)}
    radii = {w.radius for w in robot.wheels}
    if None in motors or len(motors) != 1 or len(radii) != 1 or robot.body is None:
        return None
    g = feedforward_gains(robot)
    return {
        "gear_ratio": next(iter(motors)).gear_ratio,
        "nominal_voltage": float(g.nominal_voltage[0]),
        "free_speed": float(g.free_speed[0]),
        "kS": float(g.kS[0]),
        "kV": float(g.kV[0]),
        "kA": tuple(float(a) for a in g.kA),
    }
