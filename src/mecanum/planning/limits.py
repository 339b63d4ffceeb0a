"""The drive limits of a robot as linear rows in the wheel torques, for planning, (P3)–(P6).

Every limit the planner respects bounds one wheel torque τ_i to an interval whose centre
and half-width depend only on the motion (``docs/theory/planning.md`` (P3)–(P6)):

* voltage with back-EMF, |U_i| ≤ U_max: τ_i = a_i U_i − c_i φ̇_i (:class:`mecanum.motor.DriveGains`),
  so |τ_i + c_i φ̇_i| ≤ a_i U_max;
* current, |I_i| ≤ I_max: |τ_i| ≤ η N k_t I_max;
* traction along the roller axis, |λ_i| ≤ μ N_i: λ_i = (τ_i − J_w33 φ̈_i)/(R_i sin δ_i)
  (:meth:`mecanum.dynamics.reduced.DynamicModel.traction_forces`), so
  |τ_i − J_w33 φ̈_i| ≤ μ N_i |R_i sin δ_i| with N_i the static loads (off-centre G included);
* wheel speed, |φ̇_i| ≤ ω_max, which does not involve the torques.

:class:`DriveLimits` collects these numbers once per robot from an
:class:`~mecanum.allocation.ActuatorLimits` (the allocation's own statement of the limits), with
an optional voltage margin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecanum.allocation import ActuatorLimits, ResolvedLimits
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec
from mecanum.motor import DriveGains

__all__ = ["DriveLimits"]


@dataclass(frozen=True, slots=True, eq=False)
class DriveLimits:
    """One robot's dynamics and the per-wheel limits of its drives, computed once.

    Build with :meth:`of`. Shapes (n,) for n wheels.

    Attributes
    ----------
    robot : RobotSpec
    dynamics : DynamicModel
        The reduced equations M_r ν̇ + c(ν) = J_Bᵀ τ (``docs/theory/dynamics.md`` (D7)).
    resolved : ResolvedLimits
        The limits as given (before the margin).
    voltage_gain, emf_damping : ndarray
        a_i [N·m/V] and c_i [N·m·s/rad] of τ = a U − c φ̇.
    current_gain : ndarray
        η N k_t [N·m/A] of τ = η N k_t I.
    torque_voltage : ndarray
        a_i (U_max − margin) [N·m], inf without a voltage limit.
    torque_current : ndarray
        η N k_t I_max [N·m], inf without a current limit.
    torque_traction : ndarray
        μ N_i |R_i sin δ_i| [N·m], inf without friction.
    wheel_speed : ndarray
        ω_max [rad/s], inf without a limit.
    voltage_margin : float
        [V] kept in reserve below U_max (for a feedback controller).
    """

    robot: RobotSpec
    dynamics: DynamicModel
    resolved: ResolvedLimits
    voltage_gain: np.ndarray
    emf_damping: np.ndarray
    current_gain: np.ndarray
    torque_voltage: np.ndarray
    torque_current: np.ndarray
    torque_traction: np.ndarray
    wheel_speed: np.ndarray
    voltage_margin: float

    @classmethod
    def of(
        cls, robot: RobotSpec, limits: ActuatorLimits | None = None, *, voltage_margin: float = 0.0
    ) -> DriveLimits:
        """The drive limits of ``robot``.

        Parameters
        ----------
        robot : RobotSpec
            Needs ``[body]`` and a motor for every wheel.
        limits : ActuatorLimits, optional
            Default: the motors' own voltage, current and speed limits and the robot's
            friction coefficient (``ActuatorLimits(friction_coefficient="robot")`` when the
            robot has one).
        voltage_margin : float, default 0
            [V], ≥ 0: plan within U_max − margin.

        Raises
        ------
        ConfigError
            No ``[body]``, a wheel without a motor, invalid limits, a margin that leaves no
            voltage, or no limit at all on a torque (the fastest motion would be unbounded).
        """
        if limits is None:
            mu = "robot" if robot.friction_coefficient is not None else None
            limits = ActuatorLimits(friction_coefficient=mu)
        dyn = DynamicModel(robot)
        gains = DriveGains.of(robot)
        resolved = limits.resolve(robot)
        motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
        k_i = np.array([m.efficiency * m.gear_ratio * m.torque_constant for m in motors])
        if not (np.isfinite(voltage_margin) and voltage_margin >= 0):
            raise ConfigError(f"the voltage margin must be >= 0 V, got {voltage_margin!r}")
        usable = resolved.voltage - voltage_margin
        if np.any(usable <= 0):
            raise ConfigError(
                f"the voltage margin {voltage_margin:.4g} V leaves no voltage below the limit "
                f"{float(np.min(resolved.voltage)):.4g} V"
            )
        t_volt = gains.a * usable
        t_curr = k_i * resolved.current
        if resolved.friction_coefficient is None:
            t_trac = np.full(robot.n_wheels, np.inf)
        else:
            t_trac = (
                resolved.friction_coefficient
                * resolved.normal_loads
                * np.abs(1.0 / dyn.traction_scale)
            )
        if not np.all(np.isfinite(t_volt) | np.isfinite(t_curr) | np.isfinite(t_trac)):
            raise ConfigError(
                f"robot {robot.name!r}: some wheel torque has no limit (no voltage, current or "
                "traction limit): the fastest motion is unbounded"
            )
        for a in (t_volt, t_curr, t_trac, k_i):
            a.setflags(write=False)
        return cls(
            robot=robot,
            dynamics=dyn,
            resolved=resolved,
            voltage_gain=gains.a,
            emf_damping=gains.c,
            current_gain=k_i,
            torque_voltage=t_volt,
            torque_current=t_curr,
            torque_traction=t_trac,
            wheel_speed=resolved.wheel_speed,
            voltage_margin=float(voltage_margin),
        )

    def scaled(self, factor: float) -> DriveLimits:
        """These limits with every torque bound and the wheel speed times ``factor`` ≤ 1.

        The planner's safety factor against the discretisation of the time law between grid
        points ((P12)): the result is then re-checked against the unscaled limits.
        """
        return DriveLimits(
            robot=self.robot,
            dynamics=self.dynamics,
            resolved=self.resolved,
            voltage_gain=self.voltage_gain,
            emf_damping=self.emf_damping,
            current_gain=self.current_gain,
            torque_voltage=self.torque_voltage * factor,
            torque_current=self.torque_current * factor,
            torque_traction=self.torque_traction * factor,
            wheel_speed=self.wheel_speed * factor,
            voltage_margin=self.voltage_margin,
        )

    def rows(self, tau_u, tau_x, emf_rate, spin_u, spin_x):
        """The torque limits as rows g_u u + Z z ≤ h₀ + h_x x + h_s ṡ, (P7).

        For motion along a path, τ = T_u u + T_x x + Z z with u = s̈, x = ṡ² and z the
        null-space coordinates of the torques (:mod:`mecanum.planning.topp`).

        Parameters
        ----------
        tau_u, tau_x : ndarray, shape (K, n)
            T_u and T_x [N·m per unit u or x].
        emf_rate : ndarray, shape (K, n)
            c_i φ̇_i/ṡ [N·m per unit ṡ] (the back-EMF term of the voltage rows).
        spin_u, spin_x : ndarray, shape (K, n)
            J_w33 φ̈_i per unit u and x (the traction rows).

        Returns
        -------
        wheel : ndarray of int, shape (R,)
            0-based wheel of each row.
        sign : ndarray, shape (R,)
            +1 an upper bound, −1 a lower one (multiplies τ_i).
        kind : tuple of str, length R
        gu, h0, hx, hs : ndarray, shape (K, R)
        """
        n = tau_u.shape[1]
        wheel, sign, kind, gu, h0, hx, hs = [], [], [], [], [], [], []
        K = tau_u.shape[0]
        zero = np.zeros(K)
        for i in range(n):
            entries = []
            if np.isfinite(self.torque_voltage[i]):
                entries.append(
                    ("voltage", tau_u[:, i], tau_x[:, i], emf_rate[:, i], self.torque_voltage[i])
                )
            if np.isfinite(self.torque_current[i]):
                entries.append(("current", tau_u[:, i], tau_x[:, i], zero, self.torque_current[i]))
            if np.isfinite(self.torque_traction[i]):
                entries.append(
                    (
                        "traction",
                        tau_u[:, i] - spin_u[:, i],
                        tau_x[:, i] - spin_x[:, i],
                        zero,
                        self.torque_traction[i],
                    )
                )
            for name, cu, cx, cs, half in entries:
                for sg in (1.0, -1.0):
                    wheel.append(i)
                    sign.append(sg)
                    kind.append(name)
                    gu.append(sg * cu)
                    h0.append(np.full(K, half))
                    hx.append(-sg * cx)
                    hs.append(-sg * cs)
        stack = lambda a: np.stack(a, axis=1)  # noqa: E731
        return (
            np.array(wheel),
            np.array(sign),
            tuple(kind),
            stack(gu),
            stack(h0),
            stack(hx),
            stack(hs),
        )
