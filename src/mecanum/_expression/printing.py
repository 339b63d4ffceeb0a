"""The printed forms of an expression tree: Python-syntax text, and the sympy expression.

The text parses back to the same tree (constants folded, numbers with full precision);
sympy is imported only by :func:`to_sympy`.
"""

from __future__ import annotations

import math
from typing import Any

from mecanum._expression.nodes import _CONSTANTS, _Bin, _Call, _Const, _Neg, _Node, _postorder, _Var

_PRECEDENCE = {"+": 1, "-": 1, "*": 2, "/": 2, "**": 4}
_UNARY = 3
_ATOM = 5


def _format_number(value: float) -> str:
    for cname, cvalue in _CONSTANTS.items():
        if value == cvalue:
            return cname
        if value == -cvalue:
            return "-" + cname
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def _precedence(node: _Node) -> int:
    if isinstance(node, _Const):
        return _UNARY if math.copysign(1.0, node.value) < 0 else _ATOM
    if isinstance(node, _Neg):
        return _UNARY
    if isinstance(node, _Bin):
        return _PRECEDENCE[node.op]
    return _ATOM


def _to_text(root: _Node) -> str:
    text: dict[int, str] = {}

    def wrap(child: _Node, parens: bool) -> str:
        return f"({text[id(child)]})" if parens else text[id(child)]

    for node in _postorder(root):
        if isinstance(node, _Const):
            s = _format_number(node.value)
        elif isinstance(node, _Var):
            s = "t"
        elif isinstance(node, _Neg):
            s = "-" + wrap(node.operand, _precedence(node.operand) < _UNARY)
        elif isinstance(node, _Bin):
            p = _PRECEDENCE[node.op]
            lp, rp = _precedence(node.left), _precedence(node.right)
            if node.op == "**":
                left = wrap(node.left, lp <= p)
                right = wrap(node.right, rp < p)
                s = f"{left}**{right}"
            else:
                left = wrap(node.left, lp < p)
                right = wrap(node.right, rp <= p)
                sep = f" {node.op} " if p == 1 else node.op
                s = f"{left}{sep}{right}"
        else:
            assert isinstance(node, _Call)
            s = f"{node.func}({', '.join(text[id(arg)] for arg in node.args)})"
        text[id(node)] = s
    return text[id(root)]


def _shorten(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def to_sympy(root: _Node) -> Any:
    """The sympy expression of the tree under ``root``, in the real symbol ``t``.

    See :meth:`mecanum.expressions.Expression.to_sympy`.
    """
    import sympy

    t = sympy.Symbol("t", real=True)
    functions = {
        "sin": sympy.sin,
        "cos": sympy.cos,
        "tan": sympy.tan,
        "asin": sympy.asin,
        "acos": sympy.acos,
        "atan": sympy.atan,
        "atan2": sympy.atan2,
        "sinh": sympy.sinh,
        "cosh": sympy.cosh,
        "tanh": sympy.tanh,
        "exp": sympy.exp,
        "log": sympy.log,
        "log10": lambda u: sympy.log(u, 10),
        "sqrt": sympy.sqrt,
        "abs": sympy.Abs,
        "sign": sympy.sign,
    }
    named = {math.pi: sympy.pi, math.e: sympy.E, math.tau: 2 * sympy.pi}
    value: dict[int, Any] = {}
    for node in _postorder(root):
        if isinstance(node, _Const):
            v = node.value
            if abs(v) in named:
                out = named[abs(v)] if v > 0 else -named[abs(v)]
            elif v.is_integer():
                out = sympy.Integer(int(v))
            else:
                out = sympy.Float(v)
        elif isinstance(node, _Var):
            out = t
        elif isinstance(node, _Neg):
            out = -value[id(node.operand)]
        elif isinstance(node, _Bin):
            a, b = value[id(node.left)], value[id(node.right)]
            if node.op == "+":
                out = a + b
            elif node.op == "-":
                out = a - b
            elif node.op == "*":
                out = a * b
            elif node.op == "/":
                out = a / b
            else:
                out = a**b
        else:
            assert isinstance(node, _Call)
            out = functions[node.func](*(value[id(arg)] for arg in node.args))
        value[id(node)] = out
    return value[id(root)]
