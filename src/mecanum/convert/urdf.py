"""URDF: a robot's chassis, wheel joints and rollers to URDF, and a URDF's wheels to a robot.

The URDF is built and read with yourdfpy (the URDF library; imported inside the functions,
an optional dependency: ``pip install mecanum[urdf]``).

Export: ``base_link`` at the centre of mass G on the ground (z = 0), one continuous joint
per wheel named as the wheel (so that ros2_control, bags and ``--joints`` match), its
origin at the wheel centre (x_i, y_i, R_i) turned by the heading h_i, axis +y (the axle
e2 of ``docs/conventions.md``: a positive joint rate rolls the wheel forward), and on every
wheel a ring of rollers, each a continuous joint about its roller axis — the one piece of
URDF that says the roller angle δ: the roller at the bottom of the wheel has its axis along
s = sin δ e1 − cos δ e2. Masses and inertias of the robot file become the links' inertials
(the chassis' J_Gzz as izz; its ixx = iyy = izz/2, a flat plate, since the robot file has
no other).

Import: the wheel joints are the continuous (or revolute) joints with a horizontal axis
whose parent is not itself a wheel; each one's axis gives the heading, its child link's
cylinder (or sphere) the radius, and its rollers (the joints on the wheel link) the roller
angle, found by turning a roller about the axle to the bottom of the wheel. G is the
centre of mass of the links that are not wheels or rollers; without inertials, the base
link's origin. Positions, the chassis' J_Gzz about G and each wheel's J_w33 and J_w22
(rollers included) follow from the inertials.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass, field

import numpy as np

from mecanum.errors import ConfigError, InputError
from mecanum.geometry import BodySpec, RobotSpec, WheelSpec

__all__ = ["UrdfImport", "from_urdf", "to_urdf"]

#: Rollers per wheel written to a URDF.
ROLLERS = 8
#: |z| of a unit axis below this is horizontal (a wheel's axle).
_HORIZONTAL = 1e-9


def _yourdfpy():
    try:
        import yourdfpy
    except ImportError:  # pragma: no cover - the extra is installed in the project's venv
        raise InputError("URDF needs yourdfpy: pip install 'mecanum[urdf]' (or yourdfpy)",
                         kind="missing-dependency") from None  # fmt: skip
    return yourdfpy


def _frame(xyz, rotation: np.ndarray | None = None) -> np.ndarray:
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    T[:3, 3] = xyz
    return T


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def to_urdf(robot: RobotSpec, *, rollers: int = ROLLERS) -> str:
    """The robot as URDF text (``docs/conventions.md`` frames; see the module docstring).

    Parameters
    ----------
    robot : RobotSpec
    rollers : int
        Rollers per wheel, >= 2.

    Raises
    ------
    ConfigError
        For wheel or link names that collide, or fewer than 2 rollers.
    """
    yd = _yourdfpy()
    if rollers < 2:
        raise ConfigError(f"rollers must be >= 2 per wheel, got {rollers}")
    names = [w.name for w in robot.wheels]
    links = [f"{n}_link" for n in names]
    if "base_link" in names + links:
        raise ConfigError("a wheel may not be called base_link (the URDF's chassis link)")
    body_links = [yd.Link(name="base_link")]
    if robot.body is not None:
        j = robot.body.inertia
        body_links[0] = yd.Link(
            name="base_link",
            inertial=yd.Inertial(
                origin=np.eye(4), mass=robot.body.mass, inertia=np.diag([j / 2, j / 2, j])
            ),
        )
    span = max(max(abs(w.x), abs(w.y)) for w in robot.wheels)
    body_links[0].visuals.append(
        yd.Visual(
            name="chassis",
            origin=_frame((0, 0, max(w.radius for w in robot.wheels))),
            geometry=yd.Geometry(box=yd.Box(size=np.array([2 * span, 2 * span, 0.02 * span]))),
        )
    )
    all_links, joints = list(body_links), []
    for w, link in zip(robot.wheels, links, strict=True):
        width = 0.5 * w.radius
        cyl = yd.Geometry(cylinder=yd.Cylinder(radius=w.radius, length=width))
        along_axle = _frame((0, 0, 0), _rot_x(math.pi / 2))
        inertial = None
        if w.mass > 0 or w.inertia_axle > 0 or w.inertia_vertical > 0:
            inertial = yd.Inertial(
                origin=np.eye(4),
                mass=w.mass,
                inertia=np.diag([w.inertia_vertical, w.inertia_axle, w.inertia_vertical]),
            )
        all_links.append(
            yd.Link(
                name=link,
                inertial=inertial,
                visuals=[yd.Visual(name=f"{w.name}_visual", origin=along_axle, geometry=cyl)],
                collisions=[
                    yd.Collision(name=f"{w.name}_collision", origin=along_axle, geometry=cyl)
                ],
            )
        )
        joints.append(
            yd.Joint(
                name=w.name,
                type="continuous",
                parent="base_link",
                child=link,
                origin=_frame((w.x, w.y, w.radius), _rot_z(w.heading)),
                axis=np.array([0.0, 1.0, 0.0]),
            )
        )
        r_roller = 0.2 * w.radius
        rho = w.radius - r_roller
        s = np.array([math.sin(w.roller_angle), -math.cos(w.roller_angle), 0.0])
        for k in range(rollers):
            turn = _rot_y(2 * math.pi * k / rollers)
            axis = turn @ s
            radial = turn @ np.array([0.0, 0.0, -1.0])
            # the roller's frame: z along its axis, x outwards
            frame = np.column_stack([radial, np.cross(axis, radial), axis])
            roller = f"{w.name}_roller_{k + 1}"
            all_links.append(
                yd.Link(
                    name=f"{roller}_link",
                    visuals=[
                        yd.Visual(
                            name=f"{roller}_visual",
                            origin=np.eye(4),
                            geometry=yd.Geometry(
                                cylinder=yd.Cylinder(radius=r_roller, length=0.6 * w.radius)
                            ),
                        )
                    ],
                )
            )
            joints.append(
                yd.Joint(
                    name=roller,
                    type="continuous",
                    parent=link,
                    child=f"{roller}_link",
                    origin=_frame(rho * radial, frame),
                    axis=np.array([0.0, 0.0, 1.0]),
                )
            )
    urdf = yd.URDF(robot=yd.Robot(name=robot.name, links=all_links, joints=joints),
                   build_scene_graph=False, load_meshes=False)  # fmt: skip
    from lxml import etree  # yourdfpy's XML library

    from mecanum import __version__

    root = urdf.write_xml()
    root = root.getroot() if hasattr(root, "getroot") else root
    root.insert(0, etree.Comment(
        f" robot {robot.name!r}, exported by mecanum {__version__} (mecanum export, to urdf): "
        "base_link at the centre of mass G on the ground; one continuous joint per wheel, "
        "named as the wheel, axis +y = the axle (positive rolls the wheel forward); rollers "
        "on each wheel say its roller angle "))  # fmt: skip
    return etree.tostring(root, xml_declaration=True, pretty_print=True, encoding="utf-8").decode(
        "utf-8"
    )


@dataclass(frozen=True)
class UrdfImport:
    """A robot read from a URDF, and what the reader had to assume.

    Attributes
    ----------
    robot : RobotSpec
    joints : tuple of str
        The wheel joints, in the robot's wheel order.
    centre_of_mass : ndarray, shape (2,)
        G in the URDF's base link frame [m].
    warnings : tuple of str
    """

    robot: RobotSpec
    joints: tuple[str, ...]
    centre_of_mass: np.ndarray
    warnings: tuple[str, ...] = field(default=())


def _origin(joint) -> np.ndarray:
    return np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)


def _radius(link) -> float | None:
    for group in (link.collisions, link.visuals):
        for item in group:
            g = item.geometry
            if g is not None and g.cylinder is not None:
                return float(g.cylinder.radius)
            if g is not None and g.sphere is not None:
                return float(g.sphere.radius)
    return None


def _inertia_in_base(link, T: np.ndarray) -> tuple[float, np.ndarray, np.ndarray] | None:
    """(mass, centre of mass in base, inertia about it in base axes) of a link, or None."""
    inertial = link.inertial
    if inertial is None or not inertial.mass:
        return None
    Ti = T @ (np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, float))
    I_local = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia)
    R = Ti[:3, :3]
    return float(inertial.mass), Ti[:3, 3], R @ I_local @ R.T


def _shifted(I: np.ndarray, mass: float, d: np.ndarray) -> np.ndarray:
    """Inertia about a point at −d from the centre of mass (parallel axes)."""
    return I + mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))


def from_urdf(source: str | os.PathLike, *, roller_angles_deg=None, wheel_radius=None,
              name: str | None = None) -> UrdfImport:  # fmt: skip
    """The robot of a URDF's wheel joints.

    Parameters
    ----------
    source : path
        The URDF file.
    roller_angles_deg : sequence of float, optional
        δ per wheel [deg], in the robot's wheel order, for a URDF without roller joints
        (replaces what rollers say).
    wheel_radius : float, optional
        R [m] of every wheel, for a URDF whose wheel links carry no cylinder or sphere.
    name : str, optional
        The robot's name; default the URDF's.

    Returns
    -------
    UrdfImport

    Raises
    ------
    InputError
        Naming the file: no wheel joints, a wheel without radius or roller angle, a wrong
        number of roller angles, a file yourdfpy cannot read.
    """
    yd = _yourdfpy()
    where = str(source)
    if not os.path.isfile(where):
        raise ConfigError(f"{where}: no such file")
    # yourdfpy logs what it could not parse before it tries again; the error says it once.
    log = logging.getLogger("yourdfpy")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        urdf = yd.URDF.load(where, build_scene_graph=False, load_meshes=False,
                            load_collision_meshes=False)  # fmt: skip
    except Exception as exc:  # yourdfpy raises its own errors and lxml's
        raise ConfigError(f"{where}: not a URDF yourdfpy can read: {exc}") from None
    finally:
        log.setLevel(level)
    joints = list(urdf.robot.joints)
    link_map = {link.name: link for link in urdf.robot.links}
    children = {j.child for j in joints}
    roots = [link.name for link in urdf.robot.links if link.name not in children]
    if not roots:
        raise ConfigError(f"{where}: no root link (every link is a joint's child)")
    T = {roots[0]: np.eye(4)}
    pending = list(joints)
    while pending:
        ready = [j for j in pending if j.parent in T]
        if not ready:
            break
        for j in ready:
            T[j.child] = T[j.parent] @ _origin(j)
            pending.remove(j)
    candidates = []
    for j in joints:
        if j.type not in ("continuous", "revolute") or j.child not in T:
            continue
        axis = T[j.child][:3, :3] @ (np.array([1.0, 0, 0]) if j.axis is None else j.axis)
        axis = axis / np.linalg.norm(axis)
        if abs(axis[2]) < _HORIZONTAL:
            candidates.append((j, axis))
    wheel_links = {j.child for j, _ in candidates}
    wheels = [(j, a) for j, a in candidates if j.parent not in wheel_links]
    if not wheels:
        raise ConfigError(
            f"{where}: no wheel joints (continuous or revolute joints with a "
            "horizontal axis); mecanum needs at least 3"
        )
    if roller_angles_deg is not None and len(roller_angles_deg) != len(wheels):
        raise ConfigError(
            f"{where}: {len(roller_angles_deg)} roller angles given for {len(wheels)} wheel joints"
        )
    subtree: dict[str, list[str]] = {}
    for j, _ in wheels:
        members, frontier = [j.child], [j.child]
        while frontier:
            nxt = [k.child for k in joints if k.parent in frontier]
            members += nxt
            frontier = nxt
        subtree[j.name] = members
    in_wheels = {m for ms in subtree.values() for m in ms}
    problems, warnings = [], []
    # G: the centre of mass of the links that are neither wheels nor rollers.
    body_parts = [p for p in (_inertia_in_base(link_map[n], T[n]) for n in T
                              if n not in in_wheels) if p is not None]  # fmt: skip
    if body_parts:
        m_body = sum(p[0] for p in body_parts)
        com = sum(p[0] * p[1] for p in body_parts) / m_body
        izz = sum(_shifted(p[2], p[0], p[1] - com)[2, 2] for p in body_parts)
        body = BodySpec(mass=m_body, inertia=float(izz))
    else:
        com = T[roots[0]][:3, 3].copy()
        body = None
        warnings.append(
            f"{where}: no inertials on the chassis links: G is taken at the "
            f"origin of {roots[0]!r} and the robot file has no [body]"
        )
    specs = []
    for index, (j, axle) in enumerate(wheels):
        Tw = T[j.child]
        centre = Tw[:3, 3]
        heading = math.atan2(-axle[0], axle[1])
        e1 = np.array([math.cos(heading), math.sin(heading), 0.0])
        radius = wheel_radius if wheel_radius is not None else _radius(link_map[j.child])
        if radius is None:
            problems.append(f"{where}: wheel joint {j.name!r}: link {j.child!r} has no "
                            "cylinder or sphere to take the radius from; give the wheel "
                            "radius")  # fmt: skip
            continue
        if roller_angles_deg is not None:
            delta = math.radians(float(roller_angles_deg[index]))
        else:
            delta = _roller_angle(joints, j, T, centre, axle, e1)
            if delta is None:
                problems.append(
                    f"{where}: wheel joint {j.name!r} has no roller joints to "
                    "take the roller angle from; give the roller angles"
                )
                continue
        mass = j33 = j22 = 0.0
        parts = [p for p in (_inertia_in_base(link_map[n], T[n]) for n in subtree[j.name])
                 if p is not None]  # fmt: skip
        if parts:
            mass = sum(p[0] for p in parts)
            I = sum(_shifted(p[2], p[0], p[1] - centre) for p in parts)
            j33 = float(axle @ I @ axle)
            j22 = float(I[2, 2])
        specs.append(WheelSpec(
            name=j.name, x=float(centre[0] - com[0]), y=float(centre[1] - com[1]),
            radius=float(radius), roller_angle=delta, heading=heading, mass=mass,
            inertia_axle=max(j33, 0.0), inertia_vertical=max(j22, 0.0)))  # fmt: skip
    if problems:
        raise ConfigError(problems=problems)
    order = _wheel_order(specs)
    specs = [specs[i] for i in order]
    try:
        robot = RobotSpec(
            name=name or urdf.robot.name or "urdf",
            wheels=tuple(specs),
            body=body,
            description=f"imported from {os.path.basename(where)}",
        )
    except ConfigError as exc:
        raise ConfigError(problems=[f"{where}: {p}" for p in exc.problems]) from None
    return UrdfImport(robot=robot, joints=tuple(s.name for s in specs),
                      centre_of_mass=com[:2].copy(), warnings=tuple(warnings))  # fmt: skip


def _roller_angle(joints, wheel_joint, T, centre, axle, e1) -> float | None:
    """δ from the first roller joint on the wheel link, turned to the bottom of the wheel."""
    for k in joints:
        if k.parent != wheel_joint.child or k.type not in ("continuous", "revolute"):
            continue
        Tr = T[k.child]
        axis = Tr[:3, :3] @ (np.array([1.0, 0, 0]) if k.axis is None else k.axis)
        p = Tr[:3, 3] - centre
        p = p - axle * (p @ axle)  # in the wheel's plane
        if np.linalg.norm(p) < 1e-12:
            continue
        # the turn about the axle that takes p to straight down (−z)
        down = np.array([0.0, 0.0, -1.0])
        angle = math.atan2(np.cross(p, down) @ axle, p @ down)
        c, s = math.cos(angle), math.sin(angle)
        K = np.array([[0, -axle[2], axle[1]], [axle[2], 0, -axle[0]], [-axle[1], axle[0], 0]])
        turned = (np.eye(3) + s * K + (1 - c) * K @ K) @ axis
        delta = math.atan2(turned @ e1, -(turned @ axle))
        if delta > math.pi / 2:
            delta -= math.pi
        elif delta <= -math.pi / 2:
            delta += math.pi
        return delta
    return None


def _wheel_order(specs: list[WheelSpec]) -> list[int]:
    """Four wheels in mecanum's order (front-left, front-right, rear-left, rear-right) when
    each corner has one; else the URDF's order."""
    if len(specs) != 4:
        return list(range(len(specs)))
    corner = {}
    for i, s in enumerate(specs):
        if s.x == 0 or s.y == 0:
            return list(range(4))
        corner[(s.x > 0, s.y > 0)] = i
    keys = [(True, True), (True, False), (False, True), (False, False)]
    if len(corner) != 4:
        return list(range(4))
    return [corner[k] for k in keys]
