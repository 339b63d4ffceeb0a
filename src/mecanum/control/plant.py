"""The plant a follower drives: the robot's dynamics with model error, wheel slip and noise.

The follower is designed on the robot file; the plant is a second robot (:func:`perturbed`:
mass, wheel radius, motor constants off by given factors) whose wheels may slip where
traction runs out. :class:`SlipPlant` integrates the body twist ν and the wheel rates φ̇ as
separate states (``docs/theory/following.md`` (F7)–(F10)): the ground force along each
roller axis is the force the rolling constraint needs — with the slip velocity relaxed to
zero in ``relaxation`` seconds — clipped to the friction limit μ N_i (a Coulomb saturation
of the roller-axis force, the normal loads static, (D11)). Below the limit the plant is the
reduced model (D7) exactly; at the limit the wheel spins or locks against a force of μ N_i.
:class:`SensorNoise` adds seeded Gaussian noise to what the controller measures.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec

__all__ = ["ModelError", "SensorNoise", "SlipPlant", "perturbed"]


@dataclass(frozen=True, slots=True)
class ModelError:
    """Factors by which the plant differs from the robot file (1 = exact).

    Parameters
    ----------
    mass : float, default 1
        Chassis mass and yaw inertia (a payload spread like the chassis).
    wheel_radius : float, default 1
        Every wheel's rolling radius (worn or softer tyres).
    torque_constant, resistance, back_emf_constant : float, default 1
        Every motor's k_t, R_a and k_e (a warm motor: R_a up, k_t and k_e down).
    """

    mass: float = 1.0
    wheel_radius: float = 1.0
    torque_constant: float = 1.0
    resistance: float = 1.0
    back_emf_constant: float = 1.0

    def __post_init__(self) -> None:
        bad = [
            f"{f.name} = {getattr(self, f.name)!r}"
            for f in dataclasses.fields(self)
            if not (math.isfinite(getattr(self, f.name)) and getattr(self, f.name) > 0)
        ]
        if bad:
            raise ConfigError(f"model error factors must be > 0: {', '.join(bad)}")

    def as_dict(self) -> dict[str, float]:
        """JSON-ready factors."""
        return dataclasses.asdict(self)


def _motor(motor, err: ModelError):
    from mecanum.motor import MotorSpec

    if motor is None:
        return None
    return MotorSpec.from_electrical(
        resistance=motor.resistance * err.resistance,
        torque_constant=motor.torque_constant * err.torque_constant,
        back_emf_constant=motor.back_emf_constant * err.back_emf_constant,
        nominal_voltage=motor.nominal_voltage,
        gear_ratio=motor.gear_ratio,
        efficiency=motor.efficiency,
        max_current=motor.max_current,
        max_speed=motor.max_speed,
    )


def perturbed(robot: RobotSpec, error: ModelError) -> RobotSpec:
    """The robot of the plant: ``robot`` with the factors of ``error`` applied."""
    if robot.body is None:
        raise ConfigError(f"robot {robot.name!r}: a plant needs [body] (mass, inertia)")
    body = dataclasses.replace(
        robot.body, mass=robot.body.mass * error.mass, inertia=robot.body.inertia * error.mass
    )
    wheels = tuple(
        dataclasses.replace(w, radius=w.radius * error.wheel_radius, motor=_motor(w.motor, error))
        for w in robot.wheels
    )
    return dataclasses.replace(
        robot,
        name=f"{robot.name} (plant)",
        body=body,
        wheels=wheels,
        motor=_motor(robot.motor, error),
    )


@dataclass(frozen=True, slots=True)
class SensorNoise:
    """Standard deviations of the measurement noise (Gaussian, independent per sample).

    Parameters
    ----------
    pose : 3 floats, default (0.001, 0.001, 0.002)
        σ of (x [m], y [m], ψ [rad]) — a fused odometry/vision estimate.
    twist : 3 floats, default (0.01, 0.01, 0.01)
        σ of (vx [m/s], vy [m/s], ω [rad/s]) — from encoders and a gyro.
    """

    pose: tuple[float, float, float] = (0.001, 0.001, 0.002)
    twist: tuple[float, float, float] = (0.01, 0.01, 0.01)

    def __post_init__(self) -> None:
        for name in ("pose", "twist"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ConfigError(f"noise {name} must be 3 numbers >= 0, got {getattr(self, name)}")

    def measure(self, rng: np.random.Generator, pose, twist):
        """(pose, twist) with noise drawn from ``rng``."""
        return (
            np.asarray(pose) + rng.normal(0.0, self.pose),
            np.asarray(twist) + rng.normal(0.0, self.twist),
        )


class SlipPlant:
    """The robot driven by motor voltages, wheels free to slip where traction runs out.

    State y = (x, y, ψ, φ_1..φ_n, vx, vy, ω, φ̇_1..φ̇_n), shape (6 + 2n,).

    Parameters
    ----------
    robot : RobotSpec
        The plant's robot: ``[body]``, a motor and a spin inertia J_w33 > 0 on every wheel.
    friction_coefficient : float or None
        μ; default the robot file's; None there too: no slip (the constraint force is never
        clipped).
    relaxation : float, default 0.01
        T_b [s]: a slip velocity left after the wheel grips again decays as e^(−t/T_b) (F9).
    max_voltage : float, optional
        The supply: the plant clips |U_i| to it [V]; default each motor's nominal voltage.
    slip : bool, default True
        False: the wheels never slip (the constraint force is never clipped).

    Raises
    ------
    ConfigError
        Missing body, motors or spin inertias.
    """

    def __init__(
        self,
        robot: RobotSpec,
        *,
        friction_coefficient: float | None = None,
        relaxation: float = 0.01,
        max_voltage: float | None = None,
        slip: bool = True,
    ) -> None:
        from mecanum.dynamics.reduced import DynamicModel
        from mecanum.dynamics.traction import static_normal_loads
        from mecanum.motor import DriveGains

        model = DynamicModel(robot)
        spin = model.mass.spin_inertia
        if np.any(spin <= 0):
            names = [robot.wheels[i].name for i in np.flatnonzero(spin <= 0)]
            raise ConfigError(
                f"robot {robot.name!r}: wheel slip needs each wheel's spin inertia "
                f"(inertia_axle_kg_m2 > 0); {', '.join(names)} have none"
            )
        if not (math.isfinite(relaxation) and relaxation > 0):
            raise ConfigError(f"relaxation must be > 0 s, got {relaxation}")
        self.robot = robot
        self.model = model
        self.drive = DriveGains.of(robot)
        n = model.n_wheels
        self.n = n
        J = model.kinematics.jacobian
        self._J = J
        mp = model.mass
        bx, by = model.beta
        # The rigid part of the mass matrix (without the wheels' spin, which is now a state).
        self._M = np.array([[mp.mass, 0.0, bx], [0.0, mp.mass, by], [bx, by, mp.yaw_inertia]])
        self._Minv = np.linalg.inv(self._M)
        self._spin = spin
        # (F8): the constraint forces Λ (torque units) that hold ṡ = −s/T_b solve A Λ = b.
        self._A = J @ self._Minv @ J.T + np.diag(1.0 / spin)
        self._Ainv = np.linalg.inv(self._A)
        self._JMinv = J @ self._Minv
        self._m, self._beta = mp.mass, (float(bx), float(by))
        mu = robot.friction_coefficient if friction_coefficient is None else friction_coefficient
        if not slip:
            mu = None
        if mu is not None and not (math.isfinite(mu) and mu > 0):
            raise ConfigError(f"friction coefficient must be > 0, got {mu}")
        self.friction_coefficient = mu
        self.normal_loads = static_normal_loads(robot)
        lever = np.array([w.radius * abs(math.sin(w.roller_angle)) for w in robot.wheels])
        self._lever = lever
        self.traction_limit = None if mu is None else mu * self.normal_loads  # [N]
        self._limit = None if mu is None else mu * self.normal_loads * lever  # [N·m]
        self.relaxation = float(relaxation)
        motors = [robot.motor_of(i) for i in range(n)]
        self.max_voltage = (
            np.array([m.nominal_voltage for m in motors])
            if max_voltage is None
            else np.full(n, float(max_voltage))
        )
        self._scale = model.traction_scale

    def initial_state(self, pose, velocity_world=(0.0, 0.0, 0.0)) -> np.ndarray:
        """y at a pose with a world velocity, wheels gripping (φ̇ = J_B ν), angles 0."""
        from mecanum.frames import world_to_body

        nu = world_to_body(np.asarray(velocity_world, dtype=float), float(pose[2]))
        return np.concatenate([np.asarray(pose, dtype=float), np.zeros(self.n), nu, self._J @ nu])

    def _bias(self, nu) -> np.ndarray:
        """c(ν) of (D7), as :meth:`DynamicModel.bias` (inlined: the right-hand side's cost)."""
        vx, vy, w = nu
        m, (bx, by) = self._m, self._beta
        return np.array(
            [-m * w * vy - w * w * by, m * w * vx + w * w * bx, w * (by * vx - bx * vy)]
        )

    def constraint_forces(self, y, torques, bias=None) -> tuple[np.ndarray, np.ndarray]:
        """Λ (n,) [N·m] and the mask of wheels at the friction limit, (F8)–(F10)."""
        n = self.n
        nu, rates = y[3 + n : 6 + n], y[6 + n :]
        slip = self._J @ nu - rates
        if bias is None:
            bias = self._bias(nu)
        b = self._JMinv @ bias + torques / self._spin - slip / self.relaxation
        A = self._A
        sat = np.zeros(n, dtype=bool)
        lam = self._Ainv @ b
        if self._limit is None or np.all(np.abs(lam) <= self._limit):
            return lam, sat
        fixed = np.zeros(n)
        # Active set: a wheel whose force would exceed μ N_i gets exactly the limit, the
        # others are solved again with it; at most n passes (each pass fixes one more).
        for _ in range(n):
            over = ~sat & (np.abs(lam) > self._limit)
            if not np.any(over):
                break
            sat |= over
            fixed[over] = np.sign(lam[over]) * self._limit[over]
            free = ~sat
            lam = fixed.copy()
            if np.any(free):
                rhs = b[free] - A[np.ix_(free, sat)] @ fixed[sat]
                lam[free] = np.linalg.solve(A[np.ix_(free, free)], rhs)
        return lam, sat

    def clip(self, voltages) -> np.ndarray:
        """The voltages the supply can give: each clipped to ±max_voltage."""
        return np.clip(np.asarray(voltages, dtype=float), -self.max_voltage, self.max_voltage)

    def rhs(self, t: float, y: np.ndarray, voltages: np.ndarray) -> np.ndarray:
        """y' for the voltages (n,) held (already clipped)."""
        n = self.n
        psi = y[2]
        nu, rates = y[3 + n : 6 + n], y[6 + n :]
        tau = self.drive.a * voltages - self.drive.c * rates
        bias = self._bias(nu)
        lam, _ = self.constraint_forces(y, tau, bias)
        dy = np.empty_like(y)
        c, s = math.cos(psi), math.sin(psi)
        dy[0] = c * nu[0] - s * nu[1]
        dy[1] = s * nu[0] + c * nu[1]
        dy[2] = nu[2]
        dy[3 : 3 + n] = rates
        dy[3 + n : 6 + n] = self._Minv @ (self._J.T @ lam - bias)
        dy[6 + n :] = (tau - lam) / self._spin
        return dy

    def outputs(self, y: np.ndarray, voltages: np.ndarray) -> dict[str, np.ndarray]:
        """Traction λ (n,) [N], the slip mask, the slip speed (n,) [m/s] and currents [A]."""
        n = self.n
        rates = y[6 + n :]
        tau = self.drive.a * voltages - self.drive.c * rates
        lam, sat = self.constraint_forces(y, tau)
        slip = (self._J @ y[3 + n : 6 + n] - rates) * self._lever
        motors = [self.robot.motor_of(i) for i in range(n)]
        amps = np.array([m.current(v, r) for m, v, r in zip(motors, voltages, rates, strict=True)])
        return {
            "traction": lam * self._scale,
            "slipping": sat,
            "slip_speed": slip,
            "currents": amps,
        }
