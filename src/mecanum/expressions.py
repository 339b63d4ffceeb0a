"""Safe parsing of expressions in the time ``t``, with exact symbolic derivatives.

The command line and the scenario files let a user write a quantity as a
function of time, e.g. ``--x "0.5*cos(2*pi*t/10)"``.  This module turns such a
text into an :class:`Expression` that can be evaluated on numpy arrays and
differentiated exactly, any number of times.

Why not sympy?  Two reasons:

* **start-up time** -- ``import sympy`` costs about 0.5-1 s, far above the
  start-up budget of the command line, which needs expressions on its start-up
  path.  This module imports only numpy and the standard library; sympy is
  imported lazily, only by :meth:`Expression.to_sympy`.
* **safety** -- ``sympy.sympify`` and ``sympy.parse_expr`` call :func:`eval`
  on the (transformed) text and ``sympy.lambdify`` calls :func:`exec`.  Text
  given on a command line or in a file must never reach either.

Instead the text is parsed with the standard library's :func:`ast.parse` (which
only builds a syntax tree and runs nothing), the tree is checked against a
strict whitelist and converted into an immutable tree of this module's own
node classes.  Nothing in this module uses ``eval``, ``exec`` or ``compile``.

What an expression may contain:

* numbers (``2``, ``0.5``, ``1.5e-3``), the variable ``t`` and the constants
  ``pi``, ``e`` and ``tau``;
* the operators ``+ - * / **`` and unary ``-`` and ``+`` (``^`` is refused:
  use ``**`` for powers);
* calls, with positional arguments only, of ``sin cos tan asin acos atan
  atan2(y, x) sinh cosh tanh exp log log10 sqrt abs sign``; ``arcsin``,
  ``arccos`` and ``arctan`` are aliases of ``asin``, ``acos`` and ``atan``.

The cost of parsing and evaluating is bounded: the text may have at most
:data:`MAX_LENGTH` characters, :data:`MAX_NODES` syntax nodes and
:data:`MAX_DEPTH` levels of nesting, and constant subexpressions are folded at
parse time in float64 arithmetic (never with Python's unbounded integers), so
``9**9**9**9`` is refused at once as too large instead of being computed.

Examples
--------
>>> from mecanum.expressions import parse_expression
>>> x = parse_expression("0.5*t**2 + sin(pi*t)", name="--x")
>>> float(x(1.0))
0.5000000000000001
>>> print(x.derivative())
t + pi*cos(pi*t)
>>> x.derivative(2)([0.0, 0.5]).tolist()
[1.0, -8.869604401089358]
"""

from __future__ import annotations

import ast
import math
import sys
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mecanum.errors import DomainError, ExpressionError

__all__ = [
    "FUNCTIONS",
    "MAX_DEPTH",
    "MAX_LENGTH",
    "MAX_NODES",
    "Expression",
    "constant",
    "parse_expression",
]

#: Longest text :func:`parse_expression` accepts [characters].
MAX_LENGTH = 10_000
#: Deepest nesting of the syntax tree :func:`parse_expression` accepts.
MAX_DEPTH = 64
#: Largest number of syntax nodes (numbers, names, operations, calls) accepted.
MAX_NODES = 5_000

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


# --------------------------------------------------------------------------------------
# expression tree
#
# Nodes are immutable and compared by identity (eq=False): trees built by the
# differentiation share subtrees, and every walk over a tree is iterative and
# memoised by node, so evaluation cost is proportional to the number of distinct
# nodes, and no walk can hit Python's recursion limit whatever the depth.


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


# --------------------------------------------------------------------------------------
# simplifying constructors, used by the differentiation
#
# A constant result that is not finite is not folded: the node is kept, and evaluating it
# reports the non-finite value with the time where it happened.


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


# --------------------------------------------------------------------------------------
# differentiation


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


# --------------------------------------------------------------------------------------
# printing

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


# --------------------------------------------------------------------------------------
# evaluation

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


def _shorten(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


# --------------------------------------------------------------------------------------
# public class


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Expression:
    """An immutable, validated expression in the time ``t``.

    Build it with :func:`parse_expression` or :func:`constant`, not directly.
    Calling it evaluates it on numpy arrays; :meth:`derivative` gives exact
    symbolic derivatives, themselves :class:`Expression` objects.

    Parameters
    ----------
    _node : object
        Root of the expression tree (private).
    name : str
        What the expression is, for error messages, e.g. ``"--x"``.
    _source : str or None
        The text it was parsed from; None for a derived expression, whose text
        is printed from the tree on first use (private).

    Attributes
    ----------
    text : str
        The text the expression was parsed from; for a derivative, its printed
        form.
    name : str
        The name used in error messages.
    is_constant : bool
        Whether the expression does not depend on ``t``.

    Examples
    --------
    >>> from mecanum.expressions import parse_expression
    >>> v = parse_expression("2*t + 1", name="--vx")
    >>> v.text, v.name, v.is_constant
    ('2*t + 1', '--vx', False)
    >>> v([0.0, 1.0]).tolist()
    [1.0, 3.0]
    >>> v.derivative().is_constant
    True
    """

    _node: _Node
    name: str = "expression"
    _source: str | None = None
    _cache: dict[Any, Any] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_cache", {})

    # ---- text ------------------------------------------------------------------------

    @property
    def text(self) -> str:
        """The source text; for a derived expression, its printed form.

        Returns
        -------
        str
            The text.

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> x = parse_expression(" 2*3*t ")
        >>> x.text, str(x), x.derivative().text
        (' 2*3*t ', '6*t', '6')
        """
        return self._source if self._source is not None else str(self)

    def __str__(self) -> str:
        """Python-syntax form of the expression tree; parses back to the same tree.

        Returns
        -------
        str
            The printed tree (constants folded, numbers with full precision).

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> str(parse_expression("(t)+2*3"))
        't + 6'
        """
        if "str" not in self._cache:
            self._cache["str"] = _to_text(self._node)
        return self._cache["str"]

    def __repr__(self) -> str:
        return f"Expression({_shorten(self.text)!r}, name={self.name!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Expression):
            return NotImplemented
        return (self.name, str(self)) == (other.name, str(other))

    def __hash__(self) -> int:
        return hash((self.name, str(self)))

    @property
    def is_constant(self) -> bool:
        """Whether the expression does not depend on ``t``.

        Constant subexpressions are folded when parsing, so an expression that
        does not mention ``t`` is a single number.

        Returns
        -------
        bool
            True for a constant expression.

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> parse_expression("2*pi").is_constant, parse_expression("0*t").is_constant
        (True, False)
        """
        return isinstance(self._node, _Const)

    # ---- evaluation --------------------------------------------------------------------

    def evaluate(self, t: Any, *, check: bool = True) -> np.ndarray:
        """Evaluate the expression at the times ``t``.

        Parameters
        ----------
        t : float or array_like of float, shape (...)
            Times [s].
        check : bool, default True
            Raise if a value is not finite.  False skips the check, for hot loops
            that check their result later.

        Returns
        -------
        numpy.ndarray of float64, shape (...)
            The values, same shape as ``t`` (a constant expression is broadcast).

        Raises
        ------
        ExpressionError
            If ``check`` and a value is nan or infinite; the message names the
            expression and the first time where it happened.
        TypeError
            If ``t`` is not real.

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> parse_expression("log(t)", name="--x").evaluate([1.0, 0.0], check=False).tolist()
        [0.0, -inf]
        """
        times = np.asarray(t)
        if times.dtype.kind not in "iuf":
            raise TypeError(f"{self.name}: t must be real numbers, got dtype {times.dtype}")
        times = times.astype(np.float64, copy=False)
        program = self._cache.get("program")
        if program is None:
            program = self._cache["program"] = _compile_program(self._node)
        with np.errstate(all="ignore"):
            result = _run(program, times)
        out = np.array(np.broadcast_to(result, times.shape), dtype=np.float64)
        if check:
            finite = np.isfinite(out)
            if not finite.all():
                first = int(np.flatnonzero(~finite.ravel())[0])
                raise ExpressionError(
                    f"{self.name}: {_shorten(self.text)!r} is not finite at "
                    f"t = {_format_time(times.ravel()[first])} (value {out.ravel()[first]})"
                )
        return out

    def __call__(self, t: Any) -> np.ndarray:
        """Evaluate at ``t`` and check that every value is finite.

        Same as ``evaluate(t, check=True)``, see :meth:`evaluate`.

        Parameters
        ----------
        t : float or array_like of float, shape (...)
            Times [s].

        Returns
        -------
        numpy.ndarray of float64, shape (...)
            The values.

        Raises
        ------
        ExpressionError
            If a value is not finite.

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> parse_expression("3").__call__(np.zeros((2, 2))).shape
        (2, 2)
        """
        return self.evaluate(t, check=True)

    # ---- calculus ----------------------------------------------------------------------

    def derivative(self, order: int = 1) -> Expression:
        """Exact derivative with respect to ``t``.

        Built with the differentiation rules of every operator and function
        (``abs`` gives ``sign``, ``sign`` gives 0) and lightly simplified
        (constants folded, ``*0``, ``*1``, ``+0`` and ``**1`` removed).  Results
        are cached on the instance.

        Parameters
        ----------
        order : int, default 1
            Order of the derivative, >= 0 (0 returns the expression itself).

        Returns
        -------
        Expression
            The derivative, named e.g. ``"d/dt(--x)"`` or ``"d^2/dt^2(--x)"``.

        Raises
        ------
        DomainError
            If ``order`` is negative.
        TypeError
            If ``order`` is not an integer.

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> x = parse_expression("t**3 + sin(2*t)")
        >>> print(x.derivative())
        3*t**2 + 2*cos(2*t)
        >>> print(x.derivative(2))
        6*t - 4*sin(2*t)
        """
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
            raise TypeError(f"derivative order must be an int, got {order!r}")
        order = int(order)
        if order < 0:
            raise DomainError(f"derivative order must be >= 0, got {order}")
        if order == 0:
            return self
        key = ("derivative", order)
        if key not in self._cache:
            nodes: list[_Node] = self._cache.setdefault("derivative nodes", [self._node])
            while len(nodes) <= order:
                nodes.append(_differentiate(nodes[-1]))
            label = "d/dt" if order == 1 else f"d^{order}/dt^{order}"
            self._cache[key] = Expression(nodes[order], name=f"{label}({self.name})")
        return self._cache[key]

    def to_sympy(self) -> Any:
        """The equivalent sympy expression in the real symbol ``t``.

        sympy is imported here, not when this module is imported.  The symbol
        is ``sympy.Symbol("t", real=True)``; ``pi``, ``e`` and ``tau`` become
        exact sympy constants, integers exact integers, other numbers Floats
        holding the same binary value.

        Returns
        -------
        sympy.Expr
            The expression.

        Examples
        --------
        >>> from mecanum.expressions import parse_expression
        >>> parse_expression("2*pi*sin(t)**2 + abs(t)").to_sympy()
        2*pi*sin(t)**2 + Abs(t)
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
        for node in _postorder(self._node):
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
        return value[id(self._node)]


# --------------------------------------------------------------------------------------
# parsing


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


def parse_expression(text: str, *, name: str = "expression") -> Expression:
    """Parse a text into an :class:`Expression` in the time ``t``, safely.

    The text is parsed with :func:`ast.parse` (which runs nothing) and checked
    against a whitelist; see the module documentation for what is allowed.
    Constant subexpressions are folded in float64 arithmetic.

    Parameters
    ----------
    text : str
        The expression, Python syntax, e.g. ``"0.5*cos(2*pi*t/10)"``.
    name : str, default "expression"
        What the text is, for error messages, e.g. ``"--rates[2]"``.

    Returns
    -------
    Expression
        The parsed expression.

    Raises
    ------
    ExpressionError
        If the text is empty, too long (> :data:`MAX_LENGTH` characters), too
        large (> :data:`MAX_NODES` nodes) or too deeply nested (> :data:`MAX_DEPTH`),
        is not valid syntax, uses anything not on the whitelist, calls a function
        with the wrong number of arguments, or has a constant part that is not a
        finite real number (``1/0``, ``sqrt(-1)``, ``9**9**9**9``).  The message
        names ``name``, the offending piece and what is allowed.
    TypeError
        If ``text`` is not a string.

    Examples
    --------
    >>> from mecanum.expressions import parse_expression
    >>> round(float(parse_expression("cos(2*t)").derivative()(0.25)), 12)
    -0.958851077208
    >>> parse_expression("0.5*tt", name="--rates[2]")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mecanum.errors.ExpressionError: --rates[2]: unknown name 'tt' in '0.5*tt'; allowed: t, ...
    """
    if not isinstance(text, str):
        raise TypeError(f"{name}: expression must be a str, got {type(text).__name__}")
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
    return Expression(root, name=name, _source=text)


def constant(value: float, name: str = "constant") -> Expression:
    """An :class:`Expression` that does not depend on ``t``.

    Parameters
    ----------
    value : float
        The value (finite, real).
    name : str, default "constant"
        Name for error messages.

    Returns
    -------
    Expression
        The constant expression; its text is the printed number.

    Raises
    ------
    ExpressionError
        If ``value`` is not finite.
    TypeError
        If ``value`` is not a real number.

    Examples
    --------
    >>> from mecanum.expressions import constant
    >>> c = constant(2.5, name="--vx")
    >>> c.text, c([0.0, 1.0]).tolist(), c.derivative().text
    ('2.5', [2.5, 2.5], '0')
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: constant must be a real number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ExpressionError(f"{name}: constant {number!r} is not finite; allowed: finite reals")
    node = _Const(number)
    return Expression(node, name=name, _source=_to_text(node))
