"""Issue 17, item 9: ``mecanum mounting`` exits 3 when it finds a fault, 0 when it does not."""

from __future__ import annotations

from pathlib import Path

import pytest

from cli_support import run

ROOT = Path(__file__).parents[2]
MEASURED = ROOT / "tests" / "data" / "measured"


@pytest.mark.parametrize(
    ("log", "code", "verdict"),
    [("swapped_2_3.csv", 3, "fault"), ("calibration_run.csv", 0, "matches")],
)
def test_exit_code_follows_the_verdict(capsys, log, code, verdict):
    got, out, err = run(capsys, "mounting", "--robot", "thesis", "--log", str(MEASURED / log))
    assert (got, err) == (code, "")
    assert out.splitlines()[0].endswith(f": {verdict}")


def test_the_documented_fault_example_prints_what_the_page_shows(capsys, monkeypatch):
    """docs/mounting.md shows the fault example as text (it exits 3, the docs-examples test
    runs commands that exit 0): its output is checked here instead."""
    page = (ROOT / "docs" / "mounting.md").read_text(encoding="utf-8")
    block = page.split("```text\n", 1)[1].split("```", 1)[0].splitlines()
    command, shown = block[0], block[1:]
    assert command.startswith("$ mecanum mounting ")
    monkeypatch.chdir(ROOT)
    code, out, _ = run(capsys, *command.split()[2:])
    assert code == 3
    assert out.splitlines() == shown
