"""Determinism (issue 9, part 7): identical inputs give bit-identical outputs.

Every command that writes is run twice with the same arguments; the CSV files (and the
figures and texts) of the two runs must be equal byte for byte. The sidecars are equal
except ``created_utc``, the one field that must differ between two runs at different
times; with ``SOURCE_DATE_EPOCH`` set (the reproducible-builds convention) it is that
time, and the sidecars are equal byte for byte too.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mecanum.cli import main

DATA = Path(__file__).parents[1] / "data"
TRAILER_FIXED = str(DATA / "trailer_conventional_fixed.toml")
TRAILER_FREE = str(DATA / "trailer_conventional_free.toml")
TRAILER_MASSIVE = str(DATA / "trailer_conventional_fixed_massive.toml")
#: The one sidecar field that records when, not what (docs/formats.md).
TIME_FIELDS = {"created_utc"}

RUN = ["--t-end", "2", "--dt", "0.1"]
COMMANDS = [
    ("forward", ["forward", "--rates", "0", "sin(t)", "cos(t)", *RUN, "--out", "{o}/a.csv"]),
    (
        "forward-rk4",
        [
            "forward",
            "--rates",
            "0",
            "t",
            "t",
            *RUN,
            "--method",
            "rk4",
            "--step",
            "0.01",
            "--out",
            "{o}/a.csv",
        ],
    ),
    ("inverse", ["inverse", "--x", "cos(2*t)", "--y", "sin(t)", *RUN, "--out", "{o}/a.csv"]),
    (
        "simulate",
        [
            "simulate",
            "--voltages",
            "3",
            "-1",
            "2*sin(t)",
            "1",
            "--mu",
            "0.5",
            *RUN,
            "--out",
            "{o}/a.csv",
        ],
    ),
    (
        "simulate-compiled-rk4",
        [
            "simulate",
            "--torques",
            "1e-4",
            "2e-4",
            "1e-4*t",
            "0",
            *RUN,
            "--method",
            "rk4",
            "--step",
            "0.01",
            "--out",
            "{o}/a.csv",
        ],
    ),
    (
        "allocate",
        [
            "allocate",
            "--x",
            "cos(2*t)",
            "--y",
            "sin(t)",
            "--psi",
            "0.3*sin(t)",
            *RUN,
            "--objective",
            "voltage",
            "--out",
            "{o}/a.csv",
        ],
    ),
    (
        "allocate-closed-loop",
        [
            "allocate",
            "--x",
            "0.1*t",
            "--y",
            "0.05*sin(t)",
            *RUN,
            "--closed-loop",
            "--out",
            "{o}/a.csv",
        ],
    ),
    (
        "trailer",
        [
            "trailer",
            "--trailer",
            TRAILER_FREE,
            "--rates",
            "0.5*t",
            "0.5*t",
            "0.5*t",
            "0.05*t",
            "--known",
            "1",
            "2",
            "3",
            "5",
            "--beta0",
            "0.4",
            "--theta0",
            "0.1",
            *RUN,
            "--out",
            "{o}/a.csv",
        ],
    ),
    (
        "trailer-dynamics",
        [
            "trailer",
            "--trailer",
            TRAILER_MASSIVE,
            "--dynamics",
            "--torques",
            "1e-4",
            "1e-4",
            "1e-4",
            "1e-4",
            "--theta0",
            "0.5",
            *RUN,
            "--out",
            "{o}/a.csv",
        ],
    ),
    (
        "roller-study",
        ["roller-study", "--deltas-deg", "30", "45", "--out", "{o}/r.csv", "--figure", "{o}/r.svg"],
    ),
    ("roller-study-png", ["roller-study", "--deltas-deg", "45", "--figure", "{o}/r.png"]),
    ("roller-study-pdf", ["roller-study", "--deltas-deg", "60", "--figure", "{o}/r.pdf"]),
    ("equations", ["equations", "--format", "latex", "--out", "{o}/eq.tex"]),
]


def _run(argv: list[str], out: Path, capsys) -> dict[str, bytes]:
    out.mkdir()
    code = main([a.replace("{o}", str(out)) for a in argv])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    files = {p.name: p.read_bytes() for p in sorted(out.iterdir())}
    files["<stdout>"] = captured.out.replace(str(out), "{o}").encode()
    return files


def _twice(argv, tmp_path, capsys):
    # The same output path both times (the sidecar records the command line): the first
    # run's files are read, then removed, then the second run writes them again.
    out = tmp_path / "out"
    first = _run(argv, out, capsys)
    for p in out.iterdir():
        p.unlink()
    out.rmdir()
    second = _run(argv, out, capsys)
    return first, second


def _sidecars(files: dict[str, bytes]) -> dict[str, dict]:
    return {k: json.loads(v) for k, v in files.items() if k.endswith(".json")}


@pytest.mark.slow
@pytest.mark.parametrize("argv", [c[1] for c in COMMANDS], ids=[c[0] for c in COMMANDS])
def test_two_runs_are_bit_identical_but_for_the_creation_time(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.delenv("SOURCE_DATE_EPOCH", raising=False)
    first, second = _twice(argv, tmp_path, capsys)
    assert sorted(first) == sorted(second)
    for name in first:
        if not name.endswith(".json"):
            assert first[name] == second[name], f"{name} differs between two identical runs"
    for name, a in _sidecars(first).items():
        b = _sidecars(second)[name]
        assert set(a) == set(b)
        differ = {k for k in a if a[k] != b[k]}
        assert differ <= TIME_FIELDS, differ


@pytest.mark.slow
@pytest.mark.parametrize("argv", [c[1] for c in COMMANDS[:4]], ids=[c[0] for c in COMMANDS[:4]])
def test_source_date_epoch_makes_the_sidecars_identical_too(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    first, second = _twice(argv, tmp_path, capsys)
    assert first == second
    for side in _sidecars(first).values():
        assert side["created_utc"] == "2023-11-14T22:13:20Z"  # 1.7e9 s after 1970-01-01


def test_layout_json_is_identical(capsys):
    outputs = []
    for _ in range(2):
        assert main(["layout", "--robot", "kiwi", "--json"]) == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1]
    json.loads(outputs[0])


CORPUS = Path(__file__).parents[1] / "bad_inputs"
SCENARIO = str(CORPUS / "scenario" / "valid_scenario.toml")
SWEEP = str(CORPUS / "sweep" / "valid_sweep.toml")
LOG = str(CORPUS / "csv" / "valid_log.csv")
DIRECTORY_COMMANDS = [
    ("run", ["run", SCENARIO, "--out", "{o}/d"]),
    ("verify", ["verify", "--robot", "thesis", "--log", LOG, "--out", "{o}/d"]),
    ("report", ["report", LOG, "--out", "{o}/r.html"]),
    ("animate", ["animate", "{i}/f.csv", "--out", "{o}/a.gif", "--duration", "1"]),
    ("sweep", ["sweep", SWEEP, "--out", "{o}/d", "--workers", "1"]),
]


def _tree(directory: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(directory)): p.read_bytes()
        for p in sorted(directory.rglob("*"))
        if p.is_file()
    }


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv", [c[1] for c in DIRECTORY_COMMANDS], ids=[c[0] for c in DIRECTORY_COMMANDS]
)
def test_reports_figures_and_sweeps_are_bit_identical(tmp_path, capsys, monkeypatch, argv):
    # Whole output trees: CSV, sidecars, JSON metrics, PNG/GIF figures, HTML reports.
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    given = tmp_path / "in"  # a result to animate, with its sidecar
    given.mkdir()
    assert (
        main(["forward", "--rates", "1", "2", "sin(t)", *RUN, "--out", str(given / "f.csv")]) == 0
    )
    trees = []
    for k in range(2):
        out = tmp_path / "out"
        out.mkdir()
        code = main([a.replace("{o}", str(out)).replace("{i}", str(given)) for a in argv])
        assert code == 0, capsys.readouterr().err
        capsys.readouterr()
        trees.append(_tree(out))
        out.rename(tmp_path / f"run{k}")
    assert trees[0], "the command wrote nothing"
    assert sorted(trees[0]) == sorted(trees[1])
    differ = [name for name in trees[0] if trees[0][name] != trees[1][name]]
    assert not differ, differ
