"""The equal-work comparison with MuJoCo (:mod:`mecanum.benchmarks.mujoco_work`): what it
compares is what it says. Timings never decide a test: the run below is short and only its
agreement and its bookkeeping are checked.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from mecanum.benchmarks import mujoco_work as W
from mecanum.geometry import preset
from mecanum.kinematics import KinematicModel
from mecanum.motor import DriveGains

#: Round-off of J_B⁺ J_B ν and of a U / c for numbers of order one.
ROUND_OFF = 1e-12
#: The short equal-work run below: 1 s of the 10 s benchmark, one repeat of each side.
SHORT_RUN_S = 1.0
#: Over 1 s the testbed and ours differ by a few percent of the path (the strafe factor of
#: 8 rollers alone is 2.6 % of the strafe speed, the soft contacts creep); 15 % would mean
#: different drives, robots or motions (a wrong sign or gain shows as 50-200 %).
SAME_MOTION = 0.15


def test_the_voltages_drive_the_stated_twist_at_no_load():
    robot = preset(W.EQUAL_WORK_ROBOT)
    gains = DriveGains.of(robot)
    rates = W.voltages_for(robot) * gains.a / gains.c  # τ = a U − c φ̇ = 0
    jacobian = KinematicModel.of(robot).jacobian  # φ̇ = J_B ν, (n, 3)
    twist, residual, *_ = np.linalg.lstsq(jacobian, rates, rcond=None)
    assert residual.size == 0 or residual[0] < ROUND_OFF  # a consistent wheel-rate pattern
    np.testing.assert_allclose(twist, W.TWIST, rtol=0, atol=ROUND_OFF)


def test_the_strafe_corrected_robot_strafes_at_the_roller_factor():
    from mecanum.verify.testbed import kinematic_strafe_ratio, roller_strafe_factor

    robot = preset(W.EQUAL_WORK_ROBOT)
    corrected = W.strafe_corrected(robot, W.ROLLERS)
    ideal = kinematic_strafe_ratio(robot)
    assert kinematic_strafe_ratio(corrected) == pytest.approx(
        ideal * roller_strafe_factor(W.ROLLERS), rel=ROUND_OFF
    )
    for a, b in zip(robot.wheels, corrected.wheels, strict=True):
        assert (a.x, a.y, a.radius) == (b.x, b.y, b.radius)


def test_without_mujoco_every_key_is_null(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco: ImportError
    metrics, note = W.equal_work(True)
    assert "MuJoCo is not installed" in note
    assert "mujoco_realtime_factor" in metrics and "ours_over_mujoco_realtime" in metrics
    assert all(v is None for v in metrics.values())


@pytest.mark.slow
def test_a_short_equal_work_run_compares_the_same_motion(monkeypatch):
    pytest.importorskip("mujoco")
    monkeypatch.setitem(W.SIM_SECONDS, True, SHORT_RUN_S)
    monkeypatch.setitem(W.MUJOCO_REPEAT, True, 1)
    monkeypatch.setattr(W, "OURS_PER_MUJOCO", 1)
    m, note = W.equal_work(True)
    assert m["equal_work_sim_s"] == SHORT_RUN_S and "nexus100" in note
    for key in ("mujoco_realtime_factor", "ours_equal_work_realtime_factor",
                "mujoco_realtime_factor_cpu", "ours_equal_work_realtime_factor_cpu"):  # fmt: skip
        assert m[key] > 0 and math.isfinite(m[key]), key
    assert m["ours_over_mujoco_realtime"] == pytest.approx(
        m["ours_equal_work_realtime_factor"] / m["mujoco_realtime_factor"]
    )
    assert 0 < m["equal_work_position_rel"] < SAME_MOTION
    assert 0 < m["equal_work_heading_rel"] < SAME_MOTION
    # ours against its own tight reference: the integration is not what differs
    assert m["equal_work_ours_vs_reference_rel"] < 1e-6
