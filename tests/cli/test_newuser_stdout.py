"""Issue 17, item 7: ``--out -`` is standard output, never a file named ``-``."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from cli_support import run
from mecanum.io import read_timeseries_csv

FORWARD = ("forward", "--rates", "0", "t", "t", "--t-end", "1", "--dt", "0.5")


def test_the_csv_goes_to_stdout_and_the_lines_to_stderr(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *FORWARD, "--out", "-")
    assert code == 0
    assert os.listdir(tmp_path) == []  # no "-", no "-.json"
    assert out.splitlines()[0].startswith("t_s,x_m,y_m,psi_rad")
    assert err.startswith("wrote standard output (3 rows, 15 columns); final pose")
    # The same bytes as the file would hold.
    code, _, _ = run(capsys, *FORWARD, "--out", "f.csv")
    assert code == 0 and (tmp_path / "f.csv").read_text() == out
    assert read_timeseries_csv(tmp_path / "f.csv")["x_m"][-1] > 0


@pytest.mark.parametrize(
    ("argv", "expect"),
    [
        (("roller-study", "--figure", "-"), "--figure -: only a command's CSV"),
        (("run", "examples/2.2-one-wheel.toml", "--out", "-"), "--out -: this command writes"),
    ],
)
def test_other_outputs_refuse_the_dash(capsys, tmp_path, monkeypatch, argv, expect):
    root = str(Path(__file__).parents[2])
    monkeypatch.chdir(tmp_path)
    argv = tuple(os.path.join(root, a) if a.startswith("examples/") else a for a in argv)
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert expect in err
    assert os.listdir(tmp_path) == []
