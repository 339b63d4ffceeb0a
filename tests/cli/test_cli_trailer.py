"""``mecanum trailer``, called as main([...]): closed forms, singular stops, --analyze, bad input.

The towed trailer of docs/theory/trailers.md (T13) (ERRATA TR4), the run that folds the rod
onto the trailer axle at t = 9.784 s (ERRATA TR3, tests/trailers/test_articulated.py), the
degrees of
freedom of the four scenarios (thesis §2.6), and every kind of bad input with its exit code
and message, leaving no file behind. The trailer files are tests/data/trailer_*.toml
(l = 0.3 m, p = 0.1 m, R_t = 0.0645 m, rollers ±45°: docs/theory/trailers.md, ERRATA TR11).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cli_support import assert_input_error as assert_error
from cli_support import run
from mecanum.geometry import preset
from mecanum.io.results import read_sidecar, read_timeseries_csv, robot_to_dict
from mecanum.io.trailer_file import load_trailer, trailer_to_dict

DATA = Path(__file__).parents[1] / "data"
FILES = {
    1: DATA / "trailer_conventional_free.toml",
    2: DATA / "trailer_conventional_fixed.toml",
    3: DATA / "trailer_mecanum_free.toml",
    4: DATA / "trailer_mecanum_fixed.toml",
}
#: Thesis robot wheel radius [m] (thesis §2.2) and the trailer's rod length l [m].
R, L = 0.01, 0.3
#: The default (adaptive) integrator promises <= 1e-9 relative on smooth inputs (DESIGN §5).
ADAPTIVE = 1e-9
#: RK4 step [s]: x_G is quadratic in t, which RK4 integrates exactly; θ̇ = −ẋ sin θ / l varies
#: slowly (θ: 0.5 → 0.22 rad over 10 s, |θ̇| < 0.02 rad/s), so the global error, ~ h⁴ = 1e-8
#: times small derivatives of θ, is ~2e-14 relative (measured): the same ADAPTIVE bound holds.
RK4_STEP = "0.01"
#: Quantities that are zero or equal by construction (y, ψ for a straight run; T = G − l e1(θ)
#: from the integrated state): round-off on values of order 0.3 m.
ROUND_OFF = 1e-15

TIMES = ("--t-end", "1", "--dt", "0.5")


def towed(out: Path, *extra: str) -> list[str]:
    """Scenario 2, the robot driving straight: φ̇1 = φ̇2 = φ̇3 = 0.5 t, θ0 = 0.5 (thesis Fig 2.16)."""
    return [
        "trailer",
        "--trailer",
        str(FILES[2]),
        "--scenario",
        "2",
        "--rates",
        "0.5*t",
        "0.5*t",
        "0.5*t",
        "--known",
        "1",
        "2",
        "3",
        "--theta0",
        "0.5",
        "--t-end",
        "10",
        "--dt",
        "0.5",
        "--out",
        str(out),
        *extra,
    ]


# -- closed form (docs/theory/trailers.md (T13), ERRATA TR4) ---------------------------------


@pytest.mark.parametrize(
    "solver", [(), ("--method", "rk4", "--step", RK4_STEP)], ids=["dop853", "rk4"]
)
def test_towed_straight_follows_the_closed_form_tr4(tmp_path, capsys, solver):
    out = tmp_path / "towed.csv"
    code, summary, err = run(capsys, *towed(out, *solver))
    assert (code, err) == (0, ""), err
    cols = read_timeseries_csv(out)
    t = cols["t_s"]
    np.testing.assert_array_equal(t, np.arange(21) * 0.5)
    # All robot wheels at one rate drive it straight along x: x_G = R t²/4 (thesis Fig 2.4).
    x = R * t**2 / 4
    np.testing.assert_allclose(cols["x_m"], x, rtol=ADAPTIVE, atol=ADAPTIVE * x.max())
    assert np.abs(cols["y_m"]).max() <= ROUND_OFF and np.abs(cols["psi_rad"]).max() <= ROUND_OFF
    # (T13): tan(θ/2) = tan(θ0/2) e^(−x_G/l); θ stays in (0.22, 0.5], so relative is meaningful.
    theta = 2 * np.arctan(math.tan(0.25) * np.exp(-x / L))
    np.testing.assert_allclose(cols["theta_rad"], theta, rtol=ADAPTIVE, atol=0)
    assert cols["theta_rad"][-1] == pytest.approx(0.2210379, abs=1e-7)  # ERRATA TR4: 0.221
    np.testing.assert_array_equal(cols["beta_rad"], cols["theta_rad"])  # fixed joint: β ≡ θ
    # The trailer centre trails G by l along e1(θ) (hitch at G).
    e1 = np.stack([np.cos(cols["theta_rad"]), np.sin(cols["theta_rad"])], axis=-1)
    centre = np.stack([cols["x_m"], cols["y_m"]], axis=-1) - L * e1
    np.testing.assert_allclose(
        np.stack([cols["xT_m"], cols["yT_m"]], axis=-1), centre, rtol=0, atol=ROUND_OFF
    )
    # The sidecar says what was run.
    side = read_sidecar(out)
    assert side["command"] == ["mecanum", *towed(out, *solver)]
    assert side["subcommand"] == "trailer" and side["mecanum_version"]
    assert side["robot"] == robot_to_dict(preset("thesis"))
    assert side["trailer"] == trailer_to_dict(load_trailer(FILES[2]))
    assert side["trailer_source"] == str(FILES[2])
    assert (side["scenario"], side["known_wheels"], side["rates"]) == (2, [1, 2, 3], ["0.5*t"] * 3)
    assert side["initial_state"] == {
        "x_m": 0.0,
        "y_m": 0.0,
        "psi_rad": 0.0,
        "beta_rad": 0.5,
        "theta_rad": 0.5,
    }
    assert side["solver"]["method"] == ("rk4" if solver else "DOP853")
    assert (side["t_start_s"], side["t_end_s"], side["dt_s"]) == (0.0, 10.0, 0.5)
    assert side["columns"] == list(cols)
    assert list(cols)[-4:] == ["beta_rad", "theta_rad", "xT_m", "yT_m"]
    # One summary line: rows, final pose, final β, θ, the largest hitch angle (at the start).
    assert summary.count("\n") == 1
    assert summary.startswith(f"wrote {out} (21 rows, 23 columns); final pose x=0.25 m, y=")
    assert "; beta=0.221038 rad, theta=0.221038 rad; max hitch angle |β − ψ| 0.5 rad\n" in summary


def test_free_joint_run_reports_both_hitch_angles(tmp_path, capsys):
    # ERRATA TR3's inputs, stopped before the fold: β − θ grows from 0.3 rad towards −90°.
    out = tmp_path / "fold.csv"
    code, summary, err = run(
        capsys,
        "trailer",
        "--trailer",
        str(FILES[1]),
        "--rates",
        "0.5*t",
        "0.5*t",
        "0.5*t",
        "0.05*t",
        "--known",
        "1",
        "2",
        "3",
        "5",
        "--beta0",
        "0.4",
        "--theta0",
        "0.1",
        "--t-end",
        "9",
        "--dt",
        "0.5",
        "--out",
        str(out),
    )
    assert (code, err) == (0, ""), err
    cols = read_timeseries_csv(out)
    assert (cols["beta_rad"][0], cols["theta_rad"][0]) == (0.4, 0.1)
    gamma = np.abs(cols["beta_rad"] - cols["theta_rad"]).max()
    assert 0.3 < gamma < math.pi / 2
    assert summary.rstrip().endswith(
        f"max hitch angle |β − ψ| 0.4 rad, |β − θ| {float(gamma):.6g} rad"
    )
    assert read_sidecar(out)["initial_state"]["beta_rad"] == 0.4


# -- a singular configuration reached during the run: exit 1 (ERRATA TR3) --------------------


def tr3(out: Path, trailer: Path = FILES[1]) -> list[str]:
    return [
        "trailer",
        "--trailer",
        str(trailer),
        "--scenario",
        "1",
        "--rates",
        "0.5*t",
        "0.5*t",
        "0.5*t",
        "0.05*t",
        "--known",
        "1",
        "2",
        "3",
        "5",
        "--beta0",
        "0.4",
        "--theta0",
        "0.1",
        "--t-end",
        "12",
        "--dt",
        "0.1",
        "--out",
        str(out),
    ]


def test_reaching_the_rod_along_the_axle_exits_1_tr3(tmp_path, capsys):
    # φ̇5 = 0.05 t, β0 = 0.4, θ0 = 0.1 fold the rod onto the trailer axle (β − θ = −90°) at
    # t* = 9.78413919 s (tests/trailers/test_articulated.py): the library's message, no file.
    err = assert_error(capsys, tmp_path, *tr3(tmp_path / "tr3.csv"), code=1, expect="t = 9.784139")
    assert "9.784" in err
    assert "singular configuration" in err and "β − θ = -90°" in err
    assert "known wheels {1, 2, 3, 5} no longer determine it" in err


def test_the_hitch_angle_limit_exits_1(tmp_path, capsys):
    limited = tmp_path / "limited.toml"
    limited.write_text(FILES[1].read_text(encoding="utf-8") + "hitch_angle_limit_deg = 30\n")
    assert_error(
        capsys,
        tmp_path,
        *tr3(tmp_path / "limit.csv", limited),
        code=1,
        expect="the articulation reaches the hitch-angle limit 30°",
    )


# -- --analyze: the degrees of freedom of the four scenarios (thesis §2.6) -------------------


@pytest.mark.parametrize(("scenario", "dof"), [(1, 4), (2, 3), (3, 5), (4, 4)])
def test_analyze_gives_the_degrees_of_freedom(capsys, scenario, dof):
    code, out, err = run(
        capsys,
        "trailer",
        "--trailer",
        str(FILES[scenario]),
        "--scenario",
        str(scenario),
        "--analyze",
    )
    assert (code, err) == (0, "")
    text = out.splitlines()
    assert text[0].startswith(f"scenario {scenario}: ")
    assert f"{dof} degrees of freedom, so {dof} wheel rates must be given" in out
    assert "robot 'thesis': wheels 1..4; trailer wheels 5 (left) and 6 (right)" in out
    if dof >= 4:  # every set with the four robot wheels is dependent: their relation
        assert "{1, 2, 3, 4" in out and "φ̇1 + φ̇2 = φ̇3 + φ̇4" in out
    else:  # scenario 2: three robot wheels always determine the motion
        assert "always solvable: {1, 2, 3} {1, 2, 4} {1, 3, 4}" in out


def test_analyze_a_chosen_known_set(capsys):
    code, out, err = run(
        capsys, "trailer", "--trailer", str(FILES[1]), "--analyze", "--known", "5", "1", "2", "3"
    )
    assert (code, err) == (0, "")
    assert out.splitlines()[-1] == (
        "chosen: known wheels {1, 2, 3, 5}: solvable except when β − θ = ±90° (the rod along "
        "the trailer axle), whatever the other angles"
    )
    code, out, _ = run(
        capsys, "trailer", "--trailer", str(FILES[2]), "--analyze", "--known", "1", "2", "3"
    )
    assert code == 0
    assert out.splitlines()[-1] == "chosen: known wheels {1, 2, 3} work in every configuration"


def test_analyze_for_another_robot(capsys):
    code, out, _ = run(
        capsys, "trailer", "--robot", "kiwi", "--trailer", str(FILES[1]), "--analyze"
    )
    assert code == 0
    assert "robot 'kiwi': wheels 1..3; trailer wheels 4 (left) and 5 (right)" in out


# -- bad input: exit 2, one line per problem, no file ----------------------------------------


def test_all_four_robot_wheels_known(tmp_path, capsys):
    err = assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[1]),
        "--rates",
        "1",
        "1",
        "1",
        "1",
        "--known",
        "1",
        "2",
        "3",
        "4",
        *TIMES,
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect="--known 1 2 3 4: known wheels {1, 2, 3, 4}: not solvable: their rates are "
        "dependent",
    )
    assert "φ̇1 + φ̇2 = φ̇3 + φ̇4 (the robot's own compatibility relation" in err


def test_a_known_set_singular_at_the_start(tmp_path, capsys):
    # Scenario 3: {1, 2, 3, 5, 6} fails with rod and trailer aligned, the default start.
    err = assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[3]),
        "--rates",
        *["1"] * 5,
        "--known",
        "1",
        "2",
        "3",
        "5",
        "6",
        *TIMES,
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect="--known 1 2 3 5 6: known wheels {1, 2, 3, 5, 6} cannot determine the motion at "
        "ψ = 0°, β = 0°, θ = 0° (β − θ = 0°",
    )
    assert "rod and trailer aligned" in err
    # With the trailer turned against the rod it runs.
    code, _, err = run(
        capsys,
        "trailer",
        "--trailer",
        str(FILES[3]),
        "--rates",
        "1",
        "1",
        "1",
        "0.2",
        "-0.2",
        "--known",
        "1",
        "2",
        "3",
        "5",
        "6",
        "--theta0",
        "0.5",
        *TIMES,
        "--out",
        str(tmp_path / "ok.csv"),
    )
    assert (code, err) == (0, "")


def test_a_scenario_that_disagrees_with_the_file(tmp_path, capsys):
    assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[1]),
        "--scenario",
        "3",
        "--analyze",
        code=2,
        expect=f"--scenario 3 (Mecanum wheels, free joint) disagrees with {FILES[1]}: "
        'wheel_type = "conventional", joint = "free" is scenario 1',
    )


BASE = """\
schema_version = 1
[trailer]
rod_length_m = 0.3
half_track_m = 0.1
wheel_radius_m = 0.0645
wheel_type = "conventional"
joint = "free"
"""


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        (BASE.replace("half_track_m = 0.1\n", ""), ["trailer.half_track_m is missing"]),
        (BASE + 'colour = "red"\n', ["trailer: unknown key 'colour'"]),
        (
            BASE.replace("rod_length_m", "rod_lenght_m"),
            [
                "trailer: unknown key 'rod_lenght_m' (did you mean 'rod_length_m'?",
                "trailer.rod_length_m is missing",
            ],
        ),
    ],
    ids=["missing", "unknown", "misspelt"],
)
def test_bad_trailer_files_name_the_file_and_the_key(tmp_path, capsys, text, expect):
    path = tmp_path / "bad_trailer.toml"
    path.write_text(text, encoding="utf-8")
    err = assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(path),
        "--rates",
        *["1"] * 4,
        "--known",
        "1",
        "2",
        "3",
        "5",
        *TIMES,
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect=f"mecanum: error: {path}: {expect[0]}",
        lines=len(expect),
    )
    for line in expect:
        assert f"mecanum: error: {path}: {line}" in err


def test_beta0_differing_from_theta0_with_a_fixed_joint(tmp_path, capsys):
    argv = ["trailer", "--trailer", str(FILES[2]), "--rates", "1", "1", "1"]
    argv += ["--known", "1", "2", "3", *TIMES, "--out", str(tmp_path / "x.csv")]
    assert_error(
        capsys,
        tmp_path,
        *argv,
        "--beta0",
        "0.1",
        "--theta0",
        "0.2",
        code=2,
        expect=f"--beta0 0.1 differs from --theta0 0.2, but the rod–trailer joint of {FILES[2]} "
        "is fixed (β = θ): give --theta0 only",
    )
    code, _, err = run(capsys, *argv, "--beta0", "0.2", "--theta0", "0.2")  # equal: fine
    assert (code, err) == (0, "")
    assert read_sidecar(tmp_path / "x.csv")["initial_state"]["theta_rad"] == 0.2


@pytest.mark.parametrize(
    ("scenario", "known", "expect"),
    [
        (1, ["1", "2", "3"], "scenario 1 has 4 degrees of freedom: give 4 known wheels"),
        (2, ["1", "2", "3", "5"], "scenario 2 has 3 degrees of freedom: give 3 known wheels"),
        (3, ["1", "2", "5", "6"], "scenario 3 has 5 degrees of freedom: give 5 known wheels"),
    ],
)
def test_wrong_number_of_known_wheels(tmp_path, capsys, scenario, known, expect):
    assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[scenario]),
        "--rates",
        *["1"] * len(known),
        "--known",
        *known,
        *TIMES,
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect=f"--known {' '.join(known)}: {expect}",
    )


@pytest.mark.parametrize(
    ("argv", "expect"),
    [
        (
            ["--rates", *["1"] * 4, "--known", "1", "2", "3", "7"],
            "--known: wheel 7 does not exist; robot 'thesis' has wheels 1..4 and the trailer "
            "wheels 5 (left) and 6 (right)",
        ),
        (
            ["--rates", *["1"] * 4, "--known", "1", "2", "3", "x"],
            "--known: 'x' is not a wheel number",
        ),
        (
            ["--rates", *["1"] * 4, "--known", "1", "2", "5", "5"],
            "--known: wheel 5 is given 2 times",
        ),
        (
            ["--rates", *["1"] * 3, "--known", "1", "2", "3", "5"],
            "--rates gives 3 expression(s) but --known names 4 wheel(s)",
        ),
        (
            ["--rates", *["1"] * 4, "--known", "1", "2", "3", "5", "--scenario", "7"],
            "--scenario must be 1, 2, 3 or 4, got '7'",
        ),
        (["--rates", *["1"] * 4], "missing: --known (or give --analyze"),
        (
            ["--rates", *["1"] * 4, "--known", "1", "2", "3", "5", "--step", "0.1"],
            "--step applies to --method rk4 only",
        ),
        (
            ["--rates", *["1"] * 4, "--known", "1", "2", "3", "5", "--theta0", "nan"],
            "--theta0 must be a finite number [rad], got 'nan'",
        ),
        (
            ["--rates", "1", "1", "1", "t(", "--known", "1", "2", "3", "5"],
            "--rates[4]",
        ),
    ],
    ids=[
        "wheel-7",
        "not-a-number",
        "repeated",
        "rates-vs-known",
        "scenario-7",
        "no-known",
        "step-adaptive",
        "theta0-nan",
        "bad-expression",
    ],
)
def test_bad_run_input_exits_2_with_one_line(tmp_path, capsys, argv, expect):
    assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[1]),
        *argv,
        *TIMES,
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect=expect,
    )


def test_a_missing_trailer_file_names_the_flag(tmp_path, capsys):
    missing = tmp_path / "none.toml"
    assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(missing),
        "--analyze",
        code=2,
        expect=f"--trailer {missing}: no such trailer file",
    )


def test_analyze_refuses_the_flags_of_a_run(tmp_path, capsys):
    assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[1]),
        "--analyze",
        "--dt",
        "1",
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect="--analyze describes the scenario and runs nothing: --dt, --out belong to a run",
    )


def test_every_problem_of_the_command_line_is_reported(tmp_path, capsys):
    assert_error(
        capsys,
        tmp_path,
        "trailer",
        "--trailer",
        str(FILES[2]),
        "--rates",
        "1",
        "1",
        "--known",
        "1",
        "2",
        "--beta0",
        "0.1",
        "--theta0",
        "0.2",
        "--t-end",
        "1",
        "--dt",
        "-1",
        "--out",
        str(tmp_path / "x.csv"),
        code=2,
        expect="--dt must be > 0 s, got -1",
        lines=3,  # --dt, the known count, β0 ≠ θ0
    )


# -- --dynamics (docs/theory/trailers.md §6) -------------------------------------------------

#: Scenario 2 with the trailer's mass and inertia (m_T = 0.5 kg, J_T = 4e-3 kg·m²).
MASSIVE = DATA / "trailer_conventional_fixed_massive.toml"


def test_dynamics_prescribed_straight_motion_follows_the_closed_form(tmp_path, capsys):
    # A robot moved straight along x at 0.1 m/s tows the trailer as the kinematics says, (T13):
    # the dynamics only adds the forces that the motion needs.
    out = tmp_path / "towed.csv"
    argv = ["trailer", "--dynamics", "--trailer", str(MASSIVE), "--x", "0.1*t", "--y", "0"]
    argv += ["--theta0", "0.5", "--t-end", "2", "--dt", "0.5", "--out", str(out)]
    code, summary, err = run(capsys, *argv)
    assert (code, err) == (0, ""), err
    cols = read_timeseries_csv(out)
    np.testing.assert_array_equal(cols["t_s"], np.arange(5) * 0.5)
    x = 0.1 * cols["t_s"]
    np.testing.assert_allclose(cols["x_m"], x, rtol=0, atol=ROUND_OFF)
    theta = 2 * np.arctan(math.tan(0.25) * np.exp(-x / L))
    np.testing.assert_allclose(cols["theta_rad"], theta, rtol=ADAPTIVE, atol=0)
    for name in ("lambda_side_N", "hitch_Fx_N", "source_Fx_N", "source_Mz_Nm"):
        assert name in cols
    side = read_sidecar(out)
    assert side["drive"] == "trajectory"
    assert side["robot_trajectory"] == {"x": "0.1*t", "y": "0", "psi": "0"}
    assert side["initial_state"]["theta_rad"] == 0.5 and side["scenario"] == 2
    assert side["columns"] == list(cols)
    assert summary.count("\n") == 1 and summary.startswith(f"wrote {out} (5 rows, ")
    assert f"theta={theta[-1]:.6g} rad; power balance error " in summary


def test_dynamics_torque_drive_balances_power(tmp_path, capsys):
    out = tmp_path / "pushed.csv"
    torques = ["1e-4", "1e-4", "2e-4", "0"]
    argv = ["trailer", "--dynamics", "--trailer", str(MASSIVE), "--torques", *torques]
    argv += ["--theta0", "0.5", "--bearing-friction", "1e-5", "--xdot0", "0.01"]
    argv += ["--t-end", "1", "--dt", "0.25", "--out", str(out)]
    code, summary, err = run(capsys, *argv)
    assert (code, err) == (0, ""), err
    side = read_sidecar(out)
    assert side["drive"] == "torque" and side["torques"] == torques
    assert side["bearing_friction_N_m_s_rad"] == 1e-5
    assert side["initial_state"]["xdot_m_s"] == 0.01
    assert side["checks"]["power_balance_error"] < 1e-8
    assert side["checks"]["constraint_residual_m_s"] < 1e-12
    assert "kkt_reduced_difference" in side["checks"] and side["solver"]["method"] == "DOP853"
    cols = read_timeseries_csv(out)
    assert cols["dissipated_energy_J"][-1] > 0
    np.testing.assert_array_equal(cols["M3_Nm"], 2e-4)
    assert summary.count("\n") == 1 and "; power balance error " in summary


def test_dynamics_without_trailer_masses_names_the_keys(tmp_path, capsys):
    argv = ["trailer", "--dynamics", "--trailer", str(FILES[2]), "--torques", "0", "0", "0"]
    argv += ["0", *TIMES, "--out", str(tmp_path / "x.csv")]
    err = assert_error(capsys, tmp_path, *argv, code=2, expect="trailer.mass_kg", lines=2)
    assert "trailer.inertia_kg_m2" in err


@pytest.mark.parametrize(
    "extra, expect",
    [
        (("--known", "1", "2", "3"), "--known belong to a kinematic run"),
        (("--rates", "1", "--known", "1"), "--rates, --known belong to a kinematic run"),
    ],
)
def test_dynamics_refuses_the_flags_of_a_kinematic_run(tmp_path, capsys, extra, expect):
    argv = ["trailer", "--dynamics", "--trailer", str(MASSIVE), "--x", "t", "--y", "0"]
    argv += [*extra, *TIMES, "--out", str(tmp_path / "x.csv")]
    assert_error(capsys, tmp_path, *argv, code=2, expect=expect)


def test_dynamics_reaching_the_hitch_angle_limit_exits_1(tmp_path, capsys):
    trailer = tmp_path / "limited.toml"
    trailer.write_text(MASSIVE.read_text() + "hitch_angle_limit_deg = 20\n")
    argv = ["trailer", "--dynamics", "--trailer", str(trailer), "--x", "0.1*t", "--y", "0"]
    argv += ["--psi", "t", *TIMES, "--out", str(tmp_path / "x.csv")]
    assert_error(capsys, tmp_path, *argv, code=1, expect="t = 0.34906585 s: the articulation")
