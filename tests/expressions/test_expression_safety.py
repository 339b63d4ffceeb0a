"""Expression safety (issue 9, part 2): nothing a user writes is ever executed.

Three kinds of evidence, none of them produced by the code under test:

* the source itself — an AST walk of every module under ``src/`` finds no call of
  ``eval``, ``exec``, ``compile`` or ``__import__``, and the sympy entry points that
  evaluate text (``sympify``, ``parse_expr``, ``lambdify``) only where the argument is
  an expression the module built itself (listed, with the reason);
* side effects — an expression that would create a file if it were run leaves the
  directory empty;
* bounded cost — texts whose value is astronomically large (``9**9**9**9``,
  ``(t+1)**10**10``, ``exp(exp(exp(1000)))``, a 400-digit literal, power towers) are
  refused at parse time or evaluate to a clear error, each within a per-case timeout
  (a hang guard, generous by orders of magnitude: it decides "hangs", never "is fast").
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import numpy as np
import pytest

from hang import within
from mecanum.errors import ExpressionError, InputError
from mecanum.expressions import MAX_DEPTH, MAX_LENGTH, MAX_NODES, parse_expression

SRC = Path(__file__).resolve().parents[2] / "src" / "mecanum"

#: A case that has not finished after this many seconds is taken to hang.  Every case
#: here takes milliseconds; a computation with Python's unbounded integers
#: (9**9**9**9 has ~3.7e8 digits in its exponent alone) would never finish.
HANG_S = 20.0

#: Names whose call runs text or loads code.
_FORBIDDEN_CALLS = {"eval", "exec", "compile", "__import__"}
#: sympy functions that evaluate text: allowed only where listed, with the reason.
_SYMPY_EVALUATING = {"sympify", "parse_expr", "lambdify"}
_ALLOWED_SYMPY = {
    # _canonical(expr): sympify of a sympy expression the module derived, never of text.
    ("dynamics/symbolic.py", "sympify"),
    # to_numeric(): lambdify of the equations of motion the module derived (documented).
    ("dynamics/symbolic.py", "lambdify"),
    # the benchmark's "naive" yardstick: lambdify of M, h, A it derives from the robot spec.
    ("benchmarks/dynamics.py", "lambdify"),
}


# -- the source: no eval, exec, compile -----------------------------------------------------


def _called_name(node: ast.Call) -> str | None:
    """``f`` for ``f(...)``, ``builtins.f(...)`` and ``sympy.f(...)``-style calls.

    An attribute call counts for the builtins only through the ``builtins`` module:
    ``re.compile`` compiles a regular expression, not code.
    """
    func = node.func
    if isinstance(func, ast.Name):
        return func.id
    if isinstance(func, ast.Attribute):
        if func.attr in _SYMPY_EVALUATING:
            return func.attr
        if isinstance(func.value, ast.Name) and func.value.id in ("builtins", "__builtins__"):
            return func.attr
    return None


def _calls(path: Path) -> list[tuple[str, int]]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    return [
        (name, node.lineno)
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and (name := _called_name(node)) is not None
    ]


SOURCES = sorted(SRC.rglob("*.py"))


def test_the_source_walk_sees_every_module():
    # The walk must cover the package, not an empty or wrong directory.
    names = {p.relative_to(SRC).as_posix() for p in SOURCES}
    assert {"expressions.py", "cli/__init__.py", "io/robot_file.py"} <= names, names


@pytest.mark.parametrize("path", SOURCES, ids=[p.relative_to(SRC).as_posix() for p in SOURCES])
def test_no_module_runs_text_as_code(path):
    rel = path.relative_to(SRC).as_posix()
    found = [
        f"{rel}:{line}: {name}(...)"
        for name, line in _calls(path)
        if name in _FORBIDDEN_CALLS
        or (name in _SYMPY_EVALUATING and (rel, name) not in _ALLOWED_SYMPY)
    ]
    assert not found, found


def test_the_walk_would_find_an_eval():
    # The detector itself, on a text that calls eval, exec and builtins.compile.
    text = "eval(s)\nexec(c)\nbuiltins.compile(s, 'f', 'eval')\nsp.sympify(s)\nre.compile(p)\n"
    tree = ast.parse(text)
    names = [_called_name(n) for n in ast.walk(tree) if isinstance(n, ast.Call)]
    assert sorted(n for n in names if n) == ["compile", "eval", "exec", "sympify"]


def test_no_side_effect_of_a_malicious_expression(tmp_path):
    target = tmp_path / "pwned"
    attacks = [
        f"__import__('os').system('touch {target}')",
        f"open('{target}', 'w')",
        "().__class__.__bases__[0].__subclasses__()",
        f"(lambda: __import__('pathlib').Path('{target}').touch())()",
        f"[__import__('os').mkdir('{target}') for _ in (1,)]",
        "globals()",
        "breakpoint()",
    ]
    for text in attacks:
        with pytest.raises(ExpressionError):
            parse_expression(text, name="--x")
    assert list(tmp_path.iterdir()) == []


# -- what is refused, and how the message says so ------------------------------------------

REFUSED = [
    # text, piece of the message naming what is wrong
    ("t.real", "attribute access"),
    ("sin.__call__(t)", "call"),
    ("().__class__", "attribute access"),
    ("t[0]", "subscript"),
    ("t[0:1]", "subscript"),
    ("__import__", "unknown name '__import__'"),
    ("__builtins__", "unknown name '__builtins__'"),
    ("__name__", "unknown name '__name__'"),
    ("__import__('os')", "unknown function '__import__'"),
    ("lambda: t", "lambda"),
    ("(lambda: t)()", "call"),
    ("[t for t in (1,)]", "comprehension"),
    ("{t for t in (1,)}", "comprehension"),
    ("{t: t for t in (1,)}", "comprehension"),
    ("sin(t for t in (1,))", "comprehension"),
    ("foo(t)", "unknown function 'foo'"),
    ("eval('t')", "unknown function 'eval'"),
    ("exec('t')", "unknown function 'exec'"),
    ("getattr(t, 'real')", "unknown function 'getattr'"),
    ("x", "unknown name 'x'"),
    ("sin(x=t)", "keyword argument"),
    ("sin(**{'x': t})", "keyword argument"),
    ("atan2(*(t, 1))", "starred argument"),
    ("'t'", "string"),
    ("b't'", "string"),
    ("f'{t}'", "string"),
    ("1j", "complex number"),
    ("True", "not a number"),
    ("None", "not a number"),
    ("...", "not a number"),
    ("t if t else 1", "conditional expression"),
    ("t < 1", "comparison"),
    ("t or 1", "boolean operator"),
    ("(y := t)", "assignment expression"),
    ("[t]", "list"),
    ("(t, 1)", "tuple"),
    ("{t}", "set"),
    ("{1: t}", "dict"),
    ("t ^ 2", "use ** for powers"),
    ("t // 2", "'//'"),
    ("t % 2", "'%'"),
    ("t @ t", "'@'"),
    ("t | 1", "'|'"),
    ("~t", "'~'"),
    ("not t", "'not'"),
    ("await t", "await"),
    ("(yield t)", "yield"),
    ("import os", "syntax error"),
    ("t = 1", "syntax error"),
]


@pytest.mark.parametrize(("text", "piece"), REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_with_input_error_naming_the_expression(text, piece):
    with pytest.raises(ExpressionError) as info:
        within(HANG_S, lambda: parse_expression(text, name="--rates[2]"))
    message = str(info.value)
    assert isinstance(info.value, InputError)  # the CLI maps it to exit code 2
    assert message.startswith("--rates[2]: "), message
    assert piece in message, message
    assert "\n" not in message, message


def test_length_bound_is_exact():
    at_limit = "t" + " " * (MAX_LENGTH - 1)
    assert float(parse_expression(at_limit)(2.0)) == 2.0
    with pytest.raises(ExpressionError, match=f"{MAX_LENGTH + 1} characters long"):
        parse_expression(at_limit + " ")


def _nested(depth: int) -> str:
    # depth levels of nesting: depth - 1 calls around t
    return "sin(" * (depth - 1) + "t" + ")" * (depth - 1)


def test_nesting_bound_is_exact():
    expected = np.sin(0.5)
    for _ in range(MAX_DEPTH - 2):
        expected = np.sin(expected)
    assert float(parse_expression(_nested(MAX_DEPTH))(0.5)) == pytest.approx(expected, rel=1e-15)
    with pytest.raises(ExpressionError, match=f"nesting deeper than {MAX_DEPTH} levels"):
        parse_expression(_nested(MAX_DEPTH + 1))


def _wide(levels: int) -> tuple[str, float]:
    """A wide, shallow tree: (Q + Q + Q + Q) with Q = P*P*P*P, P the level below, P(0) = t.

    Returns the text and its value at t = 1 by the recurrence P(k) = 4 P(k-1)⁴.  Few
    parentheses (precedence does the grouping), so the node count reaches MAX_NODES
    within MAX_LENGTH characters at a depth far below MAX_DEPTH.
    """
    text, value = "t", 1.0
    for _ in range(levels):
        product = "*".join([text] * 4)
        text, value = "(" + "+".join([product] * 4) + ")", 4 * value**4
    return text, value


def test_node_bound():
    text, value = _wide(2)  # 256 leaves
    assert float(parse_expression(text)(1.0)) == value
    text, _ = _wide(3)  # 4096 leaves, 8191 nodes, 8737 characters
    assert len(text) <= MAX_LENGTH
    with pytest.raises(ExpressionError, match=f"at most {MAX_NODES} nodes"):
        parse_expression(text)


# -- bounded evaluation cost ------------------------------------------------------------------

REFUSED_AT_PARSE = [
    ("9**9**9**9", "value too large"),
    ("2**2**2**2**2**2", "value too large"),
    ("10**10**10 * t", "value too large"),
    ("exp(exp(exp(1000)))", "value too large"),
    ("exp(1e308)", "value too large"),
    ("9" * 400 + "*t", "value too large"),
    ("9" * 5000 + "*t", "value too large"),
    ("1e999 * t", "value too large"),
    ("0x" + "f" * 300, "value too large"),
    ("cosh(1000)", "value too large"),
    ("1/0", "division by zero"),
    ("0**-1", "division by zero"),
    ("log(0)", "logarithm of 0"),
    ("sqrt(-1)", "not a real number"),
    ("acos(2)", "not a real number"),
]


@pytest.mark.parametrize(
    ("text", "piece"), REFUSED_AT_PARSE, ids=[r[0][:30] for r in REFUSED_AT_PARSE]
)
def test_astronomical_constants_are_refused_at_once(text, piece):
    with pytest.raises(ExpressionError) as info:
        within(HANG_S, lambda: parse_expression(text, name="--x"))
    assert piece in str(info.value), str(info.value)


# (text, times, the first time whose value overflows float64): computed from the closed form
# of each expression, not by the code under test.
OVERFLOWING = [
    # (t+1)**1e10 is finite (1) at t = 0 and 2**1e10 = inf at t = 1.
    ("(t+1)**10**10", [0.0, 1.0], 1.0),
    # exp(5 t) exceeds 1.8e308 at t > ln(1.8e308)/5 = 141.9.
    ("exp(5*t)", [0.0, 100.0, 142.0], 142.0),
    # e^(e^t): e^t > 709.8 from t = 6.57.
    ("exp(exp(t))", [0.0, 6.0, 7.0], 7.0),
    # a factorial-like tower: t**t**t**t = 4**(4**256) at t = 4.
    ("t**t**t**t", [1.0, 2.0, 4.0], 4.0),
    # 1/(1 - t) through its pole at t = 1.
    ("1/(1-t)", [0.0, 0.5, 1.0], 1.0),
    # log(1 - t) is -inf at t = 1.
    ("log(1-t)", [0.0, 0.5, 1.0], 1.0),
]


@pytest.mark.parametrize(("text", "times", "first"), OVERFLOWING, ids=[o[0] for o in OVERFLOWING])
def test_overflow_at_evaluation_is_a_clear_error_with_the_time(text, times, first):
    e = parse_expression(text, name="--torques[1]")
    with pytest.raises(ExpressionError) as info:
        within(HANG_S, lambda: e(np.array(times)))
    message = str(info.value)
    assert message.startswith("--torques[1]: "), message
    assert f"not finite at t = {first:g}" in message, message
    # The finite part evaluates without warnings (filterwarnings = error) or errors.
    values = within(HANG_S, lambda: e.evaluate(np.array(times), check=False))
    assert np.isfinite(values[: times.index(first)]).all()


def test_derivatives_of_the_deepest_expression_stay_bounded():
    # Derivatives share subtrees (a DAG), so their cost grows polynomially with the depth,
    # not exponentially: three derivatives of the deepest accepted nest are evaluated.
    e = parse_expression("t**" * 30 + "sin(" * 30 + "t" + ")" * 30)
    t = np.linspace(0.5, 0.9, 1000)

    def run() -> list[np.ndarray]:
        return [e.derivative(k).evaluate(t, check=False) for k in (1, 2, 3)]

    values = within(HANG_S, run)
    assert all(v.shape == t.shape for v in values)


def test_no_memory_error_or_recursion_error_escapes():
    # Pathological texts near the bounds: only ExpressionError may come out.
    texts = [
        "-" * (MAX_LENGTH - 1) + "t",
        "t**" * 3000 + "t",
        "+".join(["t"] * 4000),
        "(" * 199 + "t" + ")" * 199,
        "(" * 2000 + "t" + ")" * 2000,
        "[" * 3000 + "]" * 3000,
        "sin(" * 2000 + "t" + ")" * 2000,
    ]
    for text in texts:
        try:
            within(HANG_S, lambda text=text: parse_expression(text[:MAX_LENGTH], name="--x"))
        except ExpressionError as exc:
            assert str(exc).startswith("--x: ")


def test_int_digit_limit_is_reported_as_a_value_too_large():
    digits = sys.get_int_max_str_digits()
    if digits == 0:  # pragma: no cover - the limit was switched off in this interpreter
        pytest.skip("sys.set_int_max_str_digits(0): no digit limit to hit")
    with pytest.raises(ExpressionError, match=f"more than {digits} digits"):
        parse_expression("1" * (digits + 1), name="--x")
