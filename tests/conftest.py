"""Shared fixtures: the robots most tests use, and the builds shared by the whole run.

Tolerances live in each test module beside the reason that sizes them; hypothesis
settings are given per test (``derandomize=True`` so every run draws the same cases,
``deadline=None`` because timings never decide a test).

This file is the rootdir conftest of ``tests/`` (which has no ``__init__.py``), so with
pytest's default "prepend" import mode ``tests/`` is on ``sys.path``: the helper modules
beside it import from any ``tests/<area>/`` as ``from robots import ...``,
``from cli_support import ...``, ``from hang import within`` and
``from browser.harness import ...``.

Expensive outputs (``mecanum demo``, the example scenarios) are built once per test run,
not once per pytest-xdist worker: :func:`shared_directory` is xdist's documented recipe,
a file lock and a cache in the directory all workers share
(``tmp_path_factory.getbasetemp().parent``). The tests that read them form one pytest-xdist
group, and so do the tests of each file that pays a per-process cost (``ONE_WORKER_FILES``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from cli_support import DEMO_ARGV, EXAMPLE_ARGV
from mecanum.geometry import RobotSpec, preset
from mecanum.kinematics import KinematicModel

#: Types that a test may hand to ``record_property``: pytest-xdist sends a test's report
#: from its worker to the controller through execnet, which serialises builtins only (a
#: ``numpy.float64`` crashes the worker with "can't serialize", and the run with it).
PROPERTY_TYPES = (str, int, float, bool, type(None))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item):
    """Fail a test that records a property execnet cannot send, with or without xdist."""
    result = yield
    bad = [(k, type(v).__name__) for k, v in item.user_properties if type(v) not in PROPERTY_TYPES]
    if bad:
        raise TypeError(
            f"record_property values must be str, int, float, bool or None, got {bad} "
            "(pytest-xdist cannot send them from its worker)"
        )
    return result


@contextlib.contextmanager
def _file_lock(path: Path) -> Iterator[None]:
    """An exclusive lock on ``path`` (created if missing), held for the block."""
    with open(path, "a+b") as handle:
        if os.name == "nt":  # pragma: no cover - the test machines are POSIX
            import msvcrt

            handle.seek(0)
            while True:
                try:
                    msvcrt.locking(handle.fileno(), msvcrt.LK_LOCK, 1)
                    break
                except OSError:  # LK_LOCK gives up after 10 s: try again
                    continue
            try:
                yield
            finally:
                handle.seek(0)
                msvcrt.locking(handle.fileno(), msvcrt.LK_UNLCK, 1)
        else:
            import fcntl

            fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


def shared_directory(
    tmp_path_factory: pytest.TempPathFactory, name: str, build: Callable[[Path], None]
) -> Path:
    """Directory ``name``, filled by ``build(directory)`` once per test run.

    Under pytest-xdist the first worker that asks builds it, under a file lock, in the
    base directory all the workers share; the others wait for the lock and reuse it. A
    build that raises leaves no "done" mark: the next worker that asks builds it again
    (and fails the same way), from an empty directory. Without xdist it is built in this
    session's base directory. Tests must not change what they are given.
    """
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        directory = tmp_path_factory.getbasetemp() / name
        directory.mkdir()
        build(directory)
        return directory
    root = tmp_path_factory.getbasetemp().parent
    directory, done = root / name, root / f"{name}.done"
    with _file_lock(root / f"{name}.lock"):
        if not done.exists():
            if directory.exists():  # an earlier build failed half-way
                shutil.rmtree(directory)
            directory.mkdir()
            build(directory)
            done.touch()
    return directory


#: Fixtures built once per run that several test files read (the demo report, the example
#: scenarios' outputs): the tests that use them form one pytest-xdist group, so that one
#: worker builds them and runs those tests while the other workers run the rest, instead of
#: a second worker idling on the build's lock (``make test`` runs ``--dist loadgroup``).
SHARED_BUILDS = {"demo_build", "example_runs"}

#: Test files whose tests share a cost that every process pays once: a kernel compiled by
#: numba's JIT on a cold cache (a fresh clone has none), a module-scoped fixture. Each file is
#: a pytest-xdist group of its own, so that one worker pays it instead of each worker that
#: runs one of its tests. The costs, measured on the 2-core machine from a fresh clone
#: (2026-12-25), paid by both workers before: the batch kernel's compile (``rk4_batch``,
#: parallel) 10 s; the JIT of the dynamic RK4 kernel, to compare with the compiled-ahead one,
#: 4 s; the JIT of the time-law kernels 3.5 s; the refined plan of the transcription tests
#: 3 s; the symbolic derivations of the dynamics tests 3.5 s.
ONE_WORKER_FILES = {
    "tests/simulate/test_simulate_batch.py",
    "tests/simulate/test_kernels_compiled.py",
    "tests/planning/test_topp_compiled.py",
    "tests/planning/test_transcription.py",
    "tests/dynamics/test_dynamics_symbolic.py",
}


def pytest_collection_modifyitems(config, items):
    root = Path(__file__).resolve().parents[1]
    one_worker = {root / name: name for name in ONE_WORKER_FILES}
    for item in items:
        if SHARED_BUILDS & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.xdist_group("shared-builds"))
        elif (name := one_worker.get(Path(item.path).resolve())) is not None:
            item.add_marker(pytest.mark.xdist_group(name))


@pytest.fixture(scope="session")
def thesis() -> RobotSpec:
    """Thesis §2.2 simulation robot: l = 0.1 m, d = 0.05 m, R = 0.01 m, δ = (45, −45, −45, 45)°."""
    return preset("thesis")


@pytest.fixture(scope="session")
def thesis_model(thesis) -> KinematicModel:
    return KinematicModel(thesis)


@pytest.fixture(scope="session")
def demo_build(tmp_path_factory) -> Path:
    """``mecanum demo --out PARENT/report`` run once for the test run: the report directory.

    The demo takes about 17 s (its sections computed side by side in a pool of processes, 26 s
    in one); the tests that read its report (its sections, the browser, the files it writes)
    share this build, across the xdist workers too, and must not change it. PARENT holds
    nothing else.
    """
    from mecanum.cli import main

    def build(parent: Path) -> None:
        assert main([*DEMO_ARGV, str(parent / "report")]) == 0

    return shared_directory(tmp_path_factory, "demo-session", build) / "report"


@pytest.fixture(scope="session")
def example_runs(tmp_path_factory) -> dict[str, Path]:
    """Every scenario of ``examples/`` run once for the test run: file name → its output.

    ``mecanum run examples/NAME.toml --out DIR/NAME`` for every ``examples/*.toml`` that is
    not a sweep specification (``sweep-*.toml``), into directories that did not exist.
    """
    from mecanum.cli import main

    examples = Path(__file__).resolve().parents[1] / "examples"
    scenarios = sorted(p for p in examples.glob("*.toml") if not p.name.startswith("sweep-"))

    def build(root: Path) -> None:
        for path in scenarios:
            argv = [a.format(scenario=path) for a in EXAMPLE_ARGV]
            assert main([*argv, str(root / path.stem)]) == 0, path.name

    root = shared_directory(tmp_path_factory, "example-runs", build)
    return {p.name: root / p.stem for p in scenarios}
