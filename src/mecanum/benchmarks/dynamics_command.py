"""Dynamics benchmarks of whole runs: the real-time factor beside MuJoCo, and ``mecanum simulate``.

Registered through :mod:`mecanum.benchmarks.dynamics` (which imports this module and
re-exports its names), after that module's RK4 table, whose measurements they reuse.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mecanum.benchmarks import Result, Row, benchmark
from mecanum.benchmarks.dynamics_setup import (
    ROBOT,
    STEP,
    SUBPROCESS_TIMEOUT,
    T_END,
    TARGET_COMMAND_S,
    _kernel_arguments,
    ours,
    torque_expressions,
)
from mecanum.geometry import RobotSpec, preset

__all__ = [
    "mujoco_realtime_factor",
    "realtime_factor",
    "simulate_argv",
    "simulate_available",
    "simulate_command",
]


def _measure(quick: bool):
    """The measurements of :func:`mecanum.benchmarks.dynamics.rk4_vs_naive` (made once)."""
    from mecanum.benchmarks.dynamics import _measure as measure

    return measure(quick)


#: A bare ``python -c "import numpy"`` on the idle 2-core machine of issue 18 [s]: the
#: target ``TARGET_COMMAND_S`` was set beside it, so their ratio is the target in units of
#: the yardstick measured in the same run, which a loaded machine moves less.
IDLE_IMPORT_NUMPY_S = 0.11


def _load_average() -> float:
    """The 1-minute load average (NaN where the platform has none)."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return math.nan


#: Rollers per wheel of the MuJoCo roller-level model, and its simulated time [s] (full, quick).
MUJOCO_ROLLERS = 8
MUJOCO_SIM_SECONDS = {False: 2.0, True: 0.5}
#: Target: a single simulated run of ours at least this many times faster than MuJoCo's
#: roller-level model for the same simulated time (ratio of the real-time factors).
TARGET_MUJOCO_RATIO = 100.0


def mujoco_realtime_factor(robot: RobotSpec, sim_seconds: float) -> tuple[float | None, str]:
    """MuJoCo's roller-level model of ``robot``: simulated seconds per wall second, and a note.

    Measured by :func:`mecanum.verify.testbed.realtime_factor` where ``mujoco`` (``pip install
    mecanum[mujoco]``) and the virtual testbed are installed; (None, why) otherwise. A failure
    of the testbed is reported in the note, not raised: the other benchmarks still count.
    """
    try:
        import mujoco  # noqa: F401  (the peer itself, before the testbed that wraps it)
    except ImportError:
        return None, "MuJoCo is not installed (pip install mecanum[mujoco])"
    try:
        from mecanum.verify.testbed import realtime_factor as measure
    except ImportError as exc:
        return None, f"the virtual testbed (mecanum.verify.testbed) is missing: {exc}"
    try:
        factor = float(measure(robot, rollers=MUJOCO_ROLLERS, sim_seconds=sim_seconds))
    except Exception as exc:  # a benchmark of a peer: say what failed, keep the run
        return None, f"the MuJoCo testbed failed: {type(exc).__name__}: {exc}"
    return factor, (
        f"MuJoCo roller-level model ({MUJOCO_ROLLERS} rollers per wheel), "
        f"{sim_seconds:g} s simulated, via mecanum.verify.testbed.realtime_factor"
    )


#: Repeats of the former figure, MuJoCo's real-time factor on its own motion (full, quick).
MUJOCO_REPEAT = {False: 3, True: 2}


def _former_mujoco_figure(quick: bool) -> tuple[float | None, str]:
    """The minimum of :func:`mujoco_realtime_factor` over a few runs (thesis, its own motion)."""
    best, why = None, ""
    for _ in range(MUJOCO_REPEAT[quick]):
        factor, why = mujoco_realtime_factor(preset(ROBOT), MUJOCO_SIM_SECONDS[quick])
        if factor is None:
            return None, why
        best = factor if best is None else max(best, factor)
    return best, why


@benchmark
def realtime_factor(quick: bool) -> Result:
    """Simulated seconds per wall second: ours beside MuJoCo's testbed at equal work."""
    from mecanum.benchmarks.mujoco_work import EQUAL_WORK_ROBOT, equal_work

    m = _measure(quick).metrics
    unit = "sim s / s"
    eq, eq_note = equal_work(quick)
    former, why = _former_mujoco_figure(quick)
    ratio, ratio_cpu = eq["ours_over_mujoco_realtime"], eq["ours_over_mujoco_realtime_cpu"]
    mj = eq["mujoco_realtime_factor"]

    def times(value, unit_="× MuJoCo"):
        return "" if value is None else f"{value:,.0f}{unit_}"

    rows = [
        Row(f"equal work, {EQUAL_WORK_ROBOT}: ours, simulate_dynamics(rk4, voltages), wall",
            eq["ours_equal_work_realtime_factor"], unit, times(ratio)),
        Row(f"equal work, {EQUAL_WORK_ROBOT}: MuJoCo roller-level testbed, wall", mj, unit,
            "" if mj is None else "1×"),
        Row("equal work: ours, CPU time of the thread", eq["ours_equal_work_realtime_factor_cpu"],
            unit, times(ratio_cpu)),
        Row("equal work: MuJoCo, CPU time of the thread", eq["mujoco_realtime_factor_cpu"], unit,
            "" if mj is None else "1×"),
        Row("equal work: ours vs testbed, largest position difference / path",
            eq["equal_work_position_rel"], "relative", ""),
        Row("equal work: ours vs testbed, largest heading difference / turn",
            eq["equal_work_heading_rel"], "relative", ""),
        Row("  ours with the testbed's strafe factor (tan δ' = η tan δ): position / path",
            eq["equal_work_strafe_corrected_position_rel"], "relative", ""),
        Row("  ours with the testbed's strafe factor: heading / turn",
            eq["equal_work_strafe_corrected_heading_rel"], "relative", ""),
        Row("equal work: ours vs DOP853 (rtol 1e-12), pose", eq["equal_work_ours_vs_reference_rel"],
            "relative", ""),
        Row(f"{ROBOT}: ours, simulate_dynamics(rk4), 10 ms output (the RK4 table's run)",
            m["ours_realtime_factor"], unit, ""),
        Row(f"{ROBOT}: ours, 1 ms output", m["ours_realtime_factor_dt1ms"], unit, ""),
        Row(f"{ROBOT}: ours, the compiled kernel alone", m["kernel_realtime_factor"], unit, ""),
        Row(f"{ROBOT}: naive sympy + KKT RK4", m["naive_realtime_factor"], unit, ""),
        Row(f"{ROBOT}: MuJoCo realtime_factor, its own wheel-rate motion (not equal work)",
            former, unit, ""),
    ]  # fmt: skip
    notes = [eq_note]
    if former is not None:
        notes.append(
            f"Not equal work (the figure this page carried before): {why}, stepping only, "
            f"best of {MUJOCO_REPEAT[quick]}; a different robot ({ROBOT}, 10 mm wheels) and "
            "motion (ramped wheel rates for 0.3 m/s) from ours' RK4 table."
        )
    if ratio is not None:
        # the lower of the two decides: under load the wall-time ratio flatters ours (MuJoCo's
        # long runs are descheduled, ours' short ones are not); idle, the two agree
        verdict = "meets" if min(ratio, ratio_cpu) >= TARGET_MUJOCO_RATIO else "misses"
        notes.append(
            f"At equal work ours {verdict} the target of ≥ {TARGET_MUJOCO_RATIO:g}× MuJoCo's "
            f"real-time factor ({ratio:,.0f}× in wall time, {ratio_cpu:,.0f}× in CPU time; "
            "the lower decides, since under load the wall-time ratio flatters ours)."
        )
    metrics = {k: m[k] for k in m if "realtime_factor" in k}
    metrics.update(eq)
    metrics["mujoco_realtime_factor_thesis"] = former
    return Result("dynamics.realtime_factor", "Real-time factor", rows, metrics, notes)


def _mecanum_command() -> list[str]:
    """The installed console script beside this interpreter, else ``python -m mecanum``."""
    script = Path(sys.executable).with_name("mecanum")
    return [str(script)] if script.exists() else [sys.executable, "-m", "mecanum"]


def simulate_available() -> bool:
    """Whether ``mecanum simulate --help`` exits 0."""
    proc = subprocess.run(
        [*_mecanum_command(), "simulate", "--help"],
        capture_output=True,
        timeout=SUBPROCESS_TIMEOUT,
        check=False,
    )
    return proc.returncode == 0


def simulate_argv(out: Path, t_end: float = T_END) -> list[str]:
    """``mecanum simulate`` of the thesis robot under :func:`torque_expressions`, RK4 1 kHz."""
    return [
        *_mecanum_command(),
        "simulate",
        "--robot",
        ROBOT,
        "--torques",
        *torque_expressions(),
        "--t-end",
        f"{t_end:g}",
        "--dt",
        f"{STEP:g}",
        "--method",
        "rk4",
        "--step",
        f"{STEP:g}",
        "--out",
        str(out),
        "--force",  # every repeat writes the same file
    ]


def _through_main(argv: list[str]) -> list[str]:
    """The command ``argv`` (of :func:`simulate_argv`) run by :func:`mecanum.cli.main` rather
    than the program's :func:`mecanum.cli.console`: the same work, the collector not frozen."""
    code = "import sys\nfrom mecanum.cli import main\nsys.exit(main())\n"
    return [sys.executable, "-c", code, *argv[len(_mecanum_command()) :]]


def _wall(argv: list[str], env: dict[str, str]) -> float:
    """Wall time [s] of one subprocess, from spawn to exit; it must succeed."""
    return _timed(argv, env)[0]


def _timed(argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall, CPU) time [s] of one subprocess: spawn to exit, and its user + system time.

    The CPU time of the child (``resource.getrusage(RUSAGE_CHILDREN)`` before and after,
    where the platform has it; else NaN) moves less with the machine's load than the wall
    time: a process waiting for a core spends wall time but no CPU time.
    """
    before = _children_cpu()
    start = time.perf_counter()
    subprocess.run(argv, env=env, capture_output=True, timeout=SUBPROCESS_TIMEOUT, check=True)
    wall = time.perf_counter() - start
    return wall, _children_cpu() - before


def _children_cpu() -> float:
    """User + system time [s] of this process's finished children (NaN where unknown)."""
    try:
        import resource
    except ImportError:  # Windows
        return math.nan
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _bytecode_envs(pycache: Path) -> tuple[dict[str, str], dict[str, str]]:
    """Environments of the command's subprocesses: (with a bytecode cache, without).

    With: Python writes and reads bytecode under ``pycache`` (``PYTHONPYCACHEPREFIX``) —
    the steady state of an installed package, whose bytecode is compiled once — without
    writing into the source tree. Without: ``PYTHONDONTWRITEBYTECODE=1`` and no prefix, so
    every module lacking an up-to-date ``__pycache__`` entry is compiled at every start.
    """
    base = {k: v for k, v in os.environ.items()
            if k not in ("PYTHONDONTWRITEBYTECODE", "PYTHONPYCACHEPREFIX")}  # fmt: skip
    return {**base, "PYTHONPYCACHEPREFIX": str(pycache)}, {**base, "PYTHONDONTWRITEBYTECODE": "1"}


def _in_process_phases(robot: RobotSpec, out: Path, repeat: int) -> dict[str, float]:
    """Phases of the command timed in this process (minimum of ``repeat``): the run, writing
    its CSV, formatting its numbers (by ``repr`` and by the compiled formatter), the kernel
    compiled ahead of time alone, and the two plain-float RK4 engines of the same run that
    serve where the kernels are not built (the twist-split one of a torque-driven one-shot
    run, and the plain copy of the kernel)."""
    from mecanum.io import _shortest_build
    from mecanum.io.results import write_timeseries_csv
    from mecanum.simulate import _kernels, _kernels_engine, _plain, _twist_rk4

    run = ours(robot, T_END, STEP, method="rk4", step=STEP)  # kernels loaded
    args = _kernel_arguments(robot, T_END, STEP)
    jit_rows = _kernels.rk4_dynamics(*args)[0]
    for engine in (_plain, _twist_rk4):
        if not np.array_equal(engine.rk4_dynamics(*args)[0], jit_rows):
            raise AssertionError(f"{engine.__name__} disagrees with the compiled kernel")
    block = np.column_stack(list(run.columns().values()))
    table = block.tolist()
    phases = {
        "run_s": lambda: ours(robot, T_END, STEP, method="rk4", step=STEP),
        "write_s": lambda: write_timeseries_csv(out, run.columns(), {"command": "bench"}),
        "format_s": lambda: "\n".join([",".join(map(repr, row)) for row in table]),
        "plain_s": lambda: _plain.rk4_dynamics(*args),
        "twist_s": lambda: _twist_rk4.rk4_dynamics(*args),
    }
    aot = _kernels_engine.compiled()
    if aot is not None:  # the RK4 kernel built by make kernels, what the run takes
        if not np.array_equal(aot.rk4_dynamics(*args)[0], jit_rows):
            raise AssertionError("the ahead-of-time kernel disagrees with the JIT kernel")
        phases["aot_s"] = lambda: aot.rk4_dynamics(*args)
    compiled = _shortest_build.current_module()
    if compiled is not None:  # the CSV writer's formatter, built by make kernels
        buffer = np.empty(block.size * (_shortest_build.MAX_CHARS + 1), dtype=np.uint8)
        text = buffer[: compiled.format_rows(block.view(np.uint64), buffer)].tobytes()
        if text != ("\n".join([",".join(map(repr, row)) for row in table]) + "\n").encode():
            raise AssertionError("the compiled formatter does not write repr's bytes")
        phases["format_compiled_s"] = lambda: compiled.format_rows(block.view(np.uint64), buffer)
    best = dict.fromkeys(phases, math.inf)
    for _ in range(repeat):
        for key, phase in phases.items():
            start = time.perf_counter()
            phase()
            best[key] = min(best[key], time.perf_counter() - start)
    return best


@benchmark
def simulate_command(quick: bool) -> Result:
    """``mecanum simulate ... --t-end 10 --dt 0.001 --method rk4``: wall time with start-up."""
    title = f"The whole command: mecanum simulate, {T_END:g} s at {1 / STEP:g} Hz (subprocess)"
    if not simulate_available():
        metrics = {"simulate_command_s": None}
        notes = ["`mecanum simulate --help` does not exit 0: the command is not there yet."]
        return Result("dynamics.simulate_command", title, [], metrics, notes)
    from mecanum.io.results import read_timeseries_csv

    repeat = 3 if quick else 10
    py = sys.executable
    robot = preset(ROBOT)
    with tempfile.TemporaryDirectory(prefix="mecanum-bench-") as tmp:
        out = Path(tmp) / "run.csv"
        short = Path(tmp) / "short.csv"
        variants = {
            "python_pass_s": [py, "-c", "pass"],
            "import_numpy_s": [py, "-c", "import numpy"],
            "python_import_mecanum_s": [py, "-c", "import mecanum"],
            "python_import_cli_s": [py, "-c", "import mecanum.cli"],
            "python_import_kernels_s": [py, "-c", "import mecanum.simulate._kernels"],
            "simulate_command_short_s": simulate_argv(short, t_end=0.01),
            "simulate_command_main_s": _through_main(simulate_argv(out)),
            "simulate_command_s": simulate_argv(out),
        }
        cached, uncached = _bytecode_envs(Path(tmp) / "pycache")
        # the first run fills the bytecode cache (and the numba cache where the kernels are not
        # compiled ahead of time)
        first = _wall(variants["simulate_command_s"], cached)
        load_before = _load_average()
        walls: dict[str, list[float]] = {key: [] for key in variants}
        cpus: dict[str, list[float]] = {key: [] for key in variants}
        best: dict[str, float] = {}
        for _ in range(repeat):
            for key, argv in variants.items():
                wall, cpu = _timed(argv, cached)
                walls[key].append(wall)
                cpus[key].append(cpu)
            key = "simulate_command_no_bytecode_cache_s"
            sample = _wall(variants["simulate_command_s"], uncached)
            best[key] = min(best.get(key, math.inf), sample)
        load_after = _load_average()
        for key in variants:
            best[key] = min(walls[key])
        spread = {key: (float(np.median(walls[key])), min(cpus[key])) for key in
                  ("import_numpy_s", "simulate_command_s")}  # fmt: skip
        # the command computes what the library does
        data = read_timeseries_csv(out)
        run = ours(robot, T_END, STEP, method="rk4", step=STEP)
        cols = run.columns()
        if data["t_s"].shape != run.t.shape:
            raise AssertionError(f"the command wrote {data['t_s'].size} rows, not {run.t.size}")
        worst = max(
            float(np.max(np.abs(data[k] - cols[k])) / max(np.max(np.abs(cols[k])), 1e-300))
            for k in ("x_m", "y_m", "psi_rad")
        )
        rows_written = int(data["t_s"].size)
        size_mb = out.stat().st_size / 1e6
        phases = _in_process_phases(robot, Path(tmp) / "inproc.csv", repeat)
    cold = _measure(quick).metrics
    m: dict = dict(best)
    m["simulate_command_first_s"] = first
    m["simulate_command_vs_library_rel"] = worst
    m["simulate_run_in_process_s"] = phases["run_s"]
    m["simulate_csv_write_in_process_s"] = phases["write_s"]
    m["simulate_csv_format_in_process_s"] = phases["format_s"]
    m["simulate_csv_format_compiled_in_process_s"] = phases.get("format_compiled_s")
    if m["simulate_csv_format_compiled_in_process_s"] is not None:
        m["repr_over_compiled_format"] = (
            phases["format_s"] / phases["format_compiled_s"])  # fmt: skip
    m["plain_float_rk4_in_process_s"] = phases["plain_s"]
    m["aot_rk4_kernel_in_process_s"] = phases.get("aot_s")
    m["twist_split_rk4_in_process_s"] = phases["twist_s"]
    for key, (median, cpu) in spread.items():
        stem = key.removesuffix("_s")
        m[f"{stem}_median_s"] = median
        m[f"{stem}_cpu_s"] = cpu
    m["simulate_command_repeats"] = repeat
    m["load_average_1min"] = [load_before, load_after]
    m["numba_cache_load_s"] = (
        cold["rk4_cold_cached_first_ms"] - cold["rk4_cold_cached_second_ms"]
    ) / 1e3
    total = m["simulate_command_s"]
    m["simulate_command_over_import_numpy"] = total / m["import_numpy_s"]
    m["simulate_command_over_import_numpy_median"] = (
        m["simulate_command_median_s"] / m["import_numpy_median_s"])  # fmt: skip
    m["simulate_command_over_import_numpy_cpu"] = (
        m["simulate_command_cpu_s"] / m["import_numpy_cpu_s"])  # fmt: skip
    # The target in the yardstick's units: 0.25 s beside the 0.11 s of an idle start of numpy
    m["target_over_import_numpy"] = TARGET_COMMAND_S / IDLE_IMPORT_NUMPY_S
    table = [
        ("python -c pass (interpreter start-up)", "python_pass_s"),
        ('python -c "import numpy" (the yardstick)', "import_numpy_s"),
        ('python -c "import mecanum"', "python_import_mecanum_s"),
        ('python -c "import mecanum.cli"', "python_import_cli_s"),
        ('python -c "import mecanum.simulate._kernels" (numba)', "python_import_kernels_s"),
        ("numba: loading the cached kernel (first − second call; not in the one-shot command)",
         "numba_cache_load_s"),
        ("mecanum simulate … --t-end 0.01 (fixed cost: start-up, imports, sidecar)",
         "simulate_command_short_s"),
        ("in process: simulate_dynamics of the 10 s run (warm)", "simulate_run_in_process_s"),
        ("  of which the RK4 kernel compiled ahead of time (the engine the command runs)",
         "aot_rk4_kernel_in_process_s"),
        (f"in process: write_timeseries_csv of {rows_written:,} rows ({size_mb:.1f} MB)",
         "simulate_csv_write_in_process_s"),
        ("  its numbers' shortest-repr text by float.__repr__ (the fallback)",
         "simulate_csv_format_in_process_s"),
        ("  the same bytes by the compiled formatter (io/_shortest, what the CSV writer runs)",
         "simulate_csv_format_compiled_in_process_s"),
        ("in process: the twist-split RK4 on Python floats (the one-shot engine without it)",
         "twist_split_rk4_in_process_s"),
        ("in process: the kernel's loop on plain Python floats (voltage runs', without it)",
         "plain_float_rk4_in_process_s"),
    ]  # fmt: skip
    rows = [Row(label, m[key], "s", f"{m[key] / total:.0%} of the command")
            for label, key in table if m[key] is not None]  # fmt: skip
    rows += [
        Row("mecanum simulate … --t-end 10 (the whole command)", total, "s",
            f"target ≤ {TARGET_COMMAND_S:g} s; "
            f"{m['simulate_command_over_import_numpy']:.1f}× import numpy"),
        Row(f"  median of the {repeat} (import numpy beside it: "
            f"{m['import_numpy_median_s']:.3f} s)", m["simulate_command_median_s"], "s",
            f"{m['simulate_command_over_import_numpy_median']:.1f}× import numpy"),
        Row("  the same run by mecanum.cli.main, without the program's gc.freeze",
            m["simulate_command_main_s"], "s",
            f"{m['simulate_command_main_s'] - total:+.3f} s"),
        Row(f"  CPU time, least of the {repeat} (import numpy: {m['import_numpy_cpu_s']:.3f} s)",
            m["simulate_command_cpu_s"], "s",
            f"{m['simulate_command_over_import_numpy_cpu']:.1f}× import numpy"),
        Row("  its first run in this benchmark (compiling the bytecode)", first, "s", ""),
        Row("  with PYTHONDONTWRITEBYTECODE=1 and no bytecode cache for edited sources",
            m["simulate_command_no_bytecode_cache_s"], "s", ""),
    ]  # fmt: skip
    verdict = "meets" if total <= TARGET_COMMAND_S else "misses"
    argv = simulate_argv(Path("TMP.csv"))
    shown = " ".join([Path(argv[0]).name, *argv[1:]])
    notes = [
        f"`{shown}`; wall time from spawn to exit, minimum of {repeat} interleaved repeats "
        "after a first run that fills the bytecode cache. Subprocesses keep their bytecode "
        "under a temporary PYTHONPYCACHEPREFIX (an installed package's steady state). "
        f"In-process rows: minimum of {repeat}; the numba row comes from the cold runs of "
        "the RK4 table. CPU time: user + system of the child (RUSAGE_CHILDREN), which a "
        f"loaded machine inflates less than the wall time. Load (1 min) "
        f"{load_before:.2f} before the repeats, {load_after:.2f} after.",
        f"In the yardstick's units the target is {m['target_over_import_numpy']:.1f}× import "
        f"numpy (0.25 s beside its idle {IDLE_IMPORT_NUMPY_S:g} s); the command is "
        f"{m['simulate_command_over_import_numpy']:.1f}× (least), "
        f"{m['simulate_command_over_import_numpy_median']:.1f}× (median), "
        f"{m['simulate_command_over_import_numpy_cpu']:.1f}× (CPU).",
        f"The command {verdict} the target of ≤ {TARGET_COMMAND_S:g} s ({total:.2f} s, "
        f'{m["simulate_command_over_import_numpy"]:.1f}× `python -c "import numpy"` '
        f"measured beside it, {m['import_numpy_s']:.3f} s). Its "
        f"CSV agrees with simulate_dynamics in process to {worst:.1e} relative (x, y, ψ).",
    ]
    if m.get("repr_over_compiled_format") is not None:
        notes.append(
            "The CSV's numbers: the compiled formatter (io/_shortest.py, Ryū, built by make "
            "kernels) wrote float.__repr__'s bytes for this run's table (checked here) "
            f"{m['repr_over_compiled_format']:.1f}× quicker than float.__repr__."
        )
    return Result("dynamics.simulate_command", title, rows, m, notes)
