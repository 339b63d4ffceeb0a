"""A run of one command imports its own command module and job only, and parses as before."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import mecanum.cli as cli


def _full():
    return cli._build_parser()


def test_every_command_is_found_without_the_whole_parser():
    # A command missing from _COMMANDS (and not named like its module) still runs through the
    # whole parser, only slower to start: this says which line to add.
    _, kinds = _full()
    for command in (c for c in kinds if c):
        module = cli._command_module([command])
        assert module is not None, (
            f"add {command!r}: '<module>' to mecanum.cli._COMMANDS (the module whose "
            "add_parser adds it)"
        )
        _, alone = cli._build_parser((module,))
        assert command in alone, f"{command!r} is not added by mecanum.cli.{module}"
        assert alone[command] == kinds[command]


@pytest.mark.parametrize(
    ("argv", "lazy"),
    [
        (["simulate", "--help"], "dynamics"),
        (["--debug", "forward"], "kinematics"),
        (["--help", "simulate"], None),  # the top-level help lists every command
        (["--version"], None),
        (["no-such-command"], None),  # argparse's message names every choice
        (["--debug", "--", "simulate"], None),
        ([], None),
    ],
)
def test_which_parser_a_command_line_gets(argv, lazy):
    assert cli._command_module(argv) == lazy


def test_one_command_help_is_the_whole_parsers(capsys):
    # The sub-command's parser is the same whether built alone or with every command.
    for argv in (["simulate", "--help"], ["roller-study", "--help"], ["trailer", "--help"]):
        assert cli.main(argv) == 0
        alone = capsys.readouterr().out
        parser, _ = _full()
        with pytest.raises(SystemExit):
            parser.parse_args(argv)
        assert capsys.readouterr().out == alone


def test_unknown_command_lists_every_command(capsys):
    assert cli.main(["simulat"]) == 2
    err = capsys.readouterr().err
    for command in ("forward", "simulate", "plan", "export", "bench"):
        assert command in err


def test_simulate_imports_no_other_command_or_job(tmp_path):
    # In a fresh interpreter: the command modules and job modules one simulate run loads.
    out = tmp_path / "run.csv"
    code = (
        "import json, sys\n"
        "from mecanum.cli import main\n"
        "code = main(['simulate', '--robot', 'thesis', '--torques', '1e-4', '1e-4', '2e-4',"
        f" '0', '--t-end', '0.1', '--dt', '0.01', '--method', 'rk4', '--step', '1e-3',"
        f" '--out', {str(out)!r}])\n"
        "mods = sorted(m for m in sys.modules if m.startswith(('mecanum.cli.', 'mecanum.jobs.')"
        " ) or m in ('numba', 'scipy', 'sympy', 'matplotlib'))\n"
        "from mecanum.simulate import _kernels_engine\n"
        "aot = _kernels_engine.compiled() is not None\n"
        "engines = sorted(m for m in sys.modules if m.startswith('mecanum.integrate.') or m in"
        " ('mecanum.simulate._plain', 'mecanum.simulate._twist_rk4'))\n"
        "print(json.dumps([code, mods, aot, engines]))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    code, modules, aot, engines = json.loads(proc.stdout.strip().splitlines()[-1])
    assert code == 0 and out.exists()
    commands = {m.split(".")[2] for m in modules if m.startswith("mecanum.cli.")}
    assert commands - {"_common", "_options", "_parser", "_translate"} == {"dynamics"}
    jobs = {m.split(".")[2] for m in modules if m.startswith("mecanum.jobs.")}
    assert jobs <= {"_inputs", "base", "bases", "dynamic", "kinematic", "output", "summary"}
    assert "dynamic" in jobs
    assert not {"numba", "scipy", "sympy", "matplotlib"} & set(modules)
    if aot:  # the kernel built by make kernels: its run needs the integrator's limits only
        assert engines == ["mecanum.integrate.limits"]
    else:  # a source tree whose kernel is not built: the Python-float engine ran
        assert "mecanum.simulate._twist_rk4" in engines
