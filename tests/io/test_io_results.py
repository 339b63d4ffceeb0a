"""Time-series CSV and sidecar (docs/formats.md): bit-exact round trips, atomicity, messages."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import mecanum
from mecanum import DataFormatError, ShapeError, preset
from mecanum.io import atomic, results
from mecanum.io.atomic import atomic_write_bytes, atomic_write_text, write_together
from mecanum.io.results import (
    read_sidecar,
    read_timeseries_csv,
    robot_to_dict,
    sidecar_path,
    write_timeseries_csv,
)
from mecanum.io.robot_file import robot_from_dict


def bits(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def awkward_floats(n: int, seed: int) -> np.ndarray:
    """Random float64 bit patterns over the whole range, plus hand-picked hard cases."""
    rng = np.random.default_rng(seed)
    raw = rng.integers(0, 2**64, size=n, dtype=np.uint64).view(np.float64)
    raw = raw[np.isfinite(raw)]
    special = np.array(
        [
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            2.2250738585072014e-308,
            1.7976931348623157e308,
            0.1,
            1 / 3,
            1e16,
            1e-5,
            123456789.123456789,
            -np.pi,
            np.inf,
            -np.inf,
        ]
    )
    return np.concatenate([special, raw, rng.standard_normal(n) * 10.0 ** rng.integers(-30, 30, n)])


def test_csv_round_trip_is_bit_exact(tmp_path):
    values = awkward_floats(5000, seed=1)
    n = values.size // 3
    columns = {
        "t_s": np.arange(n) * 0.1,
        "x_m": values[:n],
        "y_m": values[n : 2 * n],
        "psi_rad": values[2 * n : 3 * n],
    }
    path = tmp_path / "run.csv"
    write_timeseries_csv(path, columns, {"command": "test"})
    back = read_timeseries_csv(path)
    assert list(back) == list(columns)
    for name, col in columns.items():
        np.testing.assert_array_equal(bits(back[name]), bits(col))


def test_csv_round_trip_across_write_chunks(tmp_path, monkeypatch):
    monkeypatch.setattr(results, "_CHUNK_ROWS", 7)
    t = np.linspace(0.0, 1.0, 50)
    path = tmp_path / "run.csv"
    write_timeseries_csv(path, {"t_s": t, "x_m": np.sin(t)})
    back = read_timeseries_csv(path)
    assert len(path.read_text().splitlines()) == 51
    np.testing.assert_array_equal(bits(back["x_m"]), bits(np.sin(t)))


def test_csv_text_layout(tmp_path):
    path = tmp_path / "run.csv"
    write_timeseries_csv(path, {"t_s": [0.0, 0.5], "n": np.array([1, 2]), "b": [True, False]})
    # Integer and boolean columns (flags such as slip{i}) are written as integers.
    assert path.read_text() == "t_s,n,b\n0.0,1,1\n0.5,2,0\n"


def test_zero_rows(tmp_path):
    path = tmp_path / "empty.csv"
    write_timeseries_csv(path, {"t_s": np.array([]), "x_m": []})
    assert path.read_text() == "t_s,x_m\n"
    back = read_timeseries_csv(path)
    assert back["t_s"].shape == (0,) and read_sidecar(path)["rows"] == 0


def test_sidecar_is_consistent_with_the_csv(tmp_path):
    robot = preset("thesis")
    path = tmp_path / "run.csv"
    cols = {"t_s": np.linspace(0, 1, 11), "x_m": np.zeros(11), "phi1_rad": np.ones(11)}
    side = write_timeseries_csv(
        path,
        cols,
        {
            "command": ["mecanum", "forward"],
            "robot": robot_to_dict(robot),
            "solver": {"method": "DOP853", "rtol": np.float64(1e-12), "atol": np.array([1e-15])},
            "columns": ["ignored"],
            "rows": -1,
        },
    )
    assert side == sidecar_path(path) == tmp_path / "run.csv.json"
    meta = json.loads(side.read_text(encoding="utf-8"))
    assert meta["columns"] == list(cols) == path.read_text().splitlines()[0].split(",")
    assert meta["rows"] == 11 == len(path.read_text().splitlines()) - 1
    assert meta["mecanum_version"] == mecanum.__version__
    assert meta["command"] == ["mecanum", "forward"]
    assert meta["created_utc"].endswith("Z") and meta["csv"] == "run.csv"
    assert meta["solver"] == {"method": "DOP853", "rtol": 1e-12, "atol": [1e-15]}
    assert robot_from_dict(meta["robot"], source="sidecar") == robot
    assert read_sidecar(path) == meta == read_sidecar(side)
    assert side.read_text(encoding="utf-8").startswith('{\n  "schema_version": 1,')


def test_sidecar_defaults_command_to_null(tmp_path):
    write_timeseries_csv(tmp_path / "a.csv", {"t_s": [0.0]})
    assert read_sidecar(tmp_path / "a.csv")["command"] is None


# -- atomicity ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "error"),
    [
        (object(), TypeError),
        ({1, 2}, TypeError),
        (float("nan"), ValueError),
        (np.array([1.0, np.inf]), ValueError),
    ],
)
def test_a_sidecar_json_cannot_hold_leaves_no_file(tmp_path, value, error):
    with pytest.raises(error):
        write_timeseries_csv(tmp_path / "run.csv", {"t_s": [0.0, 1.0]}, {"bad": value})
    assert list(tmp_path.iterdir()) == []


def test_a_failure_while_writing_the_csv_leaves_no_file(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(results.np, "column_stack", broken)
    with pytest.raises(OSError, match="No space left"):
        write_timeseries_csv(tmp_path / "run.csv", {"t_s": [0.0, 1.0]})
    assert list(tmp_path.iterdir()) == []


def test_a_failed_rename_rolls_back_the_files_already_renamed(tmp_path, monkeypatch):
    real_replace = os.replace
    calls = []

    def replace_second_fails(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(5, "Input/output error")
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace_second_fails)
    with pytest.raises(OSError, match="Input/output"):
        write_timeseries_csv(tmp_path / "run.csv", {"t_s": [0.0, 1.0]}, {"command": "x"})
    assert len(calls) == 2  # the CSV was in place before the sidecar's rename failed
    assert list(tmp_path.iterdir()) == []


def test_a_failed_rename_restores_files_that_existed(tmp_path, monkeypatch):
    a, b = tmp_path / "a.csv", tmp_path / "a.csv.json"
    a.write_text("old csv")
    b.write_text("old json")
    real_replace = os.replace
    calls = []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(5, "Input/output error")
        return real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(OSError):
        write_together({a: b"new csv", b: b"new json"})
    monkeypatch.undo()
    assert a.read_text() == "old csv" and b.read_text() == "old json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "a.csv.json"]


def test_write_together_replaces_and_keeps_the_mode(tmp_path):
    a = tmp_path / "a.txt"
    a.write_text("old")
    a.chmod(0o640)
    write_together({a: b"new", tmp_path / "b.txt": lambda fh: fh.write(b"streamed")})
    assert a.read_text() == "new" and (tmp_path / "b.txt").read_text() == "streamed"
    assert a.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


def test_atomic_write_text_and_bytes(tmp_path):
    atomic_write_text(tmp_path / "t.txt", "δ = 45°\n")
    atomic_write_bytes(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "t.txt").read_bytes() == "δ = 45°\n".encode()
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"


def test_atomic_write_into_a_missing_directory_fails_cleanly(tmp_path):
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "missing" / "x.txt", "x")
    assert list(tmp_path.iterdir()) == []


# -- bad columns on write -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("columns", "message"),
    [
        ({}, "at least one column"),
        ({"t_s": [0.0, 1.0], "x_m": [0.0]}, "same length, got t_s: 2, x_m: 1"),
        ({"t_s": np.zeros((2, 2))}, "column 't_s' must be 1-D, got shape (2, 2)"),
        ({"t_s": ["a", "b"]}, "column 't_s' must hold real numbers"),
        ({"t,s": [0.0]}, "must not contain a comma"),
        ({" t_s": [0.0]}, "non-empty string without surrounding spaces"),
    ],
)
def test_bad_columns_are_refused_before_writing(tmp_path, columns, message):
    with pytest.raises(ShapeError, match=message.replace("(", r"\(").replace(")", r"\)")):
        write_timeseries_csv(tmp_path / "run.csv", columns)
    assert list(tmp_path.iterdir()) == []


# -- reading: formats and messages ----------------------------------------------------------


def test_reads_crlf_bom_quotes_spaces_and_trailing_blank_lines(tmp_path):
    path = tmp_path / "log.csv"
    path.write_bytes(b'\xef\xbb\xbf"t_s", x_m\r\n0, " 1.5"\r\n1,2e-3\r\n\r\n\r\n')
    back = read_timeseries_csv(path)
    assert list(back) == ["t_s", "x_m"]
    np.testing.assert_array_equal(back["x_m"], [1.5, 2e-3])


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("", "{f}: empty file; expected a header row of column names (t_s, ...)"),
        ("\n\n", "{f}: empty file; expected a header row of column names (t_s, ...)"),
        ("t_s,x_m,t_s\n0,1,2\n", "{f}: line 1: column 't_s' appears 2 times; names must be unique"),
        ("t_s,,x_m\n0,1,2\n", "{f}: line 1: column 2 has an empty name"),
        ("t_s,x_m\n0,1\n1,2,3\n", "{f}: line 3 (row 2): 3 cells, but the header has 2 columns"),
        ("t_s,x_m\n0,1\n1\n", "{f}: line 3 (row 2): 1 cells, but the header has 2 columns"),
        ("t_s,x_m\n0,1\n1,abc\n", "{f}: line 3 (row 2), column 'x_m': 'abc' is not a number"),
        ("t_s,x_m\n0,\n", "{f}: line 2 (row 1), column 'x_m': '' is not a number"),
        ("t_s,x_m\n0,1\n\n1,2\n", "{f}: line 3: blank line inside the data (before row 2)"),
    ],
)
def test_data_format_errors_name_file_line_row_and_column(tmp_path, text, expected):
    path = tmp_path / "log.csv"
    path.write_text(text)
    with pytest.raises(DataFormatError) as info:
        read_timeseries_csv(path)
    assert str(info.value) == expected.format(f=path)


def test_several_bad_cells_are_listed_up_to_a_limit(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("t_s,x_m,y_m\n" + "".join(f"{i},x,y\n" for i in range(20)))
    with pytest.raises(DataFormatError) as info:
        read_timeseries_csv(path)
    lines = str(info.value).splitlines()
    assert lines[0] == f"{path}: line 2 (row 1), column 'x_m': 'x' is not a number"
    assert lines[1] == f"{path}: line 2 (row 1), column 'y_m': 'y' is not a number"
    assert lines[-1] == f"{path}: stopped after 10 problems"


def test_missing_file_directory_and_binary(tmp_path):
    with pytest.raises(DataFormatError, match=r"nope\.csv: no such file"):
        read_timeseries_csv(tmp_path / "nope.csv")
    with pytest.raises(DataFormatError, match="is a directory"):
        read_timeseries_csv(tmp_path)
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"t_s\n\xff\xfe\n")
    with pytest.raises(DataFormatError, match="not a UTF-8 text file"):
        read_timeseries_csv(binary)


def test_read_sidecar_errors(tmp_path):
    with pytest.raises(DataFormatError, match="no such file"):
        read_sidecar(tmp_path / "a.csv")
    (tmp_path / "a.csv.json").write_text("[1, 2]")
    with pytest.raises(DataFormatError, match="expected a JSON object"):
        read_sidecar(tmp_path / "a.csv")
    (tmp_path / "a.csv.json").write_text("{\n  oops")
    with pytest.raises(DataFormatError, match="line 2: invalid JSON"):
        read_sidecar(tmp_path / "a.csv")


# --- the digest of a large CSV, computed beside its writing -----------------------------------


def _large_columns(rng) -> dict:
    """60,000 values (above the size at which the digest is computed in a thread), a float and
    an integer column among them."""
    rows = 6_000
    cols = {"t_s": np.arange(rows) * 1e-3}
    cols.update({f"x{i}_m": rng.standard_normal(rows) for i in range(8)})
    cols["slip1"] = rng.integers(0, 2, rows)
    return cols


@pytest.mark.parametrize("kind", ["float", "mixed"])
def test_the_digest_of_a_large_csv_is_the_sha256_of_its_bytes(tmp_path, monkeypatch, kind):
    """Beside its writing or inline (a split size above the table), the sidecar's digest is
    hashlib's SHA-256 of the file, and both ways write the same bytes."""
    import hashlib

    cols = _large_columns(np.random.default_rng(7))
    if kind == "float":
        del cols["slip1"]
    assert sum(np.size(v) for v in cols.values()) >= results._SPLIT_VALUES
    beside = write_timeseries_csv(tmp_path / "beside.csv", cols)
    monkeypatch.setattr(results, "_SPLIT_VALUES", 10**9)
    inline = write_timeseries_csv(tmp_path / "inline.csv", cols)
    data = (tmp_path / "beside.csv").read_bytes()
    assert data == (tmp_path / "inline.csv").read_bytes()
    digests = [json.loads(p.read_text())["csv_sha256"] for p in (beside, inline)]
    assert digests == [hashlib.sha256(data).hexdigest()] * 2


def test_a_failed_large_write_leaves_no_file_and_no_hashing_thread(tmp_path, monkeypatch):
    """The CSV is written, then the group fails (a full disk at the sidecar, say): nothing is
    left behind, and the digest's thread has ended."""
    import threading

    def fails_after_the_csv(files):
        csv_writer = next(iter(files.values()))
        with open(tmp_path / "scratch", "wb") as fh:
            csv_writer(fh)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(results, "write_together", fails_after_the_csv)
    with pytest.raises(OSError, match="No space left"):
        write_timeseries_csv(tmp_path / "run.csv", _large_columns(np.random.default_rng(8)))
    assert not (tmp_path / "run.csv").exists()
    assert not [t for t in threading.enumerate() if t.name == "mecanum-csv-sha256"]


def test_a_piece_the_digest_cannot_take_fails_in_the_caller():
    digest = results._DigestBeside()
    digest.update(b"t_s\n")
    digest.update("0.0\n")  # text, not bytes: hashlib refuses it in the thread
    with pytest.raises(TypeError):
        digest.hexdigest()
    digest.close()  # idempotent
