"""Evaluation: an expression tree compiled to a linear register program run on numpy arrays.

The program frees each register after its last use, so memory stays bounded by the width
of the tree, not its size.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mecanum._expression.nodes import (
    _BINARY,
    _FUNCTIONS,
    _Bin,
    _Call,
    _children,
    _Const,
    _Neg,
    _Node,
    _postorder,
    _Var,
)

_CONST, _VAR, _OP = 0, 1, 2
_Program = tuple[tuple[int, Any, tuple[int, ...], tuple[int, ...]], ...]


def _compile_program(root: _Node) -> _Program:
    """Linear program: (kind, constant or kernel, argument registers, registers to free)."""
    order = _postorder(root)
    index = {id(node): i for i, node in enumerate(order)}
    last_use = list(range(len(order)))
    for i, node in enumerate(order):
        for arg in _children(node):
            last_use[index[id(arg)]] = i
    program = []
    for i, node in enumerate(order):
        args = tuple(index[id(arg)] for arg in _children(node))
        free = tuple(j for j in set(args) if last_use[j] == i)
        if isinstance(node, _Const):
            program.append((_CONST, np.float64(node.value), args, free))
        elif isinstance(node, _Var):
            program.append((_VAR, None, args, free))
        elif isinstance(node, _Neg):
            program.append((_OP, np.negative, args, free))
        elif isinstance(node, _Bin):
            program.append((_OP, _BINARY[node.op], args, free))
        else:
            assert isinstance(node, _Call)
            program.append((_OP, _FUNCTIONS[node.func][1], args, free))
    return tuple(program)


def _run(program: _Program, t: np.ndarray) -> Any:
    registers: list[Any] = [None] * len(program)
    for i, (kind, payload, args, free) in enumerate(program):
        if kind == _CONST:
            registers[i] = payload
        elif kind == _VAR:
            registers[i] = t
        else:
            registers[i] = payload(*(registers[j] for j in args))
        for j in free:  # keep memory bounded by the width of the tree, not its size
            registers[j] = None
    return registers[-1]


def _format_time(value: float) -> str:
    s = repr(float(value))
    return s[:-2] if s.endswith(".0") else s
