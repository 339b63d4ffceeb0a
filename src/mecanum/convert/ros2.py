"""ROS 2: ros2_controllers' ``mecanum_drive_controller`` and ``omni_wheel_drive_controller``.

**mecanum_drive_controller** (ros2_controllers, ``mecanum_drive_controller.cpp``) takes the
reference twist of the base frame, moves it to its *centre frame* (the centre of the four
wheels) and computes, with r = ``kinematics.wheels_radius`` and
k = ``kinematics.sum_of_robot_center_projection_on_X_Y_axis``::

    (vx_c, vy_c) = Rot(θ) (vx, vy) + ω (y_o, −x_o),    (x_o, y_o, θ) = base_frame_offset
    FL = (vx_c − vy_c − k ω)/r    FR = (vx_c + vy_c + k ω)/r
    RR = (vx_c − vy_c + k ω)/r    RL = (vx_c + vy_c − k ω)/r

That is mecanum's (K4) for δ = (45°, −45°, −45°, 45°) about the wheels' centre C with
k = l + d, when **base_frame_offset is the pose of the base frame in the centre frame**
(x_o, y_o = the base frame's position measured from C). The parameter's description
("offset along X axis of base_frame") reads as the opposite vector; following it gives the
sign of the ω term wrong (``docs/conventions.md``). mecanum's base frame is G unless the
export is told where the ROS base frame is.

**omni_wheel_drive_controller**: wheels on a circle of radius ρ (``robot_radius``), the i-th
of n at α_i = ``wheel_offset`` + 2πi/n (``wheel_names`` anticlockwise), each turning at
(sin α_i vx − cos α_i vy − ρ ω)/r: a positive rate rolls the wheel along α_i − 90°, the
clockwise tangent. mecanum's kiwi preset rolls along α + 90°: its wheels turn the other
way, and the export says which joints must be inverted.
"""

from __future__ import annotations

import math

from mecanum.convert._layout import mecanum_layout, omni_layout
from mecanum.convert._text import yaml_num
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec, WheelSpec

__all__ = [
    "read_ros2_mecanum",
    "read_ros2_omni",
    "ros2_mecanum_parameters",
    "to_ros2_mecanum",
    "to_ros2_omni",
]

_ORDER = (("front_left", 0), ("front_right", 1), ("rear_right", 3), ("rear_left", 2))


def _header(robot: RobotSpec, target: str) -> list[str]:
    from mecanum import __version__

    return [f"# ros2_controllers {target} parameters of robot {robot.name!r}, exported by "
            f"mecanum {__version__}", f"# (mecanum export --to "
            f"{'ros2-mecanum' if 'mecanum' in target else 'ros2-omni'}). Joint names are the "
            "robot file's wheel names."]  # fmt: skip


def ros2_mecanum_parameters(robot: RobotSpec, base_frame=(0.0, 0.0, 0.0)) -> dict:
    """The ``mecanum_drive_controller`` parameters of ``robot``.

    Parameters
    ----------
    robot : RobotSpec
        Four 45° Mecanum wheels in the thesis pattern on a rectangle, equal radii.
    base_frame : (x, y, θ)
        The ROS base frame's pose in mecanum's body frame: its origin from G [m] and its
        heading [rad]; default G itself.

    Returns
    -------
    dict
        ``joints`` {role: name}, ``wheels_radius``, ``sum_of_robot_center_projection_on_X_Y_axis``
        and ``base_frame_offset`` {x, y, theta}.
    """
    lay = mecanum_layout(robot, "mecanum_drive_controller")
    bx, by, bt = (float(v) for v in base_frame)
    cx, cy = (lay.l1 - lay.l2) / 2, (lay.d1 - lay.d2) / 2  # the wheels' centre C from G
    return {
        "joints": {role: robot.wheels[i].name for role, i in _ORDER},
        "wheels_radius": lay.radius,
        "sum_of_robot_center_projection_on_X_Y_axis": (lay.l1 + lay.l2) / 2 + (lay.d1 + lay.d2) / 2,
        "base_frame_offset": {"x": bx - cx, "y": by - cy, "theta": bt},
    }


def to_ros2_mecanum(robot: RobotSpec, base_frame=(0.0, 0.0, 0.0), *,
                    controller: str = "mecanum_drive_controller") -> str:  # fmt: skip
    """The controller's YAML parameter file (``controller:`` / ``ros__parameters:``).

    Raises
    ------
    ConfigError
        Every reason the robot is outside the controller's model.
    """
    p = ros2_mecanum_parameters(robot, base_frame)
    off = p["base_frame_offset"]
    lines = [
        *_header(robot, "mecanum_drive_controller"),
        "# base_frame_offset is the pose of base_frame_id in the wheels' centre frame (the",
        "# controller's code; mecanum's docs/conventions.md), here with base_frame_id at",
        f"# ({yaml_num(base_frame[0])}, {yaml_num(base_frame[1])}) m from the centre of mass G.",
        f"{controller}:",
        "  ros__parameters:",
    ]
    for role, name in p["joints"].items():
        lines.append(f'    {role}_wheel_command_joint_name: "{name}"')
    lines += [
        "    kinematics:",
        f"      base_frame_offset: {{x: {yaml_num(off['x'])}, y: {yaml_num(off['y'])}, "
        f"theta: {yaml_num(off['theta'])}}}",
        f"      wheels_radius: {yaml_num(p['wheels_radius'])}",
        "      sum_of_robot_center_projection_on_X_Y_axis: "
        f"{yaml_num(p['sum_of_robot_center_projection_on_X_Y_axis'])}",
        '    base_frame_id: "base_link"',
        '    odom_frame_id: "odom"',
    ]
    return "\n".join(lines) + "\n"


def to_ros2_omni(robot: RobotSpec, *, controller: str = "omni_wheel_drive_controller") -> str:
    """The ``omni_wheel_drive_controller`` YAML of ``robot``, with the joints to invert.

    Raises
    ------
    ConfigError
        Every reason the robot is outside the controller's model.
    """
    lay = omni_layout(robot)
    names = [robot.wheels[i].name for i in lay.order]
    inverted = [n for n, s in zip(names, lay.signs, strict=True) if s < 0]
    lines = [
        *_header(robot, "omni_wheel_drive_controller"),
        "# The controller's positive wheel rate rolls a wheel along the clockwise tangent",
        "# (heading = polar angle - 90 deg).",
    ]
    if inverted:
        lines += [
            "# mecanum's positive rate of these wheels rolls them the other way: invert the",
            f"# joints {', '.join(inverted)} (URDF axis or hardware interface) so that the",
            "# controller's rates are theirs.",
        ]
    lines += [
        f"{controller}:",
        "  ros__parameters:",
        "    wheel_names: [" + ", ".join(f'"{n}"' for n in names) + "]",
        f"    wheel_offset: {yaml_num(lay.wheel_offset)}",
        f"    robot_radius: {yaml_num(lay.robot_radius)}",
        f"    wheel_radius: {yaml_num(lay.wheel_radius)}",
        '    base_frame_id: "base_link"',
        '    odom_frame_id: "odom"',
    ]
    return "\n".join(lines) + "\n"


def _params(text: str, controller: str | None) -> dict:
    import yaml

    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"ROS 2 parameters: not YAML: {exc}") from None
    if not isinstance(data, dict) or not data:
        raise ConfigError("ROS 2 parameters: expected 'controller: ros__parameters: ...'")
    name = controller or next(iter(data))
    try:
        return data[name]["ros__parameters"]
    except (KeyError, TypeError):
        raise ConfigError(f"ROS 2 parameters: no '{name}: ros__parameters:' table") from None


def read_ros2_mecanum(text: str, *, controller: str | None = None, name: str = "ros2"
                      ) -> RobotSpec:  # fmt: skip
    """The kinematic robot of ``mecanum_drive_controller`` parameters, G at the base frame.

    The controller knows only k = l + d: the robot read back has l = d = k/2 about the
    wheels' centre; its wheel rates equal the controller's for every twist of the base frame
    (base frame rotation θ = 0).

    Raises
    ------
    ConfigError
        Naming what is missing.
    """
    p = _params(text, controller)
    try:
        kin = p["kinematics"]
        r = float(kin["wheels_radius"])
        k = float(kin["sum_of_robot_center_projection_on_X_Y_axis"])
        off = kin.get("base_frame_offset", {"x": 0.0, "y": 0.0, "theta": 0.0})
        joints = {role: p[f"{role}_wheel_command_joint_name"] for role, _ in _ORDER}
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"ROS 2 mecanum_drive_controller parameters: {exc} missing") from None
    if abs(float(off.get("theta", 0.0))) > 0:
        raise ConfigError(
            "ROS 2 mecanum_drive_controller parameters: a rotated base frame "
            "(base_frame_offset.theta ≠ 0) has no mecanum robot file"
        )
    ox, oy = float(off.get("x", 0.0)), float(off.get("y", 0.0))
    half = k / 2
    wheels = {}
    for role, i in _ORDER:
        sx = 1 if role.startswith("front") else -1
        sy = 1 if role.endswith("left") else -1
        delta = math.pi / 4 * (1 if i in (0, 3) else -1)
        # wheel position from the base frame B (= G): C − B = −offset
        wheels[i] = WheelSpec(name=str(joints[role]), x=sx * half - ox, y=sy * half - oy,
                              radius=r, roller_angle=delta)  # fmt: skip
    return RobotSpec(name=name, wheels=tuple(wheels[i] for i in range(4)))


def read_ros2_omni(text: str, *, controller: str | None = None, name: str = "ros2"
                   ) -> RobotSpec:  # fmt: skip
    """The kinematic robot of ``omni_wheel_drive_controller`` parameters (the controller's
    wheel directions: heading = polar angle − 90°).

    Raises
    ------
    ConfigError
        Naming what is missing.
    """
    p = _params(text, controller)
    try:
        names = list(p["wheel_names"])
        offset = float(p.get("wheel_offset", 0.0))
        rho = float(p["robot_radius"])
        r = float(p["wheel_radius"])
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"ROS 2 omni_wheel_drive_controller parameters: {exc} missing"
                          ) from None  # fmt: skip
    n = len(names)
    wheels = []
    for i, wheel in enumerate(names):
        a = offset + 2 * math.pi * i / n
        wheels.append(WheelSpec(name=str(wheel), x=rho * math.cos(a), y=rho * math.sin(a),
                                radius=r, roller_angle=math.pi / 2,
                                heading=a - math.pi / 2))  # fmt: skip
    return RobotSpec(name=name, wheels=tuple(wheels))
