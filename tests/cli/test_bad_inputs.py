"""The bad-input corpus of ``tests/bad_inputs/``: every case is refused cleanly.

Each area directory (``robot/``, ``trailer/``, ``expressions/``, ``cli/``, ...) holds a
``cases.toml`` and the small input files its cases use. A case is::

    [[case]]
    id = "radius-negative"                 # unique within the area
    what = "a wheel with a negative radius" # one line: what is wrong
    argv = ["forward", "--robot", "{tmp}/r.toml", ..., "--out", "{tmp}/out.csv"]
    expect = ["r.toml", "wheels[1] (front_left)", "radius_m must be > 0"]
    subprocess = true                      # optional: also run through the entry point
    [case.files]                           # optional: input files written into {tmp}
    "r.toml" = { from = "valid_robot.toml", replace = [["radius_m = 0.01", "radius_m = -0.01"]] }

An ``argv`` item may also be a table ``{ before = "", repeat = "t+", times = 5001, then = "t" }``:
``before``, the text repeated, then ``then`` (for over-long and over-nested expressions).
Placeholders in ``argv`` and ``expect``: ``{case_dir}`` (the area directory), ``{data}``
(``tests/data``), ``{tmp}`` (a fresh directory per case, also the working directory of the
run). A file of ``[case.files]`` is ``text``, ``hex`` (raw bytes), or ``from`` a file of the
area (or ``{data}/...``) with ``replace`` pairs (each must match; its first occurrence is
replaced) and ``append`` text.

Every case must give: exit code 2; nothing on stdout; one or two lines on stderr, each
starting ``mecanum: error: ``; every ``expect`` substring on stderr; no traceback; and the
directory ``{tmp}`` exactly as before the run — no output, no temporary file.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from mecanum.cli import main

CORPUS = Path(__file__).parents[1] / "bad_inputs"
DATA = Path(__file__).parents[1] / "data"
#: The issue asks for at least this many distinct cases (issue 9, part 1).
MIN_CASES = 150
#: A message "of a line or two" (issue 9, part 1).
MAX_LINES = 2
PREFIX = "mecanum: error: "
_CASE_KEYS = {"id", "what", "argv", "expect", "files", "subprocess"}
_FILE_KEYS = {"text", "hex", "from", "replace", "append"}


@dataclass(frozen=True)
class Case:
    area: str
    id: str
    what: str
    argv: tuple[str, ...]
    expect: tuple[str, ...]
    files: dict = field(default_factory=dict)
    subprocess: bool = False

    @property
    def name(self) -> str:
        return f"{self.area}/{self.id}"


def _load_cases() -> list[Case]:
    cases = []
    for table in sorted(CORPUS.glob("*/cases.toml")):
        area = table.parent.name
        data = tomllib.loads(table.read_text(encoding="utf-8"))
        unknown_top = set(data) - {"case"}
        assert not unknown_top, f"{table}: unknown top-level keys {unknown_top}"
        for raw in data["case"]:
            unknown = set(raw) - _CASE_KEYS
            assert not unknown, f"{table}: case {raw.get('id')}: unknown keys {unknown}"
            for spec in raw.get("files", {}).values():
                assert not set(spec) - _FILE_KEYS, f"{table}: {raw['id']}: {spec}"
            cases.append(
                Case(
                    area=area,
                    id=raw["id"],
                    what=raw["what"],
                    argv=tuple(_argument(a) for a in raw["argv"]),
                    expect=tuple(raw["expect"]),
                    files=raw.get("files", {}),
                    subprocess=raw.get("subprocess", False),
                )
            )
    return cases


def _argument(item: str | dict) -> str:
    if isinstance(item, str):
        return item
    return item.get("before", "") + item["repeat"] * item["times"] + item.get("then", "")


CASES = _load_cases()


def _fill(text: str, case_dir: Path, tmp: Path) -> str:
    return (
        text.replace("{case_dir}", str(case_dir))
        .replace("{data}", str(DATA))
        .replace("{tmp}", str(tmp))
    )


def _write_files(case: Case, case_dir: Path, tmp: Path) -> None:
    for name, spec in case.files.items():
        target = tmp / name
        target.parent.mkdir(parents=True, exist_ok=True)
        if "hex" in spec:
            target.write_bytes(bytes.fromhex(spec["hex"]))
            continue
        if "from" in spec:
            text = Path(_fill(spec["from"], case_dir, tmp))
            source = text if text.is_absolute() else case_dir / text
            content = source.read_text(encoding="utf-8")
        else:
            content = spec.get("text", "")
        for old, new in spec.get("replace", ()):
            assert old in content, f"{case.name}: {old!r} not in {spec.get('from')}"
            content = content.replace(old, new, 1)
        content += spec.get("append", "")
        target.write_bytes(content.encode("utf-8"))


def _snapshot(directory: Path) -> dict[str, bytes]:
    """Every file under ``directory`` (hidden temporary files included) with its bytes."""
    return {
        str(p.relative_to(directory)): (p.read_bytes() if p.is_file() else b"<dir>")
        for p in sorted(directory.rglob("*"))
    }


def _prepare(case: Case, tmp: Path) -> list[str]:
    case_dir = CORPUS / case.area
    _write_files(case, case_dir, tmp)
    return [_fill(a, case_dir, tmp) for a in case.argv]


def _check(case: Case, code: int, out: str, err: str, tmp: Path, before: dict) -> None:
    expect = [_fill(e, CORPUS / case.area, tmp) for e in case.expect]
    context = f"{case.name} ({case.what}):\n{err}"
    assert code == 2, context
    assert "Traceback" not in err, context
    assert out == "", f"{context}\nstdout: {out}"
    lines = err.splitlines()
    assert 1 <= len(lines) <= MAX_LINES, context
    assert all(line.startswith(PREFIX) for line in lines), context
    missing = [e for e in expect if e not in err]
    assert not missing, f"{context}\nmissing: {missing}"
    assert _snapshot(tmp) == before, f"{context}\nthe run changed {tmp}"


def test_corpus_is_large_and_distinct():
    assert len(CASES) >= MIN_CASES, len(CASES)
    names = [c.name for c in CASES]
    assert len(set(names)) == len(names), "case ids must be unique within an area"
    argvs = [(c.argv, tuple(sorted(map(str, c.files.items())))) for c in CASES]
    assert len(set(argvs)) == len(argvs), "two cases are the same input"
    for c in CASES:
        assert c.expect, f"{c.name}: a case must say what the message names"
        assert c.what.strip(), f"{c.name}: a case must say what is wrong"


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_input_is_refused(case, tmp_path, monkeypatch, capsys):
    argv = _prepare(case, tmp_path)
    monkeypatch.chdir(tmp_path)
    before = _snapshot(tmp_path)
    code = main(argv)
    out, err = capsys.readouterr()
    _check(case, code, out, err, tmp_path, before)
    _check_golden(case, err, tmp_path)


#: The exact message of every case as it was recorded (``{tmp}``, ``{data}`` and
#: ``{case_dir}`` for the run's directories): a refactoring of the layers under the commands
#: must not change a message. Record again after a deliberate change (said in the CHANGELOG)
#: with ``MECANUM_RECORD_GOLDEN=1``.
GOLDEN_MESSAGES = CORPUS / "messages.json"
RECORD = os.environ.get("MECANUM_RECORD_GOLDEN") == "1"


def _unfill(text: str, case_dir: Path, tmp: Path) -> str:
    return (
        text.replace(str(tmp), "{tmp}")
        .replace(str(case_dir), "{case_dir}")
        .replace(str(DATA), "{data}")
    )


def _check_golden(case: Case, err: str, tmp: Path) -> None:
    message = _unfill(err, CORPUS / case.area, tmp)
    if RECORD:
        import fcntl
        import json
        import tempfile

        with open(Path(tempfile.gettempdir()) / "mecanum-golden-messages.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            known = (
                json.loads(GOLDEN_MESSAGES.read_text(encoding="utf-8"))
                if GOLDEN_MESSAGES.exists()
                else {}
            )
            known[case.name] = message
            GOLDEN_MESSAGES.write_text(
                json.dumps(dict(sorted(known.items())), indent=1, ensure_ascii=False) + "\n",
                encoding="utf-8",
            )
        return
    assert message == _GOLDEN()[case.name], f"{case.name}: the message changed"


def _GOLDEN() -> dict[str, str]:
    import json

    global _golden_cache
    if _golden_cache is None:
        _golden_cache = json.loads(GOLDEN_MESSAGES.read_text(encoding="utf-8"))
    return _golden_cache


_golden_cache: dict[str, str] | None = None


def test_every_case_has_a_recorded_message():
    import json

    if RECORD:
        pytest.skip("recording")
    known = json.loads(GOLDEN_MESSAGES.read_text(encoding="utf-8"))
    assert sorted(known) == sorted(c.name for c in CASES)


SAMPLE = [c for c in CASES if c.subprocess]


def _entry_point() -> str:
    exe = Path(sys.executable).with_name("mecanum")
    assert exe.is_file(), f"the mecanum entry point is not installed next to {sys.executable}"
    return str(exe)


def test_subprocess_sample_is_spread_over_areas():
    assert len({c.area for c in SAMPLE}) >= 4, [c.name for c in SAMPLE]


@pytest.mark.slow
@pytest.mark.parametrize("case", SAMPLE, ids=[c.name for c in SAMPLE])
def test_bad_input_through_the_entry_point(case, tmp_path):
    argv = _prepare(case, tmp_path)
    before = _snapshot(tmp_path)
    env = {**os.environ, "PYTHONWARNINGS": "error"}
    proc = subprocess.run(
        [_entry_point(), *argv],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    _check(case, proc.returncode, proc.stdout, proc.stderr, tmp_path, before)
