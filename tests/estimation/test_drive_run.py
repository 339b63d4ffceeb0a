"""The issue's run: 19 s, 37 m, counts, two slips, gyro noise and bias, late fixes, outliers.

Built by :func:`mecanum.benchmarks.estimation.drive_run` (the benchmark's run, seeded); the
figures the issue asks for are checked here, WPILib's estimator runs beside ours.
"""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.benchmarks.estimation import drive_run, estimate

#: The issue's targets [m].
RMS_CLEAN, MAX_CLEAN, RMS_OUTLIERS, MAX_OUTLIERS = 0.015, 0.05, 0.02, 0.05


@pytest.fixture(scope="module")
def runs():
    with_outliers = drive_run(0)
    clean = drive_run(0, outliers=0.0)
    return with_outliers, clean


def test_the_run_is_the_issues(runs):
    log, _ = runs
    assert log.t[-1] == pytest.approx(19.0)
    assert log.path_length == pytest.approx(37.0, abs=0.5)
    assert len(log.fixes) == 191 and 4 <= sum(f[3] for f in log.fixes) <= 16  # ~5 % outliers
    assert [round(s.ratio, 2) for s in log.slips] == [0.3, -0.4]
    # counts: every reading a whole number of 2π/504
    assert np.allclose(np.round(log.phi / (2 * np.pi / 504)), log.phi / (2 * np.pi / 504))


def test_ours_meets_the_targets_and_wpilib_is_reproduced(runs):
    log, clean = runs
    got = estimate(log, which=("odometry", "ours", "kalman", "plain", "wpilib"))
    for name in ("ours", "kalman"):
        assert got[name]["rms_m"] <= RMS_OUTLIERS and got[name]["max_m"] <= MAX_OUTLIERS
    assert got["ours"]["rejected"] >= sum(f[3] for f in log.fixes) - 1
    # WPILib's estimator, and ours with its behaviour, on the same data: the same answer
    assert got["plain"]["rms_m"] == pytest.approx(got["wpilib"]["rms_m"], rel=1e-6)
    assert got["wpilib"]["rms_m"] > 2 * got["ours"]["rms_m"]
    # wheels and gyro alone drift by decimetres (the slips)
    assert got["odometry"]["rms_m"] > 0.1
    clean_got = estimate(clean, which=("ours", "kalman"))
    for name in ("ours", "kalman"):
        assert clean_got[name]["rms_m"] <= RMS_CLEAN and clean_got[name]["max_m"] <= MAX_CLEAN
