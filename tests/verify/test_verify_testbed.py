"""The MuJoCo roller-level testbed against facts that do not come from it.

* geometry: the barrel spheres' envelope against the wheel circle (closed-form ripple);
* the compiled model, read back through MuJoCo: roller axes against the roller axis
  s_i of ``docs/conventions.md``, mass, centre of mass and inertias against the robot's
  (MuJoCo's own composite-inertia computation, mj_fullM);
* canonical motions: forward at R·φ̇, strafe and turn against the closed-form roller
  average of the effective roller angle tan δ_eff = tan δ cos γ, omni wheels (no roller
  effect) against the ideal kinematic model, torque drive against Newton's law;
* the run as a measured-run CSV read back bit for bit;
* calibration on one testbed run explains a second, different run better than the
  nominal model does.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from scipy.integrate import quad

from mecanum.errors import ConfigError, DomainError, InputError, ShapeError, SimulationError
from mecanum.geometry import BodySpec, kiwi, mecanum_robot, preset
from mecanum.kinematics import KinematicModel
from mecanum.verify.testbed import (
    Testbed,
    TestbedSettings,
    kinematic_strafe_ratio,
    mjcf,
    roller_layout,
    roller_strafe_factor,
    strafe_ratio,
)

mujoco = pytest.importorskip("mujoco")

#: Unit vectors and products of exact rotations: round-off of a few float64 operations.
EXACT = dict(rtol=0, atol=1e-12)
#: Mass properties summed by MuJoCo over 1 + n + n·K bodies (the MJCF text carries every
#: number exactly): round-off of a few hundred additions and rotations.
MASS_RTOL = 1e-12
#: Static sinking of the rollers into the floor under the robot's weight [m]: with the
#: contact time constant of 4 ms MuJoCo settles at ~0.02 mm for nexus100; 0.1 mm bounds it.
SINK = 1e-4
#: The speed comparisons average over whole roller passages, so what is left is the
#: sphere chain's envelope ripple (≤ 0.12 % of R for K = 8 with 9 spheres, see
#: test_envelope_ripple_is_bounded) and the soft contact's creep; the testbed reproduces
#: the closed forms to 0.1 %, 0.3 % bounds it with margin.
ROLLER_AVERAGE_RTOL = 3e-3
#: Torque drive against Newton's law: the soft contact's rolling resistance (~0.9 % of the
#: weight, the drive torque a steady rate-driven run needs) is 1–2 % of the drive force here,
#: and the chassis settles by a fraction of a millimetre; measured 1.2 % (x) and 2 % (φ̇).
NEWTON_RTOL = 3e-2


@pytest.fixture(scope="module")
def nexus():
    return preset("nexus100")


@pytest.fixture(scope="module")
def bed8(nexus):
    return Testbed(nexus, rollers=8)


def _omni_robot():
    w, r = 0.2, 0.03
    return kiwi(
        body=BodySpec(mass=2.0, inertia=0.03),
        wheel_radius=r,
        wheel_mass=w,
        wheel_inertia_axle=0.5 * w * r**2,
        wheel_inertia_vertical=0.25 * w * r**2 + w * 0.02**2 / 12,
    )


def _asymmetric_massive():
    # G off the wheel centroid, wheels of unequal mass: every mass property is distinct.
    robot = mecanum_robot(
        l1=0.17,
        l2=0.13,
        d1=0.16,
        d2=0.14,
        radius=0.05,
        name="asym",
        body=BodySpec(mass=3.0, inertia=0.05),
    )
    from dataclasses import replace

    masses = (0.30, 0.25, 0.35, 0.28)
    wheels = tuple(
        replace(
            wh,
            mass=m,
            inertia_axle=0.5 * m * 0.05**2,
            inertia_vertical=0.25 * m * 0.05**2 + m * 0.04**2 / 12,
        )
        for wh, m in zip(robot.wheels, masses, strict=True)
    )
    return replace(robot, wheels=wheels)


def _ramp(value, ramp=0.5):
    return lambda t: value * np.minimum(np.asarray(t) / ramp, 1.0)


def _whole_passages(run, rollers, start, wheels=slice(None)):
    """Sample positions (a, b) after ``start`` spanning whole roller passages, and the
    wheel angle turned between them [rad] (mean of |φ| over ``wheels``)."""
    phi = np.abs(run.phi[:, wheels]).mean(axis=1)
    a = int(np.searchsorted(run.t, start))
    pitch = 2 * math.pi / rollers
    turned = math.floor((phi[-1] - phi[a]) / pitch) * pitch
    b = float(np.interp(phi[a] + turned, phi, np.arange(phi.size)))
    return a, b, turned


def _at(series, where):
    return np.array([np.interp(where, np.arange(series.shape[0]), c) for c in series.T])


# ---- geometry and the compiled model (fast) -------------------------------------------------


@pytest.mark.parametrize(("rollers", "delta_deg"), [(8, 45.0), (6, -45.0), (12, 90.0), (8, 30.0)])
def test_envelope_ripple_is_bounded(rollers, delta_deg):
    # The lowest point of the K barrels, as the wheel turns, stays within the closed-form
    # ripple below the wheel circle. Each sphere touches the circle R from inside, so its
    # support in a direction β from its centre's angle α is R − D (1 − cos(β − α)); between
    # two spheres at most Δ apart in angle the envelope dips by at most R (1 − cos(Δ/2)).
    # The spheres are evenly spaced along the roller axis, so Δ is largest at the middle:
    # Δ = 2 tan(π/K) / (m − 1) (u_e sin δ = ρ tan(π/K)).
    R, delta = 0.05, math.radians(delta_deg)
    lay = roller_layout(R, delta, rollers)
    m = lay.sphere_offsets.size
    spacing = 2 * math.tan(math.pi / rollers) / (m - 1)
    ripple = R * (1 - math.cos(spacing / 2))
    centres = lay.centres[:, None, :] + lay.sphere_offsets[None, :, None] * lay.axes[:, None, :]
    centres = centres.reshape(-1, 3)
    radii = np.tile(lay.sphere_radii, rollers)
    depth = []
    for angle in np.linspace(0, 2 * math.pi, 2001):
        c, s = math.cos(angle), math.sin(angle)
        z = -s * centres[:, 0] + c * centres[:, 2]  # rotation about +y, z component
        depth.append(np.max(-z + radii))
    depth = np.array(depth)
    assert depth.max() <= R + 1e-12
    assert depth.min() >= R - ripple - 1e-12


def test_mjcf_compiles_with_expected_structure(nexus):
    model = mujoco.MjModel.from_xml_string(mjcf(nexus, rollers=8))
    # 1 free joint, 4 wheel hinges, 32 roller hinges; 6 + 4 + 32 dofs.
    assert (model.njnt, model.nv, model.nu) == (37, 42, 4)
    assert model.opt.timestep == TestbedSettings().timestep
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


@pytest.mark.parametrize("name", ["nexus100", "asymmetric", "omni"])
def test_roller_axes_follow_the_convention(name):
    robot = {
        "nexus100": preset("nexus100"),
        "asymmetric": _asymmetric_massive(),
        "omni": _omni_robot(),
    }[name]
    rollers = 8
    model = mujoco.MjModel.from_xml_string(mjcf(robot, rollers=rollers))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for i, w in enumerate(robot.wheels, start=1):
        axle = data.xaxis[model.joint(f"wheel{i}").id]
        # the axle is e2 = e2(h_i) (docs/conventions.md, one wheel), at ψ = 0
        np.testing.assert_allclose(axle, [-math.sin(w.heading), math.cos(w.heading), 0], **EXACT)
        theta = w.heading + w.roller_angle
        bottom = data.xaxis[model.joint(f"wheel{i}_roller1").id]
        # the roller in ground contact: s_i = (sin θ_i, −cos θ_i) in W
        np.testing.assert_allclose(bottom, [math.sin(theta), -math.cos(theta), 0], **EXACT)
        for k in range(1, rollers + 1):
            axis = data.xaxis[model.joint(f"wheel{i}_roller{k}").id]
            # every roller makes the angle δ with the axle, measured as s = sin δ e1 − cos δ e2
            assert axis @ axle == pytest.approx(-math.cos(w.roller_angle), abs=1e-12)


def test_contact_and_drive_settings_reach_the_model(nexus):
    from dataclasses import replace

    robot = replace(nexus, friction_coefficient=0.6)
    model = mujoco.MjModel.from_xml_string(mjcf(robot, rollers=8))
    spheres = model.geom_type == mujoco.mjtGeom.mjGEOM_SPHERE
    assert np.all(model.geom_friction[spheres, 0] == 0.6)
    assert np.all(model.geom_solref[spheres] == TestbedSettings().solref)
    assert np.all(model.geom_condim[spheres] == 3)
    # the rate loop: kv = (J_w33 + m R²/n) / 10 ms; the torque limit: the motor's stall torque
    m = nexus.body.mass + sum(w.mass for w in nexus.wheels)
    kv = (3.75e-4 + m * 0.05**2 / 4) / 0.01
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], kv, rtol=1e-12)
    np.testing.assert_allclose(model.actuator_forcerange, [[-0.8, 0.8]] * 4, rtol=0, atol=0)
    torque = mujoco.MjModel.from_xml_string(mjcf(nexus, rollers=8, drive="torque"))
    assert np.all(torque.actuator_gainprm[:, 0] == 1.0) and np.all(torque.actuator_biasprm == 0)


def test_wheels_touch_the_floor_at_rest(nexus):
    model = mujoco.MjModel.from_xml_string(mjcf(nexus, rollers=8))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    spheres = model.geom_type == mujoco.mjtGeom.mjGEOM_SPHERE
    lowest = data.geom_xpos[spheres, 2] - model.geom_size[spheres, 0]
    assert lowest.min() == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name", ["nexus100", "asymmetric"])
def test_mass_properties_equal_the_robots(name):
    robot = preset("nexus100") if name == "nexus100" else _asymmetric_massive()
    model = mujoco.MjModel.from_xml_string(mjcf(robot, rollers=8))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    chassis = model.body("chassis").id
    w = robot.wheels
    total = robot.body.mass + sum(x.mass for x in w)
    assert model.body_subtreemass[chassis] == pytest.approx(total, rel=MASS_RTOL)
    # G is the chassis' own centre of mass; the robot's is shifted by the wheels' first moment
    com = (data.subtree_com[chassis] - data.xpos[chassis])[:2]
    first = np.array([sum(x.mass * x.x for x in w), sum(x.mass * x.y for x in w)]) / total
    np.testing.assert_allclose(com, first, rtol=0, atol=1e-12)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    # yaw inertia about G: J_Gzz + Σ (J_w22 + m_i (x_i² + y_i²))  (docs/theory/dynamics.md)
    yaw = robot.body.inertia + sum(x.inertia_vertical + x.mass * (x.x**2 + x.y**2) for x in w)
    assert M[5, 5] == pytest.approx(yaw, rel=MASS_RTOL)
    for i, x in enumerate(w, start=1):
        dof = model.jnt_dofadr[model.joint(f"wheel{i}").id]
        # the spin inertia of wheel + rollers about the axle is J_w33
        assert M[dof, dof] == pytest.approx(x.inertia_axle, rel=MASS_RTOL)


# ---- input errors (fast) --------------------------------------------------------------------


def test_robot_without_body_or_wheel_masses_is_refused():
    with pytest.raises(ConfigError) as exc:
        mjcf(kiwi())
    text = str(exc.value)
    assert "[body]" in text and "wheels[1] (front_left)" in text and "mass_kg" in text
    assert len(exc.value.problems) == 1 + 3 * 3


def test_too_few_rollers_and_bad_drive_are_refused(nexus):
    with pytest.raises(DomainError, match="rollers must be an integer >= 3, got 2"):
        mjcf(nexus, rollers=2)
    with pytest.raises(DomainError, match="rollers = 4 is too few"):
        mjcf(nexus, rollers=4)
    with pytest.raises(DomainError, match="drive must be one of rate, torque, got 'speed'"):
        mjcf(nexus, drive="speed")


def test_settings_report_every_problem():
    with pytest.raises(ConfigError) as exc:
        TestbedSettings(coverage=0.0, spheres_per_roller=1, friction=-1.0, cone="round")
    assert len(exc.value.problems) == 4
    assert "coverage must be in (0, 1], got 0.0" in str(exc.value)
    with pytest.raises(ConfigError, match="at least twice the timestep"):
        TestbedSettings(timestep=0.004)


def test_run_checks_its_grid_and_commands(bed8):
    with pytest.raises(DomainError, match="whole number of testbed time steps"):
        bed8.run([0.0] * 4, t_end=0.1, dt=0.0015)
    with pytest.raises(DomainError, match="t_end must be > 0"):
        bed8.run([0.0] * 4, t_end=0.0, dt=0.01)
    with pytest.raises(ShapeError, match="commands needs 4 entries"):
        bed8.run([0.0] * 3, t_end=0.1, dt=0.01)
    with pytest.raises(InputError, match=r"commands\[2\]"):
        bed8.run(["0", "__import__('os')", "0", "0"], t_end=0.1, dt=0.01)
    with pytest.raises(DomainError, match=r"commands\[1\]: not finite at t = 0"):
        bed8.run([lambda t: np.full_like(t, np.nan), 0, 0, 0], t_end=0.1, dt=0.01)


def test_missing_mujoco_names_the_extra(monkeypatch, nexus):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(ImportError, match=r"pip install mecanum\[mujoco\]"):
        Testbed(nexus)


# ---- canonical motions (MuJoCo runs) --------------------------------------------------------


@pytest.mark.slow
def test_forward_drives_forward_at_r_phidot(bed8, nexus):
    R = nexus.wheels[0].radius
    run = bed8.run([_ramp(8.0)] * 4, t_end=2.0, dt=0.005)
    a, b, turned = _whole_passages(run, 8, 0.7)
    moved = _at(run.pose, b) - run.pose[a]
    # +x, no sideways motion, no turn (docs/conventions.md: (+1, +1, +1, +1) is forward)
    assert abs(moved[1]) < 1e-6 * moved[0] and abs(moved[2]) < 1e-6
    # between the envelope's lowest dip and the circle R, less the sinking into the floor
    lay = roller_layout(R, math.pi / 4, 8)
    ripple = R * (1 - math.cos(math.tan(math.pi / 8) / (lay.sphere_offsets.size - 1)))
    assert R - ripple - SINK <= moved[0] / turned <= R


@pytest.mark.slow
@pytest.mark.parametrize("rollers", [6, 12])
def test_strafe_ratio_below_one_as_the_roller_average(nexus, rollers):
    ratio = strafe_ratio(nexus, rollers)
    assert kinematic_strafe_ratio(nexus) == pytest.approx(1.0, abs=1e-12)
    assert ratio < 1.0
    assert ratio == pytest.approx(roller_strafe_factor(rollers), rel=ROLLER_AVERAGE_RTOL)


@pytest.mark.slow
def test_strafe_goes_left_and_turn_goes_counter_clockwise(bed8, nexus):
    R, k = nexus.wheels[0].radius, 0.15 + 0.15
    left = bed8.run([_ramp(-8.0), _ramp(8.0), _ramp(8.0), _ramp(-8.0)], t_end=1.5, dt=0.005)
    assert left.pose[-1, 1] > 0.3 and abs(left.pose[-1, 0]) < 1e-6 and abs(left.pose[-1, 2]) < 1e-6
    turn = bed8.run([_ramp(-8.0), _ramp(8.0), _ramp(-8.0), _ramp(8.0)], t_end=3.0, dt=0.005)
    assert np.hypot(*turn.pose[-1, :2]) < 1e-6
    # ψ passes π and stays continuous (unwrapped): it only grows once the wheels turn
    assert turn.pose[-1, 2] > math.pi and np.all(np.diff(turn.pose[20:, 2]) > 0)
    a, b, turned = _whole_passages(turn, 8, 0.7)
    yaw = (_at(turn.pose, b) - turn.pose[a])[2]
    # a wheel at (±l, ±d) turning in place: |φ̇| R = (l cot δ_eff + d) ω with
    # cot δ_eff = cot δ / cos γ, γ uniform over a roller passage [−π/K, π/K]
    h = math.pi / 8
    factor = quad(lambda g: k * math.cos(g) / (0.15 + 0.15 * math.cos(g)), -h, h)[0] / (2 * h)
    assert yaw > 0
    assert yaw / (turned * R / k) == pytest.approx(factor, rel=ROLLER_AVERAGE_RTOL)


@pytest.mark.slow
def test_forward_from_a_turned_pose_moves_along_the_heading(bed8):
    psi0 = 3.0  # close to π: the heading must not wrap
    run = bed8.run([_ramp(8.0)] * 4, t_end=1.0, dt=0.01, pose0=(1.0, -0.5, psi0))
    np.testing.assert_allclose(run.pose[0], (1.0, -0.5, psi0), rtol=0, atol=1e-6)
    moved = run.pose[-1] - run.pose[0]
    np.testing.assert_allclose(
        moved[:2] / np.hypot(*moved[:2]), (math.cos(psi0), math.sin(psi0)), rtol=0, atol=1e-6
    )
    assert abs(moved[2]) < 1e-6


@pytest.mark.slow
def test_omni_wheels_have_no_roller_effect():
    # δ = 90°: the tilted roller axis projects onto the rolling direction for every γ,
    # so the kiwi's strafe ratio is the ideal model's (√3/2 at equal max |φ̇|).
    robot = _omni_robot()
    assert kinematic_strafe_ratio(robot) == pytest.approx(math.sqrt(3) / 2, abs=1e-12)
    ratio = strafe_ratio(robot, 8, duration=1.5)
    assert ratio == pytest.approx(math.sqrt(3) / 2, rel=ROLLER_AVERAGE_RTOL)


@pytest.mark.slow
def test_torque_drive_obeys_newton(nexus):
    # Equal torques τ(t) on the symmetric robot: a = (Σ τ / R) / (m + Σ J_w33 / R²) (the
    # forward row of the reduced dynamics (D7)). τ ramps up over 0.1 s (a step would rock
    # the chassis on its soft contacts), so v = a0 (t − 0.05) and
    # x = a0 (0.1³/0.6 + ((t − 0.05)² − 0.05²)/2) for t >= 0.1 s.
    bed = Testbed(nexus, rollers=8, drive="torque")
    tau, R, t = 0.1, nexus.wheels[0].radius, 0.4
    m = nexus.body.mass + sum(w.mass for w in nexus.wheels)
    a0 = 4 * tau / R / (m + 4 * nexus.wheels[0].inertia_axle / R**2)
    run = bed.run([_ramp(tau, 0.1)] * 4, t_end=t, dt=0.01)
    np.testing.assert_allclose(run.meta["torque_Nm"][11:], tau, **EXACT)  # ramp done
    x = a0 * (0.1**3 / 0.6 + ((t - 0.05) ** 2 - 0.05**2) / 2)
    assert run.pose[-1, 0] == pytest.approx(x, rel=NEWTON_RTOL)
    assert run.phidot[-1] == pytest.approx(np.full(4, a0 * (t - 0.05) / R), rel=NEWTON_RTOL)
    assert abs(run.pose[-1, 1]) < 1e-6 and abs(run.pose[-1, 2]) < 1e-6


def test_a_robot_thrown_off_the_floor_stops_with_the_time(nexus):
    # 20 N·m per wheel against a 4.2 kg robot: the reaction lifts the chassis within 0.1 s.
    bed = Testbed(nexus, rollers=6, drive="torque", settings=TestbedSettings(torque_limit=100.0))
    with pytest.raises(SimulationError, match=r"failed at t = 0\.0\d+ s"):
        bed.run([20.0] * 4, t_end=1.0, dt=0.01)


@pytest.mark.slow
def test_run_round_trips_through_the_measured_csv(bed8, tmp_path):
    from mecanum.io.measured import read_measured_csv, write_measured_csv

    run = bed8.run(["0.5*t", "1.0*t", "0.5*t", "1.0*t"], t_end=0.5, dt=0.01)
    assert run.source == "mujoco testbed (8 rollers)"
    assert run.meta["torque_Nm"].shape == (51, 4)
    back = read_measured_csv(write_measured_csv(tmp_path / "testbed.csv", run), n_wheels=4)
    for name in ("t", "phi", "phidot", "pose"):
        assert np.array_equal(getattr(back, name), getattr(run, name)), name


# ---- calibration on the testbed -------------------------------------------------------------

#: The calibrated model's position RMSE on a second run is at least this many times
#: smaller than the nominal's. Measured 8.2 on this validation run (5.9–9.0 over three
#: seeds of the random segments); 4 leaves room for MuJoCo builds that round differently.
CALIBRATION_GAIN = 4.0
#: η from the calibration against the closed-form roller average: the mixed run blends
#: strafe with other motion, where wheels at different roller phases scrub (measured 0.4 %).
ETA_ATOL = 1e-2


def _twist_commands(robot, twist_of_t):
    J = KinematicModel.of(robot).jacobian
    return [lambda t, row=row: twist_of_t(t) @ row for row in J]


def _random_segments(seed, count, length, speed, yaw_rate):
    """Body twists of ``count`` segments in seeded random directions, sin² envelopes."""
    rng = np.random.default_rng(seed)
    directions = rng.uniform(-1, 1, (count, 3)) * [speed, speed, yaw_rate]

    def twist(t):
        t = np.asarray(t)
        k = np.clip((t // length).astype(int), 0, count - 1)
        return directions[k] * (np.sin(np.pi * (t - k * length) / length) ** 2)[:, None]

    return twist


@pytest.mark.slow
def test_calibrated_model_explains_a_second_run_better(bed8, nexus):
    from mecanum.verify.calibrate import calibrate
    from mecanum.verify.compare import compare
    from mecanum.verify.synthetic import twist_profile

    def mixed(t):
        return twist_profile("mixed", t, duration=16.0, speed=0.3, yaw_rate=1.0)

    training = bed8.run(_twist_commands(nexus, mixed), t_end=16.0, dt=0.01)
    validation = bed8.run(
        _twist_commands(nexus, _random_segments(2, 6, 2.0, 0.25, 0.8)), t_end=12.0, dt=0.01
    )
    cal = calibrate(nexus, training, parameters=["radius", "lever_arms", "strafe_efficiency"])
    assert cal.strafe_efficiency == pytest.approx(roller_strafe_factor(8), abs=ETA_ATOL)
    nominal = compare(nexus, validation).position_rmse_m
    calibrated = compare(cal.robot, validation).position_rmse_m
    assert nominal > CALIBRATION_GAIN * calibrated
