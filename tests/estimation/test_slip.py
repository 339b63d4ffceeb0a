"""SlipDetector: canonical slips, batch equals loop, false alarms, delay and the wheel named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.benchmarks.estimation import COUNTS_PER_REV, FigureEight, drive_run, slip_trials
from mecanum.errors import DomainError, InputError, ShapeError
from mecanum.estimation import SlipDetector
from mecanum.geometry import preset

ROBOT = preset("competition")
R = ROBOT.wheels[0].radius
#: Minutes of slip-free driving for the false-alarm count: 0 alarms in 10 minutes is what
#: a rate of at most 0.1 a minute predicts most often (e^-1 = 37 % for exactly 0.1).
MINUTES = 10


def straight(det, ratios, steps=20, dt=0.005, v=1.0, gyro=True):
    phi = [0.0] * 4
    result = None
    for k in range(1, steps + 1):
        t = dt * k
        phi = [t * v / R * (1 + ratios[i]) for i in range(4)]
        result = det.update(t, phi, 0.0 if gyro else None)
    return result


@pytest.mark.parametrize("wheel", [0, 1, 2, 3])
@pytest.mark.parametrize("ratio", [0.3, -0.3])
def test_one_wheel_slipping_straight_ahead_is_named(wheel, ratio):
    det = SlipDetector(ROBOT, [0.0] * 4, 0.0, counts_per_rev=COUNTS_PER_REV)
    ratios = [0.0] * 4
    ratios[wheel] = ratio
    # rolling for a while, then the slip starts: the onset names the wheel
    res = None
    phi = np.zeros(4)
    for k in range(1, 61):
        t = 0.005 * k
        rate = np.full(4, 1.0 / R)
        if t > 0.2:
            rate[wheel] *= 1 + ratio
        phi = phi + rate * 0.005
        res = det.update(t, phi, 0.0)
    assert res.detected and res.wheels == (wheel + 1,)
    assert res.slip_ratio == pytest.approx(ratio, abs=0.02)
    assert res.slip_rate == pytest.approx(ratio / R, rel=0.05)
    assert res.onset is not None and 0.2 < res.onset <= 0.25


def test_without_a_gyro_slip_is_seen_but_not_assigned():
    det = SlipDetector(ROBOT, [0.0] * 4, counts_per_rev=COUNTS_PER_REV)
    assert det.dof == 1  # one compatibility relation on the four-wheel robot
    res = straight(det, [0.0, 0.3, 0.0, 0.0], gyro=False)
    assert res.detected and res.wheels == () and res.candidates == (1, 2, 3, 4)
    assert res.known == (0, 1, 2, 3)


def test_rigid_rolling_is_no_slip():
    det = SlipDetector(ROBOT, [0.0] * 4, 0.0)
    res = straight(det, [0.0] * 4)
    assert not res.detected and res.statistic < 1e-12 and res.wheels == ()


def test_threshold_is_the_chi2_quantile_of_the_design_rate():
    # χ² with 2 degrees of freedom: P(X > c) = exp(−c / 2)
    det = SlipDetector(ROBOT, [0.0] * 4, 0.0, window=0.05, false_alarms_per_minute=0.2)
    assert det.threshold == pytest.approx(-2 * math.log(0.2 / 60 * 0.05 * 0.1), rel=1e-9)


@pytest.fixture(scope="module")
def long_drive():
    """MINUTES of slip-free figure-eights (30 loops of 19 s each per 10 minutes)."""
    duration = 60.0 * MINUTES
    traj = FigureEight(duration=duration, loops=duration / 20.0)
    # fine=1: over a 40 ms window the trapezoidal angles are exact to ~1e-5 rad
    return drive_run(11, slips=(), outliers=0.0, trajectory=traj, fine=1)


def test_batch_statistics_equal_the_loop(long_drive):
    log = long_drive
    n = 2000
    det = SlipDetector(ROBOT, log.phi[0], log.gyro[0], counts_per_rev=COUNTS_PER_REV)
    loop = [det.update(log.t[k], log.phi[k], log.gyro[k]).statistic for k in range(1, n)]
    batch = det.statistics(log.t[:n], log.phi[:n], log.gyro[:n])
    np.testing.assert_allclose(batch, loop, rtol=1e-9, atol=1e-12)


def test_false_alarms_on_slip_free_driving(long_drive):
    log = long_drive
    det = SlipDetector(ROBOT, log.phi[0], log.gyro[0], counts_per_rev=COUNTS_PER_REV)
    stat = det.statistics(log.t, log.phi, log.gyro)
    alarms = int(np.sum((stat[1:] > det.threshold) & (stat[:-1] <= det.threshold)))
    assert alarms / MINUTES <= 0.1
    # the statistic is not trivially zero: quantisation and gyro noise reach it
    assert 0.1 < stat.mean() < 2 * det.dof


def test_a_25_percent_slip_is_caught_within_50_ms_and_the_wheel_named():
    delays, right, alarms = slip_trials(40, seed=3)
    assert not np.isnan(delays).any()
    assert delays.max() <= 0.05
    assert right.mean() >= 0.9
    assert alarms == 0


def test_bad_input():
    det = SlipDetector(ROBOT, [0.0] * 4, 0.0)
    det.update(0.01, [0.0] * 4, 0.0)
    with pytest.raises(DomainError, match="t must increase"):
        det.update(0.01, [0.0] * 4, 0.0)
    with pytest.raises(ShapeError, match="4 entries"):
        det.update(0.02, [0.0] * 3, 0.0)
    with pytest.raises(InputError, match="gyro"):
        det.update(0.02, [0.0] * 4)
    with pytest.raises(DomainError, match="window"):
        SlipDetector(ROBOT, [0.0] * 4, window=0.0)
    with pytest.raises(DomainError, match="counts_per_rev"):
        SlipDetector(ROBOT, [0.0] * 4, counts_per_rev=-5)
    assert math.isinf(SlipDetector(preset("kiwi"), [0.0] * 3).threshold)  # nothing redundant
