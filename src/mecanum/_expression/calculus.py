"""Exact differentiation of an expression tree, with the simplifying constructors it builds with.

A constant result that is not finite is not folded: the node is kept, and evaluating it
reports the non-finite value with the time where it happened.
"""

from __future__ import annotations

import math

from mecanum._expression.nodes import (
    _LN10,
    _ONE,
    _TWO,
    _ZERO,
    _Bin,
    _Call,
    _children,
    _Const,
    _is_const,
    _kernel,
    _Neg,
    _Node,
    _postorder,
    _scalar,
    _Var,
)


def _fold(op: str, *values: float) -> _Const | None:
    value = _scalar(_kernel(op), *values)
    return _Const(value) if math.isfinite(value) else None


def _neg(a: _Node) -> _Node:
    if isinstance(a, _Const):
        return _Const(-a.value)
    if isinstance(a, _Neg):
        return a.operand
    if isinstance(a, _Bin) and a.op == "*" and isinstance(a.left, _Const):
        return _mul(_Const(-a.left.value), a.right)
    if isinstance(a, _Bin) and a.op == "/" and isinstance(a.left, _Const):
        return _div(_Const(-a.left.value), a.right)
    return _Neg(a)


def _negative_coefficient(node: _Node) -> bool:
    """Whether ``node`` prints with a leading minus sign (-c, -c*x, -c/x)."""
    if isinstance(node, _Const):
        return node.value < 0
    if isinstance(node, _Neg):
        return True
    return (
        isinstance(node, _Bin)
        and node.op in ("*", "/")
        and isinstance(node.left, _Const)
        and node.left.value < 0
    )


def _add(a: _Node, b: _Node) -> _Node:
    if isinstance(a, _Const) and isinstance(b, _Const):
        folded = _fold("+", a.value, b.value)
        if folded is not None:
            return folded
    if _is_const(a, 0.0):
        return b
    if _is_const(b, 0.0):
        return a
    if _negative_coefficient(b):  # a + -x -> a - x
        return _sub(a, _neg(b))
    if isinstance(a, _Neg):  # -x + b -> b - x
        return _sub(b, a.operand)
    return _Bin("+", a, b)


def _sub(a: _Node, b: _Node) -> _Node:
    if isinstance(a, _Const) and isinstance(b, _Const):
        folded = _fold("-", a.value, b.value)
        if folded is not None:
            return folded
    if _is_const(b, 0.0):
        return a
    if _is_const(a, 0.0):
        return _neg(b)
    if _negative_coefficient(b):  # a - -x -> a + x
        return _add(a, _neg(b))
    return _Bin("-", a, b)


def _mul(a: _Node, b: _Node) -> _Node:
    if isinstance(a, _Const) and isinstance(b, _Const):
        folded = _fold("*", a.value, b.value)
        if folded is not None:
            return folded
    if isinstance(b, _Const) and not isinstance(a, _Const):
        a, b = b, a  # constant coefficient first: 2*x
    if isinstance(a, _Const):
        c = a.value
        if c == 0.0:
            return _ZERO
        if c == 1.0:
            return b
        if c == -1.0:
            return _neg(b)
        if isinstance(b, _Neg):
            return _mul(_Const(-c), b.operand)
        if isinstance(b, _Bin) and b.op in ("*", "/") and isinstance(b.left, _Const):
            folded = _fold("*", c, b.left.value)
            if folded is not None:
                return _mul(folded, b.right) if b.op == "*" else _div(folded, b.right)
        return _Bin("*", a, b)
    if isinstance(a, _Neg):
        return _neg(_mul(a.operand, b))
    if isinstance(b, _Neg):
        return _neg(_mul(a, b.operand))
    if isinstance(b, _Bin) and b.op == "*" and isinstance(b.left, _Const):
        return _mul(b.left, _mul(a, b.right))
    if isinstance(a, _Bin) and a.op == "*" and isinstance(a.left, _Const):
        return _mul(a.left, _mul(a.right, b))
    return _Bin("*", a, b)


def _div(a: _Node, b: _Node) -> _Node:
    if isinstance(a, _Const) and isinstance(b, _Const):
        folded = _fold("/", a.value, b.value)
        if folded is not None:
            return folded
    if _is_const(a, 0.0) and not _is_const(b, 0.0):
        return _ZERO
    if _is_const(b, 1.0):
        return a
    if _is_const(b, -1.0):
        return _neg(a)
    if isinstance(a, _Neg):
        return _neg(_div(a.operand, b))
    if isinstance(a, _Bin) and a.op == "*" and isinstance(a.left, _Const):
        return _mul(a.left, _div(a.right, b))
    return _Bin("/", a, b)


def _pow(a: _Node, b: _Node) -> _Node:
    if isinstance(a, _Const) and isinstance(b, _Const):
        folded = _fold("**", a.value, b.value)
        if folded is not None:
            return folded
    if _is_const(b, 0.0) or _is_const(a, 1.0):
        return _ONE
    if _is_const(b, 1.0):
        return a
    return _Bin("**", a, b)


def _call(func: str, *args: _Node) -> _Node:
    if all(isinstance(arg, _Const) for arg in args):
        folded = _fold(func, *(arg.value for arg in args))  # type: ignore[attr-defined]
        if folded is not None:
            return folded
    return _Call(func, args)


def _derivative_of(node: _Node, args: tuple[_Node, ...], d: tuple[_Node, ...]) -> _Node:
    """d(node)/dt from the node's children ``args`` and their derivatives ``d``."""
    if isinstance(node, _Const):
        return _ZERO
    if isinstance(node, _Var):
        return _ONE
    if isinstance(node, _Neg):
        return _neg(d[0])
    if isinstance(node, _Bin):
        (a, b), (da, db) = args, d
        if node.op == "+":
            return _add(da, db)
        if node.op == "-":
            return _sub(da, db)
        if node.op == "*":
            return _add(_mul(da, b), _mul(a, db))
        if node.op == "/":
            if _is_const(db, 0.0):
                return _div(da, b)
            return _div(_sub(_mul(da, b), _mul(a, db)), _pow(b, _TWO))
        # a**b
        if _is_const(db, 0.0):  # constant exponent: b * a**(b-1) * a'
            return _mul(_mul(b, _pow(a, _sub(b, _ONE))), da)
        if _is_const(da, 0.0):  # constant base: a**b * log(a) * b'
            return _mul(_mul(node, _call("log", a)), db)
        # general: a**b * (b' log(a) + b a'/a)
        return _mul(node, _add(_mul(db, _call("log", a)), _div(_mul(b, da), a)))
    assert isinstance(node, _Call)
    f = node.func
    if f == "atan2":  # atan2(y, x)' = (x y' - y x') / (x**2 + y**2)
        (y, x), (dy, dx) = args, d
        return _div(_sub(_mul(x, dy), _mul(y, dx)), _add(_pow(x, _TWO), _pow(y, _TWO)))
    u, du = args[0], d[0]
    if _is_const(du, 0.0) or f == "sign":
        return _ZERO
    if f == "sin":
        outer = _call("cos", u)
    elif f == "cos":
        outer = _neg(_call("sin", u))
    elif f == "tan":
        outer = _add(_ONE, _pow(node, _TWO))
    elif f == "asin":
        return _div(du, _call("sqrt", _sub(_ONE, _pow(u, _TWO))))
    elif f == "acos":
        return _neg(_div(du, _call("sqrt", _sub(_ONE, _pow(u, _TWO)))))
    elif f == "atan":
        return _div(du, _add(_ONE, _pow(u, _TWO)))
    elif f == "sinh":
        outer = _call("cosh", u)
    elif f == "cosh":
        outer = _call("sinh", u)
    elif f == "tanh":
        outer = _sub(_ONE, _pow(node, _TWO))
    elif f == "exp":
        outer = node
    elif f == "log":
        return _div(du, u)
    elif f == "log10":
        return _div(du, _mul(_Const(_LN10), u))
    elif f == "sqrt":
        return _div(du, _mul(_TWO, node))
    elif f == "abs":
        outer = _call("sign", u)
    else:  # pragma: no cover - every whitelisted function has a rule above
        raise AssertionError(f"no derivative rule for {f}")
    return _mul(outer, du)


def _differentiate(root: _Node) -> _Node:
    derivative: dict[int, _Node] = {}
    for node in _postorder(root):
        args = _children(node)
        derivative[id(node)] = _derivative_of(
            node, args, tuple(derivative[id(arg)] for arg in args)
        )
    return derivative[id(root)]
