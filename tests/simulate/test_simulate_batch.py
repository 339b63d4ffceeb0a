"""Batch dynamics: the heading-free compiled kernel against the general model, closed forms,
conservation, invariances, its floating-point count and its memory bound."""

from __future__ import annotations

import math
import tracemalloc

import numba
import numpy as np
import pytest
from numba import njit, prange

from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, ShapeError, SimulationError
from mecanum.frames import world_to_body
from mecanum.geometry import BodySpec, RobotSpec, kiwi, mecanum_robot, preset
from mecanum.motor import MAXON_DCX16S
from mecanum.simulate import _batch_kernels as K
from mecanum.simulate import odometry, simulate_dynamics
from mecanum.simulate.batch import bytes_per_robot, odometry_batch, simulate_batch
from robots import driven_off_centre_robot as off_centre_robot

#: The batch kernel and simulate_dynamics(method="rk4") run the same RK4 stages; they differ
#: by the order of sums, fused multiply-adds and the heading's rotation products instead of
#: libm cos/sin (each ≤ a few ulp per step). Over ≤ 3,000 steps that accumulates to ~1e-14
#: relative (measured 1e-16 … 5e-14); 1e-12 leaves a factor 20 for unlucky cancellations.
ROUND_OFF = 1e-12
#: RK4's global error on the closed forms below, h = 1 ms on motions whose time scale is
#: ≥ 0.1 s: ~(h/T)⁴ ≈ 1e-8 at worst, measured ≤ 1e-11; the bound is the truncation error.
RK4_TRUNCATION = 1e-9
#: _turn's polynomials are below half an ulp of 1 for |a| ≤ 0.5 (module docstring); Estrin's
#: evaluation and the final rotation add a few roundings: 4 ulp of 1.
TURN_ULPS = 4 * np.finfo(float).eps
STEP = 1e-3
#: 20× more steps may not add memory: the peak may move only by allocator noise (the same
#: arrays allocated again), a few per cent.
STEPS_COST_NOTHING = 1.05


def lopsided_robot() -> RobotSpec:
    """Asymmetric layout l1 ≠ l2, d1 ≠ d2, small SI values (a 20 mm wheel)."""
    return mecanum_robot(
        l1=0.15, l2=0.05, d1=0.09, d2=0.03, radius=0.01, roller_angles_deg=(45, -30, -60, 45),
        body=BodySpec(mass=0.7, inertia=2e-3), wheel_mass=0.03, wheel_inertia_axle=2e-6,
        wheel_inertia_vertical=1e-6, motor=MAXON_DCX16S,
    )  # fmt: skip


def rel(a, b) -> float:
    """‖a − b‖∞ / ‖b‖∞."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def general(robot, values, drive, t_end, dt, **initial):
    funcs = [lambda t, v=v: v + 0 * t for v in values]
    return simulate_dynamics(robot, **{f"{drive}s": funcs}, t_end=t_end, dt=dt, method="rk4",
                             step=STEP, **initial)  # fmt: skip


def assert_agrees(run, b, ref, *, electrical=True):
    """Batch robot b against a general-model run: final state and recorded rows."""
    pairs = [(run.pose[b], ref.pose[-1]), (run.twist_body[b], ref.twist_body[-1]),
             (run.velocity_world[b], ref.velocity_world[-1]),
             (run.wheel_angles[b], ref.wheel_angles[-1]),
             (run.wheel_rates[b], ref.wheel_rates[-1]),
             (run.input_work[b], ref.input_work[-1]),
             (run.kinetic_energy[b], ref.kinetic_energy[-1])]  # fmt: skip
    if electrical:
        pairs.append((run.electrical_energy[b], ref.electrical_energy[-1]))
    if run.t is not None:
        np.testing.assert_allclose(run.t, ref.t, rtol=1e-15, atol=1e-15)
        pairs += [(run.pose_history[b], ref.pose), (run.twist_history[b], ref.twist_body),
                  (run.wheel_angle_history[b], ref.wheel_angles),
                  (run.work_history[b], ref.input_work)]  # fmt: skip
    for k, (a, c) in enumerate(pairs):
        assert rel(a, c) < ROUND_OFF, (b, k, rel(a, c))


def test_torque_drive_mixed_robots_equal_the_general_model():
    robots = [preset("thesis"), off_centre_robot(), lopsided_robot()]
    tau = np.array([[1e-4, 2e-4, -1e-4, 3e-4], [0.1, 0.05, -0.03, 0.08],
                    [2e-4, -1e-4, 1.5e-4, 1e-4]])  # fmt: skip
    pose0 = np.array([[0.0, 0.0, 0.3], [1.0, 2.0, -2.0], [-0.5, 0.2, 4.0]])
    vel0 = np.array([[0.01, 0.0, 0.5], [0.1, -0.2, 1.0], [0.0, 0.05, -3.0]])
    phi0 = np.array([[0.0, 0.1, 0.2, 0.3], [1.0, -1.0, 2.0, 0.0], [0.0] * 4])
    run = simulate_batch(robots, torques=tau, t_end=3.0, step=STEP, dt=0.5, initial_pose=pose0,
                         initial_velocity_world=vel0, initial_wheel_angles=phi0)  # fmt: skip
    assert run.n_robots == 3 and run.n_steps == 3000 and not run.failed.any()
    for b, robot in enumerate(robots):
        ref = general(
            robot,
            tau[b],
            "torque",
            3.0,
            0.5,
            initial_pose=pose0[b],
            initial_velocity_world=vel0[b],
            initial_wheel_angles=phi0[b],
        )
        assert abs(ref.pose[-1, 2] - pose0[b, 2]) > 0.1  # the robot turns
        assert_agrees(run, b, ref, electrical=b > 0)


def test_voltage_drive_equals_the_general_model():
    robots = [preset("thesis"), off_centre_robot(), lopsided_robot()]
    volts = np.array([[6.0, 5.0, 4.0, 6.0], [3.0, -2.0, 1.0, 6.0], [-4.0, 6.0, 2.0, 1.0]])
    run = simulate_batch(robots, voltages=volts, t_end=2.0, step=STEP, dt=0.25)
    for b, robot in enumerate(robots):
        assert_agrees(run, b, general(robot, volts[b], "voltage", 2.0, 0.25))


def test_three_omni_wheels_equal_the_general_model():
    robot = kiwi(body=BodySpec(mass=1.5, inertia=0.02), wheel_mass=0.1, wheel_inertia_axle=1e-4,
                 wheel_inertia_vertical=5e-5)  # fmt: skip
    tau = np.array([[0.02, -0.01, 0.015], [0.0, 0.0, 0.0]])
    vel0 = [[0.0, 0.0, 0.0], [0.2, 0.1, 2.0]]
    run = simulate_batch(robot, torques=tau, t_end=2.0, step=STEP, initial_velocity_world=vel0)
    assert run.electrical_energy is None  # no motors
    for b in range(2):
        ref = general(robot, tau[b], "torque", 2.0, 2.0, initial_velocity_world=vel0[b])
        assert_agrees(run, b, ref, electrical=False)


def test_piecewise_inputs_equal_general_runs_chained_over_the_segments():
    robot = off_centre_robot()
    table = np.array([[[6.0, 5.0, 4.0, 6.0], [-3.0, 2.0, 6.0, 0.0], [1.0, 1.0, -6.0, 2.0]]])
    run = simulate_batch(robot, voltages=table, t_end=1.5, step=STEP)
    pose, vel, phi, work, elec = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), None, 0.0, 0.0
    for k in range(3):
        funcs = [lambda t, v=v: v for v in table[0, k]]
        seg = simulate_dynamics(
            robot,
            voltages=funcs,
            t_start=0.5 * k,
            t_end=0.5 * (k + 1),
            dt=0.5,
            method="rk4",
            step=STEP,
            initial_pose=pose,
            initial_velocity_world=vel,
            initial_wheel_angles=phi,
        )
        pose, vel, phi = seg.pose[-1], seg.velocity_world[-1], seg.wheel_angles[-1]
        work += seg.input_work[-1]
        elec += seg.electrical_energy[-1]
    for a, c in ((run.pose[0], pose), (run.velocity_world[0], vel), (run.wheel_angles[0], phi),
                 (run.input_work[0], work), (run.electrical_energy[0], elec)):  # fmt: skip
        assert rel(a, c) < ROUND_OFF


def test_batch_equals_loop_across_block_boundaries():
    # 2 full blocks of CHUNK robots and a partial one, each robot its own inputs and start
    rng = np.random.default_rng(7)
    count = 2 * K.CHUNK + 5
    tau = rng.uniform(-0.1, 0.1, (count, 4))
    vel0 = rng.uniform(-0.5, 0.5, (count, 3))
    run = simulate_batch(off_centre_robot(), torques=tau, t_end=0.3, step=STEP,
                         initial_velocity_world=vel0)  # fmt: skip
    for b in (0, K.CHUNK - 1, K.CHUNK, 2 * K.CHUNK, count - 1):
        one = simulate_batch(off_centre_robot(), torques=tau[b], t_end=0.3, step=STEP,
                             initial_velocity_world=vel0[b])  # fmt: skip
        np.testing.assert_array_equal(run.pose[b], one.pose[0])
        np.testing.assert_array_equal(run.twist_body[b], one.twist_body[0])


@njit(parallel=True)
def _hand_out_all(counter, seen, calls):
    for _ in prange(calls):
        seen[K._hand_out(counter)] += 1


def test_the_blocks_are_handed_out_once_each_under_contention():
    # rk4_batch's threads share one counter; 200,000 fetch-and-adds from every thread at once
    # must hand out every number once (a plain read-and-increment gives duplicates here)
    calls = 200_000
    counter = np.zeros(1, dtype=np.int64)
    seen = np.zeros(calls, dtype=np.int64)
    _hand_out_all(counter, seen, calls)
    assert counter[0] == calls
    np.testing.assert_array_equal(seen, np.ones(calls, dtype=np.int64))


def test_the_bits_do_not_depend_on_the_number_of_threads():
    # the blocks are handed out in whatever order the threads ask; each block's arithmetic is
    # its own, so one thread and all of them give the same bits
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one thread only: nothing to compare it with")
    rng = np.random.default_rng(11)
    count = 5 * K.CHUNK + 7
    tau = rng.uniform(-0.1, 0.1, (count, 4))
    vel0 = rng.uniform(-0.5, 0.5, (count, 3))
    runs = []
    before = numba.get_num_threads()
    try:
        for threads in (1, numba.config.NUMBA_NUM_THREADS):
            numba.set_num_threads(threads)
            runs.append(simulate_batch(off_centre_robot(), torques=tau, t_end=0.2, step=STEP,
                                       initial_velocity_world=vel0, dt=0.05))  # fmt: skip
    finally:
        numba.set_num_threads(before)
    one, every = runs
    np.testing.assert_array_equal(one.pose_history, every.pose_history)
    np.testing.assert_array_equal(one.twist_history, every.twist_history)
    np.testing.assert_array_equal(one.electrical_energy, every.electrical_energy)


def test_equal_torques_uniform_acceleration_closed_form():
    # x(t) = 2 M t² / (R (m + 4 J_w33 / R²)) on the thesis robot; RK4 is exact on a quadratic.
    robot = preset("thesis")
    M = np.array([1e-4, 2e-4, 5e-4])
    run = simulate_batch(robot, torques=np.repeat(M[:, None], 4, axis=1), t_end=2.0, step=STEP,
                         dt=0.5)  # fmt: skip
    m = robot.body.mass + 4 * robot.wheels[0].mass
    J, R = robot.wheels[0].inertia_axle, robot.wheels[0].radius
    expected = 2 * M[:, None] * run.t**2 / (R * (m + 4 * J / R**2))
    np.testing.assert_allclose(run.pose_history[:, :, 0], expected, rtol=ROUND_OFF, atol=0)
    assert np.max(np.abs(run.pose_history[:, :, 1:])) < ROUND_OFF * np.max(expected)


def test_constant_voltage_reaches_motor_steady_speed_closed_form():
    # v(t) = v_ss (1 − e^(−t/T)), v_ss = R C_u U / C_v, T = m_eff R² / (4 C_v) (thesis robot)
    robot = preset("thesis")
    U = np.array([2.0, 4.0, 6.0])
    R = 0.01
    cu, cv = MAXON_DCX16S.torque_constant_per_volt, MAXON_DCX16S.speed_constant
    m_eff = robot.body.mass + 4 * robot.wheels[0].mass + 4 * robot.wheels[0].inertia_axle / R**2
    T = m_eff * R**2 / (4 * cv)
    run = simulate_batch(robot, voltages=np.repeat(U[:, None], 4, axis=1), t_end=4 * T,
                         step=T / 1000, dt=T)  # fmt: skip
    expected = R * cu * U[:, None] / cv * (1 - np.exp(-run.t / T))
    np.testing.assert_allclose(run.twist_history[:, 1:, 0], expected[:, 1:], rtol=RK4_TRUNCATION)


def test_coasting_spin_closed_form_circle_and_energy():
    # Zero torque, symmetric robot (β = 0, M_r diagonal): ω stays constant, the body velocity
    # turns at −(m/m_eff) ω in the body, so the world velocity turns at Ω = ω (1 − m/m_eff):
    # a circle of radius v/Ω; the kinetic energy is conserved. ψ sweeps 20 rad, far beyond
    # any small angle, through many resets of (cos ψ, sin ψ).
    robot = preset("thesis")
    R = 0.01
    m = robot.body.mass + 4 * robot.wheels[0].mass
    m_eff = m + 4 * robot.wheels[0].inertia_axle / R**2
    v, w, t_end = 0.2, 2.0, 10.0
    run = simulate_batch(robot, torques=[0.0] * 4, t_end=t_end, step=STEP, dt=1.0,
                         initial_velocity_world=(v, 0.0, w))  # fmt: skip
    omega = w * (1 - m / m_eff)
    t = run.t
    xy = np.stack([v / omega * np.sin(omega * t), v / omega * (1 - np.cos(omega * t))], axis=1)
    assert rel(run.pose_history[0, :, :2], xy) < RK4_TRUNCATION
    np.testing.assert_allclose(run.pose_history[0, :, 2], w * t, rtol=ROUND_OFF)
    ke0 = DynamicModel(robot).kinetic_energy([v, 0.0, w])
    assert abs(run.kinetic_energy[0] - ke0) < RK4_TRUNCATION * ke0
    np.testing.assert_array_equal(run.input_work, 0.0)


def test_power_balance_under_piecewise_torques():
    # T(t_end) − T(0) = ∫ τ·φ̇ dt, (D8): RK4 keeps it to its truncation error.
    robot = off_centre_robot()
    rng = np.random.default_rng(3)
    table = rng.uniform(-0.2, 0.2, (4, 20, 4))
    vel0 = rng.uniform(-0.3, 0.3, (4, 3))
    run = simulate_batch(robot, torques=table, t_end=2.0, step=STEP, initial_velocity_world=vel0)
    ke0 = DynamicModel(robot).kinetic_energy(world_to_body(vel0, 0.0))
    gap = np.abs(run.kinetic_energy - ke0 - run.input_work)
    assert np.all(gap < RK4_TRUNCATION * np.maximum(np.abs(run.input_work), ke0)), gap


def test_rotating_the_start_rotates_the_run():
    robot = lopsided_robot()
    tau = [2e-4, -1e-4, 1.5e-4, 1e-4]
    alpha = np.array([0.0, 0.7, -2.5, 3.0])
    pose0 = np.stack([np.zeros(4), np.zeros(4), alpha], axis=1)
    run = simulate_batch(robot, torques=tau, t_end=1.0, step=STEP, initial_pose=pose0)
    base = run.pose[0]
    for b in range(1, 4):
        c, s = math.cos(alpha[b]), math.sin(alpha[b])
        xy = np.array([c * base[0] - s * base[1], s * base[0] + c * base[1]])
        assert rel(run.pose[b, :2], xy) < ROUND_OFF
        assert abs(run.pose[b, 2] - base[2] - alpha[b]) < ROUND_OFF
        assert rel(run.twist_body[b], run.twist_body[0]) < ROUND_OFF


def test_turn_is_the_rotation_to_round_off():
    # libm's cos and sin are the independent reference of the small-angle polynomials
    turn = K._turn.py_func
    for a in np.linspace(-K.TURN_LIMIT, K.TURN_LIMIT, 2001):
        for psi in (0.0, 1.0, -2.5):
            c, s = turn(math.cos(psi), math.sin(psi), a)
            assert abs(c - math.cos(psi + a)) < TURN_ULPS and abs(s - math.sin(psi + a)) < TURN_ULPS


class CountingFloat:
    """A float that counts the arithmetic operations done on it."""

    count = 0

    def __init__(self, value: float):
        self.value = value

    def _op(self, other, f):
        CountingFloat.count += 1
        o = other.value if isinstance(other, CountingFloat) else other
        return CountingFloat(f(self.value, o))

    def __add__(self, o):
        return self._op(o, lambda a, b: a + b)

    def __radd__(self, o):
        return self._op(o, lambda a, b: b + a)

    def __sub__(self, o):
        return self._op(o, lambda a, b: a - b)

    def __rsub__(self, o):
        return self._op(o, lambda a, b: b - a)

    def __mul__(self, o):
        return self._op(o, lambda a, b: a * b)

    def __rmul__(self, o):
        return self._op(o, lambda a, b: b * a)

    def __truediv__(self, o):
        return self._op(o, lambda a, b: a / b)


#: The kernel's inlined helpers, all of them (one left compiled would count nothing and fuse
#: its multiply-adds), but rk4_step, which the tests call through its py_func.
_HELPERS = tuple(
    name for name, value in vars(K).items()
    if getattr(value, "targetoptions", {}).get("inline") == "always" and name != "rk4_step"
)  # fmt: skip


def python_kernel(monkeypatch):
    """Run the kernel's helpers as the plain Python they are written in (numbers of any type)."""
    for helper in _HELPERS:
        monkeypatch.setattr(K, helper, getattr(K, helper).py_func)


def block(number, seed=0):
    """A block of CHUNK robots as _advance takes it (flat rows), of ``number`` values, and
    each robot's (state, parameters) as rk4_step takes them."""
    rng = np.random.default_rng(seed)
    c = K.CHUNK
    state = rng.uniform(-1.0, 1.0, (K.N_STATE, c))
    state[K.PSI] = rng.uniform(-math.pi, math.pi, c)
    state[K.C], state[K.S] = np.cos(state[K.PSI]), np.sin(state[K.PSI])
    params = rng.uniform(-1.0, 1.0, (K.N_PARAM, c))
    params[K.MASS] = rng.uniform(0.5, 2.0, c)
    inputs = rng.uniform(-1.0, 1.0, (K.N_SEGMENT, c))
    flat = [[number(float(v)) for v in rows.ravel()] for rows in (state, params, inputs)]
    robots = [
        (tuple(flat[0][q * c + j] for q in range(K.N_STATE)),
         tuple(flat[1][q * c + j] for q in range(K.N_PARAM))
         + tuple(flat[2][q * c + j] for q in range(K.N_SEGMENT)))
        for j in range(c)
    ]  # fmt: skip
    return flat, robots


def test_the_stage_loops_are_the_step_bit_for_bit(monkeypatch):
    # _advance runs rk4_step's operations stage by stage over a block; in plain Python (no
    # fused multiply-adds) they must give the same bits, robot by robot.
    python_kernel(monkeypatch)
    (st, pa, sg), robots = block(float)
    h = 1e-3
    K._advance.py_func(st, pa, sg, [0.0] * (K.N_WORK * K.CHUNK), h)
    for j, (state, p) in enumerate(robots):
        expected = K.rk4_step.py_func(state, h, p)
        got = tuple(st[q * K.CHUNK + j] for q in range(K.N_STATE))
        assert got == expected, j


def test_the_symmetric_rows_are_the_matrices():
    # M_r⁻¹ and D enter the kernel as upper triangles: the batch's rows rebuild the matrices
    from mecanum.simulate.batch import _models

    robot = lopsided_robot()
    models = _models((robot,), 1, voltage_drive=True)
    minv = models.params[K.MINV + np.array(K.SYMMETRIC), 0].reshape(3, 3)
    full = DynamicModel(robot).reduced_mass_inv
    np.testing.assert_array_equal(np.triu(minv), np.triu(full))
    # the lower triangle it replaces differs by the inversion's round-off, ≤ cond(M_r) ulp
    size = np.linalg.cond(DynamicModel(robot).reduced_mass) * np.finfo(float).eps
    assert np.max(np.abs(minv - full)) <= size * np.max(np.abs(full))
    jac, cv = models.jac[0], models.motor[1, 0]
    drag = models.params[K.DRAG + np.array(K.SYMMETRIC), 0].reshape(3, 3)
    # D = J_Bᵀ diag(C_v) J_B summed in another order: a sum of n products differs by at most
    # n ulp of the sum of the products' magnitudes (the classical summation bound)
    bound = len(cv) * np.finfo(float).eps * (np.abs(jac).T @ np.diag(np.abs(cv)) @ np.abs(jac))
    assert np.all(np.abs(drag - jac.T @ np.diag(cv) @ jac) <= bound)


def test_flop_count_of_the_step_is_the_documented_one(monkeypatch):
    # The roof of `mecanum bench` divides the peak flop rate by FLOPS_PER_ROBOT_STEP: count
    # the operations of the kernel's block step by running its Python source on counting
    # numbers. h/2, h/6 and h²/6 are taken once a block; rk4_step, one robot's step, takes
    # them too.
    python_kernel(monkeypatch)
    (st, pa, sg), robots = block(CountingFloat)
    wk = [CountingFloat(0.0)] * (K.N_WORK * K.CHUNK)
    CountingFloat.count = 0
    K._advance.py_func(st, pa, sg, wk, CountingFloat(1e-3))
    assert CountingFloat.count == K.CHUNK * K.FLOPS_PER_ROBOT_STEP + 3
    state, params = robots[0]
    CountingFloat.count = 0
    out = K.rk4_step.py_func(state, CountingFloat(1e-3), params)
    assert len(out) == K.N_STATE
    assert CountingFloat.count == K.FLOPS_PER_ROBOT_STEP + 3


def test_memory_per_robot_is_bounded_by_the_documented_figure():
    robot = preset("thesis")
    simulate_batch(robot, torques=np.zeros((2, 4)), t_end=0.01, step=STEP)  # kernel loaded

    def peak(count: int) -> int:
        tau = np.full((count, 4), 1e-4)
        tracemalloc.start()
        try:
            simulate_batch(robot, torques=tau, t_end=0.01, step=STEP)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    small, large = 1_000, 21_000
    at_large = peak(large)
    per_robot = (at_large - peak(small)) / (large - small)
    assert 0 < per_robot <= bytes_per_robot(4), (per_robot, bytes_per_robot(4))
    # … and it does not grow with the number of steps (20× more here)
    tracemalloc.start()
    try:
        simulate_batch(robot, torques=np.full((large, 4), 1e-4), t_end=0.2, step=STEP)
        longer = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert longer < STEPS_COST_NOTHING * at_large


def test_failures_are_masked_or_raised_with_robot_and_time():
    robot = off_centre_robot()
    tau = np.array([[0.01] * 4, [1e6] * 4, [0.02] * 4])
    run = simulate_batch(robot, torques=tau, t_end=2.0, step=STEP, on_failure="mask")
    assert run.failed.tolist() == [False, True, False]
    assert np.all(np.isnan(run.pose[1])) and np.all(np.isfinite(run.pose[[0, 2]]))
    assert 0 < run.failure_time[1] < 2.0 and "diverges" in run.failure[1]
    with pytest.raises(SimulationError, match=r"1 of 3 robots failed; robot 1: the run diverges"):
        simulate_batch(robot, torques=tau, t_end=2.0, step=STEP)


def test_too_coarse_a_step_for_the_turn_rate_is_refused():
    with pytest.raises(SimulationError, match=r"turns too fast for the step"):
        simulate_batch(preset("thesis"), torques=[0.0] * 4, t_end=1.0, step=0.05,
                       initial_velocity_world=(0.0, 0.0, 10.0))  # fmt: skip


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (dict(torques=np.zeros((2, 3))), ShapeError, r"torques must have shape .* n = 4"),
        (dict(torques=[0.0] * 4, voltages=[0.0] * 4), ConfigError, "exactly one"),
        (dict(torques=[0, np.nan, 0, 0]), ConfigError, r"torques\[1\] must be finite, got nan"),
        (dict(torques=np.zeros((1, 7, 4))), ConfigError, "multiple of 7"),
        (dict(torques=[0.0] * 4, dt=0.3), ConfigError, "whole number of output intervals"),
        (dict(torques=[0.0] * 4, step=-1.0), ConfigError, "step must be a finite number > 0"),
        (
            dict(torques=np.zeros((3, 4)), initial_pose=np.zeros((2, 3))),
            ShapeError,
            "different batch sizes",
        ),
        (dict(torques=[0.0] * 4, on_failure="ignore"), ConfigError, "on_failure"),
    ],
)
def test_bad_input_names_what_is_wrong(kwargs, error, match):
    args = dict(t_end=1.0, step=STEP) | kwargs
    with pytest.raises(error, match=match):
        simulate_batch(preset("thesis"), **args)


def test_robot_problems_name_the_robot():
    bare = mecanum_robot(l1=0.1, l2=0.1, d1=0.05, d2=0.05, radius=0.01)
    with pytest.raises(ConfigError, match=r"robots\[1\]: .*add \[body\]"):
        simulate_batch([preset("thesis"), bare], torques=[0.0] * 4, t_end=1.0, step=STEP)
    with pytest.raises(ShapeError, match=r"robots\[1\] .* has 3"):
        simulate_batch([preset("thesis"), kiwi()], torques=[0.0] * 4, t_end=1.0, step=STEP)
    no_motor = off_centre_robot(motor=None)
    with pytest.raises(ConfigError, match=r"robots\[0\] .*voltage drive needs a motor"):
        simulate_batch(no_motor, voltages=[1.0] * 4, t_end=1.0, step=STEP)


def test_odometry_batch_equals_loop_and_closes_the_circle():
    # batch equals loop against mecanum.simulate.odometry; constant wheel rates of a drive
    # plus turn trace a circle of radius v/ω exactly (the SE(2) exponential is exact for
    # piecewise-constant rates): after t = 2π/ω the robot is back at the start.
    robot = lopsided_robot()
    model_rates = np.array([[0.3, 0.0, 1.0], [0.1, -0.2, -2.0], [0.0, 0.0, 0.5]])
    from mecanum.kinematics import KinematicModel

    rates = KinematicModel.of(robot).inverse(model_rates)  # (3, n) wheel rates
    omega = model_rates[:, 2]
    t = np.linspace(0.0, 2 * np.pi / np.abs(omega).min(), 50)
    rng = np.random.default_rng(5)
    phi = t[None, :, None] * rates[:, None, :] + rng.uniform(-0.01, 0.01, (3, t.size, 4))
    pose0 = np.array([[0.1, 0.2, 0.3], [0.0, 0.0, -1.0], [2.0, -1.0, 0.0]])
    poses = odometry_batch(robot, t, phi, initial_pose=pose0)
    for b in range(3):
        one = odometry(robot, t, phi[b], initial_pose=pose0[b]).pose
        np.testing.assert_allclose(poses[b], one, rtol=ROUND_OFF, atol=ROUND_OFF)
    clean = t[None, :, None] * rates[:, None, :]
    loop = odometry_batch(robot, t, clean[:1], initial_pose=pose0[:1])[0]
    radius = np.hypot(*model_rates[0, :2]) / abs(omega[0])
    assert radius > 0.1  # a real circle, not a spin on the spot; t spans two turns (ω = 1)
    np.testing.assert_allclose(loop[-1], pose0[0] + [0.0, 0.0, 4 * np.pi], rtol=0,
                               atol=ROUND_OFF * radius * t.size)  # fmt: skip
    with pytest.raises(ShapeError, match=r"wheel_angles must have shape \(B, 50, 4\)"):
        odometry_batch(robot, t, phi[0])
