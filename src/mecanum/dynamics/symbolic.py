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

The pieces (symbols, exact numbers, wheels, the trigonometric simplification) live in
:mod:`mecanum.dynamics.symbolic_terms`, the printer in :mod:`mecanum.dynamics.symbolic_printing`
(:func:`format_equations` stays importable here). This module imports sympy at the top;
:mod:`mecanum.dynamics` does not import it, so only the code that needs symbolic equations
pays for sympy.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.physics.vector import dynamicsymbols

from mecanum.dynamics.symbolic_printing import _Display as _Display  # the tests import it here
from mecanum.dynamics.symbolic_printing import format_equations
from mecanum.dynamics.symbolic_terms import (
    _D1,
    _D2,
    _DELTAS,
    _J22,
    _J33,
    _JG,
    _L1,
    _L2,
    _MG,
    _MW,
    _RADIUS,
    _check_four_wheel_layout,
    _exact,
    _general_wheels,
    _numeric_wheels,
    _reduce_pythagoras,
    _split_angle,
    _symbols,
    _Wheel,
)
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
