"""The printer of symbolically derived equations of motion: Markdown and LaTeX.

``mecanum equations --robot R`` (:func:`format_equations`): the wheel Jacobian, the
reduced mass matrix and the equations of :class:`~mecanum.dynamics.symbolic.SymbolicEquations`
in readable form — masses collected, long rationals as decimals. Imports sympy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import sympy as sp

from mecanum.dynamics.symbolic_terms import (
    _D1,
    _D2,
    _DD,
    _DL,
    _J22,
    _J33,
    _JG,
    _L1,
    _L2,
    _MG,
    _MW,
    _PARAMETER_DOC,
    _RADIUS,
)
from mecanum.errors import ConfigError

if TYPE_CHECKING:
    from mecanum.dynamics.symbolic import SymbolicEquations

__all__ = ["format_equations"]

#: Exact rationals with a denominator above this are shown as decimals in the printer.
_DISPLAY_DENOMINATOR = 10**4
#: Significant digits of decimals in the printer.
_DISPLAY_DIGITS = 6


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
    >>> from mecanum.dynamics.symbolic import derive_equations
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
