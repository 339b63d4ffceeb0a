"""``mecanum sweep``: sweep files, run lists, results against independent routes, backends.

Independent facts used here: the wheel Jacobian (K4) of the rollers (δ, −δ, −δ, δ) in closed
form (``docs/theory/kinematics.md`` §12: R J_B rows [1, ∓cot δ, ∓(l cot δ + d)]), the
uniform acceleration of the symmetric robot under equal torques (thesis §2.4), numpy's
documented Generator draws, the allocation called directly on a robot read from a robot
file, and the files themselves (bytes, modification times) for resuming and backends.
"""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cli_support import run as run_cli
from mecanum.errors import ConfigError, InputError
from mecanum.io.sweep_spec import load_sweep_spec, parse_sweep_toml
from mecanum.io.sweep_store import read_results_csv
from mecanum.studies.sweep import SweepResult, run_list
from mecanum.sweeps import InlineBackend, ProcessBackend, run_sweep

ROOT = Path(__file__).parents[2]
EXAMPLE = ROOT / "examples" / "sweep-roller-angle.toml"

#: Closed forms against the model's floats: a few ulps of arithmetic on O(1..100) values.
CLOSED_FORM = dict(rtol=1e-12, atol=0.0)
#: The dynamics integrated by DOP853 at rtol 1e-12 against the closed-form x(t): the
#: integrator's accuracy contract is ≤ 1e-9 relative (DESIGN §5).
INTEGRATED = dict(rtol=1e-9, atol=0.0)

BASE = """
schema_version = 1
name = "t"
robot = "thesis"
objectives = ["peak_wheel_rate_rad_s"]
{top}
[[parameters]]
name = "roller_angle_deg"
{param}

[scenario]
analysis = "inverse"
x = "0"
y = "0.1*t"
t_end_s = 1.0
dt_s = 0.25
"""


def spec_text(param: str = "values = [30, 45, 60]", top: str = "") -> str:
    return BASE.format(param=param, top=top)


def write(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


# -- the run list ---------------------------------------------------------------------------


def test_range_includes_stop_and_is_exact():
    spec = parse_sweep_toml(spec_text("start = 5\nstop = 90\nstep = 5"), source="s.toml")
    assert spec.parameters[0].values == tuple(float(d) for d in range(5, 91, 5))


def test_linspace_and_explicit_values():
    spec = parse_sweep_toml(spec_text("start = 10\nstop = 80\nnum = 8"), source="s.toml")
    assert spec.parameters[0].values == (10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0)
    spec = parse_sweep_toml(spec_text("values = [60, 30.5]"), source="s.toml")
    assert spec.parameters[0].values == (60.0, 30.5)  # the order as given


def test_grid_is_the_cartesian_product_last_parameter_fastest():
    text = spec_text("values = [30, 60]").replace(
        "[scenario]", '[[parameters]]\nname = "l_m"\nvalues = [0.1, 0.2, 0.3]\n\n[scenario]'
    )
    spec = parse_sweep_toml(text, source="s.toml")
    assert run_list(spec) == [
        (30.0, 0.1), (30.0, 0.2), (30.0, 0.3), (60.0, 0.1), (60.0, 0.2), (60.0, 0.3),
    ]  # fmt: skip
    assert spec.n_runs == 6


RANDOM = """
schema_version = 1
robot = "thesis"
sampling = "random"
samples = 50
seed = 7
objectives = ["peak_wheel_rate_rad_s"]
[[parameters]]
name = "roller_angle_deg"
distribution = "uniform"
low = 20
high = 70
[[parameters]]
name = "d_m"
distribution = "normal"
mean = 0.05
std = 0.005
[[parameters]]
name = "scenario"
distribution = "choice"
values = ["a", "b"]
[scenarios.a]
analysis = "inverse"
x = "0.1*t"
y = "0"
t_end_s = 1
dt_s = 0.5
[scenarios.b]
analysis = "inverse"
x = "0"
y = "0.1*t"
t_end_s = 1
dt_s = 0.5
"""


def test_random_sample_is_numpys_documented_draws_in_parameter_order():
    spec = parse_sweep_toml(RANDOM, source="r.toml")
    rng = np.random.default_rng(7)  # the documented recipe, written out independently
    delta = rng.uniform(20, 70, 50)
    d = rng.normal(0.05, 0.005, 50)
    pick = rng.integers(2, size=50)
    expected = [(a, b, "ab"[k]) for a, b, k in zip(delta, d, pick, strict=True)]
    assert run_list(spec) == expected
    assert run_list(parse_sweep_toml(RANDOM, source="r.toml")) == expected  # same spec, same runs
    other = parse_sweep_toml(RANDOM.replace("seed = 7", "seed = 8"), source="r.toml")
    assert run_list(other) != expected
    assert all(20 <= r[0] < 70 for r in expected)


# -- results against independent routes -----------------------------------------------------


def test_sideways_wheel_rates_follow_the_jacobian_closed_form():
    # Sideways at v: R φ̇_i = ∓cot δ · v for rollers (δ, −δ, −δ, δ) (K4), so the peak is
    # v |cot δ| / R whatever the sign pattern.
    spec = parse_sweep_toml(spec_text("start = 15\nstop = 75\nstep = 15"), source="s.toml")
    result = run_sweep(spec)
    v, R = 0.1, 0.01
    expected = [v / math.tan(math.radians(d)) / R for d in (15, 30, 45, 60, 75)]
    np.testing.assert_allclose(result.objectives[:, 0], expected, **CLOSED_FORM)
    assert result.errors == ("",) * 5


def test_spin_wheel_rates_over_a_layout_grid():
    # A spin at ω: R φ̇_i = ∓(l cot δ + d) ω (K4); at δ = 45° the peak is ω (l + d) / R.
    text = spec_text("values = [45]").replace(
        "[scenario]",
        '[[parameters]]\nname = "l_m"\nvalues = [0.1, 0.2]\n'
        '[[parameters]]\nname = "d_m"\nvalues = [0.05, 0.08]\n\n[scenario]',
    )
    text = text.replace('x = "0"\ny = "0.1*t"', 'x = "0"\ny = "0"\npsi = "2*t"')
    result = run_sweep(parse_sweep_toml(text, source="s.toml"))
    expected = [2 * (l + d) / 0.01 for l in (0.1, 0.2) for d in (0.05, 0.08)]
    np.testing.assert_allclose(result.objectives[:, 0], expected, **CLOSED_FORM)


SIMULATE = """
schema_version = 1
robot = "thesis"
objectives = ["final_x_m", "final_position_error_m"]
[[parameters]]
name = "body.mass_kg"
values = [0.5, 0.8, 1.6]
[scenario]
analysis = "simulate"
torques = ["1e-4", "1e-4", "1e-4", "1e-4"]
t_end_s = 1.0
dt_s = 0.5
target_x_m = 0.0
target_y_m = 0.0
"""


def test_simulate_uniform_acceleration_over_body_mass():
    # Equal torques M on the symmetric robot: x = 2 M t² / (R (m + 4 J/R²)), m the whole
    # mass (body + 4 wheels of 0.02 kg), J = ½ m_w R² (thesis §2.4, the preset's values).
    result = run_sweep(parse_sweep_toml(SIMULATE, source="sim.toml"))
    R, J, M = 0.01, 0.5 * 0.02 * 0.01**2, 1e-4
    expected = [2 * M / (R * (mb + 4 * 0.02 + 4 * J / R**2)) for mb in (0.5, 0.8, 1.6)]
    np.testing.assert_allclose(result.objectives[:, 0], expected, **INTEGRATED)
    # the target is the start: the error is the distance travelled (y stays 0)
    np.testing.assert_allclose(result.objectives[:, 1], expected, **INTEGRATED)


def test_example_rows_equal_the_allocation_called_directly():
    """Rows of the shipped example against allocate() on a robot read from a robot file."""
    from mecanum.allocation import allocate
    from mecanum.geometry import preset
    from mecanum.io import robot_file
    from mecanum.simulate import output_times
    from mecanum.trajectory import ExpressionTrajectory

    spec = load_sweep_spec(EXAMPLE)
    result = run_sweep(spec, max_chunks=None)
    deltas = [row[0] for row in result.values]
    traj = ExpressionTrajectory("0.05*t**2", "0.05*t**2", "0")
    t = output_times(0.0, 2.0, 0.01)
    for delta in (15.0, 45.0, 70.0):
        tables = robot_file.robot_to_dict(preset("thesis"))
        for wheel, sign in zip(tables["wheels"], (1, -1, -1, 1), strict=True):
            wheel["roller_angle_deg"] = sign * delta
        robot = robot_file.robot_from_dict(tables)
        direct = allocate(robot, traj, t, objective="voltage")
        row = deltas.index(delta)
        assert result.objectives[row, 0] == direct.electrical_energy[-1]
        assert result.objectives[row, 1] == direct.input_work[-1]
        assert result.objectives[row, 2] == np.max(np.abs(direct.currents))
        assert result.objectives[row, 3] == np.max(np.abs(direct.wheel_rates))
    # δ = 90°: the rollers along the axles cannot push sideways; the row records it
    last = deltas.index(90.0)
    assert np.isnan(result.objectives[last]).all()
    assert result.errors[last].startswith("SingularConfigurationError: ")
    assert result.n_failed == 1


def test_a_motor_choice_equals_the_robot_file_with_that_motor(tmp_path):
    from mecanum.allocation import allocate
    from mecanum.geometry import preset
    from mecanum.io import robot_file
    from mecanum.simulate import output_times
    from mecanum.trajectory import ExpressionTrajectory

    big = {"nominal_voltage_V": 12.0, "nominal_torque_Nm": 0.05, "nominal_speed_rad_s": 300.0,
           "stall_torque_Nm": 0.4, "gear_ratio": 19.0}  # fmt: skip
    text = f"""
    schema_version = 1
    robot = "thesis"
    objectives = ["electrical_energy_J", "peak_voltage_V"]
    [[parameters]]
    name = "motor"
    values = ["big"]
    [[parameters]]
    name = "motor.gear_ratio"
    values = [19, 38]
    [motors.big]
    {chr(10).join(f"{k} = {v}" for k, v in big.items())}
    [scenario]
    analysis = "allocate"
    objective = "voltage"
    x = "0.1*t**2"
    y = "0"
    t_end_s = 1
    dt_s = 0.05
    """
    result = run_sweep(load_sweep_spec(write(tmp_path, text)))
    traj = ExpressionTrajectory("0.1*t**2", "0", "0")
    t = output_times(0.0, 1.0, 0.05)
    for row, ratio in enumerate((19.0, 38.0)):
        tables = robot_file.robot_to_dict(preset("thesis"))
        tables["motor"] = {**big, "gear_ratio": ratio}
        direct = allocate(robot_file.robot_from_dict(tables), traj, t, objective="voltage")
        assert result.objectives[row, 0] == direct.electrical_energy[-1]
        assert result.objectives[row, 1] == np.max(np.abs(direct.voltages))


def test_random_invalid_draws_fail_in_their_rows_only():
    text = RANDOM.replace(
        'name = "d_m"\ndistribution = "normal"\nmean = 0.05\nstd = 0.005',
        'name = "radius_m"\ndistribution = "normal"\nmean = 0.005\nstd = 0.01',
    )
    result = run_sweep(parse_sweep_toml(text, source="r.toml"))
    radius = np.array([row[1] for row in result.values])
    failed = np.array([bool(e) for e in result.errors])
    np.testing.assert_array_equal(failed, radius <= 0)  # exactly the rows with R ≤ 0
    assert failed.any() and not failed.all()
    assert all("radius_m must be > 0" in e for e in np.array(result.errors)[failed])
    assert np.isnan(result.objectives[failed]).all()
    assert np.isfinite(result.objectives[~failed]).all()


# -- backends: the same numbers everywhere ---------------------------------------------------


def _same(a: SweepResult, b: SweepResult) -> None:
    assert a.values == b.values
    assert a.errors == b.errors
    # bit for bit: the same bytes, NaN where a run failed
    assert a.objectives.tobytes() == b.objectives.tobytes()


def test_local_processes_equal_this_process():
    spec = parse_sweep_toml(RANDOM.replace("samples = 50", "samples = 12"), source="r.toml")
    _same(run_sweep(spec, backend=InlineBackend()), run_sweep(spec, backend=ProcessBackend(2)))


@pytest.mark.slow
def test_dask_cluster_on_loopback_equals_this_process(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    from mecanum.benchmarks.sweep import environment_kept

    spec = load_sweep_spec(EXAMPLE)
    inline = run_sweep(spec)
    # the nannies' thread variables must not reach the later tests of this worker
    with environment_kept(), distributed.LocalCluster(
        host="127.0.0.1", n_workers=2, threads_per_worker=1, processes=True,
        dashboard_address=":0",  # any free port: 8787 may be taken on a shared machine
    ) as cluster:  # fmt: skip
        from mecanum.sweeps import DaskBackend

        backend = DaskBackend(cluster.scheduler_address)
        backend.open()
        try:
            assert backend.workers == 2
            _same(inline, run_sweep(spec, backend=backend))
        finally:
            backend.close()
        code, _, err = run_cli(capsys, "sweep", str(EXAMPLE), "--out", str(tmp_path / "dask"),
                                 "--scheduler", cluster.scheduler_address)  # fmt: skip
        assert code == 0, err
    code, _, err = run_cli(capsys, "sweep", str(EXAMPLE), "--out", str(tmp_path / "local"),
                             "--workers", "2")  # fmt: skip
    assert code == 0, err
    for name in ("results.csv", "electrical_energy_J.png"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "local" / name).read_bytes()


def test_unreachable_scheduler_is_an_input_error():
    pytest.importorskip("distributed")
    from mecanum.sweeps import DaskBackend

    with pytest.raises(InputError, match=r"--scheduler tcp://127\.0\.0\.1:9: cannot connect"):
        DaskBackend("tcp://127.0.0.1:9", timeout=0.5).open()


# -- the command: outputs, resume ------------------------------------------------------------


def test_cli_writes_table_parquet_figures_and_summary(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = run_cli(capsys, "sweep", str(EXAMPLE), "--out", str(out), "--workers",
                                "1", "--json")  # fmt: skip
    assert (code, err) == (0, "")
    summary = json.loads(stdout)
    table = read_results_csv(out / "results.csv")
    assert table["run"] == [str(k) for k in range(18)]
    assert [float(v) for v in table["roller_angle_deg"]] == [float(d) for d in range(5, 91, 5)]
    energy = np.array([float(v) for v in table["electrical_energy_J"]])
    best = int(np.nanargmin(energy))
    assert summary["best"]["electrical_energy_J"] == {
        "run": best, "value": energy[best], "parameters": {"roller_angle_deg": 5.0 * (best + 1)},
    }  # fmt: skip
    assert summary["failed_runs"] == 1 and table["error"][17].startswith("Singular")
    sidecar = json.loads((out / "results.csv.json").read_text())
    assert sidecar["spec_digest"] == load_sweep_spec(EXAMPLE).digest
    assert sidecar["columns"] == list(table)
    pq = pytest.importorskip("pyarrow.parquet")
    parquet = pq.read_table(out / "results.parquet").to_pydict()
    assert parquet["electrical_energy_J"][:17] == energy[:17].tolist()  # bit for bit
    assert parquet["error"] == table["error"]
    for name in load_sweep_spec(EXAMPLE).objectives:
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _chunk_times(out: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in sorted((out / "chunks").glob("chunk-*.json"))}


def test_resume_skips_finished_chunks_and_gives_the_same_table(tmp_path, capsys):
    out = tmp_path / "out"
    args = ("sweep", str(EXAMPLE), "--out", str(out), "--workers", "1")
    code, stdout, err = run_cli(capsys, *args, "--max-chunks", "2")
    assert (code, err) == (0, "")
    assert "2 of 6 chunks finished" in stdout
    assert not (out / "results.csv").exists()
    before = _chunk_times(out)
    assert list(before) == ["chunk-000000.json", "chunk-000001.json"]
    contents = {n: (out / "chunks" / n).read_bytes() for n in before}
    code, stdout, err = run_cli(capsys, *args, "--json")
    assert (code, err) == (0, "")
    summary = json.loads(stdout)
    assert (summary["reused_chunks"], summary["computed_chunks"]) == (2, 4)
    after = _chunk_times(out)
    assert {n: after[n] for n in before} == before  # not rewritten
    assert {n: (out / "chunks" / n).read_bytes() for n in before} == contents
    # the same table as a sweep never interrupted
    code, _, err = run_cli(capsys, "sweep", str(EXAMPLE), "--out", str(tmp_path / "whole"),
                           "--workers", "1")  # fmt: skip
    assert code == 0, err
    assert (out / "results.csv").read_bytes() == (tmp_path / "whole" / "results.csv").read_bytes()


def test_a_changed_spec_is_refused_then_started_over_with_force(tmp_path, capsys):
    out = tmp_path / "out"
    spec = write(tmp_path, spec_text())
    code, _, err = run_cli(capsys, "sweep", str(spec), "--out", str(out), "--workers", "1",
                           "--max-chunks", "1")  # fmt: skip
    assert code == 0, err
    spec.write_text(spec_text("values = [30, 45, 50]"), encoding="utf-8")
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    code, stdout, err = run_cli(capsys, "sweep", str(spec), "--out", str(out), "--workers", "1")
    assert code == 2 and stdout == ""
    assert f"--out {out}: {out / 'chunks'} holds chunks of another sweep" in err
    assert "give --force" in err
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == before
    code, _, err = run_cli(capsys, "sweep", str(spec), "--out", str(out), "--workers", "1",
                           "--force")  # fmt: skip
    assert code == 0, err
    assert read_results_csv(out / "results.csv")["roller_angle_deg"] == ["30.0", "45.0", "50.0"]


def test_finished_results_are_not_replaced_without_force(tmp_path, capsys):
    spec = write(tmp_path, spec_text())
    out = tmp_path / "out"
    assert run_cli(capsys, "sweep", str(spec), "--out", str(out), "--workers", "1")[0] == 0
    code, _, err = run_cli(capsys, "sweep", str(spec), "--out", str(out), "--workers", "1")
    assert code == 2
    assert f"--out {out / 'results.csv'}: exists already; give --force to replace it" in err
    code, stdout, err = run_cli(capsys, "sweep", str(spec), "--out", str(out), "--workers",
                                "1", "--force", "--json")  # fmt: skip
    assert code == 0, err
    assert json.loads(stdout)["computed_chunks"] == 0  # every chunk reused


# -- bad input: exit 2, every problem named, nothing written ----------------------------------


def assert_input_error(capsys, tmp_path: Path, *argv: str, expect: list[str]) -> list[str]:
    before = set(tmp_path.rglob("*"))
    code, out, err = run_cli(capsys, *argv)
    assert code == 2, err
    assert out == ""
    lines = err.splitlines()
    assert all(line.startswith("mecanum: error: ") for line in lines), err
    assert "Traceback" not in err
    for e in expect:
        assert any(e in line for line in lines), (e, err)
    assert len(lines) == len(expect), err
    assert set(tmp_path.rglob("*")) == before
    return lines


BAD_SPECS = [
    (spec_text(top="chunks = 3"), ["unknown top-level key 'chunks' (did you mean 'chunk_size'?"]),
    (spec_text().replace('"roller_angle_deg"', '"roller_angle"'),
     ["parameters[1] (roller_angle): unknown parameter (known: roller_angle_deg"]),
    (spec_text("start = 5\nstop = 90\nstep = 0"),
     ["parameters[1] (roller_angle_deg).step must be > 0"]),
    (spec_text("values = [0, 45]"),
     ["parameters[1] (roller_angle_deg): values[1] = 0.0: front_left: roller_angle_deg = 0"]),
    (spec_text(top='sampling = "random"'),
     ["samples is missing", "parameters[1] (roller_angle_deg).distribution must be one of"]),
    (spec_text().replace('"peak_wheel_rate_rad_s"', '"electrical_energy_J"'),
     ["objectives[1]: electrical_energy_J needs the analysis 'allocate' or 'simulate'; "
      "scenario 'default' runs 'inverse'"]),
    (spec_text().replace('y = "0.1*t"', 'y = "0.1*u"'), ["scenario.y: unknown name 'u'"]),
    (spec_text().replace('y = "0.1*t"', 'y = "__import__(1)"'), ["scenario.y: "]),
    (spec_text().replace("dt_s = 0.25", "dt_s = -1"), ["scenario.dt_s must be > 0, got -1.0"]),
    (spec_text().replace('robot = "thesis"', 'robot = "nope.toml"'),
     ["robot: 'nope.toml' is neither a robot file"]),
    (spec_text().replace('analysis = "inverse"', 'analysis = "inverse"\ntorques = ["1"]'),
     ["scenario.torques does not apply to analysis = 'inverse'"]),
    (spec_text().replace("schema_version = 1", "schema_version = 2"),
     ["schema_version must be 1, got 2"]),
    (spec_text().replace('name = "roller_angle_deg"', 'name = "wheels[7].radius_m"'),
     ["parameters[1] (wheels[7].radius_m): wheel 7 does not exist: the robot has 4 wheels"]),
    (spec_text().replace('name = "roller_angle_deg"', 'name = "motor"'),
     ["parameters[1] (motor).values must be names (strings), got 30.0"]),
]  # fmt: skip


@pytest.mark.parametrize(("text", "expect"), BAD_SPECS, ids=[e[0][:40] for _, e in BAD_SPECS])
def test_bad_spec_is_exit_2_naming_file_and_key(tmp_path, capsys, text, expect):
    spec = write(tmp_path, text)
    out = tmp_path / "out"
    assert_input_error(capsys, tmp_path, "sweep", str(spec), "--out", str(out),
                       expect=[f"mecanum: error: {spec}: {e}" for e in expect])  # fmt: skip


def test_every_problem_of_a_spec_is_reported_at_once(tmp_path, capsys):
    text = spec_text("values = [0]", top="chunk_size = 0\nbogus = 1").replace(
        "dt_s = 0.25", "dt_s = 0"
    )
    spec = write(tmp_path, text)
    assert_input_error(capsys, tmp_path, "sweep", str(spec), "--out", str(tmp_path / "o"),
                       expect=["unknown top-level key 'bogus'", "chunk_size must be >= 1, got 0",
                               "scenario.dt_s must be > 0"])  # fmt: skip


@pytest.mark.parametrize(
    ("flags", "expect"),
    [
        (["--workers", "0"], "--workers must be between 1 and 1024, got 0"),
        (["--workers", "two"], "--workers must be a whole number >= 1, got 'two'"),
        (["--scheduler", "localhost"], "--scheduler must be a scheduler address such as tcp://"),
        (["--scheduler", "tcp://h:1", "--workers", "2"], "give one of the two"),
        (["--max-chunks", "-1"], "--max-chunks must be between 1"),
    ],
)
def test_bad_flags_are_exit_2(tmp_path, capsys, flags, expect):
    spec = write(tmp_path, spec_text())
    assert_input_error(capsys, tmp_path, "sweep", str(spec), "--out", str(tmp_path / "o"),
                       *flags, expect=[expect])  # fmt: skip


def test_missing_spec_file_and_output_parent(tmp_path, capsys):
    assert_input_error(
        capsys, tmp_path, "sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "a" / "b"),
        expect=[f"{tmp_path / 'none.toml'}: no such sweep file",
                f"--out {tmp_path / 'a' / 'b'}: directory {tmp_path / 'a'} does not exist"],
    )  # fmt: skip


def test_a_parameter_twice_and_a_layout_key_on_a_kiwi_are_config_errors():
    twice = spec_text().replace("[scenario]", '[[parameters]]\nname = "wheels.roller_angle_deg"\n'
                                'values = [30]\n\n[scenario]')  # fmt: skip
    with pytest.raises(ConfigError, match=r"parameters\[2\] \(wheels.roller_angle_deg\): the "
                       r"same parameter as parameters\[1\]"):  # fmt: skip
        parse_sweep_toml(twice, source="s.toml")
    kiwi = spec_text().replace('"thesis"', '"kiwi"').replace('"roller_angle_deg"', '"l1_m"')
    with pytest.raises(ConfigError, match=r"need the four-wheel layout of thesis §2\.2"):
        parse_sweep_toml(kiwi, source="s.toml")


# -- figures ---------------------------------------------------------------------------------


def test_plot_draws_the_table_and_counts_failed_runs():
    from mecanum.report.sweep import objective_figure, plot_objective

    result = run_sweep(load_sweep_spec(EXAMPLE))
    ax = plot_objective(result, "peak_current_A", "roller_angle_deg")
    (line,) = ax.lines
    np.testing.assert_array_equal(line.get_xdata(), np.arange(5.0, 90.0, 5.0))
    np.testing.assert_array_equal(line.get_ydata(), result.objectives[:17, 2])
    assert ax.get_xlabel() == "roller_angle_deg" and ax.get_ylabel() == "peak_current_A [A]"
    assert "1 failed run not shown" in ax.get_title()
    assert len(objective_figure(result, "input_work_J").axes) == 1


def test_random_sample_plots_points_and_categories():
    from mecanum.report.sweep import plot_objective

    result = run_sweep(parse_sweep_toml(RANDOM.replace("samples = 50", "samples = 8"), source="r"))
    ax = plot_objective(result, "peak_wheel_rate_rad_s", "scenario")
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b"]
    assert set(ax.lines[0].get_xdata().tolist()) <= {0.0, 1.0}
    assert len(ax.lines[0].get_xdata()) == 8


def test_the_command_line_stays_light():
    # the sweep command imports its machinery when it runs, not with the command line
    import subprocess
    import sys

    heavy = ("distributed", "dask", "matplotlib", "pyarrow", "tqdm", "mecanum.studies.sweep",
             "mecanum.io.sweep_spec")  # fmt: skip
    code = f"import sys, mecanum.cli; print([m for m in {heavy!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stderr


def test_the_sweep_files_of_formats_md_parse_and_run(tmp_path):
    import re

    text = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    section = text[text.index("## Sweep files") :]
    blocks = re.findall(r"```toml\n(.*?)```", section, re.S)
    assert len(blocks) == 2
    first = parse_sweep_toml(blocks[0], source="first.toml")
    assert first == load_sweep_spec(EXAMPLE)  # the page shows the shipped example
    second = blocks[1].replace('"robots/my-robot.toml"', '"nexus100"').replace("500", "6")
    result = run_sweep(parse_sweep_toml(second, source="second.toml"))
    assert result.n_failed == 0 and np.isfinite(result.objectives).all()
    assert {row[1] for row in result.values} <= {"small", "large"}


def test_a_distribution_centred_on_an_invalid_robot_is_a_spec_error():
    text = RANDOM.replace("low = 20\nhigh = 70", "low = -10\nhigh = 10")
    with pytest.raises(ConfigError, match=r"parameters\[1\] \(roller_angle_deg\): the middle "
                       r"of \[low, high\) = 0.0: front_left: roller_angle_deg = 0"):  # fmt: skip
        parse_sweep_toml(text, source="r.toml")


def test_chunk_rows_by_mixed_radix_equal_the_product():
    # run_rows finds a grid row from its number; run_list builds itertools.product
    text = spec_text("values = [30, 45, 60]").replace(
        "[scenario]",
        '[[parameters]]\nname = "l_m"\nvalues = [0.1, 0.2]\n'
        '[[parameters]]\nname = "d_m"\nvalues = [0.05, 0.06, 0.07, 0.08]\n\n[scenario]',
    )
    spec = parse_sweep_toml(text, source="s.toml")
    from mecanum.studies.sweep import run_rows

    whole = run_list(spec)
    assert len(whole) == 24
    assert [
        r for start in range(0, 24, 5) for r in run_rows(spec, start, min(24, start + 5))
    ] == whole
    random = parse_sweep_toml(RANDOM, source="r.toml")
    assert run_rows(random, 10, 17) == run_list(random)[10:17]


def test_a_spec_built_in_python_is_checked_too():
    from mecanum.geometry import preset
    from mecanum.studies.sweep import ParameterSpec, ScenarioSpec, SweepSpec

    with pytest.raises(ConfigError) as info:
        SweepSpec(
            robot=preset("kiwi"),
            parameters=(ParameterSpec(name="d1_m", values=(0.1,)),),
            scenarios=(
                ScenarioSpec(name="s", analysis="inverse", x="t", y="0", t_end=1.0, dt=1.0),
            ),
            objectives=("input_work_J",),
        )
    assert len(info.value.problems) == 2
    assert "need the four-wheel layout" in info.value.problems[0]
    assert "input_work_J needs the analysis 'allocate' or 'simulate'" in info.value.problems[1]


def test_the_digest_keys_what_decides_the_numbers(tmp_path):
    from mecanum.geometry import preset
    from mecanum.io import robot_file

    base = parse_sweep_toml(spec_text(), source="a.toml").digest
    assert (
        parse_sweep_toml(spec_text().replace('name = "t"', 'name = "u"'), source="b").digest == base
    )
    # the same robot from a file: the same digest; one value changed: another
    (tmp_path / "r.toml").write_text(robot_file.robot_to_toml(preset("thesis")), encoding="utf-8")
    moved = spec_text().replace('robot = "thesis"', 'robot = "r.toml"')
    assert parse_sweep_toml(moved, source="c", base_dir=tmp_path).digest == base
    assert parse_sweep_toml(spec_text("values = [30, 45, 61]"), source="d").digest != base
    assert parse_sweep_toml(spec_text(top="chunk_size = 2"), source="e").digest != base


def test_an_interrupted_sweep_keeps_its_chunks_and_resumes(tmp_path, capsys, monkeypatch):
    # Ctrl-C after the second chunk is stored: exit 130, two chunks kept, no table
    from mecanum.io.sweep_store import SweepStore

    save = SweepStore.save
    calls = []

    def save_then_interrupt(self, chunk):
        path = save(self, chunk)
        calls.append(chunk.index)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return path

    monkeypatch.setattr(SweepStore, "save", save_then_interrupt)
    out = tmp_path / "out"
    args = ("sweep", str(EXAMPLE), "--out", str(out), "--workers", "1")
    code, stdout, err = run_cli(capsys, *args)
    assert code == 130 and stdout == ""
    assert "sweep interrupted: 2 of 6 chunks finished" in err
    assert not (out / "results.csv").exists()
    monkeypatch.setattr(SweepStore, "save", save)
    code, stdout, err = run_cli(capsys, *args, "--json")
    assert (code, err) == (0, "")
    assert json.loads(stdout)["reused_chunks"] == 2
