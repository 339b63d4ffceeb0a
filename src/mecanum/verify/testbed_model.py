"""The testbed's MuJoCo model: where a wheel's K rollers sit, and the robot as MJCF text.

:func:`roller_layout` places the barrel-shaped rollers of one wheel (the geometry of the
:mod:`mecanum.verify.testbed` docstring); :func:`mjcf` writes the chassis, the wheels
with their hinged rollers, the actuators and the floor as an MJCF model
(``docs/testbed.md``). Plain text: MuJoCo itself is needed only to run it.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from mecanum.errors import ConfigError, DomainError
from mecanum.geometry import RobotSpec
from mecanum.verify.testbed_settings import TestbedSettings

__all__ = ["DRIVES", "MIN_END_RADIUS_RATIO", "MIN_ROLLERS", "RollerLayout", "mjcf", "roller_layout"]


#: Drive modes: wheel-rate commands through velocity actuators, or wheel torques.
DRIVES = ("rate", "torque")


#: Fewest rollers per wheel accepted: below 3 the roller set's inertia is not axisymmetric
#: and the wheel is no longer round enough to roll.
MIN_ROLLERS = 3


#: Smallest sphere radius, as a fraction of the wheel radius, at the ends of a roller:
#: thinner ends make the barrel degenerate (the chain would need more rollers or fatter ones).
MIN_END_RADIUS_RATIO = 0.02


# ---- geometry -----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class RollerLayout:
    """The rollers of one wheel, in the wheel frame (x = e1, y = e2 axle, z up) [m].

    Attributes
    ----------
    centres : ndarray, shape (K, 3)
        Roller centres, at distance ρ from the axle.
    axes : ndarray, shape (K, 3)
        Unit roller axes, ``Ry(γ_k) · (sin δ, −cos δ, 0)``.
    sphere_offsets : ndarray, shape (m,)
        u_j, positions of the barrel's spheres along the roller axis from its centre.
    sphere_radii : ndarray, shape (m,)
        r(u_j) = R − sqrt(ρ² + u_j² sin²δ).
    rho : float
        Distance of the roller axes from the wheel axle at their middle.
    """

    centres: np.ndarray
    axes: np.ndarray
    sphere_offsets: np.ndarray
    sphere_radii: np.ndarray
    rho: float


def roller_layout(
    radius: float, roller_angle: float, rollers: int, settings: TestbedSettings | None = None
) -> RollerLayout:
    """Where the K rollers of a wheel sit and how their barrels are shaped.

    Parameters
    ----------
    radius : float
        Wheel radius R [m].
    roller_angle : float
        δ [rad], sin δ ≠ 0 (``docs/conventions.md``).
    rollers : int
        K, the number of rollers (>= 3).
    settings : TestbedSettings, optional

    Returns
    -------
    RollerLayout

    Raises
    ------
    DomainError
        If K is too small for the roller radius: the barrel's end spheres would vanish.

    Examples
    --------
    >>> lay = roller_layout(0.05, math.pi / 4, 8)
    >>> lay.axes[0].round(4).tolist()              # the bottom roller: (sin δ, −cos δ, 0)
    [0.7071, -0.7071, 0.0]
    >>> bool(np.allclose(np.hypot(lay.rho, lay.sphere_offsets * math.sin(math.pi / 4))
    ...                  + lay.sphere_radii, 0.05))   # every sphere reaches the circle R
    True
    """
    s = settings or TestbedSettings()
    if (
        not isinstance(rollers, numbers.Integral)
        or isinstance(rollers, bool)
        or rollers < MIN_ROLLERS
    ):
        raise DomainError(f"rollers must be an integer >= {MIN_ROLLERS}, got {rollers!r}")
    rollers = int(rollers)
    rho = radius * (1.0 - s.roller_radius_ratio)
    half_angle = s.coverage * math.pi / rollers
    end_radius = radius - rho / math.cos(half_angle)
    if end_radius < MIN_END_RADIUS_RATIO * radius:
        raise DomainError(
            f"rollers = {rollers} is too few for roller_radius_ratio = "
            f"{s.roller_radius_ratio:g}: the roller ends would have radius "
            f"{end_radius / radius:.3g}·R (at least {MIN_END_RADIUS_RATIO:g}·R needed); "
            "use more rollers or a larger roller_radius_ratio"
        )
    sin_d = math.sin(roller_angle)
    u_end = rho * math.tan(half_angle) / abs(sin_d)
    offsets = np.linspace(-u_end, u_end, s.spheres_per_roller)
    radii = radius - np.hypot(rho, offsets * sin_d)
    gammas = 2.0 * math.pi * np.arange(rollers) / rollers
    axis0 = np.array([sin_d, -math.cos(roller_angle), 0.0])
    centres = np.stack([_rot_y(g) @ np.array([0.0, 0.0, -rho]) for g in gammas])
    axes = np.stack([_rot_y(g) @ axis0 for g in gammas])
    return RollerLayout(
        centres=centres, axes=axes, sphere_offsets=offsets, sphere_radii=radii, rho=rho
    )


def _rot_y(angle: float) -> np.ndarray:
    """Rotation about +y by ``angle`` [rad] (a positive wheel rate turns the wheel so)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _check_robot(robot: RobotSpec) -> None:
    problems = []
    if robot.body is None:
        problems.append(
            f"robot {robot.name!r}: the testbed needs the chassis mass and inertia: add [body] "
            "with mass_kg and inertia_kg_m2 to the robot file"
        )
    for i, w in enumerate(robot.wheels, start=1):
        for key, value in (
            ("mass_kg", w.mass),
            ("inertia_axle_kg_m2", w.inertia_axle),
            ("inertia_vertical_kg_m2", w.inertia_vertical),
        ):
            if not value > 0:
                problems.append(
                    f"robot {robot.name!r}: wheels[{i}] ({w.name}): the testbed needs {key} > 0 "
                    f"(a wheel and its rollers are bodies with mass), got {value:g}"
                )
    if problems:
        raise ConfigError(problems=problems)


# ---- the MJCF model -----------------------------------------------------------------------


def _fmt(*values: float) -> str:
    """Numbers as the shortest text that reads back as the same float64."""
    return " ".join(repr(float(v) + 0.0) for v in values)


def _rate_gain(robot: RobotSpec, wheel_index: int, s: TestbedSettings) -> float:
    if s.rate_gain is not None:
        return s.rate_gain
    w = robot.wheels[wheel_index]
    total = robot.body.mass + sum(x.mass for x in robot.wheels)
    return (w.inertia_axle + total * w.radius**2 / robot.n_wheels) / s.rate_time_constant


def _torque_limit(robot: RobotSpec, wheel_index: int, s: TestbedSettings) -> float | None:
    if s.torque_limit is not None:
        return s.torque_limit
    motor = robot.motor_of(wheel_index)
    if motor is None:
        return None
    # The stall torque at the nominal voltage: the datasheet's, or k_t U_n / R_a (= C_u U_n)
    # for a motor given by its electrical constants.
    stall = motor.stall_torque
    if stall is None:
        stall = motor.torque_constant_per_volt * motor.nominal_voltage
    return stall * motor.gear_ratio


def _roller_inertia(layout: RollerLayout, mass: float, radius: float) -> np.ndarray:
    """Principal inertias (axis, across, across) of one roller [kg·m²].

    A roller is taken as a solid cylinder of its middle radius r0 and its length: its own
    spin and tilt inertias hardly matter, only that they are positive and plausible.
    """
    r0 = radius - layout.rho
    length = layout.sphere_offsets[-1] - layout.sphere_offsets[0] + 2 * layout.sphere_radii[-1]
    axial = 0.5 * mass * r0**2
    across = mass * (3 * r0**2 + length**2) / 12.0
    return np.array([axial, across, across])


def _roller_frame(axis: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit x (the roller axis) and y of a roller body, for MJCF ``xyaxes``."""
    outward = centre / np.linalg.norm(centre)
    y = np.cross(outward, axis)
    return axis, y / np.linalg.norm(y)


def _hub_inertia(wheel, layout: RollerLayout, roller_mass: float) -> np.ndarray:
    """The hub's inertia tensor about the wheel centre, wheel frame [kg·m²].

    The wheel (hub + rollers) must have the robot's J_w22 about e1 and the vertical and
    J_w33 about the axle; the rollers' share (parallel-axis theorem) is subtracted.
    """
    target = np.diag([wheel.inertia_vertical, wheel.inertia_axle, wheel.inertia_vertical])
    if roller_mass == 0:
        return target
    principal = _roller_inertia(layout, roller_mass, wheel.radius)
    rollers = np.zeros((3, 3))
    for centre, axis in zip(layout.centres, layout.axes, strict=True):
        x, y = _roller_frame(axis, centre)
        frame = np.column_stack([x, y, np.cross(x, y)])
        rollers += frame @ np.diag(principal) @ frame.T
        rollers += roller_mass * (centre @ centre * np.eye(3) - np.outer(centre, centre))
    return target - rollers


def mjcf(
    robot: RobotSpec,
    *,
    rollers: int = 8,
    drive: str = "rate",
    settings: TestbedSettings | None = None,
) -> str:
    """The MJCF (MuJoCo XML) model of ``robot`` with ``rollers`` passive rollers per wheel.

    Bodies: ``chassis`` (free joint, origin at G, the robot's [body] mass and J_Gzz there;
    roll and pitch inertias of a plate over the wheel footprint, J_xx + J_yy = J_Gzz);
    per wheel i (1-based) ``wheel{i}`` at (x_i, y_i) turned by its heading h_i, a hinge
    ``wheel{i}`` about the axle +e2 (a positive rate rolls forward) carrying the wheel's
    mass, J_w33 and J_w22 together with its rollers; per roller k ``wheel{i}_roller{k}``,
    a frictionless hinge about the roller axis (module docstring), a chain of spheres that
    alone touch the floor. The G of the robot sits at the axle height of the largest
    wheel; all wheels' lowest points touch z = 0.

    Parameters
    ----------
    robot : RobotSpec
        Needs [body] and positive wheel masses and inertias.
    rollers : int, default 8
        K, rollers per wheel (>= 3).
    drive : {"rate", "torque"}
        ``rate``: one velocity actuator per wheel, torque kv·(φ̇_cmd − φ̇), limited to
        ``torque_limit``; ``torque``: one motor actuator per wheel, torque = command.
    settings : TestbedSettings, optional

    Returns
    -------
    str
        The model; compile it with ``mujoco.MjModel.from_xml_string``.

    Raises
    ------
    ConfigError
        If the robot lacks [body] or wheel masses and inertias, or the rollers' share of a
        wheel's inertia exceeds the wheel's.
    DomainError
        For an unknown drive or too few rollers.

    Notes
    -----
    Contact: condim 3 (sliding friction; the roller hinge supplies the free direction),
    ``friction`` μ, ``solref``/``solimp`` of the settings; rollers collide only with the
    floor. Options: ``timestep``, ``integrator``, ``cone`` and ``noslip_iterations`` of the
    settings, gravity 9.81 m/s². Conventional wheels (δ = 0) cannot be represented by a
    :class:`~mecanum.geometry.WheelSpec` at all; omni wheels (δ = 90°) get rollers along
    the rim. See ``docs/testbed.md``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> text = mjcf(preset("nexus100"), rollers=6)
    >>> text.count('type="hinge"'), text.count('type="sphere"')   # 4 wheels, 4 × 6 rollers
    (28, 216)
    """
    s = settings or TestbedSettings()
    if drive not in DRIVES:
        raise DomainError(f"drive must be one of {', '.join(DRIVES)}, got {drive!r}")
    _check_robot(robot)
    friction = s.friction if s.friction is not None else (robot.friction_coefficient or 1.0)
    z_axle = max(w.radius for w in robot.wheels)
    lines = [
        f'<mujoco model="{_xml_name(robot.name)} testbed ({rollers} rollers)">',
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'  <option timestep="{_fmt(s.timestep)}" integrator="{s.integrator}" cone="{s.cone}" '
        f'noslip_iterations="{s.noslip_iterations}" gravity="0 0 -9.81"/>',
        "  <default>",
        f'    <geom condim="3" friction="{_fmt(friction)} 0.005 0.0001" '
        f'solref="{_fmt(*s.solref)}" solimp="{_fmt(*s.solimp)}" contype="0" conaffinity="0"/>',
        '    <joint damping="0" armature="0" frictionloss="0"/>',
        "  </default>",
        "  <worldbody>",
        '    <geom name="floor" type="plane" size="0 0 1" contype="1" conaffinity="1"/>',
        f'    <body name="chassis" pos="0 0 {_fmt(z_axle)}">',
        '      <freejoint name="chassis"/>',
        _chassis_inertial(robot),
        _chassis_geom(robot),
    ]
    for i, wheel in enumerate(robot.wheels, start=1):
        lines += _wheel_xml(i, wheel, rollers, s, z_axle)
    lines += ["    </body>", "  </worldbody>", "  <actuator>"]
    for i in range(1, robot.n_wheels + 1):
        limit = _torque_limit(robot, i - 1, s)
        force = "" if limit is None else f' forcerange="{_fmt(-limit, limit)}"'
        if drive == "rate":
            lines.append(
                f'    <velocity name="wheel{i}" joint="wheel{i}" '
                f'kv="{_fmt(_rate_gain(robot, i - 1, s))}"{force}/>'
            )
        else:
            lines.append(f'    <motor name="wheel{i}" joint="wheel{i}" gear="1"{force}/>')
    lines += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(lines)


def _xml_name(text: str) -> str:
    return (
        text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;").replace(">", "&gt;")
    )


def _chassis_inertial(robot: RobotSpec) -> str:
    xs = [w.x for w in robot.wheels]
    ys = [w.y for w in robot.wheels]
    length, width = max(xs) - min(xs), max(ys) - min(ys)
    share = width**2 / (length**2 + width**2) if length + width > 0 else 0.5
    izz = robot.body.inertia
    return (
        f'      <inertial pos="0 0 0" mass="{_fmt(robot.body.mass)}" '
        f'diaginertia="{_fmt(izz * share, izz * (1 - share), izz)}"/>'
    )


def _chassis_geom(robot: RobotSpec) -> str:
    xs = [w.x for w in robot.wheels]
    ys = [w.y for w in robot.wheels]
    centre = ((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2)
    half = (max((max(xs) - min(xs)) / 2, 0.01), max((max(ys) - min(ys)) / 2 * 0.7, 0.01))
    thick = 0.2 * min(w.radius for w in robot.wheels)
    return (
        f'      <geom name="chassis" type="box" pos="{_fmt(*centre, 0)}" '
        f'size="{_fmt(*half, thick)}" rgba="0.3 0.3 0.35 1"/>'
    )


def _wheel_xml(i: int, wheel, rollers: int, s: TestbedSettings, z_axle: float) -> list[str]:
    layout = roller_layout(wheel.radius, wheel.roller_angle, rollers, s)
    roller_mass = wheel.mass * s.roller_mass_fraction / rollers
    hub = _hub_inertia(wheel, layout, roller_mass)
    if np.any(np.linalg.eigvalsh(hub) <= 0):
        raise ConfigError(
            f"wheels[{i}] ({wheel.name}): its rollers alone (roller_mass_fraction = "
            f"{s.roller_mass_fraction:g}) have more inertia than the wheel's "
            f"inertia_axle_kg_m2 = {wheel.inertia_axle:g} / inertia_vertical_kg_m2 = "
            f"{wheel.inertia_vertical:g}; lower roller_mass_fraction"
        )
    quat = (math.cos(wheel.heading / 2), 0.0, 0.0, math.sin(wheel.heading / 2))
    hub_mass = wheel.mass - rollers * roller_mass
    full = (hub[0, 0], hub[1, 1], hub[2, 2], hub[0, 1], hub[0, 2], hub[1, 2])
    out = [
        f'      <body name="wheel{i}" pos="{_fmt(wheel.x, wheel.y, wheel.radius - z_axle)}" '
        f'quat="{_fmt(*quat)}">',
        f'        <joint name="wheel{i}" type="hinge" axis="0 1 0"/>',
        f'        <inertial pos="0 0 0" mass="{_fmt(hub_mass)}" fullinertia="{_fmt(*full)}"/>',
        f'        <geom name="hub{i}" type="cylinder" size="{_fmt(layout.rho * 0.6)} '
        f'{_fmt(0.2 * wheel.radius)}" quat="0.7071067811865476 0.7071067811865476 0 0" '
        'rgba="0.6 0.6 0.6 1"/>',
    ]
    principal = _roller_inertia(layout, max(roller_mass, 0.0), wheel.radius)
    for k, (centre, axis) in enumerate(zip(layout.centres, layout.axes, strict=True), start=1):
        x, y = _roller_frame(axis, centre)
        name = f"wheel{i}_roller{k}"
        out.append(f'        <body name="{name}" pos="{_fmt(*centre)}" xyaxes="{_fmt(*x, *y)}">')
        out.append(f'          <joint name="{name}" type="hinge" axis="1 0 0"/>')
        if roller_mass > 0:
            out.append(
                f'          <inertial pos="0 0 0" mass="{_fmt(roller_mass)}" '
                f'diaginertia="{_fmt(*principal)}"/>'
            )
        for u, r in zip(layout.sphere_offsets, layout.sphere_radii, strict=True):
            out.append(
                f'          <geom type="sphere" pos="{_fmt(u)} 0 0" size="{_fmt(r)}" '
                'contype="0" conaffinity="1" rgba="0.1 0.1 0.1 1"/>'
            )
        out.append("        </body>")
    out.append("      </body>")
    return out
