"""Kinematics benchmarks: batched inverse kinematics against a memory-copy floor,
single-call latency against robotpy-wpimath, and the forward RK4 run against the general
integrator path, each measured side by side in one run.

Targets (``docs/performance.md``): batched inverse kinematics ≤ 1.5× the copy floor;
one call no slower than wpimath's ``toWheelSpeeds``; the forward RK4 of 10 s at 1 ms ≥ 10×
quicker on its substep-grid route than through the general driver, with the same rows.
"""

from __future__ import annotations

import numpy as np

from mecanum.benchmarks import Result, Row, benchmark, best_time
from mecanum.geometry import preset
from mecanum.kinematics import KinematicModel

N_BATCH = 1_000_000
TARGET_FLOOR_RATIO = 1.5
#: KinematicModel.inverse's chunk before 2026-12-25, measured beside the present one.
FORMER_CHUNK = 32_768
#: The forward run: ``mecanum forward --robot competition --method rk4 --step 1e-3
#: --t-end 10 --dt 1e-3`` with three known wheels driven by sin, cos and exp.
FORWARD_RATES = ("2*sin(t)", "cos(t) + 1", "exp(-t)")
FORWARD_T_END, FORWARD_STEP = 10.0, 1e-3
#: The substep-grid route must beat the general driver by this factor on that run.
TARGET_FORWARD_RATIO = 10.0


def _numba_kernel():
    """A compiled loop writing J ν into a preallocated output (bench only: the core may not
    import numba)."""
    import numba

    @numba.njit(cache=False, boundscheck=False)
    def inverse_into(nu, J, out):  # pragma: no cover - compiled
        n, m = out.shape
        for i in range(n):
            a, b, c = nu[i, 0], nu[i, 1], nu[i, 2]
            for j in range(m):
                out[i, j] = a * J[j, 0] + b * J[j, 1] + c * J[j, 2]

    return inverse_into


@benchmark
def batch_inverse(quick: bool) -> Result:
    """(N, 3) twists → (N, 4) rates, N = 1e6, beside np.copyto of an (N, 4) float64 array."""
    repeat = 7 if quick else 30
    model = KinematicModel(preset("thesis"))
    J = np.array(model.jacobian)  # a writable copy (numba types read-only arrays apart)
    JT = np.ascontiguousarray(J.T)
    rng = np.random.default_rng(0)
    nu = rng.uniform(-1.0, 1.0, (N_BATCH, 3))
    src = rng.uniform(-1.0, 1.0, (N_BATCH, 4))
    dst = np.zeros_like(src)  # zeros + copy: every page touched before timing
    out = np.zeros_like(src)
    tmp = np.zeros_like(src)
    np.copyto(dst, src)

    def fused_out(nu, J, out, tmp):
        # the former algorithm of KinematicModel.inverse (three broadcast multiply-adds),
        # with preallocated outputs
        np.multiply(nu[:, 0, None], J[:, 0], out=out)
        np.multiply(nu[:, 1, None], J[:, 1], out=tmp)
        np.add(out, tmp, out=out)
        np.multiply(nu[:, 2, None], J[:, 2], out=tmp)
        np.add(out, tmp, out=out)

    def chunked_out(nu, JT, out, rows):
        # KinematicModel.inverse's loop with another chunk size
        for start in range(0, nu.shape[0], rows):
            np.matmul(nu[start : start + rows], JT, out=out[start : start + rows])

    kernel = _numba_kernel()
    kernel(nu[:10], J, out[:10])  # compile outside the timing

    # every variant computes the same rates (checked before anything is timed)
    ref = model.inverse(nu[:100_000])
    checks = {
        "fused": lambda: fused_out(nu[:100_000], J, out[:100_000], tmp[:100_000]),
        "matmul": lambda: np.matmul(nu[:100_000], JT, out=out[:100_000]),
        "inverse_out": lambda: model.inverse(nu[:100_000], out=out[:100_000]),
        "numba": lambda: kernel(nu[:100_000], J, out[:100_000]),
        "chunks": lambda: chunked_out(nu[:100_000], JT, out[:100_000], FORMER_CHUNK),
    }
    for name, fill in checks.items():
        out.fill(np.nan)
        fill()
        np.testing.assert_allclose(out[:100_000], ref, rtol=1e-13, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(nu[:100_000] @ JT, ref, rtol=1e-13, atol=1e-12)

    g = dict(
        model=model,
        nu=nu,
        src=src,
        dst=dst,
        out=out,
        tmp=tmp,
        J=J,
        JT=JT,
        np=np,
        fused_out=fused_out,
        chunked_out=chunked_out,
        kernel=kernel,
    )
    variants = {  # key: (statement, label)
        "copy_floor": ("np.copyto(dst, src)", "np.copyto of an (N, 4) float64 array (floor)"),
        "ik_batch": ("model.inverse(nu)", "KinematicModel.inverse(nu) (chunked matmul)"),
        "ik_out": (
            "model.inverse(nu, out=out)",
            "KinematicModel.inverse(nu, out=out) (chunked matmul, preallocated)",
        ),
        "ik_out_fused": (
            "fused_out(nu, J, out, tmp)",
            "broadcast multiply-adds into out= (former algorithm)",
        ),
        "ik_matmul": ("nu @ JT", "single unchunked matmul nu @ J.T, allocating"),
        "ik_out_matmul": ("np.matmul(nu, JT, out=out)", "single unchunked matmul into out="),
        "ik_out_former_chunks": (
            f"chunked_out(nu, JT, out, {FORMER_CHUNK})",
            f"matmuls of {FORMER_CHUNK:,} rows into out= (the chunks until 2026-12-25)",
        ),
        "ik_out_numba": ("kernel(nu, J, out)", "numba loop into out= (bench only)"),
    }
    per_sample = 1e9 / N_BATCH
    ns = {}
    # interleave the variants over the repeats so that a burst of load hits all of them
    for _ in range(repeat):
        for key, (stmt, _label) in variants.items():
            t = best_time(stmt, globals=g, number=1, repeat=1) * per_sample
            ns[key] = min(ns.get(key, np.inf), t)
    floor = ns["copy_floor"]
    metrics: dict[str, float] = {"ik_batch_n": float(N_BATCH)}
    rows = []
    for key, (_stmt, label) in variants.items():
        metrics[f"{key}_ns_per_sample"] = ns[key]
        if key != "copy_floor":
            metrics[f"{key}_over_floor"] = ns[key] / floor
        rows.append(Row(label, ns[key], "ns/sample", f"{ns[key] / floor:.2f}× floor"))
    ik = ns["ik_batch"]
    verdict = "meets" if ik / floor <= TARGET_FLOOR_RATIO else "misses"
    notes = [
        f"N = {N_BATCH:,} twists (N, 3) → rates (N, 4) of the thesis robot; the floor copies "
        f"{N_BATCH * 4 * 8 / 1e6:.0f} MB, the size of the output. Minimum of {repeat} "
        "interleaved repeats.",
        f"KinematicModel.inverse {verdict} the target of ≤ {TARGET_FLOOR_RATIO}× the floor "
        f"({ik / floor:.2f}× allocating, {ns['ik_out'] / floor:.2f}× into out=); the former "
        f"broadcast multiply-adds take {ns['ik_out_fused'] / floor:.2f}×, a single unchunked "
        f"matmul {ns['ik_out_matmul'] / floor:.2f}× into out=, the former chunks of "
        f"{FORMER_CHUNK:,} rows {ns['ik_out_former_chunks'] / floor:.2f}×.",
    ]
    return Result(
        "kinematics.batch_inverse",
        "Batched inverse kinematics (N = 1,000,000)",
        rows,
        metrics,
        notes,
    )


def _wpimath():
    """(ChassisSpeeds, MecanumDriveKinematics, Translation2d) of robotpy-wpimath, or None."""
    try:
        from wpimath.geometry import Translation2d
        from wpimath.kinematics import ChassisSpeeds, MecanumDriveKinematics
    except ImportError:
        return None
    return ChassisSpeeds, MecanumDriveKinematics, Translation2d


def _ours_latency(model: KinematicModel, number: int, repeat: int) -> dict[str, float]:
    """µs per call of rates_of and of inverse on a list (no peer to compare with)."""
    g = dict(rates_of=model.rates_of, inverse=model.inverse)
    statements = {"fast": "rates_of(0.1, 0.2, 0.3)", "numpy": "inverse([0.1, 0.2, 0.3])"}
    return {key: best_time(stmt, globals=g, number=number, repeat=repeat) * 1e6
            for key, stmt in statements.items()}  # fmt: skip


@benchmark
def call_latency(quick: bool) -> Result:
    """One twist → four wheel rates: our fast path and numpy path beside wpimath."""
    number, repeat = (20_000, 5) if quick else (50_000, 40)
    model = KinematicModel(preset("thesis"))
    peer = _wpimath()
    title = "Single-call inverse kinematics latency"
    if peer is None:
        best = _ours_latency(model, number, repeat)
        metrics = {"ik_call_us": best["fast"], "inverse_call_us": best["numpy"],
                   "wpimath_ik_call_us": None, "wpimath_ik_prebuilt_call_us": None,
                   "ik_call_over_wpimath": None, "inverse_call_over_wpimath": None}  # fmt: skip
        rows = [
            Row("KinematicModel.rates_of(vx, vy, ω) (plain floats)", best["fast"], "µs/call"),
            Row("KinematicModel.inverse([vx, vy, ω]) (numpy)", best["numpy"], "µs/call"),
        ]
        notes = ["robotpy-wpimath is not installed (pip install mecanum[wpimath]): no yardstick."]
        return Result("kinematics.call_latency", title, rows, metrics, notes)
    ChassisSpeeds, MecanumDriveKinematics, Translation2d = peer
    wpi = MecanumDriveKinematics(
        Translation2d(0.1, 0.05),
        Translation2d(0.1, -0.05),
        Translation2d(-0.1, 0.05),
        Translation2d(-0.1, -0.05),
    )
    speeds = ChassisSpeeds(0.1, 0.2, 0.3)
    # the same numbers from both (surface speed = R φ̇, R = 0.01 m)
    ours = np.array(model.rates_of(0.1, 0.2, 0.3)) * 0.01
    theirs = wpi.toWheelSpeeds(speeds)
    np.testing.assert_allclose(
        ours,
        [theirs.frontLeft, theirs.frontRight, theirs.rearLeft, theirs.rearRight],
        rtol=1e-12,
        atol=1e-12,
    )
    g = dict(
        rates_of=model.rates_of,
        inverse=model.inverse,
        to_wheel=wpi.toWheelSpeeds,
        Chassis=ChassisSpeeds,
        speeds=speeds,
    )
    statements = {
        "fast": "rates_of(0.1, 0.2, 0.3)",
        "numpy": "inverse([0.1, 0.2, 0.3])",
        "wpi": "to_wheel(Chassis(0.1, 0.2, 0.3))",
        "wpi_pre": "to_wheel(speeds)",
    }
    best: dict[str, float] = {}
    # interleaved, as in batch_inverse: a burst of load hits every statement alike
    for _ in range(repeat):
        for key, stmt in statements.items():
            t = best_time(stmt, globals=g, number=number, repeat=1) * 1e6
            best[key] = min(best.get(key, float("inf")), t)
    t_fast, t_np, t_wpi, t_wpi_pre = (best[k] for k in ("fast", "numpy", "wpi", "wpi_pre"))
    metrics = {
        "ik_call_us": t_fast,
        "inverse_call_us": t_np,
        "wpimath_ik_call_us": t_wpi,
        "wpimath_ik_prebuilt_call_us": t_wpi_pre,
        "ik_call_over_wpimath": t_fast / t_wpi,
        "inverse_call_over_wpimath": t_np / t_wpi,
    }
    rows = [
        Row("wpimath toWheelSpeeds(ChassisSpeeds(vx, vy, ω))", t_wpi, "µs/call", "1.00×"),
        Row(
            "wpimath toWheelSpeeds(prebuilt ChassisSpeeds)",
            t_wpi_pre,
            "µs/call",
            f"{t_wpi_pre / t_wpi:.2f}×",
        ),
        Row(
            "KinematicModel.rates_of(vx, vy, ω) (plain floats)",
            t_fast,
            "µs/call",
            f"{t_fast / t_wpi:.2f}× wpimath",
        ),
        Row(
            "KinematicModel.inverse([vx, vy, ω]) (numpy)",
            t_np,
            "µs/call",
            f"{t_np / t_wpi:.2f}× wpimath",
        ),
    ]
    notes = [
        f"rates_of is {'no slower' if t_fast <= t_wpi else 'slower'} than wpimath "
        f"({t_fast / t_wpi:.2f}×, target ≤ 1); inverse on a list pays numpy's per-call "
        f"overhead ({t_np / t_wpi:.2f}×).",
    ]
    return Result("kinematics.call_latency", title, rows, metrics, notes)


def _forward(t_end: float, *, driver: bool):
    """The forward run to ``t_end``: on the substep-grid route, or (``driver``) through the
    general integrator path, as before that route existed (its hook switched off)."""
    from mecanum.expressions import parse_expression
    from mecanum.simulate import kinematic

    rates = [parse_expression(r, name=f"--rates[{i}]") for i, r in enumerate(FORWARD_RATES, 1)]
    options = dict(t_end=t_end, dt=FORWARD_STEP, method="rk4", step=FORWARD_STEP)
    hook = kinematic.forward_rk4
    if driver:
        kinematic.forward_rk4 = lambda *args: None
    try:
        return kinematic.simulate_forward(preset("competition"), rates, **options)
    finally:
        kinematic.forward_rk4 = hook


@benchmark
def forward_rk4(quick: bool) -> Result:
    """``simulate_forward`` with RK4, 10 s at 1 ms: the substep-grid route beside the driver."""
    import time

    # quick: the driver (2.8 s for 10 s on the idle machine) once, over 1 s
    repeat, driver_repeat, driver_t_end = (3, 1, 1.0) if quick else (5, 5, FORWARD_T_END)
    fast_s = driver_s = np.inf
    for k in range(repeat):  # interleaved: a burst of load hits both alike
        t0 = time.perf_counter()
        fast = _forward(FORWARD_T_END, driver=False)
        fast_s = min(fast_s, time.perf_counter() - t0)
        if k < driver_repeat:
            t0 = time.perf_counter()
            slow = _forward(driver_t_end, driver=True)
            driver_s = min(driver_s, time.perf_counter() - t0)
    rows_n = slow.t.size  # the driver's rows are the first rows of the fast run
    for name in ("pose", "wheel_angles"):
        a, b = getattr(fast, name)[:rows_n], getattr(slow, name)
        if not (a.view(np.int64) == b.view(np.int64)).all():
            raise AssertionError(f"the forward RK4 routes differ in {name}")
    driver_ms = driver_s * 1e3 * FORWARD_T_END / driver_t_end  # its cost is per step
    fast_ms = fast_s * 1e3
    ratio = driver_ms / fast_ms
    scaled = ""
    if driver_t_end != FORWARD_T_END:
        scaled = f" ({driver_t_end:g} s run × {FORWARD_T_END / driver_t_end:g})"
    rows = [
        Row(f"general driver: RK4 stage by stage, inputs one time at a time{scaled}", driver_ms,
            "ms", "1×"),
        Row("substep-grid route: inputs on the whole grid at once, numpy steps", fast_ms, "ms",
            f"{ratio:.1f}× quicker"),
    ]  # fmt: skip
    verdict = "meets" if ratio >= TARGET_FORWARD_RATIO else "misses"
    quoted = " ".join(f"'{r}'" for r in FORWARD_RATES)
    notes = [
        f"mecanum forward --robot competition --rates {quoted} --method rk4 --step "
        f"{FORWARD_STEP:g} --t-end {FORWARD_T_END:g} --dt {FORWARD_STEP:g}, in process; "
        f"minimum of {repeat} interleaved repeats (the driver's of {driver_repeat}); the "
        "rows of both are the same bit for bit.",
        f"The substep-grid route {verdict} the target of ≥ {TARGET_FORWARD_RATIO:g}× "
        f"({ratio:.1f}×).",
    ]
    metrics = {
        "forward_rk4_10s_ms": fast_ms,
        "forward_rk4_driver_10s_ms": driver_ms,
        "forward_rk4_driver_over_fast": ratio,
    }
    return Result("kinematics.forward_rk4", "Kinematic forward RK4, 10 s at 1 ms", rows,
                  metrics, notes)  # fmt: skip
