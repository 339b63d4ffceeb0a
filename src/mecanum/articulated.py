"""Articulated planar mechanisms: a robot towing a trailer on a rod, as wheel constraints.

One generic model (``docs/theory/trailers.md``): rigid bodies in the plane — the robot
chassis, the rod, the trailer — joined by pin or fixed joints, carrying wheels. Each
wheel imposes velocity constraints on the generalized rates q̇, stacked as A(q) q̇ = 0:

* a Mecanum / omni wheel one, along the axis of its ground roller, (T3);
* a conventional wheel two: rolling, v·e1 = R φ̇, and no side slip, v·e2 = 0, (T4).

Every row is built by vector algebra from the velocity of the wheel centre, a linear
function of q̇ (:meth:`PlanarMechanism.point_velocity_matrix`, (T2)); no matrix of the
thesis is typed in. The rank of A gives the degrees of freedom, the square blocks of A
tell which known wheel rates determine the motion and where they stop doing so.

For the robot–trailer system (thesis §2.6, four scenarios):

==========  ====================  ======  ========================================
 scenario    trailer wheels        joint   coordinates q
==========  ====================  ======  ========================================
 1           conventional          free    x, y, ψ, β, θ, φ_1..φ_{n+2}
 2           conventional          fixed   x, y, ψ, θ, φ_1..φ_{n+2}   (β ≡ θ)
 3           Mecanum               free    x, y, ψ, β, θ, φ_1..φ_{n+2}
 4           Mecanum               fixed   x, y, ψ, θ, φ_1..φ_{n+2}   (β ≡ θ)
==========  ====================  ======  ========================================

(x, y, ψ): the pose of the robot's centre of mass G; β: the world direction of the rod,
from the trailer joint towards the robot hitch; θ: the trailer heading; robot wheels are
1..n, trailer wheel n+1 (left, "5") sits at T + p e2(θ) and n+2 (right, "6") at
T − p e2(θ), T the trailer centre (``docs/conventions.md``, trailer angles). A fixed
joint (β = θ, the rod perpendicular to the axle) is holonomic and eliminated: the rod and
the trailer share the coordinate θ.

Python indices are 0-based (``known=(0, 1, 2, 4)`` is wheels {1, 2, 3, 5}); every message
names wheels 1-based, as files and the command line do.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mecanum._columns import motion_columns
from mecanum._validation import check_finite, check_nonnegative, check_positive
from mecanum.errors import ConfigError, ShapeError, SimulationError, SingularConfigurationError
from mecanum.geometry import MIN_SIN_ROLLER, RobotSpec
from mecanum.simulate._integrate import (
    ATOL_FRACTION,
    DEFAULT_RTOL,
    DIVERGENCE_RATE,
    STEP_SLACK,
    guard_inputs,
    initial_angles,
    output_times,
)

__all__ = [
    "NEAR_SINGULAR_CONDITION",
    "SINGULAR_CONDITION",
    "ArticulatedModel",
    "KnownSetAnalysis",
    "PlanarMechanism",
    "RigidBody",
    "TrailerRun",
    "TrailerSpec",
    "WheelMount",
    "scenario_of",
    "simulate_trailer",
]

#: A solved block whose scaled condition number exceeds this is singular: the known wheel
#: rates no longer determine the motion (the solution would lose half of float64's digits,
#: and the rates it gives grow without bound as the configuration approaches the set).
SINGULAR_CONDITION = 1e8
#: A run whose rates diverge (> DIVERGENCE_RATE) while the solved block's condition number
#: exceeds this has met a singular configuration: near one the unknown rates grow like the
#: condition number, and at a fold of the motion like 1/√(t* − t), so the adaptive
#: integrator reaches the rate limit (condition ~1e5-1e6) before it reaches
#: SINGULAR_CONDITION. A well-conditioned run with such rates diverges for another reason.
NEAR_SINGULAR_CONDITION = 1e3
#: Singular values below this fraction of the largest count as zero in generic-rank tests.
RANK_TOLERANCE = 1e-9
#: Seed of the random configurations on which generic ranks are evaluated (reproducible).
GENERIC_SEED = 20_26_06
#: Number of random configurations for generic ranks: a rank drop at all of them by chance
#: has probability zero (the singular sets are curves in the angle plane).
GENERIC_SAMPLES = 4
#: Samples per line when scanning the configuration angles for singularities (0.5° apart).
SCAN_SAMPLES = 720
#: Lines of the other angle in a 2-D scan; offset from round angles so that no line lies on
#: a singular set by construction.
SCAN_LINES = 24
#: Two roots on one line closer than this [rad] are the same root (bisection refines each
#: to ~1e-15; a double root found by minimisation to ~1e-8).
ROOT_MATCH = 1e-7
#: A root on every scan line within this [rad] of a value is a singular value of that angle.
LINE_MATCH = 1e-6

_WHEEL_TYPES = ("conventional", "mecanum")
_JOINTS = ("free", "fixed")


# -- the trailer as data ---------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class TrailerSpec:
    """A two-wheel trailer towed on a rod, in SI units (``docs/theory/trailers.md``).

    ::

                 e1(θ)                     robot hitch H
        wheel 5   ^            rod, length l      o
          [==]    |      J o-----------------------
           |      T--> c  (joint J = T + c e1(θ); the rod points from J to H along e1(β))
          [==]
        wheel 6          (wheel 5 at T + p e2(θ), wheel 6 at T − p e2(θ))

    Parameters
    ----------
    rod_length : float
        l, from the robot hitch H to the trailer joint J [m], > 0. With the default
        ``trailer_hitch = 0`` the joint is the trailer centre T (thesis: T = G − l e1(β)).
    half_track : float
        p, half the distance between the trailer wheels [m], > 0.
    wheel_radius : float
        R_t, rolling radius of both trailer wheels [m], > 0.
    wheel_type : {"conventional", "mecanum"}
        Conventional wheels (rolling + no side slip) or roller wheels (Mecanum, omni).
    roller_angles : (float, float) or None
        (δ5, δ6) [rad], measured as for the robot wheels in the trailer wheel frame
        (e1(θ), e2(θ)); required for ``"mecanum"``, must be None for ``"conventional"``
        (a roller angle on a wheel without rollers is a mistake, not a default).
    joint : {"free", "fixed"}
        The rod–trailer joint: a free pin, or fixed with the rod perpendicular to the
        trailer axle (β = θ). The rod–robot joint is always a free pin.
    robot_hitch : (float, float), default (0, 0)
        Position of the hitch H on the robot, body frame, from G [m].
    trailer_hitch : float, default 0
        c, position of the joint J on the trailer axis, J = T + c e1(θ) [m]; positive
        ahead of the axle (towards the robot when towing).
    hitch_angle_limit : float or None, default None
        Largest allowed articulation angle [rad], in (0, π]: |β − ψ| at the robot hitch
        (0 when the rod trails straight behind the robot) and, for a free joint, also
        |β − θ| at the trailer joint (0 when the trailer is aligned with the rod), both
        wrapped to (−π, π]. A simulation that exceeds it stops (:class:`SimulationError`).
        None: no limit.
    rod_mass, rod_inertia : float, default 0
        Rod mass [kg] and its inertia about the vertical through its midpoint [kg·m²],
        >= 0 (dynamics only).
    mass, inertia : float or None, default None
        Trailer mass [kg] (centre of mass at T) and inertia about the vertical through T
        [kg·m²], > 0 when given (dynamics only; None: not given).
    wheel_inertia_axle : float, default 0
        Inertia of each trailer wheel about its axle [kg·m²], >= 0 (dynamics only).

    Raises
    ------
    ConfigError
        Listing every invalid field, named as in the trailer file (``trailer.rod_length_m``).

    Examples
    --------
    >>> spec = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                    wheel_type="conventional", joint="free")
    >>> spec.scenario
    1
    >>> TrailerSpec(rod_length=-0.3, half_track=0.1, wheel_radius=0.0645,
    ...             wheel_type="mecanum", joint="free")  # doctest: +NORMALIZE_WHITESPACE
    Traceback (most recent call last):
    ...
    mecanum.errors.ConfigError: trailer.rod_length_m must be > 0, got -0.3
    trailer.roller_angle_deg is missing: wheel_type "mecanum" needs the roller angles [δ5, δ6]
    """

    rod_length: float
    half_track: float
    wheel_radius: float
    wheel_type: str
    joint: str
    roller_angles: tuple[float, float] | None = None
    robot_hitch: tuple[float, float] = (0.0, 0.0)
    trailer_hitch: float = 0.0
    hitch_angle_limit: float | None = None
    rod_mass: float = 0.0
    rod_inertia: float = 0.0
    mass: float | None = None
    inertia: float | None = None
    wheel_inertia_axle: float = 0.0

    def __post_init__(self) -> None:
        # Pairs given as lists or arrays become tuples: the spec stays hashable (a cache key).
        for name in ("roller_angles", "robot_hitch"):
            value = getattr(self, name)
            if isinstance(value, list | np.ndarray):
                object.__setattr__(
                    self, name, tuple(value.tolist() if isinstance(value, np.ndarray) else value)
                )
        problems: list[str] = []
        problems += check_positive("rod_length_m", self.rod_length)
        problems += check_positive("half_track_m", self.half_track)
        problems += check_positive("wheel_radius_m", self.wheel_radius)
        if self.wheel_type not in _WHEEL_TYPES:
            problems.append(
                f'wheel_type must be "conventional" or "mecanum", got {self.wheel_type!r}'
            )
        if self.joint not in _JOINTS:
            problems.append(f'joint must be "free" or "fixed", got {self.joint!r}')
        problems += self._roller_problems()
        hitch = self.robot_hitch
        if not isinstance(hitch, tuple) or len(hitch) != 2:
            problems.append(f"robot_hitch must be two numbers (x, y) [m], got {hitch!r}")
        else:
            problems += check_finite("robot_hitch_x_m", hitch[0])
            problems += check_finite("robot_hitch_y_m", hitch[1])
        problems += check_finite("trailer_hitch_m", self.trailer_hitch)
        if self.hitch_angle_limit is not None:
            found = check_finite("hitch_angle_limit_deg", self.hitch_angle_limit)
            if not found and not 0 < self.hitch_angle_limit <= math.pi:
                found.append(
                    f"hitch_angle_limit_deg must be in (0, 180], got "
                    f"{math.degrees(self.hitch_angle_limit):g}"
                )
            problems += found
        problems += check_nonnegative("rod_mass_kg", self.rod_mass)
        problems += check_nonnegative("rod_inertia_kg_m2", self.rod_inertia)
        if self.mass is not None:
            problems += check_positive("mass_kg", self.mass)
        if self.inertia is not None:
            problems += check_positive("inertia_kg_m2", self.inertia)
        problems += check_nonnegative("wheel_inertia_axle_kg_m2", self.wheel_inertia_axle)
        if problems:
            raise ConfigError(problems=[f"trailer.{p}" for p in problems])

    def _roller_problems(self) -> list[str]:
        angles = self.roller_angles
        if self.wheel_type == "conventional":
            if angles is not None:
                return [
                    'roller_angle_deg is given but wheel_type is "conventional": '
                    "conventional wheels have no rollers (remove it, or set "
                    'wheel_type = "mecanum")'
                ]
            return []
        if self.wheel_type != "mecanum":
            return []
        if angles is None:
            return [
                'roller_angle_deg is missing: wheel_type "mecanum" needs the roller angles [δ5, δ6]'
            ]
        if not isinstance(angles, tuple) or len(angles) != 2:
            return [f"roller_angle_deg must be two angles [δ5, δ6], got {angles!r}"]
        problems = []
        for k, (label, a) in enumerate(zip(("δ5", "δ6"), angles, strict=True)):
            found = check_finite(f"roller_angle_deg[{k + 1}] ({label})", a)
            if not found and abs(math.sin(a)) < MIN_SIN_ROLLER:
                found.append(
                    f"roller_angle_deg[{k + 1}] ({label}) = {math.degrees(a):g} makes the "
                    "wheel unable to drive or be driven (sin δ = 0: rollers parallel to the "
                    "axle); Mecanum wheels use ±45, omni wheels 90"
                )
            problems += found
        return problems

    @property
    def scenario(self) -> int:
        """The thesis scenario: 1 conventional/free, 2 conventional/fixed, 3 Mecanum/free,
        4 Mecanum/fixed."""
        return scenario_of(self)


def scenario_of(trailer: TrailerSpec) -> int:
    """The thesis §2.6 scenario (1..4) of a trailer: wheel type × rod–trailer joint.

    Examples
    --------
    >>> scenario_of(TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...             wheel_type="mecanum", roller_angles=(0.785, -0.785), joint="fixed"))
    4
    """
    return 1 + (trailer.joint == "fixed") + 2 * (trailer.wheel_type == "mecanum")


_SCENARIO_NAMES = {
    1: "conventional trailer wheels, free rod–trailer joint",
    2: "conventional trailer wheels, fixed rod–trailer joint (β = θ)",
    3: "Mecanum trailer wheels, free rod–trailer joint",
    4: "Mecanum trailer wheels, fixed rod–trailer joint (β = θ)",
}


# -- the generic planar mechanism ------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class RigidBody:
    """One rigid body of a :class:`PlanarMechanism`.

    Parameters
    ----------
    name : str
    angle_index : int
        Its heading is ``q[angle_index] + angle_offset`` [rad]. A pin joint gives the
        body a coordinate of its own; a fixed joint reuses the parent's with an offset.
    angle_offset : float, default 0
    parent : int or None
        Index of the parent body (earlier in the list); None for the floating base.
    position_index : (int, int) or None
        Floating base only: the coordinates of its origin (x, y) in the world [m].
    joint_on_parent, joint_on_body : (float, float)
        Child bodies only: the joint's position in the parent's and in this body's
        frame [m]; the two points coincide in the world.
    """

    name: str
    angle_index: int
    angle_offset: float = 0.0
    parent: int | None = None
    position_index: tuple[int, int] | None = None
    joint_on_parent: tuple[float, float] = (0.0, 0.0)
    joint_on_body: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True, slots=True, kw_only=True)
class WheelMount:
    """A wheel carried by a body, and the coordinate of its rate.

    Parameters
    ----------
    label : str
        How messages name it, e.g. ``"wheel 5 (trailer left)"``.
    body : int
        Index of the body that carries it.
    position : (float, float)
        Wheel centre in the body frame [m].
    heading : float
        Rolling direction e1 in the body frame [rad]; e2 (the axle) is e1 turned +90°.
    radius : float
        Rolling radius [m].
    roller_angle : float or None
        δ [rad] of a roller wheel (one constraint, (T3)); None for a conventional wheel
        (two constraints, (T4)).
    rate_index : int
        The coordinate φ of this wheel; a positive rate rolls it along +e1.
    """

    label: str
    body: int
    position: tuple[float, float]
    heading: float
    radius: float
    roller_angle: float | None
    rate_index: int


class PlanarMechanism:
    """Rigid bodies in a tree of pin/fixed joints, carrying wheels: A(q) q̇ = 0.

    Parameters
    ----------
    coordinates : sequence of str
        Names of the generalized coordinates q, in order.
    bodies : sequence of RigidBody
        Parents before children; body 0 is the floating base.
    wheels : sequence of WheelMount

    Notes
    -----
    Shapes: q ``(..., n)``; positions ``(..., 2)``; velocity matrices ``(..., 2, n)``;
    the constraint matrix ``(..., m, n)``. Leading axes are batches. See
    ``docs/theory/trailers.md`` (T1)–(T4).

    Examples
    --------
    A unicycle: one conventional wheel at the origin of a floating body.

    >>> mech = PlanarMechanism(
    ...     ("x", "y", "psi", "phi"),
    ...     [RigidBody(name="cart", angle_index=2, position_index=(0, 1))],
    ...     [WheelMount(label="wheel", body=0, position=(0.0, 0.0), heading=0.0,
    ...                 radius=0.5, roller_angle=None, rate_index=3)])
    >>> mech.constraint_matrix([0.0, 0.0, np.pi / 2, 0.0]).round(12) + 0.0
    array([[ 0. ,  1. ,  0. , -0.5],
           [-1. ,  0. ,  0. ,  0. ]])
    """

    def __init__(
        self, coordinates: Sequence[str], bodies: Sequence[RigidBody], wheels: Sequence[WheelMount]
    ) -> None:
        self.coordinates = tuple(coordinates)
        self.bodies = tuple(bodies)
        self.wheels = tuple(wheels)
        n = len(self.coordinates)
        problems = []
        for k, b in enumerate(self.bodies):
            if not 0 <= b.angle_index < n:
                problems.append(f"body {b.name!r}: angle_index {b.angle_index} out of range")
            if b.parent is None:
                if b.position_index is None or not all(0 <= i < n for i in b.position_index):
                    problems.append(f"body {b.name!r}: a floating body needs position_index")
            elif not 0 <= b.parent < k:
                problems.append(f"body {b.name!r}: parent must be an earlier body")
        for w in self.wheels:
            if not 0 <= w.body < len(self.bodies):
                problems.append(f"{w.label}: body {w.body} does not exist")
            if not 0 <= w.rate_index < n:
                problems.append(f"{w.label}: rate_index {w.rate_index} out of range")
        if problems:
            raise ConfigError(problems=problems)
        labels = []
        for w in self.wheels:
            if w.roller_angle is None:
                labels += [f"{w.label}: rolling", f"{w.label}: no side slip"]
            else:
                labels.append(f"{w.label}: roller")
        self.row_labels = tuple(labels)

    @property
    def n_coordinates(self) -> int:
        """n, the number of generalized coordinates."""
        return len(self.coordinates)

    def _q(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.ndim == 0 or q.shape[-1] != self.n_coordinates:
            raise ShapeError(
                f"q must have shape (..., {self.n_coordinates}) "
                f"({', '.join(self.coordinates)}), got {q.shape}"
            )
        return q

    def body_angle(self, body: int, q) -> np.ndarray:
        """Heading of ``body`` [rad], shape (...)."""
        b = self.bodies[body]
        return self._q(q)[..., b.angle_index] + b.angle_offset

    def _point(self, body: int, r, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # (T1), (T2): P = J + R(a)(r − r_J) with J the joint (or the base origin), and
        # v_P = v_J + ȧ e_z × R(a)(r − r_J), ȧ = q̇[angle_index].
        b = self.bodies[body]
        a = q[..., b.angle_index] + b.angle_offset
        c, s = np.cos(a), np.sin(a)
        if b.parent is None:
            ix, iy = b.position_index
            origin = np.stack([q[..., ix], q[..., iy]], axis=-1)
            velocity = np.zeros((*q.shape[:-1], 2, self.n_coordinates))
            velocity[..., 0, ix] = 1.0
            velocity[..., 1, iy] = 1.0
            rx, ry = r
        else:
            origin, velocity = self._point(b.parent, b.joint_on_parent, q)
            rx, ry = r[0] - b.joint_on_body[0], r[1] - b.joint_on_body[1]
        dx, dy = c * rx - s * ry, s * rx + c * ry
        velocity[..., 0, b.angle_index] -= dy
        velocity[..., 1, b.angle_index] += dx
        return origin + np.stack([dx, dy], axis=-1), velocity

    def point_position(self, body: int, r, q) -> np.ndarray:
        """World position [m], shape (..., 2), of the point at ``r`` (body frame) of ``body``.

        Examples
        --------
        >>> mech = PlanarMechanism(("x", "y", "a"), [RigidBody(name="b", angle_index=2,
        ...                        position_index=(0, 1))], [])
        >>> mech.point_position(0, (1.0, 0.0), [2.0, 0.0, np.pi / 2]).round(12) + 0.0
        array([2., 1.])
        """
        return self._point(body, tuple(float(v) for v in r), self._q(q))[0]

    def point_velocity_matrix(self, body: int, r, q) -> np.ndarray:
        """V(q), shape (..., 2, n), with v_P = V(q) q̇ the world velocity of the point, (T2).

        Examples
        --------
        >>> mech = PlanarMechanism(("x", "y", "a"), [RigidBody(name="b", angle_index=2,
        ...                        position_index=(0, 1))], [])
        >>> mech.point_velocity_matrix(0, (1.0, 0.0), [0.0, 0.0, 0.0])  # v = (ẋ, ẏ + ȧ)
        array([[1., 0., 0.],
               [0., 1., 1.]])
        """
        return self._point(body, tuple(float(v) for v in r), self._q(q))[1]

    def constraint_matrix(self, q) -> np.ndarray:
        """A(q), shape (..., m, n): every wheel constraint as a row of A q̇ = 0, (T3)/(T4).

        Row order: wheel by wheel, a roller wheel one row (v·s − R sin δ φ̇ = 0), a
        conventional wheel two (v·e1 − R φ̇ = 0, then v·e2 = 0); see ``row_labels``.
        Rows are in m/s per unit rate: the roller row has the thesis' form (K1).
        """
        q = self._q(q)
        rows = []
        for w in self.wheels:
            _, V = self._point(w.body, w.position, q)
            a = q[..., self.bodies[w.body].angle_index] + self.bodies[w.body].angle_offset
            h = a + w.heading
            if w.roller_angle is None:
                c, s = np.cos(h), np.sin(h)
                roll = c[..., None] * V[..., 0, :] + s[..., None] * V[..., 1, :]
                roll[..., w.rate_index] -= w.radius
                side = -s[..., None] * V[..., 0, :] + c[..., None] * V[..., 1, :]
                rows += [roll, side]
            else:
                th = h + w.roller_angle  # s = sin δ e1 − cos δ e2 = (sin θ, −cos θ)
                row = np.sin(th)[..., None] * V[..., 0, :] - np.cos(th)[..., None] * V[..., 1, :]
                row[..., w.rate_index] -= w.radius * math.sin(w.roller_angle)
                rows.append(row)
        return np.stack(rows, axis=-2)


# -- the robot–trailer model -----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class KnownSetAnalysis:
    """Whether a set of known wheel rates determines the motion, and where it fails.

    Attributes
    ----------
    known : tuple of int
        0-based wheel indices (as ``simulate_trailer(known=...)`` takes them).
    solvable : bool
        True if the set determines the motion in generic configurations.
    reason : str
        Why not (empty when solvable).
    singular_beta_theta : tuple of float
        Values of β − θ [rad], in [−π, π), at which the set is singular whatever the other
        angles (free joint only; ±π/2: the rod along the trailer axle).
    singular_beta_psi : tuple of float
        Values of β − ψ [rad] (the rod relative to the robot) at which the set is singular
        whatever the other angles (free joint only).
    singular_psi_theta : tuple of float
        Values of ψ − θ [rad] at which the set is singular whatever the other angles (for a
        fixed joint: every singular configuration).
    singular_curve : tuple of (float, float)
        Further singular configurations (ψ − θ, β − θ) [rad] on curves, as the scan
        sampled them (empty when there are none).
    description : str
        All of it in words.
    """

    known: tuple[int, ...]
    solvable: bool
    reason: str
    singular_beta_theta: tuple[float, ...] = ()
    singular_beta_psi: tuple[float, ...] = ()
    singular_psi_theta: tuple[float, ...] = ()
    singular_curve: tuple[tuple[float, float], ...] = ()
    description: str = ""

    @property
    def wheels(self) -> tuple[int, ...]:
        """The known wheels, 1-based as messages, files and the CLI number them."""
        return tuple(k + 1 for k in self.known)

    @property
    def never_singular(self) -> bool:
        """Solvable in every configuration."""
        return (
            self.solvable
            and not self.singular_beta_theta
            and not self.singular_beta_psi
            and not self.singular_psi_theta
            and not self.singular_curve
        )


def _set_name(known: Sequence[int]) -> str:
    return "{" + ", ".join(str(k + 1) for k in known) + "}"


def _deg(a: float) -> str:
    d = math.degrees(a)
    return f"{0.0 if abs(d) < 1e-9 else d:.4g}°"  # round-off around 0 shows as 0°


_ROD_WORDS = {
    0.0: "rod and trailer aligned: the straight towing configuration",
    math.pi / 2: "the rod along the trailer axle",
    -math.pi / 2: "the rod along the trailer axle",
    -math.pi: "the trailer folded back onto the rod",
}
_HITCH_WORDS = {
    0.0: "the rod straight behind the robot",
    math.pi / 2: "the rod square to the robot",
    -math.pi / 2: "the rod square to the robot",
    -math.pi: "the rod pointing forward over the robot",
}
_HEADING_WORDS = {
    0.0: "robot and trailer heading the same way",
    -math.pi: "robot and trailer heading opposite ways",
}


def _wrap(a):
    """Angle(s) wrapped to [−π, π)."""
    return (np.asarray(a, dtype=float) + math.pi) % (2 * math.pi) - math.pi


def _with_words(values: Sequence[float], words: dict[float, str]) -> str:
    """``±90° (meaning) or 180° (meaning)``: values grouped by what they mean."""
    groups: dict[str, list[float]] = {}
    for v in values:
        meaning = next((m for w, m in words.items() if abs(_wrap(v - w)) < 1e-9), "")
        key = meaning or f"#{abs(v):.12f}"  # plain values pair up with their negatives
        groups.setdefault(key, []).append(v)
    parts = []
    for meaning, vs in groups.items():
        shown = [_deg(math.pi) if abs(_wrap(v + math.pi)) < 1e-12 else _deg(v) for v in vs]
        if len(vs) == 2 and abs(vs[0] + vs[1]) < 1e-12:
            text = "±" + _deg(abs(vs[0]))
        else:
            text = " or ".join(shown)
        parts.append(text if meaning.startswith("#") else f"{text} ({meaning})")
    return " or ".join(parts)


class ArticulatedModel:
    """The kinematics of a robot towing a trailer: A(q), DOF, known sets, singularities.

    Parameters
    ----------
    robot : RobotSpec
        Its wheels are 1..n; they are roller wheels (δ_i), mounted as in the robot spec.
    trailer : TrailerSpec
        Its wheels are n + 1 (left) and n + 2 (right).

    Attributes
    ----------
    mechanism : PlanarMechanism
        Bodies 0 robot, 1 rod, 2 trailer.
    coordinates : tuple of str
        Names of q: ``("x", "y", "psi", "beta", "theta", "phi1", ...)`` for a free joint;
        without ``"beta"`` for a fixed joint (the rod's direction is θ).
    scenario : int
        1..4 (:func:`scenario_of`).
    rows : tuple of int
        Indices of a set of rows of A independent in generic configurations (the second
        no-side-slip row of a conventional axle repeats the first and is dropped).
    dof : int
        n_coordinates − rank A, the number of wheel rates that must be given.

    Notes
    -----
    Construct with ``ArticulatedModel.of(robot, trailer)`` to share one model per pair of
    specs. ``docs/theory/trailers.md`` has the derivation.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> trailer = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                       wheel_type="conventional", joint="free")
    >>> model = ArticulatedModel.of(preset("thesis"), trailer)
    >>> model.dof, len(model.coordinates), len(model.rows)
    (4, 11, 7)
    >>> model.known_set((0, 1, 2, 4)).singular_beta_theta      # β − θ = ±90°
    (-1.5707963267948966, 1.5707963267948966)
    """

    def __init__(self, robot: RobotSpec, trailer: TrailerSpec) -> None:
        if not isinstance(robot, RobotSpec):
            raise ConfigError(f"robot must be a RobotSpec, got {type(robot).__name__}")
        if not isinstance(trailer, TrailerSpec):
            raise ConfigError(f"trailer must be a TrailerSpec, got {type(trailer).__name__}")
        self.robot = robot
        self.trailer = trailer
        self.scenario = scenario_of(trailer)
        self.fixed = trailer.joint == "fixed"
        n_robot = robot.n_wheels
        self.n_wheels = n_robot + 2
        angles = ("x", "y", "psi", "theta") if self.fixed else ("x", "y", "psi", "beta", "theta")
        self.n_configuration = len(angles)
        self.coordinates = (*angles, *(f"phi{i + 1}" for i in range(self.n_wheels)))
        self.psi_index = 2
        self.beta_index = 3
        self.theta_index = 3 if self.fixed else 4
        self.wheel_index = tuple(range(self.n_configuration, self.n_configuration + self.n_wheels))
        self.mechanism = self._build_mechanism()
        n = len(self.coordinates)
        lengths = [
            trailer.rod_length,
            trailer.half_track,
            math.sqrt(np.mean([w.x**2 + w.y**2 for w in robot.wheels])),
        ]
        #: L [m] of ``docs/theory/trailers.md`` (T9): angle rates are scaled by L, wheel
        #: rates by their radius, so that every column of a solved block is in m/s.
        self.length_scale = float(max(lengths))
        radii = [w.radius for w in robot.wheels] + [trailer.wheel_radius] * 2
        scale = np.ones(n)
        scale[2 : self.n_configuration] = 1.0 / self.length_scale
        scale[self.n_configuration :] = 1.0 / np.array(radii)
        scale.setflags(write=False)
        self._column_scale = scale
        self.rows, self._rank = self._independent_rows()
        self.dof = n - self._rank
        self._analyses: dict[tuple[int, ...], KnownSetAnalysis] = {}
        self._lines: list | None = None
        self._grid = np.zeros(0)

    @staticmethod
    @lru_cache(maxsize=64)
    def of(robot: RobotSpec, trailer: TrailerSpec) -> ArticulatedModel:
        """The shared model of ``(robot, trailer)`` (cached per pair of specs)."""
        return ArticulatedModel(robot, trailer)

    # -- construction ------------------------------------------------------------------------
    def _build_mechanism(self) -> PlanarMechanism:
        tr = self.trailer
        c = float(tr.trailer_hitch)
        bodies = [
            RigidBody(name="robot", angle_index=2, position_index=(0, 1)),
            # Rod frame: origin at the robot hitch H, e1(β) pointing from the trailer
            # joint J towards H, so J = H − l e1(β).
            RigidBody(
                name="rod",
                angle_index=self.beta_index if not self.fixed else self.theta_index,
                parent=0,
                joint_on_parent=tuple(float(v) for v in tr.robot_hitch),
            ),
            # Trailer frame: origin at T, e1(θ) its heading; J = T + c e1(θ).
            RigidBody(
                name="trailer",
                angle_index=self.theta_index,
                parent=1,
                joint_on_parent=(-float(tr.rod_length), 0.0),
                joint_on_body=(c, 0.0),
            ),
        ]
        wheels = []
        for i, w in enumerate(self.robot.wheels):
            wheels.append(
                WheelMount(
                    label=f"wheel {i + 1} ({w.name})",
                    body=0,
                    position=(w.x, w.y),
                    heading=w.heading,
                    radius=w.radius,
                    roller_angle=w.roller_angle,
                    rate_index=self.wheel_index[i],
                )
            )
        deltas = tr.roller_angles if tr.wheel_type == "mecanum" else (None, None)
        n = self.robot.n_wheels
        for k, (side, y) in enumerate((("left", tr.half_track), ("right", -tr.half_track))):
            wheels.append(
                WheelMount(
                    label=f"wheel {n + k + 1} (trailer {side})",
                    body=2,
                    position=(0.0, float(y)),
                    heading=0.0,
                    radius=tr.wheel_radius,
                    roller_angle=deltas[k],
                    rate_index=self.wheel_index[n + k],
                )
            )
        return PlanarMechanism(self.coordinates, bodies, wheels)

    def _generic_configurations(self) -> np.ndarray:
        rng = np.random.default_rng(GENERIC_SEED)
        q = np.zeros((GENERIC_SAMPLES, len(self.coordinates)))
        q[:, : self.n_configuration] = rng.uniform(
            -math.pi, math.pi, (GENERIC_SAMPLES, self.n_configuration)
        )
        return q

    def _scaled(self, A: np.ndarray) -> np.ndarray:
        return A * self._column_scale

    def _independent_rows(self) -> tuple[tuple[int, ...], int]:
        A = self._scaled(self.constraint_matrix(self._generic_configurations()))
        rank = max(_rank(a) for a in A)
        chosen: list[int] = []
        for i in range(A.shape[-2]):
            trial = [*chosen, i]
            if max(_rank(a[trial]) for a in A) == len(trial):
                chosen.append(i)
        return tuple(chosen), rank

    # -- configurations ----------------------------------------------------------------------
    def configuration(
        self,
        *,
        x: float = 0.0,
        y: float = 0.0,
        psi: float = 0.0,
        beta: float | None = None,
        theta: float | None = None,
        wheel_angles=None,
    ) -> np.ndarray:
        """q from the pose (x [m], y [m], ψ [rad]), the rod angle β and trailer heading θ.

        Defaults: β = ψ (the rod straight behind the robot), θ = β (the trailer aligned
        with the rod), wheel angles 0. For a fixed joint β = θ: give θ; a β that differs
        is an error.

        Raises
        ------
        ConfigError
            For a fixed joint with β ≠ θ, or non-finite values.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="fixed")
        >>> ArticulatedModel.of(preset("thesis"), tr).configuration(theta=0.5)[:4]
        array([0. , 0. , 0. , 0.5])
        """
        problems = []
        for key, v in (("x", x), ("y", y), ("psi", psi), ("beta", beta), ("theta", theta)):
            if v is not None:
                problems += check_finite(key, v)
        if problems:
            raise ConfigError(problems=problems)
        if self.fixed:
            if theta is None:
                theta = psi if beta is None else beta
            elif beta is not None and beta != theta:
                raise ConfigError(
                    f"the rod–trailer joint is fixed (β = θ): give θ only; β = {beta} rad "
                    f"differs from θ = {theta} rad"
                )
            angles = [x, y, psi, theta]
        else:
            beta = psi if beta is None else beta
            theta = beta if theta is None else theta
            angles = [x, y, psi, beta, theta]
        phi = initial_angles(self.n_wheels, wheel_angles)
        return np.concatenate([np.array(angles, dtype=float), phi])

    def angles(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ψ, β, θ) [rad] of configurations q (..., n); β is θ for a fixed joint."""
        q = self.mechanism._q(q)
        return q[..., self.psi_index], q[..., self.beta_index], q[..., self.theta_index]

    def trailer_centre(self, q) -> np.ndarray:
        """World position of the trailer centre T [m], shape (..., 2), (T1)."""
        return self.mechanism.point_position(2, (0.0, 0.0), q)

    def robot_hitch(self, q) -> np.ndarray:
        """World position of the robot hitch H [m], shape (..., 2)."""
        return self.mechanism.point_position(0, self.trailer.robot_hitch, q)

    def wheel_centres(self, q) -> np.ndarray:
        """World positions of all wheel centres [m], shape (..., n_wheels, 2)."""
        return np.stack(
            [self.mechanism.point_position(w.body, w.position, q) for w in self.mechanism.wheels],
            axis=-2,
        )

    def constraint_matrix(self, q) -> np.ndarray:
        """A(q), shape (..., m, n): all wheel constraints A q̇ = 0, (T3)–(T8).

        Columns follow :attr:`coordinates`; rows follow ``mechanism.row_labels`` (every
        row, including the repeated no-side-slip row of a conventional axle; the
        independent ones are :attr:`rows`).

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="fixed")
        >>> model = ArticulatedModel.of(preset("thesis"), tr)
        >>> model.constraint_matrix(model.configuration(theta=0.0))[5, :4]  # [−sin θ, cos θ, 0, −l]
        array([ 0. ,  1. ,  0. , -0.3])
        """
        return self.mechanism.constraint_matrix(q)

    # -- known sets --------------------------------------------------------------------------
    def _check_indices(self, known: Sequence[int]) -> tuple[int, ...]:
        try:
            idx = tuple(int(k) for k in known)
        except (TypeError, ValueError):
            raise ConfigError(f"known must be wheel indices, got {known!r}") from None
        bad = [k + 1 for k in idx if not 0 <= k < self.n_wheels]
        if bad:
            raise ConfigError(
                f"known wheels {bad} do not exist; robot and trailer have wheels 1..{self.n_wheels}"
            )
        if len(set(idx)) != len(idx):
            raise ConfigError(f"known wheels {_set_name(idx)} repeat a wheel")
        if len(idx) != self.dof:
            raise ConfigError(
                f"known wheels {_set_name(idx)}: scenario {self.scenario} "
                f"({_SCENARIO_NAMES[self.scenario]}) has {self.dof} degrees of freedom, so "
                f"exactly {self.dof} wheel rates must be known, got {len(idx)}"
            )
        return tuple(sorted(idx))

    def _split(self, known: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """Columns of the known wheel rates, and of the unknowns (sorted)."""
        cols_k = np.array([self.wheel_index[k] for k in known], dtype=int)
        cols_u = np.array(
            [j for j in range(len(self.coordinates)) if j not in set(cols_k)], dtype=int
        )
        return cols_k, cols_u

    def _block(self, A: np.ndarray, cols_u: np.ndarray) -> np.ndarray:
        return A[..., list(self.rows), :][..., cols_u] * self._column_scale[cols_u]

    def known_set(self, known: Sequence[int]) -> KnownSetAnalysis:
        """Whether the known wheels determine the motion generically, and where they fail.

        Decided from A(q) alone: the rank of the solved block at random configurations,
        then a scan of the configuration angles for its determinant's zeros (sign changes,
        refined to round-off; double zeros by minimisation), (T10)–(T12).

        Parameters
        ----------
        known : sequence of int
            0-based wheel indices, exactly :attr:`dof` of them.

        Raises
        ------
        ConfigError
            For wheels that do not exist, repeats, or the wrong number of wheels.
        """
        idx = self._check_indices(known)
        cached = self._analyses.get(idx)
        if cached is None:
            cached = self._analyse(idx)
            self._analyses[idx] = cached
        return cached

    def solvable_known_sets(self) -> tuple[KnownSetAnalysis, ...]:
        """:meth:`known_set` of every set of :attr:`dof` wheels, in lexicographic order.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="free")
        >>> sets = ArticulatedModel.of(preset("thesis"), tr).solvable_known_sets()
        >>> [a.wheels for a in sets if not a.solvable]
        [(1, 2, 3, 4)]
        """
        return tuple(
            self.known_set(k) for k in itertools.combinations(range(self.n_wheels), self.dof)
        )

    def _coordinate_words(self, j: int) -> str:
        name = self.coordinates[j]
        words = {
            "x": "x",
            "y": "y",
            "psi": "the robot heading ψ",
            "beta": "the rod angle β",
            "theta": "the trailer heading θ",
        }
        if name in words:
            return words[name]
        return f"φ̇{name[3:]}"

    def _analyse(self, idx: tuple[int, ...]) -> KnownSetAnalysis:
        cols_k, cols_u = self._split(idx)
        qs = self._generic_configurations()
        A = self.constraint_matrix(qs)
        B = self._block(A, cols_u)
        ranks = [_rank(b) for b in B]
        if max(ranks) < B.shape[-1]:
            reason = self._why_unsolvable(idx, A[np.argmax(ranks)], cols_k, cols_u)
            return KnownSetAnalysis(
                known=idx,
                solvable=False,
                reason=reason,
                description=f"known wheels {_set_name(idx)}: not solvable: {reason}",
            )
        return self._scan(idx, cols_u)

    def _why_unsolvable(self, idx, A, cols_k, cols_u) -> str:
        Ar = A[list(self.rows)]
        B = Ar[:, cols_u] * self._column_scale[cols_u]
        u, s, vt = np.linalg.svd(B)
        tol = s[0] * RANK_TOLERANCE
        null_right = vt[s <= tol] if s.size else vt
        null_left = u[:, s <= tol].T
        parts = []
        # A left null vector w of the block gives w·A_K φ̇_K = 0: a relation that the known
        # rates must obey, so they cannot all be chosen.
        for w in null_left:
            coef = w @ Ar[:, cols_k]
            if np.max(np.abs(coef)) < 1e-9 * np.max(np.abs(Ar)):
                continue
            involved = np.flatnonzero(np.abs(w) > 1e-9 * np.max(np.abs(w)))
            own = ""
            robot_rows = [r for r in range(len(self.rows)) if self.rows[r] < self.robot.n_wheels]
            if set(involved) <= set(robot_rows):
                own = (
                    " (the robot's own compatibility relation: any rigid motion of the "
                    "chassis obeys it)"
                )
            parts.append(
                f"their rates are dependent, every motion obeys "
                f"{_relation(coef, idx)}{own}, so they cannot all be chosen"
            )
        moved = set()
        for v in null_right:
            moved |= {int(cols_u[j]) for j in np.flatnonzero(np.abs(v) > 1e-9)}
        if moved:
            names = [self._coordinate_words(j) for j in sorted(moved)]
            parts.append("with them given, " + ", ".join(names) + " are not determined")
        return "; ".join(parts) if parts else "the known rates do not determine the motion"

    def _det(self, q: np.ndarray, cols_u: np.ndarray) -> np.ndarray:
        return np.linalg.det(self._block(self.constraint_matrix(q), cols_u))

    def _scan_q(self, a, b) -> np.ndarray:
        """Configurations at ψ − θ = a, β − θ = b (θ = 0, x = y = 0), shape (..., n).

        Solvability depends on these two angles only: turning or moving the whole system
        in the world changes no known rate (``docs/theory/trailers.md`` (T11)).
        """
        a = np.asarray(a, dtype=float)
        q = np.zeros((*a.shape, len(self.coordinates)))
        q[..., self.psi_index] = a
        if not self.fixed:
            q[..., self.beta_index] = np.broadcast_to(np.asarray(b, dtype=float), a.shape)
        return q

    def _scan_lines(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """The scan: lines of configurations and A on them, computed once per model.

        Each entry: (which angle varies along the line, the line's fixed values (L,),
        A on the grid, shape (L, SCAN_SAMPLES + 1, m, n)).
        """
        if self._lines is None:
            # One period, its points off the round angles so that a root there is bracketed.
            grid = -math.pi + 2 * math.pi * (np.arange(SCAN_SAMPLES + 1) + 0.37) / SCAN_SAMPLES
            if self.fixed:
                lines = np.zeros(1)
                self._lines = [("a", lines, self.constraint_matrix(self._scan_q(grid[None], 0)))]
            else:
                # Lines off the round angles, so that none lies on a singular set by design.
                lines = -math.pi + 0.0123 + 2 * math.pi * (np.arange(SCAN_LINES) + 0.5) / SCAN_LINES
                a_grid, b_line = np.meshgrid(grid, lines)
                self._lines = [
                    ("b", lines, self.constraint_matrix(self._scan_q(b_line, a_grid))),
                    ("a", lines, self.constraint_matrix(self._scan_q(a_grid, b_line))),
                ]
            self._grid = grid
        return self._lines

    def _line_q(self, along: str, fixed_values: np.ndarray, x: np.ndarray) -> np.ndarray:
        if along == "a":
            return self._scan_q(x, fixed_values)
        return self._scan_q(fixed_values, x)

    def _line_roots(
        self, along: str, lines: np.ndarray, A: np.ndarray, cols_u: np.ndarray
    ) -> list[list[float]]:
        """Zeros in [−π, π) of the block determinant along each line, (T12).

        Sign changes on the grid are refined by bisection, all brackets at once, to
        round-off; a zero the sign does not show (a local minimum of |det| that reaches
        round-off) is found by minimisation.
        """
        grid = self._grid
        values = np.linalg.det(self._block(A, cols_u))  # (L, K + 1)
        top = np.max(np.abs(values), axis=1)
        found: list[list[float]] = [[] for _ in lines]
        li, j = np.nonzero(values[:, :-1] * values[:, 1:] < 0)
        lo, hi, flo = grid[j].copy(), grid[j + 1].copy(), values[li, j].copy()
        for _ in range(48):  # 2π/720 · 2⁻⁴⁸ ≈ 3e-17: to the last bit
            mid = 0.5 * (lo + hi)
            fm = self._det(self._line_q(along, lines[li], mid), cols_u)
            left = fm * flo <= 0
            hi = np.where(left, mid, hi)
            lo = np.where(left, lo, mid)
            flo = np.where(left, flo, fm)
        for line, r in zip(li, 0.5 * (lo + hi), strict=True):
            found[line].append(float(r))
        for line, k in zip(*np.nonzero(values == 0.0), strict=True):
            found[line].append(float(grid[k]))
        mag = np.abs(values)
        touch = (
            (mag[:, 1:-1] <= mag[:, :-2])
            & (mag[:, 1:-1] <= mag[:, 2:])
            & (mag[:, 1:-1] < 1e-2 * top[:, None])
            & (values[:, :-2] * values[:, 2:] > 0)
        )
        if np.any(touch):
            from scipy.optimize import minimize_scalar

            for line, k in zip(*np.nonzero(touch), strict=True):

                def size(x, line=line):
                    return abs(
                        float(
                            self._det(
                                self._line_q(along, lines[line : line + 1], np.array([x])), cols_u
                            )[0]
                        )
                    )

                res = minimize_scalar(
                    size, bounds=(grid[k], grid[k + 2]), method="bounded", options={"xatol": 1e-12}
                )
                if res.fun < 1e-9 * top[line]:
                    found[line].append(float(res.x))
        return [_merge_roots(r) for r in found]

    def _scan(self, idx: tuple[int, ...], cols_u: np.ndarray) -> KnownSetAnalysis:
        name = f"known wheels {_set_name(idx)}"
        scans = {
            along: (lines, self._line_roots(along, lines, A, cols_u))
            for along, lines, A in self._scan_lines()
        }
        if self.fixed:
            heads = tuple(scans["a"][1][0])
            if heads:
                text = (
                    f"{name}: solvable except when the robot's heading relative to the "
                    f"trailer is ψ − θ = {_with_words(heads, _HEADING_WORDS)}"
                )
            else:
                text = f"{name}: solvable in every configuration"
            return KnownSetAnalysis(
                known=idx, solvable=True, reason="", singular_psi_theta=heads, description=text
            )
        # Roots b = β − θ on lines of fixed a = ψ − θ, and roots a on lines of fixed b. A
        # singular value of one of the three relative angles is a root on every line.
        (a_lines, by_a), (b_lines, by_b) = scans["b"], scans["a"]
        rods = _common(by_a)
        heads = _common(by_b)
        hitch = _common([[b - a for b in rs] for a, rs in zip(a_lines, by_a, strict=True)])
        points = [(a, b) for a, rs in zip(a_lines, by_a, strict=True) for b in rs]
        points += [(a, b) for b, rs in zip(b_lines, by_b, strict=True) for a in rs]
        curve = sorted(
            (float(_wrap(a)), float(_wrap(b)))
            for a, b in points
            if not (_near(b, rods) or _near(a, heads) or _near(b - a, hitch))
        )
        parts = []
        if rods:
            parts.append(f"β − θ = {_with_words(rods, _ROD_WORDS)}")
        if hitch:
            parts.append(f"β − ψ = {_with_words(hitch, _HITCH_WORDS)}")
        if heads:
            parts.append(f"ψ − θ = {_with_words(heads, _HEADING_WORDS)}")
        if curve:
            pick = np.linspace(0, len(curve) - 1, min(4, len(curve))).round().astype(int)
            shown = ", ".join(f"({_deg(curve[k][0])}, {_deg(curve[k][1])})" for k in pick)
            parts.append("the configuration lies on a curve of (ψ − θ, β − θ) through " + shown)
        if parts:
            text = f"{name}: solvable except when " + "; or when ".join(parts)
            if not curve:
                text += ", whatever the other angles"
        else:
            text = f"{name}: solvable in every configuration"
        return KnownSetAnalysis(
            known=idx,
            solvable=True,
            reason="",
            singular_beta_theta=rods,
            singular_beta_psi=hitch,
            singular_psi_theta=heads,
            singular_curve=tuple(curve),
            description=text,
        )

    def singularities(self, known: Sequence[int]) -> str:
        """Where ``known`` stops determining the motion, in words (see :meth:`known_set`).

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="free")
        >>> print(ArticulatedModel.of(preset("thesis"), tr).singularities((0, 1, 2, 4)))
        known wheels {1, 2, 3, 5}: solvable except when β − θ = ±90° (the rod along the
        trailer axle), whatever the other angles
        """
        return self.known_set(known).description

    def check_known_set(self, known: Sequence[int], q=None) -> tuple[int, ...]:
        """Check that ``known`` determines the motion (generically, or at q); return it sorted.

        Parameters
        ----------
        known : sequence of int
            0-based wheel indices.
        q : array_like, shape (n,), optional
            A configuration to check the set at.

        Raises
        ------
        ConfigError
            For wheels that do not exist, repeats, or a count other than :attr:`dof`.
        SingularConfigurationError
            If the set never determines the motion (naming the dependence), or, with q,
            if the solved block's scaled condition number at q exceeds
            :data:`SINGULAR_CONDITION` (naming the angles).
        """
        analysis = self.known_set(known)
        if not analysis.solvable:
            raise SingularConfigurationError(analysis.description)
        if q is not None:
            q = self.mechanism._q(q)
            if q.shape != (len(self.coordinates),):
                raise ShapeError(f"q must have shape ({len(self.coordinates)},), got {q.shape}")
            _, cols_u = self._split(analysis.known)
            cond = _condition(self._block(self.constraint_matrix(q), cols_u))
            if cond > SINGULAR_CONDITION:
                raise SingularConfigurationError(
                    f"known wheels {_set_name(analysis.known)} cannot determine the motion at "
                    f"{self._describe_angles(q)} (condition number {cond:.3g} > "
                    f"{SINGULAR_CONDITION:g}): {analysis.description.split(': ', 1)[1]}"
                )
        return analysis.known

    def _describe_angles(self, q: np.ndarray) -> str:
        psi, beta, theta = (float(v) for v in self.angles(q))
        if self.fixed:
            return f"ψ = {_deg(psi)}, θ = {_deg(theta)} (ψ − θ = {_deg(_wrap(psi - theta))})"
        return (
            f"ψ = {_deg(psi)}, β = {_deg(beta)}, θ = {_deg(theta)} "
            f"(β − θ = {_deg(_wrap(beta - theta))}, ψ − θ = {_deg(_wrap(psi - theta))})"
        )

    # -- solving -----------------------------------------------------------------------------
    def rate_map(self, q, known: Sequence[int]) -> np.ndarray:
        """P(q), shape (n, k): q̇ = P φ̇_K, the rates of everything from the known wheels', (T10).

        Rows follow :attr:`coordinates`; columns follow ``known`` as given.

        Raises
        ------
        SingularConfigurationError
            As :meth:`check_known_set` at q.
        """
        order = tuple(int(k) for k in known)
        idx = self.check_known_set(order, q)
        cols_k, cols_u = self._split(idx)
        A = self.constraint_matrix(q)[list(self.rows)]
        B = A[:, cols_u] * self._column_scale[cols_u]
        sol = np.linalg.solve(B, -A[:, cols_k]) * self._column_scale[cols_u][:, None]
        P = np.zeros((len(self.coordinates), len(idx)))
        P[cols_u] = sol
        P[cols_k, np.arange(len(idx))] = 1.0
        return P[:, [idx.index(k) for k in order]]

    def rates(self, q, known: Sequence[int], rates_known) -> np.ndarray:
        """q̇, shape (n,), of configuration q when the known wheels turn at ``rates_known``.

        Parameters
        ----------
        q : array_like, shape (n,)
        known : sequence of int
            0-based wheel indices, :attr:`dof` of them.
        rates_known : array_like, shape (k,)
            Their rates [rad/s], in the order of ``known``.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="fixed")
        >>> model = ArticulatedModel.of(preset("thesis"), tr)
        >>> qd = model.rates(model.configuration(theta=0.5), (0, 1, 2), [1.0, 1.0, 1.0])
        >>> qd[:4].round(6) + 0.0        # ẋ = R φ̇ = 0.01 m/s; θ̇ = −ẋ sin θ / l
        array([ 0.01    ,  0.      ,  0.      , -0.015981])
        """
        r = np.asarray(rates_known, dtype=float)
        if r.shape != (len(tuple(known)),):
            raise ShapeError(f"rates_known must have shape ({len(tuple(known))},), got {r.shape}")
        return self.rate_map(q, known) @ r

    # -- words -------------------------------------------------------------------------------
    def analyze(self, known: Sequence[int] | None = None) -> str:
        """What ``mecanum trailer --analyze`` prints: DOF, the known sets that work, where not.

        Parameters
        ----------
        known : sequence of int, optional
            0-based wheels to report on in particular.
        """
        tr = self.trailer
        lines = [
            f"scenario {self.scenario}: {_SCENARIO_NAMES[self.scenario]}",
            f"robot {self.robot.name!r}: wheels 1..{self.robot.n_wheels}; trailer wheels "
            f"{self.n_wheels - 1} (left) and {self.n_wheels} (right); rod l = {tr.rod_length:g} "
            f"m, half track p = {tr.half_track:g} m",
            f"{len(self.coordinates)} generalized coordinates ({', '.join(self.coordinates)}), "
            f"{len(self.mechanism.row_labels)} wheel constraints of which {self._rank} are "
            f"independent: {self.dof} degrees of freedom, so {self.dof} wheel rates must be "
            "given (--known, --rates)",
        ]
        sets = self.solvable_known_sets()
        always = [a for a in sets if a.never_singular]
        some = [a for a in sets if a.solvable and not a.never_singular]
        never = [a for a in sets if not a.solvable]
        lines.append(
            f"{len(sets)} sets of {self.dof} known wheels: {len(always)} work in every "
            f"configuration, {len(some)} except in singular configurations, "
            f"{len(never)} never"
        )
        if always:
            lines.append("  always solvable: " + " ".join(_set_name(a.known) for a in always))
        for a in some:
            lines.append("  " + a.description)
        for a in never:
            lines.append("  " + a.description)
        if known is not None:
            a = self.known_set(known)
            lines.append(
                f"chosen: {a.description}"
                if not a.never_singular
                else f"chosen: known wheels {_set_name(a.known)} work in every configuration"
            )
        return "\n".join(lines)

    # -- simulation --------------------------------------------------------------------------
    def simulate(self, rate_functions, **kwargs) -> TrailerRun:
        """:func:`simulate_trailer` with this model (same parameters after ``trailer``)."""
        return _simulate(self, rate_functions, **kwargs)


def _rank(a: np.ndarray) -> int:
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.sum(s > s[0] * RANK_TOLERANCE)) if s.size and s[0] > 0 else 0


def _condition(b: np.ndarray) -> float:
    s = np.linalg.svd(b, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


def _near(value: float, values: Sequence[float]) -> bool:
    return any(abs(_wrap(value - v)) <= LINE_MATCH for v in values)


def _merge_roots(roots: list[float]) -> list[float]:
    """Roots wrapped to [−π, π), duplicates merged, round angles snapped, sorted."""
    merged: list[float] = []
    for r in sorted(float(_wrap(r)) for r in roots):
        if not merged or abs(_wrap(r - merged[-1])) > ROOT_MATCH:
            merged.append(r)
    if len(merged) > 1 and abs(_wrap(merged[0] - merged[-1])) <= ROOT_MATCH:
        merged.pop()
    out = []
    for r in merged:
        # A root at a multiple of 15° found to round-off is that angle exactly.
        snap = round(math.degrees(r) / 15.0) * math.radians(15.0)
        out.append(float(_wrap(snap)) if abs(r - snap) < 1e-9 else r)
    return sorted(out)


def _common(root_lists: list[list[float]]) -> tuple[float, ...]:
    """The values (wrapped to [−π, π), sorted) that are a root on every line."""
    if not root_lists:
        return ()
    return tuple(
        _merge_roots([r for r in root_lists[0] if all(_near(r, other) for other in root_lists[1:])])
    )


def _relation(coef: np.ndarray, known: Sequence[int]) -> str:
    """``c1 φ̇i + … = c2 φ̇j + …`` with the largest coefficient 1, positive terms left."""
    coef = coef / np.max(np.abs(coef))
    coef = coef * np.sign(coef[np.flatnonzero(np.abs(coef) > 1e-9)[0]])  # first term positive
    left, right = [], []
    for c, k in zip(coef, known, strict=True):
        if abs(c) < 1e-9:
            continue
        mag = "" if abs(abs(c) - 1) < 1e-9 else f"{abs(c):.6g}·"
        (left if c > 0 else right).append(f"{mag}φ̇{k + 1}")
    return f"{' + '.join(left) or '0'} = {' + '.join(right) or '0'}"


# -- simulation ------------------------------------------------------------------------------

RateFunction = Callable[[float], float]


@dataclass(frozen=True, slots=True)
class TrailerRun:
    """A robot–trailer motion sampled at the output times (time-major arrays).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    pose : ndarray, shape (N, 3)
        (x [m], y [m], ψ [rad]) of the robot's G in the world frame.
    velocity_world : ndarray, shape (N, 3)
        (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]).
    beta, theta : ndarray, shape (N,)
        Rod direction β and trailer heading θ [rad] (equal for a fixed joint).
    beta_rate, theta_rate : ndarray, shape (N,)
        β̇, θ̇ [rad/s].
    trailer_centre : ndarray, shape (N, 2)
        (x_T, y_T) [m].
    wheel_angles, wheel_rates : ndarray, shape (N, n + 2)
        φ_i [rad] and φ̇_i [rad/s], robot wheels 1..n then trailer wheels.
    robot : RobotSpec
    trailer : TrailerSpec
    known : tuple of int
        0-based known wheels.
    solver : dict
        JSON-ready solver settings and statistics.
    """

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    beta: np.ndarray
    theta: np.ndarray
    beta_rate: np.ndarray
    theta_rate: np.ndarray
    trailer_centre: np.ndarray
    wheel_angles: np.ndarray
    wheel_rates: np.ndarray
    robot: RobotSpec
    trailer: TrailerSpec
    known: tuple[int, ...]
    solver: dict

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of the public contract, in order (DESIGN §5, ``docs/formats.md``)."""
        cols = motion_columns(self.t, self.pose, self.velocity_world,
                              [("phi{}_rad", self.wheel_angles),
                               ("phidot{}_rad_s", self.wheel_rates)])
        cols["beta_rad"] = self.beta
        cols["theta_rad"] = self.theta
        cols["xT_m"] = self.trailer_centre[:, 0]
        cols["yT_m"] = self.trailer_centre[:, 1]
        return cols


class _Stop(Exception):
    """Internal: where and why a run stops; never escapes this module."""

    def __init__(self, t: float, y: np.ndarray, kind: str, why: str) -> None:
        super().__init__(why)
        self.t, self.y, self.kind, self.why = t, y, kind, why


def simulate_trailer(
    robot: RobotSpec,
    trailer: TrailerSpec,
    rate_functions: Sequence[RateFunction],
    *,
    known: Sequence[int],
    t_end: float,
    dt: float,
    t_start: float = 0.0,
    initial_pose=(0.0, 0.0, 0.0),
    beta0: float | None = None,
    theta0: float | None = None,
    initial_wheel_angles=None,
    method: str = "adaptive",
    step: float | None = None,
    rtol: float = DEFAULT_RTOL,
) -> TrailerRun:
    """Drive robot and trailer with the rates of the known wheels and integrate the motion.

    The state is q (:attr:`ArticulatedModel.coordinates`: pose, rod and trailer angles,
    every wheel angle); q̇ = P(q) φ̇_K(t) solves the independent rows of A(q) q̇ = 0 for
    the unknown rates ((T10), ``docs/theory/trailers.md``).

    Parameters
    ----------
    robot : RobotSpec
    trailer : TrailerSpec
    rate_functions : sequence of callables
        φ̇_k(t) [rad/s] of each known wheel, in the order of ``known``.
    known : sequence of int
        0-based indices of the known wheels (robot wheels 0..n−1, trailer n, n+1), exactly
        ``dof`` of them.
    t_end, dt, t_start : float
        End time, output interval and start time [s].
    initial_pose : 3 floats
        (x0 [m], y0 [m], ψ0 [rad]).
    beta0, theta0 : float, optional
        Initial rod direction and trailer heading [rad]; defaults β0 = ψ0, θ0 = β0. For a
        fixed joint give ``theta0`` (a ``beta0`` that differs is an error).
    initial_wheel_angles : n + 2 floats, optional
        φ_i(t_start) [rad], default zeros.
    method : {"adaptive", "rk4"}
        Adaptive DOP853 (``rtol``), or fixed-step RK4 with ``step`` [s].

    Returns
    -------
    TrailerRun

    Raises
    ------
    ConfigError
        For a wrong known set size, bad times or initial angles.
    SingularConfigurationError
        If the known set never determines the motion, is singular at t_start, or the motion
        reaches a configuration where it is singular, with the time and the angles: the
        determinant of the solved block changes sign (located by root finding), its scaled
        condition number exceeds :data:`SINGULAR_CONDITION`, or the rates diverge while it
        exceeds :data:`NEAR_SINGULAR_CONDITION` (the way a run meets a fold of the singular
        set: the rates grow like 1/√(t* − t)).
    SimulationError
        If the articulation reaches the trailer's hitch-angle limit, a rate becomes
        non-finite or diverges away from a singularity, or the integrator fails.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="fixed")
    >>> run = simulate_trailer(preset("thesis"), tr, [lambda t: 0.5 * t] * 3, known=(0, 1, 2),
    ...                        t_end=10.0, dt=5.0, theta0=0.5)
    >>> run.theta.round(4)           # towed: tan(θ/2) = tan(θ0/2) exp(−x/l), x = R t²/4
    array([0.5   , 0.4089, 0.221 ])
    """
    return ArticulatedModel.of(robot, trailer).simulate(
        rate_functions,
        known=known,
        t_end=t_end,
        dt=dt,
        t_start=t_start,
        initial_pose=initial_pose,
        beta0=beta0,
        theta0=theta0,
        initial_wheel_angles=initial_wheel_angles,
        method=method,
        step=step,
        rtol=rtol,
    )


def _simulate(
    model: ArticulatedModel,
    rate_functions,
    *,
    known,
    t_end,
    dt,
    t_start=0.0,
    initial_pose=(0.0, 0.0, 0.0),
    beta0=None,
    theta0=None,
    initial_wheel_angles=None,
    method="adaptive",
    step=None,
    rtol=DEFAULT_RTOL,
) -> TrailerRun:
    funcs = tuple(rate_functions)
    order = tuple(int(k) for k in known)
    if len(order) != len(funcs):
        raise ConfigError(f"{len(funcs)} rate function(s) given for {len(order)} known wheel(s)")
    if method not in ("adaptive", "rk4"):
        raise ConfigError(f"method must be 'adaptive' or 'rk4', got {method!r}")
    if method == "rk4" and (step is None or not math.isfinite(step) or not step > 0):
        raise ConfigError(f"method 'rk4' needs a step > 0 s, got {step}")
    if method == "adaptive" and not 0 < rtol < 1:
        raise ConfigError(f"rtol must be in (0, 1), got {rtol}")
    t = output_times(t_start, t_end, dt)
    pose0 = np.asarray(initial_pose, dtype=float)
    if pose0.shape != (3,):
        raise ShapeError(f"initial_pose must have shape (3,), got {pose0.shape}")
    q0 = model.configuration(
        x=float(pose0[0]),
        y=float(pose0[1]),
        psi=float(pose0[2]),
        beta=beta0,
        theta=theta0,
        wheel_angles=initial_wheel_angles,
    )
    idx = model.check_known_set(order)  # generic solvability: an input problem
    perm = [order.index(k) for k in idx]
    cols_k, cols_u = model._split(idx)
    rows = list(model.rows)
    scale_u = model._column_scale[cols_u]
    wheel_cols = np.array(model.wheel_index)
    limit = model.trailer.hitch_angle_limit
    where = model.known_set(idx).description.split(": ", 1)[1]

    def solve(tt: float, y: np.ndarray) -> tuple[np.ndarray, float, float]:
        """q̇ at (t, y), the scaled block's determinant and condition number, (T10)."""
        A = model.constraint_matrix(y)[rows]
        B = A[:, cols_u] * scale_u
        sv = np.linalg.svd(B, compute_uv=False)
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
        qd = np.empty_like(y)
        qd[cols_k] = [float(funcs[p](tt)) for p in perm]
        if cond > SINGULAR_CONDITION:
            return qd, 0.0, cond
        qd[cols_u] = np.linalg.solve(B, -A[:, cols_k] @ qd[cols_k]) * scale_u
        return qd, float(np.linalg.det(B)), cond

    with np.errstate(all="ignore"):
        _, det0, cond0 = solve(float(t[0]), q0)
    if cond0 > SINGULAR_CONDITION:
        raise SingularConfigurationError(
            f"t = {t[0]:.9g} s: known wheels {_set_name(idx)} cannot determine the motion in "
            f"the initial configuration, {model._describe_angles(q0)} (condition number "
            f"{cond0:.3g} > {SINGULAR_CONDITION:g}): {where}"
        )
    sign0 = math.copysign(1.0, det0)

    def rhs(tt: float, y: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            qd, _, cond = solve(tt, y)
        if cond > SINGULAR_CONDITION:
            raise _Stop(tt, y, "singular", f"condition number {cond:.3g} > {SINGULAR_CONDITION:g}")
        if not np.all(np.isfinite(qd)):
            raise SimulationError(
                f"non-finite rates at t = {tt:.9g} s ({model._describe_angles(y)})"
            )
        fastest = float(np.max(np.abs(qd[wheel_cols])))
        if fastest > DIVERGENCE_RATE:
            if cond > NEAR_SINGULAR_CONDITION:
                raise _Stop(
                    tt,
                    y,
                    "singular",
                    f"the rates grow without bound: "
                    f"{fastest:.3g} rad/s at condition number {cond:.3g}",
                )
            raise SimulationError(
                f"the run diverges: a wheel rate exceeds {DIVERGENCE_RATE:g} rad/s at "
                f"t = {tt:.9g} s ({model._describe_angles(y)})"
            )
        return qd

    # Events, zero where the run must stop (each positive at the start):
    def det_event(tt, y):  # the solved block's determinant crosses zero: a singular set
        with np.errstate(all="ignore"):
            return solve(tt, y)[1] * sign0

    def robot_limit(tt, y):  # |β − ψ| reaches the limit
        psi, beta, _ = model.angles(y)
        return float(np.cos(beta - psi)) - math.cos(limit)

    def trailer_limit(tt, y):  # |β − θ| reaches the limit (free joint)
        _, beta, theta = model.angles(y)
        return float(np.cos(beta - theta)) - math.cos(limit)

    events = [("singular", det_event)]
    if limit is not None and limit < math.pi:
        events.append(("limit: |β − ψ|", robot_limit))
        if not model.fixed:
            events.append(("limit: |β − θ|", trailer_limit))
    for kind, g in events[1:]:
        if g(float(t[0]), q0) < 0:
            raise SimulationError(
                f"t = {t[0]:.9g} s: the initial configuration exceeds the hitch-angle limit "
                f"{_deg(limit)} ({kind[7:]} > limit; {model._describe_angles(q0)})"
            )

    rmin = min([w.radius for w in model.robot.wheels] + [model.trailer.wheel_radius])
    scale = np.ones(len(model.coordinates))
    scale[:2] = rmin
    atol = ATOL_FRACTION * rtol * scale
    try:
        y, info = _integrate_with_events(
            rhs, events, q0, t, method=method, step=step, rtol=rtol, atol=atol
        )
    except _Stop as stop:
        angles = model._describe_angles(stop.y)
        if stop.kind.startswith("limit: "):
            raise SimulationError(
                f"t = {stop.t:.9g} s: the articulation reaches the hitch-angle limit "
                f"{_deg(limit)} ({stop.kind[7:]}; {angles})"
            ) from None
        raise SingularConfigurationError(
            f"t = {stop.t:.9g} s: the motion reaches a singular configuration, {angles} "
            f"({stop.why}): known wheels {_set_name(idx)} no longer determine it; {where}"
        ) from None
    with np.errstate(all="ignore"):
        qd = np.array([solve(float(tt), yy)[0] for tt, yy in zip(t, y, strict=True)])
    _, beta, theta = model.angles(y)
    return TrailerRun(
        t=t,
        pose=y[:, :3].copy(),
        velocity_world=qd[:, :3].copy(),
        beta=beta.copy(),
        theta=theta.copy(),
        beta_rate=qd[:, model.beta_index].copy(),
        theta_rate=qd[:, model.theta_index].copy(),
        trailer_centre=model.trailer_centre(y),
        wheel_angles=y[:, model.n_configuration :].copy(),
        wheel_rates=qd[:, model.n_configuration :].copy(),
        robot=model.robot,
        trailer=model.trailer,
        known=order,
        solver=info,
    )


def _integrate_with_events(rhs, events, y0, t, *, method, step, rtol, atol):
    """Integrate y' = rhs(t, y) to the output times t, stopping where an event crosses zero.

    ``events`` are (kind, g) pairs with g(t, y) > 0 at the start; the first g to reach
    zero raises :class:`_Stop` with the time and state of the crossing (root-found on
    the dense output for DOP853, interpolated linearly within the step for RK4). ``rhs``
    may raise :class:`_Stop` itself.
    """
    rhs = guard_inputs(rhs, float(t[0]), float(t[-1]))  # non-finite inputs after t0, stalls
    if method == "adaptive":
        from scipy.integrate import solve_ivp  # ~0.2 s to import: only when needed

        funcs = []
        for _, g in events:

            def event(tt, y, g=g):
                return g(tt, y)

            event.terminal = True
            funcs.append(event)
        last = [float(t[0])]

        def tracked(tt, y):
            last[0] = float(tt)
            return rhs(tt, y)

        sol = solve_ivp(
            tracked,
            (t[0], t[-1]),
            y0,
            method="DOP853",
            t_eval=t,
            rtol=rtol,
            atol=atol,
            events=funcs,
        )
        if sol.status == 1:
            for (kind, _), te, ye in zip(events, sol.t_events, sol.y_events, strict=True):
                if te.size:
                    raise _Stop(
                        float(te[0]),
                        ye[0],
                        kind,
                        "the determinant of the solved block changes sign"
                        if kind == "singular"
                        else kind,
                    )
        if sol.status != 0:
            raise SimulationError(f"integrator failed at t = {last[0]:.9g} s: {sol.message}")
        return sol.y.T.copy(), {
            "method": "DOP853",
            "rtol": rtol,
            "atol": atol.tolist(),
            "nfev": int(sol.nfev),
        }
    out = np.empty((t.size, y0.size))
    out[0] = y = y0.astype(float)
    g_prev = [g(float(t[0]), y) for _, g in events]
    nfev = 0
    for k in range(t.size - 1):
        span = t[k + 1] - t[k]
        m = max(1, math.ceil(span / step * (1 - STEP_SLACK)))
        h = span / m
        for j in range(m):
            tj = t[k] + j * h
            k1 = rhs(tj, y)
            k2 = rhs(tj + h / 2, y + h / 2 * k1)
            k3 = rhs(tj + h / 2, y + h / 2 * k2)
            k4 = rhs(tj + h, y + h * k3)
            y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            for e, (kind, g) in enumerate(events):
                g_new = g(tj + h, y_new)
                if g_new <= 0:
                    f = g_prev[e] / (g_prev[e] - g_new)
                    raise _Stop(
                        tj + f * h,
                        y + f * (y_new - y),
                        kind,
                        "the determinant of the solved block changes sign"
                        if kind == "singular"
                        else kind,
                    )
                g_prev[e] = g_new
            y = y_new
        nfev += 4 * m
        out[k + 1] = y
    return out, {"method": "rk4", "step_s": step, "nfev": nfev}
