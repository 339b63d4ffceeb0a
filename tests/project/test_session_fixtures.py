"""The test run's own machinery (tests/conftest.py): shared builds, the groups of tests that
one worker runs, and recorded properties.

:func:`conftest.shared_directory` builds an expensive output once per test run even under
pytest-xdist, and builds it again after a failed attempt; the tests that read such a build,
and those of each file in ``ONE_WORKER_FILES``, form a group that one worker runs; the
``pytest_runtest_call`` wrapper fails a test that records a property pytest-xdist cannot send
to its controller (a ``numpy.float64`` once crashed a worker, and the run with it).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import execnet
import numpy as np
import pytest


def _root_conftest():
    # By its path: with conftest.py files in test subdirectories (tests/server, tests/convert)
    # the module name ``conftest`` may be any of them.
    path = Path(__file__).parents[1] / "conftest.py"
    spec = importlib.util.spec_from_file_location("mecanum_tests_root_conftest", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_ROOT = _root_conftest()
pytest_runtest_call, shared_directory = _ROOT.pytest_runtest_call, _ROOT.shared_directory


class _Factory:
    """The part of ``tmp_path_factory`` that :func:`shared_directory` uses."""

    def __init__(self, basetemp):
        self.basetemp = basetemp

    def getbasetemp(self):
        return self.basetemp


def test_a_shared_directory_is_built_once_for_all_workers(tmp_path, monkeypatch):
    builds = []

    def build(directory):
        builds.append(directory)
        (directory / "out.txt").write_text("built", encoding="utf-8")

    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw0")
    first = shared_directory(_Factory(tmp_path / "popen-gw0"), "thing", build)
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    second = shared_directory(_Factory(tmp_path / "popen-gw1"), "thing", build)
    assert first == second == tmp_path / "thing" and builds == [first]
    assert (first / "out.txt").read_text(encoding="utf-8") == "built"


def test_a_failed_build_is_built_again_from_an_empty_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw0")

    def failing(directory):
        (directory / "half").write_text("x", encoding="utf-8")
        raise RuntimeError("build failed")

    with pytest.raises(RuntimeError, match="build failed"):
        shared_directory(_Factory(tmp_path / "popen-gw0"), "thing", failing)
    seen = []
    shared_directory(_Factory(tmp_path / "popen-gw1"), "thing", lambda d: seen.extend(d.iterdir()))
    assert seen == []  # the half-written attempt is gone


def test_without_xdist_the_build_is_this_sessions(tmp_path, monkeypatch):
    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)
    got = shared_directory(_Factory(tmp_path), "thing", lambda d: None)
    assert got == tmp_path / "thing" and got.is_dir()


class _Item:
    def __init__(self, properties):
        self.user_properties = properties


def _call(properties) -> None:
    """Drive the ``pytest_runtest_call`` wrapper around a test that recorded ``properties``."""
    wrapper = pytest_runtest_call(_Item(properties))
    next(wrapper)
    with pytest.raises(StopIteration):
        wrapper.send(None)


def test_a_property_execnet_cannot_send_fails_the_test():
    with pytest.raises(execnet.DumpError):  # why: what crashed the worker
        execnet.dumps(np.float64(1.5))
    _call([("p50_ms", 1.5), ("n", 3), ("name", "x"), ("ok", True), ("none", None)])
    with pytest.raises(TypeError, match=r"record_property values .* \[\('p50_ms', 'float64'\)\]"):
        _call([("p50_ms", np.float64(1.5))])


def test_every_one_worker_file_exists():
    # A renamed or moved file would silently lose its group (and its worker again pay the cost).
    root = Path(__file__).parents[2]
    missing = sorted(f for f in _ROOT.ONE_WORKER_FILES if not (root / f).is_file())
    assert missing == []


class _Collected:
    """The part of a collected test item that ``pytest_collection_modifyitems`` reads."""

    def __init__(self, path, fixturenames=()):
        self.path, self.fixturenames, self.markers = path, fixturenames, []

    def add_marker(self, marker):
        self.markers.append(marker)


def test_the_tests_of_a_one_worker_file_form_one_group_and_the_others_none():
    root = Path(__file__).parents[2]
    name = sorted(_ROOT.ONE_WORKER_FILES)[0]
    items = [_Collected(root / name), _Collected(root / name), _Collected(Path(__file__)),
             _Collected(root / name, ("demo_build",))]  # fmt: skip
    _ROOT.pytest_collection_modifyitems(None, items)
    marks = [[(m.name, *m.args) for m in i.markers] for i in items]
    group, shared = ("xdist_group", name), ("xdist_group", "shared-builds")
    assert marks == [[group], [group], [], [shared]]
