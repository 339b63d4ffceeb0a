"""Batch dynamics: many robots, parameter sets or inputs integrated at once (compiled RK4).

A design study runs the same fixed-step RK4 as ``simulate_dynamics(..., method="rk4")``
for B robots — each with its own wheels, masses and motors, or one robot under B inputs —
in one compiled kernel (:mod:`mecanum.simulate._batch_kernels`, numba, parallel over the
cores and vectorised across robots). The kernel integrates the body twist ν (whose
equations (D7) do not depend on the pose), the heading ψ with (cos ψ, sin ψ) turned
incrementally by each stage's small angle instead of calling sin and cos, the position, the
integrated twist Θ = ∫ν dt (the wheel angles are φ₀ + J_B Θ) and the energies. It agrees
with the general model's RK4 to round-off (``tests/simulate/test_simulate_batch.py``).

Inputs are held over equal segments of the run (a zero-order hold, as a motor controller
updates its command at a fixed rate): torques or voltages of shape (n,) or (B, n) (constant),
or (B, K, n) (K segments of t_end / K each; a leading axis of 1 is shared by every robot).

Memory per robot is bounded and independent of the number of steps unless trajectories
are asked for (``dt``): see :func:`bytes_per_robot`.

The kinematic counterpart, :func:`odometry_batch` (:mod:`mecanum.simulate.batch_odometry`),
integrates B logs of sampled wheel angles at once.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, ShapeError, SimulationError
from mecanum.frames import body_to_world, world_to_body
from mecanum.geometry import RobotSpec
from mecanum.motor import DriveGains
from mecanum.simulate._integrate import DIVERGENCE_RATE, MAX_OUTPUT_ROWS, STEP_SLACK
from mecanum.simulate.batch_odometry import _per_robot, odometry_batch

__all__ = ["BatchRun", "bytes_per_robot", "odometry_batch", "simulate_batch"]

#: Largest number of robot-rows of recorded trajectories a batch run may ask for
#: (B × (t_end/dt + 1)); 10 doubles each, so at most 800 MB.
MAX_RECORDED = MAX_OUTPUT_ROWS
#: How many failed robots a SimulationError lists before "… and N more".
_LISTED = 5


@dataclass(frozen=True, slots=True)
class BatchRun:
    """The final states of B robots (and, if asked for, their decimated trajectories).

    Attributes
    ----------
    t_end, step : float
        End time [s] and the RK4 step actually used, h = t_end / n_steps [s].
    n_steps : int
    pose, velocity_world, twist_body : ndarray, shape (B, 3)
        Final (x, y, ψ) [m, m, rad]; (ẋ, ẏ, ψ̇) in the world frame; (vx, vy, ω) in the body
        frame. NaN for robots that failed (``on_failure="mask"``).
    wheel_angles, wheel_rates : ndarray, shape (B, n)
        Final φ [rad] and φ̇ [rad/s].
    kinetic_energy, input_work : ndarray, shape (B,)
        Final T [J] and W = ∫ τ·φ̇ dt [J].
    electrical_energy : ndarray, shape (B,), or None
        ∫ Σ U_i I_i dt [J], where every robot has motors.
    failed : ndarray of bool, shape (B,)
    failure_time : ndarray, shape (B,)
        When a robot's failure was detected [s] (at most ``CHECK_EVERY`` steps after it
        happened); NaN for robots that did not fail.
    failure : tuple of str
        Why each robot failed ("" if it did not).
    t : ndarray, shape (N,), or None
        Times of the recorded rows, 0, dt, …, t_end [s] (with ``dt``).
    pose_history, twist_history : ndarray, shape (B, N, 3), or None
        (x, y, ψ) and (vx, vy, ω) at the times ``t``.
    wheel_angle_history : ndarray, shape (B, N, n), or None
    work_history : ndarray, shape (B, N), or None
        W(t) [J].
    drive : str
        ``"torque"`` or ``"voltage"``.
    solver : dict
        JSON-ready settings: method, step, number of steps and of robots.
    """

    t_end: float
    step: float
    n_steps: int
    pose: np.ndarray
    velocity_world: np.ndarray
    twist_body: np.ndarray
    wheel_angles: np.ndarray
    wheel_rates: np.ndarray
    kinetic_energy: np.ndarray
    input_work: np.ndarray
    electrical_energy: np.ndarray | None
    failed: np.ndarray
    failure_time: np.ndarray
    failure: tuple[str, ...]
    t: np.ndarray | None
    pose_history: np.ndarray | None
    twist_history: np.ndarray | None
    wheel_angle_history: np.ndarray | None
    work_history: np.ndarray | None
    drive: str
    solver: dict

    @property
    def n_robots(self) -> int:
        """B, the number of robots."""
        return int(self.pose.shape[0])


def bytes_per_robot(n_wheels: int, *, n_segments: int = 1, n_records: int = 0) -> int:
    """Memory one robot of a batch takes [bytes], at most; independent of the number of steps.

    In float64 (8 bytes) per robot: the kernel's arrays — state 12, parameters 15, J_B 3n,
    motor constants 5n, status and failure step 2 (int64); the setup's — M_r 9, φ₀ n, the
    input-row index 1; the results — pose, world velocity, twist 9, wheel angles and rates
    2n, energies 3, failure flag and time 2, the failure text 1 (a pointer); 12 for the
    working arrays of the set-up and of the results (the initial twist and the heading's
    cos and sin, Θ, the world velocity's cos and sin); the inputs, K n (``n_segments`` K;
    give 0 for a table of leading axis 1, shared by every robot); with trajectories, N
    recorded rows of 10 and the histories built from them (pose 3, twist 3, wheel angles n,
    work 1). The block-local copies of the
    kernel (``CHUNK`` robots per thread) do not grow with B. Measured with tracemalloc in
    ``tests/simulate/test_simulate_batch.py``.

    Examples
    --------
    >>> bytes_per_robot(4)                      # constant inputs, final states only
    912
    >>> bytes_per_robot(4, n_segments=100)      # a 100-segment input table per robot
    4080
    >>> bytes_per_robot(4, n_records=1001)      # and a trajectory of 1,001 rows
    169080
    """
    n = int(n_wheels)
    kernel = 12 + 15 + 3 * n + 5 * n + 2
    setup = 9 + n + 1
    results = 9 + 2 * n + 3 + 2 + 1
    working = 12
    history = n_records * (10 + 3 + 3 + n + 1)
    return 8 * (kernel + setup + results + working + n * n_segments + history)


@dataclass(frozen=True, slots=True)
class _Grid:
    n_steps: int
    h: float
    record_every: int  # 0: no trajectories
    t: np.ndarray | None


def _grid(t_end: float, step: float, dt: float | None, n_robots: int) -> _Grid:
    """The steps: as ``simulate_dynamics`` cuts each output interval into equal substeps."""
    problems = []
    for key, v in (("t_end", t_end), ("step", step)) + ((("dt", dt),) if dt is not None else ()):
        try:
            good = math.isfinite(float(v)) and float(v) > 0
        except (TypeError, ValueError):
            good = False
        if not good:
            problems.append(f"{key} must be a finite number > 0 s, got {v!r}")
    if problems:
        raise ConfigError(problems=problems)
    t_end, step = float(t_end), float(step)
    dt = None if dt is None else float(dt)
    if dt is None:
        n = max(1, math.ceil(t_end / step * (1 - STEP_SLACK)))
        return _Grid(n_steps=n, h=t_end / n, record_every=0, t=None)
    intervals = round(t_end / dt)
    if intervals < 1 or abs(intervals * dt - t_end) > 1e-9 * t_end:
        raise ConfigError(
            f"t_end / dt must be a whole number of output intervals, got "
            f"{t_end:g} / {dt:g} = {t_end / dt:.9g}"
        )
    if n_robots * (intervals + 1) > MAX_RECORDED:
        raise ConfigError(
            f"{n_robots} robots × {intervals + 1} rows exceed the limit of "
            f"{MAX_RECORDED:,} recorded rows; choose a larger dt"
        )
    sub = max(1, math.ceil(dt / step * (1 - STEP_SLACK)))
    t = dt * np.arange(intervals + 1)
    t[-1] = t_end
    return _Grid(n_steps=intervals * sub, h=t_end / (intervals * sub), record_every=sub, t=t)


def _robots(robots: RobotSpec | Sequence[RobotSpec]) -> tuple[RobotSpec, ...]:
    if isinstance(robots, RobotSpec):
        return (robots,)
    out = tuple(robots)
    if not out:
        raise ShapeError("robots: give at least one robot")
    bad = [i for i, r in enumerate(out) if not isinstance(r, RobotSpec)]
    if bad:
        raise ConfigError(f"robots[{bad[0]}] is a {type(out[bad[0]]).__name__}, not a RobotSpec")
    n = out[0].n_wheels
    other = [i for i, r in enumerate(out) if r.n_wheels != n]
    if other:
        raise ShapeError(
            f"every robot of a batch needs the same number of wheels: robots[0] has "
            f"{n}, robots[{other[0]}] ({out[other[0]].name!r}) has "
            f"{out[other[0]].n_wheels}"
        )
    return out


def _inputs(values, name: str, n: int) -> np.ndarray:
    """The input table (B_u, K, n) of ``torques`` or ``voltages``."""
    given = np.asarray(values, dtype=float)
    u = given
    if u.ndim == 1:
        u = u[None, None, :]
    elif u.ndim == 2:
        u = u[:, None, :]
    if u.ndim != 3 or u.shape[-1] != n or 0 in u.shape:
        raise ShapeError(
            f"{name} must have shape (n,), (B, n) or (B, K, n) with n = {n} "
            f"wheels, got {np.shape(values)}"
        )
    if not np.all(np.isfinite(given)):
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(given))[0])
        raise ConfigError(f"{name}{list(where)} must be finite, got {given[where]}")
    return np.ascontiguousarray(u)


def _batch_size(robots: tuple[RobotSpec, ...], table: np.ndarray, initial: Sequence) -> int:
    sizes = (
        {len(robots)}
        | {table.shape[0]}
        | {np.shape(v)[0] for v in initial if v is not None and np.ndim(v) == 2}
    )
    sizes.discard(1)
    if len(sizes) > 1:
        raise ShapeError(
            f"the robots, inputs and initial states give different batch sizes "
            f"{sorted(sizes)}: each must be 1 or the same B"
        )
    return sizes.pop() if sizes else 1


@dataclass(frozen=True, slots=True)
class _Models:
    jac: np.ndarray  # (B, n, 3)
    params: np.ndarray  # (N_PARAM, B)
    mass_matrix: np.ndarray  # (B, 3, 3)
    motor: np.ndarray  # (5, B, n)
    has_motor: bool


def _models(robots: tuple[RobotSpec, ...], count: int, voltage_drive: bool) -> _Models:
    """The per-robot arrays of the kernel, one DynamicModel per distinct robot."""
    from mecanum.simulate._batch_kernels import DRAG, MASS, MINV, N_PARAM

    n = robots[0].n_wheels
    problems: list[str] = []
    slot: dict[int, int] = {}  # id(robot) → row of the distinct robots' arrays
    distinct: list[tuple] = []
    for i, robot in enumerate(robots):
        if id(robot) in slot:
            continue
        try:
            model = DynamicModel(robot)
        except ConfigError as exc:
            problems.extend(f"robots[{i}]: {p}" for p in exc.problems)
            continue
        motors = [robot.motor_of(k) for k in range(n)]
        if voltage_drive and any(m is None for m in motors):
            missing = [robot.wheels[k].name for k, m in enumerate(motors) if m is None]
            problems.append(
                f"robots[{i}] ({robot.name!r}): voltage drive needs a motor for "
                f"every wheel; wheels {', '.join(missing)} have none"
            )
            continue
        slot[id(robot)] = len(distinct)
        distinct.append((model, _motor_constants(motors)))
    if problems:
        raise ConfigError(problems=problems)
    has_motor = all(mot is not None for _, mot in distinct)
    k = len(distinct)
    jac = np.stack([m.kinematics.jacobian for m, _ in distinct])  # (k, n, 3)
    params = np.zeros((N_PARAM, k))
    params[MASS] = [m.mass.mass for m, _ in distinct]
    params[MASS + 1 : MASS + 3] = np.array([m.beta for m, _ in distinct]).T
    upper = np.triu_indices(3)  # rows 00, 01, 02, 11, 12, 22 of the symmetric matrices
    params[MINV : MINV + 6] = np.array([m.reduced_mass_inv[upper] for m, _ in distinct]).T
    motor = np.ones((5, k, n))
    for r, (_, mot) in enumerate(distinct):
        if mot is not None:
            motor[:, r] = mot
    if voltage_drive:  # D = J_Bᵀ diag(C_v) J_B: the motors' back-EMF as a drag
        drag = np.einsum("kia,ki,kib->kab", jac, motor[1], jac)
        params[DRAG : DRAG + 6] = drag[:, upper[0], upper[1]].T
    which = np.array([slot[id(r)] for r in robots])
    which = np.resize(which, count)  # one robot repeated for every input
    mass = np.array([m.reduced_mass for m, _ in distinct])
    return _Models(
        jac=np.ascontiguousarray(jac[which]),
        params=np.ascontiguousarray(params[:, which]),
        mass_matrix=mass[which],
        motor=np.ascontiguousarray(motor[:, which]),
        has_motor=has_motor,
    )


def _motor_constants(motors) -> np.ndarray | None:
    """Rows C_u, C_v, R_a, k_e, k_t,eff (5, n) at the wheels, or None if a wheel has no motor.

    C_u = η N k_t/R_a and C_v = η N² k_t k_e/R_a give τ = C_u U − C_v φ̇ at the wheel; k_e is
    the back-EMF per wheel rate (k_e N), k_t,eff the wheel torque per ampere (η N k_t).
    """
    if any(m is None for m in motors):
        return None
    gains = DriveGains.of_motors(motors)
    return np.array(
        [gains.a, gains.c, [m.resistance for m in motors],
         [m.back_emf_constant * m.gear_ratio for m in motors],
         [m.torque_constant * m.gear_ratio * m.efficiency for m in motors]]
    )  # fmt: skip


def simulate_batch(
    robots: RobotSpec | Sequence[RobotSpec],
    *,
    torques=None,
    voltages=None,
    t_end: float,
    step: float,
    dt: float | None = None,
    initial_pose=(0.0, 0.0, 0.0),
    initial_velocity_world=(0.0, 0.0, 0.0),
    initial_wheel_angles=None,
    on_failure: str = "raise",
) -> BatchRun:
    """Integrate B robots with fixed-step RK4 in one compiled, parallel kernel, (D7).

    Parameters
    ----------
    robots : RobotSpec or sequence of B RobotSpec
        Every robot needs ``body`` and the same number of wheels n; voltage drive needs a
        motor for every wheel. One robot with B inputs or initial states runs B times.
    torques, voltages : array_like, shape (n,), (B, n) or (B, K, n)
        Wheel torques τ_i [N·m] or motor voltages U_i [V]; exactly one of the two. Held
        constant, or over K equal segments of t_end / K (a zero-order hold; the number of
        steps must be a multiple of K). A leading axis of 1 is shared by every robot.
        Voltages act through each wheel's motor: τ = η N (C_u U − C_v N φ̇).
    t_end : float
        End time [s]; the run starts at t = 0.
    step : float
        Largest RK4 step [s]; the step used divides t_end (and dt) evenly.
    dt : float, optional
        Record trajectories every dt [s] (t_end / dt a whole number); default: final states
        only, in memory independent of the number of steps.
    initial_pose : shape (3,) or (B, 3)
        (x0 [m], y0 [m], ψ0 [rad]).
    initial_velocity_world : shape (3,) or (B, 3)
        (ẋ0, ẏ0, ψ̇0) [m/s, m/s, rad/s]; the wheel rates start consistent with the constraints.
    initial_wheel_angles : shape (n,) or (B, n), optional
        φ0 [rad], default 0.
    on_failure : {"raise", "mask"}
        A robot that diverges (a wheel rate above 1e5 rad/s), becomes non-finite or turns too
        fast for the step (|ω| h > 0.25 rad) raises SimulationError, or (``"mask"``) is
        reported in ``failed`` with NaN results while the others complete.

    Returns
    -------
    BatchRun

    Raises
    ------
    ConfigError
        Missing mass properties or motors, non-finite or non-positive times, inputs whose
        segments do not fit the steps.
    ShapeError
        Inputs or initial states of the wrong shape; robots with different numbers of wheels.
    SimulationError
        With ``on_failure="raise"``: which robots failed, why and when.

    Notes
    -----
    Memory: at most :func:`bytes_per_robot` per robot (912 bytes for four wheels under
    constant inputs), nothing per step unless ``dt`` asks for trajectories. The first call
    in a fresh environment compiles the kernel (a few seconds, then cached on disk).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> M = np.array([[1e-4] * 4, [2e-4] * 4])          # two runs of the thesis robot
    >>> run = simulate_batch(preset("thesis"), torques=M, t_end=1.0, step=1e-3)
    >>> m, J, R = 0.8 + 4 * 0.02, 1e-6, 0.01           # x = 2 M t² / (R (m + 4 J / R²))
    >>> bool(np.allclose(run.pose[:, 0], 2 * M[:, 0] / (R * (m + 4 * J / R**2)), rtol=1e-12))
    True
    """
    if (torques is None) == (voltages is None):
        raise ConfigError("give exactly one of torques or voltages")
    if on_failure not in ("raise", "mask"):
        raise ConfigError(f"on_failure must be 'raise' or 'mask', got {on_failure!r}")
    drive = "torque" if torques is not None else "voltage"
    specs = _robots(robots)
    n = specs[0].n_wheels
    table = _inputs(torques if torques is not None else voltages, f"{drive}s", n)
    initial = (initial_pose, initial_velocity_world, initial_wheel_angles)
    count = _batch_size(specs, table, initial)
    if len(specs) not in (1, count):
        raise ShapeError(f"give 1 or {count} robots, got {len(specs)}")
    pose0 = _per_robot("initial_pose", initial_pose, 3, count)
    vel0 = _per_robot("initial_velocity_world", initial_velocity_world, 3, count)
    phi0 = (
        np.zeros((count, n))
        if initial_wheel_angles is None
        else _per_robot("initial_wheel_angles", initial_wheel_angles, n, count)
    )
    grid = _grid(t_end, step, dt, count)
    segments = table.shape[1]
    if grid.n_steps % segments:
        raise ConfigError(
            f"{drive}s: {segments} input segments need a number of steps that "
            f"is a multiple of {segments}, got {grid.n_steps} steps of "
            f"{grid.h:.9g} s; choose step (and dt) so that t_end / {segments} "
            "is a whole number of steps"
        )
    models = _models(specs, count, drive == "voltage")
    return _run(models, table, pose0, vel0, phi0, grid, drive, n, count, on_failure, t_end)


def _run(
    models: _Models,
    table,
    pose0,
    vel0,
    phi0,
    grid: _Grid,
    drive: str,
    n: int,
    count: int,
    on_failure: str,
    t_end: float,
) -> BatchRun:
    from mecanum.simulate import _batch_kernels as K

    nu0 = world_to_body(vel0, pose0[:, 2])
    state = np.zeros((K.N_STATE, count))
    state[[K.X, K.Y, K.PSI]] = pose0.T
    state[[K.VX, K.VY, K.W]] = nu0.T
    u_index = np.zeros(count, dtype=np.int64) if table.shape[0] == 1 else np.arange(count)
    n_rec = (grid.n_steps // grid.record_every + 1) if grid.record_every else 1
    records = np.zeros((count if grid.record_every else 1, n_rec, K.N_RECORD))
    status = np.zeros(count, dtype=np.int64)
    fail_step = np.zeros(count, dtype=np.int64)
    K.rk4_batch(
        state,
        models.params,
        table,
        u_index,
        models.jac,
        models.motor,
        grid.n_steps,
        grid.h,
        grid.n_steps // table.shape[1],
        drive == "voltage",
        models.has_motor,
        grid.record_every,
        records,
        DIVERGENCE_RATE,
        status,
        fail_step,
    )
    failed = status != K.OK
    failure_time = np.where(failed, fail_step * grid.h, np.nan)
    reasons = tuple(
        _reason(int(s), float(tt), grid.h) for s, tt in zip(status, failure_time, strict=True)
    )
    if on_failure == "raise" and np.any(failed):
        _raise(reasons, failed, count)
    jac = models.jac
    nu = state[[K.VX, K.VY, K.W]].T.copy()
    pose = state[[K.X, K.Y, K.PSI]].T.copy()
    theta = np.stack([state[K.TX], state[K.TY], pose[:, 2] - pose0[:, 2]], axis=1)
    phi = phi0 + np.einsum("bij,bj->bi", jac, theta)
    rates = np.einsum("bij,bj->bi", jac, nu)
    ke = 0.5 * np.einsum("bi,bij,bj->b", nu, models.mass_matrix, nu)
    work = state[K.WORK].copy()
    elec = state[K.ELEC].copy() if models.has_motor else None
    hist = _histories(records, pose0, phi0, jac, grid) if grid.record_every else (None,) * 4
    if np.any(failed):
        for a in (pose, nu, phi, rates, ke, work, elec, *hist):
            if a is not None:
                a[failed] = np.nan
    return BatchRun(
        t_end=float(t_end), step=grid.h, n_steps=grid.n_steps, pose=pose,
        velocity_world=body_to_world(nu, pose[:, 2]), twist_body=nu, wheel_angles=phi,
        wheel_rates=rates, kinetic_energy=ke, input_work=work, electrical_energy=elec,
        failed=failed, failure_time=failure_time, failure=reasons, t=grid.t,
        pose_history=hist[0], twist_history=hist[1], wheel_angle_history=hist[2],
        work_history=hist[3], drive=drive,
        solver={"method": "rk4", "step_s": grid.h, "n_steps": grid.n_steps,
                "n_robots": count, "engine": "compiled batch (heading-free)"},
    )  # fmt: skip


def _histories(records, pose0, phi0, jac, grid: _Grid):
    """(pose, twist, wheel angles, work) histories of the recorded rows (B, N, 10)."""
    pose = records[:, :, 0:3].copy()
    twist = records[:, :, 3:6].copy()
    theta = np.concatenate([records[:, :, 6:8], pose[:, :, 2:3] - pose0[:, None, 2:3]], axis=2)
    phi = phi0[:, None, :] + np.einsum("bij,btj->bti", jac, theta)
    return pose, twist, phi, records[:, :, 8].copy()


def _reason(status: int, at: float, h: float) -> str:
    from mecanum.simulate import _batch_kernels as K

    if status == K.OK:
        return ""
    when = f"detected at t = {at:.9g} s (checked every {K.CHECK_EVERY} steps)"
    if status == K.DIVERGED:
        return f"the run diverges: a wheel rate exceeds {DIVERGENCE_RATE:g} rad/s, {when}"
    if status == K.NONFINITE:
        return f"the state became non-finite, {when}"
    return (
        f"the robot turns too fast for the step: |ω| h > {0.5 * K.TURN_LIMIT:g} rad "
        f"(h = {h:.9g} s), {when}; choose a smaller step"
    )


def _raise(reasons: tuple[str, ...], failed: np.ndarray, count: int) -> None:
    idx = np.flatnonzero(failed)
    lines = [f"{idx.size} of {count} robots failed"]
    lines += [f"robot {i}: {reasons[i]}" for i in idx[:_LISTED]]
    if idx.size > _LISTED:
        lines.append(f"… and {idx.size - _LISTED} more (on_failure='mask' returns the others)")
    raise SimulationError("; ".join(lines))
