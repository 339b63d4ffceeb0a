"""Safe outputs (issue 9, part 5): atomic, never replacing without --force, only where asked.

* Atomicity is shown by fault injection: a write that fails half way (a value that cannot
  be formatted, a rename that fails, an interrupt) leaves no file and no temporary file,
  and an older file of the same name byte for byte intact.
* ``--force``: for every command that writes, an existing output is refused (exit 2, the
  file unchanged) and replaced with ``--force``.
* Paths: a command writes exactly the files it names, inside the directory asked for;
  names taken from inputs (a robot called ``../../x``) never become paths.
* The sidecar agrees with its CSV: the header (``columns``), the row count (``rows``) and
  the SHA-256 of the bytes (``csv_sha256``), recomputed here with :mod:`hashlib`.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

from mecanum.cli import main
from mecanum.io import atomic, results
from mecanum.io.results import read_sidecar, read_timeseries_csv, write_timeseries_csv

DATA = Path(__file__).parents[1] / "data"
CORPUS = Path(__file__).parents[1] / "bad_inputs"
TRAILER_FIXED = str(DATA / "trailer_conventional_fixed.toml")
TRAILER_MASSIVE = str(DATA / "trailer_conventional_fixed_massive.toml")


def snapshot(directory: Path) -> dict[str, bytes]:
    """Every file under ``directory``, hidden ones included, with its bytes."""
    return {
        str(p.relative_to(directory)): p.read_bytes()
        for p in sorted(directory.rglob("*"))
        if p.is_file()
    }


# -- atomic writes ----------------------------------------------------------------------------


@pytest.fixture
def old_files(tmp_path):
    """An earlier run's CSV and sidecar, whose bytes must survive a failed write."""
    out = tmp_path / "run.csv"
    write_timeseries_csv(out, {"t_s": [0.0, 1.0], "x_m": [0.0, 0.5]}, {"command": ["old"]})
    return out, snapshot(tmp_path)


class Boom(Exception):
    pass


def test_a_write_that_fails_half_way_leaves_the_old_files_intact(tmp_path, old_files, monkeypatch):
    out, before = old_files
    calls = [0]
    real_format = results._float_row_pieces

    def failing_format(block):  # formats the first chunks, then fails inside the sixth
        calls[0] += 1
        if calls[0] > 5:
            raise Boom("disk on fire")
        return real_format(block)

    monkeypatch.setattr(results, "_CHUNK_ROWS", 10)
    monkeypatch.setattr(results, "_float_row_pieces", failing_format)
    t = np.linspace(0.0, 1.0, 100)
    with pytest.raises(Boom):
        write_timeseries_csv(out, {"t_s": t, "x_m": 2 * t})
    assert calls[0] > 5  # the failure happened after bytes had been written
    assert snapshot(tmp_path) == before  # no new file, no temporary file, the old ones intact


def test_a_failed_rename_rolls_the_group_back(tmp_path, old_files, monkeypatch):
    # The CSV is renamed into place, then renaming the sidecar fails: the old CSV must come
    # back, so that the pair is never a new CSV with an old sidecar.
    out, before = old_files
    real_replace = os.replace
    renames = [0]

    def replace(src, dst):
        if str(src).endswith(".tmp"):
            renames[0] += 1
            if renames[0] == 2:
                raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(OSError, match="No space left"):
        write_timeseries_csv(out, {"t_s": [0.0, 2.0], "x_m": [9.0, 9.0]})
    assert renames[0] == 2
    assert snapshot(tmp_path) == before


def test_an_interrupt_while_writing_leaves_nothing(tmp_path, monkeypatch):
    def interrupted(fh):
        fh.write(b"t_s\n0.0\n")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic.write_together({tmp_path / "a.csv": interrupted, tmp_path / "a.csv.json": b"{}"})
    assert snapshot(tmp_path) == {}


def test_a_sidecar_json_cannot_hold_fails_before_any_file_is_touched(tmp_path, old_files):
    out, before = old_files
    with pytest.raises(ValueError):
        write_timeseries_csv(out, {"t_s": [0.0]}, {"checks": {"error": float("nan")}})
    assert snapshot(tmp_path) == before


def test_cli_write_failure_is_exit_2_naming_out_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    def no_space(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", no_space)
    out = tmp_path / "a.csv"
    code = main(
        ["forward", "--rates", "0", "t", "t", "--t-end", "1", "--dt", "0.5", "--out", str(out)]
    )
    err = capsys.readouterr().err
    assert code == 2, err
    assert f"--out {out}: cannot write: No space left on device" in err
    assert snapshot(tmp_path) == {}


# -- --force, for every command that writes ---------------------------------------------------

RUN = ["--t-end", "1", "--dt", "0.5"]
WRITERS = [
    # id, argv with {out}, files the command writes (relative to tmp)
    (
        "forward",
        ["forward", "--rates", "0", "t", "t", *RUN, "--out", "{out}/a.csv"],
        ["a.csv", "a.csv.json"],
    ),
    (
        "inverse",
        ["inverse", "--x", "0.1*t", "--y", "0", *RUN, "--out", "{out}/a.csv"],
        ["a.csv", "a.csv.json"],
    ),
    (
        "simulate",
        ["simulate", "--torques", "1e-4", "1e-4", "1e-4", "1e-4", *RUN, "--out", "{out}/a.csv"],
        ["a.csv", "a.csv.json"],
    ),
    (
        "allocate",
        ["allocate", "--x", "0.1*t", "--y", "0", *RUN, "--out", "{out}/a.csv"],
        ["a.csv", "a.csv.json"],
    ),
    (
        "trailer",
        [
            "trailer",
            "--trailer",
            TRAILER_FIXED,
            "--rates",
            "1",
            "1",
            "1",
            "--known",
            "1",
            "2",
            "3",
            *RUN,
            "--out",
            "{out}/a.csv",
        ],
        ["a.csv", "a.csv.json"],
    ),
    (
        "trailer-dynamics",
        [
            "trailer",
            "--trailer",
            TRAILER_MASSIVE,
            "--dynamics",
            "--x",
            "0.1*t",
            "--y",
            "0",
            *RUN,
            "--out",
            "{out}/a.csv",
        ],
        ["a.csv", "a.csv.json"],
    ),
    (
        "roller-study-csv",
        ["roller-study", "--deltas-deg", "45", "--out", "{out}/r.csv"],
        ["r.csv", "r.csv.json"],
    ),
    (
        "roller-study-figure",
        ["roller-study", "--deltas-deg", "45", "--figure", "{out}/r.svg"],
        ["r.svg"],
    ),
    ("equations", ["equations", "--out", "{out}/eq.md"], ["eq.md"]),
    (
        "run",
        ["run", str(CORPUS / "scenario" / "valid_scenario.toml"), "--out", "{out}"],
        ["figure-2.4.csv", "figure-2.4.csv.json"],
    ),
    (
        "verify",
        [
            "verify",
            "--robot",
            "thesis",
            "--log",
            str(CORPUS / "csv" / "valid_log.csv"),
            "--out",
            "{out}",
        ],
        ["error.png", "metrics.json", "odometry.csv", "path.png", "report.html", "slip.png"],
    ),
    (
        "report",
        ["report", str(CORPUS / "csv" / "valid_log.csv"), "--out", "{out}/r.html"],
        ["r.html"],
    ),
]


def _argv(argv: list[str], out: Path) -> list[str]:
    return [a.replace("{out}", str(out)) for a in argv]


@pytest.mark.slow
@pytest.mark.parametrize(("argv", "written"), [w[1:] for w in WRITERS], ids=[w[0] for w in WRITERS])
def test_existing_outputs_are_refused_then_replaced_with_force(
    tmp_path, capsys, monkeypatch, argv, written
):
    monkeypatch.chdir(tmp_path)  # a file written to the working directory would show too
    for name in written:  # every output exists already, e.g. from an earlier run
        (tmp_path / name).write_bytes(b"earlier results\n")
    before = snapshot(tmp_path)
    code = main(_argv(argv, tmp_path))
    err = capsys.readouterr().err
    assert code == 2, err
    assert "exists already; give --force to replace it" in err
    assert snapshot(tmp_path) == before

    code = main([*_argv(argv, tmp_path), "--force"])
    err = capsys.readouterr().err
    assert code == 0, err
    after = snapshot(tmp_path)
    assert sorted(after) == sorted(written)  # the named files, nothing else, no temporaries
    assert all(after[name] != b"earlier results\n" for name in written)


@pytest.mark.slow
@pytest.mark.parametrize("which", [0, 1], ids=["csv-exists", "sidecar-exists"])
def test_one_file_of_the_pair_is_enough_to_refuse(tmp_path, capsys, which):
    names = ["a.csv", "a.csv.json"]
    (tmp_path / names[which]).write_text("earlier\n")
    before = snapshot(tmp_path)
    code = main(_argv(WRITERS[0][1], tmp_path))
    assert code == 2
    assert names[which] in capsys.readouterr().err
    assert snapshot(tmp_path) == before


# -- only where asked ---------------------------------------------------------------------------


def test_a_robot_named_like_a_path_never_becomes_one(tmp_path, capsys):
    robot = (DATA / "thesis_robot.toml").read_text(encoding="utf-8")
    robot = robot.replace('name = "thesis"', 'name = "../../escape/x"')
    work = tmp_path / "a" / "b"
    out = work / "out"
    out.mkdir(parents=True)
    (work / "r.toml").write_text(robot, encoding="utf-8")
    before = snapshot(tmp_path)
    code = main(
        [
            "simulate",
            "--robot",
            str(work / "r.toml"),
            "--torques",
            "1e-4",
            "1e-4",
            "1e-4",
            "1e-4",
            *RUN,
            "--out",
            str(out / "run.csv"),
        ]
    )
    assert code == 0, capsys.readouterr().err
    after = snapshot(tmp_path)
    new = sorted(set(after) - set(before))
    assert new == ["a/b/out/run.csv", "a/b/out/run.csv.json"]
    assert read_sidecar(out / "run.csv")["robot"]["name"] == "../../escape/x"  # data, not path


@pytest.mark.slow
def test_demo_writes_only_inside_its_directory(demo_build):
    # demo_build (tests/conftest.py) ran `mecanum demo --out PARENT/report` in an empty PARENT.
    tmp_path = demo_build.parent
    written = snapshot(tmp_path)
    assert written and all(name.startswith("report/") for name in written), sorted(written)
    assert not [n for n in written if Path(n).name.startswith(".")]  # no temporary left
    for name in written:
        if name.endswith(".csv"):
            assert_sidecar_matches(tmp_path / name)


# -- the sidecar describes its CSV --------------------------------------------------------------


def assert_sidecar_matches(csv: Path) -> None:
    side = json.loads(csv.with_name(csv.name + ".json").read_text(encoding="utf-8"))
    data = csv.read_bytes()
    header = data.split(b"\n", 1)[0].decode("ascii").split(",")
    body = data.split(b"\n")[1:]
    assert side["csv"] == csv.name
    assert side["columns"] == header
    assert side["rows"] == len([line for line in body if line])
    assert side["csv_sha256"] == hashlib.sha256(data).hexdigest()


@pytest.mark.parametrize("rows", [0, 1, 7, 45_001])  # 45_001: three write chunks
def test_sidecar_matches_the_csv(tmp_path, rows):
    t = np.arange(rows) * 0.1
    out = tmp_path / "s.csv"
    write_timeseries_csv(out, {"t_s": t, "x_m": np.sin(t), "slip1": (t > 1).astype(int)})
    assert_sidecar_matches(out)
    back = read_timeseries_csv(out)
    assert np.array_equal(back["x_m"], np.sin(t))  # bit-exact round trip


def test_a_changed_csv_no_longer_matches_its_checksum(tmp_path):
    out = tmp_path / "s.csv"
    write_timeseries_csv(out, {"t_s": [0.0, 0.1], "x_m": [0.0, 1.0]})
    out.write_bytes(out.read_bytes().replace(b"1.0", b"1.5"))
    with pytest.raises(AssertionError):
        assert_sidecar_matches(out)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "written"),
    [w[1:] for w in WRITERS if w[2][0].endswith(".csv")],
    ids=[w[0] for w in WRITERS if w[2][0].endswith(".csv")],
)
def test_every_command_writes_a_sidecar_that_matches(tmp_path, capsys, argv, written):
    code = main(_argv(argv, tmp_path))
    assert code == 0, capsys.readouterr().err
    assert_sidecar_matches(tmp_path / written[0])
