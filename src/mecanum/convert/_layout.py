"""What the other tools can represent: the layouts they assume, checked and measured.

WPILib, Road Runner and ROS 2 each assume a layout (four Mecanum wheels in the thesis
pattern, or n omni wheels on a circle); a robot outside it cannot be exported without
changing what it does, so every export first asks these functions, which name every
difference at once (``docs/conventions.md``, "Converting to other tools").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import wheel_jacobian

__all__ = ["MecanumLayout", "OmniLayout", "mecanum_layout", "omni_layout"]

#: Relative tolerance of "equal" lengths and angles: values read from files agree to the
#: last bits; a real difference (a wheel 0.1 mm off) is many orders above it.
SAME = 1e-12

_CORNERS = ("front-left", "front-right", "rear-left", "rear-right")
_SIGNS = ((1, 1), (1, -1), (-1, 1), (-1, -1))
_PATTERN = (1, -1, -1, 1)


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.6g}°"


@dataclass(frozen=True, slots=True)
class MecanumLayout:
    """Four Mecanum wheels in the thesis pattern (δ, −δ, −δ, δ), headings 0.

    Attributes
    ----------
    positions : tuple of (float, float)
        (x_i, y_i) of wheels 1..4 from G [m].
    radii : tuple of float
        R_i [m].
    roller_angle : float
        δ = δ_1 [rad] (δ_2 = δ_3 = −δ, δ_4 = δ).
    l1, l2, d1, d2 : float
        The rectangle's half-sizes from G [m] (front, rear, left, right), when the wheels
        form one (else NaN).
    """

    positions: tuple[tuple[float, float], ...]
    radii: tuple[float, ...]
    roller_angle: float
    l1: float
    l2: float
    d1: float
    d2: float

    @property
    def radius(self) -> float:
        """The common radius [m] (wheel 1's)."""
        return self.radii[0]


def mecanum_layout(
    robot: RobotSpec,
    tool: str,
    *,
    rectangle: bool = True,
    symmetric: bool = False,
    equal_radii: bool = True,
    roller_angle: float | None = math.pi / 4,
) -> MecanumLayout:
    """The robot as four Mecanum wheels in the thesis pattern, or every reason it is not.

    Parameters
    ----------
    robot : RobotSpec
    tool : str
        The tool's name, for the messages (``"WPILib"``).
    rectangle : bool
        The wheels must sit on the corners of a rectangle aligned with the body axes
        (wheel 1 front-left, 2 front-right, 3 rear-left, 4 rear-right).
    symmetric : bool
        ... centred on G (l1 = l2, d1 = d2).
    equal_radii : bool
        All four radii equal.
    roller_angle : float or None
        δ_1 must be this [rad]; None: any δ, the pattern (δ, −δ, −δ, δ) still required.

    Raises
    ------
    ConfigError
        Listing every difference, each naming the wheel (1-based) and the value.
    """
    problems: list[str] = []
    name = robot.name
    if robot.n_wheels != 4:
        raise ConfigError(f"{tool} takes four Mecanum wheels; robot {name!r} has {robot.n_wheels}")
    w = robot.wheels
    scale = max(max(abs(x.x), abs(x.y)) for x in w)
    d1 = w[0].roller_angle
    want = d1 if roller_angle is None else roller_angle
    for i, (wheel, sign) in enumerate(zip(w, _PATTERN, strict=True), 1):
        if abs(math.sin(wheel.heading)) > SAME or math.cos(wheel.heading) < 0:
            problems.append(
                f"wheel {i} ({wheel.name}): heading_deg must be 0 for {tool}, "
                f"got {math.degrees(wheel.heading):.6g}"
            )
        if abs(wheel.roller_angle - sign * want) > SAME:
            problems.append(
                f"wheel {i} ({wheel.name}): {tool} assumes roller angles "
                f"({_deg(want)}, {_deg(-want)}, {_deg(-want)}, {_deg(want)}) for wheels 1-4, "
                f"got {_deg(wheel.roller_angle)}")  # fmt: skip
    if equal_radii and any(abs(x.radius - w[0].radius) > SAME * w[0].radius for x in w):
        radii = ", ".join(f"{x.radius:g}" for x in w)
        problems.append(f"{tool} takes one wheel radius; the radii are {radii} m")
    for i, (wheel, (sx, sy), corner) in enumerate(zip(w, _SIGNS, _CORNERS, strict=True), 1):
        if rectangle and not (sx * wheel.x > 0 and sy * wheel.y > 0):
            problems.append(f"wheel {i} ({wheel.name}) must be the {corner} wheel for {tool}; "
                            f"it is at ({wheel.x:g}, {wheel.y:g}) m")  # fmt: skip
    l1 = l2 = dl = dr = math.nan
    if rectangle and not problems:
        tol = SAME * scale
        if abs(w[0].x - w[1].x) > tol or abs(w[2].x - w[3].x) > tol:
            problems.append(
                f"{tool}: the front wheels (1, 2) and the rear wheels (3, 4) must "
                "each share an axle (equal x_m)"
            )
        if abs(w[0].y - w[2].y) > tol or abs(w[1].y - w[3].y) > tol:
            problems.append(
                f"{tool}: the left wheels (1, 3) and the right wheels (2, 4) must "
                "each share a track (equal y_m)"
            )
        l1, l2, dl, dr = w[0].x, -w[2].x, w[0].y, -w[1].y
        if not problems and symmetric and (abs(l1 - l2) > tol or abs(dl - dr) > tol):
            problems.append(
                f"{tool} assumes the centre of mass G midway between the wheels; G is "
                f"{(l1 - l2) / 2:+.6g} m ahead of and {(dl - dr) / 2:+.6g} m left of their "
                "centre (l1 = l2 and d1 = d2 are needed)")  # fmt: skip
    if problems:
        raise ConfigError(problems=[f"robot {name!r}: {p}" for p in problems])
    return MecanumLayout(
        positions=tuple((x.x, x.y) for x in w), radii=tuple(x.radius for x in w),
        roller_angle=d1, l1=l1, l2=l2, d1=dl, d2=dr)  # fmt: skip


@dataclass(frozen=True, slots=True)
class OmniLayout:
    """n omni wheels evenly spaced on a circle about G, as ros2_controllers' omni controller.

    Attributes
    ----------
    order : tuple of int
        0-based mecanum wheel indices in the controller's order (anticlockwise from the
        first wheel at ``wheel_offset``).
    wheel_offset : float
        Polar angle of the first wheel from body +x [rad].
    robot_radius : float
        Distance of the wheels from G [m].
    wheel_radius : float
        R [m].
    signs : tuple of int
        +1 where the controller's positive wheel rate is mecanum's, −1 where it is the
        opposite (the wheel's heading is its polar angle + 90°, as mecanum's kiwi preset),
        in the controller's order.
    """

    order: tuple[int, ...]
    wheel_offset: float
    robot_radius: float
    wheel_radius: float
    signs: tuple[int, ...]


def omni_layout(robot: RobotSpec, tool: str = "omni_wheel_drive_controller") -> OmniLayout:
    """The robot as omni wheels evenly on a circle, or every reason it is not.

    The controller's wheel i at polar angle α_i = wheel_offset + 2πi/n turns at
    (sin α_i vx − cos α_i vy − ρ ω)/r: a wheel rolling along α_i − 90° (clockwise tangent).

    Raises
    ------
    ConfigError
        Listing every difference.
    """
    problems: list[str] = []
    w = robot.wheels
    n = len(w)
    r0 = w[0].radius
    angles = [math.atan2(x.y, x.x) for x in w]
    dist = [math.hypot(x.x, x.y) for x in w]
    rho = dist[0]
    for i, x in enumerate(w, 1):
        if abs(abs(math.sin(x.roller_angle)) - 1) > SAME:
            problems.append(f"wheel {i} ({x.name}): {tool} takes omni wheels (roller angle ±90°), "
                            f"got {_deg(x.roller_angle)}")  # fmt: skip
        if abs(x.radius - r0) > SAME * r0:
            problems.append(f"wheel {i} ({x.name}): radius {x.radius:g} m differs from wheel 1's "
                            f"{r0:g} m; {tool} takes one wheel radius")  # fmt: skip
        if abs(dist[i - 1] - rho) > SAME * rho:
            problems.append(
                f"wheel {i} ({x.name}) is {dist[i - 1]:.6g} m from G, wheel 1 "
                f"{rho:.6g} m; {tool} needs every wheel at robot_radius"
            )
    order = sorted(range(n), key=lambda k: (angles[k] - angles[0]) % (2 * math.pi))
    step = 2 * math.pi / n
    for k, idx in enumerate(order):
        gap = (angles[idx] - angles[order[0]]) % (2 * math.pi)
        if abs(gap - k * step) > 1e-9:
            problems.append(
                f"{tool} needs the wheels evenly spaced ({math.degrees(step):.6g}° apart); "
                f"wheel {idx + 1} ({w[idx].name}) is at {math.degrees(angles[idx]):.6g}°"
            )
            break
    signs = []
    if not problems:
        J = wheel_jacobian(robot)
        for k, idx in enumerate(order):
            a = angles[order[0]] + k * step
            row = [math.sin(a) / r0, -math.cos(a) / r0, -rho / r0]
            if all(abs(J[idx, j] - row[j]) <= 1e-9 * abs(row[2]) + 1e-12 for j in range(3)):
                signs.append(1)
            elif all(abs(J[idx, j] + row[j]) <= 1e-9 * abs(row[2]) + 1e-12 for j in range(3)):
                signs.append(-1)
            else:
                problems.append(
                    f"wheel {idx + 1} ({w[idx].name}) must roll along the tangent of the "
                    f"circle (heading_deg {math.degrees(a) - 90:.6g} or "
                    f"{math.degrees(a) + 90:.6g}), got {math.degrees(w[idx].heading):.6g}"
                )
    if problems:
        raise ConfigError(problems=[f"robot {robot.name!r}: {p}" for p in problems])
    return OmniLayout(order=tuple(order), wheel_offset=angles[order[0]], robot_radius=rho,
                      wheel_radius=r0, signs=tuple(signs))  # fmt: skip
