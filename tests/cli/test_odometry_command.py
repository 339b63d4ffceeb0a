"""``mecanum odometry``: dead reckoning and estimation over CSV logs and ROS 2 bags."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_support import assert_input_error, run
from mecanum.benchmarks.estimation import drive_run
from mecanum.io.results import read_timeseries_csv, write_timeseries_csv

#: The issue's targets with fixes [m] (tests/estimation/test_drive_run.py checks the library).
RMS_TARGET = 0.015
SHORT = 1601  # samples in 8 s at 200 Hz


@pytest.fixture(scope="module")
def drive():
    return drive_run(0)


@pytest.fixture(scope="module")
def files(drive, tmp_path_factory):
    d = tmp_path_factory.mktemp("odometry")
    cols = {"t_s": drive.t}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = drive.phi[:, i]
    write_timeseries_csv(d / "full.csv", {**cols, "gyro_psi_rad": drive.gyro}, {"kind": "log"})
    # the first 8 s (the first slip is at 6–7.5 s) for the tests without fixes
    k = slice(0, SHORT)
    cols = {name: c[k] for name, c in cols.items()}
    gyro = drive.gyro[k]
    write_timeseries_csv(d / "enc.csv", {**cols, "gyro_psi_rad": gyro}, {"kind": "log"})
    rate = np.gradient(gyro, cols["t_s"])
    write_timeseries_csv(d / "imu.csv", {**cols, "imu_psidot_rad_s": rate}, {"kind": "log"})
    truth = {"x_m": drive.truth[k, 0], "y_m": drive.truth[k, 1], "psi_rad": drive.truth[k, 2]}
    write_timeseries_csv(d / "truth.csv", {**cols, **truth}, {"kind": "log"})
    fx = np.array([(f[0], *f[2], f[1]) for f in drive.fixes])
    names = ("t_s", "x_m", "y_m", "psi_rad", "t_received_s")
    write_timeseries_csv(d / "fixes.csv", dict(zip(names, fx.T, strict=True)), {"kind": "fixes"})
    return d


def errors(path, drive):
    out = read_timeseries_csv(path)
    n = out["t_s"].size
    e = np.hypot(out["x_m"] - drive.truth[:n, 0], out["y_m"] - drive.truth[:n, 1])
    return float(np.sqrt(np.mean(e**2))), out


def test_dead_reckoning_with_the_gyro_and_slip_left_out(capsys, files, drive, tmp_path):
    out = tmp_path / "o.csv"
    code, stdout, err = run(capsys, "odometry", "--robot", "competition", "--log",
                            str(files / "enc.csv"), "--out", str(out))  # fmt: skip
    assert code == 0, err
    assert "gyro (column gyro_psi_rad)" in stdout and "wheel(s) 2 named" in stdout
    rms, cols = errors(out, drive)
    assert list(cols) == ["t_s", "x_m", "y_m", "psi_rad", "slip", "slip_wheel"]
    assert rms < 0.05  # wheels + gyro alone, the slip left out
    sidecar = json.loads(out.with_name("o.csv.json").read_text())
    assert sidecar["estimation"]["slip_episodes_s"][0][0] == pytest.approx(6.015)
    assert sidecar["subcommand"] == "odometry"


def test_fixes_fused_as_they_arrive(capsys, files, drive, tmp_path):
    out = tmp_path / "o.csv"
    code, stdout, err = run(
        capsys, "odometry", "--robot", "competition", "--log", str(files / "full.csv"),
        "--fixes", str(files / "fixes.csv"), "--state-std", "0.003", "0.003", "0.002",
        "--fix-std", "0.03", "0.03", "0.02", "--out", str(out),
    )  # fmt: skip
    assert code == 0, err
    assert "180 fixes (9 rejected)" in stdout
    rms, cols = errors(out, drive)
    assert rms <= RMS_TARGET and "x_odom_m" in cols


def test_the_kalman_form(capsys, files, drive, tmp_path):
    out = tmp_path / "k.csv"
    code, _, err = run(
        capsys, "odometry", "--robot", "competition", "--log", str(files / "full.csv"),
        "--fixes", str(files / "fixes.csv"), "--state-std", "0.01", "0.01", "0.01",
        "--fix-std", "0.03", "0.03", "0.02", "--process-std", "0.002", "0.001", "0.003",
        "--out", str(out),
    )  # fmt: skip
    assert code == 0, err
    rms, _ = errors(out, drive)
    assert rms <= RMS_TARGET
    sidecar = json.loads(out.with_name("k.csv.json").read_text())
    assert sidecar["estimation"]["filter"] == "kalman"


def test_a_yaw_rate_is_integrated_and_ground_truth_scores(capsys, files, tmp_path):
    code, stdout, err = run(capsys, "odometry", "--robot", "competition", "--log",
                            str(files / "imu.csv"), "--out", str(tmp_path / "a.csv"))  # fmt: skip
    assert code == 0 and "yaw rate integrated" in stdout, err
    code, stdout, err = run(capsys, "odometry", "--robot", "competition", "--log",
                            str(files / "truth.csv"), "--out", str(tmp_path / "b.csv"))  # fmt: skip
    assert code == 0 and "against the log's ground truth" in stdout
    assert "no gyro in the log" in err  # a warning, not an error


def test_a_ros2_bag(capsys, drive, tmp_path):
    from mecanum.io.measured import write_rosbag
    from mecanum.verify.measured import MeasuredRun

    k = slice(0, 800)  # 4 s are enough for the bag path
    run_ = MeasuredRun(t=drive.t[k], phi=drive.phi[k], yaw_rate=np.gradient(drive.gyro, drive.t)[k])
    bag = write_rosbag(tmp_path / "bag", run_, joints=["fl", "fr", "rl", "rr"])
    code, stdout, err = run(
        capsys,
        "odometry",
        "--robot",
        "competition",
        "--log",
        str(bag),
        "--joints",
        "fl",
        "fr",
        "rl",
        "rr",
        "--out",
        str(tmp_path / "o.csv"),
    )
    assert code == 0, err
    assert "yaw rate integrated" in stdout


@pytest.mark.parametrize(
    "extra, expect",
    [
        (("--fixes", "{d}/nothing.csv"), "--fixes {d}/nothing.csv: no such file"),
        (("--state-std", "1", "2"), "--state-std takes 3 values"),
        (("--process-std", "1", "2"), "--process-std takes 3 values"),
        (("--fix-std", "0.1", "-1", "0.1"), "--fix-std must be > 0"),
        (("--gate", "2", "--no-gate"), "--gate and --no-gate exclude each other"),
        (("--encoder-std", "abc"), "--encoder-std must be a number [rad], got 'abc'"),
    ],
)
def test_bad_input(capsys, files, tmp_path, extra, expect):
    extra = [e.format(d=files) for e in extra]
    assert_input_error(capsys, tmp_path, "odometry", "--robot", "competition", "--log",
                       str(files / "enc.csv"), *extra, "--out", str(tmp_path / "o.csv"),
                       expect=expect.format(d=files))  # fmt: skip


def test_bad_logs(capsys, tmp_path):
    bad = tmp_path / "in"
    bad.mkdir()
    (bad / "back.csv").write_text(
        "t_s,phi1_rad,phi2_rad,phi3_rad,phi4_rad\n0,0,0,0,0\n0.1,1,1,1,1\n0.05,2,2,2,2\n"
    )
    assert_input_error(capsys, tmp_path, "odometry", "--robot", "competition", "--log",
                       str(bad / "back.csv"), "--out", str(tmp_path / "o.csv"),
                       expect="does not increase")  # fmt: skip
    (bad / "five.csv").write_text(
        "t_s,phi1_rad,phi2_rad,phi3_rad,phi4_rad,phi5_rad\n0,0,0,0,0,0\n1,1,1,1,1,1\n"
    )
    assert_input_error(capsys, tmp_path, "odometry", "--robot", "competition", "--log",
                       str(bad / "five.csv"), "--out", str(tmp_path / "o.csv"),
                       expect="the robot has 4 wheels")  # fmt: skip
    (bad / "fixes.csv").write_text("t_s,x_m,y_m\n0,0,0\n")
    (bad / "ok.csv").write_text("t_s,phi1_rad,phi2_rad,phi3_rad,phi4_rad\n0,0,0,0,0\n1,1,1,1,1\n")
    assert_input_error(capsys, tmp_path, "odometry", "--robot", "competition", "--log",
                       str(bad / "ok.csv"), "--fixes", str(bad / "fixes.csv"), "--out",
                       str(tmp_path / "o.csv"), expect="missing column(s) psi_rad")  # fmt: skip
