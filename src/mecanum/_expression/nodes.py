"""The expression tree: immutable nodes, the whitelist of functions and constants, the walks.

Nodes are immutable and compared by identity (eq=False): trees built by the
differentiation share subtrees, and every walk over a tree is iterative and
memoised by node, so evaluation cost is proportional to the number of distinct
nodes, and no walk can hit Python's recursion limit whatever the depth.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

# canonical name -> (number of arguments, numpy implementation)
_FUNCTIONS: dict[str, tuple[int, Callable[..., Any]]] = {
    "sin": (1, np.sin),
    "cos": (1, np.cos),
    "tan": (1, np.tan),
    "asin": (1, np.arcsin),
    "acos": (1, np.arccos),
    "atan": (1, np.arctan),
    "atan2": (2, np.arctan2),
    "sinh": (1, np.sinh),
    "cosh": (1, np.cosh),
    "tanh": (1, np.tanh),
    "exp": (1, np.exp),
    "log": (1, np.log),
    "log10": (1, np.log10),
    "sqrt": (1, np.sqrt),
    "abs": (1, np.abs),
    "sign": (1, np.sign),
}
_ALIASES = {"arcsin": "asin", "arccos": "acos", "arctan": "atan"}

#: Names of the functions an expression may call (aliases included).
FUNCTIONS: tuple[str, ...] = (*_FUNCTIONS, *_ALIASES)

_CONSTANTS = {"pi": math.pi, "e": math.e, "tau": math.tau}

_BINARY: dict[str, Callable[[Any, Any], Any]] = {
    "+": np.add,
    "-": np.subtract,
    "*": np.multiply,
    "/": np.divide,
    "**": np.power,
}


class _Node:
    __slots__ = ()


@dataclass(frozen=True, slots=True, eq=False)
class _Const(_Node):
    value: float


@dataclass(frozen=True, slots=True, eq=False)
class _Var(_Node):
    pass


@dataclass(frozen=True, slots=True, eq=False)
class _Neg(_Node):
    operand: _Node


@dataclass(frozen=True, slots=True, eq=False)
class _Bin(_Node):
    op: str
    left: _Node
    right: _Node


@dataclass(frozen=True, slots=True, eq=False)
class _Call(_Node):
    func: str
    args: tuple[_Node, ...]


_T = _Var()
_ZERO = _Const(0.0)
_ONE = _Const(1.0)
_TWO = _Const(2.0)
_LN10 = math.log(10.0)


def _children(node: _Node) -> tuple[_Node, ...]:
    if isinstance(node, _Bin):
        return (node.left, node.right)
    if isinstance(node, _Neg):
        return (node.operand,)
    if isinstance(node, _Call):
        return node.args
    return ()


def _postorder(root: _Node) -> list[_Node]:
    """Distinct nodes of the DAG under ``root``, every node after its children."""
    order: list[_Node] = []
    seen: set[int] = set()
    stack: list[tuple[_Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        if done:
            order.append(node)
            continue
        if id(node) in seen:
            continue
        seen.add(id(node))
        stack.append((node, True))
        stack.extend((child, False) for child in reversed(_children(node)) if id(child) not in seen)
    return order


def _is_const(node: _Node, value: float | None = None) -> bool:
    return isinstance(node, _Const) and (value is None or node.value == value)


def _scalar(fn: Callable[..., Any], *values: float) -> float:
    """``fn`` applied to float64 scalars, with the same kernels as array evaluation."""
    with np.errstate(all="ignore"):
        return float(fn(*(np.float64(v) for v in values)))


def _kernel(op: str) -> Callable[..., Any]:
    return _BINARY[op] if op in _BINARY else _FUNCTIONS[op][1]
