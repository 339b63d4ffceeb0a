"""Calibration (mecanum.verify.calibrate) recovers known parameters within their σ.

Independent facts: the true robots are built here, from the numbers of each case, without
the calibration's own parametrisation (radii replaced wheel by wheel, the strafe
efficiency as rollers with tan δ' = η tan δ, wheel positions placed directly); the
synthetic runs are exact SE(2) compositions plus seeded Gaussian noise of known σ. The
estimates must fall within K_SIGMA reported σ of those numbers, the reported σ must match
the actual scatter, and runs that cannot see a parameter must say so by name.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mecanum.errors import ConfigError, DataFormatError
from mecanum.geometry import mecanum_robot, preset
from mecanum.io.robot_file import load_robot, robot_to_toml
from mecanum.kinematics import wheel_jacobian
from mecanum.motor import MotorSpec
from mecanum.verify.calibrate import apply_parameters, calibrate, parameter_names, pose_noise
from mecanum.verify.compare import DriveFriction
from mecanum.verify.synthetic import synthetic_run, synthetic_voltage_run

#: 24 cases compare ~125 identified estimates and 288 Jacobian entries with the truth,
#: ~400 comparisons. For a Gaussian estimate P(|z| > 4) = 6.3e-5, so the whole family
#: passes with probability ~97 % if σ is right (the cases are seeded: it passes or fails
#: the same way every run), and a σ too small by 2 fails it.
K_SIGMA = 4.0
#: The mean of z² over all comparisons estimates (true error / reported σ)²: 1 when σ is
#: right. With ~125 z (correlated in groups: the radii of one run share the ground truth's
#: noise) its own scatter is ~0.25; a factor 1.5 in σ (z² mean outside [0.44, 2.25]) is
#: well outside that.
SIGMA_FACTOR = 1.5
#: Noise-free runs: the fit reaches the truth to the solver's tolerance (xtol 1e-15 on the
#: scaled parameters) and round-off of the window sums: 1e-9 relative.
EXACT_REL = 1e-9

NOISE = {  # (encoder σ [rad], position σ [m], heading σ [rad])
    "low": (5e-4, 5e-4, 1e-3),
    "medium": (1e-3, 1e-3, 2e-3),
    "high": (2e-3, 2e-3, 4e-3),
}


def _asymmetric():
    return mecanum_robot(l1=0.12, l2=0.08, d1=0.065, d2=0.045, radius=0.03, name="asymmetric")


LAYOUTS = {
    "thesis": lambda: preset("thesis"),
    "nexus100": lambda: preset("nexus100"),
    "asymmetric": _asymmetric,
    "x-drive": lambda: preset("x-drive"),
    "kiwi": lambda: preset("kiwi"),
}


def _true_robot(nominal, radii, eta, places, deltas):
    """The robot the synthetic run is made with, built directly from the case's numbers."""
    wheels = []
    for w, r, (x, y), dd in zip(nominal.wheels, radii, places, deltas, strict=True):
        delta = w.roller_angle + dd
        delta = math.atan2(eta * math.sin(delta), math.cos(delta))  # tan δ' = η tan δ
        wheels.append(dataclasses.replace(w, radius=r, x=x, y=y, roller_angle=delta))
    return dataclasses.replace(nominal, wheels=tuple(wheels))


def _case(seed: int):
    rng = np.random.default_rng(1000 + seed)
    layout = list(LAYOUTS)[seed % len(LAYOUTS)]
    nominal = LAYOUTS[layout]()
    excitation = ("mixed", "figure_eight")[(seed // len(LAYOUTS)) % 2]
    noise = list(NOISE)[seed % 3]
    mecanum = layout in ("thesis", "nexus100", "asymmetric")
    per_wheel_rollers = mecanum and seed % 4 == 3
    radii = [w.radius * (1 + rng.uniform(-0.04, 0.04)) for w in nominal.wheels]
    eta = rng.uniform(0.8, 0.98) if mecanum and not per_wheel_rollers else 1.0
    deltas = (
        np.radians(rng.uniform(-3, 3, nominal.n_wheels))
        if per_wheel_rollers
        else np.zeros(nominal.n_wheels)
    )
    truth = {f"radius_{i + 1}": r for i, r in enumerate(radii)}
    if mecanum:
        w = nominal.wheels
        lv = {"l1": w[0].x, "l2": -w[2].x, "d1": w[0].y, "d2": -w[1].y}
        lv = {k: v * (1 + rng.uniform(-0.05, 0.05)) for k, v in lv.items()}
        places = [
            (lv["l1"], lv["d1"]),
            (lv["l1"], -lv["d2"]),
            (-lv["l2"], lv["d1"]),
            (-lv["l2"], -lv["d2"]),
        ]
        truth.update(lv)
    else:
        s = 1 + rng.uniform(-0.05, 0.05)
        places = [(w.x * s, w.y * s) for w in nominal.wheels]
        truth["lever_scale"] = s
    if per_wheel_rollers:
        params = ["radius", "roller_angle", "lever_arms"]
        truth.update(
            {
                f"roller_angle_{i + 1}": w.roller_angle + d
                for i, (w, d) in enumerate(zip(nominal.wheels, deltas, strict=True))
            }
        )
    else:
        params = None
        if mecanum:
            truth["strafe_efficiency"] = eta
    true = _true_robot(nominal, radii, eta, places, deltas)
    scale = nominal.wheels[0].radius / 0.01  # noise and speed scale with the robot
    enc, pos, head = NOISE[noise]
    # Turning as fast as driving: ω L = v, L the RMS distance of the wheels from G.
    length = math.sqrt(np.mean([w.x**2 + w.y**2 for w in nominal.wheels]))
    run = synthetic_run(
        true,
        excitation=excitation,
        duration=20.0,
        dt=0.01,
        speed=0.2 * scale,
        yaw_rate=0.2 * scale / length,
        encoder_noise=enc,
        position_noise=pos * scale,
        heading_noise=head,
        seed=seed,
    )
    return nominal, true, truth, params, run


def _jacobian_sigma(cal) -> np.ndarray:
    """σ of every entry of the calibrated J_B, propagated from the covariance."""
    names = list(cal.values)
    x = np.array([cal.values[p] for p in names])
    held = np.isnan(np.diag(cal.covariance))
    cov = np.where(np.isnan(cal.covariance), 0.0, cal.covariance)
    grads = []
    for j, p in enumerate(names):
        h = 1e-7 * max(abs(x[j]), 1e-3)
        up, dn = dict(cal.values), dict(cal.values)
        up[p], dn[p] = x[j] + h, x[j] - h
        g = (
            wheel_jacobian(apply_parameters(cal.nominal, up))
            - wheel_jacobian(apply_parameters(cal.nominal, dn))
        ) / (2 * h)
        grads.append(np.zeros_like(g) if held[j] else g)
    G = np.stack(grads, axis=-1)  # (n, 3, p)
    return np.sqrt(np.einsum("ikp,pq,ikq->ik", G, cov, G))


@pytest.mark.slow
def test_calibration_recovers_the_truth_within_sigma():
    z_all = []
    for seed in range(24):
        nominal, true, truth, params, run = _case(seed)
        cal = calibrate(nominal, run, parameters=params)
        for p, v in truth.items():
            # These runs excite everything: no parameter may be held at nominal.
            assert cal.status[p] in ("identified", "combination"), (seed, p, cal.warnings)
            if cal.status[p] != "identified":
                continue
            z = (cal.values[p] - v) / cal.sigma[p]
            assert abs(z) < K_SIGMA, (seed, p, cal.values[p], v, cal.sigma[p])
            z_all.append(z)
        # Parameters that enter only in combination are tested through the Jacobian
        # they give, which is identifiable entry by entry.
        dJ = wheel_jacobian(cal.robot) - wheel_jacobian(true)
        sJ = _jacobian_sigma(cal)
        ok = sJ > 1e-12 * np.abs(wheel_jacobian(true)).max()
        assert np.all(np.abs(dJ[ok]) < K_SIGMA * sJ[ok]), (seed, dJ, sJ)
        assert cal.after.position_rmse_m < cal.before.position_rmse_m, seed
    z_all = np.array(z_all)
    assert z_all.size > 100
    assert 1 / SIGMA_FACTOR**2 < np.mean(z_all**2) < SIGMA_FACTOR**2, np.mean(z_all**2)


@pytest.mark.slow
def test_sigma_matches_the_scatter_over_seeds():
    # One configuration, 24 noise draws: the sample standard deviation of the estimates
    # and the reported σ agree within SIGMA_FACTOR (the sample std of 24 draws scatters
    # by 1/√48 = 14 %, so a factor 1.5 is 3 of its own σ away).
    nominal = preset("thesis")
    true = _true_robot(
        nominal,
        [0.0098, 0.0101, 0.0100, 0.0099],
        0.9,
        [(w.x, w.y) for w in nominal.wheels],
        np.zeros(4),
    )
    est, sig = [], []
    for seed in range(24):
        run = synthetic_run(
            true,
            excitation="mixed",
            duration=12.0,
            dt=0.01,
            encoder_noise=1e-3,
            position_noise=1e-3,
            heading_noise=2e-3,
            seed=seed,
        )
        cal = calibrate(nominal, run, parameters=["radius", "strafe_efficiency"])
        est.append([cal.values[p] for p in cal.values])
        sig.append([cal.sigma[p] for p in cal.values])
    ratio = np.std(est, axis=0, ddof=1) / np.median(sig, axis=0)
    assert np.all((1 / SIGMA_FACTOR < ratio) & (ratio < SIGMA_FACTOR)), ratio


@pytest.mark.parametrize("layout", ["thesis", "asymmetric", "kiwi"])
def test_noise_free_run_recovers_the_identifiable_model_exactly(layout):
    nominal = LAYOUTS[layout]()
    radii = [w.radius * f for w, f in zip(nominal.wheels, (0.97, 1.02, 1.01, 0.99), strict=False)]
    eta = 0.9 if layout != "kiwi" else 1.0
    places = [
        (w.x * 1.03, w.y * 0.98) if layout != "kiwi" else (w.x * 1.03, w.y * 1.03)
        for w in nominal.wheels
    ]
    true = _true_robot(nominal, radii, eta, places, np.zeros(nominal.n_wheels))
    cal = calibrate(nominal, synthetic_run(true, excitation="mixed", duration=16.0))
    assert np.allclose(
        wheel_jacobian(cal.robot),
        wheel_jacobian(true),
        rtol=EXACT_REL,
        atol=EXACT_REL * np.abs(wheel_jacobian(true)).max(),
    )
    for i, r in enumerate(radii):
        assert cal.values[f"radius_{i + 1}"] == pytest.approx(r, rel=EXACT_REL)
    if layout != "kiwi":
        assert cal.strafe_efficiency == pytest.approx(eta, rel=EXACT_REL)
        assert {cal.status[p] for p in ("l1", "l2", "d1", "d2")} == {"combination"}
        assert any("l1, l2, d1, d2: appear only in combination" in w for w in cal.warnings)
    else:
        assert cal.values["lever_scale"] == pytest.approx(1.03, rel=EXACT_REL)
    assert cal.after.position_rmse_m < 1e-9


@pytest.mark.parametrize("noise", [0.0, 1.0])
def test_forward_run_warns_that_strafe_and_levers_are_not_excited(noise):
    nominal = preset("thesis")
    run = synthetic_run(
        nominal,
        excitation="forward",
        duration=10.0,
        encoder_noise=1e-3 * noise,
        position_noise=1e-3 * noise,
        heading_noise=2e-3 * noise,
        seed=4,
    )
    cal = calibrate(nominal, run)
    for p in ("strafe_efficiency", "l1", "l2", "d1", "d2"):
        assert cal.status[p] == "not excited"
        assert cal.values[p] == cal.nominal_values[p] and cal.sigma[p] is None
    text = "\n".join(cal.warnings)
    assert "strafe_efficiency: not excited by this run" in text and "sideways" in text
    assert "l1: not excited by this run" in text and "rotation" in text
    assert all(cal.status[f"radius_{i}"] == "identified" for i in range(1, 5))


def test_strafe_only_run_cannot_see_the_lever_arms():
    nominal = preset("nexus100")
    run = synthetic_run(
        nominal,
        excitation="strafe",
        duration=10.0,
        encoder_noise=1e-3,
        position_noise=5e-3,
        heading_noise=2e-3,
        seed=2,
        speed=1.0,
    )
    cal = calibrate(nominal, run, parameters=["strafe_efficiency", "lever_arms"])
    assert cal.status["strafe_efficiency"] == "identified"
    assert abs(cal.values["strafe_efficiency"] - 1.0) < K_SIGMA * cal.sigma["strafe_efficiency"]
    assert all(cal.status[p] == "not excited" for p in ("l1", "l2", "d1", "d2"))
    assert all("l1" not in w or "rotation" in w for w in cal.warnings)


def test_strafe_only_run_confounds_radii_and_strafe_efficiency():
    # A pure strafe turns wheel i at −cot δ_i vy / (η R_i): only the products η R_i are
    # seen. Noise-free, that is an exact combination; the calibration says so.
    nominal = preset("nexus100")
    true = apply_parameters(nominal, {"strafe_efficiency": 0.9})
    cal = calibrate(
        nominal,
        synthetic_run(true, excitation="strafe", duration=10.0, speed=1.0),
        parameters=["radius", "strafe_efficiency"],
    )
    assert {cal.status[p] for p in cal.values} == {"combination"}
    assert any(
        "radius_1, radius_2, radius_3, radius_4, strafe_efficiency: appear only in combination" in w
        for w in cal.warnings
    )


def test_strafe_efficiency_definition():
    # η is the ratio of achieved to model lateral speed: a pure strafe of the robot with η
    # applied, seen by the nominal model.
    nominal = preset("thesis")
    run = synthetic_run(
        apply_parameters(nominal, {"strafe_efficiency": 0.85}), excitation="strafe", duration=8.0
    )
    from mecanum.verify.compare import compare

    assert compare(nominal, run).segments["strafe"]["speed_ratio"] == pytest.approx(0.85, rel=1e-12)


def test_calibrated_robot_round_trips_through_the_robot_file(tmp_path):
    nominal = preset("thesis")
    true = _true_robot(
        nominal,
        [0.0097, 0.01, 0.0102, 0.01],
        0.9,
        [(w.x, w.y) for w in nominal.wheels],
        np.zeros(4),
    )
    cal = calibrate(nominal, synthetic_run(true, excitation="mixed", duration=8.0))
    path = tmp_path / "calibrated_robot.toml"
    path.write_text(robot_to_toml(cal.robot))
    back = load_robot(path)
    # Radii and positions are written as shortest round-trip floats (exact); roller
    # angles in degrees, at most one ulp off.
    assert [w.radius for w in back.wheels] == [w.radius for w in cal.robot.wheels]
    assert np.allclose(wheel_jacobian(back), wheel_jacobian(cal.robot), rtol=1e-15, atol=0)
    assert back.motor == cal.robot.motor and back.body == cal.robot.body


def _true_motor_robot():
    nominal = preset("nexus100")
    m = nominal.motor
    motor = MotorSpec.from_electrical(
        resistance=m.resistance * 1.2,
        torque_constant=m.torque_constant * 0.9,
        back_emf_constant=m.back_emf_constant * 0.95,
        nominal_voltage=m.nominal_voltage,
    )
    return nominal, dataclasses.replace(nominal, motor=motor)


@pytest.mark.slow
def test_motor_and_friction_from_voltages_and_currents():
    nominal, true = _true_motor_robot()
    friction = DriveFriction(coulomb=0.02, viscous=0.002)
    m = true.motor
    truth = {
        "armature_resistance_ohm": m.resistance,
        "back_emf_constant_V_s_rad": m.back_emf_constant,
        "torque_constant_Nm_A": m.torque_constant,
        "viscous_friction_Nm_s_rad": 0.002,
        "coulomb_friction_Nm": 0.02,
        "motor_gain_Nm_V": m.torque_constant / m.resistance,
        "motor_damping_Nm_s_rad": m.torque_constant * m.back_emf_constant / m.resistance + 0.002,
    }
    for seed in range(2):
        run = synthetic_voltage_run(
            true,
            amplitude=10.0,
            duration=8.0,
            dt=0.01,
            friction=friction,
            encoder_noise=1e-3,
            position_noise=1e-3,
            heading_noise=1e-3,
            current_noise=0.01,
            seed=seed,
        )
        cal = calibrate(nominal, run, parameters=["motor"])
        for k, v in truth.items():
            est, s = cal.motor.values[k], cal.motor.sigma[k]
            assert abs(est - v) < K_SIGMA * s, (seed, k, est, v, s)
        assert cal.robot.motor.resistance == pytest.approx(
            cal.motor.values["armature_resistance_ohm"], rel=1e-15
        )
        assert (
            cal.after.dynamic["wheel_rate_rmse_rad_s"]
            < 0.2 * cal.before.dynamic["wheel_rate_rmse_rad_s"]
        )
        assert not any("motor_damping" in w for w in cal.warnings)


@pytest.mark.slow
def test_motor_without_currents_reports_the_combination():
    nominal, true = _true_motor_robot()
    m = true.motor
    run = synthetic_voltage_run(
        true,
        amplitude=10.0,
        duration=8.0,
        dt=0.01,
        friction=DriveFriction(coulomb=0.02, viscous=0.002),
        encoder_noise=1e-3,
        position_noise=1e-3,
        heading_noise=1e-3,
        seed=7,
    )
    cal = calibrate(nominal, run, parameters=["motor"])
    a = m.torque_constant / m.resistance
    c = a * m.back_emf_constant + 0.002
    for k, v in (
        ("motor_gain_Nm_V", a),
        ("motor_damping_Nm_s_rad", c),
        ("coulomb_friction_Nm", 0.02),
    ):
        assert abs(cal.motor.values[k] - v) < K_SIGMA * cal.motor.sigma[k], k
    assert "armature_resistance_ohm" not in cal.motor.values
    assert any("appear only in combination" in w and "currents" in w for w in cal.warnings)
    # The ideal motor written to the file reproduces the identified gain and damping.
    rm = cal.robot.motor
    assert rm.torque_constant_per_volt == pytest.approx(
        cal.motor.values["motor_gain_Nm_V"], rel=1e-12
    )
    assert rm.speed_constant == pytest.approx(cal.motor.values["motor_damping_Nm_s_rad"], rel=1e-12)


def test_motor_needs_a_body_and_voltages():
    nominal = preset("thesis")
    run = synthetic_run(nominal, excitation="mixed", duration=4.0)
    with pytest.raises(DataFormatError, match="needs voltages"):
        calibrate(nominal, run, parameters=["motor"])
    bodyless = dataclasses.replace(preset("nexus100"), body=None)
    vrun = synthetic_voltage_run(preset("nexus100"), amplitude=6.0, duration=3.0, dt=0.01)
    cal = calibrate(bodyless, vrun, parameters=["radius", "motor"])
    assert cal.motor is None and any("no [body]" in w for w in cal.warnings)


def test_parameter_names():
    robot = preset("thesis")
    names, motor = parameter_names(robot, ["radius_2", "lever_arms", "motor"])
    assert names == ["radius_2", "l1", "l2", "d1", "d2"] and motor
    assert parameter_names(preset("kiwi"))[0] == ["radius_1", "radius_2", "radius_3", "lever_scale"]
    with pytest.raises(ConfigError, match=r"'wheel_size'.*known: groups radius"):
        parameter_names(robot, ["wheel_size"])


def test_pose_noise_estimate():
    # Second differences of white noise of σ have σ √6: the estimator returns σ.
    rng = np.random.default_rng(3)
    t = np.linspace(0, 20, 4001)
    pose = np.stack([0.2 * t, 0.1 * np.sin(t), 0.3 * t], 1)
    noisy = pose + rng.normal(0, [2e-3, 2e-3, 5e-3], pose.shape)
    sp, spsi = pose_noise(noisy)
    assert sp == pytest.approx(2e-3, rel=0.05) and spsi == pytest.approx(5e-3, rel=0.05)
