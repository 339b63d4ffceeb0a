"""The equations of motion derived symbolically from first principles, and printed.

An independent derivation (sympy) of what :mod:`mecanum.dynamics.kkt` and
:mod:`mecanum.dynamics.reduced` compute numerically, for any wheel layout, and a
printer of the result (``mecanum equations --robot R``). Nothing is typed in: for
q = (x, y, ψ, φ_1..φ_n) written as functions of time,

1. the wheel centres O_i = G + R(ψ) r_i are differentiated to v_Oi, and the kinetic
   energy is ``T = ½ m_G |v_G|² + ½ J_Gzz ψ̇² + Σ_i (½ m_i |v_Oi|² + ½ J_w33,i φ̇_i²
   + ½ J_w22,i ψ̇²)`` (axisymmetric wheels, massless rollers: ``ERRATA.md`` D13);
2. the contact point Q_i, a radius below O_i, moves with v_Q = v_O + ω × (−R e_z),
   ω = φ̇ e2 + ψ̇ e_z (e1 the rolling direction, e2 the axle); the roller cannot slip
   along its axis s_i (at δ_i from −e2 towards e1), so v_Q · s_i = 0 — row i of the
   constraint matrix A(q), whose coefficients are read off by differentiation;
3. Lagrange's equations with multipliers, ``d/dt ∂T/∂q̇ − ∂T/∂q = Q + Aᵀλ``, give
   ``M(q) q̈ + h(q, q̇) = Q + Aᵀλ`` by differentiation (Q = (0, 0, 0, τ_1..τ_n));
4. substituting q̇ = S(ψ) ν (ν = (vx, vy, ω) the body twist of G, φ̇ = J_B ν solved
   from A q̇ = 0) and projecting onto S gives the reduced body-frame form
   ``M_r ν̇ + c(ν) = J_Bᵀ τ``, with ``M_r = Sᵀ M S``, ``c = Sᵀ (M Ṡ ν + h)``.

Derivation and equation numbers: ``docs/theory/dynamics.md``; the thesis' §2.4 and
its errata: ``ERRATA.md`` D1–D13.

Simplification is exact and cheap: trigonometric functions of ψ + a are split into
sin ψ, cos ψ and functions of a, everything is expanded, and cos² a = 1 − sin² a is
applied. That is a canonical form (zero is recognised as zero), fast enough for
the printer (``trigsimp`` took 0.1–0.6 s per matrix entry here, against well under a
second for a whole four-wheel robot this way).

This module imports sympy at the top; :mod:`mecanum.dynamics` does not import it, so
only the code that needs symbolic equations pays for sympy.
"""

from __future__ import annotations

import functools
import math
import types
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

import numpy as np
import sympy as sp
from sympy.physics.vector import dynamicsymbols

from mecanum.dynamics.reduced import MassProperties
from mecanum.errors import ConfigError
from mecanum.geometry import RobotSpec

__all__ = [
    "EliminatedEquations",
    "NumericEquations",
    "SymbolicEquations",
    "derive_equations",
    "eliminate_wheels",
    "format_equations",
]

#: A robot number is shown as a short fraction (0.12 → 3/25) when a denominator up to this
#: reproduces the float exactly; otherwise it is kept as the exact rational value of the float.
_NICE_DENOMINATOR = 10**6
#: An angle is taken as a whole fraction of a degree (45°, 120°, 22.5°) — so sin 45° stays
#: √2/2 — when the float it came from is that angle to within this many radians (a few ulps,
#: relative to max(1, |angle|)).
_ANGLE_TOLERANCE = 1e-15
#: Exact rationals with a denominator above this are shown as decimals in the printer.
_DISPLAY_DENOMINATOR = 10**4
#: Significant digits of decimals in the printer.
_DISPLAY_DIGITS = 6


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


def _canonical(expr: sp.Expr, psi: sp.Symbol) -> sp.Expr:
    """A canonical form of ``expr``: zero iff ``expr`` is identically zero (see module notes)."""
    return _reduce_pythagoras(_split_angle(sp.sympify(expr), psi))


def _compact(expr: sp.Expr, psi: sp.Symbol) -> sp.Expr:
    """The shorter of ``expr`` and its canonical form."""
    canonical = _canonical(expr, psi)
    return min((expr, canonical), key=sp.count_ops)


def _compact_matrix(m: sp.Matrix, psi: sp.Symbol) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix(m.shape[0], m.shape[1], [_compact(e, psi) for e in m])


def _canonical_matrix(m: sp.Matrix, psi: sp.Symbol) -> sp.ImmutableMatrix:
    return sp.ImmutableMatrix(m.shape[0], m.shape[1], [_canonical(e, psi) for e in m])


# -- results ---------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class NumericEquations:
    """Plain numpy callables of a :class:`SymbolicEquations` (from ``sympy.lambdify``).

    Shapes: q, q̇ ``(3 + n,)`` world coordinates (x [m], y [m], ψ [rad], φ [rad]) and
    rates; ν ``(3,)`` body twist (vx [m/s], vy [m/s], ω [rad/s]); τ ``(n,)`` [N·m].
    One state per call (no batching).

    Attributes
    ----------
    n_wheels : int
    mass_matrix : callable q -> ndarray (3 + n, 3 + n)
        M(q) [kg, kg·m, kg·m²].
    velocity_terms : callable (q, q̇) -> ndarray (3 + n,)
        h(q, q̇) = Ṁ q̇ − ∂T/∂q [N, N, N·m, N·m].
    constraints : callable q -> ndarray (n, 3 + n)
        A(q), with A q̇ = 0.
    constraint_rate_terms : callable (q, q̇) -> ndarray (n,)
        Ȧ(q, q̇) q̇ [m/s²].
    wheel_jacobian : callable () -> ndarray (n, 3)
        J_B, φ̇ = J_B ν.
    reduced_mass : callable () -> ndarray (3, 3)
        M_r of the body-frame form.
    reduced_bias : callable ν -> ndarray (3,)
        c(ν) [N, N, N·m].
    kinetic_energy : callable (q, q̇) -> float
        T [J].
    """

    n_wheels: int
    mass_matrix: Callable[..., np.ndarray]
    velocity_terms: Callable[..., np.ndarray]
    constraints: Callable[..., np.ndarray]
    constraint_rate_terms: Callable[..., np.ndarray]
    wheel_jacobian: Callable[[], np.ndarray]
    reduced_mass: Callable[[], np.ndarray]
    reduced_bias: Callable[..., np.ndarray]
    kinetic_energy: Callable[..., float]

    def solve(self, q, qd, torques) -> tuple[np.ndarray, np.ndarray]:
        """q̈ (3 + n) and λ (n) [N] from the KKT system of these equations.

        ``[[M, −Aᵀ], [A, 0]] [q̈; λ] = [Q − h; −Ȧq̇]``, Q = (0, 0, 0, τ).
        """
        n = self.n_wheels
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        M, A = self.mass_matrix(q), self.constraints(q)
        K = np.block([[M, -A.T], [A, np.zeros((n, n))]])
        rhs = np.concatenate(
            [
                np.concatenate([np.zeros(3), torques]) - self.velocity_terms(q, qd),
                -self.constraint_rate_terms(q, qd),
            ]
        )
        sol = np.linalg.solve(K, rhs)
        return sol[: 3 + n], sol[3 + n :]

    def acceleration(self, twist_body, torques) -> np.ndarray:
        """ν̇ = M_r⁻¹ (J_Bᵀ τ − c(ν)) of the body-frame form, shape (3,)."""
        rhs = self.wheel_jacobian().T @ np.asarray(torques, dtype=float)
        return np.linalg.solve(self.reduced_mass(), rhs - self.reduced_bias(twist_body))


@dataclass(frozen=True, slots=True)
class SymbolicEquations:
    """The equations of motion of one robot, as sympy objects.

    Symbols (all real): ``coordinates`` q = (x, y, psi, phi_1..phi_n) [m, m, rad, rad],
    ``rates`` q̇ = (xd, yd, psid, phid_i), ``accelerations`` q̈ = (xdd, ..., phidd_i),
    ``twist`` ν = (v_x, v_y, omega) and ``twist_rates`` ν̇ = (vd_x, vd_y, omegad) of G
    in the body frame, ``torques`` τ_i [N·m], ``multipliers`` λ_i [N] (the force of the
    ground on wheel i along its roller axis). ``parameters`` are the free symbols of a
    robot with symbolic parameters (empty for a robot with numbers).

    Attributes
    ----------
    name : str
    kinetic_energy : Expr
        T(q, q̇) [J].
    mass_matrix : ImmutableMatrix (3 + n, 3 + n)
        M(q) = ∂²T/∂q̇².
    velocity_terms : ImmutableMatrix (3 + n, 1)
        h(q, q̇) = Ṁ q̇ − ∂T/∂q.
    constraint_matrix : ImmutableMatrix (n, 3 + n)
        A(q): row i is v_Qi · s_i = 0 differentiated with respect to q̇.
    constraint_rate_terms : ImmutableMatrix (n, 1)
        Ȧ(q, q̇) q̇.
    generalized_forces : ImmutableMatrix (3 + n, 1)
        Q = (0, 0, 0, τ_1..τ_n).
    wheel_jacobian : ImmutableMatrix (n, 3)
        J_B with φ̇ = J_B ν (solved from A S = 0).
    projection : ImmutableMatrix (3 + n, 3)
        S(ψ) with q̇ = S ν.
    reduced_mass : ImmutableMatrix (3, 3)
        M_r = Sᵀ M S (constant).
    reduced_bias : ImmutableMatrix (3, 1)
        c(ν) = Sᵀ (M Ṡ ν + h(q, S ν)).
    reduced_forces : ImmutableMatrix (3, 1)
        Sᵀ Q = J_Bᵀ τ.
    latex_names : mapping of Symbol to str
        How the printer writes the kinematic symbols (``xd`` → ``\\dot{x}``).
    general_four_wheel : bool
        True for the four-wheel robot with symbolic parameters.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> eqs = derive_equations(preset("thesis"))
    >>> eqs.constraint_equations()[0]               # wheel 1: R = 0.01 m, l + d = 0.15 m
    Eq(-sqrt(2)*phid_1/200 - 3*sqrt(2)*psid/40 + xd*sin(psi + pi/4) - yd*cos(psi + pi/4), 0)
    >>> eqs.to_numeric().reduced_mass().round(6)
    array([[0.92    , 0.      , 0.      ],
           [0.      , 0.92    , 0.      ],
           [0.      , 0.      , 0.007049]])
    """

    name: str
    n_wheels: int
    coordinates: tuple[sp.Symbol, ...]
    rates: tuple[sp.Symbol, ...]
    accelerations: tuple[sp.Symbol, ...]
    twist: tuple[sp.Symbol, ...]
    twist_rates: tuple[sp.Symbol, ...]
    torques: tuple[sp.Symbol, ...]
    multipliers: tuple[sp.Symbol, ...]
    parameters: tuple[sp.Symbol, ...]
    kinetic_energy: sp.Expr
    mass_matrix: sp.ImmutableMatrix
    velocity_terms: sp.ImmutableMatrix
    constraint_matrix: sp.ImmutableMatrix
    constraint_rate_terms: sp.ImmutableMatrix
    generalized_forces: sp.ImmutableMatrix
    wheel_jacobian: sp.ImmutableMatrix
    projection: sp.ImmutableMatrix
    reduced_mass: sp.ImmutableMatrix
    reduced_bias: sp.ImmutableMatrix
    reduced_forces: sp.ImmutableMatrix
    latex_names: Mapping[sp.Symbol, str]
    general_four_wheel: bool = False

    @property
    def psi(self) -> sp.Symbol:
        """The heading symbol ψ."""
        return self.coordinates[2]

    def canonical(self, expr) -> sp.Expr:
        """``expr`` in the canonical form of this module: zero iff identically zero."""
        if isinstance(expr, sp.MatrixBase):
            return _canonical_matrix(expr, self.psi)
        return _canonical(expr, self.psi)

    def lagrange_equations(self) -> tuple[sp.Eq, ...]:
        """One equation per coordinate: ``(M q̈ + h)_a = Q_a + (Aᵀ λ)_a``."""
        lhs = self.mass_matrix * sp.Matrix(self.accelerations) + self.velocity_terms
        rhs = self.generalized_forces + self.constraint_matrix.T * sp.Matrix(self.multipliers)
        return tuple(sp.Eq(a, b, evaluate=False) for a, b in zip(lhs, rhs, strict=True))

    def constraint_equations(self) -> tuple[sp.Eq, ...]:
        """One equation per wheel: ``A_i(q) q̇ = 0``."""
        rows = self.constraint_matrix * sp.Matrix(self.rates)
        return tuple(sp.Eq(r, 0, evaluate=False) for r in rows)

    def reduced_equations(self) -> tuple[sp.Eq, ...]:
        """``M_r ν̇ + c(ν) = J_Bᵀ τ``, one equation per body-twist component."""
        lhs = self.reduced_mass * sp.Matrix(self.twist_rates) + self.reduced_bias
        return tuple(
            sp.Eq(a, b, evaluate=False) for a, b in zip(lhs, self.reduced_forces, strict=True)
        )

    def body_kinetic_energy(self) -> sp.Expr:
        """T = ½ νᵀ M_r ν [J] in the body twist."""
        nu = sp.Matrix(self.twist)
        return sp.expand((nu.T * self.reduced_mass * nu)[0, 0] / 2)

    def substitute(self, values: Mapping[str, float] | None) -> dict[sp.Symbol, sp.Expr]:
        """The substitution of ``values`` (by symbol name) for the free parameters.

        Raises
        ------
        ConfigError
            Listing the missing and the unknown names.
        """
        values = dict(values or {})
        by_name = {p.name: p for p in self.parameters}
        problems = [
            f"parameter {k!r} is unknown; the parameters are {', '.join(by_name) or '(none)'}"
            for k in values
            if k not in by_name
        ]
        missing = [k for k in by_name if k not in values]
        if missing:
            problems.append(
                f"{self.name}: give a value for each parameter; missing: {', '.join(missing)}"
            )
        if problems:
            raise ConfigError(problems=problems)
        return {by_name[k]: _exact(float(v)) for k, v in values.items()}

    def to_numeric(self, parameters: Mapping[str, float] | None = None) -> NumericEquations:
        """Numpy callables of these equations (``sympy.lambdify``, module ``numpy``).

        Parameters
        ----------
        parameters : mapping of str to float, optional
            Values of the free ``parameters`` by name (SI), e.g. ``{"l_1": 0.1, ...}``;
            required exactly when the equations have free parameters.

        Raises
        ------
        ConfigError
            For missing or unknown parameter names.

        Notes
        -----
        ``lambdify`` generates code with ``eval``; that is safe here because every
        expression is built by this module, never parsed from user text.
        """
        subs = self.substitute(parameters)

        def build(args, expr, shape):
            f = sp.lambdify(args, expr.xreplace(subs) if subs else expr, modules="numpy", cse=True)
            if shape is None:
                return lambda *a: float(f(*a))
            return lambda *a: np.asarray(f(*a), dtype=float).reshape(shape)

        n = self.n_wheels
        q, qd, nu = self.coordinates, self.rates, self.twist
        return NumericEquations(
            n_wheels=n,
            mass_matrix=build([q], self.mass_matrix, (3 + n, 3 + n)),
            velocity_terms=build([q, qd], self.velocity_terms, (3 + n,)),
            constraints=build([q], self.constraint_matrix, (n, 3 + n)),
            constraint_rate_terms=build([q, qd], self.constraint_rate_terms, (n,)),
            wheel_jacobian=build([], self.wheel_jacobian, (n, 3)),
            reduced_mass=build([], self.reduced_mass, (3, 3)),
            reduced_bias=build([nu], self.reduced_bias, (3,)),
            kinetic_energy=build([q, qd], self.kinetic_energy, None),
        )


# -- the derivation --------------------------------------------------------------------------
def derive_equations(
    robot: RobotSpec | None = None, *, symbolic_parameters: bool = False
) -> SymbolicEquations:
    """Derive the equations of motion of a robot from first principles (see the module notes).

    Parameters
    ----------
    robot : RobotSpec or None
        The robot; it needs a ``body`` unless ``symbolic_parameters``. None means the
        general four-wheel robot of thesis §2.4 with symbolic parameters.
    symbolic_parameters : bool, default False
        Keep l_1, l_2, d_1, d_2, R, δ_1..δ_4, m_G, m_w, J_Gzz, J_w22, J_w33 as symbols:
        the four-wheel robot of thesis §2.4 with equal wheels at (l1, d1), (l1, −d2),
        (−l2, d1), (−l2, −d2) and G anywhere. ``robot``, if given, must have that
        layout (only its layout and name are used). Otherwise the robot's numbers are
        used exactly: short fractions (0.12 → 3/25) where exact, whole fractions of a
        degree as multiples of π (45° → π/4), else the exact value of the float.

    Returns
    -------
    SymbolicEquations
        Cached per robot: the same object for the same spec.

    Raises
    ------
    ConfigError
        A robot without ``[body]``; with ``symbolic_parameters``, a robot that is not
        the four-wheel layout.

    Examples
    --------
    >>> eqs = derive_equations(symbolic_parameters=True)
    >>> eqs.velocity_terms[2]                       # ERRATA D4: h_ψ ≡ 0
    0
    >>> eqs.reduced_mass[0, 0]
    4*J_w33/R**2 + m_G + 4*m_w
    """
    if robot is not None and not isinstance(robot, RobotSpec):
        raise ConfigError(f"robot must be a RobotSpec or None, got {type(robot).__name__}")
    if robot is None or symbolic_parameters:
        if robot is not None:
            _check_four_wheel_layout(robot)
        return _derive_general(robot.name if robot is not None else "general four-wheel robot")
    return _derive_numeric(robot)


@functools.lru_cache(maxsize=32)
def _derive_numeric(robot: RobotSpec) -> SymbolicEquations:
    wheels, m_body, j_body = _numeric_wheels(robot)
    return _derive(robot.name, wheels, m_body, j_body, parameters=(), general=False)


@functools.lru_cache(maxsize=4)
def _derive_general(name: str) -> SymbolicEquations:
    params = (_L1, _L2, _D1, _D2, _RADIUS, *_DELTAS, _MG, _MW, _JG, _J22, _J33)
    return _derive(name, _general_wheels(), _MG, _JG, parameters=params, general=True)


def _derive(
    name: str,
    wheels: tuple[_Wheel, ...],
    m_body: sp.Expr,
    j_body: sp.Expr,
    *,
    parameters: tuple[sp.Symbol, ...],
    general: bool,
) -> SymbolicEquations:
    n = len(wheels)
    sym = _symbols(n)
    t = dynamicsymbols._t
    x, y, psi = dynamicsymbols("x y psi", real=True)
    phis = dynamicsymbols(f"phi_1:{n + 1}", real=True)
    phis = phis if isinstance(phis, list) else [phis]
    q_t = [x, y, psi, *phis]
    qd_t = [c.diff(t) for c in q_t]
    qdd_t = [c.diff(t, 2) for c in q_t]
    # Time functions → plain symbols (highest derivatives first; xreplace matches whole nodes).
    to_plain = {
        **dict(zip(qdd_t, sym.qdd, strict=True)),
        **dict(zip(qd_t, sym.qd, strict=True)),
        **dict(zip(q_t, sym.q, strict=True)),
    }
    P = sym.q[2]  # plain ψ

    ez = sp.Matrix([0, 0, 1])
    v_g = sp.Matrix([qd_t[0], qd_t[1], 0])
    T = m_body * v_g.dot(v_g) / 2 + j_body * qd_t[2] ** 2 / 2
    rows = []
    for i, w in enumerate(wheels):
        # Wheel centre O_i = G + R(ψ) r_i, differentiated.
        o = sp.Matrix(
            [
                x + sp.cos(psi) * w.x - sp.sin(psi) * w.y,
                y + sp.sin(psi) * w.x + sp.cos(psi) * w.y,
                0,
            ]
        )
        v_o = o.diff(t)
        T += (
            w.mass * v_o.dot(v_o)
            + w.inertia_axle * qd_t[3 + i] ** 2
            + w.inertia_vertical * qd_t[2] ** 2
        ) / 2
        # Contact point Q_i a radius below O_i; the roller axis s_i at δ_i from −e2 to e1.
        alpha = psi + w.heading
        e2 = sp.Matrix([-sp.sin(alpha), sp.cos(alpha), 0])
        omega = qd_t[3 + i] * e2 + qd_t[2] * ez
        v_q = v_o + omega.cross(-w.radius * ez)
        s_angle = alpha + w.roller_angle - sp.pi / 2
        s = sp.Matrix([sp.cos(s_angle), sp.sin(s_angle), 0])
        rows.append(v_q.dot(s))
    # Lagrange's equations: E_a = d/dt ∂T/∂q̇_a − ∂T/∂q_a (T first reduced: cheaper to
    # differentiate, the same function).
    T = _reduce_pythagoras(T)
    E = sp.Matrix([T.diff(qd_a).diff(t) - T.diff(q_a) for q_a, qd_a in zip(q_t, qd_t, strict=True)])
    E = E.xreplace(to_plain)
    qdd = sp.Matrix(sym.qdd)
    M = _compact_matrix(E.jacobian(qdd), P)
    h = _compact_matrix(E.xreplace(dict.fromkeys(sym.qdd, 0)), P)
    T_plain = _compact(T.xreplace(to_plain), P)
    A_t = sp.Matrix(rows).jacobian(sp.Matrix(qd_t))
    A = _compact_matrix(A_t.xreplace(to_plain), P)
    Adqd = _compact_matrix((A_t.diff(t) * sp.Matrix(qd_t)).xreplace(to_plain), P)
    Q = sp.ImmutableMatrix([0, 0, 0, *sym.tau])

    # φ̇ = J_B ν from A S = 0: the wheel block of A is diagonal (−R_i sin δ_i).
    rot = sp.Matrix([[sp.cos(P), -sp.sin(P), 0], [sp.sin(P), sp.cos(P), 0], [0, 0, 1]])
    wheel_diag = [A[i, 3 + i] for i in range(n)]
    J_B = _canonical_matrix(-sp.diag(*[1 / d for d in wheel_diag]) * A[:, :3] * rot, P)
    S = sp.Matrix(sp.BlockMatrix([[rot], [J_B]]).as_explicit())
    nu = sp.Matrix(sym.nu)
    qd_of_nu = dict(zip(sym.qd, S * nu, strict=True))
    S_dot_nu = S.diff(P) * sym.nu[2] * nu
    M_r = _canonical_matrix(S.T * M * S, P)
    c = _canonical_matrix(S.T * (M * S_dot_nu + h.xreplace(qd_of_nu)), P)
    forces = _canonical_matrix(S.T * Q, P)
    leftover = [name_ for name_, m_ in (("J_B", J_B), ("M_r", M_r), ("c", c)) if m_.has(P)]
    if leftover or any(d.has(P) for d in wheel_diag):
        raise RuntimeError(
            f"{name}: the body-frame {', '.join(leftover) or 'wheel block'} "
            "still depends on psi; the derivation is inconsistent"
        )
    return SymbolicEquations(
        name=name,
        n_wheels=n,
        coordinates=sym.q,
        rates=sym.qd,
        accelerations=sym.qdd,
        twist=sym.nu,
        twist_rates=sym.nud,
        torques=sym.tau,
        multipliers=sym.lam,
        parameters=parameters,
        kinetic_energy=T_plain,
        mass_matrix=M,
        velocity_terms=h,
        constraint_matrix=A,
        constraint_rate_terms=Adqd,
        generalized_forces=Q,
        wheel_jacobian=J_B,
        projection=sp.ImmutableMatrix(S),
        reduced_mass=M_r,
        reduced_bias=c,
        reduced_forces=forces,
        latex_names=sym.latex,
        general_four_wheel=general,
    )


# -- the thesis' eliminated form (8)–(10) ----------------------------------------------------
@dataclass(frozen=True, slots=True)
class EliminatedEquations:
    """The x, y, ψ equations with φ̈ and λ eliminated: thesis (8)–(10), derived.

    ``a[k, 0] ẍ + a[k, 1] ÿ + a[k, 2] ψ̈ + a[k, 3] ẋψ̇ + a[k, 4] ẏψ̇ + a[k, 5] ψ̇² = f[k]``
    for k = x, y, ψ — the thesis' a_(k+1)(j+1) and f_(k+1).

    Attributes
    ----------
    wheel_accelerations : ImmutableMatrix (n, 1)
        φ̈_i from the differentiated constraint A_i q̈ + (Ȧq̇)_i = 0.
    multipliers : ImmutableMatrix (n, 1)
        λ_i from the spin equation of wheel i, in q̈, q̇, τ.
    a : ImmutableMatrix (3, 6)
    f : ImmutableMatrix (3, 1)
    residual : ImmutableMatrix (3, 1)
        Terms of the equations that are not of the form above (zero).
    """

    wheel_accelerations: sp.ImmutableMatrix
    multipliers: sp.ImmutableMatrix
    a: sp.ImmutableMatrix
    f: sp.ImmutableMatrix
    residual: sp.ImmutableMatrix

    def coefficient(self, label: str) -> sp.Expr:
        """The thesis' coefficient by name: ``"a33"``, ``"f1"`` (1-based)."""
        if label.startswith("f"):
            return self.f[int(label[1:]) - 1]
        return self.a[int(label[1]) - 1, int(label[2]) - 1]


def eliminate_wheels(eqs: SymbolicEquations) -> EliminatedEquations:
    """Eliminate φ̈ (differentiated constraints) and λ (wheel spin equations), thesis §2.4.

    φ̈_i = −(A_i,b q̈_b + (Ȧq̇)_i) / A_i,φi and λ_i = (M_φφ,i φ̈_i + h_φi − τ_i) / A_i,φi are
    substituted into the x, y, ψ rows of ``M q̈ + h = Q + Aᵀλ``; the coefficients of
    ẍ, ÿ, ψ̈, ẋψ̇, ẏψ̇, ψ̇² are read off by differentiation.

    Examples
    --------
    >>> el = eliminate_wheels(derive_equations(symbolic_parameters=True))
    >>> el.coefficient("a36")                       # ERRATA D10: a36 = 0
    0
    """
    n, P = eqs.n_wheels, eqs.psi
    A, M, h = eqs.constraint_matrix, eqs.mass_matrix, eqs.velocity_terms
    qdd_b = sp.Matrix(eqs.accelerations[:3])
    phi_dd = [
        -(A[i, :3] * qdd_b)[0, 0] / A[i, 3 + i] - eqs.constraint_rate_terms[i] / A[i, 3 + i]
        for i in range(n)
    ]
    lam = [
        (M[3 + i, 3 + i] * phi_dd[i] + h[3 + i] - eqs.torques[i]) / A[i, 3 + i] for i in range(n)
    ]
    lhs, rhs = [], []
    for k in range(3):
        row = (M[k, :3] * qdd_b)[0, 0] + sum(M[k, 3 + i] * phi_dd[i] for i in range(n)) + h[k]
        row -= sum(A[i, k] * lam[i] for i in range(n))
        row = _canonical(row, P)
        tau_part = sum(row.diff(tau) * tau for tau in eqs.torques)
        lhs.append(_canonical(row - tau_part, P))
        rhs.append(_canonical(-tau_part, P))
    xd, yd, wd = eqs.rates[:3]
    a = sp.zeros(3, 6)
    residual = []
    for k, row in enumerate(lhs):
        a[k, 0], a[k, 1], a[k, 2] = (row.diff(v) for v in qdd_b)
        a[k, 3], a[k, 4], a[k, 5] = row.diff(xd, wd), row.diff(yd, wd), row.diff(wd, 2) / 2
        model = (a[k, :3] * qdd_b)[0, 0] + a[k, 3] * xd * wd + a[k, 4] * yd * wd
        residual.append(_canonical(row - model - a[k, 5] * wd**2, P))
    return EliminatedEquations(
        wheel_accelerations=_compact_matrix(sp.Matrix(phi_dd), P),
        multipliers=_compact_matrix(sp.Matrix(lam), P),
        a=_compact_matrix(a, P),
        f=_compact_matrix(sp.Matrix(rhs), P),
        residual=sp.ImmutableMatrix(residual),
    )


# -- the printer -----------------------------------------------------------------------------
def _display_numbers(expr: sp.Expr) -> sp.Expr:
    """Exact rationals with long denominators (values that came from floats) as decimals."""
    long = {
        r: sp.Float(r, _DISPLAY_DIGITS)
        for r in expr.atoms(sp.Rational)
        if r.q > _DISPLAY_DENOMINATOR
    }
    return expr.xreplace(long) if long else expr


class _Display:
    """Readable forms of the expressions of one :class:`SymbolicEquations`."""

    def __init__(self, eqs: SymbolicEquations) -> None:
        self.eqs = eqs
        self.psi = eqs.psi
        self.kinematic = set(eqs.coordinates[3:]) | set(eqs.rates) | set(eqs.accelerations)
        self.kinematic |= set(eqs.twist) | set(eqs.twist_rates) | set(eqs.torques)
        self.kinematic |= set(eqs.multipliers)
        self.masses = (_MG, _MW, _JG, _J22, _J33) if eqs.general_four_wheel else ()

    def _key(self, factor: sp.Expr) -> bool:
        """A factor that stays outside the collected coefficients."""
        return bool(factor.free_symbols & self.kinematic) or factor.has(self.psi)

    def _coefficient(self, c: sp.Expr) -> sp.Expr:
        if not self.eqs.general_four_wheel:
            return c
        collected = sp.collect(sp.expand(c), self.masses, func=self._factor_polynomial)
        factored = self._factor_polynomial(c)
        best = min((factored, collected), key=sp.count_ops)
        return best.subs({_L1 - _L2: _DL, _D1 - _D2: _DD})

    @staticmethod
    def _factor_polynomial(c: sp.Expr) -> sp.Expr:
        # Factor sums of products of lengths (2 m_w (l1 − l2)); leave sums of fractions alone.
        return sp.factor(c) if sp.denom(sp.together(c)) == 1 else c

    def expr(self, e: sp.Expr) -> sp.Expr:
        """Group terms by their kinematic and ψ factors, tidy each coefficient."""
        e = sp.expand(e)
        groups: dict[sp.Expr, sp.Expr] = {}
        for term in sp.Add.make_args(e):
            key, coeff = sp.S.One, sp.S.One
            for f in sp.Mul.make_args(term):
                if self._key(f):
                    key *= f
                else:
                    coeff *= f
            groups[key] = groups.get(key, sp.S.Zero) + coeff
        out = sp.Add(*(self._coefficient(c) * k for k, c in groups.items()))
        return _display_numbers(out)

    def latex(self, e, *, tidy: bool = True) -> str:
        if tidy:
            e = e.applyfunc(self.expr) if isinstance(e, sp.MatrixBase) else self.expr(e)
        return sp.latex(e, symbol_names=self.eqs.latex_names)

    def wheel_jacobian(self) -> sp.Matrix:
        """J_B with each entry over one denominator."""
        return self.eqs.wheel_jacobian.applyfunc(lambda e: _display_numbers(sp.together(e)))

    def reduced_mass(self) -> sp.Matrix:
        """M_r; for the general robot as rigid part + J_w33/R² Σ_i (R J_B,i)ᵀ (R J_B,i)."""
        eqs = self.eqs
        if not eqs.general_four_wheel:
            return eqs.reduced_mass.applyfunc(self.expr)
        n, J = eqs.n_wheels, eqs.wheel_jacobian
        spin = sp.diag(*[eqs.mass_matrix[3 + i, 3 + i] for i in range(n)])
        rigid = eqs.canonical(eqs.reduced_mass - J.T * spin * J)
        rows = [[sp.together(_RADIUS * J[i, k]) for k in range(3)] for i in range(n)]
        out = sp.zeros(3, 3)
        for a in range(3):
            for b in range(3):
                wheels = sp.Add(*(sp.together(r[a] * r[b]) for r in rows))
                out[a, b] = self.expr(rigid[a, b]) + _J33 / _RADIUS**2 * wheels
        return out


def format_equations(
    eqs: SymbolicEquations, *, style: Literal["markdown", "latex"] = "markdown"
) -> str:
    """The equations of motion of ``eqs`` as readable text.

    Sections: the coordinates and symbols; the kinetic energy T; the constraint
    equations A(q) q̇ = 0 (one per wheel); Lagrange's equations with multipliers, one
    per coordinate (the thesis' (1)–(7), corrected: ``ERRATA.md`` D1–D4); the reduced
    body-frame form M_r ν̇ + c(ν) = J_Bᵀ τ. For the general four-wheel robot the
    offsets Δl = l1 − l2 and Δd = d1 − d2 are shown where they appear.

    Parameters
    ----------
    eqs : SymbolicEquations
        From :func:`derive_equations`.
    style : {"markdown", "latex"}
        ``"markdown"``: headings and ``$$…$$`` display maths (with ``\\tag``);
        ``"latex"``: a LaTeX document body (``\\section*``, ``equation*``; needs amsmath).

    Returns
    -------
    str

    Raises
    ------
    ConfigError
        For an unknown style.

    Examples
    --------
    >>> text = format_equations(derive_equations(symbolic_parameters=True))
    >>> "Delta" in text and "Lagrange" in text
    True
    """
    if style not in ("markdown", "latex"):
        raise ConfigError(f"style must be 'markdown' or 'latex', got {style!r}")
    d = _Display(eqs)
    n = eqs.n_wheels
    blocks: list[tuple[str, str]] = []  # (kind, text), kind: title, heading, text, math

    def add(kind: str, text: str) -> None:
        blocks.append((kind, text))

    def equation(lhs: str, rhs: str, tag: str) -> None:
        add("math", rf"{lhs} = {rhs} \tag{{{tag}}}")

    name = _escape_latex(eqs.name) if style == "latex" else eqs.name
    add("title", f"Equations of motion: {name}")
    coordinates = rf"$q = (x, y, \psi, \varphi_1, \dots, \varphi_{{{n}}})$"
    add("text", f"Generalised coordinates {coordinates}: " + _INTRO)
    if eqs.general_four_wheel:
        add(
            "text",
            "Symbolic parameters: " + _parameter_list(eqs.parameters) + ". " + _GENERAL_LAYOUT,
        )
    add("heading", "Kinetic energy")
    add("math", "T = " + d.latex(eqs.kinetic_energy))
    add("heading", "Constraints")
    add("text", r"No slip along the roller axis of each wheel, $v_{Q_i} \cdot s_i = 0$:")
    for i, eq in enumerate(eqs.constraint_equations(), start=1):
        equation(d.latex(eq.lhs), "0", f"C{i}")
    add("heading", "Lagrange's equations with multipliers")
    add("text", _LAGRANGE)
    for k, eq in enumerate(eqs.lagrange_equations(), start=1):
        equation(d.latex(eq.lhs), d.latex(eq.rhs), str(k))
    add("heading", "Reduced body-frame form")
    add("text", _REDUCED)
    add("math", "J_B = " + d.latex(d.wheel_jacobian(), tidy=False))
    add("math", "M_r = " + d.latex(d.reduced_mass(), tidy=False))
    add("math", r"c(\nu) = " + d.latex(eqs.reduced_bias))
    equation(r"M_r \dot\nu + c(\nu)", r"J_B^T \tau = " + d.latex(eqs.reduced_forces), "R")
    if not eqs.general_four_wheel:
        add("text", "Written out:")
        for k, eq in enumerate(eqs.reduced_equations(), start=1):
            equation(d.latex(eq.lhs), d.latex(eq.rhs), f"R{k}")
    return _render(blocks, style)


def _escape_latex(text: str) -> str:
    """``text`` safe in LaTeX running text (a robot name such as ``my_robot``)."""
    special = {"\\": r"\textbackslash{}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}
    special.update({c: "\\" + c for c in "&%$#_{}"})
    return "".join(special.get(c, c) for c in text)


def _parameter_list(parameters: tuple[sp.Symbol, ...]) -> str:
    deltas = [p for p in parameters if p.name.startswith("delta_")]
    items = []
    for p in parameters:
        if p in deltas[1:]:
            continue
        if p in deltas:
            symbol = rf"$\delta_1, \dots, \delta_{{{len(deltas)}}}$"
            items.append(f"{symbol} {_PARAMETER_DOC['delta_i']}")
        else:
            items.append(f"${sp.latex(p)}$ {_PARAMETER_DOC[p.name]}")
    return "; ".join(items)


_INTRO = (
    "the position of the centre of mass G and the heading in the world frame, and the "
    "wheel angles. Body frame at G, x forward, y left, counter-clockwise positive. "
    r"$\tau_i$ is the torque on wheel i [N m], $\lambda_i$ the force of the ground on "
    "wheel i along its roller axis [N]. SI units throughout."
)
_GENERAL_LAYOUT = (
    "Wheels 1-4 at $(l_1, d_1)$, $(l_1, -d_2)$, $(-l_2, d_1)$, $(-l_2, -d_2)$ from G; "
    r"$\Delta_{l} = l_1 - l_2$, $\Delta_{d} = d_1 - d_2$."
)
_LAGRANGE = (
    r"$\frac{d}{dt}\frac{\partial T}{\partial \dot q_a} - \frac{\partial T}{\partial q_a}"
    r" = Q_a + \sum_i \lambda_i A_{ia}$, one per coordinate:"
)
_REDUCED = (
    r"With the body twist $\nu = (v_x, v_y, \omega)$ of G, "
    r"$\dot x = v_x \cos\psi - v_y \sin\psi$, $\dot y = v_x \sin\psi + v_y \cos\psi$, "
    r"$\dot\psi = \omega$ and $\dot\varphi = J_B \nu$, the constraints hold identically and "
    r"$M_r \dot\nu + c(\nu) = J_B^T \tau$:"
)


def _render(blocks: list[tuple[str, str]], style: str) -> str:
    out = []
    for kind, text in blocks:
        if style == "markdown":
            out.append(
                {
                    "title": f"# {text}",
                    "heading": f"## {text}",
                    "text": text,
                    "math": f"$$\n{text}\n$$",
                }[kind]
            )
        else:
            out.append(
                {
                    "title": f"\\section*{{{text}}}",
                    "heading": f"\\subsection*{{{text}}}",
                    "text": text,
                    "math": f"\\begin{{equation*}}\n{text}\n\\end{{equation*}}",
                }[kind]
            )
    return "\n\n".join(out) + "\n"
