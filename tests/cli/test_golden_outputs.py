"""The command line's outputs stay what they were: CSVs, sidecars, printed lines, messages.

Refactoring the layers under the commands (jobs, integrators, the trailer package) must not
change a single output byte. ``tests/data/golden/`` holds what each command below wrote when
the goldens were recorded: the CSV files byte for byte, the sidecars (less ``created_utc``,
the one field that records when rather than what), stdout and stderr with the run's
directories replaced by placeholders. Every case runs again and is compared.

The comparison is exact. Float formatting goes through ``repr`` (shortest round trip), so
the bytes are a function of the computed doubles only; those depend on numpy and scipy's
builds. ``manifest.json`` records the versions the goldens were made with: on other
versions the CSVs are compared as numbers to :data:`OTHER_BUILD` instead of as bytes, and the
texts still exactly.

Record again (after a deliberate change of an output, said in the CHANGELOG)::

    MECANUM_RECORD_GOLDEN=1 .venv/bin/python -m pytest tests/cli/test_golden_outputs.py
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
import scipy

from mecanum.cli import main

HERE = Path(__file__).parents[1]
GOLDEN = HERE / "data" / "golden"
DATA = HERE / "data"
ROOT = HERE.parent
EXAMPLES = ROOT / "examples"
RECORD = os.environ.get("MECANUM_RECORD_GOLDEN") == "1"
#: Fields of a sidecar that record when the run was made, not what it computed.
TIME_FIELDS = {"created_utc"}
#: Another numpy/scipy build may round the last bit of a long computation differently
#: (fused multiply-adds, another BLAS kernel): relative agreement to 1e-9 of each
#: column's scale is then what "the same output" can mean.
OTHER_BUILD = 1e-9

RUN = "--t-end 2 --dt 0.1"
OUT = "--out {o}/a.csv"
FREE = "--trailer {data}/trailer_conventional_free.toml"
FIXED = "--trailer {data}/trailer_conventional_fixed.toml"
MASSIVE = "--trailer {data}/trailer_conventional_fixed_massive.toml --dynamics"
TR_RATES = "--rates 0.5*t 0.5*t 0.5*t 0.05*t --known 1 2 3 5"

#: (id, command line, expected exit code). Placeholders: {o} the output directory, {data}
#: tests/data, {examples} the examples directory. No argument holds a space.
COMMANDS: list[tuple[str, str, int]] = [
    ("forward", f"forward --rates 0 sin(t) cos(t) {RUN} {OUT}", 0),
    ("forward-rk4", f"forward --rates 0 t t {RUN} --method rk4 --step 0.01 {OUT}", 0),
    (
        "forward-known-offset",
        f"forward --rates -0.5+0.1*t -t 2 --known 4 2 3 --x0 -0.5 --psi0 -1 --t-end 5 "
        f"--dt 0.5 {OUT}",
        0,
    ),
    ("forward-kiwi", f"forward --robot kiwi --rates 1 0 -1 {RUN} {OUT}", 0),
    ("inverse", f"inverse --x cos(2*t) --y sin(t) {RUN} {OUT}", 0),
    (
        "inverse-kiwi-psi",
        f"inverse --robot kiwi --x 0.5*cos(t) --y 0.5*sin(t) --psi t {RUN} {OUT}",
        0,
    ),
    ("simulate-voltages-mu", f"simulate --voltages 3 -1 2*sin(t) 1 --mu 0.5 {RUN} {OUT}", 0),
    (
        "simulate-torques-rk4",
        f"simulate --torques 1e-4 2e-4 1e-4*t 0 {RUN} --method rk4 --step 0.01 {OUT}",
        0,
    ),
    (
        "simulate-slip",
        f"simulate --torques 1e-3*t 1e-3*t 1e-3*t 1e-3*t --mu 0.2 --t-end 4 --dt 0.05 {OUT}",
        0,
    ),
    (
        "simulate-nexus-spin",
        f"simulate --robot nexus100 --voltages 12 -12 12 -12 --psidot0 0.5 --xdot0 0.1 {RUN} {OUT}",
        0,
    ),
    (
        "allocate-voltage",
        f"allocate --x cos(2*t) --y sin(t) --psi 0.3*sin(t) {RUN} --objective voltage {OUT}",
        0,
    ),
    (
        "allocate-scaled",
        f"allocate --x cos(2*t) --y sin(t) --t-end 6.283185307179586 --dt 0.05 "
        f"--scale-to-limits {OUT}",
        0,
    ),
    (
        "allocate-no-limits",
        f"allocate --x cos(2*t) --y sin(t) --psi 0.3*sin(t) {RUN} --no-limits {OUT}",
        0,
    ),
    (
        "allocate-power-nexus",
        f"allocate --robot nexus100 --x cos(2*t) --y sin(t) --objective power --max-current 2 "
        f"--mu 0.5 {RUN} {OUT}",
        0,
    ),
    ("allocate-closed-loop", f"allocate --x 0.1*t --y 0.05*sin(t) {RUN} --closed-loop {OUT}", 0),
    ("trailer-free", f"trailer {FREE} {TR_RATES} --beta0 0.4 --theta0 0.1 {RUN} {OUT}", 0),
    (
        "trailer-fixed-rk4",
        f"trailer {FIXED} --rates 0.5*t 0.5*t 0.5*t --known 1 2 3 --theta0 0.5 {RUN} "
        f"--method rk4 --step 0.01 {OUT}",
        0,
    ),
    ("trailer-singular", f"trailer {FREE} {TR_RATES} --t-end 12 --dt 0.1 {OUT}", 1),
    ("trailer-analyze-free", f"trailer {FREE} --analyze", 0),
    (
        "trailer-analyze-mecanum",
        "trailer --trailer {data}/trailer_mecanum_free.toml --analyze --known 1 2 3 5 6",
        0,
    ),
    (
        "towing-torques",
        f"trailer {MASSIVE} --torques 1e-4 1e-4 1e-4 1e-4 --bearing-friction 1e-5 --theta0 0.5 "
        f"--t-end 1 --dt 0.1 {OUT}",
        0,
    ),
    (
        "towing-voltages",
        f"trailer {MASSIVE} --voltages 1 1 1 1 --xdot0 0.01 --t-end 1 --dt 0.1 {OUT}",
        0,
    ),
    ("layout-thesis", "layout --robot thesis", 0),
    ("layout-kiwi-json", "layout --robot kiwi --json", 0),
    ("roller-study", "roller-study --deltas-deg 30 45 60 --out {o}/r.csv", 0),
    ("equations-latex", "equations --format latex --out {o}/eq.tex", 0),
    (
        "mounting-swapped",
        "mounting --robot thesis --log {data}/measured/swapped_2_3.csv --json",
        3,  # the check ran and found a fault
    ),
    (
        "verify-calibrate",
        "verify --robot thesis --log {data}/measured/calibration_run.csv --calibrate --out {o}/v",
        0,
    ),
]
#: Every scenario example (the sweep specifications excepted) through ``mecanum run --json``.
COMMANDS += [
    (f"run-{p.stem}", f"run {{examples}}/{p.name} --out {{o}}/run --json", 0)
    for p in sorted(EXAMPLES.glob("*.toml"))
    if not p.name.startswith("sweep-")
]
#: Files whose bytes are not a function of the computation alone (PNG and HTML embed the
#: plotting libraries' versions and fonts): present, but not compared.
NOT_COMPARED = (".png", ".svg", ".pdf", ".html", ".gif", ".mp4")


def _fill(text: str, out: Path) -> str:
    return (
        text.replace("{o}", str(out))
        .replace("{data}", str(DATA))
        .replace("{examples}", str(EXAMPLES))
    )


def _unfill(text: str, out: Path) -> str:
    return (
        text.replace(str(out), "{o}")
        .replace(str(DATA), "{data}")
        .replace(str(EXAMPLES), "{examples}")
    )


def _normalise_json(value, out: Path):
    if isinstance(value, dict):
        return {k: _normalise_json(v, out) for k, v in value.items() if k not in TIME_FIELDS}
    if isinstance(value, list):
        return [_normalise_json(v, out) for v in value]
    if isinstance(value, str):
        return _unfill(value, out)
    return value


def _outputs(argv: list[str], out: Path, capsys, monkeypatch) -> dict[str, str]:
    """Every output of one command as text: files under ``out``, stdout, stderr, exit code."""
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    out.mkdir()
    code = main([_fill(a, out) for a in argv.split()])
    captured = capsys.readouterr()
    result = {
        "<exit>": str(code),
        "<stdout>": _unfill(captured.out, out),
        "<stderr>": _unfill(captured.err, out),
    }
    for path in sorted(p for p in out.rglob("*") if p.is_file()):
        name = str(path.relative_to(out))
        if name.endswith(NOT_COMPARED):
            result[name] = "<not compared>"
        elif name.endswith(".json"):
            data = _normalise_json(json.loads(path.read_text(encoding="utf-8")), out)
            result[name] = json.dumps(data, indent=1, sort_keys=True, ensure_ascii=False)
        else:
            result[name] = _unfill(path.read_text(encoding="utf-8"), out)
    return result


def _versions() -> dict[str, str]:
    return {"numpy": np.__version__, "scipy": scipy.__version__}


def _same_numbers(expected: str, got: str) -> bool:
    """Two CSV texts with the same header and numbers equal to :data:`OTHER_BUILD`."""
    a = list(csv.reader(io.StringIO(expected)))
    b = list(csv.reader(io.StringIO(got)))
    if not a or not b or a[0] != b[0] or len(a) != len(b):
        return False
    try:
        x = np.array(a[1:], dtype=float)
        y = np.array(b[1:], dtype=float)
    except ValueError:
        return expected == got
    scale = np.maximum(np.max(np.abs(x), axis=0, initial=0.0), 1e-300)
    return bool(np.all(np.abs(x - y) <= OTHER_BUILD * scale))


@pytest.mark.parametrize("argv,code", [c[1:] for c in COMMANDS], ids=[c[0] for c in COMMANDS])
def test_command_output_is_unchanged(argv, code, request, tmp_path, capsys, monkeypatch):
    case = request.node.callspec.id
    got = _outputs(argv, tmp_path / "o", capsys, monkeypatch)
    assert got["<exit>"] == str(code), got["<stderr>"]
    path = GOLDEN / f"{case}.json"
    if RECORD:
        GOLDEN.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(got, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        (GOLDEN / "manifest.json").write_text(json.dumps(_versions(), indent=1) + "\n")
        return
    expected = json.loads(path.read_text(encoding="utf-8"))
    same_build = json.loads((GOLDEN / "manifest.json").read_text()) == _versions()
    assert sorted(got) == sorted(expected), "a different set of files"
    for name, text in expected.items():
        if name.endswith(".csv") and not same_build:
            assert _same_numbers(text, got[name]), f"{case}: {name} differs beyond {OTHER_BUILD}"
            continue
        if name == "<stdout>" and not same_build:
            # numbers printed in lines may differ in their last digits on another build
            norm = re.compile(r"\d\.\d{6,}(e[-+]?\d+)?")
            assert norm.sub("#", got[name]) == norm.sub("#", text), f"{case}: stdout differs"
            continue
        assert got[name] == text, f"{case}: {name} differs from the golden output"
