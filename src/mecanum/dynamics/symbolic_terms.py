"""The pieces of the symbolic derivation: symbols, exact robot numbers, wheels, trigonometry.

Shared by :mod:`mecanum.dynamics.symbolic` (the derivation) and
:mod:`mecanum.dynamics.symbolic_printing` (the printer): the symbols of q(t) and of the
parameters, robot floats as exact rationals and angles (so sin 45° stays √2/2), the wheels
of a numeric robot or of the general four-wheel layout, and the exact simplification of
functions of ψ + a (see the notes of :mod:`mecanum.dynamics.symbolic`). Imports sympy.
"""

from __future__ import annotations

import functools
import math
import types
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction

import sympy as sp

from mecanum.dynamics.reduced import MassProperties
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec

#: A robot number is shown as a short fraction (0.12 → 3/25) when a denominator up to this
#: reproduces the float exactly; otherwise it is kept as the exact rational value of the float.
_NICE_DENOMINATOR = 10**6
#: An angle is taken as a whole fraction of a degree (45°, 120°, 22.5°) — so sin 45° stays
#: √2/2 — when the float it came from is that angle to within this many radians (a few ulps,
#: relative to max(1, |angle|)).
_ANGLE_TOLERANCE = 1e-15


# -- symbols ---------------------------------------------------------------------------------
def _plain(name: str, **assumptions) -> sp.Symbol:
    return sp.Symbol(name, real=True, **assumptions)


@dataclass(frozen=True, slots=True)
class _Symbols:
    """The plain symbols of one derivation and their LaTeX names."""

    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    nu: tuple[sp.Symbol, ...]
    nud: tuple[sp.Symbol, ...]
    tau: tuple[sp.Symbol, ...]
    lam: tuple[sp.Symbol, ...]
    latex: Mapping[sp.Symbol, str]


@functools.cache
def _symbols(n: int) -> _Symbols:
    base = [("x", "x"), ("y", "y"), ("psi", r"\psi")]
    base += [(f"phi_{i}", rf"\varphi_{{{i}}}") for i in range(1, n + 1)]
    q, qd, qdd, latex = [], [], [], {}
    for name, tex in base:
        stem, _, sub = name.partition("_")
        tstem, _, tsub = tex.partition("_")
        suffix = f"_{sub}" if sub else ""
        for store, dots, mark in ((q, "", ""), (qd, "d", r"\dot"), (qdd, "dd", r"\ddot")):
            sym = _plain(f"{stem}{dots}{suffix}")
            store.append(sym)
            latex[sym] = (f"{mark}{{{tstem}}}" if mark else tstem) + (f"_{tsub}" if tsub else "")
    nu = (_plain("v_x"), _plain("v_y"), _plain("omega"))
    nud = (_plain("vd_x"), _plain("vd_y"), _plain("omegad"))
    latex.update(
        {
            nu[0]: "v_{x}",
            nu[1]: "v_{y}",
            nu[2]: r"\omega",
            nud[0]: r"\dot{v}_{x}",
            nud[1]: r"\dot{v}_{y}",
            nud[2]: r"\dot{\omega}",
        }
    )
    tau = tuple(_plain(f"tau_{i}") for i in range(1, n + 1))
    lam = tuple(_plain(f"lambda_{i}") for i in range(1, n + 1))
    return _Symbols(
        q=tuple(q),
        qd=tuple(qd),
        qdd=tuple(qdd),
        nu=nu,
        nud=nud,
        tau=tau,
        lam=lam,
        latex=types.MappingProxyType(latex),
    )


#: The symbols of the general four-wheel robot of thesis §2.4 (``symbolic_parameters=True``).
_L1, _L2, _D1, _D2, _RADIUS = (_plain(n, positive=True) for n in ("l_1", "l_2", "d_1", "d_2", "R"))
_DELTAS = tuple(_plain(f"delta_{i}") for i in range(1, 5))
_MG, _MW, _JG, _J22, _J33 = (
    _plain(n, positive=True) for n in ("m_G", "m_w", "J_Gzz", "J_w22", "J_w33")
)
_DL, _DD = _plain("Delta_l"), _plain("Delta_d")
_PARAMETER_DOC = {
    "l_1": "distance of the front axle ahead of G [m]",
    "l_2": "distance of the rear axle behind G [m]",
    "d_1": "distance of the left wheels from G [m]",
    "d_2": "distance of the right wheels from G [m]",
    "R": "wheel radius [m]",
    "delta_i": "roller angle of wheel i from its axle [rad]",
    "m_G": "mass of the chassis without wheels [kg]",
    "m_w": "mass of one wheel [kg]",
    "J_Gzz": "inertia of the chassis about the vertical through G [kg m$^2$]",
    "J_w22": "inertia of one wheel about the vertical through its centre [kg m$^2$]",
    "J_w33": "inertia of one wheel about its axle [kg m$^2$]",
}


# -- exact numbers ---------------------------------------------------------------------------
def _exact(value: float) -> sp.Expr:
    """A robot number as an exact sympy rational: short when that is exact, else the float's."""
    nice = Fraction(value).limit_denominator(_NICE_DENOMINATOR)
    if float(nice) == value:
        return sp.Rational(nice.numerator, nice.denominator)
    return sp.Rational(value)


def _exact_angle(value: float) -> sp.Expr:
    """An angle [rad]: π·p/q for a whole fraction of a degree, else the float's exact value."""
    degrees = Fraction(math.degrees(value)).limit_denominator(3600)
    if abs(math.radians(float(degrees)) - value) <= _ANGLE_TOLERANCE * max(1.0, abs(value)):
        return sp.pi * sp.Rational(degrees.numerator, degrees.denominator) / 180
    return sp.Rational(value)


@dataclass(frozen=True, slots=True)
class _Wheel:
    x: sp.Expr
    y: sp.Expr
    radius: sp.Expr
    roller_angle: sp.Expr
    heading: sp.Expr
    mass: sp.Expr
    inertia_axle: sp.Expr
    inertia_vertical: sp.Expr


def _numeric_wheels(robot: RobotSpec) -> tuple[tuple[_Wheel, ...], sp.Expr, sp.Expr]:
    MassProperties.of(robot)  # the one message for a robot without [body]
    wheels = tuple(
        _Wheel(
            x=_exact(w.x),
            y=_exact(w.y),
            radius=_exact(w.radius),
            roller_angle=_exact_angle(w.roller_angle),
            heading=_exact_angle(w.heading),
            mass=_exact(w.mass),
            inertia_axle=_exact(w.inertia_axle),
            inertia_vertical=_exact(w.inertia_vertical),
        )
        for w in robot.wheels
    )
    return wheels, _exact(robot.body.mass), _exact(robot.body.inertia)


def _general_wheels() -> tuple[_Wheel, ...]:
    places = ((_L1, _D1), (_L1, -_D2), (-_L2, _D1), (-_L2, -_D2))
    return tuple(
        _Wheel(
            x=px,
            y=py,
            radius=_RADIUS,
            roller_angle=delta,
            heading=sp.S.Zero,
            mass=_MW,
            inertia_axle=_J33,
            inertia_vertical=_J22,
        )
        for (px, py), delta in zip(places, _DELTAS, strict=True)
    )


def _check_four_wheel_layout(robot: RobotSpec) -> None:
    """Problems of ``robot`` as the thesis' four-wheel layout (symbolic parameters)."""
    label = f"robot {robot.name!r}"
    if robot.n_wheels != 4:
        raise ConfigError(
            f"{label}: symbolic_parameters=True derives the four-wheel robot of "
            f"thesis §2.4; this robot has {robot.n_wheels} wheels"
        )
    w = robot.wheels
    l1, d1, d2, l2 = w[0].x, w[0].y, -w[1].y, -w[2].x
    problems = []
    for i, (wheel, (ex, ey)) in enumerate(
        zip(w, ((l1, d1), (l1, -d2), (-l2, d1), (-l2, -d2)), strict=True)
    ):
        if not (
            math.isclose(wheel.x, ex, rel_tol=1e-12, abs_tol=1e-15)
            and math.isclose(wheel.y, ey, rel_tol=1e-12, abs_tol=1e-15)
        ):
            problems.append(
                f"{label}: wheels[{i}] ({wheel.name}) is at ({wheel.x:g}, "
                f"{wheel.y:g}) m, not at ({ex:g}, {ey:g}) m of the layout "
                "(l1, d1), (l1, -d2), (-l2, d1), (-l2, -d2)"
            )
        if wheel.heading != 0.0:
            problems.append(
                f"{label}: wheels[{i}] ({wheel.name}): heading_deg must be 0 in "
                f"the four-wheel layout, got {math.degrees(wheel.heading):g}"
            )
    if not (l1 > 0 and l2 > 0 and d1 > 0 and d2 > 0):
        problems.append(
            f"{label}: the four-wheel layout needs l1, l2, d1, d2 > 0, got "
            f"{l1:g}, {l2:g}, {d1:g}, {d2:g} m"
        )
    if problems:
        raise ConfigError(problems=problems)


# -- exact, cheap simplification -------------------------------------------------------------
def _split_angle(expr: sp.Expr, psi: sp.Symbol) -> sp.Expr:
    """Write sin(ψ + a), cos(ψ + a) as sums of products of sin ψ, cos ψ, sin a, cos a."""

    def is_target(e):
        return isinstance(e, (sp.sin, sp.cos)) and e.args[0].has(psi) and e.args[0] != psi

    def split(e):
        rest, dep = e.args[0].as_independent(psi, as_Add=True)
        if dep == psi:
            s, c = sp.sin(psi), sp.cos(psi)
        elif dep == -psi:
            s, c = -sp.sin(psi), sp.cos(psi)
        else:
            return sp.expand_trig(e)
        if isinstance(e, sp.sin):
            return s * sp.cos(rest) + c * sp.sin(rest)
        return c * sp.cos(rest) - s * sp.sin(rest)

    return expr.replace(is_target, split)


def _reduce_pythagoras(expr: sp.Expr) -> sp.Expr:
    """Expand, then replace cos(a)^k (k ≥ 2) by cos(a)^(k mod 2) (1 − sin(a)²)^(k div 2)."""

    def is_target(e):
        return e.is_Pow and isinstance(e.base, sp.cos) and e.exp.is_Integer and e.exp >= 2

    def reduce(e):
        k = int(e.exp)
        return e.base ** (k % 2) * (1 - sp.sin(e.base.args[0]) ** 2) ** (k // 2)

    return sp.expand(sp.expand(expr).replace(is_target, reduce))
