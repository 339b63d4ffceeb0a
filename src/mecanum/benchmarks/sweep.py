"""Sweep benchmark: a 2,000-run sweep on a Dask LocalCluster with 1 and with 2 worker
processes (1 thread each), beside this process and local processes, and the overhead per
Dask task from a sweep of trivial runs.

Target: 2 workers give ≥ 1.7× the throughput of 1 worker. It runs with the others
(``mecanum bench``) or alone with ``python -m mecanum.benchmarks.sweep [--quick] [--json]``;
the workers need two free cores to show
the ratio (on a shared machine the figure says how busy it is as much as how the code
scales).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import time

from mecanum.benchmarks import Result, Row, benchmark
from mecanum.geometry import preset
from mecanum.studies.sweep import ParameterSpec, ScenarioSpec, SweepSpec
from mecanum.sweeps import DaskBackend, InlineBackend, ProcessBackend, run_sweep

N_RUNS = 2000
N_RUNS_QUICK = 400
CHUNK = 20
N_TRIVIAL = 400
TARGET_RATIO = 1.7


def workload(n_runs: int, *, chunk_size: int = CHUNK) -> SweepSpec:
    """A random sample over δ, l and the body mass; per run the energy-optimal voltages
    along a 1 s diagonal (201 samples) and three objectives."""
    return SweepSpec(
        robot=preset("thesis"),
        sampling="random",
        samples=n_runs,
        seed=1,
        chunk_size=chunk_size,
        parameters=(
            ParameterSpec(name="roller_angle_deg", distribution="uniform", low=20.0, high=70.0),
            ParameterSpec(name="l_m", distribution="uniform", low=0.08, high=0.15),
            ParameterSpec(name="body.mass_kg", distribution="normal", mean=0.8, std=0.05),
        ),
        scenarios=(
            ScenarioSpec(
                name="diagonal",
                analysis="allocate",
                objective="voltage",
                x="0.1*t**2",
                y="0.1*t**2",
                t_end=1.0,
                dt=0.005,
            ),
        ),
        objectives=("electrical_energy_J", "peak_current_A", "peak_wheel_rate_rad_s"),
        name="bench",
    )


def trivial(n_runs: int, chunk_size: int) -> SweepSpec:
    """Runs that cost almost nothing (inverse kinematics at 2 samples)."""
    return SweepSpec(
        robot=preset("thesis"),
        sampling="random",
        samples=n_runs,
        seed=2,
        chunk_size=chunk_size,
        parameters=(
            ParameterSpec(name="roller_angle_deg", distribution="uniform", low=20.0, high=70.0),
        ),
        scenarios=(
            ScenarioSpec(
                name="step", analysis="inverse", x="0.1*t", y="0", t_end=0.01, dt=0.01, rtol=1e-6
            ),
        ),
        objectives=("peak_wheel_rate_rad_s",),
        name="trivial",
    )


def _seconds(spec: SweepSpec, backend) -> tuple[float, object]:
    start = time.perf_counter()
    result = run_sweep(spec, backend=backend)
    return time.perf_counter() - start, result


def _first(pair: tuple[float, object]) -> float:
    return pair[0]


@contextlib.contextmanager
def environment_kept():
    """``os.environ`` as it was on entry, again on exit.

    distributed's nannies write their pre-spawn environment into the parent's ``os.environ``
    and leave it there (``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` and ``OPENBLAS_NUM_THREADS``
    = 1, ``MALLOC_TRIM_THRESHOLD_``, ``PYTHONHASHSEED``, …): every process started after the
    sweep — the planning benchmarks' cold processes — would inherit it, and the machine table
    of the run would report it as the environment the benchmarks ran in.
    """
    saved = dict(os.environ)
    try:
        yield
    finally:
        os.environ.clear()
        os.environ.update(saved)


@contextlib.contextmanager
def _cluster(n_workers: int):
    """A LocalCluster of ``n_workers`` single-threaded processes, connected and warmed up;
    the process's environment is kept (:func:`environment_kept`)."""
    from distributed import LocalCluster

    with environment_kept(), LocalCluster(
        host="127.0.0.1", n_workers=n_workers, threads_per_worker=1, processes=True,
        dashboard_address=":0",
    ) as cluster:  # fmt: skip
        backend = DaskBackend(cluster.scheduler_address)
        backend.open()
        try:
            # imports and first calls on every worker, outside the timing
            run_sweep(workload(4 * n_workers, chunk_size=2), backend=backend)
            yield backend
        finally:
            backend.close()


@benchmark
def sweep_dask(quick: bool) -> Result:
    """Throughput of 1 and 2 Dask workers on one sweep, and the overhead per task.

    Both clusters run side by side and are timed in turn, ``repeat`` times each, keeping
    the least time of each (other processes on the machine only ever add time; timing in
    turn exposes both to the same load). The overhead per task is
    (T(N one-run tasks) − T(one N-run task)) / (N − 1) on the 1-worker cluster: the same
    runs, so their own cost cancels.
    """
    n = N_RUNS_QUICK if quick else N_RUNS
    try:
        import distributed  # noqa: F401 (the peer of this benchmark)
    except ImportError:
        keys = ("sweep_dask1_runs_per_s", "sweep_dask2_runs_per_s", "sweep_dask_ratio_2_to_1",
                "sweep_dask_overhead_ms_per_task")  # fmt: skip
        return Result(
            "sweep_dask",
            "Parameter sweep on Dask",
            [],
            dict.fromkeys(keys),
            ["dask.distributed is not installed: pip install 'mecanum[dask]'"],
        )
    repeat = 1 if quick else 3
    spec = workload(n)
    run_sweep(workload(4, chunk_size=2))  # warm this process too
    t_inline, reference = min((_seconds(spec, InlineBackend()) for _ in range(repeat)), key=_first)
    t_proc, r_proc = min((_seconds(spec, ProcessBackend(2)) for _ in range(repeat)), key=_first)
    t1 = t2 = many = one = math.inf
    with _cluster(1) as b1, _cluster(2) as b2:
        for _ in range(repeat):
            d1, r1 = _seconds(spec, b1)
            d2, r2 = _seconds(spec, b2)
            t1, t2 = min(t1, d1), min(t2, d2)
            many = min(many, _seconds(trivial(N_TRIVIAL, 1), b1)[0])
            one = min(one, _seconds(trivial(N_TRIVIAL, N_TRIVIAL), b1)[0])
    identical = all(
        r.objectives.tobytes() == reference.objectives.tobytes() and r.errors == reference.errors
        for r in (r1, r2, r_proc)
    )
    ratio = t1 / t2
    overhead = (many - one) / (N_TRIVIAL - 1)
    rows = [
        Row("runs per s, this process", n / t_inline, "runs/s", f"{n} runs, {spec.n_chunks} tasks"),
        Row("runs per s, Dask 1 worker", n / t1, "runs/s"),
        Row("runs per s, Dask 2 workers", n / t2, "runs/s"),
        Row("runs per s, 2 local processes", n / t_proc, "runs/s",
            "start-up of the two processes included"),
        Row("throughput 2 workers / 1 worker", ratio, "×", f"target ≥ {TARGET_RATIO}"),
        Row("overhead per Dask task", overhead * 1e3, "ms",
            f"{N_TRIVIAL} one-run tasks against one task of the same runs"),
    ]  # fmt: skip
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    notes = [
        f"results of Dask (1 and 2 workers) and local processes bit-identical to this "
        f"process: {identical}",
        f"machine: {os.cpu_count()} CPUs, load average {load:.2f} at the end (other "
        "processes lower the ratio)",
    ]
    metrics = {
        "sweep_runs": n,
        "sweep_tasks": spec.n_chunks,
        "sweep_inline_runs_per_s": n / t_inline,
        "sweep_dask1_runs_per_s": n / t1,
        "sweep_dask2_runs_per_s": n / t2,
        "sweep_processes2_runs_per_s": n / t_proc,
        "sweep_dask_ratio_2_to_1": ratio,
        "sweep_dask_overhead_ms_per_task": overhead * 1e3,
        "sweep_identical": float(identical),
    }
    return Result("sweep_dask", "Parameter sweep on Dask", rows, metrics, notes)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mecanum.benchmarks.sweep", description=__doc__)
    parser.add_argument("--quick", action="store_true", help=f"{N_RUNS_QUICK} runs, not {N_RUNS}")
    parser.add_argument("--json", action="store_true", help="print the metrics as JSON")
    args = parser.parse_args(argv)
    result = sweep_dask(args.quick)
    if args.json:
        print(json.dumps(result.metrics, indent=2))
        return 0
    print(result.title)
    for row in result.rows:
        print(f"  {row.label:<36} {row.value:12.4g} {row.unit:<7} {row.note}")
    for note in result.notes:
        print(f"  {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
