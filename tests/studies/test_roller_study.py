"""The roller-angle study of thesis §2.3 (Table 2.1): replay, impossibility, fits, rates.

Oracles: the x(10)/y(10) values below come from an independent re-derivation of the
printed rows (ERRATA.md R2), rounded to 0.01 mm; the closed forms are derived in the
docstrings of :mod:`mecanum.studies.roller_angle` from the rows of J_B and re-derived
here by hand.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from mecanum.errors import ConfigError, DomainError
from mecanum.frames import world_to_body
from mecanum.geometry import mecanum_robot, preset
from mecanum.kinematics import KinematicModel
from mecanum.simulate import simulate_forward
from mecanum.studies.roller_angle import (
    DEFAULT_DELTAS_DEG,
    PRINTED_TABLE_2_1,
    default_trajectory,
    fit_line_inputs,
    format_table,
    line_error_integral,
    ramp_pose,
    ramp_twist_closed_form,
    ramp_twist_coefficients,
    replay_printed_rows,
    required_rates,
    roller_study,
    straight_line_angle,
    straight_line_inputs,
    study_robot,
)
from mecanum.trajectory import circle

#: Oracle values are rounded to 0.01 mm (±0.005 mm); the integrator (DOP853, rtol 1e-12)
#: adds < 1e-9 mm. 0.006 mm covers the rounding with margin and nothing else.
REPLAY_TOL = 0.006e-3  # m
#: Linear algebra and closed forms evaluated in float64.
EXACT = dict(rtol=1e-12, atol=1e-15)
#: Simulated against closed-form positions: DOP853 at rtol 1e-12 on paths ≤ 0.64 m.
INTEGRATED = dict(rtol=1e-9, atol=1e-11)
L, D, R = 0.1, 0.05, 0.01

# Thesis Table 2.1 as printed (§2.3): δ [deg], a2, a3, x(10) = y(10) [mm].
THESIS_TABLE = [
    (10, 0.2, 1.05, 49.97),
    (20, 0.285, 0.705, 71.1),
    (30, 0.31, 0.488, 77.41),
    (45, 0.5, 0.5, 124.73),
    (50, 0.527, 0.473, 131.42),
    (60, 0.559, 0.431, 139.31),
    (70, 0.5783, 0.4227, 144.02),
    (80, 0.5603, 0.4397, 139.43),
]
# Independent re-derivation of the printed rows through the model: x(10), y(10) [mm].
REPLAY_ORACLE = {
    10: (56.91, 36.85),
    20: (80.30, 51.62),
    30: (83.99, 62.27),
    45: (125.00, 125.00),
    50: (124.43, 147.32),
    60: (110.19, 204.50),
    70: (75.47, 312.63),
    80: (-1.19, 633.68),
}


@pytest.fixture(scope="module")
def replay():
    return replay_printed_rows()


@pytest.fixture(scope="module")
def study():
    return roller_study()


def _ramps(a2, a3):
    return [lambda t: 0.0 * t, lambda t: a2 * t, lambda t: a3 * t]


# -- the printed table and its replay ------------------------------------------------------


def test_printed_table_is_the_thesis_table():
    got = [(r.delta_deg, r.a2, r.a3, r.x_end * 1e3) for r in PRINTED_TABLE_2_1]
    np.testing.assert_allclose(got, THESIS_TABLE, rtol=1e-12)


@pytest.mark.parametrize("index", range(len(THESIS_TABLE)))
def test_replay_matches_the_independent_rederivation(replay, index):
    delta = THESIS_TABLE[index][0]
    x_mm, y_mm = REPLAY_ORACLE[delta]
    assert replay.delta_deg[index] == delta
    assert abs(replay.x_end[index] - x_mm * 1e-3) <= REPLAY_TOL
    assert abs(replay.y_end[index] - y_mm * 1e-3) <= REPLAY_TOL


def test_replay_misses_the_line_by_20_to_635_mm(replay):
    off = replay.delta_deg != 45
    assert 20e-3 < replay.max_abs_x_minus_y[off].min() < 21e-3
    assert 634e-3 < replay.max_abs_x_minus_y[off].max() < 635e-3
    assert replay.max_abs_x_minus_y[~off].max() < 1e-12
    # The 45° row is exactly 125 mm; the printed 124.73 mm is 0.2 % short (ERRATA R5).
    assert replay.x_end[~off][0] == pytest.approx(0.125, rel=1e-12)


def test_printed_x_is_the_body_frame_forward_distance(replay):
    # ERRATA R3: printed x(10) ≈ R a2 t²/4 = 250·a2 mm for every row (ratios to 4 decimals).
    np.testing.assert_allclose(replay.body_forward, 0.25 * replay.a2, **EXACT)
    ratios = [0.9994, 0.9979, 0.9988, 0.9978, 0.9975, 0.9969, 0.9962, 0.9954]
    np.testing.assert_allclose(replay.printed_over_body_forward, ratios, atol=5e-5)


def test_replay_equals_the_closed_form_pose(replay):
    assert replay.closed_form_deviation.max() < 1e-11
    for run, delta, a2, a3 in zip(replay.runs, replay.delta_deg, replay.a2, replay.a3, strict=True):
        exact = ramp_pose(study_robot(delta), a2, a3, run.t)
        np.testing.assert_allclose(run.pose, exact, **INTEGRATED)


def test_phidot4_is_a2_minus_a3_times_t(replay):
    # Thesis §2.3: "45° does not require wheel 4 to move"; the model: φ̇4 = (a2 − a3) t.
    np.testing.assert_allclose(replay.phidot4_slope, replay.a2 - replay.a3, **EXACT)
    for run, a2, a3 in zip(replay.runs, replay.a2, replay.a3, strict=True):
        np.testing.assert_allclose(run.wheel_rates[:, 3], (a2 - a3) * run.t, rtol=0, atol=1e-13)
    i45 = list(replay.delta_deg).index(45.0)
    assert np.abs(replay.runs[i45].wheel_angles[:, 3]).max() < 1e-12


@pytest.mark.parametrize("delta", [12.5, 33.0, 45.0, 61.0, 85.0])
def test_phidot4_slope_for_any_inputs(delta):
    rng = np.random.default_rng(7)
    a2, a3 = rng.uniform(-1, 1, size=(2, 5))
    J = KinematicModel.of(study_robot(delta)).jacobian
    slope4 = ramp_twist_coefficients(study_robot(delta), a2, a3) @ J[3]
    np.testing.assert_allclose(slope4, a2 - a3, **EXACT)


# -- the closed form behind the impossibility ---------------------------------------------


@pytest.mark.parametrize("delta", [10.0, 30.0, 45.0, 60.0, 80.0])
def test_jacobian_rows_are_the_hand_derived_ones(delta):
    # J_B,i = (1/(R sin δ_i)) [sin δ_i, −cos δ_i, −x_i cos δ_i − y_i sin δ_i] with headings 0:
    # rows (1/R)(1, −q, −κ), (1, q, κ), (1, q, −κ), (1, −q, κ); q = cot δ, κ = l q + d.
    q = 1 / math.tan(math.radians(delta))
    k = L * q + D
    expected = np.array([[1, -q, -k], [1, q, k], [1, q, -k], [1, -q, k]]) / R
    np.testing.assert_allclose(KinematicModel.of(study_robot(delta)).jacobian, expected, **EXACT)


@pytest.mark.parametrize("delta", [10.0, 20.0, 30.0, 45.0, 50.0, 60.0, 70.0, 80.0])
def test_closed_form_twist_equals_the_model(delta):
    # ERRATA R1: ν = t (R a2/2, R tan δ a3/2, R sin δ (a2 − a3)/(2k)), k = l cos δ + d sin δ.
    a2, a3 = 0.37, 0.81
    d = math.radians(delta)
    k = L * math.cos(d) + D * math.sin(d)
    by_hand = np.array(
        [R * a2 / 2, R * math.tan(d) * a3 / 2, R * math.sin(d) * (a2 - a3) / (2 * k)]
    )
    robot = study_robot(delta)
    np.testing.assert_allclose(ramp_twist_coefficients(robot, a2, a3), by_hand, **EXACT)
    np.testing.assert_allclose(ramp_twist_closed_form(delta, a2, a3, 1.0), by_hand, **EXACT)
    run = simulate_forward(robot, _ramps(a2, a3), known=(0, 1, 2), t_end=10.0, dt=0.5)
    twist = world_to_body(run.velocity_world, run.pose[:, 2])
    np.testing.assert_allclose(twist, np.outer(run.t, by_hand), rtol=1e-12, atol=1e-17)
    np.testing.assert_allclose(run.pose[:, 2], by_hand[2] * run.t**2 / 2, rtol=1e-9, atol=1e-14)


def test_closed_form_twist_broadcasts():
    deltas = np.array([10.0, 45.0, 80.0])
    t = np.array([[1.0], [2.0]])
    nu = ramp_twist_closed_form(deltas, 0.3, 0.6, t)
    assert nu.shape == (2, 3, 3)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(
                nu[i, j], ramp_twist_closed_form(deltas[j], 0.3, 0.6, t[i, 0]), **EXACT
            )


@pytest.mark.parametrize("delta", [10.0, 30.0, 50.0, 80.0])
def test_equal_inputs_travel_at_delta_not_45(delta):
    # a2 = a3 keeps ψ ≡ 0, and then the direction of travel is δ: x = y fails for δ ≠ 45°.
    run = simulate_forward(
        study_robot(delta), _ramps(0.5, 0.5), known=(0, 1, 2), t_end=10.0, dt=0.1
    )
    assert np.abs(run.pose[:, 2]).max() < 1e-12  # round-off of P (1e-16) times t²/2 = 50 s²
    x, y = run.pose[-1, :2]
    assert math.atan2(y, x) == pytest.approx(math.radians(delta), rel=1e-12)
    assert straight_line_angle(delta) == pytest.approx(math.radians(delta), rel=1e-12)
    assert straight_line_inputs(delta) == pytest.approx((0.5, 0.5), rel=1e-12)
    assert np.abs(run.pose[:, 0] - run.pose[:, 1]).max() > 1e-3


@pytest.mark.parametrize("delta", [20.0, 70.0])
def test_unequal_inputs_turn_the_robot(delta):
    # a2 ≠ a3: ψ = R sin δ (a2 − a3) t²/(4k) ≠ 0, so the world direction of travel rotates
    # by exactly the change of ψ: no straight line at all.
    a2, a3 = 0.6, 0.4
    d = math.radians(delta)
    k = L * math.cos(d) + D * math.sin(d)
    run = simulate_forward(study_robot(delta), _ramps(a2, a3), known=(0, 1, 2), t_end=10.0, dt=0.5)
    psi_exact = R * math.sin(d) * (a2 - a3) * run.t**2 / (4 * k)
    np.testing.assert_allclose(run.pose[:, 2], psi_exact, rtol=1e-9, atol=1e-15)
    heading = np.arctan2(run.velocity_world[1:, 1], run.velocity_world[1:, 0])
    np.testing.assert_allclose(np.diff(heading), np.diff(psi_exact[1:]), rtol=1e-9, atol=1e-12)


def test_straight_line_inputs_of_an_irregular_robot_keep_the_heading():
    # Rows 2 − 3 of J_B isolate ω: ω ∝ R2 φ̇2 − R3 φ̇3 for any rectangle, so a2/a3 = R3/R2.
    rect = mecanum_robot(l1=0.12, l2=0.08, d1=0.06, d2=0.04, radius=0.02)
    wheels = list(rect.wheels)
    wheels[2] = dataclasses.replace(wheels[2], radius=0.03)
    base = dataclasses.replace(rect, wheels=tuple(wheels))
    a2, a3 = straight_line_inputs(30.0, robot_base=base)
    assert (a2, a3) == pytest.approx((0.6, 0.4), rel=1e-12)
    robot = study_robot(30.0, base)
    run = simulate_forward(robot, _ramps(a2, a3), known=(0, 1, 2), t_end=10.0, dt=1.0)
    assert np.abs(run.pose[:, 2]).max() < 1e-12
    angle = straight_line_angle(30.0, robot_base=base)
    assert math.atan2(run.pose[-1, 1], run.pose[-1, 0]) == pytest.approx(angle, rel=1e-12)
    assert straight_line_inputs(30.0, robot_base=rect) == pytest.approx((0.5, 0.5), rel=1e-12)


# -- least-squares and initial-tangent inputs ---------------------------------------------


def test_line_error_integral_matches_adaptive_quadrature():
    for delta, a2, a3 in [(10.0, 0.2, 1.05), (80.0, 0.5603, 0.4397), (60.0, 0.9, 0.1)]:
        robot = study_robot(delta)

        def e2(t, robot=robot, a2=a2, a3=a3):
            x, y, _ = ramp_pose(robot, a2, a3, t)
            return (x - y) ** 2

        ref, _ = quad(e2, 0.0, 10.0, epsabs=0, epsrel=1e-13, limit=200)
        assert line_error_integral(robot, a2, a3) == pytest.approx(ref, rel=1e-12)


def test_line_error_integral_matches_the_simulation(replay):
    from scipy.integrate import simpson

    for run, delta, a2, a3 in zip(replay.runs, replay.delta_deg, replay.a2, replay.a3, strict=True):
        e = run.pose[:, 0] - run.pose[:, 1]
        sampled = simpson(e * e, x=run.t)
        expected = line_error_integral(study_robot(delta), a2, a3)
        # Simpson on dt = 0.01 s of a smooth integrand: error O(dt⁴) relative.
        assert sampled == pytest.approx(expected, rel=1e-8, abs=1e-18)


def test_fit_beats_the_printed_pairs():
    fits = fit_line_inputs([r.delta_deg for r in PRINTED_TABLE_2_1])
    for i, row in enumerate(PRINTED_TABLE_2_1):
        robot = study_robot(row.delta_deg)
        best = line_error_integral(robot, fits.a2[i], fits.a3[i])
        s = row.a2 + row.a3
        assert best <= line_error_integral(robot, row.a2 / s, row.a3 / s) * (1 + 1e-12)
        if abs(s - 1) < 0.011:  # the rows normalised as a2 + a3 ≈ 1 (ERRATA R4)
            assert best < line_error_integral(robot, row.a2, row.a3) or row.delta_deg == 45.0
        assert best <= line_error_integral(robot, fits.a2_tangent[i], fits.a3_tangent[i])


def test_fit_is_a_minimum_and_exact_only_at_45():
    fits = fit_line_inputs(DEFAULT_DELTAS_DEG)
    for i, delta in enumerate(fits.delta_deg):
        robot = study_robot(delta)
        a2 = fits.a2[i]
        c0 = line_error_integral(robot, a2, 1 - a2)
        for da in (-1e-4, 1e-4):
            if 0 <= a2 + da <= 1:
                assert line_error_integral(robot, a2 + da, 1 - a2 - da) >= c0
        if delta == 45.0:
            assert fits.a2[i] == pytest.approx(0.5, abs=1e-9)
            assert fits.rms[i] < 1e-12
        else:
            assert fits.rms[i] > 0.5e-3  # at least 0.5 mm RMS from the line
    np.testing.assert_allclose(fits.a2 + fits.a3, 1.0, **EXACT)
    assert list(fits.delta_deg[fits.at_bound]) == [75.0, 80.0]
    np.testing.assert_array_equal(fits.a2[fits.at_bound], 1.0)


def test_tangent_inputs_have_ratio_tan_delta():
    fits = fit_line_inputs([10.0, 30.0, 45.0, 70.0])
    np.testing.assert_allclose(
        fits.a2_tangent / fits.a3_tangent, np.tan(np.radians(fits.delta_deg)), **EXACT
    )
    np.testing.assert_allclose(fits.a2_tangent + fits.a3_tangent, 1.0, **EXACT)


# -- the rates each roller angle needs -----------------------------------------------------


def test_required_rates_at_45_equal_the_hand_computation():
    # x = y = 0.00125 t², ψ = 0: v = ẋ = ẏ = 0.0025 t. J_B (45°) = (1/R)[1, ∓1, ∓0.15], so
    # φ̇ = (v − v, v + v, v + v, v − v)/R = (0, 0.5 t, 0.5 t, 0).
    res = required_rates([45.0])
    run = res.runs[0]
    np.testing.assert_allclose(
        run.wheel_rates, np.outer(run.t, [0, 0.5, 0.5, 0]), rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose(res.peak[0], [0, 5, 5, 0], rtol=1e-12, atol=1e-14)
    rms_23 = math.sqrt(0.25 * 1000 / 3 / 10)  # sqrt(1/T ∫ (0.5 t)² dt) = 5/√3
    # Simpson's rule is exact for the quadratic integrands here.
    np.testing.assert_allclose(res.rms[0], [0, rms_23, rms_23, 0], rtol=1e-12, atol=1e-14)
    assert res.rms_overall[0] == pytest.approx(5 / math.sqrt(6), rel=1e-12)
    assert res.travel[0] == pytest.approx(50.0, rel=1e-12)  # 2 ∫₀¹⁰ 0.5 t dt
    np.testing.assert_allclose(run.wheel_angles[-1], [0, 25, 25, 0], rtol=1e-12, atol=1e-12)


def test_required_rates_follow_the_closed_form_for_every_delta(study):
    # Diagonal at speed v: φ̇1 = φ̇4 = v(1 − cot δ)/R, φ̇2 = φ̇3 = v(1 + cot δ)/R.
    rt = study.rates
    np.testing.assert_array_equal(rt.delta_deg, DEFAULT_DELTAS_DEG)
    for run, delta in zip(rt.runs, rt.delta_deg, strict=True):
        q = 1 / math.tan(math.radians(delta))
        v = 0.0025 * run.t
        expected = np.column_stack([v * (1 - q), v * (1 + q), v * (1 + q), v * (1 - q)]) / R
        np.testing.assert_allclose(run.wheel_rates, expected, rtol=1e-12, atol=1e-13)
    d = np.radians(rt.delta_deg)
    np.testing.assert_allclose(rt.rms_overall * np.sin(d), 2.5 / math.sqrt(3), rtol=1e-12)
    np.testing.assert_allclose(rt.travel, 50 * np.maximum(1, 1 / np.tan(d)), rtol=1e-12)
    np.testing.assert_allclose(rt.peak_overall, 5 * (1 + 1 / np.tan(d)) / 2, rtol=1e-12)
    assert np.all(np.diff(rt.peak_overall) < 0)


def test_required_rates_for_a_user_trajectory_and_robot():
    base = preset("nexus100")
    traj = circle(0.5, 20.0, heading="tangent")
    res = required_rates([30.0, 60.0], robot_base=base, trajectory=traj, t_end=5.0, dt=0.05)
    for i, delta in enumerate([30.0, 60.0]):
        robot = study_robot(delta, base)
        t = res.runs[i].t
        rates = KinematicModel.of(robot).inverse_world(traj.velocity(t), traj.pose(t)[:, 2])
        np.testing.assert_allclose(res.peak[i], np.abs(rates).max(axis=0), **EXACT)
    assert "cos" in res.trajectory


def test_default_trajectory_is_the_45_degree_row():
    # At 45° the Table 2.1 inputs a2 = a3 = 0.5 drive exactly the default trajectory.
    t = np.linspace(0, 10, 11)
    np.testing.assert_allclose(
        default_trajectory().pose(t)[:, :2],
        ramp_pose(study_robot(45.0), 0.5, 0.5, t)[:, :2],
        **EXACT,
    )


# -- the bundle ----------------------------------------------------------------------------


def test_roller_study_columns_rows_and_table(study):
    cols = study.columns()
    n = len(DEFAULT_DELTAS_DEG)
    for name in [
        "delta_deg",
        "peak_phidot_rad_s",
        "rms_phidot_rad_s",
        "wheel_travel_rad",
        "peak_phidot1_rad_s",
        "rms_phidot4_rad_s",
        "lsq_a2_rad_s2",
        "lsq_rms_x_minus_y_m",
        "tangent_a3_rad_s2",
        "straight_line_angle_deg",
    ]:
        assert name in cols and len(cols[name]) == n
    np.testing.assert_allclose(cols["straight_line_angle_deg"], DEFAULT_DELTAS_DEG, **EXACT)
    rows = study.rows()
    assert len(rows) == n and rows[0].keys() == cols.keys()
    assert rows[7]["delta_deg"] == 45.0 and rows[7]["peak_phidot_rad_s"] == pytest.approx(5.0)
    replay_cols = study.replay.columns()
    assert {"x_end_m", "y_end_m", "printed_x_end_m", "max_abs_x_minus_y_m"} <= replay_cols.keys()
    text = format_table(study)
    for needle in ["49.97", "56.91", "36.85", "633.68", "-1.19", "124.73", "125.00", "0.9954"]:
        assert needle in text


def test_results_are_read_only(study):
    with pytest.raises(ValueError):
        study.rates.peak[0, 0] = 1.0
    with pytest.raises(ValueError):
        study.replay.x_end[0] = 1.0


@pytest.mark.parametrize("bad", [0.0, 90.0, -10.0, float("nan"), 120.0])
def test_roller_angles_outside_0_90_are_refused(bad):
    with pytest.raises(DomainError, match="strictly between 0 and 90"):
        fit_line_inputs([30.0, bad])
    with pytest.raises(DomainError):
        study_robot(bad)


def test_a_base_without_four_wheels_is_refused():
    with pytest.raises(ConfigError, match="four wheels"):
        study_robot(30.0, preset("kiwi"))


def test_study_robot_keeps_the_base_geometry():
    base = preset("nexus100")
    robot = study_robot(25.0, base)
    assert [math.degrees(w.roller_angle) for w in robot.wheels] == pytest.approx(
        [25.0, -25.0, -25.0, 25.0]
    )
    assert [(w.x, w.y, w.radius) for w in robot.wheels] == [
        (w.x, w.y, w.radius) for w in base.wheels
    ]
    assert robot.body == base.body
