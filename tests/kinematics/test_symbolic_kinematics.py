"""An independent sympy derivation of the kinematic matrix from the one-wheel constraint.

From first principles (thesis §2.1, ``docs/theory/kinematics.md`` (K1)–(K5)): the wheel
centre O_i = G + R(ψ) r_i is written in time-dependent x(t), y(t), ψ(t) and differentiated;
the contact point Q_i, a distance R below O_i, moves with v_Q = v_O + ω × (−R e_z), where
ω = φ̇ e2 + ψ̇ e_z (e2 the axle, in world components); the roller cannot slip along its axis
s_i = sin δ_i e1 − cos δ_i e2, so v_Q · s_i = 0. Solving that for φ̇_i and reading off the
coefficients of (ẋ, ẏ, ψ̇) gives row i of the world-frame Jacobian J_W(ψ).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from mecanum.geometry import kiwi, mecanum_robot
from mecanum.kinematics import KinematicModel

#: J_W entries are O(1/R) ≈ 30–100; evaluating the lambdified rows and our product costs a
#: few ulps each: 1e-13 relative is ~500 ulps of margin and far below any modelling error.
NUMERIC = dict(rtol=1e-13, atol=1e-13)

t = sp.Symbol("t", real=True)
x, y, psi = (sp.Function(n, real=True)(t) for n in ("x", "y", "psi"))
xd, yd, psid, phid = sp.symbols("xdot ydot psidot phidot", real=True)
Psi = sp.Symbol("Psi", real=True)


@functools.cache
def derived_row(px, py, radius, delta, heading=0):
    """Row of J_W for a wheel at body position (px, py), as a sympy expression in Psi.

    All arguments are sympy expressions (symbols or exact numbers).
    """
    ez = sp.Matrix([0, 0, 1])
    o = sp.Matrix(
        [
            x + sp.cos(psi) * px - sp.sin(psi) * py,
            y + sp.sin(psi) * px + sp.cos(psi) * py,
            0,
        ]
    )
    v_o = o.diff(t)
    e1 = sp.Matrix([sp.cos(psi + heading), sp.sin(psi + heading), 0])
    e2 = sp.Matrix([-sp.sin(psi + heading), sp.cos(psi + heading), 0])
    omega = phid * e2 + psi.diff(t) * ez
    v_q = v_o + omega.cross(-radius * ez)
    s = sp.sin(delta) * e1 - sp.cos(delta) * e2
    constraint = v_q.dot(s)
    constraint = constraint.subs({x.diff(t): xd, y.diff(t): yd, psi.diff(t): psid}).subs(psi, Psi)
    # The constraint is a φ̇ + b = 0, b linear in the velocities, a = −R sin δ free of them.
    a = sp.trigsimp(sp.diff(constraint, phid))  # −R sin δ (cos² + sin²) → −R sin δ
    b = sp.expand(constraint.subs(phid, 0))
    velocities = (xd, yd, psid)
    assert all(sp.diff(a, v) == 0 for v in (*velocities, phid))
    assert sp.simplify(a + radius * sp.sin(delta)) == 0  # the roller term of (K1)
    assert sp.expand(b - sum(sp.diff(b, v) * v for v in velocities)) == 0
    coeffs = [-sp.diff(b, v) / a for v in velocities]
    return tuple(coeffs)


def vanishes(expr) -> bool:
    """expr ≡ 0: expanding the trig sums settles most cases, simplify the rest."""
    return sp.expand(sp.expand_trig(sp.together(expr))) == 0 or sp.simplify(expr) == 0


def ours_world_jacobian(model: KinematicModel, heading: float) -> np.ndarray:
    """J_W(ψ) of our model: columns are the rates of unit world velocities."""
    return model.inverse_world(np.eye(3), np.full(3, heading)).T


def lambdified(rows):
    return sp.lambdify(Psi, sp.Matrix(rows), "numpy")


PSIS = [0.0, 0.4, -1.3, math.pi / 2, 2.9, -math.pi]

# The asymmetric layout: l1 = 0.12, l2 = 0.08, d1 = 0.06, d2 = 0.045, R = 0.03 m.
L1, L2, D1, D2, R_ASYM = (sp.Rational(n, 1000) for n in (120, 80, 60, 45, 30))
DELTA_ASYM = (30, -40, -35, 50)


def test_asymmetric_layout_matches_the_derivation():
    positions = [(L1, D1), (L1, -D2), (-L2, D1), (-L2, -D2)]
    rows = [
        derived_row(px, py, R_ASYM, sp.rad(sp.Integer(d)))
        for (px, py), d in zip(positions, DELTA_ASYM, strict=True)
    ]
    f = lambdified(rows)
    model = KinematicModel(
        mecanum_robot(
            l1=0.12, l2=0.08, d1=0.06, d2=0.045, radius=0.03, roller_angles_deg=DELTA_ASYM
        )
    )
    for p in PSIS:
        assert_allclose(ours_world_jacobian(model, p), np.array(f(p), dtype=float), **NUMERIC)


def test_kiwi_nonzero_headings_match_the_derivation():
    # kiwi: omni wheels (δ = 90°) at 60°, −60°, 180° on a 0.15 m circle, heading α + 90°.
    rho, radius = sp.Rational(15, 100), sp.Rational(3, 100)
    rows = []
    for alpha in (60, -60, 180):
        a = sp.rad(sp.Integer(alpha))
        rows.append(derived_row(rho * sp.cos(a), rho * sp.sin(a), radius, sp.pi / 2, a + sp.pi / 2))
    f = lambdified(rows)
    model = KinematicModel(kiwi())
    for p in PSIS:
        assert_allclose(ours_world_jacobian(model, p), np.array(f(p), dtype=float), **NUMERIC)


def test_general_wheel_row_symbolically():
    # Any wheel: position (p_x, p_y), heading h, roller angle δ. With θ = h + δ the derived
    # row is [sin(ψ+θ), −cos(ψ+θ), −p_x cos θ − p_y sin θ] / (R sin δ): the docstring formula
    # of wheel_jacobian, rotated into the world frame. h and δ do not enter only as a sum:
    # the sin δ of the scale stays, which is what the kiwi check above exercises.
    h, d = sp.symbols("h delta", real=True)
    px, py, radius = sp.symbols("p_x p_y R", positive=True)
    row = derived_row(px, py, radius, d, h)
    th = h + d
    expected = (
        sp.sin(Psi + th) / (radius * sp.sin(d)),
        -sp.cos(Psi + th) / (radius * sp.sin(d)),
        (-px * sp.cos(th) - py * sp.sin(th)) / (radius * sp.sin(d)),
    )
    for got, want in zip(row, expected, strict=True):
        assert vanishes(got - want)


# -- the thesis' printed matrix (thesis §2.2), symbolically ------------------------------------
l1, l2, d1, d2, R = sp.symbols("l1 l2 d1 d2 R", positive=True)
deltas = sp.symbols("delta1:5", real=True)


def printed_rows():
    """Thesis §2.2: rows [sin(ψ+δ_i), −cos(ψ+δ_i), c_i] / (R sin δ_i)."""
    c = (
        -l1 * sp.cos(deltas[0]) - d1 * sp.sin(deltas[0]),
        -l1 * sp.cos(deltas[1]) + d2 * sp.sin(deltas[1]),
        l2 * sp.cos(deltas[2]) - d1 * sp.sin(deltas[2]),
        l2 * sp.cos(deltas[3]) + d2 * sp.sin(deltas[3]),
    )
    return [
        (
            sp.sin(Psi + deltas[i]) / (R * sp.sin(deltas[i])),
            -sp.cos(Psi + deltas[i]) / (R * sp.sin(deltas[i])),
            c[i] / (R * sp.sin(deltas[i])),
        )
        for i in range(4)
    ]


def general_rows():
    positions = [(l1, d1), (l1, -d2), (-l2, d1), (-l2, -d2)]
    return [derived_row(px, py, R, deltas[i]) for i, (px, py) in enumerate(positions)]


@pytest.mark.parametrize("wheel", range(4))
def test_derivation_equals_the_printed_matrix_symbolically(wheel):
    for derived, printed in zip(general_rows()[wheel], printed_rows()[wheel], strict=True):
        assert vanishes(derived - printed)


def test_thesis_robot_rows_symbolically():
    # thesis robot: δ = (45, −45, −45, 45)°, l1 = l2 = l, d1 = d2 = d (values kept symbolic)
    l, d = sp.symbols("l d", positive=True)
    thesis = {
        deltas[0]: sp.pi / 4,
        deltas[1]: -sp.pi / 4,
        deltas[2]: -sp.pi / 4,
        deltas[3]: sp.pi / 4,
        l1: l,
        l2: l,
        d1: d,
        d2: d,
    }
    derived = [[sp.simplify(e.subs(thesis)) for e in row] for row in general_rows()]
    printed = [[e.subs(thesis) for e in row] for row in printed_rows()]
    for dr, pr in zip(derived, printed, strict=True):
        for a, b in zip(dr, pr, strict=True):
            assert vanishes(a - b)
    # and, at ψ = 0, the hand values: R φ̇ = vx ∓ vy ∓ (l + d) ω
    at0 = sp.Matrix(derived).subs(Psi, 0) * R
    expected = sp.Matrix([[1, -1, -(l + d)], [1, 1, l + d], [1, 1, -(l + d)], [1, -1, l + d]])
    assert sp.simplify(at0 - expected) == sp.zeros(4, 3)


def test_printed_matrix_matches_our_model_numerically():
    # The printed general matrix, at the asymmetric values, against our model: the thesis
    # is right here (ERRATA K2), so this is a third, independent agreement.
    values = {l1: 0.12, l2: 0.08, d1: 0.06, d2: 0.045, R: 0.03}
    values.update({dl: math.radians(v) for dl, v in zip(deltas, DELTA_ASYM, strict=True)})
    f = lambdified([[e.subs(values) for e in row] for row in printed_rows()])
    model = KinematicModel(
        mecanum_robot(
            l1=0.12, l2=0.08, d1=0.06, d2=0.045, radius=0.03, roller_angles_deg=DELTA_ASYM
        )
    )
    for p in PSIS:
        assert_allclose(ours_world_jacobian(model, p), np.array(f(p), dtype=float), **NUMERIC)
