"""Every scenario in examples/ runs end to end, and its figure matches an independent fact.

One scenario per thesis section (examples/README.md). Each is run once through the command
line (``mecanum run``) into a temporary directory; the tests then check that every output the
scenario asks for exists, and compare the numbers that define the thesis figure with a closed
form, a compatibility relation or a conservation law written out here from the thesis and
ERRATA.md — never with numbers the scenario code produced. The sweep specifications
(``examples/sweep-*.toml``) are not scenarios and are not run here.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.io import read_timeseries_csv
from mecanum.io.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCENARIOS = sorted(p for p in EXAMPLES.glob("*.toml") if not p.name.startswith("sweep-"))

#: Integrated quantities: the adaptive DOP853 at rtol 1e-12 is accurate to <= 1e-9 relative to
#: each quantity's scale (DESIGN §5); 1e-9 of the scale is the contract, not a fitted number.
INTEGRATED = 1e-9
#: Quantities computed exactly at each sample (inverse kinematics, allocation from the exact
#: derivatives of the expressions): a few hundred float64 roundings of O(1) terms.
EXACT = 1e-12
#: Absolute tolerances are these relative ones times the scale of the quantity, written beside
#: them (EXACT * 300: wheel rates up to 273.6 rad/s; INTEGRATED * x[-1]: the largest x).
#: Numbers quoted in ERRATA.md or the thesis are compared to half a unit of their last digit.
HALF_LAST_DIGIT = 0.5
#: Closed forms evaluated here in float64 (a handful of operations on O(1) numbers).
FLOAT64 = 1e-15
#: The singular run stops 1 µs before t* (mecanum.cli.run.STOP_MARGIN_S); there β − θ + π/2
#: grows like √(t* − t) (ERRATA TR3: the rates go like 1/√(t* − t)), so |cos(β − θ)| is of
#: order √1e-6 = 1e-3 times a factor of order one.
NEAR_SINGULAR = 1e-2
#: The printed t* of ERRATA TR3 / tests/trailers/test_articulated.py, to its 9 digits.
TR3_T_STAR = 9.78413919
TR3_DIGITS = 5e-9
#: Thesis robot (thesis §2.2): wheel radius R [m], rod length l of every trailer example [m].
R = 0.01
ROD = 0.3
#: Maxon DCX 16 S datasheet (thesis §2.5): U_n [V], stall torque and nominal point [N·m, rad/s].
U_N, M_STALL, M_NOM, W_NOM = 6.0, 10.5e-3, 4.04e-3, 506.8
C_U = M_STALL / U_N  # ERRATA S7: 1.75e-3 N·m/V
C_V = (M_STALL - M_NOM) / W_NOM  # ERRATA S7: 1.2747e-5 N·m·s/rad


def _m_eff() -> float:
    """m + 4 J_w33 / R² of the thesis preset [kg], from its stated masses and inertias."""
    robot = preset("thesis")
    m = robot.body.mass + sum(w.mass for w in robot.wheels)
    return m + sum(w.inertia_axle for w in robot.wheels) / R**2


@pytest.fixture(scope="module")
def runs(example_runs):
    """name → (scenario, output directory, CSV columns, sidecar) of every example, run once.

    The runs are the session's (``example_runs`` of tests/conftest.py: ``mecanum run PATH
    --out DIR``, once per test run, shared with tests/project/test_docs_examples.py).
    """
    assert sorted(example_runs) == [p.name for p in SCENARIOS]
    done = {}
    for path in SCENARIOS:
        out = example_runs[path.name]
        scenario = load_scenario(path)
        csv = out / scenario.outputs.csv
        sidecar = json.loads((out / (scenario.outputs.csv + ".json")).read_text("utf-8"))
        done[path.name] = (scenario, out, read_timeseries_csv(csv), sidecar)
    return done


def test_there_is_one_example_per_thesis_section():
    sections = {p.name.split("-", 1)[0] for p in SCENARIOS}
    assert sections == {"2.2", "2.3", "2.4", "2.5", "2.6"}
    assert (EXAMPLES / "robots" / "my-robot.toml").is_file()
    listed = (EXAMPLES / "README.md").read_text("utf-8")
    for p in SCENARIOS:
        assert f"`{p.name}`" in listed, f"{p.name} is not listed in examples/README.md"


@pytest.mark.slow
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.name for p in SCENARIOS])
def test_every_example_writes_what_it_asks_for(runs, path):
    scenario, out, columns, sidecar = runs[path.name]
    expected = {scenario.outputs.csv, scenario.outputs.csv + ".json"}
    expected |= {f"{scenario.name}-{f}.png" for f in scenario.outputs.figures}
    if scenario.outputs.report:
        expected.add("report.html")
    assert {p.name for p in out.iterdir()} == expected
    for name in expected - {scenario.outputs.csv, scenario.outputs.csv + ".json"}:
        assert (out / name).stat().st_size > 1000
    # The sidecar records the scenario itself, byte for byte, and describes the CSV beside it.
    assert sidecar["scenario_file"]["text"] == path.read_text("utf-8")
    assert sidecar["columns"] == list(columns)


# -- §2.2 and §2.3: kinematics --------------------------------------------------------------


@pytest.mark.slow
def test_one_wheel_moving_along_its_rollers_stands_still(runs):
    # Thesis §2.2: a Mecanum wheel constrains its contact point's velocity along the roller
    # axis only. G moves along (1, 1) at v = 0.1 m/s per axis; wheels 1 and 4 (δ = +45°)
    # have their roller axes along it and stand still; wheels 2, 3 roll at 2 v / R.
    c = runs["2.2-one-wheel.toml"][2]
    for i in (1, 4):
        assert np.max(np.abs(c[f"phidot{i}_rad_s"])) <= EXACT * 20
    for i in (2, 3):
        np.testing.assert_allclose(c[f"phidot{i}_rad_s"], 2 * 0.1 / R, rtol=EXACT)


@pytest.mark.slow
def test_figure_2_4_is_the_diagonal_x_equals_y_equals_r_t2_over_4(runs):
    c = runs["2.3-kinematics-figure-2.4.toml"][2]
    t = c["t_s"]
    expected = R * t**2 / 4  # 0.25 m at 10 s
    assert expected[-1] == pytest.approx(0.25, rel=FLOAT64)
    for k in ("x_m", "y_m"):
        np.testing.assert_allclose(c[k], expected, rtol=INTEGRATED, atol=INTEGRATED * 0.25)
    assert np.max(np.abs(c["phidot4_rad_s"])) <= INTEGRATED * 10  # φ̇4 = φ̇1 + φ̇2 − φ̇3 = 0


@pytest.mark.slow
def test_figure_2_5_keeps_the_compatibility_relation(runs):
    # ERRATA K3 / kinematics.md (K8): φ̇1 + φ̇2 = φ̇3 + φ̇4 for the thesis robot, every t.
    c = runs["2.3-kinematics-figure-2.5.toml"][2]
    np.testing.assert_allclose(c["phidot1_rad_s"] + c["phidot2_rad_s"], c["phidot3_rad_s"] +
                               c["phidot4_rad_s"], rtol=0, atol=EXACT * 10)  # fmt: skip
    np.testing.assert_allclose(c["phidot2_rad_s"], np.sin(c["t_s"]), rtol=0, atol=EXACT)


@pytest.mark.slow
def test_figure_2_8_wheel_rates_are_the_textbook_mecanum_formula(runs):
    # ψ ≡ 0, rollers (45, −45, −45, 45)°: φ̇ = (ẋ − ẏ, ẋ + ẏ, ẋ + ẏ, ẋ − ẏ)/R (WPILib's
    # MecanumDriveKinematics with ω = 0), ẋ = −2 sin 2t, ẏ = cos t.
    c = runs["2.3-inverse-figure-2.8.toml"][2]
    t = c["t_s"]
    xd, yd = -2 * np.sin(2 * t), np.cos(t)
    expected = {1: xd - yd, 2: xd + yd, 3: xd + yd, 4: xd - yd}
    for i, rate in expected.items():
        np.testing.assert_allclose(c[f"phidot{i}_rad_s"], rate / R, rtol=EXACT, atol=EXACT * 300)
    np.testing.assert_allclose(c["x_m"], np.cos(2 * t), rtol=0, atol=EXACT)


@pytest.mark.slow
def test_roller_study_tangent_ratio_and_the_45_degree_row(runs):
    # ERRATA R1/R4: x ≡ y needs ψ constant, so a2/a3 = tan δ is the initial-tangent choice;
    # the straight line is at the angle δ. R5: at 45° the model gives exactly 125 mm.
    c = runs["2.3-roller-study.toml"][2]
    delta = np.radians(c["delta_deg"])
    np.testing.assert_allclose(c["tangent_a2_rad_s2"] / c["tangent_a3_rad_s2"], np.tan(delta),
                               rtol=EXACT)  # fmt: skip
    np.testing.assert_allclose(c["tangent_a2_rad_s2"] + c["tangent_a3_rad_s2"], 1.0, rtol=EXACT)
    np.testing.assert_allclose(c["straight_line_angle_deg"], c["delta_deg"], rtol=EXACT)
    row = int(np.flatnonzero(c["delta_deg"] == 45.0)[0])
    assert c["lsq_x_end_m"][row] == pytest.approx(0.125, rel=INTEGRATED)
    assert c["lsq_y_end_m"][row] == pytest.approx(0.125, rel=INTEGRATED)


# -- §2.4: dynamics -------------------------------------------------------------------------


@pytest.mark.slow
def test_figure_2_10_equal_torques_accelerate_uniformly(runs):
    # Thesis §2.4 corrected: 4 M φ̇ = d/dt(½ m_eff ẋ²), φ̇ = ẋ/R → x = 2 M t² / (R m_eff).
    c = runs["2.4-dynamics-figure-2.10.toml"][2]
    t = c["t_s"]
    x = 2 * 1e-4 * t**2 / (R * _m_eff())
    assert x[-1] == pytest.approx(2.173913043478261, rel=10 * FLOAT64)
    np.testing.assert_allclose(c["x_m"], x, rtol=INTEGRATED, atol=INTEGRATED * x[-1])
    assert np.max(np.abs(c["psi_rad"])) <= INTEGRATED


@pytest.mark.slow
def test_off_centre_robot_keeps_the_power_balance(runs):
    # Lagrange with ideal (workless) constraints: T(t) − T(0) = ∫ Σ M_i φ̇_i dt. ERRATA D11:
    # the printed equations break this by orders of magnitude on this robot.
    c = runs["2.4-dynamics-off-centre.toml"][2]
    gained = c["kinetic_energy_J"] - c["kinetic_energy_J"][0]
    scale = max(np.max(np.abs(gained)), np.max(np.abs(c["input_work_J"])))
    assert scale > 1.0  # the torques do work of order joules: the balance is not trivial
    np.testing.assert_allclose(gained, c["input_work_J"], rtol=0, atol=INTEGRATED * scale)
    assert np.ptp(c["psi_rad"]) > 1.0  # it turns: the m_w couplings of D2–D4 are exercised


@pytest.mark.slow
def test_voltage_step_approaches_the_motor_speed_exponentially(runs):
    # Straight run, M = C_u U − C_v φ̇, φ̇ = v/R: m_eff v̇ = (4/R)(C_u U − C_v v/R), so
    # v = v∞ (1 − e^(−t/τ)), v∞ = C_u U R / C_v, τ = R² m_eff / (4 C_v).
    c = runs["2.4-dynamics-voltages.toml"][2]
    t, U = c["t_s"], 3.0
    v_inf, tau = C_U * U * R / C_V, R**2 * _m_eff() / (4 * C_V)
    # 411.87 rad/s at the wheel (the tutorial's 411.9), quoted to 5 digits
    assert v_inf == pytest.approx(4.1187, abs=HALF_LAST_DIGIT * 1e-4)
    v = v_inf * (1 - np.exp(-t / tau))
    np.testing.assert_allclose(c["xdot_m_s"], v, rtol=INTEGRATED, atol=INTEGRATED * v_inf)
    np.testing.assert_allclose(c["U1_V"], U, rtol=0)


# -- §2.5: energy-optimal torques and voltages ------------------------------------------------


@pytest.mark.slow
def test_figure_2_12_torques_are_the_closed_form_minimum(runs):
    # ERRATA S6 with ψ ≡ 0 (C = 0): M1 = M4 = B/2, M2 = M3 = A/2 with A = (R/2) m_eff (ẍ + ÿ)
    # and B = (R/2) m_eff (ẍ − ÿ); ẍ = −4 cos 2t, ÿ = −sin t.
    c = runs["2.5-energy-optimal-torques.toml"][2]
    t = c["t_s"]
    xdd, ydd = -4 * np.cos(2 * t), -np.sin(t)
    k = R * _m_eff() / 4
    scale = k * 5
    for i, m in {1: xdd - ydd, 2: xdd + ydd, 3: xdd + ydd, 4: xdd - ydd}.items():
        np.testing.assert_allclose(c[f"M{i}_Nm"], k * m, rtol=0, atol=EXACT * scale)


@pytest.mark.slow
def test_figure_2_14_voltages_are_torques_plus_back_emf(runs):
    # ERRATA S9: for identical motors argmin Σ U² = (argmin Σ M² + C_v φ̇)/C_u, so where the
    # motors' 6 V do not bind, the torques are those of Fig 2.12's closed form. Where no
    # allocation meets 6 V the least-violating one is written and the sample is marked.
    _, _, c, side = runs["2.5-energy-optimal-voltages.toml"]
    t = c["t_s"]
    feasible = c["feasible"] > 0
    assert 0 < feasible.sum() < feasible.size  # the direct-drive DCX 16 S cannot do all of it
    assert side["feasibility"]["infeasible_samples"] == feasible.size - feasible.sum()
    U = np.column_stack([c[f"U{i}_V"] for i in range(1, 5)])
    M = np.column_stack([c[f"M{i}_Nm"] for i in range(1, 5)])
    rates = np.column_stack([c[f"phidot{i}_rad_s"] for i in range(1, 5)])
    np.testing.assert_allclose(U, (M + C_V * rates) / C_U, rtol=0, atol=EXACT * 1e3)
    assert np.max(np.abs(U[feasible])) <= U_N * (1 + EXACT)
    assert np.all(np.max(np.abs(U[~feasible]), axis=1) > U_N)
    free = np.max(np.abs(U), axis=1) < U_N * (1 - 1e-6)  # the limit is not active here
    assert free.sum() > free.size / 2
    xdd, ydd = -4 * np.cos(2 * t), -np.sin(t)
    k = R * _m_eff() / 4
    closed = k * np.column_stack([xdd - ydd, xdd + ydd, xdd + ydd, xdd - ydd])
    np.testing.assert_allclose(M[free], closed[free], rtol=0, atol=EXACT * k * 5)


# -- §2.6: the robot and the trailer -----------------------------------------------------------


@pytest.mark.slow
def test_scenario_1_stops_where_the_rod_lies_along_the_axle_tr3(runs):
    # ERRATA TR3: det of the solved block = −l p cos(β − θ); the run stops at t*.
    _, _, c, side = runs["2.6-trailer-scenario-1-singular.toml"]
    t_star = side["scenario_file"]["stopped_at_singular"]["t_s"]
    assert t_star == pytest.approx(TR3_T_STAR, abs=TR3_DIGITS)
    assert c["t_s"][-1] == pytest.approx(TR3_T_STAR - 1e-6, abs=TR3_DIGITS)
    assert abs(math.cos(c["beta_rad"][-1] - c["theta_rad"][-1])) < NEAR_SINGULAR
    gamma_end = c["beta_rad"][-1] - c["theta_rad"][-1]
    assert gamma_end == pytest.approx(-math.pi / 2, abs=NEAR_SINGULAR)  # on the −90° branch
    x = R * c["t_s"] ** 2 / 4  # the robot still drives straight ahead
    np.testing.assert_allclose(c["x_m"], x, rtol=INTEGRATED, atol=INTEGRATED * x[-1])


@pytest.mark.slow
def test_figure_2_16_the_towed_trailer_swings_in_tr4(runs):
    # Scenario 2 (fixed joint), the robot straight ahead: dθ/dx = −sin θ / l, so
    # tan(θ/2) = tan(θ0/2) e^(−x/l) (ERRATA TR4: the printed +l row gives e^(+x/l)).
    c = runs["2.6-trailer-scenario-2-figure-2.16.toml"][2]
    x = R * c["t_s"] ** 2 / 4
    np.testing.assert_allclose(c["x_m"], x, rtol=INTEGRATED, atol=INTEGRATED * x[-1])
    theta = 2 * np.arctan(math.tan(0.25) * np.exp(-c["x_m"] / ROD))
    np.testing.assert_allclose(c["theta_rad"], theta, rtol=INTEGRATED, atol=INTEGRATED)
    # ERRATA TR4: "the correct θ decays to 0.221 rad" (printed +l: 1.06)
    assert c["theta_rad"][-1] == pytest.approx(0.221, abs=HALF_LAST_DIGIT * 1e-3)


@pytest.mark.slow
def test_scenario_3_the_mecanum_trailer_crabs_along(runs):
    # Trailer wheel rates of a rigid translation (TR6 with β̇ = θ̇ = 0): θ and β stay put and
    # T = G − l e1(β) = (x_G − l, 0).
    c = runs["2.6-trailer-scenario-3.toml"][2]
    np.testing.assert_allclose(c["theta_rad"], 0.5, rtol=0, atol=INTEGRATED)
    np.testing.assert_allclose(c["beta_rad"], 0.0, rtol=0, atol=INTEGRATED)
    np.testing.assert_allclose(c["xT_m"], c["x_m"] - ROD, rtol=0, atol=INTEGRATED)
    np.testing.assert_allclose(c["yT_m"], 0.0, rtol=0, atol=INTEGRATED)


@pytest.mark.slow
def test_figure_2_21_wheel_4_is_the_robots_own(runs):
    # Figs 2.19–2.21: the robot's wheels keep K8 whatever the trailer does.
    c = runs["2.6-trailer-scenario-4-figure-2.19.toml"][2]
    r4 = c["phidot1_rad_s"] + c["phidot2_rad_s"] - c["phidot3_rad_s"]
    np.testing.assert_allclose(c["phidot4_rad_s"], r4, rtol=0, atol=INTEGRATED * 5)
    np.testing.assert_allclose(c["phidot6_rad_s"], 0.05 * c["t_s"], rtol=0, atol=EXACT)


@pytest.mark.slow
def test_towing_balances_energy_with_the_bearing_losses(runs):
    # T − T0 = W − D: the robot's work on the system less the bearings' dissipation.
    c = runs["2.6-towing.toml"][2]
    gained = c["kinetic_energy_J"] - c["kinetic_energy_J"][0]
    net = c["input_work_J"] - c["dissipated_energy_J"]
    scale = max(np.max(np.abs(gained)), np.max(np.abs(c["input_work_J"])))
    assert np.all(np.diff(c["dissipated_energy_J"]) >= 0) and c["dissipated_energy_J"][-1] > 0
    np.testing.assert_allclose(gained, net, rtol=0, atol=INTEGRATED * scale)
    # The robot follows its prescribed circle (radius 0.5 m) exactly.
    np.testing.assert_allclose(np.hypot(c["x_m"], c["y_m"]), 0.5, rtol=EXACT)
