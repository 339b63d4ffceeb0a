"""The safe parser: text → syntax tree (:func:`ast.parse`, which runs nothing) → checked nodes.

The tree is checked against a strict whitelist and converted into the immutable nodes of
:mod:`mecanum._expression.nodes`; the size of the text, the number of syntax nodes and
the nesting depth are bounded, and constant subexpressions are folded in float64
arithmetic (never with Python's unbounded integers).
"""

from __future__ import annotations

import ast
import functools
import math
import sys
import warnings

from mecanum._expression.nodes import (
    _ALIASES,
    _CONSTANTS,
    _FUNCTIONS,
    _T,
    FUNCTIONS,
    _Bin,
    _Call,
    _Const,
    _kernel,
    _Neg,
    _Node,
    _scalar,
)
from mecanum._expression.printing import _shorten
from mecanum.errors import ExpressionError

#: Longest text :func:`parse_expression` accepts [characters].
MAX_LENGTH = 10_000
#: Deepest nesting of the syntax tree :func:`parse_expression` accepts.
MAX_DEPTH = 64
#: Largest number of syntax nodes (numbers, names, operations, calls) accepted.
MAX_NODES = 5_000

_AST_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_AST_REFUSED_OPERATORS = {
    ast.FloorDiv: "//",
    ast.Mod: "%",
    ast.MatMult: "@",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.BitOr: "|",
    ast.BitAnd: "&",
    ast.Invert: "~",
    ast.Not: "not",
}
_REFUSED_SYNTAX = {
    ast.Attribute: "attribute access",
    ast.Subscript: "subscript",
    ast.Slice: "slice",
    ast.Lambda: "lambda",
    ast.ListComp: "comprehension",
    ast.SetComp: "comprehension",
    ast.DictComp: "comprehension",
    ast.GeneratorExp: "comprehension",
    ast.Compare: "comparison",
    ast.BoolOp: "boolean operator",
    ast.IfExp: "conditional expression",
    ast.JoinedStr: "string",
    ast.FormattedValue: "string",
    ast.List: "list",
    ast.Tuple: "tuple",
    ast.Set: "set",
    ast.Dict: "dict",
    ast.NamedExpr: "assignment expression",
    ast.Starred: "starred expression",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
}

_ALLOWED_NAMES = "t, pi, e, tau and the functions " + ", ".join(FUNCTIONS)
_ALLOWED_OPERATORS = "+ - * / ** and unary - +"
_ALLOWED_ALL = (
    "numbers, t, pi, e, tau, the operators + - * / ** (unary - +) and calls of "
    + ", ".join(FUNCTIONS)
    + " with positional arguments"
)


class _Parser:
    """Converts a checked :mod:`ast` tree into expression nodes."""

    def __init__(self, text: str, source: str, name: str) -> None:
        self.text = text
        self.source = source
        self.name = name

    def error(self, problem: str, allowed: str = _ALLOWED_ALL) -> ExpressionError:
        return ExpressionError(
            f"{self.name}: {problem} in {_shorten(self.text)!r}; allowed: {allowed}"
        )

    def segment(self, node: ast.AST) -> str:
        piece = ast.get_source_segment(self.source, node)
        return _shorten(piece, 60) if piece else type(node).__name__

    def fold_error(self, node: ast.AST, op: str, values: tuple[float, ...], value: float) -> None:
        piece = self.segment(node)
        if (op == "/" and values[1] == 0) or (op == "**" and values[0] == 0 and values[1] < 0):
            problem = f"division by zero in constant {piece!r}"
        elif math.isnan(value):
            problem = f"constant {piece!r} is not a real number"
        elif op in ("log", "log10") and values[0] == 0:
            problem = f"constant {piece!r} is -inf (logarithm of 0)"
        else:
            problem = f"value too large: constant {piece!r} overflows float64"
        raise self.error(problem, "finite real constants")

    def folded(self, node: ast.AST, op: str, args: tuple[_Node, ...]) -> _Node:
        """Fold a node whose arguments are all constants; refuse non-finite values."""
        values = tuple(arg.value for arg in args)  # type: ignore[attr-defined]
        value = _scalar(_kernel(op), *values)
        if not math.isfinite(value):
            self.fold_error(node, op, values, value)
        return _Const(value)

    def convert(self, node: ast.AST, depth: int) -> _Node:
        if depth > MAX_DEPTH:
            raise self.error(
                f"nesting deeper than {MAX_DEPTH} levels at {self.segment(node)!r}",
                f"at most {MAX_DEPTH} levels of nesting",
            )
        if isinstance(node, ast.Constant):
            return self.constant(node)
        if isinstance(node, ast.Name):
            return self.name_node(node)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.USub):
                operand = self.convert(node.operand, depth + 1)
                if isinstance(operand, _Const):
                    return _Const(-operand.value)
                return _Neg(operand)
            if isinstance(node.op, ast.UAdd):
                return self.convert(node.operand, depth + 1)
            symbol = _AST_REFUSED_OPERATORS.get(type(node.op), type(node.op).__name__)
            raise self.error(f"operator {symbol!r} is not allowed", _ALLOWED_OPERATORS)
        if isinstance(node, ast.BinOp):
            op = _AST_BINARY.get(type(node.op))
            if op is None:
                if isinstance(node.op, ast.BitXor):
                    raise self.error(
                        "operator '^' is not allowed (use ** for powers)", _ALLOWED_OPERATORS
                    )
                symbol = _AST_REFUSED_OPERATORS.get(type(node.op), type(node.op).__name__)
                raise self.error(f"operator {symbol!r} is not allowed", _ALLOWED_OPERATORS)
            left = self.convert(node.left, depth + 1)
            right = self.convert(node.right, depth + 1)
            if isinstance(left, _Const) and isinstance(right, _Const):
                return self.folded(node, op, (left, right))
            return _Bin(op, left, right)
        if isinstance(node, ast.Call):
            return self.call(node, depth)
        kind = _REFUSED_SYNTAX.get(type(node), f"syntax {type(node).__name__}")
        raise self.error(f"{kind} {self.segment(node)!r} is not allowed")

    def constant(self, node: ast.Constant) -> _Node:
        value = node.value
        piece = self.segment(node)
        if isinstance(value, bool) or value is None or value is Ellipsis:
            raise self.error(f"{piece!r} is not a number", _ALLOWED_ALL)
        if isinstance(value, complex):
            raise self.error(f"complex number {piece!r} is not allowed", "real numbers only")
        if isinstance(value, (str, bytes)):
            raise self.error(f"string {piece!r} is not allowed")
        if isinstance(value, int):
            try:
                value = float(value)
            except OverflowError:
                raise self.error(
                    f"value too large: number {piece!r} overflows float64", "finite real constants"
                ) from None
        if not isinstance(value, float):  # pragma: no cover - ast has no other constants
            raise self.error(f"{piece!r} is not a number")
        if not math.isfinite(value):
            raise self.error(
                f"value too large: number {piece!r} overflows float64", "finite real constants"
            )
        return _Const(value)

    def name_node(self, node: ast.Name) -> _Node:
        ident = node.id
        if ident == "t":
            return _T
        if ident in _CONSTANTS:
            return _Const(_CONSTANTS[ident])
        if ident in _FUNCTIONS or ident in _ALIASES:
            raise self.error(
                f"function {ident!r} must be called with arguments, e.g. {ident}(t)",
                _ALLOWED_NAMES,
            )
        raise self.error(f"unknown name {ident!r}", _ALLOWED_NAMES)

    def call(self, node: ast.Call, depth: int) -> _Node:
        if not isinstance(node.func, ast.Name):
            raise self.error(
                f"call {self.segment(node)!r} is not allowed: only the allowed functions "
                "may be called, by name",
                _ALLOWED_NAMES,
            )
        ident = node.func.id
        func = _ALIASES.get(ident, ident)
        if func not in _FUNCTIONS:
            if ident == "t" or ident in _CONSTANTS:
                raise self.error(f"{ident!r} is not a function", _ALLOWED_NAMES)
            raise self.error(f"unknown function {ident!r}", _ALLOWED_NAMES)
        for keyword in node.keywords:
            raise self.error(
                f"keyword argument {self.segment(keyword)!r} in call of {ident} is not allowed",
                "positional arguments only",
            )
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise self.error(
                    f"starred argument {self.segment(arg)!r} in call of {ident} is not allowed",
                    "positional arguments only",
                )
        arity = _FUNCTIONS[func][0]
        if len(node.args) != arity:
            plural = "argument" if arity == 1 else "arguments"
            signature = "atan2(y, x)" if func == "atan2" else f"{ident}(x)"
            raise self.error(f"{ident} takes {arity} {plural}, got {len(node.args)}", signature)
        args = tuple(self.convert(arg, depth + 1) for arg in node.args)
        if all(isinstance(arg, _Const) for arg in args):
            return self.folded(node, func, args)
        return _Call(func, args)


def _syntax_error_position(exc: SyntaxError, source: str, lead: int) -> str:
    if exc.lineno is None or exc.offset is None:
        return ""
    lines = source.split("\n")
    line = min(max(exc.lineno, 1), len(lines))
    index = sum(len(previous) + 1 for previous in lines[: line - 1]) + max(exc.offset, 1)
    return f" at position {lead + index}"


def parse_tree(text: str, name: str) -> _Node:
    """The checked tree of ``text``; see :func:`mecanum.expressions.parse_expression`.

    Raises
    ------
    ExpressionError
        Naming ``name``, the offending piece and what is allowed.
    TypeError
        If ``text`` is not a string.
    """
    if not isinstance(text, str):
        raise TypeError(f"{name}: expression must be a str, got {type(text).__name__}")
    return _checked_tree(text, name)


@functools.lru_cache(maxsize=256)
def _checked_tree(text: str, name: str) -> _Node:
    """:func:`parse_tree` of a string, once per process for each (text, name): the trees are
    immutable, and a command parses each of its expressions three times (its own check, the
    job's check, the job's run). A text that fails raises again each time (not cached)."""
    if len(text) > MAX_LENGTH:
        raise ExpressionError(
            f"{name}: expression is {len(text)} characters long; "
            f"allowed: at most {MAX_LENGTH} characters"
        )
    source = text.strip()
    if not source:
        raise ExpressionError(f"{name}: empty expression; allowed: {_ALLOWED_ALL}")
    lead = len(text) - len(text.lstrip())
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        if "integer string conversion" in str(exc.msg):
            # Python refuses integer literals of more than sys.get_int_max_str_digits()
            # digits (4300) while parsing; any such number is far beyond float64 anyway.
            raise ExpressionError(
                f"{name}: value too large: an integer literal of more than "
                f"{sys.get_int_max_str_digits()} digits in {_shorten(text)!r} overflows "
                "float64; allowed: finite real constants"
            ) from None
        raise ExpressionError(
            f"{name}: syntax error{_syntax_error_position(exc, source, lead)} "
            f"({exc.msg}) in {_shorten(text)!r}; allowed: {_ALLOWED_ALL}"
        ) from None
    except (RecursionError, MemoryError, ValueError, OverflowError):
        raise ExpressionError(
            f"{name}: expression too deeply nested or too large to parse in "
            f"{_shorten(text)!r}; allowed: at most {MAX_DEPTH} levels of nesting"
        ) from None
    count = sum(1 for node in ast.walk(tree) if isinstance(node, (ast.expr, ast.keyword)))
    if count > MAX_NODES:
        raise ExpressionError(
            f"{name}: expression has {count} nodes in {_shorten(text)!r}; "
            f"allowed: at most {MAX_NODES} nodes"
        )
    root = _Parser(text, source, name).convert(tree.body, 1)
    return root
