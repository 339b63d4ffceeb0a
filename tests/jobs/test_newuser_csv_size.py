"""Issue 17, item 12: a big CSV is announced with the --dt that keeps it small; a grid over
the row limit is refused with the same advice."""

from __future__ import annotations

import re

import pytest

import mecanum.jobs.output as output
from cli_support import assert_input_error, run
from mecanum.jobs.output import nice_dt

#: The measured size of the first rows predicts the whole file to a few per cent (the digits
#: of repr(float) vary little along a smooth run).
SIZE_RTOL = 0.1


def test_a_big_csv_is_announced_with_a_dt_that_keeps_it_small(capsys, tmp_path, monkeypatch):
    # The threshold scaled down (100 MB is a long run) so that a 1,001-row run crosses it.
    monkeypatch.setattr(output, "WARN_CSV_BYTES", 50_000)
    out = tmp_path / "f.csv"
    argv = ("forward", "--rates", "sin(t)", "t", "1", "--t-end", "10")
    code, _, err = run(capsys, *argv, "--dt", "0.01", "--out", str(out))
    assert code == 0
    m = re.fullmatch(
        r"mecanum: warning: the CSV is ([\d.]+) MB \(1,001 rows × 15 columns\); --dt (\S+) "
        r"keeps it under 0.05 MB\n.*",
        err.splitlines(True)[0] + "x",
    )
    assert m, err
    assert float(m.group(1)) * 1e6 == pytest.approx(out.stat().st_size, rel=SIZE_RTOL)
    small = tmp_path / "g.csv"
    code, _, err = run(capsys, *argv, "--dt", m.group(2), "--out", str(small))
    assert (code, err) == (0, "")
    assert small.stat().st_size <= 50_000


def test_over_the_row_limit_is_refused_with_the_dt(capsys, tmp_path):
    assert_input_error(
        capsys,
        tmp_path,
        "forward",
        "--rates",
        "1",
        "1",
        "1",
        "--t-end",
        "3600",
        "--dt",
        "0.0003",
        "--out",
        str(tmp_path / "f.csv"),
        expect="choose a larger --dt (at least 0.0005 s)",
    )


def test_nice_dt_is_the_smallest_round_interval_within_the_rows():
    for span, rows in [(3600.0, 10_000_000), (1.0, 3), (7.3, 1000), (1e-3, 50)]:
        dt = nice_dt(span, rows)
        assert int(span / dt) + 2 <= rows
        assert f"{dt:e}"[0] in "125"
        smaller = {"1": 0.5, "2": 0.5, "5": 0.4}[f"{dt:e}"[0]] * dt
        assert int(span / smaller * (1 + 1e-12)) + 2 > rows
