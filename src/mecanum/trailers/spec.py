"""The trailer as data: :class:`TrailerSpec` (rod, axle, wheels, joint, masses) and its scenario.

A two-wheel trailer towed on a rod behind a robot, in SI units, validated once here
(``docs/theory/trailers.md``; thesis §2.6 numbers its four wheel-type × joint
combinations as scenarios 1..4, :func:`scenario_of`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mecanum._validation import check_finite, check_nonnegative, check_positive
from mecanum.errors import ConfigError
from mecanum.geometry import MIN_SIN_ROLLER

__all__ = ["TrailerSpec", "scenario_of"]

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
