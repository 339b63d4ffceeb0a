"""Inverse dynamics and energy-optimal actuation of the wheels, within real motor limits.

A trajectory (x, y, ψ)(t) fixes the body twist ν and its rate ν̇ at every instant,
and through the reduced equations of motion ``M_r ν̇ + c(ν) = J_Bᵀ τ``
(``docs/theory/dynamics.md`` (D7)) the generalized force b = M_r ν̇ + c(ν) the wheels
must supply. With more than three wheels the torques τ are not unique: any step
along null(J_Bᵀ) — the robot's wheels pushing against each other — leaves the motion
unchanged. This module picks the allocation that minimises a cost, as thesis §2.5
does, and goes beyond it:

* **objectives** (``docs/theory/allocation.md`` (A4)–(A8)): ``"torque"`` min Σ τ²
  (the thesis' min Σ M², ``ERRATA.md`` S6), ``"voltage"`` min Σ U² (S9), ``"power"`` min
  electrical power Σ U I. For identical motors all three give the same torques (S8, S9);
  for different motors per wheel each is solved as the weighted least-norm problem it is;
* **limits** (A10)–(A13): per-motor voltage, current, wheel speed and the traction
  (no-slip) limit. Voltage, current and traction bound each τ_i to an interval, so the
  bounded allocation is a small convex QP per sample; where no allocation meets the
  limits the least-violating one is returned and the sample marked infeasible
  (:class:`FeasibilityReport`);
* **time scaling** (A14): the smallest uniform slow-down that makes a trajectory feasible;
* **comparison** with other allocations that meet the same dynamics
  (:func:`compare_allocations`);
* **closed loop** (A15): the allocated inputs fed back through
  :func:`mecanum.simulate.simulate_dynamics`.

Shapes: time series are time-major, ``(N,)``, ``(N, 3)`` or ``(N, n)`` for N samples and
n wheels. Frames, signs and units are those of ``docs/conventions.md``: pose and
``velocity_world`` in the world frame, ``twist_body`` (vx, vy, ω) in the body frame,
torques positive driving a wheel forward, SI throughout.

Examples
--------
>>> import numpy as np
>>> from mecanum.geometry import preset
>>> from mecanum.trajectory import thesis_lissajous
>>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 5))
>>> res.torques.shape, res.voltages.shape
((5, 4), (5, 4))
>>> bool(np.allclose(res.torques @ res.model.dynamics.kinematics.jacobian,
...                  res.generalized_forces, rtol=1e-12, atol=1e-15))
True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mecanum._columns import motion_columns
from mecanum.dynamics.reduced import DynamicModel
from mecanum.dynamics.traction import TractionReport, check_traction, static_normal_loads
from mecanum.errors import (
    ComputationError,
    ConfigError,
    DomainError,
    ShapeError,
    SingularConfigurationError,
)
from mecanum.frames import world_to_body
from mecanum.geometry import RobotSpec
from mecanum.motor import MotorSpec
from mecanum.trajectory import Trajectory

__all__ = [
    "FEASIBLE_RTOL",
    "OBJECTIVES",
    "ActuatorLimits",
    "AllocationComparison",
    "AllocationModel",
    "AllocationResult",
    "AllocationSummary",
    "ClosedLoopResult",
    "FeasibilityReport",
    "InverseDynamicsResult",
    "LimitViolation",
    "ResolvedLimits",
    "SampleAllocation",
    "TimeScaledTrajectory",
    "TimeScalingResult",
    "allocate",
    "closed_loop",
    "compare_allocations",
    "inverse_dynamics",
    "time_scaling",
]

#: The allocation objectives: min Σ τ², min Σ U², min Σ U I ((A4), (A6), (A8)).
OBJECTIVES = ("torque", "voltage", "power")
#: A sample meets a limit when it exceeds it by at most this fraction of the limit. The
#: bounded QP lands on an active bound to round-off (~1e-15 relative); 1e-9 leaves a wide
#: margin for it and is far below any physical significance.
FEASIBLE_RTOL = 1e-9
#: Least-violating samples: the bounds are widened by this fraction of the least violation
#: before the final QP, so that its feasible set has an interior (A13).
_RELAX = 1e-6
#: Limit kinds that bound the torque of a wheel, in the order of the QP's rows (A11).
_TORQUE_LIMITS = ("voltage", "current", "traction")
_UNITS = {"voltage": "V", "current": "A", "wheel_speed": "rad/s", "traction": "N"}
_QUANTITY = {"voltage": "|U|", "current": "|I|", "wheel_speed": "|φ̇|", "traction": "|λ|"}


# --------------------------------------------------------------------------------------
# sampling the trajectory: (A1)–(A3)


def _sample_times(t: Any) -> np.ndarray:
    times = np.asarray(t, dtype=float)
    if times.ndim == 0:
        times = times.reshape(1)
    if times.ndim != 1 or times.size == 0:
        raise ShapeError(f"t must be a non-empty 1-D array of times, got shape {times.shape}")
    if not np.all(np.isfinite(times)):
        bad = times[~np.isfinite(times)][0]
        raise DomainError(f"t must be finite, got t = {float(bad)} s")
    steps = np.diff(times)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        raise DomainError(
            f"t must be strictly increasing: t[{i}] = {float(times[i])!r} s follows "
            f"t[{i - 1}] = {float(times[i - 1])!r} s"
        )
    return times


@dataclass(frozen=True, slots=True)
class _Motion:
    """The trajectory at the sample times, world and body frame."""

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    acceleration_world: np.ndarray
    twist_body: np.ndarray
    twist_body_dot: np.ndarray


def _body_motion(trajectory: Trajectory, times: np.ndarray) -> _Motion:
    """(A1), (A2): body twist and its rate from the world-frame derivatives of the pose."""
    if not isinstance(trajectory, Trajectory):
        raise ConfigError(
            f"trajectory must be a mecanum.trajectory.Trajectory, got {type(trajectory).__name__}"
        )
    pose = trajectory.pose(times)
    vel = trajectory.velocity(times)
    acc = trajectory.acceleration(times)
    for what, arr in (("pose", pose), ("velocity", vel), ("acceleration", acc)):
        bad = ~np.all(np.isfinite(arr), axis=-1)
        if np.any(bad):
            raise DomainError(
                f"the trajectory's {what} is not finite at t = {float(times[np.argmax(bad)])!r} s: "
                "inverse dynamics needs a trajectory twice differentiable at every sample"
            )
    psi = pose[:, 2]
    nu = world_to_body(vel, psi)
    nu_dot = world_to_body(acc, psi)
    # (A2): (ẍ, ÿ) = R(ψ)(v̇ + ω E v) with E v = (−vy, vx), so v̇ = Rᵀ a − ω E v.
    omega = nu[:, 2]
    nu_dot[:, 0] += omega * nu[:, 1]
    nu_dot[:, 1] -= omega * nu[:, 0]
    return _Motion(
        t=times,
        pose=pose,
        velocity_world=vel,
        acceleration_world=acc,
        twist_body=nu,
        twist_body_dot=nu_dot,
    )


# --------------------------------------------------------------------------------------
# limits


_FROM_MOTOR = "motor"


@dataclass(frozen=True, slots=True, kw_only=True)
class ActuatorLimits:
    """Limits each wheel's drive must respect, (A10).

    Each field is a number (every wheel), a sequence of n numbers (wheel i = entry i), None
    (no limit) or ``"motor"`` (the wheel's motor's own value: its ``nominal_voltage``,
    ``max_current``, and ``max_speed`` / ``gear_ratio`` — no limit where the motor gives none).

    Parameters
    ----------
    voltage : default "motor"
        U_max, |U_i| ≤ U_max [V]: by default the nominal voltage of each wheel's motor.
    current : default "motor"
        I_max, |I_i| ≤ I_max [A] (through the motor: |τ_i| ≤ η N k_t I_max).
    wheel_speed : default "motor"
        ω_max, |φ̇_i| ≤ ω_max [rad/s] of the wheel (the motor's ``max_speed`` divided by
        the gear ratio). It does not depend on the torques: it is checked, not allocated.
    friction_coefficient : float, "robot" or None, default None
        μ: keep every traction force within the friction limit, |λ_i| ≤ μ N_i (N_i the
        static normal load, ``docs/theory/dynamics.md`` (D11)); ``"robot"`` takes the robot's
        ``friction_coefficient``.

    Raises
    ------
    ConfigError
        Listing every invalid value (a limit must be > 0).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> lim = ActuatorLimits(current=0.5).resolve(preset("thesis"))
    >>> lim.voltage.tolist(), lim.current.tolist(), lim.wheel_speed.tolist()
    ([6.0, 6.0, 6.0, 6.0], [0.5, 0.5, 0.5, 0.5], [inf, inf, inf, inf])
    """

    voltage: float | Sequence[float] | str | None = _FROM_MOTOR
    current: float | Sequence[float] | str | None = _FROM_MOTOR
    wheel_speed: float | Sequence[float] | str | None = _FROM_MOTOR
    friction_coefficient: float | str | None = None

    def __post_init__(self) -> None:
        problems: list[str] = []
        for key in ("voltage", "current", "wheel_speed"):
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, str):
                if value != _FROM_MOTOR:
                    problems.append(
                        f"limits: {key} must be a number, n numbers, None or 'motor', got {value!r}"
                    )
                continue
            values = np.atleast_1d(np.asarray(value, dtype=float))
            if values.ndim != 1 or not np.all(np.isfinite(values)) or np.any(values <= 0):
                problems.append(f"limits: {key} must be > 0 and finite, got {value!r}")
            if np.ndim(value) > 0:  # sequences and arrays are kept as tuples: hashable
                object.__setattr__(self, key, tuple(float(v) for v in values))
        mu = self.friction_coefficient
        if (
            mu is not None
            and mu != "robot"
            and (isinstance(mu, str) or not math.isfinite(mu) or not mu > 0)
        ):
            problems.append(
                f"limits: friction_coefficient must be > 0, 'robot' or None, got {mu!r}"
            )
        if problems:
            raise ConfigError(problems=problems)

    def resolve(self, robot: RobotSpec) -> ResolvedLimits:
        """The limits of every wheel of ``robot`` as arrays, inf where there is none.

        Raises
        ------
        ConfigError
            A sequence of the wrong length; a voltage or current limit on a wheel without a
            motor (naming the wheels and ``[motor]``); ``"robot"`` friction on a robot without
            ``friction_coefficient``. Every problem at once.
        """
        n = robot.n_wheels
        motors = [robot.motor_of(i) for i in range(n)]
        problems: list[str] = []

        def per_wheel(
            key: str, value, from_motor: Callable[[MotorSpec], float | None], needs_motor: bool
        ) -> np.ndarray:
            from_motors = isinstance(value, str)
            if value is None:
                return np.full(n, np.inf)
            if from_motors:
                out = np.full(n, np.inf)
                for i, m in enumerate(motors):
                    if m is not None:
                        v = from_motor(m)
                        out[i] = np.inf if v is None else float(v)
            else:
                out = np.atleast_1d(np.asarray(value, dtype=float)).copy()
                if out.size == 1:
                    out = np.full(n, float(out[0]))
                elif out.shape != (n,):
                    problems.append(
                        f"limits: {key} needs 1 or {n} values (one per wheel), got {out.size}"
                    )
                    return np.full(n, np.inf)
            if needs_motor:
                missing = [
                    robot.wheels[i].name
                    for i in range(n)
                    if motors[i] is None and (from_motors or np.isfinite(out[i]))
                ]
                if missing:
                    problems.append(
                        f"robot {robot.name!r}: a {key} limit needs a motor for every wheel; "
                        f"wheels {', '.join(missing)} have none: add [motor] (or [wheels.motor]) "
                        f"to the robot file, or give {key}=None"
                    )
            return out

        voltage = per_wheel("voltage", self.voltage, lambda m: m.nominal_voltage, True)
        current = per_wheel("current", self.current, lambda m: m.max_current, True)
        speed = per_wheel(
            "wheel_speed",
            self.wheel_speed,
            lambda m: None if m.max_speed is None else m.max_speed / m.gear_ratio,
            False,
        )
        mu = self.friction_coefficient
        if mu == "robot":
            mu = robot.friction_coefficient
            if mu is None:
                problems.append(
                    f"robot {robot.name!r}: friction_coefficient='robot' but the "
                    "robot has no friction_coefficient"
                )
        loads = None
        if mu is not None and not problems:
            loads = static_normal_loads(robot)
            if np.any(loads <= 0):
                bad = [robot.wheels[i].name for i in np.flatnonzero(loads <= 0)]
                problems.append(
                    f"robot {robot.name!r}: wheels {', '.join(bad)} carry no load: "
                    "no traction is possible there"
                )
        if problems:
            raise ConfigError(problems=problems)
        for a in (voltage, current, speed):
            a.setflags(write=False)
        return ResolvedLimits(
            voltage=voltage,
            current=current,
            wheel_speed=speed,
            friction_coefficient=None if mu is None else float(mu),
            normal_loads=loads,
        )


@dataclass(frozen=True, slots=True, eq=False)
class ResolvedLimits:
    """The limits of each wheel of one robot, shape (n,), ``inf`` where there is none.

    Attributes
    ----------
    voltage, current, wheel_speed : ndarray, shape (n,)
        U_max [V], I_max [A], ω_max [rad/s].
    friction_coefficient : float or None
        μ of the traction limit, if enforced.
    normal_loads : ndarray, shape (n,), or None
        N_i [N] of the traction limit.
    """

    voltage: np.ndarray
    current: np.ndarray
    wheel_speed: np.ndarray
    friction_coefficient: float | None
    normal_loads: np.ndarray | None

    def describe(self) -> str:
        """The limits in words, e.g. ``|U| ≤ 6 V, |I| ≤ 0.5 A``."""
        parts = []
        for key, arr in (
            ("voltage", self.voltage),
            ("current", self.current),
            ("wheel_speed", self.wheel_speed),
        ):
            fin = arr[np.isfinite(arr)]
            if fin.size:
                val = (
                    f"{fin[0]:.4g}"
                    if np.all(fin == fin[0])
                    else "(" + ", ".join(f"{v:.4g}" for v in arr) + ")"
                )
                parts.append(f"{_QUANTITY[key]} ≤ {val} {_UNITS[key]}")
        if self.friction_coefficient is not None:
            parts.append(f"|λ| ≤ μN with μ = {self.friction_coefficient:.4g}")
        return ", ".join(parts) if parts else "no limits"


# --------------------------------------------------------------------------------------
# the QP of one sample: (A11)–(A13)


def _least_distance(G: np.ndarray, h: np.ndarray) -> np.ndarray | None:
    """argmin ‖z‖ subject to G z ≥ h, or None when infeasible; (A12).

    The least-distance problem is solved by Lawson & Hanson's reduction to non-negative
    least squares (Solving Least Squares Problems, 1974, ch. 23): with E = [Gᵀ; hᵀ] and
    f = (0, …, 0, 1), u = argmin_{u ≥ 0} ‖E u − f‖ and r = E u − f, the problem is
    infeasible iff r = 0, else z = −r[:m] / r[m]. ``scipy.optimize.nnls`` is the
    Lawson–Hanson active-set code of SLSQP itself. Solving the QP this way — rather than
    with ``minimize(method="SLSQP")`` or ``"trust-constr"`` — is exact and finite: no
    outer iterations, line searches, finite differences or stopping tolerances, and
    infeasibility is detected, not reported as a failed line search. No new dependency.
    """
    from scipy.optimize import nnls  # imported on first use: scipy.optimize is slow to load

    m = G.shape[1]
    if m == 0:
        return np.empty(0) if np.all(h <= 0.0) else None
    E = np.vstack([G.T, h[None, :]])
    f = np.zeros(m + 1)
    f[-1] = 1.0
    try:
        u, _ = nnls(E, f, maxiter=20 * E.shape[1] + 20)
    except RuntimeError:  # iteration limit: treat as not solved, the LP path takes over
        return None
    r = E @ u - f
    # r[m] = −‖r‖² (the NNLS optimality conditions): 0 means infeasible.
    if not r[-1] < -1e-13:
        return None
    return -r[:m] / r[-1]


def _least_violation(G: np.ndarray, H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row s of H: min t_s ≥ 0 such that G z_s ≥ H_s − t_s; (A13).

    One sparse linear programme for all samples (they are independent, so minimising
    Σ t_s minimises each), solved by HiGHS through ``scipy.optimize.linprog``. The columns
    of G are scaled to unit size so that HiGHS's tolerances act on O(1) numbers.

    Returns
    -------
    t : ndarray, shape (S,)
        The least relative violation of each sample (0: feasible).
    Z : ndarray, shape (S, m)
        A minimiser z_s of each.
    """
    S, K = H.shape
    m = G.shape[1]
    if m == 0:
        return np.maximum(H.max(axis=1, initial=0.0), 0.0), np.zeros((S, 0))
    from scipy import sparse
    from scipy.optimize import linprog

    col = np.max(np.abs(G), axis=0)
    col[col == 0] = 1.0
    Gs = G / col
    A_z = sparse.kron(sparse.eye(S, format="csr"), sparse.csr_matrix(-Gs), format="csr")
    A_t = sparse.kron(
        sparse.eye(S, format="csr"), sparse.csr_matrix(-np.ones((K, 1))), format="csr"
    )
    A_ub = sparse.hstack([A_z, A_t], format="csr")
    c = np.concatenate([np.zeros(S * m), np.ones(S)])
    bounds = [(None, None)] * (S * m) + [(0.0, None)] * S
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=-H.ravel(),
        bounds=bounds,
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    if res.status != 0:
        raise ComputationError(f"the least-violation linear programme failed: {res.message}")
    x = res.x
    z = x[: S * m].reshape(S, m) / col
    return np.maximum(x[S * m :], 0.0), z


# --------------------------------------------------------------------------------------
# the model


@dataclass(frozen=True, slots=True, eq=False)
class SampleAllocation:
    """The allocation at each of N samples, as :meth:`AllocationModel.solve` returns it.

    Attributes
    ----------
    torques : ndarray, shape (N, n)
        τ [N·m]; J_Bᵀ τ = b at every sample, to round-off.
    solved : ndarray of bool, shape (N,)
        Every torque limit (voltage, current, traction) met to :data:`FEASIBLE_RTOL`.
    least_violation : ndarray, shape (N,)
        Where not solved, the least relative excess any allocation reaches (A13): the
        allocation returned reaches it; 0 where solved.
    """

    torques: np.ndarray
    solved: np.ndarray
    least_violation: np.ndarray


class AllocationModel:
    """One robot's allocation problem: objective, limits and the matrices, computed once.

    Every objective is written as min ‖y‖² over per-wheel variables y with
    τ = p ∘ y + q(φ̇) ((A9)): ``"torque"`` y = τ; ``"voltage"`` y = U; ``"power"`` y = √R_a
    (I − I₀) with I₀ = −k_e N φ̇/(2 R_a). The dynamics J_Bᵀ τ = b become A y = r with the
    constant A = J_Bᵀ diag(p), so the least-norm solution y₀ = A⁺ r and an orthonormal
    basis Z of null(A) are computed once (SVD).

    Parameters
    ----------
    robot : RobotSpec
        Needs ``body``; objectives ``"voltage"`` and ``"power"`` and voltage or current
        limits need a motor for every wheel.
    objective : {"torque", "voltage", "power"}, default "torque"
    limits : ActuatorLimits or None, default None
        None: the unbounded allocation.

    Raises
    ------
    ConfigError
        Unknown objective; missing ``[body]`` or ``[motor]``; invalid limits.
    SingularConfigurationError
        If the wheels cannot produce every planar motion (rank J_B < 3): no allocation
        meets general dynamics.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> model = AllocationModel(preset("thesis"))
    >>> np.abs(model.null_basis).ravel().tolist()            # ± (1, 1, −1, −1)/2: w of (K8)
    [0.5, 0.5, 0.5, 0.5]
    """

    def __init__(
        self, robot: RobotSpec, *, objective: str = "torque", limits: ActuatorLimits | None = None
    ) -> None:
        if objective not in OBJECTIVES:
            raise ConfigError(
                f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}"
            )
        if limits is not None and not isinstance(limits, ActuatorLimits):
            raise ConfigError(
                f"limits must be an ActuatorLimits or None, got {type(limits).__name__}"
            )
        self.robot = robot
        self.objective = objective
        self.dynamics = DynamicModel(robot)
        kin = self.dynamics.kinematics
        rank = kin.report().rank
        if rank < 3:
            raise SingularConfigurationError(
                f"robot {robot.name!r}: the wheels control only {rank} of the 3 planar "
                "motions (rank J_B < 3), so no torques meet general dynamics"
            )
        n = kin.n_wheels
        self.n_wheels = n
        J = kin.jacobian
        motors = tuple(robot.motor_of(i) for i in range(n))
        self.motors: tuple[MotorSpec, ...] | None = (
            motors if all(m is not None for m in motors) else None
        )
        if objective != "torque" and self.motors is None:
            missing = [robot.wheels[i].name for i, m in enumerate(motors) if m is None]
            raise ConfigError(
                f"robot {robot.name!r}: the {objective} objective needs a motor for every wheel; "
                f"wheels {', '.join(missing)} have none: add [motor] (or [wheels.motor]) with "
                "nominal_voltage_V and the datasheet values or electrical constants"
            )
        self.limits = None if limits is None else limits.resolve(robot)
        if self.motors is not None:
            ms = self.motors
            eta_n = np.array([m.efficiency * m.gear_ratio for m in ms])
            self._volt_gain = eta_n * np.array([m.torque_constant_per_volt for m in ms])  # a
            self._emf_gain = eta_n * np.array([m.gear_ratio * m.speed_constant for m in ms])  # g
            self._amp_gain = eta_n * np.array([m.torque_constant for m in ms])  # η N k_t
            self._resistance = np.array([m.resistance for m in ms])
            self._emf_n = np.array([m.back_emf_constant * m.gear_ratio for m in ms])  # k_e N
        # (A9): τ = p ∘ y + q with q = q_coef ∘ φ̇.
        if objective == "torque":
            p, qc = np.ones(n), np.zeros(n)
        elif objective == "voltage":
            p, qc = self._volt_gain, -self._emf_gain
        else:
            p = self._amp_gain / np.sqrt(self._resistance)
            qc = -self._amp_gain * self._emf_n / (2.0 * self._resistance)
        self._p, self._qc = p, qc
        A = J.T * p
        self._pinv = np.linalg.pinv(A)  # (n, 3), SVD based
        _, _, vt = np.linalg.svd(A, full_matrices=True)
        self.null_basis = np.ascontiguousarray(vt[3:].T)  # (n, n − 3), orthonormal
        self._traction_lever = np.abs(1.0 / self.dynamics.traction_scale)  # |R sin δ|
        self._build_rows()
        for a in (self._p, self._qc, self._pinv, self.null_basis):
            a.setflags(write=False)

    # -- the bounds of (A10) as the rows of (A11) ------------------------------------------
    def _half_widths(self) -> dict[str, np.ndarray]:
        """Half-width of each torque interval [N·m], shape (n,), inf where unlimited."""
        lim = self.limits
        out: dict[str, np.ndarray] = {}
        if lim is None:
            return out
        if np.any(np.isfinite(lim.voltage)):
            out["voltage"] = self._volt_gain * lim.voltage
        if np.any(np.isfinite(lim.current)):
            out["current"] = self._amp_gain * lim.current
        if lim.friction_coefficient is not None:
            out["traction"] = lim.friction_coefficient * lim.normal_loads * self._traction_lever
        return out

    def _centres(self, kind: str, rates: np.ndarray, wheel_acc: np.ndarray) -> np.ndarray:
        """Centre of each torque interval [N·m], shape (N, n)."""
        if kind == "voltage":
            return -self._emf_gain * rates  # U = 0 at τ = −g φ̇
        if kind == "current":
            return np.zeros_like(rates)
        return self.dynamics.mass.spin_inertia * wheel_acc  # λ = 0 at τ = J_w33 φ̈

    def _build_rows(self) -> None:
        halves = self._half_widths()
        Z, p = self.null_basis, self._p
        rows = []
        for kind in _TORQUE_LIMITS:
            if kind not in halves:
                continue
            hy = halves[kind] / p
            for i in np.flatnonzero(np.isfinite(hy)):
                rows += [-Z[i] / hy[i], Z[i] / hy[i]]  # upper, lower bound of wheel i
        self._halves = halves
        self._rows = (
            np.array(rows).reshape(len(rows), Z.shape[1]) if rows else np.zeros((0, Z.shape[1]))
        )

    def _row_rhs(
        self, y0: np.ndarray, rates: np.ndarray, wheel_acc: np.ndarray, q: np.ndarray
    ) -> np.ndarray:
        """h of G z ≥ h for every sample, shape (N, K): relative excess of y₀ per bound."""
        cols = []
        for kind in _TORQUE_LIMITS:
            if kind not in self._halves:
                continue
            hy = self._halves[kind] / self._p
            cy = (self._centres(kind, rates, wheel_acc) - q) / self._p
            for i in np.flatnonzero(np.isfinite(hy)):
                d = (y0[:, i] - cy[:, i]) / hy[i]
                cols += [d - 1.0, -d - 1.0]
        return np.stack(cols, axis=1) if cols else np.zeros((y0.shape[0], 0))

    @property
    def bounded(self) -> bool:
        """True when some limit bounds the torques (the allocation is a QP)."""
        return self._rows.shape[0] > 0

    # -- solving ---------------------------------------------------------------------------
    def solve(self, generalized_forces, wheel_rates, wheel_accelerations) -> SampleAllocation:
        """The allocation at each sample, (A9)–(A13).

        Parameters
        ----------
        generalized_forces : array_like, shape (N, 3)
            b = M_r ν̇ + c(ν) [N, N, N·m].
        wheel_rates, wheel_accelerations : array_like, shape (N, n)
            φ̇ [rad/s] and φ̈ [rad/s²] (the latter for the traction limit).

        Returns
        -------
        SampleAllocation

        Raises
        ------
        ShapeError
            If the shapes disagree.
        """
        n = self.n_wheels
        b = np.asarray(generalized_forces, dtype=float)
        rates = np.asarray(wheel_rates, dtype=float)
        wacc = np.asarray(wheel_accelerations, dtype=float)
        rows = b.shape[0] if b.ndim == 2 else -1
        if b.shape != (rows, 3) or rates.shape != (rows, n) or wacc.shape != (rows, n):
            raise ShapeError(
                f"solve needs generalized_forces (N, 3) and wheel rates and accelerations "
                f"(N, {n}); got {b.shape}, {rates.shape}, {wacc.shape}"
            )
        J = self.dynamics.kinematics.jacobian
        q = rates * self._qc
        y0 = (b - q @ J) @ self._pinv.T  # (A9): least-norm y
        N = b.shape[0]
        solved = np.ones(N, dtype=bool)
        viol = np.zeros(N)
        if not self.bounded:
            return SampleAllocation(torques=self._p * y0 + q, solved=solved, least_violation=viol)
        H = self._row_rhs(y0, rates, wacc, q)
        G, Z = self._rows, self.null_basis
        y = y0.copy()
        # Short cut: where y₀ meets every bound it is the bounded optimum, bit for bit.
        need = np.flatnonzero(np.any(H > 0.0, axis=1))
        failed = []
        for s in need:
            z = _least_distance(G, H[s])
            if z is not None and np.max(H[s] - G @ z) <= FEASIBLE_RTOL:
                y[s] = y0[s] + Z @ z
            else:
                failed.append(s)
        if failed:
            idx = np.array(failed)
            t_min, z_lp = _least_violation(G, H[idx])
            for s, tv, zl in zip(idx, t_min, z_lp, strict=True):
                relax = tv * (1.0 + _RELAX) + 1e-12
                z = _least_distance(G, H[s] - relax)
                if z is None or np.max(H[s] - G @ z) > relax + FEASIBLE_RTOL:
                    z = zl  # the LP's least-violating point
                y[s] = y0[s] + Z @ z
                viol[s] = max(float(np.max(H[s] - G @ z)), 0.0)
                solved[s] = viol[s] <= FEASIBLE_RTOL
        return SampleAllocation(torques=self._p * y + q, solved=solved, least_violation=viol)

    def _feasible(self, b: np.ndarray, rates: np.ndarray, wacc: np.ndarray) -> bool:
        """Whether every sample can meet every limit (no LP: stops at the first failure)."""
        lim = self.limits
        if lim is not None and np.any(np.abs(rates) > lim.wheel_speed * (1 + FEASIBLE_RTOL)):
            return False
        if not self.bounded:
            return True
        J = self.dynamics.kinematics.jacobian
        q = rates * self._qc
        y0 = (b - q @ J) @ self._pinv.T
        H = self._row_rhs(y0, rates, wacc, q)
        G = self._rows
        for s in np.flatnonzero(np.any(H > 0.0, axis=1)):
            z = _least_distance(G, H[s])
            if z is None or np.max(H[s] - G @ z) > FEASIBLE_RTOL:
                return False
        return True

    def inverse_dynamics(self, trajectory: Trajectory, t) -> InverseDynamicsResult:
        """Inverse dynamics of ``trajectory`` at the times ``t`` with this model's allocation.

        See :func:`inverse_dynamics`; the torques are this model's (bounded) allocation.
        """
        motion = _body_motion(trajectory, _sample_times(t))
        return self._inverse(motion)

    def _inverse(self, motion: _Motion) -> InverseDynamicsResult:
        dyn = self.dynamics
        J = dyn.kinematics.jacobian
        b = motion.twist_body_dot @ dyn.reduced_mass.T + dyn.bias(motion.twist_body)  # (A3)
        rates = motion.twist_body @ J.T
        wacc = motion.twist_body_dot @ J.T
        sol = self.solve(b, rates, wacc)
        return InverseDynamicsResult(
            t=motion.t,
            pose=motion.pose,
            velocity_world=motion.velocity_world,
            acceleration_world=motion.acceleration_world,
            twist_body=motion.twist_body,
            twist_body_dot=motion.twist_body_dot,
            wheel_rates=rates,
            wheel_accelerations=wacc,
            generalized_forces=b,
            torques=sol.torques,
            traction=dyn.traction_forces(motion.twist_body_dot, sol.torques),
            robot=self.robot,
        )

    def voltages(self, torques, wheel_rates) -> np.ndarray:
        """U_i = (τ_i/(η N) + C_v N φ̇_i)/C_u [V], shape (N, n) (:meth:`MotorSpec.voltage_for`)."""
        if self.motors is None:
            raise ConfigError(
                f"robot {self.robot.name!r}: voltages need a motor for every "
                "wheel: add [motor] to the robot file"
            )
        return np.stack(
            [m.voltage_for(torques[:, i], wheel_rates[:, i]) for i, m in enumerate(self.motors)],
            axis=1,
        )

    def currents(self, voltages, wheel_rates) -> np.ndarray:
        """I_i = (U_i − k_e N φ̇_i)/R_a [A], shape (N, n) (:meth:`MotorSpec.current`)."""
        return np.stack(
            [m.current(voltages[:, i], wheel_rates[:, i]) for i, m in enumerate(self.motors)],
            axis=1,
        )

    def allocate(self, trajectory: Trajectory, t) -> AllocationResult:
        """Allocate along ``trajectory`` at the times ``t``; see :func:`allocate`."""
        inv = self.inverse_dynamics(trajectory, t)
        return _assemble(self, trajectory, inv)


# --------------------------------------------------------------------------------------
# results


@dataclass(frozen=True, slots=True, eq=False)
class InverseDynamicsResult:
    """The forces a trajectory needs, sampled at N times (time-major arrays).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    pose, velocity_world, acceleration_world : ndarray, shape (N, 3)
        (x, y, ψ) [m, m, rad] and its first and second derivatives, world frame.
    twist_body, twist_body_dot : ndarray, shape (N, 3)
        ν = (vx, vy, ω) [m/s, m/s, rad/s] and ν̇ (the derivative of the body components),
        (A1), (A2).
    wheel_rates, wheel_accelerations : ndarray, shape (N, n)
        φ̇ = J_B ν [rad/s] and φ̈ = J_B ν̇ [rad/s²].
    generalized_forces : ndarray, shape (N, 3)
        b = M_r ν̇ + c(ν) [N, N, N·m], the body-frame force and moment about G the wheels
        must supply, (A3).
    torques : ndarray, shape (N, n)
        τ [N·m]: the allocation (the minimum-norm τ = J_B (J_Bᵀ J_B)⁻¹ b of (A4) from
        :func:`inverse_dynamics`).
    traction : ndarray, shape (N, n)
        λ_i [N], ground force on wheel i along its roller axis, (D9).
    robot : RobotSpec
    """

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    acceleration_world: np.ndarray
    twist_body: np.ndarray
    twist_body_dot: np.ndarray
    wheel_rates: np.ndarray
    wheel_accelerations: np.ndarray
    generalized_forces: np.ndarray
    torques: np.ndarray
    traction: np.ndarray
    robot: RobotSpec


def inverse_dynamics(robot: RobotSpec, trajectory: Trajectory, t) -> InverseDynamicsResult:
    """Generalized forces and minimum-norm wheel torques along a trajectory, (A1)–(A4).

    At each time: ν = Rᵀ(ψ)(ẋ, ẏ, ψ̇), ν̇ = Rᵀ(ψ)(ẍ, ÿ) − ω E ν (E v = (−vy, vx)),
    b = M_r ν̇ + c(ν), and τ = J_B (J_Bᵀ J_B)⁻¹ b, the torques of least Σ τ² with
    J_Bᵀ τ = b (``ERRATA.md`` S6), through the pseudo-inverse of J_Bᵀ computed once.

    Parameters
    ----------
    robot : RobotSpec
        Needs ``body``.
    trajectory : Trajectory
        Twice differentiable at every sample.
    t : array_like, shape (N,)
        Strictly increasing times [s] in the trajectory's domain.

    Returns
    -------
    InverseDynamicsResult

    Raises
    ------
    ConfigError
        If the robot has no ``[body]``.
    DomainError, ExpressionError
        A time outside the trajectory's domain, or a non-finite pose, velocity or
        acceleration (naming the time).
    SingularConfigurationError
        If rank J_B < 3.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import diagonal_line
    >>> res = inverse_dynamics(preset("thesis"), diagonal_line(1.0), [0.0, 1.0])
    >>> res.torques + 0.0                       # uniform motion, no friction: no torque (S12)
    array([[0., 0., 0., 0.],
           [0., 0., 0., 0.]])
    >>> res.wheel_rates[0].round(9)
    array([  0., 200., 200.,   0.])
    """
    return AllocationModel(robot).inverse_dynamics(trajectory, t)


@dataclass(frozen=True, slots=True, eq=False)
class LimitViolation:
    """One contiguous run of samples where a wheel exceeds one of its limits.

    Attributes
    ----------
    limit : str
        ``"voltage"``, ``"current"``, ``"wheel_speed"`` or ``"traction"``.
    wheel : int
        1-based wheel number.
    wheel_name : str
    t_start, t_end : float
        First and last sample time of the run [s].
    peak_time : float
        Time of the largest excess [s].
    peak_value : float
        |U| [V], |I| [A], |φ̇| [rad/s] or |λ| [N] there.
    limit_value : float
        The limit there, same unit (for traction μ N_i).
    unit : str
    """

    limit: str
    wheel: int
    wheel_name: str
    t_start: float
    t_end: float
    peak_time: float
    peak_value: float
    limit_value: float
    unit: str

    @property
    def excess(self) -> float:
        """peak_value − limit_value, in the limit's unit."""
        return self.peak_value - self.limit_value

    @property
    def excess_percent(self) -> float:
        """The excess in % of the limit."""
        return 100.0 * self.excess / self.limit_value

    def describe(self) -> str:
        """The violation in one line."""
        span = (
            ""
            if self.t_start == self.t_end
            else f" (over t = {self.t_start:.4g}–{self.t_end:.4g} s)"
        )
        return (
            f"wheel {self.wheel} ({self.wheel_name}): {_QUANTITY[self.limit]} exceeds "
            f"{self.limit_value:.4g} {self.unit} by up to {self.excess:.4g} {self.unit} "
            f"({self.excess_percent:.3g} %) at t = {self.peak_time:.4g} s{span}"
        )


@dataclass(frozen=True, slots=True, eq=False)
class FeasibilityReport:
    """Where an allocation meets its limits, and by how much it misses them elsewhere.

    Attributes
    ----------
    t : ndarray, shape (N,)
    feasible : ndarray of bool, shape (N,)
        Every limit met (to :data:`FEASIBLE_RTOL`) at the sample. Where False and a torque
        limit is exceeded, no allocation meets the limits: the allocation shown is the
        least-violating one (A13).
    relative_excess : ndarray, shape (N,)
        Largest |quantity|/limit − 1 over wheels and limits; ≤ 0 where feasible.
    violations : tuple of LimitViolation
        Each run of samples over a limit, per wheel and limit, in time order.
    limits : ResolvedLimits
    wheel_names : tuple of str
    """

    t: np.ndarray
    feasible: np.ndarray
    relative_excess: np.ndarray
    violations: tuple[LimitViolation, ...]
    limits: ResolvedLimits
    wheel_names: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """True when every sample meets every limit."""
        return bool(np.all(self.feasible))

    def describe(self) -> str:
        """The report in words.

        Examples
        --------
        >>> import numpy as np
        >>> from mecanum.geometry import preset
        >>> from mecanum.trajectory import thesis_lissajous
        >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0, 6.3, 64),
        ...                limits=ActuatorLimits())        # thesis Fig 2.14 at the 6 V nominal
        >>> print(res.feasibility.describe().splitlines()[3])     # doctest: +ELLIPSIS
          wheel 1 (front_left): |U| exceeds 6 V by up to 0.852 V (14.2 %) at t = 1.7 s ...
        >>> v = res.feasibility.violations[2]
        >>> v.limit, v.wheel, round(v.peak_value, 3), (v.t_start, v.t_end)
        ('voltage', 1, 6.852, (1.5, 2.0))
        """
        n_bad = int(np.count_nonzero(~self.feasible))
        lim = self.limits.describe()
        if n_bad == 0:
            return f"Feasible: all {self.t.size} samples meet the limits ({lim})."
        lines = [
            f"Infeasible at {n_bad} of {self.t.size} samples ({lim}); where a torque "
            "limit is exceeded no allocation meets the limits, and the least-violating "
            "one is shown:"
        ]
        lines += ["  " + v.describe() for v in self.violations]
        return "\n".join(lines)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Index spans [a, b] (inclusive) of the True runs of a 1-D mask."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True))


def _feasibility(
    robot: RobotSpec, lim: ResolvedLimits, t, rates, volts, amps, traction
) -> FeasibilityReport:
    n = robot.n_wheels
    checks: list[tuple[str, np.ndarray, np.ndarray]] = []
    if volts is not None and np.any(np.isfinite(lim.voltage)):
        checks.append(("voltage", np.abs(volts), lim.voltage))
    if amps is not None and np.any(np.isfinite(lim.current)):
        checks.append(("current", np.abs(amps), lim.current))
    if np.any(np.isfinite(lim.wheel_speed)):
        checks.append(("wheel_speed", np.abs(rates), lim.wheel_speed))
    if lim.friction_coefficient is not None:
        checks.append(("traction", np.abs(traction), lim.friction_coefficient * lim.normal_loads))
    excess = np.full(t.shape, -np.inf)
    found = []
    names = tuple(w.name for w in robot.wheels)
    for kind, value, limit in checks:
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = value / limit - 1.0  # −1 where the limit is inf
        excess = np.maximum(excess, rel.max(axis=1))
        for i in range(n):
            for a, b in _runs(rel[:, i] > FEASIBLE_RTOL):
                k = a + int(np.argmax(rel[a : b + 1, i]))
                found.append(
                    LimitViolation(
                        limit=kind,
                        wheel=i + 1,
                        wheel_name=names[i],
                        t_start=float(t[a]),
                        t_end=float(t[b]),
                        peak_time=float(t[k]),
                        peak_value=float(value[k, i]),
                        limit_value=float(limit[i]),
                        unit=_UNITS[kind],
                    )
                )
    found.sort(key=lambda v: (v.t_start, v.wheel, v.limit))
    excess = np.where(np.isfinite(excess), excess, -1.0)
    return FeasibilityReport(
        t=t,
        feasible=excess <= FEASIBLE_RTOL,
        relative_excess=excess,
        violations=tuple(found),
        limits=lim,
        wheel_names=names,
    )


def _cumulative(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """∫ y dt from t[0] along axis 0: composite Simpson (A16); zeros for one sample."""
    if t.size < 2:
        return np.zeros_like(y)
    from scipy.integrate import cumulative_simpson

    return cumulative_simpson(y, x=t, axis=0, initial=0.0)


@dataclass(frozen=True, slots=True, eq=False)
class AllocationResult:
    """An allocation along a trajectory: torques, voltages, currents, powers, energies.

    Arrays are time-major; motor quantities are None when the robot has no motors.

    Attributes
    ----------
    t : ndarray, shape (N,)
    pose, velocity_world, twist_body, twist_body_dot : ndarray, shape (N, 3)
    generalized_forces : ndarray, shape (N, 3)
        b [N, N, N·m], (A3).
    wheel_angles : ndarray, shape (N, n)
        φ [rad] from 0 at t[0]: ∫ φ̇ dt by composite Simpson (A16).
    wheel_rates : ndarray, shape (N, n)
        φ̇ [rad/s].
    torques : ndarray, shape (N, n)
        τ [N·m].
    voltages, currents : ndarray, shape (N, n), or None
        U [V], I [A] through each wheel's motor, (A5).
    traction : ndarray, shape (N, n)
        λ [N], (D9).
    electrical_power, copper_loss : ndarray, shape (N,), or None
        Σ U_i I_i and Σ R_a,i I_i² [W].
    mechanical_power : ndarray, shape (N,)
        τ·φ̇ [W].
    electrical_energy, copper_energy : ndarray, shape (N,), or None
        ∫ P_el dt, ∫ copper loss dt [J] from t[0].
    input_work : ndarray, shape (N,)
        ∫ τ·φ̇ dt [J] (the mechanical work of the wheels).
    kinetic_energy : ndarray, shape (N,)
        T = ½ νᵀ M_r ν [J].
    feasibility : FeasibilityReport or None
        With limits: where they are met.
    objective : str
    robot : RobotSpec
    trajectory : Trajectory
    model : AllocationModel
    checks : dict
        ``dynamics_residual``: max ‖J_Bᵀ τ − b‖ / max ‖b‖; ``power_balance_error``: the
        quadrature's max |W − ΔT| relative to max(|W|, |ΔT|) (exactly 0 in exact arithmetic,
        (D8)); ``quadrature``: the rule used.
    """

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    twist_body: np.ndarray
    twist_body_dot: np.ndarray
    generalized_forces: np.ndarray
    wheel_angles: np.ndarray
    wheel_rates: np.ndarray
    torques: np.ndarray
    voltages: np.ndarray | None
    currents: np.ndarray | None
    traction: np.ndarray
    electrical_power: np.ndarray | None
    mechanical_power: np.ndarray
    copper_loss: np.ndarray | None
    electrical_energy: np.ndarray | None
    copper_energy: np.ndarray | None
    input_work: np.ndarray
    kinetic_energy: np.ndarray
    feasibility: FeasibilityReport | None
    objective: str
    robot: RobotSpec
    trajectory: Trajectory
    model: AllocationModel
    checks: dict

    @property
    def torque_cost(self) -> float:
        """Σ_i ∫ τ_i² dt [N²·m²·s], the thesis' cost integrated (Simpson)."""
        return float(_cumulative(np.sum(self.torques**2, axis=1), self.t)[-1])

    @property
    def peak_torque(self) -> np.ndarray:
        """max_t |τ_i| [N·m] per wheel, shape (n,)."""
        return np.max(np.abs(self.torques), axis=0)

    @property
    def peak_voltage(self) -> np.ndarray | None:
        """max_t |U_i| [V] per wheel, shape (n,)."""
        return None if self.voltages is None else np.max(np.abs(self.voltages), axis=0)

    @property
    def peak_current(self) -> np.ndarray | None:
        """max_t |I_i| [A] per wheel, shape (n,)."""
        return None if self.currents is None else np.max(np.abs(self.currents), axis=0)

    def check_traction(self, friction_coefficient: float | None = None) -> TractionReport:
        """The no-slip check of the allocated traction forces against μ N_i, (D11).

        ``friction_coefficient`` defaults to the robot's
        (:func:`mecanum.dynamics.traction.check_traction`).
        """
        return check_traction(
            self.robot, self.t, self.traction, friction_coefficient=friction_coefficient
        )

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of the public contract (``docs/formats.md``), in order.

        ``t_s, x_m, y_m, psi_rad, xdot_m_s, ydot_m_s, psidot_rad_s, phi{i}_rad,
        phidot{i}_rad_s, M{i}_Nm, U{i}_V, I{i}_A, lambda{i}_N, P_el_W, P_mech_W,
        copper_loss_W, electrical_energy_J, copper_energy_J, input_work_J,
        kinetic_energy_J``; the motor columns only when the robot has motors.

        Examples
        --------
        >>> import numpy as np
        >>> from mecanum.geometry import preset
        >>> from mecanum.trajectory import thesis_lissajous
        >>> cols = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0, 1, 3)).columns()
        >>> list(cols)[:8], len(cols)
        (['t_s', 'x_m', 'y_m', 'psi_rad', 'xdot_m_s', 'ydot_m_s', 'psidot_rad_s', 'phi1_rad'], 38)
        """
        cols = motion_columns(
            self.t, self.pose, self.velocity_world,
            [("phi{}_rad", self.wheel_angles), ("phidot{}_rad_s", self.wheel_rates),
             ("M{}_Nm", self.torques), ("U{}_V", self.voltages),
             ("I{}_A", None if self.voltages is None else self.currents),
             ("lambda{}_N", self.traction)])
        if self.electrical_power is not None:
            cols["P_el_W"] = self.electrical_power
        cols["P_mech_W"] = self.mechanical_power
        if self.copper_loss is not None:
            cols["copper_loss_W"] = self.copper_loss
            cols["electrical_energy_J"] = self.electrical_energy
            cols["copper_energy_J"] = self.copper_energy
        cols["input_work_J"] = self.input_work
        cols["kinetic_energy_J"] = self.kinetic_energy
        return cols


def _energetics(model: AllocationModel, t, torques, rates):
    """Voltages, currents, powers and their integrals of torques at wheel rates, (A5)–(A7)."""
    volts = amps = p_el = copper = e_el = e_cu = None
    if model.motors is not None:
        volts = model.voltages(torques, rates)
        amps = model.currents(volts, rates)
        p_el = np.sum(volts * amps, axis=1)
        copper = np.sum(model._resistance * amps**2, axis=1)
        e_el, e_cu = _cumulative(p_el, t), _cumulative(copper, t)
    p_mech = np.sum(torques * rates, axis=1)
    return volts, amps, p_el, copper, e_el, e_cu, p_mech, _cumulative(p_mech, t)


def _assemble(
    model: AllocationModel, trajectory: Trajectory, inv: InverseDynamicsResult
) -> AllocationResult:
    t, rates, tau = inv.t, inv.wheel_rates, inv.torques
    volts, amps, p_el, copper, e_el, e_cu, p_mech, work = _energetics(model, t, tau, rates)
    ke = model.dynamics.kinetic_energy(inv.twist_body)
    b = inv.generalized_forces
    J = model.dynamics.kinematics.jacobian
    b_scale = max(float(np.max(np.abs(b))), 1e-300)
    d_ke = ke - ke[0]
    w_scale = max(float(np.max(np.abs(work))), float(np.max(np.abs(d_ke))), 1e-300)
    checks = {
        "dynamics_residual": float(np.max(np.abs(tau @ J - b)) / b_scale),
        "power_balance_error": float(np.max(np.abs(work - d_ke)) / w_scale),
        "quadrature": "scipy.integrate.cumulative_simpson",
    }
    feas = None
    if model.limits is not None:
        feas = _feasibility(model.robot, model.limits, t, rates, volts, amps, inv.traction)
    return AllocationResult(
        t=t,
        pose=inv.pose,
        velocity_world=inv.velocity_world,
        twist_body=inv.twist_body,
        twist_body_dot=inv.twist_body_dot,
        generalized_forces=b,
        wheel_angles=_cumulative(rates, t),
        wheel_rates=rates,
        torques=tau,
        voltages=volts,
        currents=amps,
        traction=inv.traction,
        electrical_power=p_el,
        mechanical_power=p_mech,
        copper_loss=copper,
        electrical_energy=e_el,
        copper_energy=e_cu,
        input_work=work,
        kinetic_energy=ke,
        feasibility=feas,
        objective=model.objective,
        robot=model.robot,
        trajectory=trajectory,
        model=model,
        checks=checks,
    )


def allocate(
    robot: RobotSpec,
    trajectory: Trajectory,
    t,
    *,
    objective: str = "torque",
    limits: ActuatorLimits | None = None,
) -> AllocationResult:
    """Energy-optimal wheel torques and motor voltages along a trajectory, within limits.

    Parameters
    ----------
    robot : RobotSpec
        Needs ``body``; the voltage and power objectives and voltage or current limits need
        a motor for every wheel (``[motor]``).
    trajectory : Trajectory
        Twice differentiable at every sample.
    t : array_like, shape (N,)
        Strictly increasing sample times [s].
    objective : {"torque", "voltage", "power"}, default "torque"
        Minimise Σ τ² (A4), Σ U² (A6) or the electrical power Σ U I (A8) at each sample.
        For identical motors the three coincide (``ERRATA.md`` S8, S9).
    limits : ActuatorLimits or None, default None
        Bounds on voltage, current, wheel speed and traction (A10); the allocation becomes
        the QP (A11) where the unbounded optimum breaks one, and the least-violating
        allocation (A13) where none meets them (see ``result.feasibility``).

    Returns
    -------
    AllocationResult

    Raises
    ------
    ConfigError
        Unknown objective; missing ``[body]`` or ``[motor]``; invalid limits.
    DomainError, ExpressionError
        Bad times, or a trajectory not finite (not twice differentiable) at a sample.
    SingularConfigurationError
        If rank J_B < 3.

    Notes
    -----
    The dynamics J_Bᵀ τ = b hold at every sample to round-off, also where limits are
    violated. Energies are integrated by composite Simpson over the samples (A16);
    ``checks["power_balance_error"]`` measures that quadrature against the exact
    W = ΔT of (D8).

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import diagonal_line
    >>> res = allocate(preset("thesis"), diagonal_line(1.0), [0.0, 1.0], objective="voltage")
    >>> res.voltages[0].round(4) + 0.0           # pure back-EMF: U = k_e φ̇ (S12)
    array([0.    , 1.4568, 1.4568, 0.    ])
    """
    return AllocationModel(robot, objective=objective, limits=limits).allocate(trajectory, t)


# --------------------------------------------------------------------------------------
# other allocations that meet the same dynamics


@dataclass(frozen=True, slots=True, eq=False)
class AllocationSummary:
    """One allocation of a comparison, with its costs over the trajectory.

    Attributes
    ----------
    name, description : str
    torques : ndarray, shape (N, n)
        τ [N·m]; every row meets J_Bᵀ τ = b.
    torque_cost : float
        Σ ∫ τ² dt [N²·m²·s].
    copper_energy, electrical_energy : float or None
        ∫ Σ R_a I² dt and ∫ Σ U I dt [J], with motors.
    input_work : float
        ∫ τ·φ̇ dt [J]: the same for every allocation (it is ∫ bᵀν dt).
    peak_torque : float
        max |τ_i| [N·m].
    peak_current : float or None
        max |I_i| [A].
    dynamics_residual : float
        max ‖J_Bᵀ τ − b‖ / max ‖b‖.
    """

    name: str
    description: str
    torques: np.ndarray
    torque_cost: float
    copper_energy: float | None
    electrical_energy: float | None
    input_work: float
    peak_torque: float
    peak_current: float | None
    dynamics_residual: float


@dataclass(frozen=True, slots=True, eq=False)
class AllocationComparison:
    """Allocations side by side; ``rows[0]`` is the minimum-norm one.

    Attributes
    ----------
    rows : tuple of AllocationSummary
    t : ndarray, shape (N,)
    """

    rows: tuple[AllocationSummary, ...]
    t: np.ndarray

    def __getitem__(self, name: str) -> AllocationSummary:
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(f"no allocation {name!r}; have {', '.join(r.name for r in self.rows)}")

    def table(self) -> str:
        """A plain-text table: one allocation per line, costs relative to the minimum-norm."""
        base = self.rows[0]

        def rel(v, b):
            return "—" if v is None else f"{v:.5g} ({v / b:.3f}×)" if b else f"{v:.5g}"

        head = (
            f"{'allocation':<14} {'Σ∫τ² dt [N²m²s]':>24} {'copper loss [J]':>24} "
            f"{'electrical [J]':>24} {'peak |τ| [N·m]':>16}"
        )
        lines = [head]
        for r in self.rows:
            lines.append(
                f"{r.name:<14} {rel(r.torque_cost, base.torque_cost):>24} "
                f"{rel(r.copper_energy, base.copper_energy):>24} "
                f"{rel(r.electrical_energy, base.electrical_energy):>24} "
                f"{r.peak_torque:>16.5g}"
            )
        return "\n".join(lines)

    def describe(self) -> str:
        """The table with a line per allocation saying what it is."""
        return self.table() + "\n" + "\n".join(f"  {r.name}: {r.description}" for r in self.rows)


def compare_allocations(
    robot: RobotSpec, trajectory: Trajectory, t, *, preload: float | None = None
) -> AllocationComparison:
    """Allocations a user might apply, all meeting the same dynamics, side by side, (A17).

    Rows, in order:

    ``min-norm``
        min Σ τ² (A4), the thesis' choice.
    ``proportional``
        Competition-code style (WPILib ``MecanumDrive``, Road Runner): the wheel commands
        are the inverse kinematics of a body command u, τ = J_B u, with u chosen so that the
        dynamics are met (J_Bᵀ J_B u = b). Any such τ lies in range(J_B) ⟂ null(J_Bᵀ), so
        it *is* the minimum-norm allocation: computed separately to show it.
    ``min-voltage``
        min Σ U² (A6), with motors; equal to min-norm for identical motors (S9).
    ``min-max``
        Equal peak effort: min max_i |τ_i| at each sample (a linear programme).
    ``idle-wheel``
        The last n − 3 wheels unpowered (τ = 0), the rest carry the load: the thesis'
        elimination with M4 = 0. Omitted when those wheels cannot be idle.
    ``preload``
        min-norm plus a constant internal "fighting" torque along the compatibility vector
        w (``KinematicModel.compatibility``, (K8)): τ = τ_min + z w. The wheels push
        against each other; the motion is unchanged.

    Parameters
    ----------
    robot : RobotSpec
    trajectory : Trajectory
    t : array_like, shape (N,)
    preload : float, optional
        z [N·m] of the ``preload`` row (along unit w); default half the peak min-norm torque.

    Returns
    -------
    AllocationComparison

    Notes
    -----
    Every allocation differs from the minimum-norm one by a step along null(J_Bᵀ), which is
    orthogonal to τ_min, so Σ τ² = Σ τ_min² + ‖z‖² ≥ Σ τ_min² at every sample; for identical
    motors the copper loss and the electrical power differ by (R_a/(η N k_t)²) ‖z‖² (S8).

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> cmp = compare_allocations(preset("thesis"), thesis_lissajous(), np.linspace(0, 6.3, 101))
    >>> [r.name for r in cmp.rows]
    ['min-norm', 'proportional', 'min-voltage', 'min-max', 'idle-wheel', 'preload']
    >>> all(r.torque_cost >= cmp.rows[0].torque_cost * (1 - 1e-12) for r in cmp.rows)
    True
    """
    model = AllocationModel(robot)
    inv = model.inverse_dynamics(trajectory, t)
    times, b, rates, tau0 = inv.t, inv.generalized_forces, inv.wheel_rates, inv.torques
    J = model.dynamics.kinematics.jacobian
    n = model.n_wheels
    Z = model.null_basis
    m = Z.shape[1]
    rows: list[tuple[str, str, np.ndarray]] = [
        ("min-norm", "min Σ τ² (A4), τ = J_B (J_Bᵀ J_B)⁻¹ b", tau0)
    ]
    u = np.linalg.solve(J.T @ J, b.T).T
    rows.append(
        (
            "proportional",
            "inverse kinematics of a body command, τ = J_B u with "
            "J_Bᵀ J_B u = b (WPILib-style); equals min-norm",
            u @ J.T,
        )
    )
    if model.motors is not None:
        vmodel = AllocationModel(robot, objective="voltage")
        rows.append(
            (
                "min-voltage",
                "min Σ U² (A6)",
                vmodel.solve(b, rates, inv.wheel_accelerations).torques,
            )
        )
    if m:
        # min t s.t. −t ≤ τ0 + Z z ≤ t, the least-violation LP of (A13) with zero bounds.
        G = np.concatenate([-Z, Z], axis=0)
        H = np.concatenate([tau0, -tau0], axis=1)
        _, zs = _least_violation(G, H)
        rows.append(("min-max", "equal peak effort: min max_i |τ_i| per sample", tau0 + zs @ Z.T))
        idle = list(range(n - m, n))
        Zi = Z[idle]
        if np.linalg.cond(Zi) < 1e10:
            z = np.linalg.solve(Zi, -tau0[:, idle].T).T
            names = ", ".join(str(i + 1) for i in idle)
            rows.append(
                (
                    "idle-wheel",
                    f"wheel(s) {names} unpowered, the others carry the load",
                    tau0 + z @ Z.T,
                )
            )
        w = model.dynamics.kinematics.compatibility[0]
        w = w / np.linalg.norm(w)
        z0 = 0.5 * float(np.max(np.abs(tau0))) if preload is None else float(preload)
        rows.append(
            (
                "preload",
                f"min-norm plus an internal torque {z0:.4g} N·m along the compatibility vector w",
                tau0 + z0 * w,
            )
        )
    b_scale = max(float(np.max(np.abs(b))), 1e-300)
    out = []
    for name, desc, tau in rows:
        _, amps, _, _, e_el, e_cu, _, work = _energetics(model, times, tau, rates)
        out.append(
            AllocationSummary(
                name=name,
                description=desc,
                torques=tau,
                torque_cost=float(_cumulative(np.sum(tau**2, axis=1), times)[-1]),
                copper_energy=None if e_cu is None else float(e_cu[-1]),
                electrical_energy=None if e_el is None else float(e_el[-1]),
                input_work=float(work[-1]),
                peak_torque=float(np.max(np.abs(tau))),
                peak_current=None if amps is None else float(np.max(np.abs(amps))),
                dynamics_residual=float(np.max(np.abs(tau @ J - b)) / b_scale),
            )
        )
    return AllocationComparison(rows=tuple(out), t=times)


# --------------------------------------------------------------------------------------
# time scaling: (A14)


@dataclass(frozen=True, slots=True)
class TimeScaledTrajectory(Trajectory):
    """A trajectory traversed k times slower: pose_k(t) = pose(t/k).

    Velocities scale by 1/k and accelerations by 1/k²; the domain [t_start, t_end] becomes
    [k t_start, k t_end].

    Parameters
    ----------
    trajectory : Trajectory
    k : float
        The slow-down, > 0 (k < 1 speeds up).

    Raises
    ------
    DomainError
        If k is not finite and > 0.

    Examples
    --------
    >>> from mecanum.trajectory import thesis_lissajous
    >>> slow = TimeScaledTrajectory(thesis_lissajous(), 2.0)
    >>> slow.acceleration(0.0).tolist()          # (−4 cos 0, −sin 0, 0) / 2²
    [-1.0, -0.0, 0.0]
    """

    trajectory: Trajectory
    k: float

    def __post_init__(self) -> None:
        if not isinstance(self.trajectory, Trajectory):
            raise ConfigError(
                f"trajectory must be a Trajectory, got {type(self.trajectory).__name__}"
            )
        k = float(self.k)
        if not (math.isfinite(k) and k > 0):
            raise DomainError(f"the time-scaling factor k must be finite and > 0, got {self.k}")
        object.__setattr__(self, "k", k)

    @property
    def t_start(self) -> float | None:  # type: ignore[override]
        """First time of the domain [s], k times the original's."""
        s = self.trajectory.t_start
        return None if s is None else self.k * s

    @property
    def t_end(self) -> float | None:  # type: ignore[override]
        """Last time of the domain [s], k times the original's."""
        e = self.trajectory.t_end
        return None if e is None else self.k * e

    def _inner(self, t: np.ndarray) -> np.ndarray:
        u = t / self.k
        base = self.trajectory
        # t/k may leave the original domain by an ulp at its ends: clip it back.
        lo = -np.inf if base.t_start is None else base.t_start
        hi = np.inf if base.t_end is None else base.t_end
        return np.clip(u, lo, hi)

    def _pose(self, t: np.ndarray) -> np.ndarray:
        return self.trajectory.pose(self._inner(t))

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        return self.trajectory.velocity(self._inner(t)) / self.k

    def _acceleration(self, t: np.ndarray) -> np.ndarray:
        return self.trajectory.acceleration(self._inner(t)) / self.k**2


@dataclass(frozen=True, slots=True, eq=False)
class TimeScalingResult:
    """The smallest uniform slow-down that makes a trajectory feasible.

    Attributes
    ----------
    k : float
        The factor, ≥ 1: the trajectory traversed k times slower meets every limit.
    duration : float
        k (t[-1] − t[0]) [s].
    trajectory : TimeScaledTrajectory
    allocation : AllocationResult
        The allocation along ``trajectory`` at the times k·t (feasible).
    monotone_from : float
        k_m of (A14): above it feasibility is monotone in k, so bisection is exact.
    evaluations : int
        Feasibility tests made.
    """

    k: float
    duration: float
    trajectory: TimeScaledTrajectory
    allocation: AllocationResult
    monotone_from: float
    evaluations: int

    def describe(self) -> str:
        """The result in one line."""
        if self.k == 1.0:
            return "The trajectory is feasible as given (k = 1)."
        return (
            f"Slow the trajectory down by k = {self.k:.6g} (duration "
            f"{self.duration:.6g} s) to meet the limits "
            f"({self.allocation.feasibility.limits.describe()})."
        )


def time_scaling(
    robot: RobotSpec,
    trajectory: Trajectory,
    t,
    *,
    limits: ActuatorLimits,
    objective: str = "torque",
    k_max: float = 1000.0,
    rtol: float = 1e-9,
    scan: int = 64,
) -> TimeScalingResult:
    """The smallest k ≥ 1 such that ``trajectory`` traversed k times slower is feasible, (A14).

    The trajectory is sampled at the times k·t of the slowed one (the same points of the
    path). Feasible means that an allocation meets every limit at every sample (whatever
    the objective: the feasible set does not depend on it).

    Parameters
    ----------
    robot : RobotSpec
    trajectory : Trajectory
    t : array_like, shape (N,)
        Sample times of the original trajectory [s].
    limits : ActuatorLimits
    objective : str, default "torque"
        Objective of the returned allocation.
    k_max : float, default 1000
        Largest slow-down tried.
    rtol : float, default 1e-9
        Relative width of the final bisection bracket.
    scan : int, default 64
        Points of the geometric scan of [1, k_m] (see Notes).

    Returns
    -------
    TimeScalingResult

    Raises
    ------
    DomainError
        If no k ≤ k_max makes the trajectory feasible (naming the least infeasible
        sample), or for bad arguments.

    Notes
    -----
    Slowing down by k scales the wheel rates by 1/k and the generalized forces by 1/k²
    (b = M_r ν̇ + c(ν), c quadratic in ν). If τ meets the limits at k₁, then τ (k₁/k₂)² meets
    them at k₂ > k₁ — for current and traction limits always, for a voltage limit once
    every wheel runs below its motor's no-load speed at U_max, k ≥ k_m = max |k_e N φ̇| /
    U_max (a convex-combination argument, ``docs/theory/allocation.md`` (A14)). Above k_m
    feasibility is therefore monotone in k and bisection finds the smallest feasible k to
    ``rtol``. Below k_m a wheel may exceed its no-load speed, and then only a braking
    torque keeps |U| within U_max: slowing down can *break* feasibility there, so [1, k_m]
    is scanned geometrically first and the first feasible point refined by bisection
    against the last infeasible one; a feasible window narrower than the scan spacing can be
    missed. Within this model (flat floor, no friction) every trajectory becomes feasible
    for k large enough (the limits are > 0 and the demands vanish as k grows); ``k_max``
    caps the search.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = time_scaling(preset("thesis"), thesis_lissajous(), np.linspace(0, 2 * np.pi, 65),
    ...                    limits=ActuatorLimits())      # thesis Fig 2.12 within 6 V
    >>> round(res.k, 4), round(res.duration, 3), res.allocation.feasibility.ok
    (1.0721, 6.736, True)
    """
    if not isinstance(limits, ActuatorLimits):
        raise ConfigError(f"limits must be an ActuatorLimits, got {type(limits).__name__}")
    if not (math.isfinite(k_max) and k_max >= 1):
        raise DomainError(f"k_max must be finite and >= 1, got {k_max}")
    if not 0 < rtol < 1:
        raise DomainError(f"rtol must be in (0, 1), got {rtol}")
    times = _sample_times(t)
    model = AllocationModel(robot, objective=objective, limits=limits)
    dyn = model.dynamics
    J = dyn.kinematics.jacobian
    base = _body_motion(trajectory, times)
    b1 = base.twist_body_dot @ dyn.reduced_mass.T + dyn.bias(base.twist_body)
    rates1 = base.twist_body @ J.T
    wacc1 = base.twist_body_dot @ J.T
    count = [0]

    def feasible(k: float) -> bool:
        # Exactly the motion of TimeScaledTrajectory(trajectory, k) at k·t: b/k², φ̇/k, φ̈/k².
        count[0] += 1
        return model._feasible(b1 / k**2, rates1 / k, wacc1 / k**2)

    lim = model.limits
    with np.errstate(divide="ignore", invalid="ignore"):
        emf = (
            np.abs(rates1) * model._emf_n / lim.voltage
            if model.motors is not None
            else np.zeros_like(rates1)
        )
    k_m = max(1.0, float(np.max(np.where(np.isfinite(emf), emf, 0.0), initial=0.0)))

    if feasible(1.0):
        lo = hi = 1.0
    else:
        lo, hi = 1.0, None
        if k_m > 1.0:  # non-monotone region: scan, first feasible point
            for k in np.geomspace(1.0, min(k_m, k_max), max(scan, 2))[1:]:
                if feasible(float(k)):
                    hi = float(k)
                    break
                lo = float(k)
        if hi is None:  # monotone from lo ≥ k_m on: double to bracket
            k = max(lo, k_m)
            while hi is None:
                k = min(2.0 * k, k_max)
                if feasible(k):
                    hi = k
                elif k >= k_max:
                    alloc = model.allocate(TimeScaledTrajectory(trajectory, k_max), k_max * times)
                    worst = int(np.argmax(alloc.feasibility.relative_excess))
                    raise DomainError(
                        f"no slow-down k <= {k_max:g} makes the trajectory feasible: at "
                        f"k = {k_max:g} the sample t = {times[worst]:.6g} s (original time) "
                        f"still exceeds a limit by "
                        f"{100 * alloc.feasibility.relative_excess[worst]:.3g} %"
                    )
                else:
                    lo = k
        while (hi - lo) > rtol * hi:
            mid = 0.5 * (lo + hi)
            if feasible(mid):
                hi = mid
            else:
                lo = mid
    traj = TimeScaledTrajectory(trajectory, hi)
    alloc = model.allocate(traj, hi * times)
    # The allocation's own check decides; nudge up if round-off put hi a hair short.
    for _ in range(8):
        if alloc.feasibility.ok or hi >= k_max:
            break
        hi = min(hi * (1.0 + 10 * rtol), k_max)
        traj = TimeScaledTrajectory(trajectory, hi)
        alloc = model.allocate(traj, hi * times)
    return TimeScalingResult(
        k=hi,
        duration=hi * float(times[-1] - times[0]),
        trajectory=traj,
        allocation=alloc,
        monotone_from=k_m,
        evaluations=count[0],
    )


# --------------------------------------------------------------------------------------
# closed loop: (A15)


class _PlannedInputs:
    """The allocation's torques or voltages as exact functions of time (pointwise re-solve)."""

    def __init__(self, model: AllocationModel, trajectory: Trajectory, drive: str) -> None:
        self.model, self.trajectory, self.drive = model, trajectory, drive
        self._key: float | None = None
        self._value: np.ndarray | None = None

    def values(self, t) -> np.ndarray:
        scalar = np.ndim(t) == 0
        if scalar and self._key == float(t):
            return self._value
        times = np.atleast_1d(np.asarray(t, dtype=float))
        inv = self.model._inverse(_body_motion(self.trajectory, times))
        out = inv.torques
        if self.drive == "voltage":
            out = self.model.voltages(out, inv.wheel_rates)
        if scalar:
            self._key, self._value = float(t), out[0]
            return out[0]
        return out.reshape(*np.shape(t), -1)

    def component(self, i: int) -> Callable[[Any], Any]:
        return lambda t: self.values(t)[..., i]


@dataclass(frozen=True, slots=True, eq=False)
class ClosedLoopResult:
    """The allocated inputs fed back through the forward dynamics, and how well they track.

    Attributes
    ----------
    run : DynamicRun
        The simulation (:func:`mecanum.simulate.simulate_dynamics`).
    reference_pose : ndarray, shape (N, 3)
        The trajectory's pose at the run's times.
    position_error : ndarray, shape (N,)
        |(x, y) − (x, y)_ref| [m].
    heading_error : ndarray, shape (N,)
        |ψ − ψ_ref| [rad].
    path_length : float
        ∫ |(ẋ, ẏ)| dt of the reference over the run [m].
    drive : str
        ``"torque"`` or ``"voltage"``.
    """

    run: Any
    reference_pose: np.ndarray
    position_error: np.ndarray
    heading_error: np.ndarray
    path_length: float
    drive: str

    @property
    def max_position_error(self) -> float:
        """max |Δ(x, y)| [m]."""
        return float(np.max(self.position_error))

    @property
    def relative_position_error(self) -> float:
        """max |Δ(x, y)| divided by the path length."""
        return self.max_position_error / self.path_length if self.path_length > 0 else math.inf

    @property
    def max_heading_error(self) -> float:
        """max |Δψ| [rad]."""
        return float(np.max(self.heading_error))

    def describe(self) -> str:
        """The tracking error in one line."""
        return (
            f"{self.drive} drive: max position error {self.max_position_error:.3g} m "
            f"({self.relative_position_error:.3g} of the {self.path_length:.4g} m path), "
            f"max heading error {self.max_heading_error:.3g} rad"
        )


def closed_loop(
    robot: RobotSpec,
    allocation: AllocationResult,
    *,
    method: str = "adaptive",
    drive: str | None = None,
    step: float | None = None,
    rtol: float | None = None,
) -> ClosedLoopResult:
    """Feed an allocation's torques (or voltages) into the forward dynamics and measure tracking.

    The inputs are evaluated exactly at every time the integrator asks for, by solving the
    allocation there afresh (inverse dynamics of the trajectory, then the same QP): no
    interpolation error. The run starts from the trajectory's pose and velocity at t[0] and
    is sampled on a uniform grid from t[0] to t[-1] with the allocation's mean spacing (the
    allocation's own times when they are uniform); the reference is the trajectory there.

    Parameters
    ----------
    robot : RobotSpec
        The robot simulated; usually ``allocation.robot``, another spec shows the effect of
        a model mismatch.
    allocation : AllocationResult
    method : {"adaptive", "rk4"}, default "adaptive"
    drive : {"torque", "voltage"}, optional
        Default ``"voltage"`` for a voltage-objective allocation, else ``"torque"``.
    step : float, optional
        RK4 step [s].
    rtol : float, optional
        Adaptive tolerance (default that of :func:`~mecanum.simulate.simulate_dynamics`).

    Returns
    -------
    ClosedLoopResult

    Notes
    -----
    This is feed-forward: no feedback corrects a deviation, so the error measures the
    allocation's consistency with the forward dynamics plus the integration error (A15).
    The simulation does not saturate the inputs: at infeasible samples the least-violating
    allocation still meets the dynamics and is tracked.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 11))
    >>> bool(closed_loop(preset("thesis"), res).relative_position_error < 1e-9)
    True
    """
    from mecanum.simulate import DEFAULT_RTOL, simulate_dynamics  # the layer above: on use

    if not isinstance(allocation, AllocationResult):
        raise ConfigError(
            f"allocation must be an AllocationResult, got {type(allocation).__name__}"
        )
    if drive is None:
        drive = "voltage" if allocation.objective == "voltage" else "torque"
    if drive not in ("torque", "voltage"):
        raise ConfigError(f"drive must be 'torque' or 'voltage', got {drive!r}")
    t = allocation.t
    if t.size < 2:
        raise ShapeError("closed_loop needs an allocation of at least 2 samples")
    planned = _PlannedInputs(allocation.model, allocation.trajectory, drive)
    funcs = [planned.component(i) for i in range(allocation.model.n_wheels)]
    dt = float(t[-1] - t[0]) / (t.size - 1)
    kwargs = {"torques": funcs} if drive == "torque" else {"voltages": funcs}
    run = simulate_dynamics(
        robot,
        **kwargs,
        t_start=float(t[0]),
        t_end=float(t[-1]),
        dt=dt,
        initial_pose=allocation.pose[0],
        initial_velocity_world=allocation.velocity_world[0],
        method=method,
        step=step,
        rtol=DEFAULT_RTOL if rtol is None else rtol,
    )
    traj = allocation.trajectory
    ref = traj.pose(run.t)
    pos_err = np.hypot(run.pose[:, 0] - ref[:, 0], run.pose[:, 1] - ref[:, 1])
    head_err = np.abs(run.pose[:, 2] - ref[:, 2])
    speed = np.hypot(*traj.velocity(run.t)[:, :2].T)
    length = float(_cumulative(speed, run.t)[-1])
    return ClosedLoopResult(
        run=run,
        reference_pose=ref,
        position_error=pos_err,
        heading_error=head_err,
        path_length=length,
        drive=drive,
    )
