"""The mounting check: faults injected into synthetic runs are found and named.

The runs are built here, independently of the code under test: a "short logged test" of
constant-twist segments (forward, sideways, turning, a combination), the pose in closed
form (the arc of a constant twist), the wheel angles from the Jacobian of the robot *as
it really is* (``KinematicModel`` of a robot with mirrored rollers, rows permuted for
swapped cables, negated for inverted motors), plus seeded noise of a real testbed. The
expected findings follow from the conventions' table of wheel rates (docs/conventions.md).
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from cli_support import run as cli
from mecanum.errors import InputError
from mecanum.geometry import preset
from mecanum.io.measured import write_measured_csv
from mecanum.io.robot_file import load_robot
from mecanum.kinematics import KinematicModel
from mecanum.verify.measured import MeasuredRun
from mecanum.verify.mounting import check_mounting, detectable_faults

THESIS = preset("thesis")  # l = 0.1 m, d = 0.05 m, R = 0.01 m, δ = (45, −45, −45, 45)°
#: Encoder noise [rad], motion-capture position noise [m] and heading noise [rad]: a
#: 1000-count encoder and a lab motion-capture system.
NOISE = (2e-3, 2e-4, 2e-3)
#: The short test run: (duration [s], vx [m/s], vy [m/s], ω [rad/s]).
FULL_RUN = [(1.0, 0.1, 0, 0), (1.0, 0, 0.1, 0), (1.0, 0, 0, 1.0), (1.0, 0.05, 0.05, 0.5)]
FORWARD_ONLY = [(3.0, 0.1, 0, 0)]
#: The noise above leaves ~5 % of the wheel motion unexplained (mostly the heading noise
#: over the 0.1 s windows); a fault leaves more than 30 %.
NOISE_FLOOR = 0.1


def arc(pose0, twist, tau):
    """Pose after time tau of the constant body twist (vx, vy, ω) from pose0 (closed form)."""
    vx, vy, w = twist
    if w != 0:
        a = (vx * np.sin(w * tau) - vy * (1 - np.cos(w * tau))) / w
        b = (vx * (1 - np.cos(w * tau)) + vy * np.sin(w * tau)) / w
    else:
        a, b = vx * tau, vy * tau
    c, s = math.cos(pose0[2]), math.sin(pose0[2])
    return np.column_stack([pose0[0] + c * a - s * b, pose0[1] + s * a + c * b, pose0[2] + w * tau])


def logged_run(
    robot,
    segments=FULL_RUN,
    *,
    channels=None,
    inverted=(),
    mirrored=(),
    scale=None,
    noise=NOISE,
    pose=True,
    rate=100.0,
    seed=1,
) -> MeasuredRun:
    """What the software logs on a robot with the given faults (1-based wheel numbers).

    channels[j] (0-based) is the physical wheel on channel j; ``inverted`` channels read
    with the opposite sign; ``mirrored`` wheel positions carry the other hand's rollers.
    """
    n = robot.n_wheels
    wheels = [
        replace(w, roller_angle=-w.roller_angle) if k + 1 in mirrored else w
        for k, w in enumerate(robot.wheels)
    ]
    J = KinematicModel(replace(robot, wheels=tuple(wheels))).jacobian
    order = list(range(n)) if channels is None else list(channels)
    sign = np.array([-1.0 if j + 1 in inverted else 1.0 for j in range(n)])
    J_log = J[order] * sign[:, None] * (1.0 if scale is None else np.asarray(scale)[:, None])
    duration = sum(s[0] for s in segments)
    t = np.arange(round(duration * rate) + 1) / rate
    poses, integral = np.zeros((t.size, 3)), np.zeros((t.size, 3))
    p0, i0, start = np.zeros(3), np.zeros(3), 0.0
    for d, *twist in segments:
        sel = (t >= start - 1e-9) & (t <= start + d + 1e-9)
        tau = t[sel] - start
        poses[sel] = arc(p0, twist, tau)
        integral[sel] = i0 + np.outer(tau, twist)
        p0, i0, start = poses[sel][-1].copy(), integral[sel][-1].copy(), start + d
    rng = np.random.default_rng(seed)
    phi = integral @ J_log.T + rng.normal(0, noise[0], (t.size, n))
    measured = poses + rng.normal(0, 1, poses.shape) * [noise[1], noise[1], noise[2]]
    return MeasuredRun(t=t, phi=phi, pose=measured if pose else None, source="synthetic")


# -- with ground truth: each fault found and named ------------------------------------------


FAULTS = [
    # (faults, best hypothesis 1-based, words the finding must contain)
    ({}, ([1, 2, 3, 4], [], []), "the mounting matches the robot file"),
    (
        {"channels": [0, 2, 1, 3]},
        ([1, 3, 2, 4], [], []),
        "wheels 2 (front_right) and 3 (rear_left) are swapped",
    ),
    (
        {"channels": [1, 0, 2, 3]},
        ([2, 1, 3, 4], [], []),
        "wheels 1 (front_left) and 2 (front_right) are swapped",
    ),
    (
        {"inverted": (4,)},
        ([1, 2, 3, 4], [4], []),
        "wheel 4 (rear_right) turns the wrong way: invert its motor direction",
    ),
    (
        {"inverted": (2, 4)},
        ([1, 2, 3, 4], [2, 4], []),
        "wheels 2 (front_right) and 4 (rear_right) turn the wrong way",
    ),
    (
        {"mirrored": (1, 2, 3, 4)},
        ([1, 2, 3, 4], [], [1, 2, 3, 4]),
        "the rollers are mounted in O instead of X",
    ),
    (
        {"mirrored": (3,)},
        ([1, 2, 3, 4], [], [3]),
        "wheel 3 (rear_left) has rollers of the wrong hand",
    ),
    (
        {"channels": [3, 1, 2, 0], "inverted": (2,)},
        ([4, 2, 3, 1], [2], []),
        "wheels 1 (front_left) and 4 (rear_right) are swapped",
    ),
]


@pytest.mark.parametrize(("faults", "best", "words"), FAULTS)
def test_each_fault_is_found_and_named(faults, best, words):
    report = check_mounting(THESIS, logged_run(THESIS, **faults))
    assert report.verdict == ("matches" if not faults else "fault"), report.describe()
    assert report.ok is (not faults)
    b = report.best.to_dict()
    assert (b["channels"], b["inverted_wheels"], b["mirrored_wheels"]) == best
    assert words in report.findings[0], report.describe()
    assert report.residual < NOISE_FLOOR
    assert report.runner_up_residual > 2 * NOISE_FLOOR  # the clear margin
    json.dumps(report.to_dict(), allow_nan=False)


def test_noisier_runs():
    # Three times the noise (~15 % unexplained): still found. Five times (~26 %): the run
    # no longer proves it, but the most likely explanation is still the right one.
    noisy = tuple(3 * x for x in NOISE)
    report = check_mounting(THESIS, logged_run(THESIS, channels=[0, 2, 1, 3], noise=noisy))
    assert report.verdict == "fault" and report.best.channels == (0, 2, 1, 3)
    noisier = tuple(5 * x for x in NOISE)
    report = check_mounting(THESIS, logged_run(THESIS, inverted=(4,), noise=noisier))
    assert report.best.inverted == (False, False, False, True)
    assert report.verdict in ("fault", "inconclusive")


def test_fixtures_of_the_docs():
    # tests/data/measured (README.md there): the thesis robot with wheels 2 and 3 swapped
    # (CSV) and with wheel 4 inverted (bag, ground truth in /tf), 1000-count encoders.
    from mecanum.io.measured import load_measured_run

    data = Path(__file__).parents[1] / "data" / "measured"
    report = check_mounting(THESIS, load_measured_run(data / "swapped_2_3.csv", THESIS))
    assert report.verdict == "fault" and report.best.channels == (0, 2, 1, 3)
    pytest.importorskip("rosbags")
    bag = load_measured_run(data / "inverted_4_bag", THESIS, tf_frames=("world", "base_link"))
    report = check_mounting(THESIS, bag)
    assert report.verdict == "fault" and report.best.inverted == (False, False, False, True)


def test_combined_fault_names_every_part():
    report = check_mounting(THESIS, logged_run(THESIS, channels=[3, 1, 2, 0], inverted=(2,)))
    text = report.describe()
    assert "wheel 2 (front_right) turns the wrong way" in text


@pytest.mark.parametrize(
    "robot",
    [load_robot(Path(__file__).parents[1] / "data" / "asymmetric_robot.toml"), preset("nexus100")],
)
def test_other_robots_x_versus_o(robot):
    # The asymmetric robot has G off-centre; nexus100 has l = d, where mirrored rollers leave
    # no yaw control at all (docs/conventions.md): both are told from the robot file.
    report = check_mounting(robot, logged_run(robot, mirrored=(1, 2, 3, 4)))
    assert report.verdict == "fault", report.describe()
    assert "O instead of X" in report.findings[0]
    assert check_mounting(robot, logged_run(robot)).ok


def test_wrong_scale_is_warned():
    # Wheel 1's encoder counts 25 % too many (a wrong gear ratio in the robot file).
    report = check_mounting(
        THESIS, logged_run(THESIS, scale=[1.25, 1, 1, 1], noise=(1e-4, 1e-5, 1e-4))
    )
    assert report.verdict == "matches", report.describe()
    warning = [f for f in report.findings if "times what the robot file predicts" in f]
    assert len(warning) == 1 and "wheel 1 (front_left) turns 1.25 times" in warning[0]


# -- runs that do not excite enough motion --------------------------------------------------


def test_forward_only_cannot_tell_x_from_o_or_swaps():
    report = check_mounting(THESIS, logged_run(THESIS, FORWARD_ONLY))
    assert report.verdict == "inconclusive" and not report.ok
    assert report.best.is_identity
    text = report.describe()
    assert "cannot rule out swapped wheels, mirrored rollers (X versus O)" in text
    assert "add sideways driving and turning to the test run" in text
    # The same run with the rollers really mirrored looks exactly the same.
    mirrored = check_mounting(THESIS, logged_run(THESIS, FORWARD_ONLY, mirrored=(1, 2, 3, 4)))
    assert mirrored.verdict == "inconclusive" and mirrored.best.is_identity


def test_forward_only_still_sees_an_inverted_motor():
    report = check_mounting(THESIS, logged_run(THESIS, FORWARD_ONLY, inverted=(3,)))
    assert report.best.to_dict()["inverted_wheels"] == [3]
    assert "wheel 3 (rear_left) turns the wrong way" in report.findings[0]


def test_what_each_motion_can_tell():
    # From the conventions' table: forward turns every wheel +1, strafing left gives
    # (−1, +1, +1, −1), turning (−1, +1, −1, +1)·k; the mirrored robot strafes the
    # other way and turns at (l − d)/(l + d) of the rate.
    forward = detectable_faults(THESIS, [0.1, 0, 0])
    assert all(forward[f"invert {i}"] for i in range(1, 5))
    assert not any(v for k, v in forward.items() if k.startswith(("swap", "hand", "mirror")))
    strafe = detectable_faults(THESIS, [0, 0.1, 0])
    assert strafe["mirror all"] and strafe["swap 1-2"] and strafe["swap 1-3"]
    assert not strafe["swap 1-4"] and not strafe["swap 2-3"]  # diagonal pairs strafe alike
    turn = detectable_faults(THESIS, [0, 0, 1.0])
    assert turn["mirror all"] and turn["swap 1-2"] and turn["swap 1-4"]
    assert not turn["swap 1-3"] and not turn["swap 2-4"]  # same side turns alike


# -- without ground truth: the consistency of redundant wheels ------------------------------


def test_without_ground_truth_an_inverted_wheel_is_seen():
    report = check_mounting(THESIS, logged_run(THESIS, inverted=(3,), pose=False))
    assert report.verdict == "fault" and not report.ground_truth
    assert "wheel 3 (rear_left) turns the wrong way" in report.findings[0]


def test_without_ground_truth_x_versus_o_cannot_be_seen():
    for faults in ({}, {"mirrored": (1, 2, 3, 4)}):
        report = check_mounting(THESIS, logged_run(THESIS, pose=False, **faults))
        assert report.verdict == "inconclusive" and report.best.is_identity
        text = report.describe()
        assert "no fault found" in text and "mirrored rollers (X versus O)" in text
        assert "log a ground-truth pose" in text


def test_three_wheels_without_ground_truth_tell_nothing():
    kiwi = preset("kiwi")
    report = check_mounting(kiwi, logged_run(kiwi, pose=False))
    assert report.verdict == "inconclusive"
    assert "no redundant wheel" in report.describe()
    # With ground truth the omni wheels' faults are found (their hand does not matter).
    report = check_mounting(kiwi, logged_run(kiwi, inverted=(2,)))
    assert report.verdict == "fault" and report.best.to_dict()["inverted_wheels"] == [2]


def test_bad_input():
    run = logged_run(THESIS)
    with pytest.raises(InputError, match="the run has 4 wheels, robot 'kiwi' has 3"):
        check_mounting(preset("kiwi"), run)
    still = MeasuredRun(t=[0.0, 1.0], phi=np.zeros((2, 4)), source="still.csv")
    with pytest.raises(InputError, match=r"still\.csv: the wheels do not turn"):
        check_mounting(THESIS, still)
    with pytest.raises(InputError, match="window"):
        check_mounting(THESIS, run, window=0)


# -- the command line -----------------------------------------------------------------------


def test_cli_reports_the_fault(tmp_path, capsys):
    log = tmp_path / "log.csv"
    write_measured_csv(log, logged_run(THESIS, channels=[0, 2, 1, 3]))
    before = set(tmp_path.rglob("*"))
    code, out, err = cli(capsys, "mounting", "--robot", "thesis", "--log", str(log))
    assert (code, err) == (3, "")  # a fault found: exit 3 (issue 17, item 9)
    assert ": fault" in out.splitlines()[0]
    assert "wheels 2 (front_right) and 3 (rear_left) are swapped" in out
    code, out, err = cli(capsys, "mounting", "--log", str(log), "--json")
    assert code == 3 and json.loads(out)["best"]["channels"] == [1, 3, 2, 4]
    assert set(tmp_path.rglob("*")) == before  # the check writes nothing


def test_cli_reads_a_bag(tmp_path, capsys):
    pytest.importorskip("rosbags")
    from mecanum.io.measured import write_rosbag

    bag = write_rosbag(
        tmp_path / "bag",
        logged_run(THESIS, inverted=(4,)),
        joints=[f"{w.name}_joint" for w in THESIS.wheels],
        pose_type="tf",
    )
    code, out, err = cli(capsys, "mounting", "--log", str(bag), "--tf-frames", "world", "base_link")
    assert (code, err) == (3, ""), err  # a fault found: exit 3
    assert "wheel 4 (rear_right) turns the wrong way" in out


GOOD = "t_s,x_m,y_m,psi_rad,phi1_rad,phi2_rad,phi3_rad,phi4_rad\n"


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        ("t_s,x_m,y_m,psi_rad,phi1_rad,phi2_rad,phi4_rad\n0,0,0,0,0,0,0\n", "phi3_rad"),
        (GOOD + "0,0,0,0,0,0,0,0\n0,0,0,0,0,0,0,0\n", "line 3 (row 2), column 't_s'"),
        (GOOD + "0,0,0,0,0,0,0,0\n1,0,0,nan,0,0,0,0\n", "line 3 (row 2), column 'psi_rad'"),
        (GOOD.replace("x_m", "x_km") + "0,0,0,0,0,0,0,0\n", "column 'x_km'"),
    ],
)
def test_cli_bad_log_is_exit_2_one_line(tmp_path, capsys, text, expect):
    log = tmp_path / "log.csv"
    log.write_text(text)
    before = set(tmp_path.rglob("*"))
    code, out, err = cli(capsys, "mounting", "--log", str(log))
    assert code == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("mecanum: error: "), err
    assert str(log) in lines[0] and expect in lines[0]
    assert "Traceback" not in err
    assert set(tmp_path.rglob("*")) == before


def test_cli_bag_without_topics_and_bag_flags_on_csv(tmp_path, capsys):
    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    bag = tmp_path / "bag"
    with Writer(bag, version=9) as w:
        c = w.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        msg = store.types["std_msgs/msg/String"](data="hi")
        w.write(c, 1, store.serialize_cdr(msg, msg.__msgtype__))
    code, out, err = cli(capsys, "mounting", "--log", str(bag))
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert str(bag) in err and "no joint-state topic" in err and "/chatter" in err
    log = tmp_path / "log.csv"
    write_measured_csv(log, logged_run(THESIS))
    code, _, err = cli(capsys, "mounting", "--log", str(log), "--joints", "a", "b", "c", "d")
    assert code == 2 and "--joints: apply to ROS 2 bags only" in err
