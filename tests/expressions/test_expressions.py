"""The safe expression parser: ``mecanum.expressions``.

Derivatives are checked against sympy's ``diff`` of the same text (sympy parses the
text here, in the test only), evaluated with a small numpy walker over sympy's tree
written below, so the reference shares neither the parser nor the differentiation
rules nor the evaluator of the code under test.  Values are checked against numpy
closed forms written by hand.
"""

from __future__ import annotations

import ast
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from mecanum.errors import DomainError, ExpressionError
from mecanum.expressions import (
    MAX_DEPTH,
    MAX_LENGTH,
    MAX_NODES,
    Expression,
    constant,
    parse_expression,
)

#: Same float64 operations as the hand-written numpy form, up to the reassociation of
#: folded constants: a few ulps of the result.
CLOSED_FORM = dict(rtol=1e-14, atol=1e-15)
#: Two float64 evaluations of different but equivalent formulas (ours from our rules,
#: the reference from sympy's diff).  Round-off is amplified by the conditioning of
#: the formulas, at most ~1e3 on the domains below (no point near a singularity):
#: ≲ 1e3 · 2.2e-16 ≈ 2e-13 relative; 1e-10 leaves a 500× margin and still catches any
#: wrong rule (those are O(1) wrong).  atol covers values that cancel to ~0.
AGAINST_SYMPY = dict(rtol=1e-10, atol=1e-10)

N_POINTS = 200
SEEDED = dict(derandomize=True, deadline=None, max_examples=200)
T = sp.Symbol("t", real=True)

# text, (low, high) domain of t for the random points; every function and alias appears.
CASES = [
    ("t**3 - 2*t + 1", (-3.0, 3.0)),
    ("sin(2*t) + cos(3*t)", (-3.0, 3.0)),
    ("tan(t/2)", (-2.0, 2.0)),
    ("asin(t/2)", (-1.5, 1.5)),
    ("acos(0.3*t)", (-2.0, 2.0)),
    ("atan(t**2)", (-3.0, 3.0)),
    ("atan2(sin(t), 2 + cos(t))", (-4.0, 4.0)),
    ("atan2(t, 1 + t**2)", (-3.0, 3.0)),
    ("atan2(2, t)", (-3.0, 3.0)),
    ("sinh(t/3)", (-3.0, 3.0)),
    ("cosh(0.5*t)", (-3.0, 3.0)),
    ("tanh(t)", (-3.0, 3.0)),
    ("exp(-t**2)", (-3.0, 3.0)),
    ("log(1 + t**2)", (-3.0, 3.0)),
    ("log10(2 + sin(t))", (-3.0, 3.0)),
    ("sqrt(1 + t**2)", (-3.0, 3.0)),
    ("abs(t - 0.3)", (-3.0, 3.0)),
    ("sign(t)*t**2", (-3.0, 3.0)),
    ("sign(t - 1)*sin(t)", (-3.0, 3.0)),
    ("arcsin(t/3)", (-2.5, 2.5)),
    ("arccos(t/3)", (-2.5, 2.5)),
    ("arctan(2*t)", (-3.0, 3.0)),
    ("t**t", (0.2, 3.0)),
    ("2**t", (-3.0, 3.0)),
    ("(1 + t**2)**sin(t)", (-3.0, 3.0)),
    ("1/(1 + t**2)", (-3.0, 3.0)),
    ("t/(2 + cos(t))", (-3.0, 3.0)),
    ("exp(sin(t))*cos(t)", (-3.0, 3.0)),
    ("sqrt(t)", (0.2, 4.0)),
    ("t**0.5 + t**-1.5", (0.2, 4.0)),
    ("log(t)", (0.2, 10.0)),
    ("-t**2 + +t - -t", (-3.0, 3.0)),
    ("pi*t + e**t - tau", (-3.0, 3.0)),
    ("sin(cos(tan(t/4)))", (-3.0, 3.0)),
    ("1.5e-1*t**2 - 3E-1*t", (-3.0, 3.0)),
    ("cosh(t)**2 - sinh(t)**2", (-2.0, 2.0)),
    ("(t**2 + 1)/(t**2 + 2)*exp(t/4)", (-3.0, 3.0)),
    ("0.5*cos(2*pi*t/10) - 0.1*sin(t)**3", (-5.0, 5.0)),
]

SYMPY_NAMES = {
    "t": T,
    "pi": sp.pi,
    "e": sp.E,
    "tau": 2 * sp.pi,
    "arcsin": sp.asin,
    "arccos": sp.acos,
    "arctan": sp.atan,
    "atan2": sp.atan2,
    "log10": lambda u: sp.log(u, 10),
    "abs": sp.Abs,
    "sign": sp.sign,
}

_SYMPY_UNARY = {
    sp.sin: np.sin,
    sp.cos: np.cos,
    sp.tan: np.tan,
    sp.asin: np.arcsin,
    sp.acos: np.arccos,
    sp.atan: np.arctan,
    sp.sinh: np.sinh,
    sp.cosh: np.cosh,
    sp.tanh: np.tanh,
    sp.exp: np.exp,
    sp.log: np.log,
    sp.Abs: np.abs,
    sp.sign: np.sign,
}


def sympy_of(text: str) -> sp.Expr:
    """sympy's own reading of the text (sympy parses it; our parser is not involved)."""
    return sp.parse_expr(text, local_dict=dict(SYMPY_NAMES))


def sympy_values(expr: sp.Expr, t: np.ndarray) -> np.ndarray:
    """Evaluate a sympy expression on an array by walking sympy's tree with numpy."""
    if expr == T:
        return t
    if expr.is_Number or expr.is_NumberSymbol:
        return np.full_like(t, float(expr))
    args = [sympy_values(arg, t) for arg in expr.args]
    if expr.is_Add:
        return np.sum(args, axis=0)
    if expr.is_Mul:
        return np.prod(args, axis=0)
    if expr.is_Pow:
        return np.power(args[0], args[1])
    if isinstance(expr, sp.atan2):
        return np.arctan2(args[0], args[1])
    if isinstance(expr, sp.DiracDelta):  # zero away from its root (never sampled)
        assert np.all(args[0] != 0)
        return np.zeros_like(t)
    for cls, fn in _SYMPY_UNARY.items():
        if isinstance(expr, cls):
            return fn(args[0])
    raise AssertionError(f"no numpy rule for {type(expr).__name__} in the test walker")


def points(low: float, high: float, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(low, high, N_POINTS)


# ----------------------------------------------------------------------------- derivatives
@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize(("text", "domain"), CASES, ids=[c[0] for c in CASES])
def test_derivative_equals_sympy_diff(text, domain, order):
    t = points(*domain, seed=1000 * order + CASES.index((text, domain)))
    ours = parse_expression(text).derivative(order)(t)
    reference = sympy_values(sp.diff(sympy_of(text), T, order), t)
    assert_allclose(ours, reference, **AGAINST_SYMPY)


@pytest.mark.parametrize(("text", "domain"), CASES, ids=[c[0] for c in CASES])
def test_to_sympy_is_the_same_function(text, domain):
    t = points(*domain, seed=7)
    assert_allclose(
        sympy_values(parse_expression(text).to_sympy(), t),
        sympy_values(sympy_of(text), t),
        **AGAINST_SYMPY,
    )


def test_cases_cover_every_function_and_alias():
    used = {
        node.func.id
        for text, _ in CASES
        for node in ast.walk(ast.parse(text, mode="eval"))
        if isinstance(node, ast.Call)
    }
    expected = set(
        "sin cos tan asin acos atan atan2 sinh cosh tanh exp log log10 sqrt abs sign"
        " arcsin arccos arctan".split()
    )
    assert expected <= used
    assert len(CASES) >= 30


def test_derivatives_of_closed_forms():
    # Textbook derivatives: d/dt sin = cos, sin'''' = sin, (t^5)^(6) = 0, (e^t)' = e^t.
    assert str(parse_expression("sin(t)").derivative(10)) == "-sin(t)"
    assert str(parse_expression("t**5").derivative(5)) == "120"
    assert str(parse_expression("t**5").derivative(6)) == "0"
    assert str(parse_expression("exp(t)").derivative(3)) == "exp(t)"
    assert str(parse_expression("abs(t)").derivative()) == "sign(t)"
    assert str(parse_expression("sign(t)").derivative()) == "0"
    assert parse_expression("3*t + 1").derivative().is_constant


def test_repeated_derivatives_stay_small():
    # Simplification keeps the n-th derivative of sin(3t) a single term 3^n · (±sin|±cos)(3t).
    d8 = parse_expression("sin(3*t)").derivative(8)
    assert str(d8) == "6561*sin(3*t)"  # 3**8 = 6561, sin'''''''' = sin
    d3 = parse_expression("0.5*t**2 + 2*t + 1").derivative(3)
    assert str(d3) == "0"


def test_derivative_order_is_checked():
    x = parse_expression("t**2")
    assert x.derivative(0) is x
    assert x.derivative(2) is x.derivative(2)  # cached
    with pytest.raises(DomainError, match="order"):
        x.derivative(-1)
    with pytest.raises(TypeError):
        x.derivative(1.5)
    with pytest.raises(TypeError):
        x.derivative(True)


def test_derivative_names_its_origin():
    d2 = parse_expression("log(t)", name="--x").derivative(2)
    assert d2.name == "d^2/dt^2(--x)"
    with pytest.raises(ExpressionError, match=r"d\^2/dt\^2\(--x\).*t = 0"):
        d2([1.0, 0.0])


# ------------------------------------------------------------------------------ evaluation
NUMPY_FORMS = [
    ("sin(2*t) + cos(3*t)", lambda t: np.sin(2 * t) + np.cos(3 * t)),
    ("0.5*t**2 - 3*t + 2", lambda t: 0.5 * t**2 - 3 * t + 2),
    ("atan2(sin(t), cos(2*t))", lambda t: np.arctan2(np.sin(t), np.cos(2 * t))),
    ("exp(-t)*sqrt(1 + t**2)", lambda t: np.exp(-t) * np.sqrt(1 + t**2)),
    ("log10(1 + t**2) + log(2 + t**2)", lambda t: np.log10(1 + t**2) + np.log(2 + t**2)),
    ("abs(t)*sign(t - 1)", lambda t: np.abs(t) * np.sign(t - 1)),
    ("tanh(t) + sinh(t) - cosh(t)", lambda t: np.tanh(t) + np.sinh(t) - np.cosh(t)),
    (
        "asin(t/4) + acos(t/4) + atan(t)",
        lambda t: np.arcsin(t / 4) + np.arccos(t / 4) + np.arctan(t),
    ),
    ("2*pi*t + e - tau/4", lambda t: 2 * np.pi * t + np.e - 2 * np.pi / 4),
    ("1/(1 + t**2)", lambda t: 1 / (1 + t**2)),
    ("tan(t/3)", lambda t: np.tan(t / 3)),
    ("-t**2", lambda t: -(t**2)),
    ("(-t)**2", lambda t: t**2),
    ("2**-t", lambda t: 2.0 ** (-t)),
    ("1e-3*t + 2.5E2", lambda t: 1e-3 * t + 250.0),
]


@pytest.mark.parametrize(("text", "form"), NUMPY_FORMS, ids=[c[0] for c in NUMPY_FORMS])
def test_evaluation_equals_numpy_closed_form(text, form):
    t = np.linspace(-3.0, 3.0, 61)
    assert_allclose(parse_expression(text)(t), form(t), **CLOSED_FORM)


def test_constants_are_exact():
    assert float(parse_expression("pi")(0.0)) == math.pi
    assert float(parse_expression("e")(0.0)) == math.e
    assert float(parse_expression("tau")(0.0)) == math.tau
    assert float(parse_expression("2**10")(0.0)) == 1024.0
    assert float(parse_expression("1/4")(0.0)) == 0.25


@pytest.mark.parametrize("text", ["t**2 + 1", "3"])
def test_shapes(text):
    expr = parse_expression(text)
    scalar = expr(2.0)
    assert isinstance(scalar, np.ndarray) and scalar.shape == () and scalar.dtype == np.float64
    assert float(scalar) == (5.0 if text != "3" else 3.0)
    for shape in [(7,), (7, 2), (2, 3, 4), (0,)]:
        t = np.arange(math.prod(shape), dtype=float).reshape(shape)
        out = expr(t)
        assert out.shape == shape and out.dtype == np.float64
        assert_array_equal(out, t**2 + 1 if text != "3" else np.full(shape, 3.0))
    assert expr([1, 2]).dtype == np.float64  # integers and lists are accepted


def test_result_does_not_alias_the_input():
    t = np.array([1.0, 2.0])
    out = parse_expression("t")(t)
    out[0] = 99.0
    assert t[0] == 1.0


def test_non_finite_value_names_expression_and_time():
    x = parse_expression("log(t)", name="--x")
    with pytest.raises(ExpressionError) as info:
        x(np.array([1.0, 2.0, 0.0, -1.0]))
    message = str(info.value)
    assert message.startswith("--x: 'log(t)' is not finite at t = 0")
    with pytest.raises(ExpressionError, match=r"--y: '1/\(t - 2\)' is not finite at t = 2"):
        parse_expression("1/(t - 2)", name="--y")(np.array([[0.0, 1.0], [2.0, 3.0]]))
    with pytest.raises(ExpressionError, match=r"at t = -1"):
        parse_expression("sqrt(t)")([4.0, -1.0])


def test_check_false_returns_non_finite_values():
    out = parse_expression("log(t)").evaluate([1.0, 0.0, -1.0], check=False)
    assert out[0] == 0.0 and out[1] == -np.inf and np.isnan(out[2])


def test_complex_times_are_refused():
    with pytest.raises(TypeError):
        parse_expression("t")(1j)


# ------------------------------------------------------------------------------- printing
@pytest.mark.parametrize(("text", "domain"), CASES, ids=[c[0] for c in CASES])
def test_str_round_trips(text, domain):
    t = points(*domain, seed=3)
    for order in (0, 1, 2):
        expr = parse_expression(text).derivative(order)
        again = parse_expression(str(expr))
        assert str(again) == str(expr)
        # Same tree, same float64 operations: identical values.
        assert_array_equal(again.evaluate(t, check=False), expr.evaluate(t, check=False))


@pytest.mark.parametrize(
    ("text", "printed"),
    [
        ("(t)+2*3", "t + 6"),
        ("-t**2", "-t**2"),
        ("(-t)**2", "(-t)**2"),
        ("t**-2", "t**(-2)"),
        ("2**t**2", "2**t**2"),
        ("(2**t)**2", "(2**t)**2"),
        ("t - (t - 1)", "t - (t - 1)"),
        ("t/(2*t)", "t/(2*t)"),
        ("2*pi*t", "tau*t"),
        ("arcsin(t)", "asin(t)"),
        ("0.1*t", "0.1*t"),
    ],
)
def test_str_is_readable_python(text, printed):
    assert str(parse_expression(text)) == printed


def test_text_name_and_equality():
    x = parse_expression("  0.5*t ", name="--x")
    assert x.text == "  0.5*t " and x.name == "--x" and str(x) == "0.5*t"
    assert x == parse_expression("0.5*t", name="--x")
    assert x != parse_expression("0.5*t", name="--y")
    assert hash(x) == hash(parse_expression("0.5*t", name="--x"))
    assert "0.5*t" in repr(x)
    with pytest.raises(AttributeError):
        x.name = "other"  # frozen


def test_constant_helper():
    c = constant(2.5, name="--vx")
    assert c.is_constant and c.name == "--vx" and c.text == "2.5"
    assert_array_equal(c(np.zeros((3, 2))), np.full((3, 2), 2.5))
    assert str(c.derivative()) == "0"
    with pytest.raises(ExpressionError, match="--vx"):
        constant(math.inf, name="--vx")
    with pytest.raises(TypeError):
        constant("2.5")


# ------------------------------------------------------------------------------- refusals
REFUSED = [
    # text, pieces the message must contain (besides the name)
    ("0.5*tt", ["unknown name 'tt'", "'0.5*tt'", "allowed: t, pi, e, tau", "sin, cos"]),
    ("__import__('os')", ["'__import__'", "allowed:"]),
    ("os", ["unknown name 'os'"]),
    ("x + 1", ["unknown name 'x'"]),
    ("nan", ["unknown name 'nan'"]),
    ("t.real", ["attribute access", "'t.real'"]),
    ("().__class__", ["attribute access", "'().__class__'"]),
    ("sin(t).imag", ["attribute access"]),
    ("t[0]", ["subscript", "'t[0]'"]),
    ("lambda: 1", ["lambda"]),
    ("[t for t in t]", ["comprehension"]),
    ("sum(t for t in t)", ["'sum'"]),
    ("'t'", ["string", "\"'t'\""]),
    ("b'1'", ["string"]),
    ("f'{t}'", ["string"]),
    ("t < 1", ["comparison", "'t < 1'"]),
    ("t and 1", ["boolean operator"]),
    ("not t", ["operator 'not'"]),
    ("t if t else 1", ["conditional expression"]),
    ("(t := 1)", ["assignment expression"]),
    ("[t, 1]", ["list"]),
    ("(t, 1)", ["tuple"]),
    ("sin(x=t)", ["keyword argument 'x=t'", "positional"]),
    ("atan2(y=t, x=1)", ["keyword argument"]),
    ("sin(*t)", ["starred argument '*t'", "positional"]),
    ("sin(t, t)", ["sin takes 1 argument, got 2"]),
    ("atan2(t)", ["atan2 takes 2 arguments, got 1", "atan2(y, x)"]),
    ("exp()", ["exp takes 1 argument, got 0"]),
    ("sin", ["function 'sin' must be called"]),
    ("t(2)", ["'t' is not a function"]),
    ("pi(2)", ["'pi' is not a function"]),
    ("sin(t)(t)", ["call 'sin(t)(t)'"]),
    ("max(t, 1)", ["unknown function 'max'"]),
    ("t^2", ["operator '^'", "use ** for powers"]),
    ("t // 2", ["operator '//'"]),
    ("t % 2", ["operator '%'"]),
    ("~t", ["operator '~'"]),
    ("t @ t", ["operator '@'"]),
    ("1j", ["complex number '1j'"]),
    ("t + 2J", ["complex number '2J'"]),
    ("True", ["'True' is not a number"]),
    ("None", ["'None' is not a number"]),
    ("...", ["'...' is not a number"]),
    ("", ["empty expression"]),
    ("   ", ["empty expression"]),
    ("sin(t", ["syntax error at position"]),
    ("t +", ["syntax error at position"]),
    ("2 t", ["syntax error at position"]),
    ("t\n+1", ["syntax error at position 3"]),
    ("t\x00", ["syntax error"]),
    ("1/0", ["division by zero", "'1/0'"]),
    ("t + 0**-1", ["division by zero", "'0**-1'"]),
    ("log(0)", ["'log(0)'", "-inf"]),
    ("log10(0)*t", ["'log10(0)'"]),
    ("sqrt(-1)", ["'sqrt(-1)'", "not a real number"]),
    ("(-8)**(1/3)", ["not a real number"]),
    ("exp(1000)", ["value too large", "'exp(1000)'"]),
    ("1e999", ["value too large", "'1e999'"]),
    ("10**400", ["value too large", "'10**400'"]),
    ("1" + "0" * 400, ["value too large"]),
    ("0x" + "f" * 5000, ["value too large"]),
    ("9**9**9**9", ["value too large", "'9**9**9'"]),
    ("-" * (MAX_DEPTH + 1) + "t", ["nesting deeper than 64"]),
    ("sin(" * 70 + "t" + ")" * 70, ["nesting deeper than 64"]),
    ("t" + "+t" * (MAX_LENGTH // 2), [f"at most {MAX_LENGTH} characters"]),
]


@pytest.mark.parametrize(("text", "pieces"), REFUSED, ids=[repr(c[0][:30]) for c in REFUSED])
def test_refusals_name_the_flag_and_the_offending_piece(text, pieces):
    with pytest.raises(ExpressionError) as info:
        parse_expression(text, name="--rates[2]")
    message = str(info.value)
    assert message.startswith("--rates[2]: ")
    assert "allowed" in message
    for piece in pieces:
        assert piece in message, (piece, message)


def test_too_many_nodes():
    # 81 groups of 32 terms, grouped 9 x 9: only ~50 levels deep but 5183 nodes.
    group = "(" + "+".join(["t"] * 32) + ")"
    text = "*".join("(" + "+".join([group] * 9) + ")" for _ in range(9))
    assert len(text) <= MAX_LENGTH
    with pytest.raises(
        ExpressionError, match=rf"--x: expression has \d+ nodes.*at most {MAX_NODES}"
    ):
        parse_expression(text, name="--x")
    # A smaller one of the same shape is fine and evaluates to the closed form.
    small = "*".join("(" + "+".join([group] * 2) + ")" for _ in range(2))
    assert_allclose(parse_expression(small)(0.5), (64 * 0.5) ** 2, **CLOSED_FORM)


def test_limits_are_inclusive():
    assert parse_expression("-" * (MAX_DEPTH - 1) + "t")(1.0) == -1.0  # depth 64
    longest = "t" + " " * (MAX_LENGTH - 1)
    assert parse_expression(longest)(2.0) == 2.0


def test_huge_power_is_refused_without_computing_it():
    # 9**(9**9) has ~370 million digits: computing it with Python integers would hang.
    # Returning at all (with the right error) shows it was not computed.
    with pytest.raises(ExpressionError, match="value too large"):
        parse_expression("9**9**9**9")
    with pytest.raises(ExpressionError, match="value too large"):
        parse_expression("t + 2**(10**10)")


def test_non_str_text_is_a_type_error():
    with pytest.raises(TypeError):
        parse_expression(3.0)


# ---------------------------------------------------------------------- random text (fuzz)
TOKENS = [
    "t", "pi", "e", "tau", "x", "1", "0", "2.5", "1e308", "1e-320", "9", "j", "1j",
    "+", "-", "*", "/", "**", "^", "%", "//", "(", ")", ",", ".", "[", "]", " ",
    "sin", "cos", "atan2", "log", "sqrt", "exp", "abs", "sign", "asin", "arccos",
    "'", '"', "=", "<", "lambda", ":", "if", "else", "not", "__class__", "_", "\n",
]  # fmt: skip


@settings(**SEEDED)
@given(
    st.one_of(
        st.lists(st.sampled_from(TOKENS), max_size=40).map("".join),
        st.text(max_size=60),
    )
)
def test_random_text_raises_only_expression_error(text):
    try:
        expr = parse_expression(text, name="--fuzz")
    except ExpressionError as exc:
        assert str(exc).startswith("--fuzz: ")
        return
    # Whatever parses evaluates and differentiates without any other exception.
    t = np.array([-1.5, 0.0, 0.7, 2.0])
    for candidate in (expr, expr.derivative()):
        try:
            out = candidate(t)
        except ExpressionError:
            continue
        assert out.shape == t.shape and np.isfinite(out).all()


# -------------------------------------------------------------------- module-level promises
SOURCE = Path(__file__).resolve().parents[2] / "src" / "mecanum" / "expressions.py"


def test_module_never_calls_eval_exec_or_compile():
    tree = ast.parse(SOURCE.read_text(encoding="utf-8"))
    called = {
        node.func.id
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
    }
    assert not called & {"eval", "exec", "compile", "__import__"}


def test_import_does_not_import_sympy():
    code = "import sys, mecanum.expressions; print('sympy' in sys.modules)"
    result = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONPATH": str(SOURCE.parents[1])},
    )
    assert result.stdout.strip() == "False"


def test_expression_is_the_public_type():
    assert isinstance(parse_expression("t"), Expression)


def test_a_text_is_parsed_once_and_a_bad_one_fails_every_time():
    """The checked trees are shared (a command parses each input three times); errors are not
    cached, and each expression object stays its own, under its own name."""
    from mecanum._expression.parser import parse_tree
    from mecanum.errors import ExpressionError
    from mecanum.expressions import parse_expression

    first, again = (
        parse_expression("0.5*sin(t) + 1", name="--a"),
        parse_expression("0.5*sin(t) + 1", name="--a"),
    )
    assert first is not again and first._node is again._node
    assert parse_tree("0.5*sin(t) + 1", "--b") is not first._node  # kept by text and name
    for _ in range(2):
        with pytest.raises(ExpressionError, match="--c: unknown name 'tt'"):
            parse_expression("0.5*tt", name="--c")
    with pytest.raises(TypeError, match="--d: expression must be a str, got list"):
        parse_expression(["t"], name="--d")
