"""Batch benchmark: the heading-free batch kernel beside the straightforward compiled kernel
and the machine's floating-point roof, measured side by side in one run.

The workload is a design study: :data:`N_ROBOTS` four-wheel robots, each its own geometry,
masses and roller angles (:func:`design_study`), under constant motor voltages, fixed-step
RK4 at 1 kHz for :data:`N_STEPS` steps. Three measurements, interleaved repeat by repeat:

- ours: :func:`mecanum.simulate.batch.simulate_batch`'s kernel ``rk4_batch`` (and the whole
  call, set-up included), and the same kernel with its blocks split evenly among the threads
  up front (:func:`mecanum.benchmarks._yardsticks.evenly_split_batch`), where ``rk4_batch``
  hands them out one at a time;
- the yardstick: the general model's compiled derivative (libm cos/sin of ψ and the wheel
  loop at every stage) run for every robot with ``prange``
  (:func:`mecanum.benchmarks._yardsticks.straightforward_batch`);
- the roof: the higher of two peak flop rates, a tight numba FMA loop on every thread
  (:func:`mecanum.benchmarks._yardsticks.fma_peak`) and OpenBLAS's matrix product
  (:data:`GEMM_SIZE`), divided by the kernel's floating-point operations per robot-step
  (``FLOPS_PER_ROBOT_STEP``, counted in the tests) — the rate ours would reach if it did
  nothing but its arithmetic at the machine's peak.

Before anything is timed, ours and the yardstick are checked to reach the same final states.
Every timed call starts after :data:`PAUSE_S` of idle time, so that no library's worker
threads are still spinning on the cores from the call before.
Target (``docs/performance.md``): ours ≥ 5e7 robot-steps per second on this machine.
"""

from __future__ import annotations

import math
import time

import numpy as np

from mecanum.benchmarks import Result, Row, benchmark
from mecanum.benchmarks.dynamics_setup import capture_kernel_arguments
from mecanum.geometry import BodySpec, RobotSpec, mecanum_robot
from mecanum.motor import MAXON_DCX16S

__all__ = ["N_ROBOTS", "N_STEPS", "design_study", "design_voltages"]

N_ROBOTS = 2_000
#: Order of the matrices whose product (OpenBLAS dgemm) measures the peak flop rate. A product
#: of n = 1000 (25 ms) reached 80 GFLOP/s on the 2-core machine, n = 2000 (0.18 s, about as
#: long as ours) 87–91: the larger product spends less of its time outside its FMA kernel.
GEMM_SIZE = 2000
#: RK4 steps of the run (10 s at 1 kHz), and of a --quick run.
N_STEPS = {False: 10_000, True: 2_000}
STEP = 1e-3
#: FMAs per chain of the roof loop, full and --quick (about 0.1–0.3 s on 2 cores).
ROOF_REPEATS = {False: 40_000_000, True: 10_000_000}
#: Interleaved repeats, full and --quick. The fraction of the roof is a ratio of two minima, so
#: both sides get the same chance of a quiet moment; 7 take about 40 s on the 2-core machine.
REPEATS = {False: 7, True: 2}
#: Idle time before every timed call [s]. OpenBLAS's threads keep spinning for a while after a
#: matrix product, and numba's OpenMP threads after a parallel loop; a call started in that
#: window shares the cores with them. Measured on the 2-core machine without the pause:
#: dgemm at 60–73 GFLOP/s right after the batch kernel (79–86 with it), and the batch kernel
#: 10–25 % slower right after dgemm.
PAUSE_S = 0.2
TARGET_ROBOT_STEPS_PER_S = 5e7
#: Target share of the floating-point roof measured in the same run (issue 18).
TARGET_FRACTION_OF_ROOF = 0.8
#: Ours and the yardstick run the same RK4 stages in a different order of operations (and
#: ours rotates (cos ψ, sin ψ) instead of calling libm): their final states differ by
#: round-off accumulated over N_STEPS steps of robots that turn up to ~100 rad, ~1e-13
#: relative; 1e-10 still catches any error in the physics, which would show at 1e-3.
SAME_PHYSICS = 1e-10


def design_study(count: int = N_ROBOTS, seed: int = 0) -> list[RobotSpec]:
    """``count`` variants of the thesis robot: axle and track distances, roller angles, body
    mass and inertia, wheel mass drawn at random (seeded), G off the wheels' centre."""
    rng = np.random.default_rng(seed)
    robots = []
    for k in range(count):
        l1, l2 = rng.uniform(0.07, 0.13, 2)
        d1, d2 = rng.uniform(0.035, 0.065, 2)
        delta = rng.uniform(35.0, 55.0, 4) * np.array([1, -1, -1, 1])
        robots.append(mecanum_robot(
            l1=l1, l2=l2, d1=d1, d2=d2, radius=0.01, roller_angles_deg=tuple(delta),
            name=f"study-{k}", body=BodySpec(mass=rng.uniform(0.5, 1.2),
                                             inertia=rng.uniform(2e-3, 6e-3)),
            motor=MAXON_DCX16S, wheel_mass=rng.uniform(0.01, 0.03), wheel_inertia_axle=1e-6,
            wheel_inertia_vertical=5e-7,
        ))  # fmt: skip
    return robots


def design_voltages(count: int = N_ROBOTS, seed: int = 1) -> np.ndarray:
    """Constant voltages (count, 4) [V], uniform in ±6 V (the motors' nominal voltage)."""
    return np.random.default_rng(seed).uniform(-6.0, 6.0, (count, 4))


def _capture_kernel_arguments(robots, volts, n_steps):
    """The arguments simulate_batch passes to ``rk4_batch``, and its result."""
    from mecanum.simulate import _batch_kernels as K
    from mecanum.simulate.batch import simulate_batch

    original = K.rk4_batch
    captured: list[tuple] = []

    def capture(*args):
        captured.append(tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args))
        return original(*args)

    K.rk4_batch = capture
    try:
        run = simulate_batch(robots, voltages=volts, t_end=n_steps * STEP, step=STEP)
    finally:
        K.rk4_batch = original
    return captured[0], run


def _straightforward_arguments(kernel_args, n_steps):
    """The yardstick's arguments for the same robots, inputs and steps as ours."""
    from mecanum.simulate import _batch_kernels as K
    from mecanum.simulate._integrate import DIVERGENCE_RATE

    state, params, u, u_index, jac, motor = kernel_args[:6]
    count, n = jac.shape[0], jac.shape[1]
    y0 = np.zeros((count, 8 + n))
    y0[:, :3] = state[[K.X, K.Y, K.PSI]].T
    y0[:, 3 + n : 6 + n] = state[[K.VX, K.VY, K.W]].T
    minv = np.ascontiguousarray(params[K.MINV + np.array(K.SYMMETRIC)].T.reshape(count, 3, 3))
    rows = [np.ascontiguousarray(motor[i]) for i in range(5)]
    return (y0, np.ascontiguousarray(u[u_index, 0]), jac, minv,
            np.ascontiguousarray(params[K.MASS]), np.ascontiguousarray(params[K.BX]),
            np.ascontiguousarray(params[K.BY]), True, rows[0], rows[1], True, rows[2],
            rows[3], rows[4], n_steps, STEP, DIVERGENCE_RATE)  # fmt: skip


def _general_kernel_arguments(robot: RobotSpec, volts: np.ndarray, n_steps: int) -> tuple:
    """The arguments simulate_dynamics(method="rk4") passes to the general model's kernel."""
    from mecanum.simulate.dynamic import simulate_dynamics

    t_end = n_steps * STEP
    funcs = [lambda t, v=v: v + 0.0 * t for v in volts]
    return capture_kernel_arguments(
        lambda: simulate_dynamics(
            robot, voltages=funcs, t_end=t_end, dt=t_end, method="rk4", step=STEP
        )
    )


def _agreement(run, y: np.ndarray) -> float:
    """Worst relative difference of ours and the yardstick's final states, per quantity."""
    n = run.wheel_angles.shape[1]
    pairs = [
        (run.pose[:, :2], y[:, :2]), (run.pose[:, 2], y[:, 2]),
        (run.wheel_angles, y[:, 3 : 3 + n]), (run.twist_body, y[:, 3 + n : 6 + n]),
        (run.input_work, y[:, 6 + n]), (run.electrical_energy, y[:, 7 + n]),
    ]  # fmt: skip
    return max(float(np.max(np.abs(a - b)) / np.max(np.abs(b))) for a, b in pairs)


@benchmark
def batch_dynamics(quick: bool) -> Result:
    """Robot-steps per second of the batch kernel, the straightforward kernel and the roof."""
    import numba

    from mecanum.benchmarks import _yardsticks as Y
    from mecanum.simulate import _batch_kernels as K
    from mecanum.simulate.batch import bytes_per_robot, simulate_batch

    n_steps = N_STEPS[quick]
    robots = design_study()
    volts = design_voltages()
    args, run = _capture_kernel_arguments(robots, volts, n_steps)
    if np.any(run.failed):
        raise AssertionError(f"the design study fails: {run.failure[int(np.argmax(run.failed))]}")
    plain = _straightforward_arguments(args, n_steps)
    y, status = Y.straightforward_batch(*plain)
    if np.any(status):
        raise AssertionError("the straightforward kernel diverged on the design study")
    agreement = _agreement(run, y)
    if not agreement < SAME_PHYSICS:
        raise AssertionError(f"ours and the straightforward kernel disagree: {agreement:.3g}")
    threads = numba.get_num_threads()
    roof_repeats = ROOF_REPEATS[quick]
    Y.fma_peak(threads, 0.999999, 1e-7, 10)  # compiled (or loaded) outside the timing

    def from_start(kernel):
        """The final states of ``kernel`` (rk4_batch's arguments) run on a fresh start."""
        state = args[0].copy()
        kernel(state, *args[1:])
        return state

    if not np.array_equal(from_start(K.rk4_batch), from_start(Y.evenly_split_batch)):
        raise AssertionError("the kernel's blocks give other bits when split evenly")

    from mecanum.simulate import _kernels

    general = _general_kernel_arguments(robots[0], volts[0], n_steps)
    rng = np.random.default_rng(0)
    ma, mb = rng.random((2, GEMM_SIZE, GEMM_SIZE))
    product = np.empty_like(ma)
    timed = {
        "general": lambda: _kernels.rk4_dynamics(*general),
        "ours": lambda: from_start(K.rk4_batch),
        "even": lambda: from_start(Y.evenly_split_batch),
        "call": lambda: simulate_batch(robots, voltages=volts, t_end=n_steps * STEP, step=STEP),
        "straightforward": lambda: Y.straightforward_batch(*plain),
        "roof": lambda: Y.fma_peak(threads, 0.999999, 1e-7, roof_repeats),
        "gemm": lambda: np.matmul(ma, mb, out=product),
    }
    best = dict.fromkeys(timed, math.inf)
    for _ in range(REPEATS[quick]):  # interleaved: a burst of load hits every variant alike
        for key, func in timed.items():
            time.sleep(PAUSE_S)
            start = time.perf_counter()
            func()
            best[key] = min(best[key], time.perf_counter() - start)
    work = N_ROBOTS * n_steps
    rate = {k: work / best[k] for k in ("ours", "even", "call", "straightforward")}
    rate["general"] = threads * n_steps / best["general"]  # one robot per thread, ideally
    peak_fma = 2.0 * threads * Y.LANES * roof_repeats / best["roof"]
    peak_gemm = 2.0 * GEMM_SIZE**3 / best["gemm"]
    # A roof is the highest rate this machine reached: the FMA loop keeps its chains in an
    # array the compiler may or may not hold in registers (on the AMD guests it reaches about
    # half of what the matrix product does), OpenBLAS's dgemm kernels are written for the peak.
    peak = max(peak_fma, peak_gemm)
    roof = peak / K.FLOPS_PER_ROBOT_STEP
    metrics = {
        "batch_robots": float(N_ROBOTS),
        "batch_steps": float(n_steps),
        "batch_threads": float(threads),
        "batch_robot_steps_per_s": rate["ours"],
        "batch_evenly_split_robot_steps_per_s": rate["even"],
        "batch_call_robot_steps_per_s": rate["call"],
        "batch_straightforward_robot_steps_per_s": rate["straightforward"],
        "batch_general_kernel_robot_steps_per_s": rate["general"],
        "batch_over_straightforward": rate["ours"] / rate["straightforward"],
        "batch_flops_per_robot_step": float(K.FLOPS_PER_ROBOT_STEP),
        "batch_peak_flop_per_s": peak,
        "batch_peak_fma_loop_flop_per_s": peak_fma,
        "batch_peak_dgemm_flop_per_s": peak_gemm,
        "batch_flop_roof_robot_steps_per_s": roof,
        "batch_fraction_of_roof": rate["ours"] / roof,
        "batch_vs_straightforward_state_rel": agreement,
        "batch_bytes_per_robot": float(bytes_per_robot(4)),
    }
    unit = "robot-steps/s"
    rows = [
        Row("straightforward compiled kernel (libm cos/sin + wheel loop per stage, prange)",
            rate["straightforward"], unit, "1×"),
        Row(f"general model's kernel rk4_dynamics, one robot, × {threads} threads (ideal)",
            rate["general"], unit, f"{rate['general'] / rate['straightforward']:.2f}×"),
        Row("ours: rk4_batch (heading-free, vectorised across robots, prange)", rate["ours"],
            unit, f"{rate['ours'] / rate['straightforward']:.1f}× straightforward"),
        Row("ours with its blocks split evenly among the threads up front (prange's schedule)",
            rate["even"], unit, f"ours {rate['ours'] / rate['even']:.2f}× it"),
        Row("ours: the whole simulate_batch call (set-up of 2,000 models included)",
            rate["call"], unit, f"{rate['call'] / rate['straightforward']:.1f}× straightforward"),
        Row(f"roof: peak flop rate / {K.FLOPS_PER_ROBOT_STEP} flops per robot-step", roof, unit,
            f"ours at {rate['ours'] / roof:.0%} of it"),
        Row(f"flop rate: numba FMA loop, {threads} threads × {Y.LANES} chains", peak_fma / 1e9,
            "GFLOP/s", "the roof" if peak == peak_fma else f"{peak_fma / peak:.0%} of the roof"),
        Row(f"flop rate: OpenBLAS dgemm (numpy matmul, {GEMM_SIZE} × {GEMM_SIZE}, its threads)",
            peak_gemm / 1e9, "GFLOP/s",
            "the roof" if peak == peak_gemm else f"{peak_gemm / peak:.0%} of the roof"),
        Row("ours at its flop count", rate["ours"] * K.FLOPS_PER_ROBOT_STEP / 1e9, "GFLOP/s", ""),
        Row("final states, ours vs straightforward", agreement, "relative", ""),
        Row("memory per robot (final states only)", float(bytes_per_robot(4)), "bytes", ""),
    ]  # fmt: skip
    verdict = "meets" if rate["ours"] >= TARGET_ROBOT_STEPS_PER_S else "misses"
    notes = [
        f"{N_ROBOTS:,} robots (thesis-like, each its own l1, l2, d1, d2, δ_i, masses; "
        f"G off-centre), constant voltages in ±6 V, {n_steps:,} RK4 steps of {STEP * 1e3:g} ms; "
        f"{N_ROBOTS * n_steps:.2g} robot-steps per run. Minimum of {REPEATS[quick]} "
        f"interleaved repeats, each call after {PAUSE_S:g} s idle (no other library's "
        "threads still spinning on the cores).",
        f"Ours {verdict} the target of ≥ {TARGET_ROBOT_STEPS_PER_S:.0e} robot-steps/s "
        f"({rate['ours']:.3g}); it is {rate['ours'] / rate['straightforward']:.1f}× the "
        "straightforward kernel and at "
        f"{rate['ours'] / roof:.0%} of the floating-point roof.",
        "The roof counts additions, subtractions and multiplications (an FMA is two) of one "
        f"robot-step of the kernel ({K.FLOPS_PER_ROBOT_STEP}, counted by executing its Python "
        "source in the tests), against the higher of two flop rates measured beside it: "
        f"{threads} threads each running {Y.LANES} independent FMA chains (numba), and "
        f"OpenBLAS's matrix product of two {GEMM_SIZE} × {GEMM_SIZE} matrices (2n³ flops), "
        "whose kernels are hand-written for the peak. Up to the run of 2026-12-25 05:49 the "
        "roof was the FMA loop alone, which on the AMD guests reaches about half of the matrix "
        "product's rate (its chains live in memory, not in registers): the fractions of the "
        "roof recorded before were about twice too high. Up to the run of 07:49 the product "
        "was of order 1000 (25 ms), which reached 80 GFLOP/s where order 2000 reaches 87–91: "
        "fractions against it read about 10 points high.",
        f"Ours {'meets' if rate['ours'] / roof >= TARGET_FRACTION_OF_ROOF else 'misses'} the "
        f"target of ≥ {TARGET_FRACTION_OF_ROOF:.0%} of the roof measured in this run "
        f"({rate['ours'] / roof:.0%}).",
    ]
    return Result("batch.batch_dynamics", "Batch dynamics: many robots in one compiled kernel",
                  rows, metrics, notes)  # fmt: skip
