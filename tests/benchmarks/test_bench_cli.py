"""``mecanum bench``: the JSON contract, the output checks, the Markdown page. Timings never
decide a test: the contract test checks keys and types, not values.

The whole ``mecanum bench --quick`` takes about a minute (Dask clusters, cold subprocesses,
compilations); the tests here run its smallest benchmarks, those of
:mod:`mecanum.benchmarks.kinematics`, through the command line, and check the JSON object on
that real run. What another benchmark module promises is checked by its own tests
(``test_bench_dynamics.py``) and, for a missing peer, by the "null" path below.
"""

from __future__ import annotations

import json
import math
import os
import sys

import pytest

from mecanum import benchmarks
from mecanum.benchmarks import runner
from mecanum.cli import main

#: The keys `mecanum bench --json` promises (issue 7; docs/cli.md), each a number or null,
#: by the benchmark module that measures them.
REQUIRED = {
    "mecanum.benchmarks.kinematics": (
        "ik_batch_ns_per_sample",
        "copy_floor_ns_per_sample",
        "ik_call_us",
        "wpimath_ik_call_us",
    ),
    "mecanum.benchmarks.dynamics": (
        "rk4_10s_ms",
        "naive_rk4_10s_ms",
        "ours_realtime_factor",
        "mujoco_realtime_factor",
    ),
    "mecanum.benchmarks.batch": ("batch_robot_steps_per_s", "batch_flop_roof_robot_steps_per_s"),
    "mecanum.benchmarks.sweep": ("sweep_dask_ratio_2_to_1", "sweep_dask_overhead_ms_per_task"),
}
#: The smallest benchmarks, run for real through the command line.
SMALLEST = "mecanum.benchmarks.kinematics"


def test_every_module_that_promises_keys_is_run_by_bench():
    assert set(REQUIRED) <= set(benchmarks.MODULES)


@pytest.mark.slow
def test_quick_json_prints_one_object_of_numbers(capsys, monkeypatch):
    monkeypatch.setattr(benchmarks, "MODULES", (SMALLEST,))
    assert main(["bench", "--quick", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # one JSON object and nothing else
    assert isinstance(data, dict) and data["quick"] is True
    missing = [k for k in REQUIRED[SMALLEST] if k not in data]
    assert not missing, missing
    for key, value in data.items():
        if key in ("quick", "machine"):
            continue
        assert value is None or (isinstance(value, int | float) and math.isfinite(value)), key
    for key in ("ik_batch_ns_per_sample", "copy_floor_ns_per_sample", "ik_call_us"):
        assert data[key] > 0  # measured, not a placeholder
    assert isinstance(data["machine"], dict) and "cpu" in data["machine"]


def test_a_missing_peer_gives_its_keys_as_null(monkeypatch):
    # Without dask.distributed the sweep benchmark still names its keys, with None (JSON
    # null), and measures nothing.
    from mecanum.benchmarks.sweep import sweep_dask

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed: ImportError
    result = sweep_dask(True)
    assert result.rows == [] and "dask.distributed is not installed" in result.notes[0]
    assert set(REQUIRED["mecanum.benchmarks.sweep"]) <= set(result.metrics)
    assert all(v is None for v in result.metrics.values())


@pytest.mark.slow
def test_the_sweep_clusters_leave_the_environment_as_they_found_it():
    # distributed's nannies write OMP/MKL/OPENBLAS_NUM_THREADS=1, PYTHONHASHSEED, ... into the
    # parent's os.environ and leave them: the planning benchmarks' processes, started after
    # the sweep, would inherit them, and the machine table would report them
    pytest.importorskip("distributed")
    from mecanum.benchmarks.sweep import _cluster

    before = dict(os.environ)
    with _cluster(1) as backend:
        assert backend.workers == 1
        inside = dict(os.environ)
    assert dict(os.environ) == before
    assert inside != before  # what there was to undo (distributed 2026.x sets these)


def test_existing_out_is_refused_before_any_work(tmp_path, capsys):
    page = tmp_path / "performance.md"
    page.write_text("# mine\n", encoding="utf-8")
    assert main(["bench", "--quick", "--out", str(page)]) == 2
    err = capsys.readouterr().err
    assert f"--out {page}: exists already; give --force" in err
    assert page.read_text(encoding="utf-8") == "# mine\n"


@pytest.mark.parametrize(
    ("out", "message"),
    [("{tmp}/no/such/dir/p.md", "does not exist"), ("{tmp}/p.txt", "give a Markdown file")],
)
def test_bad_out_is_an_input_error(tmp_path, capsys, out, message):
    assert main(["bench", "--out", out.format(tmp=tmp_path)]) == 2
    assert message in capsys.readouterr().err


def test_markdown_section_replaces_only_the_generated_part():
    old = f"# Page\n\nkept above\n\n{runner.BEGIN}\nold run\n{runner.END}\n\nkept below\n"
    new = runner.updated_page(old, f"{runner.BEGIN}\nnew run\n{runner.END}\n")
    assert new == f"# Page\n\nkept above\n\n{runner.BEGIN}\nnew run\n{runner.END}\n\nkept below\n"
    fresh = runner.updated_page(None, f"{runner.BEGIN}\nrun\n{runner.END}\n")
    assert fresh.startswith("# Performance") and fresh.endswith(f"{runner.END}\n")


def test_run_executes_only_the_listed_modules(monkeypatch):
    from mecanum import benchmarks

    def stray(quick):  # registered by some script outside the package
        raise AssertionError("a stray benchmark ran")

    monkeypatch.setattr(benchmarks, "MODULES", ())
    monkeypatch.setattr(benchmarks, "REGISTRY", [stray])
    assert runner.run(True) == []


def test_python_m_bench_is_the_same_runner():
    # `make bench` runs `python -m bench`: the thin entry point must reach the package's runner
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    proc = subprocess.run([sys.executable, "-m", "bench", "--help"], cwd=root,
                          capture_output=True, text=True, timeout=120, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "--quick" in proc.stdout and "--out" in proc.stdout
