"""Measured runs in: the measured-run CSV and ROS 2 bags (written here with rosbags itself).

Independent facts: unit conversions computed by hand (180° = π rad, 60 rpm = 2π rad/s);
bit-exact CSV round trips (shortest-repr floats); bags written message by message with
rosbags' own Writer and typestore, not with mecanum's writer, carrying closed-form linear
motions — which linear interpolation reproduces exactly — at rates that differ from the
joint states'.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mecanum.errors import DataFormatError, InputError
from mecanum.geometry import preset
from mecanum.io.measured import (
    is_rosbag,
    load_measured_run,
    read_measured_csv,
    read_rosbag,
    write_measured_csv,
    write_rosbag,
)
from mecanum.io.results import write_timeseries_csv
from mecanum.verify.measured import MeasuredRun

rosbags = pytest.importorskip("rosbags")
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

#: One conversion is one multiplication or division by a constant that is itself
#: rounded once (π/180, 2π/60): at most ~2 units in the last place, 4.5e-16 relative.
CONVERSION = dict(rtol=5e-16, atol=0.0)
#: Linear interpolation of a linear function is exact in exact arithmetic; in float64 the
#: interpolation weights and the products round: a few ulps of values of order 1.
LINEAR = dict(rtol=0.0, atol=1e-13)
#: A heading through a quaternion and atan2 and back: a few ulps of π.
QUATERNION = dict(rtol=0.0, atol=1e-14)

ROBOT = preset("thesis")
WHEELS = [w.name for w in ROBOT.wheels]  # front_left, front_right, rear_left, rear_right
STORE = get_typestore(Stores.ROS2_HUMBLE)
T = STORE.types
#: An absolute start time like a real bag's (2023-11-14), in ns.
EPOCH_NS = 1_700_000_000_000_000_000


def write_csv(tmp_path: Path, text: str, name: str = "log.csv") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def assert_bad_csv(tmp_path, text: str, *expect: str, n_wheels: int | None = None) -> str:
    p = write_csv(tmp_path, text)
    with pytest.raises(DataFormatError) as info:
        read_measured_csv(p, n_wheels=n_wheels)
    message = str(info.value)
    assert str(p) in message
    for part in expect:
        assert part in message, message
    return message


# -- CSV ------------------------------------------------------------------------------------


def test_csv_round_trip_is_bit_exact(tmp_path):
    rng = np.random.default_rng(7)
    n, k = 50, 4
    t = np.cumsum(rng.uniform(0.001, 0.02, n))
    run = MeasuredRun(
        t=t,
        phi=rng.normal(size=(n, k)) * 100,
        phidot=rng.normal(size=(n, k)) / 3,
        pose=np.column_stack([rng.normal(size=n), rng.normal(size=n), np.linspace(-2, 9, n)]),
        voltage=rng.normal(size=(n, k)),
        current=rng.normal(size=(n, k)) * 1e-7,
        yaw_rate=rng.normal(size=n),
        source="synthetic",
    )
    path = write_measured_csv(tmp_path / "run.csv", run)
    assert (tmp_path / "run.csv.json").is_file()
    back = read_measured_csv(path, n_wheels=k)
    for name in ("t", "phi", "phidot", "pose", "voltage", "current", "yaw_rate"):
        a, b = getattr(run, name), getattr(back, name)
        assert a.shape == b.shape and a.tobytes() == b.tobytes(), name
    assert back.meta["psi_unwrapped"] is False  # a continuous heading is left alone
    assert back.meta["ignored_columns"] == []


def test_units_are_converted_to_si(tmp_path):
    header = (
        "t_ms,x_mm,y_cm,psi_deg,phi1_deg,phi2_rev,phi3_rad,phidot1_rpm,phidot2_deg_s,"
        "phidot3_rev_s,U1_mV,U2_V,U3_V,I1_mA,I2_A,I3_A,imu_psidot_deg_s"
    )
    row0 = "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0"
    row1 = "250,1500,25,90,180,0.5,1,60,90,2,6000,1,1,250,1,1,180"
    run = read_measured_csv(write_csv(tmp_path, f"{header}\n{row0}\n{row1}\n"))
    np.testing.assert_array_equal(run.t, [0.0, 0.25])
    np.testing.assert_allclose(run.pose[1], [1.5, 0.25, math.pi / 2], **CONVERSION)
    np.testing.assert_allclose(run.phi[1], [math.pi, math.pi, 1.0], **CONVERSION)
    np.testing.assert_allclose(run.phidot[1], [2 * math.pi, math.pi / 2, 4 * math.pi], **CONVERSION)
    np.testing.assert_allclose(run.voltage[1], [6.0, 1.0, 1.0], **CONVERSION)
    np.testing.assert_allclose(run.current[1], [0.25, 1.0, 1.0], **CONVERSION)
    np.testing.assert_allclose(run.yaw_rate[1], math.pi, **CONVERSION)


@pytest.mark.parametrize(("column", "half"), [("t_us", "500000"), ("t_ns", "5e8"), ("t_s", "0.5")])
def test_time_units(tmp_path, column, half):
    p = write_csv(
        tmp_path,
        f"{column},phidot1_rad_s,phidot2_rad_s,phidot3_rad_s\n0,1,1,1\n{half},1,1,1\n",
    )
    np.testing.assert_array_equal(read_measured_csv(p).t, [0.0, 0.5])


def test_heading_is_unwrapped_on_read(tmp_path):
    # A tracker that wraps ψ into (−π, π]: 3.1 then −3.1 is a turn of +0.083 rad, not −6.2.
    text = "t_s,x_m,y_m,psi_rad,phi1_rad,phi2_rad,phi3_rad\n0,0,0,3.1,0,0,0\n1,0,0,-3.1,0,0,0\n"
    run = read_measured_csv(write_csv(tmp_path, text))
    np.testing.assert_allclose(run.pose[:, 2], [3.1, 2 * math.pi - 3.1], **CONVERSION)
    assert run.meta["psi_unwrapped"] is True


def test_other_columns_are_ignored_and_listed(tmp_path):
    # A simulation's CSV (mecanum inverse) reads as a measured run: its extra columns are
    # not part of the schema and are listed, not used.
    t = np.linspace(0, 1, 5)
    cols = {"t_s": t, "x_m": t, "y_m": 0 * t, "psi_rad": 0 * t, "xdot_m_s": 1 + 0 * t}
    cols.update({f"phi{i}_rad": 100 * t for i in range(1, 5)})
    cols["comment"] = 0 * t
    cols["x_ref"] = 0 * t  # a suffix that is not a unit: another quantity, not the pose
    write_timeseries_csv(tmp_path / "sim.csv", cols)
    run = read_measured_csv(tmp_path / "sim.csv", n_wheels=4)
    assert run.meta["ignored_columns"] == ["xdot_m_s", "comment", "x_ref"]
    np.testing.assert_array_equal(run.pose[:, 0], t)


GOOD = "t_s,x_m,y_m,psi_rad,phi1_rad,phi2_rad,phi3_rad,phi4_rad\n"


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        ("x_m,y_m,psi_rad,phi1_rad\n0,0,0,0\n", ["missing column t_s"]),
        ("t_s,phi1_rad,phi2_rad,phi4_rad\n0,0,0,0\n1,0,0,0\n", ["missing column(s) phi3_rad"]),
        ("t_s,x_m,y_m,phi1_rad\n0,0,0,0\n1,0,0,0\n", ["pose is incomplete", "psi_rad"]),
        ("t_s,x_km,y_m,psi_rad,phi1_rad\n0,0,0,0,0\n", ["'x_km'", "x_m, x_mm, x_cm"]),
        ("t_s,phi1_V\n0,0\n1,0\n", ["'phi1_V'", "phi1_rad, phi1_deg, phi1_rev"]),
        ("t_s,phidot1\n0,0\n1,0\n", ["'phidot1'", "has no unit", "phidot1_rad_s"]),
        ("t_s,psi_rad,x_m,y_m,psi_deg,phi1_rad\n0,0,0,0,0,0\n", ["'psi_rad' and 'psi_deg'"]),
        ("t_s,t_s,phi1_rad\n0,0,0\n", ["'t_s' appears more than once"]),
        ("t_s,,phi1_rad\n0,0,0\n1,0,0\n", ["column 2 of the header has no name"]),
        ("t_s,phi0_rad\n0,0\n1,0\n", ["'phi0_rad'", "numbered from 1"]),
        ("t_s,X_m,y_m,psi_rad,phi1_rad\n0,0,0,0,0\n", ["'X_m'", "case-sensitive"]),
        ("t_s,phi1_ticks\n0,0\n1,0\n", ["'phi1_ticks'", "phi1_rad, phi1_deg, phi1_rev"]),
        ("t_s,x_m,y_m,psi_rad\n0,0,0,0\n1,0,0,0\n", ["no wheel columns"]),
        (
            GOOD + "0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0\n0.2,0,nan,0,0,0,0,0\n",
            ["line 4 (row 3), column 'y_m'", "finite"],
        ),
        (GOOD + "0,0,0,0,0,0,0,0\n0.1,0,0,0,0,,0,0\n", ["line 3 (row 2), column 'phi2_rad'"]),
        (GOOD + "0,0,0,0,0,0,0,0\n0.1,0,0,0,0,abc,0,0\n", ["'abc' is not a number"]),
        (
            GOOD + "0,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0\n",
            ["line 4 (row 3), column 't_s'", "does not increase"],
        ),
        (GOOD + "0,0,0,0,0,0,0,0\n", ["at least 2 data rows"]),
        (GOOD.replace("t_s", "t_h") + "0,0,0,0,0,0,0,0\n", ["'t_h'", "t_s, t_ms, t_us, t_ns"]),
    ],
)
def test_bad_csv_names_file_and_column_or_row(tmp_path, text, expect):
    assert_bad_csv(tmp_path, text, *expect)


def test_wheel_count_is_checked_against_the_robot(tmp_path):
    text = "t_s,phi1_rad,phi2_rad,phi3_rad\n0,0,0,0\n1,0,0,0\n"
    assert_bad_csv(tmp_path, text, "missing column(s) phi4_rad", n_wheels=4)
    text5 = "t_s,phi1_rad,phi2_rad,phi3_rad,phi4_rad,phi5_rad\n0,0,0,0,0,0\n1,0,0,0,0,0\n"
    assert_bad_csv(tmp_path, text5, "wheel(s) 5", "4 wheels", n_wheels=4)


def test_header_problems_come_before_cell_problems(tmp_path):
    # A wrong unit is the likelier cause: it is reported even though a cell is bad too.
    message = assert_bad_csv(tmp_path, "t_s,x_km,phi1_rad\n0,abc,0\n", "'x_km'")
    assert "abc" not in message


def test_missing_file(tmp_path):
    with pytest.raises(DataFormatError, match="no such file"):
        read_measured_csv(tmp_path / "none.csv")


# -- ROS 2 bags written with rosbags directly -----------------------------------------------


def stamp(ns: int):
    return T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def header(ns: int, frame: str = "world"):
    return T["std_msgs/msg/Header"](stamp=stamp(ns), frame_id=frame)


def pose_msg(x: float, y: float, psi: float):
    P, Q = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"]
    return T["geometry_msgs/msg/Pose"](
        position=P(x=x, y=y, z=0.0),
        orientation=Q(x=0.0, y=0.0, z=math.sin(psi / 2), w=math.cos(psi / 2)),
    )


# The closed-form linear motion of these bags: pose and wheel angles linear in time.
def truth_pose(t):
    t = np.asarray(t, float)
    return np.column_stack([0.1 + 0.2 * t, -0.05 * t, 3.0 + 0.3 * t])  # ψ crosses π


RATES = np.array([1.0, -2.0, 3.0, 0.5])  # wheel i turns at RATES[i] rad/s


def joint_times():  # 128 Hz from 0 to 2 s: dyadic, exact in float64 and in ns
    return np.arange(0, 257) / 128


def pose_times():  # ~30 Hz, offset, starting after and ending before the joint states
    return 0.1 + np.arange(0, 58) / 32


def write_bag(
    path: Path,
    *,
    pose: str = "odometry",
    storage=StoragePlugin.SQLITE3,
    joint_names=None,
    shuffle=False,
    extra_tf=False,
    joints=True,
):
    names = list(joint_names or WHEELS)
    with Writer(path, version=9, storage_plugin=storage) as w:
        if joints:
            cj = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=STORE)
            for t in joint_times():
                ns = EPOCH_NS + round(t * 1e9)
                order = [3, 0, 2, 1] if shuffle else [0, 1, 2, 3]
                msg = T["sensor_msgs/msg/JointState"](
                    header=header(ns),
                    name=[names[k] for k in order] + ["caster"],
                    position=np.array([RATES[k] * t for k in order] + [9.0]),
                    velocity=np.array([RATES[k] for k in order] + [0.0]),
                    effort=np.zeros(0),
                )
                w.write(cj, ns, STORE.serialize_cdr(msg, msg.__msgtype__))
        if pose == "tf":
            c = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=STORE)
        elif pose == "pose":
            c = w.add_connection("/mocap/pose", "geometry_msgs/msg/PoseStamped", typestore=STORE)
        else:
            c = w.add_connection("/mocap/odom", "nav_msgs/msg/Odometry", typestore=STORE)
        for t, (x, y, psi) in zip(pose_times(), truth_pose(pose_times()), strict=True):
            ns = EPOCH_NS + round(t * 1e9)
            p = pose_msg(x, y, psi)
            if pose == "tf":
                V3 = T["geometry_msgs/msg/Vector3"]
                transforms = [
                    T["geometry_msgs/msg/TransformStamped"](
                        header=header(ns, "world"),
                        child_frame_id="base_link",
                        transform=T["geometry_msgs/msg/Transform"](
                            translation=V3(x=x, y=y, z=0.0), rotation=p.orientation
                        ),
                    )
                ]
                if extra_tf:
                    transforms.append(
                        T["geometry_msgs/msg/TransformStamped"](
                            header=header(ns, "base_link"),
                            child_frame_id="lidar",
                            transform=T["geometry_msgs/msg/Transform"](
                                translation=V3(x=0.1, y=0.0, z=0.2),
                                rotation=pose_msg(0, 0, 0).orientation,
                            ),
                        )
                    )
                msg = T["tf2_msgs/msg/TFMessage"](transforms=transforms)
            elif pose == "pose":
                msg = T["geometry_msgs/msg/PoseStamped"](header=header(ns), pose=p)
            else:
                zero = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
                msg = T["nav_msgs/msg/Odometry"](
                    header=header(ns),
                    child_frame_id="base_link",
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=p, covariance=np.zeros(36)),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](
                        twist=T["geometry_msgs/msg/Twist"](linear=zero, angular=zero),
                        covariance=np.zeros(36),
                    ),
                )
            w.write(c, ns, STORE.serialize_cdr(msg, msg.__msgtype__))
    return path


def assert_linear_run(run: MeasuredRun):
    # Only the joint states inside the ground truth's time range are kept: 0.1 .. 1.88125 s.
    tj = joint_times()
    kept = tj[(tj >= pose_times()[0]) & (tj <= pose_times()[-1])]
    np.testing.assert_array_equal(run.t, kept - kept[0])  # from the first kept stamp
    assert run.meta["t0_ns"] == EPOCH_NS + round(kept[0] * 1e9)
    np.testing.assert_allclose(run.phi, np.outer(kept, RATES), **LINEAR)
    np.testing.assert_array_equal(run.phidot, np.tile(RATES, (kept.size, 1)))
    want = truth_pose(kept)
    np.testing.assert_allclose(run.pose[:, :2], want[:, :2], **LINEAR)
    # The heading crosses π: the quaternions give it wrapped, the reader unwraps it, and it
    # starts in (−π, π] — here at 3.0 + 0.3·kept[0] < π.
    np.testing.assert_allclose(run.pose[:, 2], want[:, 2], **QUATERNION)


@pytest.mark.parametrize("storage", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_joint_states_and_odometry_at_different_rates(tmp_path, storage):
    bag = write_bag(tmp_path / "bag", storage=storage)
    assert is_rosbag(bag)
    run = read_rosbag(bag, ROBOT)
    assert_linear_run(run)
    assert run.meta["pose_topic"] == "/mocap/odom"
    assert run.meta["joints"] == WHEELS


def test_pose_stamped_and_storage_file_directly(tmp_path):
    bag = write_bag(tmp_path / "bag", pose="pose", storage=StoragePlugin.MCAP)
    (mcap,) = bag.glob("*.mcap")
    assert_linear_run(load_measured_run(mcap, ROBOT))  # the .mcap file alone is a bag too
    assert_linear_run(load_measured_run(bag, ROBOT, pose_topic="/mocap/pose"))


def test_tf_ground_truth(tmp_path):
    bag = write_bag(tmp_path / "bag", pose="tf")
    assert_linear_run(read_rosbag(bag, ROBOT))  # the only transform: auto-detected
    bag2 = write_bag(tmp_path / "bag2", pose="tf", extra_tf=True)
    with pytest.raises(DataFormatError, match=r"2 transforms .*world -> base_link"):
        read_rosbag(bag2, ROBOT)
    assert read_rosbag(bag2, ROBOT, pose_topic="none").pose is None  # no ground truth read
    run = read_rosbag(bag2, ROBOT, tf_frames=("world", "base_link"))
    assert_linear_run(run)
    assert run.meta["tf_frames"] == ["world", "base_link"]


def test_joints_are_mapped_by_name(tmp_path):
    # Messages list the joints in another order (and an extra caster); the names decide.
    names = [f"{w}_wheel_joint" for w in WHEELS]
    bag = write_bag(tmp_path / "bag", joint_names=names, shuffle=True)
    run = read_rosbag(bag, ROBOT)
    assert run.meta["joints"] == names
    assert_linear_run(run)
    # Given explicitly, in wheel order: wheels 1 and 2 read from each other's joints.
    swapped = [names[1], names[0], names[2], names[3]]
    run = read_rosbag(bag, ROBOT, joints=swapped)
    np.testing.assert_array_equal(run.phidot[0], RATES[[1, 0, 2, 3]])


def test_bag_errors_name_the_bag_and_the_topic(tmp_path):
    bag = write_bag(tmp_path / "bag", joints=False)
    with pytest.raises(DataFormatError) as info:
        read_rosbag(bag, ROBOT)
    msg = str(info.value)
    assert str(bag) in msg and "no joint-state topic" in msg and "/mocap/odom" in msg
    good = write_bag(tmp_path / "good")
    with pytest.raises(DataFormatError, match=r"no topic '/vicon' .*the bag has: .*/joint_states"):
        read_rosbag(good, ROBOT, pose_topic="/vicon")
    with pytest.raises(DataFormatError, match="'/joint_states' is sensor_msgs/msg/JointState"):
        read_rosbag(good, ROBOT, pose_topic="/joint_states")
    with pytest.raises(
        DataFormatError, match=r"no joint\(s\) 'fl'.*its joints: caster, front_left"
    ):
        read_rosbag(good, ROBOT, joints=["fl", "front_right", "rear_left", "rear_right"])
    with pytest.raises(InputError, match="3 names given"):
        read_rosbag(good, ROBOT, joints=WHEELS[:3])
    odd = write_bag(tmp_path / "odd", joint_names=["a", "b", "c", "d"])
    with pytest.raises(DataFormatError, match=r"no joint for wheel 1 \(front_left\).*--joints"):
        read_rosbag(odd, ROBOT)
    with pytest.raises(DataFormatError, match="not a ROS 2 bag"):
        read_rosbag(tmp_path, ROBOT)


def test_no_time_overlap_is_an_error(tmp_path):
    bag = tmp_path / "bag"
    with Writer(bag, version=9) as w:
        cj = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=STORE)
        cp = w.add_connection("/pose", "geometry_msgs/msg/PoseStamped", typestore=STORE)
        for k in range(5):
            ns = EPOCH_NS + k * 10**8
            js = T["sensor_msgs/msg/JointState"](
                header=header(ns),
                name=WHEELS,
                position=np.zeros(4),
                velocity=np.zeros(4),
                effort=np.zeros(0),
            )
            w.write(cj, ns, STORE.serialize_cdr(js, js.__msgtype__))
            ps = T["geometry_msgs/msg/PoseStamped"](
                header=header(ns + 10**9), pose=pose_msg(0, 0, 0)
            )
            w.write(cp, ns + 10**9, STORE.serialize_cdr(ps, ps.__msgtype__))
    with pytest.raises(
        DataFormatError, match=r"do not overlap .*joints 0\.\.0\.4 s, pose 1\.\.1\.4 s"
    ):
        read_rosbag(bag, ROBOT)


def test_zero_header_stamps_and_wrapped_joints(tmp_path):
    # A driver that leaves header stamps at zero and wraps positions into (−π, π]: the bag's
    # receive times are used, and unwrap_joints restores the continuous angle 4 t.
    bag = tmp_path / "bag"
    t = np.arange(0, 65) / 64
    with Writer(bag, version=9) as w:
        cj = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=STORE)
        for tk in t:
            ns = EPOCH_NS + round(tk * 1e9)
            wrapped = math.remainder(4.0 * tk, 2 * math.pi)
            js = T["sensor_msgs/msg/JointState"](
                header=header(0),
                name=WHEELS,
                position=np.full(4, wrapped),
                velocity=np.zeros(0),
                effort=np.zeros(0),
            )
            w.write(cj, ns, STORE.serialize_cdr(js, js.__msgtype__))
    run = read_rosbag(bag, ROBOT, unwrap_joints=True)
    np.testing.assert_array_equal(run.t, t)
    assert run.phidot is None and run.pose is None
    np.testing.assert_allclose(run.phi[:, 0], 4.0 * t, **LINEAR)
    assert any("header stamps are zero" in note for note in run.meta["notes"])
    assert read_rosbag(bag, ROBOT, stamps="bag").t.tobytes() == run.t.tobytes()
    with pytest.raises(InputError, match="stamps must be"):
        read_rosbag(bag, ROBOT, stamps="wall")


# -- mecanum's own bag writer ---------------------------------------------------------------


def full_run(n: int = 65) -> MeasuredRun:
    t = np.arange(n) / 64
    rng = np.random.default_rng(3)
    return MeasuredRun(
        t=t,
        phi=rng.normal(size=(n, 4)),
        phidot=rng.normal(size=(n, 4)),
        pose=np.column_stack([rng.normal(size=n), rng.normal(size=n), np.linspace(-3, 3, n)]),
        yaw_rate=rng.normal(size=n),
        voltage=rng.normal(size=(n, 4)),
        current=rng.normal(size=(n, 4)),
        source="testbed",
    )


@pytest.mark.parametrize(
    ("pose_type", "storage"), [("odometry", "sqlite3"), ("pose", "mcap"), ("tf", "sqlite3")]
)
def test_write_rosbag_reads_back_into_the_same_run(tmp_path, pose_type, storage):
    run = full_run()
    bag = write_rosbag(tmp_path / "run", run, joints=WHEELS, pose_type=pose_type, storage=storage)
    back = read_rosbag(bag, ROBOT, voltage_topic="/wheel_voltages", current_topic="/wheel_currents")
    for name in ("t", "phi", "phidot", "yaw_rate", "voltage", "current"):
        # Same stamps everywhere: interpolation at the samples themselves returns them.
        np.testing.assert_array_equal(getattr(back, name), getattr(run, name), err_msg=name)
    np.testing.assert_allclose(back.pose, run.pose, **QUATERNION)
    assert not list(tmp_path.glob(".*tmp"))  # the temporary directory is gone


def test_write_rosbag_refuses_an_existing_path(tmp_path):
    (tmp_path / "run").mkdir()
    with pytest.raises(InputError, match="exists already"):
        write_rosbag(tmp_path / "run", full_run(), joints=WHEELS)
    with pytest.raises(InputError, match="3 names"):
        write_rosbag(tmp_path / "other", full_run(), joints=WHEELS[:3])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_load_measured_run_chooses_by_path(tmp_path):
    run = full_run(10)
    write_measured_csv(tmp_path / "run.csv", run)
    assert load_measured_run(tmp_path / "run.csv", ROBOT).meta["format"] == "csv"
    with pytest.raises(InputError, match="apply to ROS 2 bags only"):
        load_measured_run(tmp_path / "run.csv", ROBOT, pose_topic="/x")
    with pytest.raises(InputError, match="unknown option"):
        load_measured_run(tmp_path / "run.csv", ROBOT, speed=1)
    (tmp_path / "empty").mkdir()
    with pytest.raises(DataFormatError, match=r"without metadata\.yaml"):
        load_measured_run(tmp_path / "empty", ROBOT)
