"""Data diagnostics and ground-truth screening on generated logs with known defects.

Each defect of the course data is made by mecanum.verify.logs and must be found (and,
where the physics depends on it, handled): corrupt stretches and outliers, dropouts and
gaps, bunched stamps, a stream offset, slip episodes, encoder quantisation, tracker jitter.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.verify.calibrate import apply_parameters, calibrate
from mecanum.verify.compare import compare
from mecanum.verify.diagnostics import diagnose, stream_stats
from mecanum.verify.logs import course_log, realistic_log

NOMINAL = preset("competition")
#: The true robot: radii 2 % and 1 % off (what a calibration must find).
TRUE = apply_parameters(NOMINAL, {"radius_1": 0.0762 * 0.98, "radius_3": 0.0762 * 1.01})
#: A screened interval may be off by the samples the interpolation onto the 50 Hz
#: encoder grid smears an edge over (2 encoder periods).
EDGE = 0.045


def _overlaps(found, a, b) -> bool:
    return any(lo <= b + EDGE and hi >= a - EDGE for lo, hi in found)


@pytest.fixture(scope="module")
def corrupt():
    log = course_log(TRUE, seed=3, heading_offset=0.0, marker_offset=(0.0, 0.0))
    return log, log.run()


def test_corrupt_stretch_is_excluded_and_the_radii_come_out_right(corrupt):
    log, run = corrupt
    d, run = diagnose(NOMINAL, run)
    (a, b) = next(iv for iv in log.truth["excluded_intervals_s"] if iv[1] - iv[0] > 1.0)
    stretch = [iv for iv in d.excluded_intervals_s if iv[1] - iv[0] > 0.5]
    assert len(stretch) == 1
    assert stretch[0][0] == pytest.approx(a, abs=EDGE)
    assert stretch[0][1] == pytest.approx(b, abs=EDGE)
    assert d.jumps >= 2
    assert any("excluded" in n for n in d.notes)
    noise = (d.quantisation_rad, *d.jitter)
    screened = calibrate(NOMINAL, run, parameters=["radius"], window=d.window_s,
                         excluded=d.excluded_intervals_s, noise=noise)  # fmt: skip
    raw = calibrate(NOMINAL, run, parameters=["radius"], window=d.window_s)
    truth = [w.radius for w in TRUE.wheels]
    got = [screened.values[f"radius_{i}"] for i in range(1, 5)]
    # Within 0.2 % of the truth with screening (the 1 % and 2 % changes are resolved) ...
    np.testing.assert_allclose(got, truth, rtol=2e-3)
    # ... and clearly worse without it: the 19 cm stretch moves the radii.
    bad = [raw.values[f"radius_{i}"] for i in range(1, 5)]
    assert np.max(np.abs(np.array(bad) / truth - 1)) > 3 * np.max(np.abs(np.array(got) / truth - 1))


def test_quantisation_and_jitter_are_measured(corrupt):
    _, run = corrupt
    d, _ = diagnose(NOMINAL, run)
    assert d.quantisation_rad == pytest.approx(2 * math.pi / 4096, rel=1e-12)
    assert d.quantisation_source == "counts_per_rev"
    # The tracker's σ (3e-4 m) through the interpolation onto the encoder grid (a weighted
    # mean of two samples: σ between 0.71 and 1 of the sample's).
    assert 0.6 * 3e-4 < d.jitter[0] < 1.1 * 3e-4


def test_stream_offset_is_estimated_and_corrected():
    log = realistic_log(TRUE, duration=16.0, stream_offset=0.25, seed=1)
    d, fixed = diagnose(NOMINAL, log.run())
    assert d.offset_s == pytest.approx(0.25, abs=0.01)
    assert not d.offset_corrected and any("not corrected" in n for n in d.notes)
    d2, fixed = diagnose(NOMINAL, log.run(), correct_offset=True)
    assert d2.offset_corrected
    before = compare(NOMINAL, log.run())
    after = compare(NOMINAL, fixed)
    assert after.metrics["ate_m"] < 0.5 * before.metrics["ate_m"]


def test_gaps_and_dropouts_are_reported_and_screened():
    log = realistic_log(TRUE, duration=12.0, tracker_dropouts=((4.0, 5.3),), gaps=((8.0, 8.6),))
    d, _ = diagnose(NOMINAL, log.run())
    assert _overlaps(d.excluded_intervals_s, 4.0, 5.3)  # interpolated across: excluded
    assert any("gap of 1.3" in n for n in d.notes)


def test_stream_stats_finds_bunched_and_backward_stamps():
    t = np.repeat(np.arange(10) * 0.1, 5) + np.tile(np.arange(5) * 1e-6, 10)
    s = stream_stats(t)
    assert s["bunched"] and s["bunched_fraction"] > 0.7
    assert s["rate_hz"] == pytest.approx(50 / 0.9 * 0.98, rel=0.05)
    back = stream_stats([0.0, 0.1, 0.05, 0.2, 0.3])
    assert back["non_monotonic"] == 1


def test_slip_episode_is_found():
    log = realistic_log(TRUE, duration=16.0, slip=((6.0, 7.0, 2, 0.4),), seed=2)
    d, _ = diagnose(NOMINAL, log.run())
    assert d.slip_intervals_s and _overlaps(d.slip_intervals_s, 6.0, 7.0)
    assert all(lo < 7.0 + d.window_s and hi > 6.0 - d.window_s for lo, hi in d.slip_intervals_s)


def test_heading_jitter_does_not_add_up_to_rotation():
    # A forward-only run with 0.5° of tracker yaw jitter at 170 Hz: Σ|Δψ| per sample would
    # be ≈ N · 2σ/√π ≈ 13 rad; on 0.1 s samples it stays near the truth (0).
    log = realistic_log(TRUE, excitation="forward", duration=20.0,
                        tracker_noise=(3e-4, math.radians(0.5)))  # fmt: skip
    c = compare(NOMINAL, log.run())
    assert c.rotation_rad < 2.5


def test_segment_ratio_only_above_the_noise():
    # Forward only: strafe and rotation windows do not exist or carry only noise; no ratio
    # may come out of the rounding residue of the model's motion.
    log = realistic_log(TRUE, excitation="forward", duration=10.0)
    d, run = diagnose(NOMINAL, log.run())
    c = compare(NOMINAL, run, noise=(d.quantisation_rad, *d.jitter))
    for name, entry in c.segments.items():
        if entry["speed_ratio"] is not None:
            assert name == "forward"
            assert 0.9 < entry["speed_ratio"] < 1.1


def test_verify_mounting_check_uses_the_window_and_the_screening():
    # A healthy robot, the course's defects: unscreened 0.1 s windows make the check fail
    # to conclude (the corrupt stretch and the 2.3° offset dominate its residual); verify's
    # own check — same window, screening and corrected ground truth — finds the mounting
    # matches.
    from mecanum.jobs import VerifyJob
    from mecanum.verify.mounting import check_mounting

    run = course_log(NOMINAL, seed=3).run()
    assert check_mounting(NOMINAL, run).verdict != "matches"
    found = VerifyJob(robot=NOMINAL, log=run).run().value
    assert found.mounting.verdict == "matches"
    window = found.diagnostics.window_s
    assert found.mounting.windows <= run.duration / window + 1


def test_slip_signal_of_a_rigid_robot_is_its_quantisation_floor():
    # The course data's slip signal was mostly encoder quantisation: the diagnostics say
    # how much. For a robot that rolls without slip the two agree (to the 10 % by which
    # 1000 samples of a uniform error scatter and the ends of the central differences).
    run = realistic_log(NOMINAL, duration=20.0, counts_per_rev=1024.0, seed=4).run()
    d, run = diagnose(NOMINAL, run)
    rms = compare(NOMINAL, run).to_dict()["slip"]["rms_rad_s"]
    assert rms[0] == pytest.approx(d.slip_quantisation_rms_rad_s[0], rel=0.1)
