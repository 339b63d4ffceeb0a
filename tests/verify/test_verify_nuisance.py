"""Nuisance parameters: the tracked body's heading and marker offsets, kept apart from the robot's.

The course data's tracker was 2.3° off the robot's axis; calibration read that as roller
angles of 47.0/−42.7/−43.3/47.6°. Here a generated run with that offset (and a marker 30 mm
ahead of G, encoder counts, a corrupt stretch) must give back the roller angles within 0.3°
and the offset within 0.2°.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.jobs import VerifyJob
from mecanum.kinematics import wheel_jacobian
from mecanum.verify.calibrate import apply_parameters
from mecanum.verify.logs import course_log
from mecanum.verify.nuisance import _conjugate, _jacobian

NOMINAL = preset("competition")
#: Per-wheel roller-angle errors of a few tenths of a degree (their common rotation is
#: zero: a common rotation of every roller is the same data as a heading offset, and the
#: robot's axis is defined as the one without it; docs/theory/verification-logs.md).
TRUE_ANGLES = (45.4, -44.7, -45.3, 44.6)
TRUE = apply_parameters(
    NOMINAL,
    {f"roller_angle_{i + 1}": math.radians(a) for i, a in enumerate(TRUE_ANGLES)}
    | {"radius_2": 0.0762 * 0.985},
)
#: The issue's bounds.
ANGLE_TOL = math.radians(0.3)
OFFSET_TOL = math.radians(0.2)


def test_conjugation_equals_composition_of_se2_matrices():
    rng = np.random.default_rng(0)
    rel = rng.normal(size=(5, 3))
    delta, m = 0.3, np.array([0.05, -0.02])

    def mat(x, y, th):
        c, s = math.cos(th), math.sin(th)
        return np.array([[c, -s, x], [s, c, y], [0, 0, 1.0]])

    T = mat(*m, delta)
    for r, got in zip(rel, _conjugate(rel, delta, *m), strict=True):
        want = T @ mat(*r) @ np.linalg.inv(T)
        np.testing.assert_allclose(mat(*got), want, atol=1e-14)


def test_vectorised_jacobian_is_the_kinematics_one():
    radii = np.array([w.radius for w in TRUE.wheels])
    angles = np.array([w.roller_angle for w in TRUE.wheels])
    np.testing.assert_allclose(_jacobian(NOMINAL, radii, angles), wheel_jacobian(TRUE), rtol=1e-14)


@pytest.fixture(scope="module")
def result():
    log = course_log(TRUE, seed=5)  # 2.3°, marker (30, 0) mm, counts, corrupt stretch
    job = VerifyJob(robot=NOMINAL, log=log.run(), calibrate=True,
                    parameters=("radius", "roller_angle"))  # fmt: skip
    return job.run().value


def test_heading_offset_and_roller_angles_come_back(result):
    o = result.offsets
    assert o.identified and o.significant
    assert o.heading_rad == pytest.approx(math.radians(2.3), abs=OFFSET_TOL)
    assert o.marker_m[0] == pytest.approx(0.03, abs=0.003)
    assert o.marker_m[1] == pytest.approx(0.0, abs=0.003)
    cal = result.calibration
    got = [cal.values[f"roller_angle_{i}"] for i in range(1, 5)]
    np.testing.assert_allclose(got, np.radians(TRUE_ANGLES), atol=ANGLE_TOL)
    assert all(cal.status[f"roller_angle_{i}"] == "identified" for i in range(1, 5))
    # The corrected ground truth is the robot's own: the calibrated model explains it.
    assert cal.after.position_rmse_m < 0.5 * cal.before.position_rmse_m


def test_without_the_offset_correction_the_angles_would_be_off():
    # The same data with the offsets left in: the roller angles take the 2.3° up (the
    # defect of the course data), which is why they are identified first.
    from mecanum.verify.calibrate import calibrate

    run = course_log(TRUE, seed=5).run()
    cal = calibrate(NOMINAL, run, parameters=["radius", "roller_angle"], window=0.5,
                    excluded=[[0.55 * 24 - 0.1, 0.55 * 24 + 1.3]])  # fmt: skip
    got = np.degrees([cal.values[f"roller_angle_{i}"] for i in range(1, 5)])
    assert np.max(np.abs(got - TRUE_ANGLES)) > 1.0
