"""Issue 17, item 8: a misspelt flag is named, with the likely one."""

from __future__ import annotations

import pytest

from cli_support import assert_input_error, run


@pytest.mark.parametrize(
    ("argv", "expect"),
    [
        # Without the fix argparse says "the following arguments are required: --t-end".
        (
            ("forward", "--tend", "1", "--rates", "1", "1", "1", "--dt", "1"),
            "forward: unrecognized arguments: --tend 1; did you mean --t-end? "
            "(see 'mecanum forward --help')",
        ),
        # After a flag of several values: --tend is no value (no expression is "--tend").
        (
            ("forward", "--rates", "1", "1", "1", "--tend", "1", "--dt", "1"),
            "forward: unrecognized arguments: --tend 1; did you mean --t-end?",
        ),
        (
            ("simulate", "--voltage", "1", "1", "1", "1", "--t-end", "1", "--dt", "1"),
            "simulate: unrecognized arguments: --voltage 1 1 1 1; did you mean --voltages?",
        ),
        (
            ("allocate", "--x", "t", "--y", "0", "--t-end", "1", "--dt", "1", "--maxcurrent=2"),
            "allocate: unrecognized arguments: --maxcurrent=2; did you mean --max-current?",
        ),
        # No flag is close: argparse's words, unchanged.
        (
            ("forward", "--rates", "1", "1", "1", "--t-end", "1", "--dt", "1", "--speed", "1"),
            "forward: unrecognized arguments: --speed 1 (see 'mecanum forward --help')",
        ),
    ],
)
def test_unknown_flags_are_named(capsys, tmp_path, argv, expect):
    err = assert_input_error(
        capsys, tmp_path, *argv, "--out", str(tmp_path / "o.csv"), expect=expect
    )
    assert "required" not in err


def test_every_unknown_flag_is_reported(capsys, tmp_path):
    assert_input_error(
        capsys, tmp_path, "forward", "--rates", "1", "1", "1", "--t-end", "1", "--dt", "1",
        "--robto", "thesis", "--psi-0", "1", "--out", str(tmp_path / "o.csv"),
        expect="--psi-0 1; did you mean --psi0?", lines=2,
    )  # fmt: skip


def test_a_value_that_looks_like_a_flag_is_still_a_value(capsys, tmp_path):
    # "--t" is the expression −(−t), a value of --rates (docs/cli.md, minus signs).
    code, _, err = run(
        capsys, "forward", "--rates", "--t", "t", "t", "--t-end", "1", "--dt", "1",
        "--out", str(tmp_path / "o.csv"),
    )  # fmt: skip
    assert code == 0, err
