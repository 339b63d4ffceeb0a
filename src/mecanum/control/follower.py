"""The holonomic tracking controller: plan feedforward plus pose and twist feedback, in volts.

:class:`TrajectoryFollower` drives a robot along a planned trajectory (the contract CSV of
``mecanum plan`` or ``mecanum allocate``). Every control period it returns the motor
voltages (``docs/theory/following.md`` (F1)–(F6))::

    U = U_ff(t) + a⁻¹ [ c J_B (ν − ν_ref) + J_Bᵀ⁺ M_r (K_p e + K_d (ν_d − ν)) ]

with U_ff the plan's voltages (or, for a plan without them, the inverse dynamics of the
robot file, min-norm torques), a and c the drive law τ = a U − c φ̇ of the robot's motors
(:class:`mecanum.motor.DriveGains`), e the pose error in the body frame, ν_d the planned
velocity seen from the robot's own frame, M_r the reduced mass matrix and J_Bᵀ⁺ the
min-norm split of a body force onto the wheels. The first bracket term restores the
planned torque when the wheels turn faster or slower than planned (back-EMF): the gains
K_p, K_d then alone decide the error dynamics, ë + K_d ė + K_p e = 0 per axis for the
nominal robot. Saturation-aware: where a voltage would exceed the limit, the whole vector
is scaled by one factor, so the body force keeps its direction ((F5)).

The controller holds no model of the plant beyond the robot file.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from mecanum.control.reference import PlannedTrajectory
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec

__all__ = ["FollowerGains", "TrajectoryFollower", "scale_to_limit"]


@dataclass(frozen=True, slots=True)
class FollowerGains:
    """Feedback gains of :class:`TrajectoryFollower`, as a second-order error response.

    Parameters
    ----------
    natural_frequency : float or 3 floats, default (9, 9, 12)
        ω_n [rad/s] of the error dynamics of (x_body, y_body, ψ): K_p = ω_n².
        The defaults meet the tracking figures of ``docs/theory/following.md`` at 50 Hz
        (ω_n T = 0.18–0.24 rad per period: the hold delay costs < 7° of phase).
    damping : float, default 1.0
        ζ: K_d = 2 ζ ω_n (critically damped).
    """

    natural_frequency: float | tuple[float, float, float] = (9.0, 9.0, 12.0)
    damping: float = 1.0

    def __post_init__(self) -> None:
        wn = np.broadcast_to(np.asarray(self.natural_frequency, dtype=float), (3,))
        if not (np.all(np.isfinite(wn)) and np.all(wn >= 0)):
            raise ConfigError(f"natural_frequency must be >= 0 rad/s, got {self.natural_frequency}")
        if not (math.isfinite(self.damping) and self.damping >= 0):
            raise ConfigError(f"damping must be >= 0, got {self.damping}")

    @property
    def kp(self) -> np.ndarray:
        """K_p (3,) [1/s²]."""
        return np.broadcast_to(np.asarray(self.natural_frequency, dtype=float), (3,)) ** 2

    @property
    def kd(self) -> np.ndarray:
        """K_d (3,) [1/s]."""
        wn = np.broadcast_to(np.asarray(self.natural_frequency, dtype=float), (3,))
        return 2.0 * self.damping * wn


def scale_to_limit(voltages: np.ndarray, limit: float | np.ndarray) -> tuple[np.ndarray, float]:
    """Scale all voltages by one factor k ≤ 1 so that every |U_i| ≤ limit_i; (U k, k).

    One factor for all wheels keeps the ratios between the wheels, hence the direction of the
    body force they make (``kinematics.desaturate`` does the same for wheel rates).
    """
    ratio = float(np.max(np.abs(voltages) / limit))
    if ratio <= 1.0:
        return voltages, 1.0
    return voltages / ratio, 1.0 / ratio


class TrajectoryFollower:
    """A controller for a planned trajectory: ``command(t, pose, twist_body)`` → voltages.

    Parameters
    ----------
    robot : RobotSpec
        The robot file: geometry, ``[body]`` and a motor on every wheel.
    plan : PlannedTrajectory
    gains : FollowerGains, optional
    max_voltage : float, optional
        |U_i| ≤ this [V]; default each motor's nominal voltage.
    feedforward : {"auto", "plan", "inverse-dynamics", "none"}, default "auto"
        The plan's voltages where it has them (``auto``), or the inverse dynamics of the robot
        file, or no feedforward (feedback only).
    rate : float, default 50
        The control rate [Hz] the follower is called at. A voltage held over a period acts
        on average at its middle: the feedforward is the plan's at t + T/2 (F2).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> plan = PlannedTrajectory([0.0, 1.0], [[0, 0, 0], [0, 0, 0]], [[0, 0, 0], [0, 0, 0]])
    >>> f = TrajectoryFollower(preset("competition"), plan)
    >>> f.command(0.5, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))     # at rest on the plan: nothing
    array([0., 0., 0., 0.])
    >>> bool(f.command(0.5, (-0.01, 0.0, 0.0), (0.0, 0.0, 0.0))[0] > 0)  # behind: forward
    True
    """

    def __init__(
        self,
        robot: RobotSpec,
        plan: PlannedTrajectory,
        *,
        gains: FollowerGains | None = None,
        max_voltage: float | None = None,
        feedforward: str = "auto",
        rate: float = 50.0,
    ) -> None:
        from mecanum.dynamics.reduced import DynamicModel
        from mecanum.motor import DriveGains

        if feedforward not in ("auto", "plan", "inverse-dynamics", "none"):
            raise ConfigError(
                "feedforward must be 'auto', 'plan', 'inverse-dynamics' or 'none', got "
                f"{feedforward!r}"
            )
        if robot.body is None:
            raise ConfigError(f"robot {robot.name!r}: following needs [body] (mass, inertia)")
        missing = [robot.wheels[i].name for i in robot.wheels_without_motor()]
        if missing:
            raise ConfigError(
                f"robot {robot.name!r}: following drives motors; wheels {', '.join(missing)} "
                "have none"
            )
        if feedforward == "plan" and plan.voltages is None:
            raise ConfigError(f"{plan.source}: feedforward 'plan' needs the U{{i}}_V columns")
        if plan.voltages is not None and plan.voltages.shape[1] != robot.n_wheels:
            raise ConfigError(
                f"{plan.source}: {plan.voltages.shape[1]} voltage columns for a robot with "
                f"{robot.n_wheels} wheels"
            )
        self.robot = robot
        self.plan = plan
        self.gains = gains or FollowerGains()
        self.model = DynamicModel(robot)
        self.drive = DriveGains.of(robot)
        motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
        nominal = np.array([m.nominal_voltage for m in motors])
        if not (math.isfinite(rate) and rate > 0):
            raise ConfigError(f"rate must be > 0 Hz, got {rate}")
        self.rate = float(rate)
        if max_voltage is not None and not (math.isfinite(max_voltage) and max_voltage > 0):
            raise ConfigError(f"max_voltage must be > 0 V, got {max_voltage}")
        self.max_voltage = (
            nominal if max_voltage is None else np.full(robot.n_wheels, float(max_voltage))
        )
        self.use_plan_voltages = plan.voltages is not None and feedforward in ("auto", "plan")
        self.feedforward = feedforward
        J = self.model.kinematics.jacobian
        self._J = J
        # The min-norm split of a body force onto the wheels: τ = J_Bᵀ⁺ b solves J_Bᵀ τ = b
        # with least Σ τ² (for identical motors also least Σ U², allocation (A17)).
        self._split = np.linalg.pinv(J.T)
        #: The scale factor of the last command (1 when no voltage was at its limit).
        self.last_scale = 1.0

    @classmethod
    def from_csv(cls, robot: RobotSpec, path: str | os.PathLike, **options) -> TrajectoryFollower:
        """The follower of the plan in a contract CSV (``mecanum plan --out``); ``options``
        as the constructor's (``gains``, ``max_voltage``, ``feedforward``, ``rate``)."""
        return cls(robot, PlannedTrajectory.from_csv(path, robot.n_wheels), **options)

    def reference_twist(self, t: float):
        """The planned body twist ν_ref (3,) and its rate ν̇_ref (3,) at t, and the sample."""
        ref = self.plan.sample(t)
        psi = ref.pose[2]
        c, s = math.cos(psi), math.sin(psi)
        v, a = ref.velocity_world, ref.acceleration_world
        nu = np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]])
        w = v[2]
        nu_dot = np.array([c * a[0] + s * a[1] + w * nu[1], -s * a[0] + c * a[1] - w * nu[0], a[2]])
        return nu, nu_dot, ref

    def feedforward_voltages(self, t: float) -> np.ndarray:
        """U_ff (n,) [V] at t: the plan's, or the inverse dynamics' (F2)."""
        nu, nu_dot, ref = self.reference_twist(t)
        if self.use_plan_voltages:
            return ref.voltages
        if self.feedforward == "none":
            return np.zeros(self.robot.n_wheels)
        b = self.model.reduced_mass @ nu_dot + self.model.bias(nu)
        tau = self._split @ b
        return (tau + self.drive.c * (self._J @ nu)) / self.drive.a

    def command(self, t: float, pose, twist_body) -> np.ndarray:
        """Motor voltages (n,) [V] for the period starting at t, (F1)–(F5).

        Parameters
        ----------
        t : float
            Time [s] on the plan's clock.
        pose : 3 floats
            Measured (x [m], y [m], ψ [rad]), world frame.
        twist_body : 3 floats
            Measured (vx [m/s], vy [m/s], ω [rad/s]), body frame.
        """
        x, y, psi = (float(v) for v in pose)
        nu = np.asarray(twist_body, dtype=float)
        nu_ref, _, ref = self.reference_twist(t)
        c, s = math.cos(psi), math.sin(psi)
        dx, dy = ref.pose[0] - x, ref.pose[1] - y
        dpsi = math.remainder(ref.pose[2] - psi, 2.0 * math.pi)
        e = np.array([c * dx + s * dy, -s * dx + c * dy, dpsi])  # (F3)
        v = ref.velocity_world
        nu_d = np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]])  # (F4)
        g = self.gains
        accel = g.kp * e + g.kd * (nu_d - nu)
        u_ff = self.feedforward_voltages(t + 0.5 / self.rate)
        dtau = self._split @ (self.model.reduced_mass @ accel)
        if self.feedforward != "none":
            dtau = dtau + self.drive.c * (self._J @ (nu - nu_ref))
        volts, self.last_scale = scale_to_limit(u_ff + dtau / self.drive.a, self.max_voltage)
        return volts
