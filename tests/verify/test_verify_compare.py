"""The model against measured runs (mecanum.verify.compare), on synthetic runs with known truth.

Independent facts: an exact run of the true robot has zero odometry error; a radius,
strafe-efficiency or lever-arm error gives the closed-form drift and speed ratios; a
wheel that turns more than rigid rolling allows shows up in the slip signal as exactly
its share of the compatibility relation; the voltage drive agrees with
``simulate_dynamics`` (a second integrator of the same equations) and conserves energy
with friction.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mecanum.errors import ConfigError, DataFormatError
from mecanum.frames import se2_exp
from mecanum.geometry import mecanum_robot, preset
from mecanum.simulate import simulate_dynamics
from mecanum.verify.compare import (
    DriveFriction,
    compare,
    se2_log,
    simulate_voltage_drive,
    window_increments,
)
from mecanum.verify.measured import MeasuredRun
from mecanum.verify.synthetic import synthetic_run, twist_profile

#: Exact synthetic runs: poses and wheel angles are sums of ~2000 float64 increments of a
#: few mm; odometry repeats them with another rounding order: 1e-12 m is ~1000 ulps of 1 m.
ROUND_OFF_M = 1e-12
#: The same for headings and ratios of exact quantities [rad, 1].
ROUND_OFF = 1e-11
#: RK4 (h = 2.5 ms) against DOP853 at rtol 1e-12: measured 7e-9 of the largest wheel rate on
#: the nexus100; a wrong term in either gives errors of order 1.
RK4_REL = 1e-6


def _with_radii(robot, radii):
    return dataclasses.replace(
        robot,
        wheels=tuple(
            dataclasses.replace(w, radius=r) for w, r in zip(robot.wheels, radii, strict=True)
        ),
    )


@pytest.mark.parametrize("name", ["thesis", "nexus100", "x-drive", "kiwi"])
@pytest.mark.parametrize("excitation", ["mixed", "figure_eight"])
def test_true_robot_gives_zero_error(name, excitation):
    robot = preset(name)
    run = synthetic_run(robot, excitation=excitation, duration=8.0, dt=0.01)
    c = compare(robot, run)
    assert c.position_rmse_m < ROUND_OFF_M
    assert c.heading_rmse_rad < ROUND_OFF
    assert c.final_position_error_m < ROUND_OFF_M
    for seg in ("forward", "strafe", "rotation"):
        if seg in c.segments and c.segments[seg]["speed_ratio"] is not None:
            assert c.segments[seg]["speed_ratio"] == pytest.approx(1.0, abs=ROUND_OFF)
    # Rigid rolling: the slip signal is the round-off of np.gradient of exact angles.
    if c.slip.shape[1]:
        assert np.max(np.abs(c.slip)) < 1e-9 * np.max(np.abs(run.wheel_rates()))
    assert c.slip.shape[1] == robot.n_wheels - 3


def test_smaller_radius_gives_closed_form_drift():
    # True wheels 5 % smaller: the robot moves R_true φ, odometry says R_nom φ, so the
    # error grows as x (R_nom / R_true − 1) and achieved / model = R_true / R_nom.
    nominal = preset("thesis")
    true = _with_radii(nominal, [0.0095] * 4)
    run = synthetic_run(true, excitation="forward", duration=10.0, dt=0.01)
    c = compare(nominal, run)
    x = run.pose[-1, 0]
    assert c.final_position_error_m == pytest.approx(x * (0.01 / 0.0095 - 1), rel=1e-12)
    assert c.drift_per_metre == pytest.approx(0.01 / 0.0095 - 1, rel=1e-12)
    assert c.path_length_m == pytest.approx(x, rel=1e-12)
    assert c.segments["forward"]["speed_ratio"] == pytest.approx(0.95, rel=1e-12)
    assert c.heading_rmse_rad < ROUND_OFF


def test_strafe_efficiency_is_the_strafe_ratio():
    # Rollers of effective angle δ' with tan δ' = η tan δ: a wheel rate gives η times the
    # lateral speed the nominal model expects (docs/theory/calibration.md (C9)).
    eta = 0.8
    nominal = preset("thesis")
    true = dataclasses.replace(
        nominal,
        wheels=tuple(
            dataclasses.replace(w, roller_angle=math.atan(eta * math.tan(w.roller_angle)))
            for w in nominal.wheels
        ),
    )
    run = synthetic_run(true, excitation="strafe", duration=10.0, dt=0.01)
    c = compare(nominal, run)
    assert c.segments["strafe"]["speed_ratio"] == pytest.approx(eta, rel=1e-12)
    assert c.drift_per_metre == pytest.approx(1 / eta - 1, rel=1e-12)
    assert set(c.segments) <= {"strafe", "still"}


def test_lever_arm_error_gives_rotation_ratio():
    # Thesis layout, 45° rollers: the yaw column is ±(l + d)/R, so a robot whose l + d is
    # 0.16 m instead of 0.15 m turns (l + d)_nom / (l + d)_true times what the model says.
    nominal = preset("thesis")
    true = mecanum_robot(l1=0.105, l2=0.105, d1=0.055, d2=0.055, radius=0.01)
    run = synthetic_run(true, excitation="rotation", duration=10.0, dt=0.01)
    c = compare(nominal, run)
    assert c.segments["rotation"]["speed_ratio"] == pytest.approx(0.15 / 0.16, rel=1e-12)
    psi = run.pose[-1, 2]
    assert c.final_heading_error_rad == pytest.approx(psi * (0.16 / 0.15 - 1), rel=1e-9)


def test_slip_signal_of_one_wheel_with_another_radius():
    # Forward at v with wheel 1 of radius R1: rates v/R_i, w = ±(1, −1, 1, −1)/2, so
    # |w·φ̇| = v |1/R1 − 1/R| / 2 while the speed is held.
    nominal = preset("thesis")
    true = _with_radii(nominal, [0.0098, 0.01, 0.01, 0.01])
    run = synthetic_run(true, excitation="forward", duration=10.0, dt=0.01, speed=0.2)
    c = compare(nominal, run)
    k = run.t.size // 2  # mid-run: speed held at 0.2 m/s
    assert abs(c.slip[k, 0]) == pytest.approx(0.2 * (1 / 0.0098 - 1 / 0.01) / 2, rel=1e-9)
    assert np.allclose(np.abs(c.compatibility), 0.5, atol=1e-12)


def test_a_slipping_wheel_appears_only_while_it_slips():
    robot = preset("thesis")
    run = synthetic_run(robot, excitation="forward", duration=10.0, dt=0.01)
    phi = run.phi.copy()
    extra = np.clip((run.t - 4.0) * 5.0, 0.0, 5.0)  # wheel 2 spins 5 rad/s extra in [4, 5] s
    phi[:, 1] += extra
    slipped = MeasuredRun(t=run.t, phi=phi, pose=run.pose)
    c = compare(robot, slipped)
    w2 = c.compatibility[0, 1]
    inside = (run.t > 4.05) & (run.t < 4.95)
    outside = (run.t < 3.95) | (run.t > 5.05)
    assert np.allclose(c.slip[inside, 0], w2 * 5.0, rtol=1e-9)
    assert np.max(np.abs(c.slip[outside, 0])) < 1e-9
    assert c.position_rmse_m > 1e-3  # odometry is led astray


def test_window_increments_are_the_integrated_twist():
    # ZOH twist: ∫ν dt over a window is Σ ν_k Δt, computed here from the profile itself.
    robot = preset("nexus100")
    dt = 0.01
    run = synthetic_run(robot, excitation="mixed", duration=8.0, dt=dt)
    inc = window_increments(run, 0.25)
    nu = twist_profile("mixed", run.t[:-1] + dt / 2, duration=8.0, speed=0.2, yaw_rate=1.0)
    for a, b, d in zip(inc.start, inc.stop, inc.displacement_body, strict=True):
        assert np.allclose(d, nu[a:b].sum(axis=0) * dt, atol=1e-14)
    assert np.all(inc.start[1:] > inc.stop[:-1])  # no sample in two windows
    # 25 intervals per window plus one gap: windows start at 0, 26, 52, …; 30 fit in 800.
    assert inc.start.tolist()[:3] == [0, 26, 52] and inc.count == 30


def test_classes_of_the_mixed_run():
    robot = preset("thesis")
    c = compare(robot, synthetic_run(robot, excitation="mixed", duration=16.0))
    assert {"forward", "strafe", "rotation", "mixed"} <= set(c.segments)
    # Segment 1 (0–2 s) is forward; its windows in the middle are classified so.
    mid = [
        cls for a, cls in zip(c.increments.start, c.window_class, strict=True) if 0.5 < c.t[a] < 1.3
    ]
    assert mid and set(mid) == {"forward"}


def test_a_wrapped_heading_is_unwrapped():
    # Logs often wrap ψ to (−π, π]; the comparison must not see the 2π jumps as motion.
    robot = preset("thesis")
    run = synthetic_run(robot, excitation="rotation", duration=10.0, yaw_rate=2.0)
    wrapped = run.pose.copy()
    wrapped[:, 2] = np.angle(np.exp(1j * wrapped[:, 2]))
    assert np.abs(np.diff(wrapped[:, 2])).max() > 6.0  # the log does jump
    c = compare(robot, MeasuredRun(t=run.t, phi=run.phi, pose=wrapped))
    assert c.heading_rmse_rad < ROUND_OFF and c.position_rmse_m < ROUND_OFF_M
    assert c.rotation_rad == pytest.approx(abs(run.pose[-1, 2]), rel=1e-12)


def test_se2_log_inverts_se2_exp():
    rng = np.random.default_rng(5)
    inc = rng.normal(size=(200, 3)) * [0.5, 0.5, 2.0]
    inc[:20, 2] *= 1e-6  # the series branch
    assert np.allclose(se2_log(se2_exp(inc)), inc, rtol=1e-12, atol=1e-15)


def _constant(value):
    return lambda tt: value


def test_voltage_drive_agrees_with_simulate_dynamics():
    robot = preset("nexus100")
    volts = np.array([6.0, -3.0, 4.0, 5.0])
    t = np.arange(201) * 0.01
    ours = simulate_voltage_drive(robot, t, np.tile(volts, (t.size, 1)))
    ref = simulate_dynamics(
        robot, voltages=[_constant(u) for u in volts], t_end=2.0, dt=0.01, rtol=1e-12
    )
    scale = np.max(np.abs(ref.wheel_rates))
    assert np.max(np.abs(ours.wheel_rates - ref.wheel_rates)) < RK4_REL * scale
    assert np.max(np.abs(ours.pose[:, :2] - ref.pose[:, :2])) < RK4_REL * np.abs(ref.pose).max()


def test_voltage_drive_with_friction_conserves_energy():
    # ΔT = ∫ τ_motor·φ̇ dt − ∫ τ_f·φ̇ dt; friction dissipates (its work is positive).
    robot = preset("nexus100")
    t = np.arange(201) * 0.01
    u = np.tile([6.0, -3.0, 4.0, 5.0], (t.size, 1))
    run = simulate_voltage_drive(robot, t, u, friction=DriveFriction(coulomb=0.02, viscous=0.002))
    balance = run.kinetic_energy - run.kinetic_energy[0] - (run.motor_work - run.friction_work)
    assert np.max(np.abs(balance)) < RK4_REL * run.motor_work.max()
    assert run.friction_work[-1] > 0.1 * run.kinetic_energy[-1]
    free = simulate_voltage_drive(robot, t, u)
    assert run.kinetic_energy[-1] < free.kinetic_energy[-1]


def test_friction_torque_closed_form():
    f = DriveFriction(coulomb=0.01, viscous=0.001, smoothing=2.0)
    r = np.array([-50.0, -1.0, 0.0, 3.0])
    assert np.allclose(f.torque(r), 0.01 * np.tanh(r / 2.0) + 0.001 * r, rtol=1e-15)
    with pytest.raises(ConfigError, match="coulomb must be >= 0"):
        DriveFriction(coulomb=-1.0)


def test_bad_runs_are_named():
    robot = preset("thesis")
    t = np.linspace(0, 1, 11)
    with pytest.raises(DataFormatError, match="x_m, y_m, psi_rad"):
        compare(robot, MeasuredRun(t=t, phi=np.zeros((11, 4)), source="log.csv"))
    with pytest.raises(DataFormatError, match=r"log\.csv: the log has 3 wheels"):
        compare(
            robot, MeasuredRun(t=t, phi=np.zeros((11, 3)), pose=np.zeros((11, 3)), source="log.csv")
        )
    with pytest.raises(DataFormatError, match="shorter than one window"):
        compare(robot, MeasuredRun(t=t[:3] * 0.01, phi=np.zeros((3, 4)), pose=np.zeros((3, 3))))
    with pytest.raises(ConfigError, match="window must be > 0"):
        window_increments(MeasuredRun(t=t, phi=np.zeros((11, 4)), pose=np.zeros((11, 3))), 0.0)


def test_to_dict_is_json_ready():
    import json

    robot = preset("thesis")
    c = compare(
        robot,
        synthetic_run(
            robot, excitation="mixed", duration=8.0, encoder_noise=1e-3, position_noise=1e-3, seed=1
        ),
    )
    data = json.loads(json.dumps(c.to_dict(), allow_nan=False))
    assert data["position_rmse_m"] == c.position_rmse_m
    assert data["slip"]["rms_rad_s"][0] == pytest.approx(float(np.sqrt(np.mean(c.slip**2))))
    assert data["dynamic"] is None and data["dynamic_note"] == "no voltages logged"
