"""Logs as they come: generated logs written as CSV, ROS 2 and ROS 1 bags, read back.

The writers of mecanum.io.log_write and the readers must agree on every stream; counts,
units and time sources are read as the flags say, and bad input is refused with a message
naming the topic, column or flag (exit 2, nothing written).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cli_support import assert_input_error
from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import preset
from mecanum.io.log_write import write_log_bag, write_log_csv
from mecanum.io.measured import load_measured_run
from mecanum.verify.logs import course_log, realistic_log

ROBOT = preset("competition")
CPR = 4096.0
#: Bag stamps are whole nanoseconds: times agree to 1 ns, interpolated poses to what
#: 1 ns of motion at 0.3 m/s moves (far below 1e-9 m).
TIME_TOL = 2e-9


@pytest.fixture(scope="module")
def log():
    return course_log(ROBOT, duration=6.0, velocity_unit="motor_rpm")


@pytest.fixture(scope="module")
def files(log, tmp_path_factory):
    d = tmp_path_factory.mktemp("logs")
    return {
        "ros1": write_log_bag(d / "run.bag", log, ros=1),
        "ros2": write_log_bag(d / "run2", log, ros=2, storage="mcap"),
        "csv": write_log_csv(d / "run.csv", log),
        "dir": d,
    }


@pytest.mark.parametrize("kind", ["ros1", "ros2"])
def test_bags_read_back_counts_and_motor_rpm(files, log, kind):
    run_ = load_measured_run(files[kind], ROBOT, counts_per_rev=CPR, velocity_unit="motor_rpm")
    ref = log.run()
    assert run_.meta["format"] == ("rosbag1" if kind == "ros1" else "rosbag2")
    np.testing.assert_allclose(run_.t, ref.t, atol=TIME_TOL)
    np.testing.assert_allclose(run_.phi, ref.phi, rtol=0, atol=1e-12)  # counts · 2π / N
    np.testing.assert_allclose(run_.pose[:, :2], ref.pose[:, :2], atol=1e-8)
    # Motor rpm through the gear ratio give the wheel rates the generator made.
    k = int(np.searchsorted(log.encoders.header, ref.meta["t0_s"]))
    w = log.encoders.velocity[k : k + ref.t.size] * math.pi / 30 / ROBOT.motor_of(0).gear_ratio
    np.testing.assert_allclose(run_.phidot, w, rtol=1e-12)
    assert run_.meta["streams"]["pose"]["rate_hz"] == pytest.approx(170, rel=0.01)
    assert run_.meta["streams"]["joints"]["rate_hz"] == pytest.approx(50, rel=1e-6)


def test_csv_counts_read_with_counts_per_rev(files, log):
    run_ = load_measured_run(files["csv"], ROBOT, counts_per_rev=CPR)
    assert run_.meta["counts_per_rev"] == CPR
    ratio = run_.phi / (2 * math.pi / CPR)
    np.testing.assert_allclose(ratio, np.round(ratio), atol=1e-9)  # whole counts


def test_counts_without_counts_per_rev_are_refused(files):
    with pytest.raises(DataFormatError, match=r"look like encoder counts: give --counts-per-rev"):
        load_measured_run(files["ros1"], ROBOT)
    with pytest.raises(DataFormatError, match=r"'phi1_counts' holds encoder counts.*--counts-per"):
        load_measured_run(files["csv"], ROBOT)
    with pytest.raises(InputError, match=r"velocity unit 'furlong' cannot be read"):
        load_measured_run(files["ros2"], ROBOT, counts_per_rev=CPR, velocity_unit="furlong")


def test_receive_time_sees_the_bunched_stamps(tmp_path):
    lg = realistic_log(ROBOT, duration=4.0, bunching=0.1, excitation="forward")
    bag = write_log_bag(tmp_path / "b.bag", lg, ros=1)
    header = load_measured_run(bag, ROBOT, counts_per_rev=CPR)
    received = load_measured_run(bag, ROBOT, counts_per_rev=CPR, time_source="receive")
    assert not header.meta["streams"]["joints"]["bunched"]
    assert received.meta["streams"]["joints"]["bunched"]


def test_cli_bad_inputs_name_the_flag_topic_and_column(capsys, files):
    tmp = files["dir"]
    out = str(tmp / "out")
    assert_input_error(
        capsys, tmp, "verify", "--robot", "competition", "--log", str(files["ros1"]),
        "--out", out, expect="--counts-per-rev",
    )  # fmt: skip
    assert_input_error(
        capsys, tmp, "verify", "--robot", "competition", "--log", str(files["csv"]),
        "--out", out, expect="'phi1_counts'", lines=4,
    )  # fmt: skip
    assert_input_error(
        capsys, tmp, "verify", "--robot", "competition", "--log", str(files["ros1"]),
        "--counts-per-rev", "4096", "--velocity-unit", "furlong", "--out", out,
        expect="--velocity-unit 'furlong' cannot be read",
    )  # fmt: skip
    assert_input_error(
        capsys, tmp, "verify", "--robot", "competition", "--log", str(files["ros1"]),
        "--counts-per-rev", "4096", "--joint-topic", "/wheels", "--out", out,
        expect="no topic '/wheels'",
    )  # fmt: skip


def test_a_receive_time_offset_of_6_s_is_found_and_corrected(tmp_path):
    # The older release of the course data: the tracker's messages received 6 s late.
    from mecanum.verify.diagnostics import diagnose

    lg = realistic_log(ROBOT, duration=30.0, receive_offset=6.0, seed=3)
    bag = write_log_bag(tmp_path / "late.bag", lg, ros=1)
    header = load_measured_run(bag, ROBOT, counts_per_rev=CPR)
    assert header.meta["streams"]["pose"]["receive_minus_header_s"] == pytest.approx(6.0, abs=1e-3)
    received = load_measured_run(bag, ROBOT, counts_per_rev=CPR, time_source="receive")
    d, fixed = diagnose(ROBOT, received, correct_offset=True)
    assert d.offset_s == pytest.approx(6.0, abs=0.02)  # one encoder period
    assert any("received 6 s after" in n for n in d.notes)
    d2, _ = diagnose(ROBOT, fixed)
    assert abs(d2.offset_s) < 0.02
