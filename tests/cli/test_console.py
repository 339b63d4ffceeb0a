"""The ``mecanum`` program, :func:`mecanum.cli.console`: main's behaviour, the collector frozen.

``console`` is what the console script and ``python -m mecanum`` run. It must answer as
:func:`mecanum.cli.main` does (exit codes, output, files) and differ only in the collector:
the objects alive at start and at exit are frozen (:func:`gc.freeze`), while ``main``, which
tests and library users call in-process, leaves the collector as it found it.
"""

from __future__ import annotations

import gc
import json
import subprocess
import sys
from importlib.metadata import entry_points

from mecanum import cli

#: A run and a wrong input, through either entry: (arguments, exit code).
RUN = ["forward", "--robot", "thesis", "--rates", "0.1", "0", "0", "--t-end", "1", "--dt", "0.5"]
BAD = ["forward", "--robot", "thesis", "--rates", "0.1", "0", "--t-end", "1", "--dt", "0"]


def _run(entry: str, argv: list[str]) -> subprocess.CompletedProcess:
    """``entry`` (main or console) of ``argv`` in a fresh interpreter, as the script runs it;
    the frozen object count at exit follows on stderr, after everything the command wrote."""
    code = (
        "import atexit, gc, sys\n"
        "atexit.register(lambda: print(f'frozen {gc.get_freeze_count()}', file=sys.stderr))\n"
        f"sys.argv = ['mecanum', *{argv!r}]\n"
        f"from mecanum.cli import {entry}\n"
        f"sys.exit({entry}())\n"
    )
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=False, timeout=120
    )


def test_the_program_is_the_console_entry():
    """The installed ``mecanum`` script and ``python -m mecanum`` start console, not main."""
    (script,) = entry_points(group="console_scripts", name="mecanum")
    assert script.value == "mecanum.cli:console"
    proc = subprocess.run(
        [sys.executable, "-m", "mecanum", *BAD], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2 and proc.stderr.startswith("mecanum: error: ")


def test_console_answers_as_main_does(tmp_path):
    """Same exit codes, lines and files; only console leaves frozen objects at exit."""
    outputs = {}
    for entry in ("main", "console"):
        out = tmp_path / f"{entry}.csv"
        ok = _run(entry, [*RUN, "--out", str(out)])
        bad = _run(entry, [*BAD, "--out", str(tmp_path / f"{entry}-bad.csv")])
        assert (ok.returncode, bad.returncode) == (0, 2), ok.stderr + bad.stderr
        assert not (tmp_path / f"{entry}-bad.csv").exists()
        *lines, frozen = bad.stderr.splitlines()
        outputs[entry] = (
            ok.stdout.replace(str(out), "OUT"),
            lines,
            out.read_bytes(),
            json.loads(out.with_name(out.name + ".json").read_text())["columns"],
            int(frozen.removeprefix("frozen ")),
        )
    *same, frozen_main = outputs["main"]
    *same_console, frozen_console = outputs["console"]
    assert same_console == same
    assert frozen_main == 0
    assert frozen_console > 10_000  # the modules, classes and functions of a command's start


def test_main_in_process_leaves_the_collector_as_it_was(tmp_path, capsys):
    """The library's entry freezes nothing: a test process keeps collecting its garbage."""
    before = gc.get_freeze_count()
    assert cli.main([*RUN, "--out", str(tmp_path / "run.csv")]) == 0
    assert cli.main(BAD) == 2
    capsys.readouterr()
    assert gc.get_freeze_count() == before
    assert gc.isenabled()
