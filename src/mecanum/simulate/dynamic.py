"""Dynamic runs: the robot driven by wheel torques, or by motor voltages through the motor model.

The state is the pose (x, y, ψ), the wheel angles φ, the body twist ν and two
energy integrals (the wheels' input work and the electrical energy drawn). The
twist obeys the reduced equations M_r ν̇ + c(ν) = J_Bᵀ τ of
``docs/theory/dynamics.md`` (D7); the pose follows from (ẋ, ẏ) = R(ψ)(vx, vy),
ψ̇ = ω, and the wheel angles from φ̇ = J_B ν, so the roller constraints hold
exactly at every step. What integration error remains is measured and reported
(:attr:`DynamicRun.checks`): the power balance T(t) − T(0) = ∫ τ·φ̇ dt and the
drift of the integrable relations of (K9), ψ − ψ0 = k·(φ − φ0) and w·(φ − φ0) = 0.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mecanum._columns import drive_wheel_groups, motion_columns
from mecanum._validation import as_float_array
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, ShapeError, SimulationError
from mecanum.frames import body_to_world, world_to_body
from mecanum.geometry import RobotSpec
from mecanum.integrate.limits import DIVERGENCE_RATE, STEP_SLACK, check_step
from mecanum.motor import DriveFriction, DriveGains
from mecanum.simulate import _kernels_engine
from mecanum.simulate._equations import drive_rhs
from mecanum.simulate._integrate import (
    ATOL_FRACTION,
    DEFAULT_RTOL,
    initial_angles,
    output_times,
)

__all__ = ["DynamicRun", "simulate_dynamics"]


TimeFunction = Callable[[float], float]


@dataclass(frozen=True, slots=True)
class DynamicRun:
    """A dynamic motion sampled at the output times (time-major arrays).

    Attributes
    ----------
    t : ndarray, shape (N,)
    pose, velocity_world, twist_body : ndarray, shape (N, 3)
        (x, y, ψ); (ẋ, ẏ, ψ̇) in the world frame; (vx, vy, ω) in the body frame.
    wheel_angles, wheel_rates : ndarray, shape (N, n)
        φ [rad], φ̇ [rad/s].
    torques : ndarray, shape (N, n)
        Wheel torques τ [N·m].
    voltages, currents : ndarray, shape (N, n), or None
        Motor voltages [V] and armature currents [A], where the robot has motors.
    traction : ndarray, shape (N, n)
        λ_i [N], the ground force on wheel i along its roller axis.
    kinetic_energy, input_work : ndarray, shape (N,)
        T [J] and W = ∫ τ·φ̇ dt [J] (with friction, the drive's work ∫ τ_d·φ̇ dt).
    electrical_energy : ndarray, shape (N,), or None
        ∫ Σ U_i I_i dt [J], where the robot has motors.
    robot : RobotSpec
    drive : str
        ``"torque"`` or ``"voltage"``.
    solver : dict
        JSON-ready solver settings.
    checks : dict
        JSON-ready accuracy figures: ``power_balance_error`` (max |ΔT − W + D| relative to
        max(|ΔT|, |W|, T0-scale)), ``heading_drift_rad``, ``compatibility_drift_rad``.
    friction_work : ndarray, shape (N,), or None
        D = ∫ τ_f·φ̇ dt [J] of the wheel friction, where the run has one (T − T0 = W − D).
    """

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    twist_body: np.ndarray
    wheel_angles: np.ndarray
    wheel_rates: np.ndarray
    torques: np.ndarray
    voltages: np.ndarray | None
    currents: np.ndarray | None
    traction: np.ndarray
    kinetic_energy: np.ndarray
    input_work: np.ndarray
    electrical_energy: np.ndarray | None
    robot: RobotSpec
    drive: str
    solver: dict
    checks: dict
    friction_work: np.ndarray | None = None

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of the public contract, in order (``docs/formats.md``)."""
        cols = motion_columns(self.t, self.pose, self.velocity_world, drive_wheel_groups(self))
        cols["kinetic_energy_J"] = self.kinetic_energy
        cols["input_work_J"] = self.input_work
        if self.friction_work is not None:
            cols["friction_work_J"] = self.friction_work
        if self.electrical_energy is not None:
            cols["electrical_energy_J"] = self.electrical_energy
        return cols


def _motors(robot: RobotSpec, required: bool):
    motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
    missing = [robot.wheels[i].name for i, m in enumerate(motors) if m is None]
    if missing:
        if required:
            raise ConfigError(
                f"robot {robot.name!r}: voltage drive needs a motor for every wheel; wheels "
                f"{', '.join(missing)} have none: add [motor] (or [wheels.motor]) with "
                "nominal_voltage_V and either the datasheet values (nominal_torque_Nm, "
                "nominal_speed_rad_s, stall_torque_Nm) or the electrical constants "
                "(resistance_ohm, torque_constant_Nm_A)"
            )
        return None
    return motors


def simulate_dynamics(
    robot: RobotSpec,
    *,
    torques: Sequence[TimeFunction] | None = None,
    voltages: Sequence[TimeFunction] | None = None,
    t_end: float,
    dt: float,
    t_start: float = 0.0,
    initial_pose=(0.0, 0.0, 0.0),
    initial_velocity_world=(0.0, 0.0, 0.0),
    initial_wheel_angles=None,
    method: str = "adaptive",
    step: float | None = None,
    rtol: float = DEFAULT_RTOL,
    compiled: bool = True,
    friction: DriveFriction | None = None,
) -> DynamicRun:
    """Integrate the robot's dynamics under wheel torques or motor voltages, (D7).

    Parameters
    ----------
    robot : RobotSpec
        Needs ``body``; voltage drive needs a motor for every wheel.
    torques, voltages : sequence of n callables
        τ_i(t) [N·m] or U_i(t) [V]; exactly one of the two. Voltages act through
        each wheel's motor: τ = η N (C_u U − C_v N φ̇) (:class:`mecanum.motor.MotorSpec`).
    t_end, dt, t_start : float
        End time, output interval and start time [s].
    initial_pose : 3 floats
        (x0 [m], y0 [m], ψ0 [rad]).
    initial_velocity_world : 3 floats
        (ẋ0, ẏ0, ψ̇0); the wheel rates start consistent with the constraints.
    initial_wheel_angles : n floats, optional
    method : {"adaptive", "rk4"}
        Adaptive DOP853 (``rtol``), or fixed-step RK4 with ``step`` [s].
    compiled : bool, default True
        With ``method="rk4"``, run the compiled kernel (numba); False runs the same
        RK4 in Python (the reference the kernel is tested against). Where ``make install``
        has compiled the kernel ahead of time for today's source
        (:mod:`mecanum.simulate._kernels_build`), every run takes that module, which loads
        without numba. Otherwise the first short run of
        a process that has not loaded numba runs the kernel's arithmetic on plain Python
        floats instead, with the same results bit for bit, because that ends before numba
        would have loaded: under torques the twist-split RK4 of
        :mod:`mecanum.simulate._twist_rk4` (up to ``TWIST_MAX_STEPS`` substeps), under
        voltages the kernel's loop (up to ``_plain.PLAIN_MAX_WORK`` substeps × wheels: 10 s
        at 1 kHz of four wheels); ``solver["engine"]`` says which ran ("ahead-of-time",
        "compiled" or "python").
        A run with ``friction`` takes the Python RK4.
    friction : DriveFriction, optional
        Wheel friction τ_f(φ̇) = τ_c tanh(φ̇/ω_s) + b φ̇, subtracted from the drive's
        torques τ_d (given, or the motors'): the wheels get τ = τ_d − τ_f(φ̇). Its work
        is :attr:`DynamicRun.friction_work`. Default: with voltages, the robot's
        :attr:`~mecanum.geometry.RobotSpec.wheel_friction` (the robot file's
        ``[wheel_friction]``; ``DriveFriction()`` runs without it); with torques, none —
        a given torque is the net torque at the wheel, as the inverse dynamics and the
        allocation compute it (``docs/theory/calibration.md``, "Friction in the dynamics").

    Returns
    -------
    DynamicRun

    Raises
    ------
    ConfigError
        Missing mass properties or motors, wrong number of inputs.
    SimulationError
        Non-finite or diverging state, or an integrator failure, with the time.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> run = simulate_dynamics(preset("thesis"), torques=[lambda t: 1e-4] * 4, t_end=1.0, dt=0.5)
    >>> m, J, R = 0.8 + 4 * 0.02, 1e-6, 0.01        # x = 2 M t² / (R (m + 4 J / R²))
    >>> bool(abs(run.pose[-1, 0] - 2e-4 / (R * (m + 4 * J / R**2))) < 1e-12)
    True
    """
    if (torques is None) == (voltages is None):
        raise ConfigError("give exactly one of torques or voltages")
    model = DynamicModel(robot)
    kin = model.kinematics
    n = model.n_wheels
    J = kin.jacobian
    drive = "torque" if torques is not None else "voltage"
    funcs = tuple(torques if torques is not None else voltages)
    if len(funcs) != n:
        raise ConfigError(f"{len(funcs)} {drive} function(s) given for {n} wheels")
    if friction is None and drive == "voltage":
        friction = robot.wheel_friction
    motors = _motors(robot, required=drive == "voltage")
    gains = DriveGains.of_motors(motors) if motors is not None else None
    if motors is not None:
        cu, cv = gains.a, gains.c
    t = output_times(t_start, t_end, dt)
    pose0 = as_float_array("initial_pose", initial_pose, 3)
    vel0 = as_float_array("initial_velocity_world", initial_velocity_world, 3)
    if pose0.shape != (3,) or vel0.shape != (3,):
        raise ShapeError("initial_pose and initial_velocity_world must have shape (3,)")
    nu0 = world_to_body(vel0, pose0[2])
    phi0 = initial_angles(n, initial_wheel_angles)
    Minv = model.reduced_mass_inv
    m_tot, (bx, by) = model.mass.mass, model.beta

    def inputs(tt) -> np.ndarray:
        return np.array([float(f(tt)) for f in funcs])

    def wheel_torque(u, rates):
        return u if drive == "torque" else cu * u - cv * rates

    equations = drive_rhs(
        model, voltage_drive=drive == "voltage", gains=gains, motors=motors, friction=friction
    )

    def rhs(tt, y):
        return equations(tt, y, inputs(tt))

    y0 = np.concatenate([pose0, phi0, nu0, [0.0, 0.0] if friction is None else [0.0] * 3])
    rmin = min(w.radius for w in robot.wheels)
    # Component scales for the absolute tolerances: lengths by the wheel radius, angles
    # by 1 rad, speeds by the speed the wheels reach at 1 rad/s, energies by 1e-6 of the
    # kinetic energy at that speed — so a 20 mm robot is resolved as well as a 1 m one.
    vscale = rmin
    escale = max(model.kinetic_energy(np.array([vscale, vscale, 1.0])), 1e-30)
    scale = np.concatenate(
        [[rmin, rmin, 1.0], np.ones(n), [vscale, vscale, 1.0], [escale] * (y0.size - 6 - n)]
    )
    if method == "rk4" and compiled and friction is None:
        y, info = _rk4_compiled(
            y0,
            t,
            step,
            funcs,
            J,
            Minv,
            m_tot,
            bx,
            by,
            drive == "voltage",
            cu if motors is not None else np.zeros(n),
            cv if motors is not None else np.zeros(n),
            motors,
        )
    else:
        # the driver and its guards, loaded here: a compiled run needs neither
        from mecanum.integrate.guards import Divergence, FiniteDerivative, InputsAfterStart, Stall
        from mecanum.integrate.ivp import solve, solver_for

        solver = solver_for(method, step=step, rtol=rtol, atol=ATOL_FRACTION * rtol * scale)
        guards = (Stall(), InputsAfterStart(), Divergence(slice(3, 3 + n)), FiniteDerivative())
        sol = solve(rhs, y0, t, solver=solver, guards=guards)
        y, info = sol.y, sol.info

    nu = y[:, 3 + n : 6 + n]
    rates = nu @ J.T
    u = np.array([np.broadcast_to(np.asarray(f(t), dtype=float), t.shape) for f in funcs]).T
    tau = tau_d = wheel_torque(u, rates)
    if friction is not None:
        tau = tau_d - friction.torque(rates)
    nu_dot = (tau @ J - model.bias(nu)) @ Minv.T
    traction = model.traction_forces(nu_dot, tau)
    volts = amps = energy = None
    if motors is not None:
        volts = np.stack([m.voltage_for(tau_d[:, i], rates[:, i]) for i, m in enumerate(motors)], 1)
        amps = np.stack([m.current(volts[:, i], rates[:, i]) for i, m in enumerate(motors)], 1)
        energy = y[:, 7 + n]
    ke = model.kinetic_energy(nu)
    work = y[:, 6 + n]
    lost = y[:, 8 + n] if friction is not None else None
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(traction))):
        row = int(np.argmax(~np.all(np.isfinite(y), axis=1)))
        raise SimulationError(f"non-finite state at t = {t[row]:.9g} s")
    return DynamicRun(
        t=t,
        pose=y[:, :3],
        velocity_world=body_to_world(nu, y[:, 2]),
        twist_body=nu,
        wheel_angles=y[:, 3 : 3 + n],
        wheel_rates=rates,
        torques=tau,
        voltages=volts,
        currents=amps,
        traction=traction,
        kinetic_energy=ke,
        input_work=work,
        electrical_energy=energy,
        robot=robot,
        drive=drive,
        solver=info,
        checks=_checks(model, y, ke, work, n, lost),
        friction_work=lost,
    )


def sample_inputs(func: TimeFunction, times: np.ndarray) -> np.ndarray:
    """``func`` at every time of ``times``: vectorised when it accepts arrays, else pointwise."""
    try:
        with np.errstate(all="ignore"):
            values = np.asarray(func(times), dtype=float)
        if values.shape == ():
            return np.full(times.shape, float(values))
        if values.shape == times.shape:
            return values
    except (TypeError, ValueError):
        pass
    return np.array([float(func(tt)) for tt in times])


def _tabulate(func: TimeFunction, times: np.ndarray) -> np.ndarray:
    """``func`` at ``times`` for the compiled RK4; an :class:`Expression` unchecked (the
    caller finds the first non-finite value and reports it with the state reached)."""
    evaluate = getattr(func, "evaluate", None)
    if evaluate is not None:
        return np.broadcast_to(np.asarray(evaluate(times, check=False), dtype=float), times.shape)
    with np.errstate(all="ignore"):
        return sample_inputs(func, times)


def _input_failure(funcs, stop, times, mids, u_start, u_mid) -> str:
    """Which input is not finite where RK4 step ``stop`` needs it, and at which time."""
    if not np.all(np.isfinite(u_mid[stop])):
        when, values = mids[stop], u_mid[stop]
    else:
        when, values = times[stop + 1], u_start[stop + 1]
    i = int(np.flatnonzero(~np.isfinite(values))[0])
    name = getattr(funcs[i], "name", f"input {i + 1}")
    text = getattr(funcs[i], "text", None)
    what = f"{name}: {text!r}" if text is not None else name
    return f"{what} is not finite at t = {when:.9g} (value {values[i]})"


def _substep_grid(t: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """RK4 substep boundaries (S + 1,) for the output times ``t``, and flags (S + 1,) True at
    output rows.

    Each interval [t_k, t_k+1] is cut into m_k = max(1, ⌈(t_k+1 − t_k)/step⌉) equal substeps
    t_k + j h_k, the last one exactly t_k+1 — the substeps of :class:`mecanum.simulate.ivp.RK4`
    (``tests/simulate/test_rk4_grid.py``). Vectorised: a loop over the output
    intervals cost 3 µs each, most of a short compiled run.
    """
    span = np.diff(t)
    m = np.maximum(1, np.ceil(span / step * (1 - STEP_SLACK))).astype(np.int64)
    h = span / m
    ends = np.cumsum(m)
    owner = np.repeat(np.arange(span.size), m)
    j = np.arange(1, ends[-1] + 1) - np.repeat(ends - m, m)
    times = np.empty(ends[-1] + 1)
    times[0] = t[0]
    times[1:] = t[owner] + h[owner] * j
    times[ends] = t[1:]
    rec = np.zeros(times.size, dtype=bool)
    rec[0] = True
    rec[ends] = True
    return times, rec


#: Runs of this process that took the plain-float RK4 (:mod:`mecanum.simulate._plain`).
_PLAIN_RUNS = 0


def _rk4_compiled(y0, t, step, funcs, J, Minv, m_tot, bx, by, voltage_drive, cu, cv, motors):
    """Fixed-step RK4 through the compiled kernel; same substeps as the Python RK4."""
    check_step(step)  # what RK4(step) checks
    global _PLAIN_RUNS
    times, rec = _substep_grid(t, step)
    steps = times.size - 1
    aot = _kernels_engine.compiled()
    if aot is not None:
        # The kernel compiled ahead of time (make install): numba's bits, loaded in about a
        # millisecond without numba, so every run takes it, the first one too; the engines
        # below are not even imported.
        kernel, engine = aot, "ahead-of-time"
    else:
        from mecanum.simulate import _plain, _twist_rk4

        if voltage_drive:
            short, plain = steps * J.shape[0] <= _plain.PLAIN_MAX_WORK, _plain
        else:  # torques: the twist-split RK4, several times quicker than the plain copy
            short, plain = steps <= _twist_rk4.TWIST_MAX_STEPS, _twist_rk4
        if short and _PLAIN_RUNS == 0 and "mecanum.simulate._kernels" not in sys.modules:
            # A one-shot short run (the command line's): the same arithmetic on Python
            # floats ends before numba would have loaded. A second run in the same process
            # loads the compiled kernel, so that a loop of runs pays numba's load once.
            _PLAIN_RUNS += 1
            kernel, engine = plain, "python"
        else:
            from mecanum.simulate import _kernels  # numba: loaded only for long compiled runs

            kernel, engine = _kernels, "compiled"
    mids = times[:-1] + 0.5 * np.diff(times)
    n = J.shape[0]
    for f in funcs:  # a non-finite input at an output time is invalid input (exit 2)
        sample_inputs(f, t)
    u_start = np.stack([_tabulate(f, times) for f in funcs], axis=1)
    u_mid = np.stack([_tabulate(f, mids) for f in funcs], axis=1)
    # RK4 step s uses the inputs at substep s, at its midpoint and at substep s + 1: the
    # first step that meets a non-finite input is not taken, the run stops at its start.
    blocked = ~np.all(np.isfinite(u_start[1:]), axis=1) | ~np.all(np.isfinite(u_mid), axis=1)
    stop = int(np.argmax(blocked)) if np.any(blocked) else None
    if stop is not None:
        failure = _input_failure(funcs, stop, times, mids, u_start, u_mid)
        rec = rec[: stop + 1].copy()
        rec[-1] = True
        times, u_start, u_mid = times[: stop + 1], u_start[: stop + 1], u_mid[:stop]
    has_motor = motors is not None
    if has_motor:
        ra = np.array([mo.resistance for mo in motors])
        ken = np.array([mo.back_emf_constant * mo.gear_ratio for mo in motors])
        kteff = np.array([mo.torque_constant * mo.gear_ratio * mo.efficiency for mo in motors])
    else:
        ra = ken = kteff = np.ones(n)
    # Every array C-contiguous float64 (bool): the ahead-of-time kernel has that one signature
    # (_kernels_build) and its module does not check the layout. No copies: they already are.
    rows, status, reached = kernel.rk4_dynamics(
        np.ascontiguousarray(y0, dtype=float),
        np.ascontiguousarray(times, dtype=float),
        np.ascontiguousarray(u_start, dtype=float),
        np.ascontiguousarray(u_mid, dtype=float),
        np.ascontiguousarray(rec, dtype=bool),
        np.ascontiguousarray(J, dtype=float),
        np.ascontiguousarray(Minv, dtype=float),
        float(m_tot),
        float(bx),
        float(by),
        bool(voltage_drive),
        np.ascontiguousarray(cu, dtype=float),
        np.ascontiguousarray(cv, dtype=float),
        has_motor,
        np.ascontiguousarray(ra, dtype=float),
        np.ascontiguousarray(ken, dtype=float),
        np.ascontiguousarray(kteff, dtype=float),
        float(DIVERGENCE_RATE),
    )
    if status != _kernels_engine.OK:
        from mecanum.integrate.guards import format_state

        at = times[min(reached, times.size - 1)]
        state = rows[-1, :3] if rows.shape[0] else y0[:3]
        when = times[np.flatnonzero(rec)[rows.shape[0] - 1]] if rows.shape[0] else times[0]
        what = (
            f"the run diverges: a wheel rate exceeds {DIVERGENCE_RATE:g} rad/s"
            if status == _kernels_engine.DIVERGED
            else "the state became non-finite"
        )
        raise SimulationError(
            f"{what} at t = {at:.9g} s (last output row t = {when:.9g} s: "
            f"pose {format_state(state)})"
        )
    if stop is not None:
        from mecanum.integrate.guards import format_state

        raise SimulationError(
            f"{failure}, reached while integrating (state at "
            f"t = {times[-1]:.9g} s: {format_state(rows[-1])})"
        )
    return rows, {"method": "rk4", "step_s": step, "nfev": 4 * (times.size - 1), "engine": engine}


def _checks(
    model: DynamicModel,
    y: np.ndarray,
    ke: np.ndarray,
    work: np.ndarray,
    n: int,
    lost: np.ndarray | None = None,
) -> dict:
    """Accuracy figures of a run: power balance and the drift of the integrable relations."""
    d_ke = ke - ke[0]
    spent = d_ke if lost is None else d_ke + lost  # the drive's work: T − T0 + D = W
    # The energy scale includes T itself: a coasting run (ΔT = W = 0) is not measured
    # against round-off.
    scale = max(np.max(np.abs(d_ke)), np.max(np.abs(work)), np.max(np.abs(ke)), 1e-300)
    kin = model.kinematics
    dphi = y[:, 3 : 3 + n] - y[0, 3 : 3 + n]
    dpsi = y[:, 2] - y[0, 2]
    # (K9): ω = (P φ̇)_ω with P the least-squares inverse of J_B, so ψ − ψ0 = P_ω (φ − φ0).
    P = kin.solver(tuple(range(n)))
    heading = np.abs(dpsi - dphi @ P[2])
    compat = np.abs(dphi @ kin.compatibility.T) if kin.compatibility.size else np.zeros(1)
    return {
        "power_balance_error": float(np.max(np.abs(spent - work)) / scale),
        "heading_drift_rad": float(np.max(heading)),
        "compatibility_drift_rad": float(np.max(compat)),
    }
