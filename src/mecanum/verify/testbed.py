"""A roller-level virtual testbed: the robot as a MuJoCo model with K passive rollers per wheel.

The kinematic and dynamic models of mecanum treat a Mecanum wheel as an ideal constraint:
no slip along the axis of the roller in ground contact, free motion across it
(``docs/conventions.md``, the roller constraint). A real wheel has a finite number K of
barrel-shaped rollers; the one touching the ground changes as the wheel turns, and its
axis is tilted out of the ground plane except at the middle of its contact. This module
builds that wheel in MuJoCo — chassis, wheels, K hinged rollers each, contact with a floor —
drives it with wheel-rate or wheel-torque commands and records a :class:`MeasuredRun`, the
same form a real robot's log takes. Comparison and calibration then run on it as on
measured data (``docs/testbed.md``).

MuJoCo is an optional extra (``pip install mecanum[mujoco]``); it is imported inside the
functions that need it, never at import time.

Geometry of one wheel (wheel frame: x = e1 rolling direction, y = e2 axle, z up)::

    roller k = 0..K−1 (MJCF name roller{k+1}) sits at γ_k = 2πk/K about the axle, its centre
    at distance ρ from it;
    its axis is  Ry(γ_k) · s,   s = (sin δ, −cos δ, 0)   (the contact roller's s_i at γ = 0)

    each roller is a chain of spheres centred on its axis at u_j ∈ [−u_e, u_e]:
        D(u) = sqrt(ρ² + u² sin²δ)      distance of the sphere centre from the axle
        r(u) = R − D(u)                 sphere radius: every sphere touches the circle R
        u_e sin δ = ρ · tan(c·π/K)      the ends reach half-way to the next roller (c = coverage)

A roller whose centre sits at γ from the bottom constrains slip along the ground
projection of its tilted axis, so its effective roller angle is tan δ_eff = tan δ cos γ.
Averaged over one roller passage (γ uniform in [−π/K, π/K]) a strafe at a fixed wheel
rate therefore reaches sin(π/K)/(π/K) of the ideal speed, while driving forward is
unaffected: the strafe-to-forward ratio of a K-roller wheel is below 1 and tends to 1
as K grows (:func:`strafe_ratio`, ``docs/testbed.md``).
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from mecanum.errors import ConfigError, DomainError, ShapeError, SimulationError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.verify.measured import MeasuredRun

__all__ = [
    "StrafeRatioRow",
    "Testbed",
    "TestbedSettings",
    "kinematic_strafe_ratio",
    "mjcf",
    "realtime_factor",
    "roller_layout",
    "roller_strafe_factor",
    "strafe_ratio",
    "strafe_ratio_table",
]

#: Drive modes: wheel-rate commands through velocity actuators, or wheel torques.
DRIVES = ("rate", "torque")
#: Fewest rollers per wheel accepted: below 3 the roller set's inertia is not axisymmetric
#: and the wheel is no longer round enough to roll.
MIN_ROLLERS = 3
#: Smallest sphere radius, as a fraction of the wheel radius, at the ends of a roller:
#: thinner ends make the barrel degenerate (the chain would need more rollers or fatter ones).
MIN_END_RADIUS_RATIO = 0.02

Command = float | str | Callable[[np.ndarray], Any]


@dataclass(frozen=True, slots=True, kw_only=True)
class TestbedSettings:
    """Geometry, contact and solver settings of the testbed (``docs/testbed.md``).

    Parameters
    ----------
    roller_radius_ratio : float, default 0.25
        Radius r0 of a roller at its middle, as a fraction of the wheel radius R (ρ = R − r0).
        Typical Mecanum wheels: 0.2–0.3.
    coverage : float, default 1.0
        Angular extent of a roller as a fraction of its 2π/K share of the rim; 1 is a
        seamless envelope, < 1 leaves gaps between rollers (in (0, 1]).
    spheres_per_roller : int, default 9
        Spheres in a roller's barrel (>= 2); more spheres make the envelope rounder.
    roller_mass_fraction : float, default 0.2
        Share of the wheel mass in its rollers (the rest is the hub), in (0, 0.9];
        the hub inertia is reduced so the wheel keeps the robot's J_w33 and J_w22.
    friction : float or None, default None
        Sliding friction μ between rollers and floor; None takes the robot's
        ``friction_coefficient``, or 1.0 (rubber on a hard floor) if it has none.
    solref : (float, float), default (0.004, 1.0)
        MuJoCo contact time constant [s] and damping ratio: 4 ms makes the static sinking
        under the robot's weight a few hundredths of a millimetre; MuJoCo needs the time
        constant >= 2 timesteps.
    solimp : 5 floats, default (0.95, 0.99, 0.001, 0.5, 2.0)
        MuJoCo contact impedance (the manual's default with a stiffer dmin).
    timestep : float, default 0.001
        Physics step [s]. At 0.4 m/s a 100 mm wheel with 8 rollers passes ~10 rollers a
        second, 100 steps each; halving the step changes the strafe ratio by < 0.05 %.
    integrator : str, default "implicitfast"
        MuJoCo integrator; implicit in the velocity actuators' damping, so a stiff
        wheel-rate loop stays stable.
    cone : str, default "elliptic"
        Friction cone: elliptic is the physical (isotropic) Coulomb cone.
    noslip_iterations : int, default 0
        MuJoCo's post-processing that removes the soft contacts' creep; 0 keeps the soft
        model, a few iterations make rolling closer to ideal.
    rate_gain : float or None, default None
        kv of the wheel-rate actuators [N·m·s/rad]; None: the wheel's share of the robot's
        inertia seen at the wheel, J_w33 + m R²/n, divided by ``rate_time_constant``.
    rate_time_constant : float, default 0.01
        The wheel-rate loop's time constant [s] when ``rate_gain`` is None.
    torque_limit : float or None, default None
        Largest actuator torque at a wheel [N·m]; None: the motor's stall torque times its
        gear ratio if the robot has a motor, else unlimited.
    settle_time : float, default 0.2
        Time [s] the robot settles on its rollers, wheels held, before a run's t = 0.
    """

    #: Not a test class, though its name starts with "Test" (pytest collects those).
    __test__ = False

    roller_radius_ratio: float = 0.25
    coverage: float = 1.0
    spheres_per_roller: int = 9
    roller_mass_fraction: float = 0.2
    friction: float | None = None
    solref: tuple[float, float] = (0.004, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    timestep: float = 0.001
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    noslip_iterations: int = 0
    rate_gain: float | None = None
    rate_time_constant: float = 0.01
    torque_limit: float | None = None
    settle_time: float = 0.2

    def __post_init__(self) -> None:
        problems: list[str] = []

        def check(name: str, ok: bool, expected: str) -> None:
            if not ok:
                problems.append(f"{name} must be {expected}, got {getattr(self, name)!r}")

        check(
            "roller_radius_ratio",
            _finite(self.roller_radius_ratio) and 0 < self.roller_radius_ratio < 1,
            "in (0, 1)",
        )
        check("coverage", _finite(self.coverage) and 0 < self.coverage <= 1, "in (0, 1]")
        check(
            "spheres_per_roller",
            isinstance(self.spheres_per_roller, int) and self.spheres_per_roller >= 2,
            "an integer >= 2",
        )
        check(
            "roller_mass_fraction",
            _finite(self.roller_mass_fraction) and 0 < self.roller_mass_fraction <= 0.9,
            "in (0, 0.9]",
        )
        check(
            "friction",
            self.friction is None or (_finite(self.friction) and self.friction > 0),
            "None or > 0",
        )
        check(
            "solref",
            len(self.solref) == 2 and all(_finite(v) and v > 0 for v in self.solref),
            "two numbers > 0 (time constant [s], damping ratio)",
        )
        check(
            "solimp",
            len(self.solimp) == 5 and all(_finite(v) for v in self.solimp),
            "five finite numbers",
        )
        check("timestep", _finite(self.timestep) and 0 < self.timestep <= 0.01, "in (0, 0.01] s")
        check(
            "integrator",
            self.integrator in ("Euler", "RK4", "implicit", "implicitfast"),
            "one of Euler, RK4, implicit, implicitfast",
        )
        check("cone", self.cone in ("pyramidal", "elliptic"), "pyramidal or elliptic")
        check(
            "noslip_iterations",
            isinstance(self.noslip_iterations, int) and self.noslip_iterations >= 0,
            "an integer >= 0",
        )
        check(
            "rate_gain",
            self.rate_gain is None or (_finite(self.rate_gain) and self.rate_gain > 0),
            "None or > 0 N·m·s/rad",
        )
        check(
            "rate_time_constant",
            _finite(self.rate_time_constant) and self.rate_time_constant > 0,
            "> 0 s",
        )
        check(
            "torque_limit",
            self.torque_limit is None or (_finite(self.torque_limit) and self.torque_limit > 0),
            "None or > 0 N·m",
        )
        check("settle_time", _finite(self.settle_time) and self.settle_time >= 0, ">= 0 s")
        if not problems and self.solref[0] < 2 * self.timestep:
            problems.append(
                f"solref time constant {self.solref[0]!r} s must be at least twice the "
                f"timestep ({self.timestep!r} s), or MuJoCo silently softens the contact"
            )
        if problems:
            raise ConfigError(problems=[f"testbed settings: {p}" for p in problems])


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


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
    return motor.stall_torque * motor.gear_ratio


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


# ---- running it ---------------------------------------------------------------------------


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:
        raise ImportError(
            "the MuJoCo testbed needs the optional extra: pip install mecanum[mujoco]"
        ) from exc
    return mujoco


def _command_values(commands: Sequence[Command], times: np.ndarray, n: int) -> np.ndarray:
    """The commands at ``times``, shape (N, n); text is parsed by the safe expression parser."""
    from mecanum.expressions import Expression, parse_expression

    if isinstance(commands, (str, bytes)) or not isinstance(commands, Sequence):
        raise ShapeError(
            f"commands must be a sequence of {n} entries (one per wheel), "
            f"got {type(commands).__name__}"
        )
    if len(commands) != n:
        raise ShapeError(f"commands needs {n} entries (one per wheel), got {len(commands)}")
    out = np.empty((times.size, n))
    for i, c in enumerate(commands):
        name = f"commands[{i + 1}]"
        if isinstance(c, str):
            c = parse_expression(c, name=name)
        if isinstance(c, Expression):
            out[:, i] = c.evaluate(times)
            continue
        if isinstance(c, numbers.Real) and not isinstance(c, bool):
            value = np.full(times.shape, float(c))
        elif callable(c):
            value = np.asarray(c(times), dtype=float)
            if value.shape != times.shape:
                value = np.broadcast_to(value, times.shape) if value.ndim == 0 else value
            if value.shape != times.shape:
                raise ShapeError(
                    f"{name}: a callable must map the times (N,) to values (N,), "
                    f"got shape {value.shape}"
                )
        else:
            raise ShapeError(
                f"{name}: expected a number, an expression in t or a callable, "
                f"got {type(c).__name__}"
            )
        if not np.all(np.isfinite(value)):
            k = int(np.argmax(~np.isfinite(value)))
            raise DomainError(f"{name}: not finite at t = {times[k]:g} s")
        out[:, i] = value
    return out


class Testbed:
    """The roller-level MuJoCo model of a robot, ready to run.

    Parameters
    ----------
    robot : RobotSpec
        Needs [body] and wheel masses and inertias.
    rollers : int, default 8
        K, rollers per wheel.
    drive : {"rate", "torque"}, default "rate"
        What :meth:`run` commands: wheel rates [rad/s] or wheel torques [N·m].
    settings : TestbedSettings, optional

    Attributes
    ----------
    xml : str
        The MJCF text (:func:`mjcf`).
    model : mujoco.MjModel
        The compiled model; each run uses a fresh ``MjData``, so runs are independent.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> bed = Testbed(preset("nexus100"), rollers=6)
    >>> run = bed.run(["0.5*t"] * 4, t_end=0.1, dt=0.05)
    >>> run.source, run.t.tolist()
    ('mujoco testbed (6 rollers)', [0.0, 0.05, 0.1])
    """

    #: Not a test class, though its name starts with "Test" (pytest collects those).
    __test__ = False

    def __init__(
        self,
        robot: RobotSpec,
        *,
        rollers: int = 8,
        drive: str = "rate",
        settings: TestbedSettings | None = None,
    ) -> None:
        mujoco = _mujoco()
        self.settings = settings or TestbedSettings()
        self.xml = mjcf(robot, rollers=rollers, drive=drive, settings=self.settings)
        self.robot = robot
        self.rollers = int(rollers)
        self.drive = drive
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        n = robot.n_wheels
        self._wheel_qpos = np.array(
            [self.model.jnt_qposadr[self.model.joint(f"wheel{i}").id] for i in range(1, n + 1)]
        )
        self._wheel_dof = np.array(
            [self.model.jnt_dofadr[self.model.joint(f"wheel{i}").id] for i in range(1, n + 1)]
        )

    @property
    def source(self) -> str:
        """The ``source`` label of this testbed's runs."""
        return f"mujoco testbed ({self.rollers} rollers)"

    def run(
        self,
        commands: Sequence[Command],
        *,
        t_end: float,
        dt: float,
        pose0: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> MeasuredRun:
        """Drive the robot and record what its encoders and a motion-capture system would.

        Parameters
        ----------
        commands : sequence of n entries
            Per wheel (1..n): a number, an expression in ``t`` (text, parsed safely, or an
            :class:`~mecanum.expressions.Expression`) or a callable mapping times (N,) [s] to
            values (N,). Wheel rates [rad/s] for ``drive="rate"``, torques [N·m] for
            ``drive="torque"``. Applied at the start of each physics step (zero-order hold).
        t_end : float
            Duration [s], > 0.
        dt : float
            Sample interval [s]: rows at 0, dt, …, t_end; a whole number of time steps.
        pose0 : (x, y, ψ)
            Initial pose of G [m, m, rad].

        Returns
        -------
        MeasuredRun
            ``t``; ``phi`` (wheel hinge angles from their value at t = 0) and ``phidot``
            (N, n); ``pose`` (x, y of the chassis origin G, ψ its yaw, unwrapped);
            ``source = "mujoco testbed (K rollers)"``; ``meta["torque_Nm"]`` is the
            actuator torque on each wheel (N, n) [N·m] (read-only) during the last physics
            step before each sample (row 0: the first step's), and ``meta`` also holds the
            drive, K, the settings and the MuJoCo version.

        Raises
        ------
        DomainError
            If ``t_end`` or ``dt`` are not positive, or ``dt`` is not a multiple of the step.
        SimulationError
            If the state becomes non-finite or the chassis leaves the floor or tips over;
            the message gives the time reached.
        """
        mujoco = _mujoco()
        data, ctrl, n_sub, n_samples = self._prepare(commands, t_end, dt, pose0)
        t, phi, phidot, torque, pose = self._simulate(mujoco, data, ctrl, n_sub, n_samples)
        meta = {
            "testbed": "mujoco",
            "mujoco_version": mujoco.__version__,
            "rollers": self.rollers,
            "drive": self.drive,
            "robot": self.robot.name,
            "settings": _jsonable(asdict(self.settings)),
            "torque_Nm": torque,
        }
        return MeasuredRun(t=t, phi=phi, phidot=phidot, pose=pose, source=self.source, meta=meta)

    def _prepare(self, commands, t_end, dt, pose0):
        """A settled ``MjData`` at the initial pose and the commands of every step."""
        mujoco = _mujoco()
        n_sub, n_samples = self._grid(t_end, dt)
        data = mujoco.MjData(self.model)
        self._place(data, pose0)
        self._settle(mujoco, data)
        step_times = np.arange(n_sub * n_samples) * self.settings.timestep
        ctrl = _command_values(commands, step_times, self.robot.n_wheels)
        return data, ctrl, n_sub, n_samples

    def _simulate(self, mujoco, data, ctrl, n_sub, n_samples):
        """Step through the commands and record every ``n_sub``-th step (time-major arrays)."""
        model = self.model
        n = self.robot.n_wheels
        t = np.arange(n_samples + 1) * (n_sub * self.settings.timestep)
        phi = np.empty((n_samples + 1, n))
        phidot = np.empty_like(phi)
        torque = np.empty_like(phi)
        pose = np.empty((n_samples + 1, 3))
        phi0 = data.qpos[self._wheel_qpos].copy()
        data.ctrl[:] = ctrl[0]
        mujoco.mj_forward(model, data)
        self._record(data, 0, phi, phidot, torque, pose, phi0)
        z_rest = float(data.qpos[2])
        for k in range(n_samples):
            for j in range(k * n_sub, (k + 1) * n_sub):
                data.ctrl[:] = ctrl[j]
                mujoco.mj_step(model, data)
            self._record(data, k + 1, phi, phidot, torque, pose, phi0)
            self._check(data, t[k + 1], z_rest)
        pose[:, 2] = np.unwrap(pose[:, 2])
        torque.flags.writeable = False
        return t, phi, phidot, torque, pose

    def _grid(self, t_end: float, dt: float) -> tuple[int, int]:
        h = self.settings.timestep
        if not (_finite(t_end) and t_end > 0):
            raise DomainError(f"t_end must be > 0 s, got {t_end!r}")
        if not (_finite(dt) and 0 < dt <= t_end):
            raise DomainError(f"dt must be in (0, t_end] s, got {dt!r}")
        n_sub = round(dt / h)
        if n_sub < 1 or abs(n_sub * h - dt) > 1e-9 * dt:
            raise DomainError(
                f"dt = {dt:g} s must be a whole number of testbed time steps of {h:g} s"
            )
        n_samples = round(t_end / dt)
        if abs(n_samples * dt - t_end) > 1e-9 * t_end:
            raise DomainError(f"t_end = {t_end:g} s must be a whole number of dt = {dt:g} s")
        return n_sub, n_samples

    def _place(self, data, pose0: Sequence[float]) -> None:
        x0, y0, psi0 = (float(v) for v in pose0)
        data.qpos[0:2] = (x0, y0)
        data.qpos[3:7] = (math.cos(psi0 / 2), 0.0, 0.0, math.sin(psi0 / 2))

    def _settle(self, mujoco, data) -> None:
        """Let the chassis sink onto its rollers with the wheels held (not recorded)."""
        steps = round(self.settings.settle_time / self.settings.timestep)
        data.ctrl[:] = 0.0
        if steps:
            mujoco.mj_step(self.model, data, nstep=steps)
        data.time = 0.0

    def _record(self, data, k, phi, phidot, torque, pose, phi0) -> None:
        phi[k] = data.qpos[self._wheel_qpos] - phi0
        phidot[k] = data.qvel[self._wheel_dof]
        torque[k] = data.actuator_force
        w, x, y, z = data.qpos[3:7]
        pose[k] = (
            data.qpos[0],
            data.qpos[1],
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)),
        )

    def _check(self, data, t: float, z_rest: float) -> None:
        _w, x, y, _z = data.qpos[3:7]
        up = 1 - 2 * (x * x + y * y)  # z component of the chassis' z axis
        reach = max(w_.radius for w_ in self.robot.wheels)
        if (
            not np.all(np.isfinite(data.qpos))
            or not np.all(np.isfinite(data.qvel))
            or up < 0.5
            or abs(data.qpos[2] - z_rest) > reach
        ):
            raise SimulationError(
                f"{self.source}: the simulation failed at t = {t:g} s (non-finite state, "
                f"chassis tipped over or left the floor: height {data.qpos[2]:.4g} m, "
                f"tilt {math.degrees(math.acos(max(-1.0, min(1.0, up)))):.3g}°)"
            )


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    return value


# ---- what the testbed shows ---------------------------------------------------------------

#: Default surface speed R·|φ̇|max of the strafe-ratio runs [m/s]: a walking-pace robot.
STRAFE_SPEED = 0.4


def _unit_patterns(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """Wheel-rate patterns of pure forward and pure strafe motion, scaled to max |φ̇| = 1."""
    J = KinematicModel.of(robot).jacobian
    forward, strafe = J[:, 0], J[:, 1]
    return forward / np.abs(forward).max(), strafe / np.abs(strafe).max()


def kinematic_strafe_ratio(robot: RobotSpec) -> float:
    """Strafe over forward speed of the ideal kinematic model at the same max |φ̇|.

    With v_x = 1/max|J_B e_x| and v_y = 1/max|J_B e_y| per unit wheel rate
    (``docs/theory/kinematics.md`` (K4)), the ratio is max|J_B e_x| / max|J_B e_y|:
    1 for a Mecanum robot whose wheels all have |tan δ| = 1, tan|δ| for one with equal |δ|.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> round(kinematic_strafe_ratio(preset("nexus100")), 12)
    1.0
    """
    J = KinematicModel.of(robot).jacobian
    return float(np.abs(J[:, 0]).max() / np.abs(J[:, 1]).max())


def roller_strafe_factor(rollers: int) -> float:
    """The strafe speed of a K-roller wheel over the ideal wheel's: sin(π/K) / (π/K).

    The roller whose middle is at γ from the bottom constrains slip along the ground
    projection of its tilted axis, tan δ_eff = tan δ cos γ (module docstring); a strafe at
    a fixed wheel rate moves at R φ̇ tan δ_eff, and γ runs uniformly over [−π/K, π/K]
    while a roller passes. Forward driving does not depend on δ_eff, so this is also the
    testbed's strafe ratio relative to :func:`kinematic_strafe_ratio` in the limit of a
    seamless, perfectly round envelope, rigid contact and massless rollers.

    Examples
    --------
    >>> round(roller_strafe_factor(8), 4)
    0.9745
    """
    half = math.pi / rollers
    return math.sin(half) / half


def _pitch_window(phi_ref: np.ndarray, t: np.ndarray, start: float, pitch: float):
    """Fractional sample positions a, b with t[a] >= start and phi_ref(b) − phi_ref(a) a whole
    number of roller pitches (the largest that fits), by linear interpolation."""
    i0 = int(np.searchsorted(t, start))
    turns = math.floor((phi_ref[-1] - phi_ref[i0]) / pitch)
    if turns < 1:
        raise DomainError(
            "the strafe-ratio run is too short for one roller passage after the ramp; "
            "increase duration"
        )
    target = phi_ref[i0] + turns * pitch
    b = float(np.interp(target, phi_ref, np.arange(t.size)))
    return float(i0), b, turns * pitch


def _interp_rows(a: np.ndarray, where: float) -> np.ndarray:
    k = min(int(where), a.shape[0] - 2)
    f = where - k
    return (1 - f) * a[k] + f * a[k + 1]


def _distance_per_radian(
    run: MeasuredRun, pattern: np.ndarray, twist_dir: np.ndarray, start: float, rollers: int
) -> float:
    """Body-frame distance along ``twist_dir`` per radian of the fastest wheels [m/rad]."""
    fastest = np.abs(pattern) > 1 - 1e-9
    phi_ref = np.mean(np.abs(run.phi[:, fastest]), axis=1)
    a, b, turned = _pitch_window(phi_ref, run.t, start, 2 * math.pi / rollers)
    # Body-frame displacement, step by step (the heading hardly moves, but take it out).
    d = np.diff(run.pose[:, :2], axis=0)
    c, s = np.cos(run.pose[:-1, 2]), np.sin(run.pose[:-1, 2])
    steps = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    cum = np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    moved = _interp_rows(cum, b) - _interp_rows(cum, a)
    return float(moved @ twist_dir) / turned


def strafe_ratio(
    robot: RobotSpec,
    rollers: int = 8,
    *,
    speed: float = STRAFE_SPEED,
    duration: float = 2.0,
    ramp: float = 0.5,
    settings: TestbedSettings | None = None,
) -> float:
    """The testbed's strafe speed over its forward speed at the same wheel-rate magnitude.

    Two runs from rest: wheel rates ramped linearly over ``ramp`` seconds to the pure-forward
    and to the pure-strafe pattern of the kinematic model, each scaled to
    max |φ̇| = ``speed`` / R. The achieved speed of each is the body-frame distance along
    the commanded direction per radian turned by the fastest wheels, taken over the
    largest whole number of roller passages after the ramp (so the roller ripple averages
    out and the rate loop's small lag does not enter).

    Parameters
    ----------
    robot : RobotSpec
    rollers : int, default 8
        K.
    speed : float, default STRAFE_SPEED
        R·max|φ̇| [m/s].
    duration, ramp : float
        Length of each run and of its ramp [s].
    settings : TestbedSettings, optional

    Returns
    -------
    float
        v_strafe / v_forward [1]. The ideal kinematic model gives
        :func:`kinematic_strafe_ratio` (1 for a 45° Mecanum robot); the K-roller wheel
        about that times :func:`roller_strafe_factor`.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> 0.95 < strafe_ratio(preset("nexus100"), 8, duration=1.0, ramp=0.3) < 1.0
    True
    """
    if not (_finite(duration) and _finite(ramp) and 0 <= ramp < duration):
        raise DomainError(
            f"need 0 <= ramp < duration, got ramp = {ramp!r}, duration = {duration!r}"
        )
    if not (_finite(speed) and speed > 0):
        raise DomainError(f"speed must be > 0 m/s, got {speed!r}")
    bed = Testbed(robot, rollers=rollers, settings=settings)
    rate = speed / min(w.radius for w in robot.wheels)
    forward, strafe = _unit_patterns(robot)
    dt = bed.settings.timestep * max(1, round(0.005 / bed.settings.timestep))
    duration = dt * round(duration / dt)
    out = []
    for pattern, direction in ((forward, np.array([1.0, 0.0])), (strafe, np.array([0.0, 1.0]))):
        commands = [_ramped(rate * p, ramp) for p in pattern]
        run = bed.run(commands, t_end=duration, dt=dt)
        out.append(_distance_per_radian(run, pattern, direction, ramp + 0.1 * duration, rollers))
    return out[1] / out[0]


def _ramped(value: float, ramp: float) -> Callable[[np.ndarray], np.ndarray]:
    if ramp == 0:
        return lambda t: np.full(np.shape(t), value)
    return lambda t: value * np.minimum(np.asarray(t) / ramp, 1.0)


@dataclass(frozen=True, slots=True)
class StrafeRatioRow:
    """One row of :func:`strafe_ratio_table`.

    Attributes
    ----------
    rollers : int
        K.
    testbed : float
        :func:`strafe_ratio` on the testbed.
    roller_average : float
        The closed form :func:`kinematic_strafe_ratio` × :func:`roller_strafe_factor`.
    kinematic : float
        The ideal kinematic model's ratio.
    """

    rollers: int
    testbed: float
    roller_average: float
    kinematic: float


def strafe_ratio_table(
    robot: RobotSpec, rollers: Sequence[int] = (6, 8, 10, 12, 16), **options: Any
) -> tuple[StrafeRatioRow, ...]:
    """:func:`strafe_ratio` for several K, beside the closed form and the ideal model.

    ``options`` go to :func:`strafe_ratio` (``speed``, ``duration``, ``ramp``, ``settings``).
    """
    ideal = kinematic_strafe_ratio(robot)
    return tuple(
        StrafeRatioRow(
            rollers=k,
            testbed=strafe_ratio(robot, k, **options),
            roller_average=ideal * roller_strafe_factor(k),
            kinematic=ideal,
        )
        for k in rollers
    )


def realtime_factor(robot: RobotSpec, rollers: int = 8, sim_seconds: float = 2.0) -> float:
    """Simulated seconds per wall-clock second of the testbed stepping (no rendering).

    The robot drives a forward-strafe-turn mix of wheel rates (0.3 m/s scale) for
    ``sim_seconds``; the clock covers the stepping and recording of :meth:`Testbed.run`,
    not the model's compilation or the settling before t = 0.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> realtime_factor(preset("nexus100"), 6, sim_seconds=0.1) > 0
    True
    """
    if not (_finite(sim_seconds) and sim_seconds > 0):
        raise DomainError(f"sim_seconds must be > 0 s, got {sim_seconds!r}")
    mujoco = _mujoco()
    bed = Testbed(robot, rollers=rollers)
    model = KinematicModel.of(robot)
    rates = model.inverse(np.array([0.3, 0.15, 0.5]))
    commands = [_ramped(float(r), 0.2) for r in rates]
    dt = bed.settings.timestep * max(1, round(0.01 / bed.settings.timestep))
    t_end = dt * max(1, round(sim_seconds / dt))
    data, ctrl, n_sub, n_samples = bed._prepare(commands, t_end, dt, (0.0, 0.0, 0.0))
    start = time.perf_counter()
    bed._simulate(mujoco, data, ctrl, n_sub, n_samples)
    return t_end / (time.perf_counter() - start)
