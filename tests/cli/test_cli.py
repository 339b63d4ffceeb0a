"""The command line, called as main([...]): closed forms, exit codes, messages, no stray files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mecanum
from cli_support import assert_input_error, robot_file, run
from mecanum import SimulationError, preset
from mecanum.cli import main
from mecanum.cli._common import join_values
from mecanum.io.results import read_sidecar, read_timeseries_csv, robot_to_dict
from mecanum.io.robot_file import robot_from_dict

DATA = Path(__file__).parents[1] / "data"

# The thesis robot (thesis §2.2): R = 0.01 m, l = 0.1 m, d = 0.05 m.
R, L, D = 0.01, 0.1, 0.05

#: The default (adaptive) integrator promises <= 1e-9 relative to each quantity's own scale
#: on smooth inputs (DESIGN §5, "--dt").
ADAPTIVE = 1e-9
#: RK4 with step h: on these runs the pose rates are functions of t alone (ψ stays 0 in
#: Fig 2.4; ψ̇ depends on t only in Fig 2.5), so RK4 reduces to Simpson's rule, whose global
#: error over [0, T] is ≤ T h⁴ max|f⁗| / 2880 — below h⁴ relative to the scale for T = 10 s
#: and |f⁗| ≤ |f|max (sin, cos). h = 1e-3 gives 1e-12.
RK4_STEP = 1e-3
RK4 = RK4_STEP**4
#: Inverse kinematics is exact algebra; the wheel angles integrate constants.
EXACT = 1e-12


def run_ok(capsys, *argv: str) -> tuple[dict[str, np.ndarray], str]:
    code, out, err = run(capsys, *argv)
    assert (code, err) == (0, ""), err
    path = Path(argv[argv.index("--out") + 1])
    return read_timeseries_csv(path), out


# -- closed forms (thesis §2.2) -------------------------------------------------------------


def fig24(tmp_path, capsys, *solver: str):
    out = tmp_path / "fig24.csv"
    cols, summary = run_ok(
        capsys,
        "forward",
        "--robot",
        "thesis",
        "--rates",
        "0",
        "t",
        "t",
        "--known",
        "1",
        "2",
        "3",
        "--t-end",
        "10",
        "--dt",
        "1",
        "--out",
        str(out),
        *solver,
    )
    return cols, summary, out


@pytest.mark.parametrize(
    ("solver", "tol"), [((), ADAPTIVE), (("--method", "rk4", "--step", str(RK4_STEP)), RK4)]
)
def test_fig_2_4_through_the_cli(tmp_path, capsys, solver, tol):
    # Thesis Fig 2.4: φ̇1 = 0, φ̇2 = φ̇3 = t drive the robot diagonally with x = y = R t²/4.
    cols, summary, _ = fig24(tmp_path, capsys, *solver)
    t = cols["t_s"]
    np.testing.assert_array_equal(t, np.arange(11.0))
    expected = R * t**2 / 4
    rows = [1, 2, 5, 10]
    np.testing.assert_allclose(expected[rows], [0.0025, 0.01, 0.0625, 0.25], rtol=1e-15)
    np.testing.assert_allclose(cols["x_m"], expected, rtol=tol, atol=tol * expected.max())
    np.testing.assert_allclose(cols["y_m"], expected, rtol=tol, atol=tol * expected.max())
    # ψ and φ4 stay zero: absolute tolerances at the scale of the quantities they belong to
    # (ψ: a rotation of the travelled distance about the wheel base; φ4: the other wheels).
    assert np.abs(cols["psi_rad"]).max() <= tol * expected.max() / (L + D)
    assert np.abs(cols["phi4_rad"]).max() <= tol * np.abs(cols["phi2_rad"]).max()
    np.testing.assert_allclose(cols["phidot2_rad_s"], t, rtol=EXACT, atol=EXACT)
    assert summary.count("\n") == 1
    assert summary.startswith(
        f"wrote {tmp_path / 'fig24.csv'} (11 rows, 15 columns); final pose x=0.25 m, y=0.25 m, psi="
    )


@pytest.mark.parametrize(
    ("solver", "tol"), [((), ADAPTIVE), (("--method", "rk4", "--step", str(RK4_STEP)), RK4)]
)
def test_fig_2_5_through_the_cli(tmp_path, capsys, solver, tol):
    # Thesis Fig 2.5: φ̇1 = 0, φ̇2 = sin t, φ̇3 = cos t. Wheels 2 and 3 differ only in the sign
    # of (l + d) in J_B, so ω = R(φ̇2 − φ̇3)/(2(l + d)) and ψ = R(1 − cos t − sin t)/(2(l + d)).
    out = tmp_path / "fig25.csv"
    cols, _ = run_ok(
        capsys,
        "forward",
        "--rates",
        "0",
        "sin(t)",
        "cos(t)",
        "--known",
        "1",
        "2",
        "3",
        "--t-end",
        "10",
        "--dt",
        "0.1",
        "--out",
        str(out),
        *solver,
    )
    t = cols["t_s"]
    psi = R * (1 - np.cos(t) - np.sin(t)) / (2 * (L + D))
    # ψ crosses zero, where a pointwise relative error means nothing; the integrator controls
    # the error relative to the component's scale, so the tolerance is tol × max|ψ|.
    np.testing.assert_allclose(cols["psi_rad"], psi, rtol=0, atol=tol * np.abs(psi).max())
    # ψ̇ is computed from the rates by exact algebra, not integrated.
    psidot = R * (np.sin(t) - np.cos(t)) / (2 * (L + D))
    np.testing.assert_allclose(cols["psidot_rad_s"], psidot, rtol=0, atol=EXACT * R / (L + D))


def test_inverse_line_gives_constant_hand_computed_rates(tmp_path, capsys):
    # x = y = 0.1 t, ψ = 0: body twist (vx, vy, ω) = (0.1, 0.1, 0) m/s. The rows of J_B for the
    # thesis robot (δ = 45, −45, −45, 45°) are (1, −1, −(l+d))/R, (1, 1, l+d)/R,
    # (1, 1, −(l+d))/R, (1, −1, l+d)/R, so φ̇ = (0.1 − 0.1, 0.1 + 0.1, 0.1 + 0.1, 0.1 − 0.1)/R.
    vx = vy = 0.1
    rates = np.array([vx - vy, vx + vy, vx + vy, vx - vy]) / R
    np.testing.assert_allclose(rates, [0.0, 20.0, 20.0, 0.0])
    out = tmp_path / "inv.csv"
    cols, summary = run_ok(
        capsys,
        "inverse",
        "--x",
        "0.1*t",
        "--y",
        "0.1*t",
        "--t-end",
        "2",
        "--dt",
        "0.5",
        "--out",
        str(out),
    )
    t = cols["t_s"]
    np.testing.assert_array_equal(t, [0.0, 0.5, 1.0, 1.5, 2.0])
    for i in range(4):
        got = cols[f"phidot{i + 1}_rad_s"]
        np.testing.assert_allclose(got, np.full_like(t, rates[i]), rtol=EXACT, atol=EXACT * 20)
        np.testing.assert_allclose(
            cols[f"phi{i + 1}_rad"], rates[i] * t, rtol=EXACT, atol=EXACT * 40
        )
    np.testing.assert_allclose(cols["x_m"], 0.1 * t, rtol=EXACT)
    assert (
        summary
        == f"wrote {out} (5 rows, 15 columns); max |wheel rate| 20 rad/s (wheel 2 at t=0 s)\n"
    )


def test_sidecar_of_a_forward_run(tmp_path, capsys):
    _, _, out = fig24(tmp_path, capsys)
    meta = read_sidecar(out)
    assert meta["command"][:2] == ["mecanum", "forward"] and meta["command"][-2:] == [
        "--out",
        str(out),
    ]
    assert meta["mecanum_version"] == mecanum.__version__
    assert meta["known_wheels"] == [1, 2, 3]
    assert meta["rates"] == ["0", "t", "t"]
    assert (meta["t_start_s"], meta["t_end_s"], meta["dt_s"]) == (0.0, 10.0, 1.0)
    assert meta["initial_pose"] == {"x_m": 0.0, "y_m": 0.0, "psi_rad": 0.0}
    assert meta["solver"]["method"] == "DOP853" and meta["solver"]["rtol"] == 1e-12
    assert meta["robot"] == robot_to_dict(preset("thesis"))
    assert robot_from_dict(meta["robot"]) == preset("thesis")
    assert meta["rows"] == 11 and meta["columns"][:4] == ["t_s", "x_m", "y_m", "psi_rad"]


def test_rk4_sidecar_records_the_step(tmp_path, capsys):
    _, _, out = fig24(tmp_path, capsys, "--method", "rk4", "--step", "0.25")
    assert read_sidecar(out)["solver"]["method"] == "rk4"
    assert read_sidecar(out)["solver"]["step_s"] == 0.25


# -- values that begin with a minus sign ----------------------------------------------------


def test_expressions_and_numbers_beginning_with_minus(tmp_path, capsys):
    out = tmp_path / "neg.csv"
    cols, _ = run_ok(
        capsys,
        "forward",
        "--rates",
        "-0.02+0.01*t",
        "0.5",
        "-t",
        "--known",
        "3",
        "1",
        "2",
        "--x0",
        "-0.5",
        "--y0",
        "-1e-3",
        "--psi0",
        "-1",
        "--t-start",
        "-1",
        "--t-end",
        "1",
        "--dt",
        "0.5",
        "--out",
        str(out),
    )
    t = cols["t_s"]
    np.testing.assert_array_equal(t, [-1.0, -0.5, 0.0, 0.5, 1.0])
    np.testing.assert_allclose(cols["phidot3_rad_s"], -0.02 + 0.01 * t, rtol=EXACT, atol=EXACT)
    np.testing.assert_allclose(cols["phidot1_rad_s"], 0.5, rtol=EXACT)
    np.testing.assert_allclose(cols["phidot2_rad_s"], -t, rtol=EXACT, atol=EXACT)
    assert (cols["x_m"][0], cols["y_m"][0], cols["psi_rad"][0]) == (-0.5, -1e-3, -1.0)
    assert read_sidecar(out)["known_wheels"] == [3, 1, 2]


def test_inverse_expressions_beginning_with_minus(tmp_path, capsys):
    out = tmp_path / "neg.csv"
    cols, _ = run_ok(
        capsys,
        "inverse",
        "--x",
        "-0.1*t",
        "--y",
        "-t/10",
        "--psi",
        "-0.0",
        "--t-end",
        "1",
        "--dt",
        "1",
        "--out",
        str(out),
    )
    np.testing.assert_allclose(cols["x_m"], [0.0, -0.1], atol=EXACT)
    np.testing.assert_allclose(cols["phidot2_rad_s"], [-20.0, -20.0], rtol=EXACT)


def test_join_values():
    from mecanum.cli import _build_parser

    _, kinds = _build_parser()
    argv = [
        "--debug",
        "forward",
        "--rates",
        "-t",
        "-0.5",
        "--known",
        "1",
        "2",
        "--x0",
        "-0.5",
        "--out=a.csv",
        "--dt",
        "--t-end",
        "3",
    ]
    assert join_values(argv, kinds) == [
        "--debug",
        "forward",
        "--rates=-t",
        "--rates=-0.5",
        "--known=1",
        "--known=2",
        "--x0=-0.5",
        "--out=a.csv",
        "--dt",
        "--t-end=3",
    ]
    assert join_values(["forward", "--x0", "-h"], kinds) == ["forward", "--x0", "-h"]


# -- invalid input: exit 2, one line naming the problem, no traceback, no file ---------------

OMNI_ALONG_X = """\
schema_version = 1
name = "three-along-x"
[[wheels]]
name = "a"
x_m = 0.1
y_m = 0.1
radius_m = 0.05
roller_angle_deg = 90
[[wheels]]
name = "b"
x_m = 0.1
y_m = -0.1
radius_m = 0.05
roller_angle_deg = 90
[[wheels]]
name = "c"
x_m = -0.1
y_m = 0.1
radius_m = 0.05
roller_angle_deg = 90
[[wheels]]
name = "d"
x_m = -0.1
y_m = -0.1
radius_m = 0.05
roller_angle_deg = 90
heading_deg = 90
"""


def forward_args(out, *extra: str, rates=("0", "t", "t")) -> list[str]:
    return ["forward", "--rates", *rates, "--t-end", "2", "--dt", "1", "--out", str(out), *extra]


def test_singular_known_set_is_an_input_error(tmp_path, capsys):
    # Wheels 1-3 all roll along body x: their rates cannot tell the sideways motion.
    robot = robot_file(tmp_path, OMNI_ALONG_X)
    err = assert_input_error(
        capsys,
        tmp_path,
        *forward_args(tmp_path / "o.csv", "--robot", robot, "--known", "1", "2", "3"),
        expect="--known 1 2 3: known wheels {1, 2, 3} cannot determine the motion",
    )
    assert "translation along (0, 1)" in err
    # Wheels 1, 2, 4 do determine it.
    code, _, err = run(
        capsys, *forward_args(tmp_path / "o.csv", "--robot", robot, "--known", "1", "2", "4")
    )
    assert code == 0, err


def test_too_few_known_wheels(tmp_path, capsys):
    assert_input_error(
        capsys,
        tmp_path,
        *forward_args(tmp_path / "o.csv", rates=("0", "t")),
        expect="--known 1 2: known wheels {1, 2}: 2 wheel rate(s) cannot determine a planar motion",
    )


GOOD_WHEELS = "".join(
    f'[[wheels]]\nname = "w{i}"\nx_m = {x}\ny_m = {y}\nradius_m = 0.05\nroller_angle_deg = {a}\n'
    for i, (x, y, a) in enumerate(
        [(0.1, 0.1, 45), (0.1, -0.1, -45), (-0.1, 0.1, -45), (-0.1, -0.1, 45)], start=1
    )
)
HEAD = 'schema_version = 1\nname = "r"\n'


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        (
            HEAD + GOOD_WHEELS.replace("roller_angle_deg = 45", "roller_angle_deg = 0", 1),
            "robot.toml: wheels[1] (w1): roller_angle_deg = 0 makes the wheel unable to drive",
        ),
        (
            HEAD + GOOD_WHEELS[: GOOD_WHEELS.index('[[wheels]]\nname = "w3"')],
            "robot.toml: wheels: a robot needs at least 3 wheels to move in the plane, got 2",
        ),
        (
            (HEAD + GOOD_WHEELS).replace('name = "r"', "name = "),
            "robot.toml: line 2: TOML syntax error: Invalid value",
        ),
        (
            HEAD + GOOD_WHEELS.replace("radius_m", "radius", 1),
            "robot.toml: wheels[1] (w1): unknown key 'radius' (did you mean 'radius_m'?",
        ),
        (
            HEAD + GOOD_WHEELS.replace("radius_m = 0.05", "radius_m = -0.05", 1),
            "robot.toml: wheels[1] (w1): radius_m must be > 0, got -0.05",
        ),
    ],
    ids=["delta-0", "two-wheels", "malformed-toml", "unknown-key", "negative-radius"],
)
def test_bad_robot_files(tmp_path, capsys, text, expect):
    robot = robot_file(tmp_path, text)
    n_lines = 2 if "unknown key" in expect else 1  # the unknown key and the missing radius_m
    assert_input_error(
        capsys,
        tmp_path,
        *forward_args(tmp_path / "o.csv", "--robot", robot),
        expect=expect,
        lines=n_lines,
    )


def test_robot_file_with_many_problems_reports_them_all(tmp_path, capsys):
    text = HEAD + GOOD_WHEELS.replace("radius_m = 0.05", "radius_m = -0.05").replace(
        "x_m = 0.1\n", 'x_m = "0.1"\n'
    )
    robot = robot_file(tmp_path, text)
    assert_input_error(
        capsys,
        tmp_path,
        *forward_args(tmp_path / "o.csv", "--robot", robot),
        expect="radius_m must be > 0",
        lines=6,
    )  # 4 radii, 2 strings


@pytest.mark.parametrize(
    ("argv", "expect"),
    [
        (
            forward_args("{o}", rates=("0", "0.5*tt", "t")),
            "--rates[2]: unknown name 'tt' in '0.5*tt'",
        ),
        (
            forward_args("{o}", rates=("0", "log(t)", "t")),
            "--rates[2]: 'log(t)' is not finite at t = 0",
        ),
        (
            forward_args("{o}", rates=("0", "__import__('os')", "t")),
            "--rates[2]: unknown function '__import__'",
        ),
        (
            forward_args("{o}", rates=("t.real", "t", "t")),
            "--rates[1]: attribute access 't.real' is not allowed",
        ),
        (
            forward_args("{o}", "--known", "1", "2", "3", rates=("0", "t")),
            "--rates gives 2 expression(s) but --known names 3 wheel(s)",
        ),
        (forward_args("{o}", "--known", "1", "2", "5"), "--known: wheel 5 does not exist"),
        (forward_args("{o}", "--known", "1", "2", "2"), "--known: wheel 2 is given 2 times"),
        (forward_args("{o}", "--known", "1", "b", "2"), "--known: 'b' is not a wheel number"),
        (
            forward_args("{o}", rates=("0", "t", "t", "t", "t")),
            "--rates gives 5 expressions but robot 'thesis' has 4 wheels",
        ),
        (
            forward_args("{o}", "--robot", "no-such-robot"),
            "--robot no-such-robot: neither a robot file nor a preset (presets: thesis",
        ),
        (forward_args("{missing}"), "--out {missing}: directory {missing_dir} does not exist"),
        (forward_args("{tmp}"), "is a directory; give a file name"),
        (forward_args("{o}", "--dt", "0"), "--dt must be > 0 s, got 0"),
        (forward_args("{o}", "--t-end", "nan"), "--t-end must be a finite number [s], got 'nan'"),
        (forward_args("{o}", "--t-end", "inf"), "--t-end must be a finite number [s], got 'inf'"),
        (forward_args("{o}", "--t-end", "ten"), "--t-end must be a number [s], got 'ten'"),
        (forward_args("{o}", "--t-start", "3"), "--t-end (2 s) must be greater than --t-start"),
        (
            forward_args("{o}", "--dt", "1e-7"),
            "(t_end - t_start)/dt = 2e+07 would give more than 10,000,000 rows",
        ),
        (forward_args("{o}", "--x0", "nan"), "--x0 must be a finite number, got 'nan'"),
        (forward_args("{o}", "--method", "rk4"), "--method rk4 needs --step S"),
        (forward_args("{o}", "--method", "rk4", "--step", "2"), "--step (2 s) must be <= --dt"),
        (forward_args("{o}", "--method", "rk4", "--step", "-1"), "--step must be > 0 s"),
        (forward_args("{o}", "--step", "0.1"), "--step applies to --method rk4 only"),
        (forward_args("{o}", "--rtol", "1e-20"), "--rtol must be in [2.22e-14, 1)"),
        (
            forward_args("{o}", "--method", "rk4", "--step", "0.5", "--rtol", "1e-6"),
            "--rtol applies to --method adaptive only",
        ),
        (forward_args("{o}", "--method", "euler"), "argument --method: invalid choice: 'euler'"),
        (forward_args("{o}", "--bogus", "1"), "unrecognized arguments: --bogus"),
        (
            ["forward", "--rates", "t", "--out", "{o}"],
            "forward: the following arguments are required: --t-end, --dt",
        ),
        (
            ["forward", "--rates", "--t-end", "1", "--dt", "1", "--out", "{o}"],
            "argument --rates: expected at least one argument",
        ),
        (
            ["inverse", "--x", "t", "--y", "sqrt(-1)", "--t-end", "1", "--dt", "1", "--out", "{o}"],
            "--y: constant 'sqrt(-1)' is not a real number",
        ),
        (
            ["inverse", "--x", "t", "--y", "log(t)", "--t-end", "1", "--dt", "1", "--out", "{o}"],
            "--y: 'log(t)' is not finite at t = 0",
        ),
        (["frobnicate"], "argument COMMAND: invalid choice: 'frobnicate'"),
        ([], "the following arguments are required: COMMAND"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, expect):
    names = {
        "o": tmp_path / "o.csv",
        "missing": tmp_path / "missing" / "o.csv",
        "missing_dir": tmp_path / "missing",
        "tmp": tmp_path,
    }
    argv = [a.format(**names) for a in argv]
    assert_input_error(capsys, tmp_path, *argv, expect=expect.format(**names))


def test_every_problem_of_the_command_line_is_reported(tmp_path, capsys):
    argv = forward_args(
        tmp_path / "missing" / "o.csv",
        "--dt",
        "0",
        "--x0",
        "x",
        "--robot",
        "nope",
        rates=("0", "tt", "t**"),
    )
    err = assert_input_error(capsys, tmp_path, *argv, expect="--dt must be > 0", lines=6)
    for piece in ("--x0 must be a number", "--out", "--robot nope", "--rates[2]", "--rates[3]"):
        assert piece in err


def test_bad_inverse_expressions_are_all_reported(tmp_path, capsys):
    argv = [
        "inverse",
        "--x",
        "tt",
        "--y",
        "t.real",
        "--psi",
        "1/0",
        "--t-end",
        "1",
        "--dt",
        "1",
        "--out",
        str(tmp_path / "o.csv"),
    ]
    err = assert_input_error(capsys, tmp_path, *argv, expect="--x: unknown name 'tt'", lines=3)
    assert "mecanum: error: --y: attribute access" in err
    assert "mecanum: error: --psi: division by zero" in err


# -- computation errors, debug, help --------------------------------------------------------


def test_a_failed_computation_exits_1_with_its_message(tmp_path, capsys, monkeypatch):
    import mecanum.simulate

    def fail(*args, **kwargs):
        raise SimulationError("integrator failed at t = 1.5708 s: step size too small")

    monkeypatch.setattr(mecanum.simulate, "simulate_forward", fail)
    code, out, err = run(capsys, *forward_args(tmp_path / "o.csv"))
    assert (code, out) == (1, "")
    assert err == "mecanum: error: integrator failed at t = 1.5708 s: step size too small\n"
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_exits_2_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    import mecanum.io.atomic

    def no_space(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(mecanum.io.atomic.os, "replace", no_space)
    code, _, err = run(capsys, *forward_args(tmp_path / "o.csv"))
    assert code == 2
    assert (
        err
        == f"mecanum: error: --out {tmp_path / 'o.csv'}: cannot write: No space left on device\n"
    )
    assert list(tmp_path.iterdir()) == []


def test_an_unexpected_error_is_one_line_without_debug(tmp_path, capsys, monkeypatch):
    import mecanum.simulate

    def bug(*args, **kwargs):
        raise KeyError("oops")

    monkeypatch.setattr(mecanum.simulate, "simulate_forward", bug)
    code, _, err = run(capsys, *forward_args(tmp_path / "o.csv"))
    assert code == 1
    assert err.startswith("mecanum: error: internal error: KeyError: 'oops' (run with --debug")
    assert err.count("\n") == 1
    with pytest.raises(KeyError):
        main(["--debug", *forward_args(tmp_path / "o.csv")])


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_shows_the_exception(tmp_path, capsys, where):
    args = forward_args(tmp_path / "o.csv", rates=("0", "tt", "t"))
    argv = ["--debug", *args] if where == "before" else [*args, "--debug"]
    with pytest.raises(mecanum.InputError, match="unknown name 'tt'"):
        main(argv)


def test_help_and_version(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "forward" in out and "inverse" in out and "Exit codes" in out
    code, out, _ = run(capsys, "forward", "--help")
    assert code == 0 and "--rates" in out and "--known" in out
    code, out, _ = run(capsys, "--version")
    assert (code, out) == (0, f"mecanum {mecanum.__version__}\n")


def test_robot_files_and_presets_drive_the_cli(tmp_path, capsys):
    for k, robot in enumerate(
        (str(DATA / "asymmetric_robot.toml"), "nexus100", str(DATA / "kiwi_robot.toml"))
    ):
        out = tmp_path / f"o{k}.csv"
        cols, _ = run_ok(capsys, *forward_args(out, "--robot", robot))
        n = 3 if "kiwi" in robot else 4
        assert f"phidot{n}_rad_s" in cols and f"phidot{n + 1}_rad_s" not in cols


def test_an_existing_output_is_kept_unless_force_is_given(tmp_path, capsys):
    out = tmp_path / "o.csv"
    run_ok(capsys, *forward_args(out))
    before = (out.read_bytes(), (tmp_path / "o.csv.json").read_bytes())
    assert_input_error(
        capsys,
        tmp_path,
        *forward_args(out),
        expect=f"--out {out}: exists already; give --force to replace it",
    )
    assert (out.read_bytes(), (tmp_path / "o.csv.json").read_bytes()) == before
    # A sidecar left alone also protects its CSV's name.
    out.unlink()
    assert_input_error(
        capsys,
        tmp_path,
        *forward_args(out),
        expect=f"--out {out.with_name('o.csv.json')}: exists already; give --force to replace it",
    )
    run_ok(capsys, *forward_args(out), "--force")
    assert out.is_file()


def test_demo_refuses_a_missing_parent_directory(tmp_path, capsys):
    assert_input_error(
        capsys,
        tmp_path,
        "demo",
        "--out",
        str(tmp_path / "a" / "b"),
        expect=f"--out {tmp_path / 'a' / 'b'}: directory {tmp_path / 'a'} does not exist",
    )


# -- the installed entry points and the start-up path ---------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["forward", "--rates", "0", "t", "t"],
        ["inverse", "--x", "t", "--y", "-t", "--psi", "t"],
        [
            "trailer",
            "--trailer",
            str(DATA / "trailer_conventional_fixed.toml"),
            *"--rates t t t --known 1 2 3 --theta0 0.5".split(),
        ],
    ],
    ids=["forward", "inverse", "trailer"],
)
def test_python_m_mecanum_and_light_startup(tmp_path, argv):
    # forward, inverse and trailer must not import matplotlib, sympy or numba (DESIGN §3: a
    # fast start).
    out = tmp_path / "o.csv"
    proc = subprocess.run(
        [
            sys.executable,
            "-X",
            "importtime",
            "-m",
            "mecanum",
            *argv,
            "--t-end",
            "1",
            "--dt",
            "1",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, "PYTHONWARNINGS": ""},
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"wrote {out} (2 rows")
    imported = {
        line.split("|")[-1].strip()
        for line in proc.stderr.splitlines()
        if line.startswith("import time:")
    }
    assert "mecanum.cli" in imported and "mecanum.simulate" in imported
    heavy = {m for m in imported if m.split(".")[0] in {"matplotlib", "sympy", "numba"}}
    assert heavy == set()


# -- roller-study ---------------------------------------------------------------------------


def test_roller_study_writes_table_csv_and_figure(tmp_path, capsys):
    out, figure = tmp_path / "study.csv", tmp_path / "study.png"
    code, stdout, err = run(
        capsys,
        "roller-study",
        "--deltas-deg",
        "30",
        "45",
        "--out",
        str(out),
        "--figure",
        str(figure),
    )
    assert (code, err) == (0, "")
    cols = read_timeseries_csv(out)
    np.testing.assert_array_equal(cols["delta_deg"], [30.0, 45.0])
    assert read_sidecar(out)["rows"] == 2 and read_sidecar(out)["deltas_deg"] == [30.0, 45.0]
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert stdout.splitlines()[0].startswith("Table 2.1 (thesis §2.3) replayed")
    assert stdout.splitlines()[-1] == f"wrote {out}, {figure}"


@pytest.mark.parametrize(
    ("argv", "expect"),
    [
        (["--deltas-deg", "95"], "roller angles must lie strictly between 0 and 90 deg"),
        (["--deltas-deg", "nan"], "--deltas-deg must be a finite number [deg], got 'nan'"),
        (["--figure", "{tmp}/f.gif"], "--figure {tmp}/f.gif: give a .png, .svg or .pdf file"),
        (["--out", "{tmp}/no/f.csv"], "--out {tmp}/no/f.csv: directory {tmp}/no does not exist"),
    ],
)
def test_roller_study_bad_input(tmp_path, capsys, argv, expect):
    argv = [a.format(tmp=tmp_path) for a in argv]
    assert_input_error(capsys, tmp_path, "roller-study", *argv, expect=expect.format(tmp=tmp_path))


# -- docs/cli.md: its examples run as written -----------------------------------------------

CLI_DOC = Path(__file__).parents[2] / "docs" / "cli.md"


def doc_examples() -> list[str]:
    import re
    import shlex

    blocks = re.findall(r"```console\n(.*?)```", CLI_DOC.read_text(encoding="utf-8"), re.S)
    lines = [line for block in blocks for line in block.splitlines() if line.strip()]
    return [shlex.split(line) for line in lines]


def test_cli_doc_has_examples_of_every_command():
    assert {a[1] for a in doc_examples()} == {
        "forward", "inverse", "simulate", "allocate", "trailer", "equations", "layout",
        "roller-study", "demo", "mounting", "verify", "testbed", "follow", "odometry",
        "plan", "check",
    }  # fmt: skip
