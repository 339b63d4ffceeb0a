"""Every command shown in the documentation runs, and exits 0.

The commands are taken from the fenced ```console blocks of README.md and docs/**/*.md. In a
block that shows a session (some lines start with the prompt ``$ ``), the prompted lines are
the commands and the others are their output; in a block without prompts every line is a
command. A command is a ``mecanum`` command line (a trailing ``\\`` continues it on the next
line; a final ``> FILE`` writes its output to FILE, as the shell would); anything else in a
console block fails the test, so that nothing is skipped silently.
Each page's commands run in order, in one fresh directory that holds copies of the
repository's ``examples/``, ``tests/data/`` and ``docs/`` (the files the pages refer to), so that a
command can use what an earlier one on the same page wrote — a log, a robot file. They are
run in this process through :func:`mecanum.cli.main`, which is what the ``mecanum`` script
calls.

Two kinds of command are not run again here, because the session has run exactly that
command line already and asserted that it exits 0; their output is copied to where the
page's command would write it, so that later commands can use it:

* ``mecanum demo --out DIR`` — the session's demo build (``demo_build`` of
  tests/conftest.py, also read by tests/report/test_demo.py and test_report_browser.py);
* ``mecanum run examples/NAME.toml --out DIR`` — the session's run of that example
  (``example_runs`` of tests/conftest.py, checked by tests/project/test_examples.py).

Any other flag on such a line (``--json``, ``--force``, ...) makes it an ordinary command,
run here.
"""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

import pytest

from cli_support import DEMO_ARGV, EXAMPLE_ARGV
from mecanum.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
_FENCE = re.compile(r"^(`{3,}|~{3,})\s*(\S*)")


def console_blocks(text: str) -> list[tuple[int, list[str]]]:
    """(line number of the fence, the block's lines) of every ```console block."""
    blocks: list[tuple[int, list[str]]] = []
    fence, lang, start, body = None, "", 0, []
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if fence is None:
            found = _FENCE.match(stripped)
            if found:
                fence, lang, start, body = found.group(1), found.group(2), number, []
        elif stripped.startswith(fence[0] * len(fence)) and not stripped.strip(fence[0]):
            if lang == "console":
                blocks.append((start, body))
            fence = None
        else:
            body.append(line)
    return blocks


def commands(text: str) -> list[tuple[int, str]]:
    """(line number, command) of every command in the console blocks of a page."""
    found: list[tuple[int, str]] = []
    for start, body in console_blocks(text):
        prompted = any(line.lstrip().startswith("$ ") for line in body)
        pending, first = "", 0
        for offset, line in enumerate(body, 1):
            stripped = line.strip()
            if pending:
                pending += " " + stripped.removesuffix("\\").strip()
            elif prompted:
                if not stripped.startswith("$ "):
                    continue  # output of the command above
                pending, first = stripped[2:].removesuffix("\\").strip(), start + offset
            elif stripped:
                pending, first = stripped.removesuffix("\\").strip(), start + offset
            if pending and not stripped.endswith("\\"):
                found.append((first, pending))
                pending = ""
    return found


def test_the_extraction_reads_prompts_output_and_continuations():
    text = (
        "x\n```console\n$ mecanum layout \\\n    --robot kiwi\nrobot 'kiwi': ...\n```\n"
        "```console\nmecanum layout --robot thesis\n```\n```sh\nmecanum demo\n```\n"
    )
    assert commands(text) == [
        (3, "mecanum layout --robot kiwi"),
        (8, "mecanum layout --robot thesis"),
    ]


def _page_id(page: Path) -> str:
    return str(page.relative_to(ROOT))


#: The pages that show commands (the others have no console block).
RUNNABLE = [p for p in PAGES if commands(p.read_text("utf-8"))]


def test_the_walkthroughs_show_their_commands():
    names = {_page_id(p) for p in RUNNABLE}
    assert {"docs/tutorial.md", "docs/bring-your-own-robot.md", "docs/scenarios.md"} <= names


def reused_output(argv: list[str], demo: Path, examples: dict[str, Path]) -> Path | None:
    """The session's output of ``mecanum ARGV`` when the session ran that command line."""
    if argv[:-1] == ["mecanum", *DEMO_ARGV]:
        return demo
    if len(argv) != 5:
        return None
    scenario = Path(argv[2])
    expected = ["mecanum", *(a.format(scenario=argv[2]) for a in EXAMPLE_ARGV)]
    if argv[:-1] == expected and scenario.parent == Path("examples"):
        return examples.get(scenario.name)
    return None


def test_only_the_sessions_own_command_lines_are_reused(tmp_path):
    demo, examples = tmp_path / "demo", {"2.2-one-wheel.toml": tmp_path / "one"}
    assert reused_output(["mecanum", "demo", "--out", "out"], demo, examples) == demo
    assert reused_output(["mecanum", "demo", "--out", "o", "--force"], demo, examples) is None
    run = ["mecanum", "run", "examples/2.2-one-wheel.toml", "--out", "w"]
    assert reused_output(run, demo, examples) == tmp_path / "one"
    assert reused_output([*run, "--json"], demo, examples) is None
    assert reused_output([*run[:2], "examples/other.toml", *run[3:]], demo, examples) is None
    assert reused_output([*run[:2], "x/2.2-one-wheel.toml", *run[3:]], demo, examples) is None


@pytest.mark.slow
@pytest.mark.parametrize("page", RUNNABLE, ids=_page_id)
def test_every_command_of_the_page_exits_0(
    page, tmp_path, monkeypatch, capsys, demo_build, example_runs
):
    found = commands(page.read_text("utf-8"))
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    shutil.copytree(ROOT / "tests" / "data", tmp_path / "tests" / "data")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    monkeypatch.chdir(tmp_path)
    failures = []
    for line, command in found:
        argv = shlex.split(command)
        if not argv or argv[0] != "mecanum":
            failures.append(f"{_page_id(page)}:{line}: not a mecanum command: {command}")
            continue
        reused = reused_output(argv, demo_build, example_runs)
        if reused is not None:  # the session ran this command line and it exited 0
            shutil.copytree(reused, tmp_path / argv[-1])
            continue
        target = None
        if len(argv) > 2 and argv[-2] == ">":  # stdout to a file, as the shell would
            argv, target = argv[:-2], tmp_path / argv[-1]
        code = main(argv[1:])
        out, err = capsys.readouterr()
        if target is not None:
            target.write_text(out, encoding="utf-8")
        if code != 0:
            failures.append(f"{_page_id(page)}:{line}: exit {code}: {command}\n{err}")
    assert not failures, "\n".join(failures)
