"""The options several commands share: robot, time grid, initial state, integrator, output.

Each ``add_*`` adds its options to a command through :class:`~mecanum.cli._parser.Flags`.
"""

from __future__ import annotations

from mecanum.cli._parser import Flags

__all__ = [
    "BAG_FLAGS",
    "GRID",
    "POSE",
    "SOLVER",
    "VELOCITY",
    "add_bag_flags",
    "add_force",
    "add_initial_pose",
    "add_initial_velocity",
    "add_out",
    "add_robot",
    "add_solver",
    "add_times",
    "add_wheel_speeds",
    "flags",
]


#: The job fields of the time grid, the integrator, the initial pose and velocity: their flags.
GRID = {"t_start": "--t-start", "t_end": "--t-end", "dt": "--dt"}
SOLVER = {"method": "--method", "step": "--step", "rtol": "--rtol"}
POSE = {"x0": "--x0", "y0": "--y0", "psi0": "--psi0"}
VELOCITY = {"xdot0": "--xdot0", "ydot0": "--ydot0", "psidot0": "--psidot0"}


def flags(*fields: str, **named: str) -> dict[str, str]:
    """The flag of each job field: ``--`` and the field with dashes, or as ``named``.

    Examples
    --------
    >>> flags("t_end", "robot", limits="--no-limits")
    {'t_end': '--t-end', 'robot': '--robot', 'limits': '--no-limits'}
    """
    return {**{f: "--" + f.replace("_", "-") for f in fields}, **named}


def add_robot(f: Flags) -> None:
    f.one(
        "--robot",
        default="thesis",
        metavar="R",
        help="a preset (thesis, nexus100, kiwi, x-drive, competition) or a robot TOML file "
        "(docs/formats.md); default: thesis",
    )


def add_times(f: Flags) -> None:
    f.one("--t-end", required=True, metavar="T", help="end time [s]")
    f.one(
        "--dt",
        required=True,
        metavar="DT",
        help="output sampling interval [s]: rows at t_start, t_start + DT, ..., t_end",
    )
    f.one("--t-start", default="0", metavar="T0", help="start time [s]; default 0")


def add_initial_pose(f: Flags) -> None:
    f.one("--x0", default="0", metavar="X0", help="initial x [m]; default 0")
    f.one("--y0", default="0", metavar="Y0", help="initial y [m]; default 0")
    f.one("--psi0", default="0", metavar="PSI0", help="initial heading psi [rad]; default 0")


def add_initial_velocity(f: Flags) -> None:
    f.one("--xdot0", default="0", metavar="V", help="initial world velocity x' [m/s]; default 0")
    f.one("--ydot0", default="0", metavar="V", help="initial world velocity y' [m/s]; default 0")
    f.one("--psidot0", default="0", metavar="W", help="initial yaw rate psi' [rad/s]; default 0")


def add_solver(f: Flags) -> None:
    f.one(
        "--method",
        default="adaptive",
        choices=("adaptive", "rk4"),
        help="adaptive: DOP853, accurate to <= 1e-9 relative on smooth inputs (default); "
        "rk4: the thesis' fixed-step Runge-Kutta, needs --step",
    )
    f.one("--step", metavar="S", help="rk4 integration step [s], 0 < S <= DT")
    f.one("--rtol", metavar="RTOL", help="relative tolerance of the adaptive method; default 1e-12")


def add_out(f: Flags, *, required: bool = True, help: str = "output CSV file") -> None:
    f.one(
        "--out", required=required, metavar="F.csv", help=f"{help}; its JSON sidecar is F.csv.json"
    )
    add_force(f)


def add_wheel_speeds(f: Flags) -> None:
    """``--wheel-speeds``: surface speed and rpm columns after the wheel rates."""
    f.switch(
        "--wheel-speeds",
        help="add each wheel's surface speed v{i}_m_s [m/s] and rpm{i}, and with motors "
        "motor_rpm{i}, after the wheel rates (docs/formats.md)",
    )


def add_force(f: Flags) -> None:
    """``--force``: outputs that exist already are replaced instead of refused."""
    if "--force" not in f.kinds:
        f.switch("--force", help="replace output files that exist already (default: refuse)")


#: The flags of a measured-run log that apply to ROS 2 bags only, with the read_rosbag option
#: each sets (``mecanum verify``, ``mecanum mounting``).
BAG_FLAGS = {
    "--joints": "joints",
    "--joint-topic": "joint_topic",
    "--pose-topic": "pose_topic",
    "--tf-frames": "tf_frames",
    "--velocity-unit": "velocity_unit",
    "--time-source": "time_source",
}


def add_bag_flags(f: Flags, *, pose_help: str) -> None:
    """The options of a ROS 2 bag given as ``--log`` (a CSV log takes none of them)."""
    f.many(
        "--joints",
        metavar="NAME",
        help="bags: the JointState names of wheels 1..n, in wheel order (default: the "
        "robot file's wheel names)",
    )
    f.one("--joint-topic", metavar="T", help="bags: the sensor_msgs/JointState topic")
    f.one("--pose-topic", metavar="T", help=pose_help)
    f.many("--tf-frames", metavar="FRAME", help="bags: PARENT CHILD of the ground truth in /tf")
    f.one(
        "--counts-per-rev",
        metavar="N",
        help="the wheel angles are encoder counts, N per wheel revolution (bag JointState "
        "positions; CSV columns phi{i}_counts)",
    )
    f.one(
        "--velocity-unit",
        metavar="U",
        help="bags: unit of the JointState velocities: rad_s (default), rpm, rad_min or "
        "motor_rpm (divided by the gear ratio)",
    )
    f.one(
        "--time-source",
        metavar="S",
        help="bags: header (the messages' stamps, default) or receive (the bag's times)",
    )
