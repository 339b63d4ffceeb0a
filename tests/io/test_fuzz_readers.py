"""Fuzzing the readers (issue 9, part 3): whatever the input, only a documented error.

Property: for any input — random text and bytes, random TOML documents, random robot-like
tables, random mutations of a valid file, random expression texts and syntax trees — a reader
either returns its value or raises a member of the :class:`~mecanum.errors.InputError` family
(what the CLI turns into exit code 2 with a message); random command lines give exit code 0,
1 or 2 with ``mecanum:`` lines, never an internal error. Any other exception (KeyError,
TypeError, AttributeError, RecursionError, MemoryError, a warning turned into an error
by ``filterwarnings = error``) is a bug. Every case runs under a per-case timeout (a hang
guard, far above the milliseconds a case takes).

Hypothesis is derandomized (the same cases on every run) with a fixed ``max_examples`` per
property, so that the file stays within its budget of about 30 s.
"""

from __future__ import annotations

import json
import math
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hang import within
from mecanum.errors import InputError
from mecanum.expressions import FUNCTIONS, parse_expression
from mecanum.io.results import read_timeseries_csv, write_timeseries_csv
from mecanum.io.robot_file import parse_robot_toml, robot_from_dict, robot_to_toml
from mecanum.io.trailer_file import parse_trailer_toml

DATA = Path(__file__).parents[1] / "data"

#: A case still running after this long is taken to hang.  Cases take milliseconds; the
#: bound only has to separate "finishes" from "never finishes" on a loaded machine.
HANG_S = 20.0


def fuzz(max_examples: int):
    """Hypothesis settings of this file: the same cases every run, no deadline."""
    return settings(
        derandomize=True,
        deadline=None,
        max_examples=max_examples,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        database=None,
    )


def only_input_errors(fn: Callable[[], Any]) -> Any:
    """Run ``fn`` under the hang guard; an InputError is an answer, anything else a bug."""
    try:
        return within(HANG_S, fn)
    except InputError as exc:
        message = str(exc)
        assert message.strip(), "an error must say what is wrong"
        return exc


# -- strategies -------------------------------------------------------------------------------

ROBOT_KEYS = [
    "schema_version", "name", "description", "friction_coefficient", "body", "wheels", "motor",
    "mass_kg", "inertia_kg_m2", "x_m", "y_m", "radius_m", "roller_angle_deg", "heading_deg",
    "inertia_axle_kg_m2", "inertia_vertical_kg_m2", "nominal_voltage_V", "nominal_torque_Nm",
    "nominal_speed_rad_s", "stall_torque_Nm", "resistance_ohm", "torque_constant_Nm_A",
    "back_emf_constant_V_s_rad", "gear_ratio", "efficiency", "max_current_A", "max_speed_rad_s",
]  # fmt: skip
TRAILER_KEYS = [
    "schema_version", "trailer", "rod_length_m", "half_track_m", "wheel_radius_m", "wheel_type",
    "roller_angle_deg", "joint", "robot_hitch_x_m", "robot_hitch_y_m", "trailer_hitch_m",
    "hitch_angle_limit_deg", "rod_mass_kg", "rod_inertia_kg_m2", "mass_kg", "inertia_kg_m2",
    "wheel_inertia_axle_kg_m2",
]  # fmt: skip

_scalars = st.one_of(
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 45, 90, 0.0, -0.0, 1e-300, 1e300, 0.5]),
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["conventional", "mecanum", "free", "fixed", "front_left", "thesis"]),
)


def _tables(keys: list[str], *, json_null: bool = False):
    scalars = st.one_of(_scalars, st.none()) if json_null else _scalars
    key = st.one_of(st.sampled_from(keys), st.text(min_size=1, max_size=6))
    return st.recursive(
        scalars,
        lambda inner: st.one_of(
            st.lists(inner, max_size=5),
            st.dictionaries(key, inner, max_size=6),
        ),
        max_leaves=25,
    ) | st.dictionaries(key, scalars, max_size=6)


def mostly(good, bad):
    """``good`` nine times in ten, else ``bad``: deep cases need most of a file right."""
    return st.integers(0, 9).flatmap(lambda k: good if k else bad)


def _robot_like(json_null: bool = False):
    """Dicts shaped like robot files: mostly right, with random keys and values where it hurts."""
    value = _tables(ROBOT_KEYS, json_null=json_null)
    number = mostly(st.one_of(st.floats(-1.0, 1.0), st.sampled_from([0, 45, -45, 90, 1e-3])), value)
    wheel = st.fixed_dictionaries(
        {
            "name": mostly(st.sampled_from(["a", "b", "c", "d"]), value),
            "x_m": number,
            "y_m": number,
            "radius_m": number,
            "roller_angle_deg": number,
        },
        optional={k: number for k in ("heading_deg", "mass_kg", "inertia_axle_kg_m2")}
        | {"motor": st.dictionaries(st.sampled_from(ROBOT_KEYS), number, max_size=6)},
    )
    table = st.dictionaries(st.sampled_from(ROBOT_KEYS), number, max_size=7)
    return st.fixed_dictionaries(
        {
            "schema_version": mostly(st.just(1), value),
            "name": mostly(st.just("r"), value),
            "wheels": mostly(st.lists(wheel, min_size=2, max_size=5), value),
        },
        optional={
            "body": mostly(table, value),
            "motor": mostly(table, value),
            "friction_coefficient": number,
        },
    )


def _toml_string(text: str) -> str:
    # JSON's escapes (\\, \", \n, \uXXXX for control characters) are TOML's too; TOML
    # also refuses a raw DEL.
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_key(key: str) -> str:
    return _toml_string(key)  # every key quoted


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)  # inf, -inf, 1e+300 are TOML
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"


def to_toml(document: Any) -> str:
    """A TOML text for ``document`` (a dict: one line per key, inline tables and arrays)."""
    if not isinstance(document, dict):
        document = {"value": document}
    return "".join(f"{_toml_key(k)} = {_toml_value(v)}\n" for k, v in document.items())


@st.composite
def mutated(draw, text: str) -> str:
    """``text`` with a few random edits: deletions, insertions, duplicated or swapped lines."""
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "insert", "duplicate", "swap", "replace"]))
        n = len(text)
        i = draw(st.integers(0, max(n - 1, 0)))
        if kind == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 20)) :]
        elif kind == "insert":
            piece = draw(st.one_of(st.text(max_size=6), st.sampled_from(list(_INSERTS))))
            text = text[:i] + piece + text[i:]
        else:
            lines = text.split("\n")
            j = draw(st.integers(0, len(lines) - 1))
            k = draw(st.integers(0, len(lines) - 1))
            if kind == "duplicate":
                lines.insert(k, lines[j])
            elif kind == "swap":
                lines[j], lines[k] = lines[k], lines[j]
            else:
                lines[j] = draw(st.sampled_from(list(_INSERTS)))
            text = "\n".join(lines)
    return text


_INSERTS = (
    "=", "[", "]", "[[wheels]]", "[body]", "[motor]", "[wheels.motor]", "\n", '"', "nan",
    "-inf", "1e999", "0", "-1", "true", "x_m = 1", "radius_m = -0.01", "name = 3",
    "roller_angle_deg = 0", "schema_version = 2", "\ufeff", "\x00", "\\", ",", "\r\n",
)  # fmt: skip

VALID_ROBOT = (DATA / "asymmetric_robot.toml").read_text(encoding="utf-8")
VALID_TRAILER = (DATA / "trailer_mecanum_free.toml").read_text(encoding="utf-8")


# -- robot files --------------------------------------------------------------------------------


def test_the_valid_bases_are_valid():
    # The mutations start from files that read: a failure below is the mutation's doing.
    robot = parse_robot_toml(VALID_ROBOT, source="base.toml")
    assert parse_robot_toml(robot_to_toml(robot), source="again.toml") == robot
    parse_trailer_toml(VALID_TRAILER, source="base.toml")


@fuzz(300)
@given(st.text(max_size=300))
def test_robot_parser_random_text(text):
    only_input_errors(lambda: parse_robot_toml(text, source="fuzz.toml"))


@fuzz(300)
@given(_tables(ROBOT_KEYS))
def test_robot_parser_random_toml_documents(document):
    only_input_errors(lambda: parse_robot_toml(to_toml(document), source="fuzz.toml"))


@pytest.mark.slow
@fuzz(300)
@given(_robot_like())
def test_robot_parser_random_robot_like_tables(document):
    only_input_errors(lambda: parse_robot_toml(to_toml(document), source="fuzz.toml"))


@pytest.mark.slow
@fuzz(300)
@given(_robot_like(json_null=True))
def test_robot_from_dict_random_sidecar_tables(document):
    # robot_from_dict reads the "robot" of a JSON sidecar: JSON has null, TOML has not.
    only_input_errors(lambda: robot_from_dict(document, source="sidecar.json"))


@fuzz(400)
@given(mutated(VALID_ROBOT))
def test_robot_parser_mutations_of_a_valid_file(text):
    result = only_input_errors(lambda: parse_robot_toml(text, source="fuzz.toml"))
    if not isinstance(result, InputError):  # a mutation that still reads round-trips
        assert parse_robot_toml(robot_to_toml(result), source="again.toml") == result


# -- trailer files ------------------------------------------------------------------------------


@fuzz(200)
@given(st.text(max_size=300))
def test_trailer_parser_random_text(text):
    only_input_errors(lambda: parse_trailer_toml(text, source="fuzz.toml"))


@fuzz(300)
@given(
    st.fixed_dictionaries(
        {},
        optional={
            "schema_version": st.one_of(st.just(1), _scalars),
            "trailer": st.one_of(
                st.dictionaries(st.sampled_from(TRAILER_KEYS), _tables(TRAILER_KEYS)), _scalars
            ),
        },
    )
)
def test_trailer_parser_random_trailer_like_tables(document):
    only_input_errors(lambda: parse_trailer_toml(to_toml(document), source="fuzz.toml"))


@fuzz(300)
@given(mutated(VALID_TRAILER))
def test_trailer_parser_mutations_of_a_valid_file(text):
    only_input_errors(lambda: parse_trailer_toml(text, source="fuzz.toml"))


# -- expressions --------------------------------------------------------------------------------

TIMES = np.array([0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, -1e300, 2.0**1000])


def _parse_and_evaluate(text: str) -> None:
    e = parse_expression(text, name="--fuzz")
    e(TIMES)  # check=True: a non-finite value is an ExpressionError naming the time
    e.derivative(2)(TIMES)
    str(e.derivative())


@fuzz(500)
@given(st.text(alphabet="t0123456789.+-*/()eE ,sincoqrtalgxp_^[]'\"j%<>=:!@~#", max_size=60))
def test_expression_random_text(text):
    only_input_errors(lambda: _parse_and_evaluate(text))


@fuzz(200)
@given(st.text(max_size=40))
def test_expression_random_unicode(text):
    only_input_errors(lambda: _parse_and_evaluate(text))


_leaf = st.one_of(
    st.sampled_from(["t", "pi", "e", "tau", "0", "1", "2", "0.5", "1e308", "1e-308", "9" * 30]),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(["x", "__import__", "True", "None", "'s'", "1j", "..."]),
)
_names = st.sampled_from([*FUNCTIONS, "foo", "eval", "getattr"])
_binary = st.sampled_from(["+", "-", "*", "/", "**", "//", "%", "^", "<", " and ", "@"])


def _grow(inner):
    return st.one_of(
        st.tuples(inner, _binary, inner).map(lambda p: f"({p[0]}{p[1]}{p[2]})"),
        st.tuples(st.sampled_from(["-", "+", "~", "not "]), inner).map(lambda p: p[0] + p[1]),
        st.tuples(_names, st.lists(inner, max_size=3)).map(lambda p: f"{p[0]}({', '.join(p[1])})"),
        inner.map(lambda s: f"{s}.real"),
        inner.map(lambda s: f"{s}[0]"),
    )


@fuzz(500)
@given(st.recursive(_leaf, _grow, max_leaves=20))
def test_expression_random_syntax_trees(text):
    only_input_errors(lambda: _parse_and_evaluate(text))


# -- CSV files ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def scratch():
    with tempfile.TemporaryDirectory(prefix="mecanum-fuzz-") as d:
        yield Path(d)


@pytest.fixture(scope="module")
def valid_csv(scratch) -> str:
    """A CSV as mecanum writes it (floats, an integer flag column), written once."""
    path = scratch / "valid.csv"
    t = np.linspace(0.0, 1.0, 4)
    write_timeseries_csv(path, {"t_s": t, "x_m": t / 3, "slip1": np.array([0, 1, 0, 1])})
    assert read_timeseries_csv(path)["x_m"][1] == 1 / 9  # the base reads back exactly
    return path.read_text(encoding="ascii")


def _read_bytes(directory: Path, data: bytes) -> Any:
    path = directory / "fuzz.csv"
    path.write_bytes(data)
    return only_input_errors(lambda: read_timeseries_csv(path))


@fuzz(300)
@given(data=st.binary(max_size=300))
def test_csv_reader_random_bytes(scratch, data):
    _read_bytes(scratch, data)


_cells = st.one_of(
    st.floats().map(repr),
    st.sampled_from(["", " ", '"', '""', '"1"', "1,2", "nan", "inf", "-0", "1e999", "t_s", "é"]),
    st.text(max_size=5),
)


@fuzz(300)
@given(
    rows=st.lists(st.lists(_cells, max_size=4), max_size=6),
    newline=st.sampled_from(["\n", "\r\n", "\r"]),
)
def test_csv_reader_random_tables(scratch, rows, newline):
    text = newline.join(",".join(row) for row in rows)
    result = _read_bytes(scratch, text.encode("utf-8"))
    if isinstance(result, dict):  # what reads has one float64 column per header name
        lengths = {a.shape for a in result.values()}
        assert len(lengths) <= 1 and all(a.dtype == np.float64 for a in result.values())


@fuzz(300)
@given(data=st.data())
def test_csv_reader_mutations_of_a_valid_file(scratch, valid_csv, data):
    text = data.draw(mutated(valid_csv))
    _read_bytes(scratch, text.encode("utf-8", "surrogatepass"))


# -- the newer readers: scenario files, sweep specs, measured-run CSV logs ----------------------

CORPUS = Path(__file__).parents[1] / "bad_inputs"
VALID_SCENARIO = (CORPUS / "scenario" / "valid_scenario.toml").read_text(encoding="utf-8")
VALID_SWEEP = (CORPUS / "sweep" / "valid_sweep.toml").read_text(encoding="utf-8")
VALID_LOG = (CORPUS / "csv" / "valid_log.csv").read_text(encoding="utf-8")


def test_the_newer_valid_bases_are_valid(scratch):
    from mecanum.io.measured import read_measured_csv
    from mecanum.io.scenario import parse_scenario_toml
    from mecanum.io.sweep_spec import parse_sweep_toml

    parse_scenario_toml(VALID_SCENARIO, source="base.toml", base=scratch)
    parse_sweep_toml(VALID_SWEEP, source="base.toml", base_dir=scratch)
    path = scratch / "base.csv"
    path.write_text(VALID_LOG, encoding="utf-8")
    read_measured_csv(path)


@fuzz(200)
@given(st.one_of(st.text(max_size=200), mutated(VALID_SCENARIO)))
def test_scenario_parser_random_text_and_mutations(scratch, text):
    from mecanum.io.scenario import parse_scenario_toml

    only_input_errors(lambda: parse_scenario_toml(text, source="fuzz.toml", base=scratch))


@fuzz(200)
@given(st.one_of(st.text(max_size=200), mutated(VALID_SWEEP)))
def test_sweep_parser_random_text_and_mutations(scratch, text):
    from mecanum.io.sweep_spec import parse_sweep_toml

    only_input_errors(lambda: parse_sweep_toml(text, source="fuzz.toml", base_dir=scratch))


@fuzz(200)
@given(st.one_of(st.binary(max_size=200), mutated(VALID_LOG).map(lambda s: s.encode("utf-8"))))
def test_measured_csv_reader_random_bytes_and_mutations(scratch, data):
    from mecanum.io.measured import read_measured_csv

    path = scratch / "log.csv"
    path.write_bytes(data)
    only_input_errors(lambda: read_measured_csv(path))


# -- the command line ---------------------------------------------------------------------------

_COMMAND_WORDS = ["forward", "inverse", "layout", "trailer", "simulate", "roller-study"]
_FLAG_WORDS = [
    "--robot", "--rates", "--known", "--t-end", "--dt", "--t-start", "--x0", "--psi0", "--x",
    "--y", "--psi", "--method", "--step", "--rtol", "--torques", "--voltages", "--mu",
    "--trailer", "--analyze", "--scenario", "--beta0", "--theta0", "--json", "--deltas-deg",
    "--force", "--out", "--", "-h",
]  # fmt: skip
_VALUE_WORDS = [
    "0", "1", "-1", "0.5", "2", "5", "t", "-t", "sin(t)", "1/t", "log(t)", "nan", "inf", "1e-9",
    "rk4", "adaptive", "thesis", "kiwi", "x-drive", "nosuch", "", " ", "t.real", "9**9**9",
    str(DATA / "trailer_conventional_free.toml"), str(DATA / "kiwi_robot.toml"), "{out}",
]  # fmt: skip


@fuzz(150)
@given(
    command=st.sampled_from(_COMMAND_WORDS),
    words=st.lists(st.sampled_from(_FLAG_WORDS + _VALUE_WORDS), max_size=14),
)
def test_command_line_random_arguments(scratch, command, words):
    # Any argument list gives exit 0, 1 or 2 with its messages, never an internal error.
    # --t-end is capped so that a valid run stays short; outputs go to the scratch directory.
    import contextlib
    import io

    from mecanum.cli import main

    argv = [command, *(w.replace("{out}", str(scratch / "cli.csv")) for w in words)]
    argv = [
        a if a not in ("5", "2") or i == 0 or argv[i - 1] != "--t-end" else "1"
        for i, a in enumerate(argv)
    ]
    if "-h" in argv or "--help" in argv:
        return  # argparse prints help and exits 0: nothing to check
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = within(HANG_S, lambda: main([*argv, "--force"]))
    assert code in (0, 1, 2), (argv, code)
    assert "internal error" not in err.getvalue(), (argv, err.getvalue())
    assert "Traceback" not in err.getvalue()
    if code:
        lines = err.getvalue().splitlines()
        assert lines and all(line.startswith("mecanum: ") for line in lines), err.getvalue()
