"""The dynamics commands of the CLI, called as main([...]): simulate, equations, layout.

Closed forms of the thesis robot (thesis §2.4–2.5, corrected: ERRATA D3, D4, S7) through the
command line, the sidecar's accuracy figures and traction summary, slip warnings, and every kind
of bad input with its exit code and message, leaving no file behind.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_support import assert_input_error, run
from mecanum import preset
from mecanum.dynamics.traction import STANDARD_GRAVITY
from mecanum.io.results import read_sidecar, read_timeseries_csv
from mecanum.io.robot_file import load_robot, robot_from_dict

DATA = Path(__file__).parents[1] / "data"

#: The adaptive integrator promises <= 1e-9 relative to each quantity's own scale on smooth
#: inputs (DESIGN §5, "--dt"); the tests hold it to that.
ADAPTIVE = 1e-9
#: Equal torques give a constant acceleration: the right-hand side is linear in the state
#: and constant in t, which RK4 integrates exactly; what remains is round-off over 10⁴ steps.
RK4_EXACT = 1e-11
#: The CLI promises a power balance measured and reported; DOP853 at rtol 1e-12 keeps it
#: far below this on smooth runs.
POWER_BALANCE = 1e-8


def thesis_values():
    """m, m_eff, R, J_w33, J_Gzz, J_w22, m_w of the thesis preset (thesis §2.2, SI values)."""
    robot = preset("thesis")
    wheel = robot.wheels[0]
    R, J, m_w = wheel.radius, wheel.inertia_axle, wheel.mass
    m = robot.body.mass + 4 * m_w
    return dict(
        robot=robot, R=R, J=J, m_w=m_w, m=m, m_eff=m + 4 * J / R**2,
        J_G=robot.body.inertia, J_w22=wheel.inertia_vertical,
    )  # fmt: skip


def run_ok(capsys, *argv: str, warnings: int | None = 0):
    """Exit 0, ``warnings`` warning lines on stderr (None: any number).

    Returns the CSV columns, the sidecar, stdout and stderr.
    """
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    lines = err.splitlines()
    assert warnings is None or len(lines) == warnings, err
    assert all(line.startswith("mecanum: warning: ") for line in lines), err
    path = Path(argv[argv.index("--out") + 1])
    return read_timeseries_csv(path), read_sidecar(path), out, err


def simulate_args(out, *extra, drive=("--torques", "1e-4", "1e-4", "1e-4", "1e-4")):
    return ["simulate", *drive, "--t-end", "1", "--dt", "0.5", *extra, "--out", str(out)]


# -- closed forms ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("solver", "tol"),
    [((), ADAPTIVE), (("--method", "rk4", "--step", "0.001"), RK4_EXACT)],
    ids=["adaptive", "rk4"],
)
def test_equal_torques_accelerate_uniformly(tmp_path, capsys, solver, tol):
    # Thesis §2.4 (corrected): equal torques M on the symmetric robot from rest give
    # x(t) = 2 M t² / (R (m + 4 J_w33 / R²)), m = m_G + 4 m_w; y = ψ = 0; φ̇ = ẋ / R.
    v = thesis_values()
    M, R = 1e-4, v["R"]
    out = tmp_path / "equal.csv"
    cols, side, summary, _ = run_ok(
        capsys, "simulate", "--robot", "thesis", "--torques", *[str(M)] * 4,
        "--t-end", "10", "--dt", "0.01", *solver, "--out", str(out),
    )  # fmt: skip
    t = cols["t_s"]
    x = 2 * M * t**2 / (R * v["m_eff"])
    assert x[-1] == pytest.approx(2.173913043478261, rel=1e-15)  # 2e-4·100 / (0.01·0.92)
    np.testing.assert_allclose(cols["x_m"], x, rtol=tol, atol=tol * x.max())
    xdot = 4 * M * t / (R * v["m_eff"])
    np.testing.assert_allclose(cols["xdot_m_s"], xdot, rtol=tol, atol=tol * xdot.max())
    for k in ("y_m", "psi_rad", "ydot_m_s", "psidot_rad_s"):
        assert np.abs(cols[k]).max() <= tol * x.max() / R  # zero at the scale of the motion
    for i in range(1, 5):
        np.testing.assert_array_equal(cols[f"M{i}_Nm"], M)
        np.testing.assert_allclose(
            cols[f"phidot{i}_rad_s"], xdot / R, rtol=tol, atol=tol * xdot.max() / R
        )
        # (4)–(7): J φ̈ = M − λ R sin δ (signs per wheel), φ̈ = ẍ / R
        lam = (M - v["J"] * 4 * M / (R**2 * v["m_eff"])) / (R * math.sin(math.pi / 4))
        np.testing.assert_allclose(np.abs(cols[f"lambda{i}_N"]), lam, rtol=1e-9)
    # T = ½ m_eff ẋ² = W
    np.testing.assert_allclose(cols["kinetic_energy_J"], cols["input_work_J"], rtol=1e-9,
                               atol=1e-9 * cols["input_work_J"].max())  # fmt: skip
    assert side["checks"]["power_balance_error"] < POWER_BALANCE
    assert side["subcommand"] == "simulate" and side["drive"] == "torque"
    assert side["torques"] == [str(M)] * 4
    assert side["traction"] is None  # the thesis preset has no friction coefficient
    assert summary.count("\n") == 1
    assert summary.startswith(f"wrote {out} (1001 rows, 34 columns); final pose x=2.17391 m, ")
    assert "power balance error" in summary


def test_constant_voltage_approaches_the_motor_steady_speed(tmp_path, capsys):
    # Thesis §2.5 with ERRATA S7: U on every motor of the symmetric robot, from rest:
    # m_eff v̇ = (4/R)(C_u U − C_v v/R), so v = v_ss (1 − e^{−t/T}), v_ss = R C_u U / C_v,
    # T = m_eff R² / (4 C_v); the current I = (U − k_e v/R)/R_a = (U/R_a) e^{−t/T}.
    v = thesis_values()
    motor = v["robot"].motor
    cu, cv, R, U = motor.torque_constant_per_volt, motor.speed_constant, v["R"], 3.0
    T = v["m_eff"] * R**2 / (4 * cv)
    v_ss = R * cu * U / cv
    out = tmp_path / "step.csv"
    cols, side, _, _ = run_ok(
        capsys, "simulate", "--voltages", *[str(U)] * 4, "--t-end", repr(8 * T),
        "--dt", repr(T / 8), "--out", str(out),
    )  # fmt: skip
    t = cols["t_s"]
    assert t.size == 65
    decay = np.exp(-t / T)
    np.testing.assert_allclose(cols["xdot_m_s"], v_ss * (1 - decay), rtol=ADAPTIVE,
                               atol=ADAPTIVE * v_ss)  # fmt: skip
    x = v_ss * (t - T * (1 - decay))
    np.testing.assert_allclose(cols["x_m"], x, rtol=ADAPTIVE, atol=ADAPTIVE * x.max())
    i0 = U / motor.resistance
    for i in range(1, 5):
        np.testing.assert_array_equal(cols[f"U{i}_V"], U)
        np.testing.assert_allclose(cols[f"I{i}_A"], i0 * decay, rtol=ADAPTIVE,
                                   atol=ADAPTIVE * i0)  # fmt: skip
    # the energy drawn: ∫ 4 U I dt = 4 U i0 T (1 − e^{−t/T})
    energy = 4 * U * i0 * T * (1 - decay)
    np.testing.assert_allclose(cols["electrical_energy_J"], energy, rtol=ADAPTIVE,
                               atol=ADAPTIVE * energy.max())  # fmt: skip
    assert side["drive"] == "voltage" and side["voltages"] == ["3.0"] * 4
    assert side["checks"]["power_balance_error"] < POWER_BALANCE


def test_a_motor_by_electrical_constants_drives_exactly_like_its_datasheet(tmp_path, capsys):
    # tests/data/thesis_electrical_robot.toml: the thesis robot with its motor given by the
    # R_a, k_t, k_e that the datasheet gives (ERRATA S7): the same run, bit for bit.
    argv = ["--voltages", "6*sin(t)", "6", "-3", "6*cos(t)", "--t-end", "2", "--dt", "0.05"]
    ref, _, _, _ = run_ok(capsys, "simulate", *argv, "--out", str(tmp_path / "a.csv"))
    cols, side, out, _ = run_ok(
        capsys, "simulate", "--robot", str(DATA / "thesis_electrical_robot.toml"), *argv,
        "--out", str(tmp_path / "b.csv"), warnings=None,
    )  # fmt: skip
    assert list(cols) == [*ref, "slip1", "slip2", "slip3", "slip4"]  # μ = 0.5 in the file
    for name, values in ref.items():
        np.testing.assert_array_equal(cols[name], values, err_msg=name)
    assert side["traction"]["friction_source"] == "robot"
    assert side["traction"]["friction_coefficient"] == 0.5
    assert "slip check with μ = 0.5" in out
    # the sidecar's robot rebuilds the file's robot exactly, electrical motor included
    robot = robot_from_dict(side["robot"])
    assert robot == load_robot(DATA / "thesis_electrical_robot.toml")
    assert robot.motor.form == "electrical"


def test_power_balance_and_constraint_drift_are_reported(tmp_path, capsys):
    # An off-centre robot (tests/data/asymmetric_robot.toml) with time-varying torques and an
    # initial spin: no closed form, but T − T0 = ∫ τ·φ̇ dt and the integrable relations of
    # (K9) must hold to the integrator's accuracy, and the sidecar says how well they did.
    out = tmp_path / "asym.csv"
    cols, side, _, _ = run_ok(
        capsys, "simulate", "--robot", str(DATA / "asymmetric_robot.toml"),
        "--torques", "0.02*sin(t)", "0.01", "-0.01*t", "0.015*cos(2*t)",
        "--psidot0", "0.3", "--xdot0", "-0.05", "--t-end", "5", "--dt", "0.01", "--out", str(out),
    )  # fmt: skip
    checks = side["checks"]
    assert set(checks) == {"power_balance_error", "heading_drift_rad", "compatibility_drift_rad"}
    assert checks["power_balance_error"] < POWER_BALANCE
    assert checks["heading_drift_rad"] < 1e-9 and checks["compatibility_drift_rad"] < 1e-9
    # the check agrees with the columns
    dke = cols["kinetic_energy_J"] - cols["kinetic_energy_J"][0]
    err = np.max(np.abs(dke - cols["input_work_J"])) / max(np.abs(dke).max(), 1e-300)
    assert err < POWER_BALANCE
    # initial state as given: world velocities, wheel angles from 0
    assert (cols["xdot_m_s"][0], cols["psidot_rad_s"][0]) == (-0.05, 0.3)
    assert side["initial_velocity_world"] == {"xdot_m_s": -0.05, "ydot_m_s": 0.0,
                                              "psidot_rad_s": 0.3}  # fmt: skip
    assert side["solver"]["method"] == "DOP853"


def test_both_engines_write_the_same_file_and_the_same_sidecar(tmp_path, capsys):
    # A one-shot command (a fresh process, numba not loaded) runs the short RK4 on plain
    # floats; in a process that has the compiled kernel loaded the same command runs
    # compiled. The two CSV files are the same bytes, and the sidecars differ only in the
    # command line and the creation time: which engine ran is not an output
    # (tests/simulate/test_simulate_dynamic.py checks DynamicRun.solver["engine"]).
    from mecanum.simulate import _kernels  # noqa: F401 (loaded: this process runs compiled)

    argv = simulate_args(tmp_path / "compiled.csv", "--method", "rk4", "--step", "0.01")
    _, side, _, _ = run_ok(capsys, *argv)
    assert side["solver"] == {"method": "rk4", "step_s": 0.01, "nfev": 400}
    plain = tmp_path / "plain.csv"
    argv = simulate_args(plain, "--method", "rk4", "--step", "0.01")
    exe = Path(sys.executable).with_name("mecanum")
    done = subprocess.run([str(exe), *argv], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert plain.read_bytes() == (tmp_path / "compiled.csv").read_bytes()
    other = {"command", "created_utc", "csv"}  # the file names differ
    fresh = {k: v for k, v in read_sidecar(plain).items() if k not in other}
    assert fresh == {k: v for k, v in side.items() if k not in other}


# -- the traction check ---------------------------------------------------------------------


def test_a_torque_ramp_slips_where_friction_gives_out(tmp_path, capsys):
    # Equal torques c t from rest: |λ| = c t (1 − 4J/(R² m_eff)) / (R sin 45°) (thesis (4)–(7))
    # against μ N with the static load N = m g / 4: slip from t_slip = μ N R sin 45° / (c (1 − …)).
    v = thesis_values()
    c, mu, R = 1e-3, 0.05, v["R"]
    share = 1 - 4 * v["J"] / (R**2 * v["m_eff"])
    load = v["m"] * STANDARD_GRAVITY / 4
    t_slip = mu * load * R * math.sin(math.pi / 4) / (c * share)
    assert 0.79 < t_slip < 0.80
    out = tmp_path / "ramp.csv"
    cols, side, summary, err = run_ok(
        capsys, "simulate", "--torques", *[f"{c}*t"] * 4, "--mu", str(mu),
        "--t-end", "2", "--dt", "0.01", "--out", str(out), warnings=4,
    )  # fmt: skip
    t = cols["t_s"]
    assert list(cols)[-4:] == ["slip1", "slip2", "slip3", "slip4"]
    expected = (t > t_slip).astype(float)
    for i in range(1, 5):
        np.testing.assert_array_equal(cols[f"slip{i}"], expected)
    # written as integers
    assert out.read_text().splitlines()[-1].endswith(",1,1,1,1")
    first = float(t[t > t_slip][0])
    peak = c * 2.0 * share / (R * math.sin(math.pi / 4)) / (mu * load)
    names = ["front_left", "front_right", "rear_left", "rear_right"]
    for i, (line, name) in enumerate(zip(err.splitlines(), names, strict=True), start=1):
        assert line.startswith(
            f"mecanum: warning: wheel {i} ({name}) slips from t = {first:g} s: "
            f"|λ| reaches {peak:.3g} μN ("
        ), line
    traction = side["traction"]
    assert traction["friction_coefficient"] == mu and traction["friction_source"] == "--mu"
    np.testing.assert_allclose(traction["normal_loads_N"], load, rtol=1e-14)
    assert traction["first_slip_time_s"] == first
    for i, wheel in enumerate(traction["wheels"], start=1):
        assert (wheel["wheel"], wheel["name"]) == (i, names[i - 1])
        assert wheel["first_slip_time_s"] == first
        assert wheel["peak_utilisation"] == pytest.approx(peak, rel=1e-9)
        assert wheel["peak_traction_N"] == pytest.approx(peak * mu * load, rel=1e-9)
        assert wheel["slip_fraction"] == pytest.approx(np.mean(t > t_slip), abs=1e-15)
    assert summary.startswith(f"wrote {out} (201 rows, 38 columns);")
    assert summary.rstrip().endswith("slip check with μ = 0.05")


def test_no_slip_no_warning_and_mu_overrides_the_robot_file(tmp_path, capsys):
    out = tmp_path / "calm.csv"
    robot = str(DATA / "thesis_electrical_robot.toml")  # friction_coefficient = 0.5
    cols, side, _, _ = run_ok(capsys, *simulate_args(out, "--robot", robot, "--mu", "0.9"))
    assert side["traction"]["friction_coefficient"] == 0.9
    assert side["traction"]["friction_source"] == "--mu"
    assert side["traction"]["first_slip_time_s"] is None
    assert all(w["first_slip_time_s"] is None for w in side["traction"]["wheels"])
    np.testing.assert_array_equal(cols["slip1"], 0.0)


# -- bad input ------------------------------------------------------------------------------


NO_BODY = """\
schema_version = 1
name = "no-body"
[[wheels]]
name = "a"
x_m = 0.1
y_m = 0.05
radius_m = 0.01
roller_angle_deg = 45
[[wheels]]
name = "b"
x_m = 0.1
y_m = -0.05
radius_m = 0.01
roller_angle_deg = -45
[[wheels]]
name = "c"
x_m = -0.1
y_m = 0.05
radius_m = 0.01
roller_angle_deg = -45
[[wheels]]
name = "d"
x_m = -0.1
y_m = -0.05
radius_m = 0.01
roller_angle_deg = 45
"""


def test_a_robot_file_without_body_is_an_input_error(tmp_path, capsys):
    robot = tmp_path / "nobody.toml"
    robot.write_text(NO_BODY, encoding="utf-8")
    err = assert_input_error(
        capsys, tmp_path, *simulate_args(tmp_path / "o.csv", "--robot", str(robot)),
        expect="add [body] with mass_kg and inertia_kg_m2",
    )  # fmt: skip
    assert "robot 'no-body': dynamics needs the chassis mass and inertia" in err


def test_voltages_without_motors_and_without_body_report_both(tmp_path, capsys):
    err = assert_input_error(
        capsys, tmp_path,
        *simulate_args(tmp_path / "o.csv", "--robot", "kiwi", drive=("--voltages", "1", "1", "1")),
        expect="--voltages: robot 'kiwi' has no motor for wheel(s) 1 (front_left), "
        "2 (front_right), 3 (rear): add [motor]", lines=2,
    )  # fmt: skip
    assert "[body]" in err


@pytest.mark.parametrize(
    ("drive", "extra", "expect"),
    [
        (
            ("--torques", "0", "0", "0"),
            (),
            "--torques gives 3 expression(s) but robot 'thesis' has 4 wheels; give one per "
            "wheel, in the order 1..4",
        ),
        (
            ("--torques", "0", "0", "0", "0", "--voltages", "1", "1", "1", "1"),
            (),
            "give either --torques E... (N·m) or --voltages E... (V), one expression per wheel, "
            "not both",
        ),
        ((), (), "give either --torques E... (N·m) or --voltages E... (V), one expression"),
        (("--torques", "nan", "0", "0", "0"), (), "--torques[1]: unknown name 'nan'"),
        (("--voltages", "1", "1", "1", "1/0"), (), "--voltages[4]: division by zero"),
        (("--torques", "0", "0", "0", "0"), ("--xdot0", "nan"), "--xdot0 must be a finite number"),
        (("--torques", "0", "0", "0", "0"), ("--psidot0", "fast"), "--psidot0 must be a number"),
        (("--torques", "0", "0", "0", "0"), ("--mu", "0"), "--mu must be > 0"),
        (("--torques", "0", "0", "0", "0"), ("--mu", "inf"), "--mu must be a finite number"),
        (("--torques", "0", "0", "0", "0"), ("--step", "0.1"), "--step applies to --method rk4"),
        (("--torques", "0", "0", "0", "0"), ("--robot", "nope"), "--robot nope: neither a robot"),
    ],
    ids=[
        "count", "both", "neither", "nan", "div-zero", "nan-velocity", "word", "mu-zero",
        "mu-inf", "step", "robot",
    ],
)  # fmt: skip
def test_bad_simulate_input_exits_2_with_one_line(tmp_path, capsys, drive, extra, expect):
    assert_input_error(
        capsys, tmp_path, *simulate_args(tmp_path / "o.csv", *extra, drive=drive), expect=expect
    )


def test_every_problem_of_a_simulate_command_line_is_reported(tmp_path, capsys):
    err = assert_input_error(
        capsys, tmp_path, "simulate", "--torques", "0", "tt", "0", "--t-end", "-1", "--dt", "0",
        "--x0", "a", "--mu", "-1", "--out", str(tmp_path / "no" / "o.csv"),
        expect="--torques[2]: unknown name 'tt'", lines=7,
    )  # fmt: skip
    for piece in (
        "--dt must be > 0",
        "--t-end (-1 s) must be greater",
        "--x0 must be a number",
        "--mu must be > 0",
        "does not exist",
        "--torques gives 3 expression(s)",
    ):
        assert piece in err, piece  # fmt: skip


def test_an_input_that_is_not_finite_during_the_run_is_an_input_error(tmp_path, capsys):
    assert_input_error(
        capsys, tmp_path,
        *simulate_args(tmp_path / "o.csv", drive=("--torques", "log(t)", "0", "0", "0")),
        expect="--torques[1]: 'log(t)' is not finite at t = 0",
    )  # fmt: skip


@pytest.mark.parametrize("solver", [(), ("--method", "rk4", "--step", "0.001")], ids=str)
def test_an_exploding_torque_exits_1_with_the_time(tmp_path, capsys, solver):
    err = assert_input_error(
        capsys, tmp_path,
        *simulate_args(tmp_path / "o.csv", *solver, drive=("--torques", *["exp(50*t)"] * 4)),
        expect="the run diverges", code=1,
    )  # fmt: skip
    assert " at t = 0." in err  # it stops within the first second, saying when


# -- equations ------------------------------------------------------------------------------


def test_equations_print_the_corrected_yaw_inertia(tmp_path, capsys):
    # ERRATA D3/D4/D9: the ψ equation carries J_Gzz + 4 J_w22 + 2 m_w (l1² + l2² + d1² + d2²);
    # the thesis prints J_Gzz + 4 J_w22 (the wheels' m_w r² is missing).
    v = thesis_values()
    corrected = v["J_G"] + 4 * v["J_w22"] + 2 * v["m_w"] * (2 * 0.1**2 + 2 * 0.05**2)
    printed = v["J_G"] + 4 * v["J_w22"]
    code, out, err = run(capsys, "equations", "--robot", "thesis")
    assert (code, err) == (0, "")
    assert out.startswith("# Equations of motion: thesis\n")
    assert f"{corrected:.6g} \\ddot{{\\psi}}" in out  # 0.00614933 ψ̈ in (3)
    assert f"{printed:.6g}" not in out
    assert "\\tag{3}" in out and "\\tag{R}" in out


def test_equations_in_latex_written_to_a_file(tmp_path, capsys):
    path = tmp_path / "eqs.tex"
    code, out, err = run(capsys, "equations", "--format", "latex", "--out", str(path))
    assert (code, err) == (0, "")
    assert out.startswith(f"wrote {path} (latex, ")
    text = path.read_text(encoding="utf-8")
    assert "\\section*" in text and "$$" not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["eqs.tex"]


def test_equations_bad_input(tmp_path, capsys):
    robot = tmp_path / "nobody.toml"
    robot.write_text(NO_BODY, encoding="utf-8")
    assert_input_error(
        capsys, tmp_path, "equations", "--robot", str(robot), "--out",
        str(tmp_path / "missing" / "e.md"), expect="add [body]", lines=2,
    )  # fmt: skip
    assert_input_error(
        capsys, tmp_path, "equations", "--format", "html", expect="invalid choice: 'html'"
    )


# -- layout ---------------------------------------------------------------------------------


def test_layout_of_the_thesis_robot(capsys):
    code, out, err = run(capsys, "layout")
    assert (code, err) == (0, "")
    assert out.startswith("robot 'thesis': 4 wheels, 3 degrees of freedom")
    # (K8): the one compatibility relation of the thesis robot
    assert "1 compatibility relation(s)" in out
    assert "φ̇1 + φ̇2 - φ̇3 - φ̇4 = 0" in out


def test_layout_as_json(capsys):
    code, out, _ = run(capsys, "layout", "--robot", "thesis", "--json")
    assert code == 0
    data = json.loads(out)
    assert (data["robot"], data["n_wheels"], data["degrees_of_freedom"]) == ("thesis", 4, 3)
    np.testing.assert_allclose(np.abs(data["compatibility"]), [[0.5] * 4], rtol=1e-12)
    assert data["uncontrolled_twists"] == []
    assert data["condition_number"] == pytest.approx(1.342, rel=1e-3)
    assert data["description"].startswith("4 wheels, 3 degrees of freedom")


def test_layout_of_a_degenerate_robot_names_the_uncontrolled_motion(tmp_path, capsys):
    # Three omni wheels all rolling along body x: nothing sees or drives a sideways motion.
    text = NO_BODY.replace("roller_angle_deg = -45", "roller_angle_deg = 90").replace(
        "roller_angle_deg = 45", "roller_angle_deg = 90"
    )
    robot = tmp_path / "rail.toml"
    robot.write_text(text, encoding="utf-8")
    code, out, _ = run(capsys, "layout", "--robot", str(robot))
    assert code == 0
    assert "only 2 degree(s) of freedom" in out
    assert "translation along (0, 1) of the body frame" in out
    code, out, _ = run(capsys, "layout", "--robot", str(robot), "--json")
    assert json.loads(out)["condition_number"] is None  # inf has no JSON


def test_layout_bad_robot(tmp_path, capsys):
    assert_input_error(capsys, tmp_path, "layout", "--robot", "nope", expect="--robot nope")


# -- start-up stays light -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("solver", "allowed"),
    [
        ((), set()),
        (("--method", "rk4", "--step", "0.5"), set()),
        (("--method", "rk4", "--step", "1e-5"), {"numba"}),
    ],
    ids=["adaptive", "rk4-short", "rk4-long"],
)
def test_simulate_imports_no_sympy_or_matplotlib(tmp_path, solver, allowed):
    # sympy is for `equations` only; numba only for the compiled RK4 of a long run (a short
    # one-shot run takes the plain-float loop: 1e5 substeps of 4 wheels is above its bound),
    # and not even there where make install compiled the kernel ahead of time.
    from mecanum.simulate import _kernels_engine

    if _kernels_engine.compiled() is not None:
        allowed = set()
    out = tmp_path / "o.csv"
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "mecanum", *simulate_args(out, *solver)],
        capture_output=True, text=True, check=False, env={**os.environ, "PYTHONWARNINGS": ""},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    imported = {
        line.split("|")[-1].strip().split(".")[0]
        for line in proc.stderr.splitlines()
        if line.startswith("import time:")
    }
    assert imported & {"matplotlib", "sympy", "numba"} == allowed


def test_simulate_help_lists_every_flag(capsys):
    code, out, _ = run(capsys, "simulate", "--help")
    assert code == 0
    for flag in ("--torques", "--voltages", "--xdot0", "--psidot0", "--mu", "--method", "--out"):
        assert flag in out
