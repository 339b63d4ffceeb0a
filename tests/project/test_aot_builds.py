"""The ahead-of-time builds (``make kernels``, :mod:`mecanum._aot`): which module is taken.

A compiled module is taken only when it records the SHA-256 of today's sources; a build that
cannot compile prints why and what runs instead, and exits 0 so that ``make`` goes on.
"""

from __future__ import annotations

import hashlib
import sys
import types

import pytest

from mecanum import _aot
from mecanum.io import _shortest_build
from mecanum.planning import _topp_build
from mecanum.simulate import _kernels_build

BUILDS = (_topp_build, _kernels_build, _shortest_build)


def test_the_source_hash_is_the_sha256_of_the_sources_in_order(tmp_path):
    (tmp_path / "a.py").write_bytes(b"x = 1\n")
    (tmp_path / "b.py").write_bytes(b"y = 2\n")
    want = hashlib.sha256(b"x = 1\ny = 2\n").hexdigest()
    assert _aot.source_sha256(tmp_path, ("a.py", "b.py")) == want
    assert _aot.source_sha256(tmp_path, ("b.py", "a.py")) != want


def test_a_module_recording_another_hash_is_not_taken(tmp_path, monkeypatch):
    (tmp_path / "k.py").write_text("def f():\n    return 1\n")
    stale = types.ModuleType("mecanum_stale_build")
    stale.source_sha256 = lambda: "0" * 64
    monkeypatch.setitem(sys.modules, "mecanum_stale_build", stale)
    assert _aot.current_module("mecanum_stale_build", tmp_path, ("k.py",)) is None
    stale.source_sha256 = lambda: _aot.source_sha256(tmp_path, ("k.py",))
    assert _aot.current_module("mecanum_stale_build", tmp_path, ("k.py",)) is stale


def test_a_missing_module_is_not_taken(tmp_path):
    (tmp_path / "k.py").write_text("")
    assert _aot.current_module("mecanum._no_such_build", tmp_path, ("k.py",)) is None


def test_a_failed_build_says_what_runs_instead_and_does_not_fail_make(capsys):
    def builder(directory):
        raise OSError("no C compiler")

    assert _aot.main([], "test kernels", builder, lambda: None, "the JIT runs instead") == 0
    out = capsys.readouterr().out
    assert out == (
        "test kernels not compiled ahead of time (OSError: no C compiler); the JIT runs instead\n"
    )


def test_if_stale_builds_only_what_is_stale(capsys):
    built = []
    current = types.ModuleType("current")
    assert _aot.main(["--if-stale"], "k", built.append, lambda: current, "-") == 0
    assert built == [] and capsys.readouterr().out == "k: the compiled module is up to date\n"
    assert (
        _aot.main(["--if-stale"], "k", lambda d: built.append(d) or "p.so", lambda: None, "-") == 0
    )
    assert built == [None] and capsys.readouterr().out == "wrote p.so\n"


@pytest.mark.parametrize("build", BUILDS, ids=lambda b: b.MODULE)
def test_editing_the_kernels_or_the_signatures_makes_a_build_stale(build, tmp_path):
    """A build is current for its kernels and its build module: editing either changes the
    hash it must record."""
    sources = build._SOURCES
    assert sources[-1] == build.__name__.rsplit(".", 1)[1] + ".py"
    for name in sources:
        (tmp_path / name).write_bytes((build._HERE / name).read_bytes())
    assert build.source_sha256(tmp_path) == build.source_sha256()
    for name in sources:
        original = (tmp_path / name).read_bytes()
        (tmp_path / name).write_bytes(original + b"\n")
        assert build.source_sha256(tmp_path) != build.source_sha256(), name
        (tmp_path / name).write_bytes(original)
