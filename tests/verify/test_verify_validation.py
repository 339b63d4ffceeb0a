"""Hold-out validation: the calibrated model applied to other runs (``--validate``).

Issue 14: on runs with the defects of the course data (counts, a 2.3° tracker offset, a
corrupt stretch, 50 Hz), a model calibrated on one run and validated on two others has a
median RPE within 1.5× of the one calibrated on clean data.
"""

from __future__ import annotations

import json
import statistics

import pytest

from cli_support import assert_input_error, run
from mecanum.geometry import preset
from mecanum.io.log_write import write_log_bag, write_log_csv
from mecanum.jobs import VerifyJob
from mecanum.verify.calibrate import apply_parameters
from mecanum.verify.logs import course_log, realistic_log

NOMINAL = preset("competition")
TRUE = apply_parameters(NOMINAL, {"radius_1": 0.0762 * 0.98, "radius_3": 0.0762 * 1.015,
                                  "l1": 0.205})  # fmt: skip
DURATION = 16.0
#: The issue's bound on the median RPE of the model calibrated on the defective run,
#: against the one calibrated on clean data.
RPE_RATIO = 1.5


@pytest.fixture(scope="module")
def held_out():
    return [course_log(TRUE, seed=s, duration=DURATION).run(source=f"v{s}") for s in (13, 14)]


def _median_rpe(log, held_out) -> float:
    job = VerifyJob(robot=NOMINAL, log=log, calibrate=True, validate=tuple(held_out),
                    validate_sources=("v13", "v14"))  # fmt: skip
    found = job.run().value
    assert [v.source for v in found.validation] == ["v13", "v14"]
    return statistics.median(
        v.comparison.metrics["rpe_per_metre"]["translation_median_m"] for v in found.validation
    )


def test_calibrated_on_course_data_validates_like_clean(held_out):
    defective = course_log(TRUE, seed=11, duration=DURATION).run()
    clean = realistic_log(TRUE, duration=DURATION, seed=12, counts_per_rev=None,
                          tracker_noise=(1e-5, 1e-5)).run()  # fmt: skip
    nominal = statistics.median(
        VerifyJob(robot=NOMINAL, log=r)
        .run()
        .value.comparison.metrics["rpe_per_metre"]["translation_median_m"]
        for r in held_out
    )
    rpe_defective = _median_rpe(defective, held_out)
    rpe_clean = _median_rpe(clean, held_out)
    assert rpe_defective <= RPE_RATIO * rpe_clean
    assert rpe_clean < 0.5 * nominal  # the calibration matters on these runs


def test_cli_reads_a_ros1_bag_of_counts_and_validates(capsys, tmp_path):
    # One command line (the report's figures cost seconds): a ROS 1 bag of counts in motor
    # rpm with the course's defects, calibrated and validated on a CSV of another run.
    log = course_log(TRUE, seed=11, duration=8.0, velocity_unit="motor_rpm")
    write_log_bag(tmp_path / "cal.bag", log, ros=1)
    write_log_csv(tmp_path / "other.csv", course_log(TRUE, seed=13, duration=8.0))
    out = tmp_path / "out"
    code, stdout, err = run(
        capsys, "verify", "--robot", "competition", "--log", str(tmp_path / "cal.bag"),
        "--counts-per-rev", "4096", "--velocity-unit", "motor_rpm", "--calibrate",
        "--validate", str(tmp_path / "other.csv"), "--out", str(out),
    )  # fmt: skip
    assert code == 0, err
    assert "data: ground truth:" in stdout  # the corrupt stretch, said in words
    assert "tracked heading" in stdout  # the 2.3° offset, identified and corrected
    assert "validation " in stdout
    top = json.loads((out / "metrics.json").read_text())
    assert top["ground_truth"]["excluded_intervals_s"]
    assert top["ground_truth"]["heading_offset_rad"] == pytest.approx(0.0401, abs=0.0035)
    assert top["diagnostics"]["encoder_quantisation_source"] == "counts_per_rev"
    header = (out / "odometry.csv").read_text().splitlines()[0]
    assert header == "t_s,x_m,y_m,psi_rad,x_true_m,y_true_m,psi_true_rad,excluded"
    metrics = json.loads((out / "validation" / "other" / "metrics.json").read_text())
    assert metrics["comparison"]["rpe_per_metre"]["pairs"] > 0
    assert metrics["ground_truth"]["offsets_identified"] is True
    rows = (out / "validation" / "other" / "odometry.csv").read_text().splitlines()
    assert rows[0].endswith(",excluded") and len(rows) > 100


def test_cli_validate_needs_calibrate(capsys, tmp_path):
    log = course_log(TRUE, seed=11, duration=4.0)
    write_log_csv(tmp_path / "cal.csv", log)
    assert_input_error(
        capsys, tmp_path, "verify", "--robot", "competition", "--log",
        str(tmp_path / "cal.csv"), "--counts-per-rev", "4096", "--validate",
        str(tmp_path / "cal.csv"), "--out", str(tmp_path / "out"),
        expect="--validate applies the calibrated model: needs --calibrate",
    )  # fmt: skip
