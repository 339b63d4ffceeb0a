"""numba kernels compiled ahead of time into extension modules (``make kernels``).

Why: importing numba and loading its cached kernels costs 0.4–0.6 s in a new process (numba
builds its CPU target context first), more than a one-shot command's whole budget. numba's
own ahead-of-time compiler (``numba.pycc``) turns the same Python functions into an
extension module that loads in about a millisecond and needs no numba at run time. They are
the same functions through the same LLVM without fast-math, so both give the same bits; each
user of this module has a test that compares them.

A build records the SHA-256 of the source files that decide it (the kernels and their
signatures); :func:`current_module` returns the module only when that hash is today's, so a
changed kernel never runs stale (it runs through the JIT, or the plain Python copy, until
``make kernels`` rebuilds). Each build module (``planning/_topp_build.py``,
``simulate/_kernels_build.py``, ``io/_shortest_build.py``) describes its module as a
:class:`Build` (name, sources, functions and signatures) and exposes that build's
``source_sha256``, ``build``, ``current_module`` and ``main``; ``python -m <build module>
--if-stale`` runs :func:`main`.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

__all__ = ["Build", "build", "current_module", "main", "source_sha256"]


def source_sha256(directory: Path, sources: Sequence[str]) -> str:
    """SHA-256 of the text of ``sources`` (file names in ``directory``), in that order."""
    digest = hashlib.sha256()
    for name in sources:
        digest.update((Path(directory) / name).read_bytes())
    return digest.hexdigest()


def build(
    module: str,
    functions: Mapping[str, tuple[Callable, Any]],
    directory: Path,
    sources: Sequence[str],
    out: Path | None = None,
    *,
    release_gil: bool = False,
) -> Path:
    """Compile ``functions`` (export name → (njit function, numba signature)) into ``module``.

    The module is written into ``out`` (default ``directory``, the package's own) and also
    exports ``source_sha256()``, the hash of ``sources`` in ``directory`` at build time.
    With ``release_gil`` the exported functions run without the GIL (numba's ``nogil``; they
    must touch no Python object), so that two threads can run them at once.

    Raises
    ------
    ImportError
        If this numba has no ``pycc`` (numba has announced it will retire it).
    """
    target = Path(out) if out is not None else Path(directory)
    with warnings.catch_warnings(), _gil_released(release_gil):
        # pycc is "pending deprecation" in numba: it works, and the callers have a fallback.
        warnings.simplefilter("ignore")
        from numba.core import types
        from numba.pycc import CC

        cc = CC(module)
        cc.output_dir = str(target)
        cc.verbose = False
        for name, (function, signature) in functions.items():
            cc.export(name, signature)(getattr(function, "py_func", function))
        digest = source_sha256(directory, sources)

        def recorded_sha256():
            return digest

        cc.export("source_sha256", types.unicode_type())(recorded_sha256)
        cc.compile()
    return target / cc.output_file


@contextlib.contextmanager
def _gil_released(release: bool):
    """pycc compiles its exports with default flags; where asked, with ``release_gil`` set.

    pycc has no option for it, but its wrapper honours the flag as numba's JIT does
    (``nogil=True``): the flags class pycc instantiates is swapped for the build's duration.
    """
    if not release:
        yield
        return
    from numba.pycc import compiler

    flags = compiler.Flags

    class NoGilFlags(flags):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.release_gil = True

    compiler.Flags = NoGilFlags
    try:
        yield
    finally:
        compiler.Flags = flags


def current_module(name: str, directory: Path, sources: Sequence[str]) -> ModuleType | None:
    """The compiled module ``name`` (dotted) if it records the hash of ``sources``; else None."""
    try:
        compiled = importlib.import_module(name)
    except ImportError:
        return None
    return compiled if compiled.source_sha256() == source_sha256(directory, sources) else None


def main(
    argv: Sequence[str],
    what: str,
    builder: Callable[[Path | None], Path],
    current: Callable[[], ModuleType | None],
    fallback: str,
) -> int:
    """The build modules' command line: ``[DIR]`` builds there, ``--if-stale`` only if stale.

    A build that fails (no ``pycc``, no C compiler, ...) prints why and what runs instead
    (``fallback``) and exits 0: ``make`` never fails for it.
    """
    args = list(argv)
    if args == ["--if-stale"]:
        if current() is not None:
            print(f"{what}: the compiled module is up to date")
            return 0
        args = []
    try:
        path = builder(Path(args[0]) if args else None)
    except Exception as exc:  # the fallback serves; never fail make
        print(f"{what} not compiled ahead of time ({type(exc).__name__}: {exc}); {fallback}")
        return 0
    print(f"wrote {path}")
    return 0


class Build:
    """One extension module compiled ahead of time, as a build module describes it.

    Parameters
    ----------
    name : str
        The compiled module's dotted name (``mecanum.io._shortest_compiled``).
    directory : Path
        The package directory: the sources are read there and the module written there.
    sources : sequence of str
        The files whose text decides the build (the kernels, then the build module).
    functions : callable
        Returns export name → (njit function, numba signature); called only to build, so
        that looking the module up imports no numba.
    what, fallback : str
        What the module is and what runs without it, for :func:`main`'s lines.
    release_gil : bool, default False
        Build the exports without the GIL (:func:`build`).
    """

    def __init__(self, name: str, directory: Path, sources: Sequence[str],
                 functions: Callable[[], Mapping[str, tuple[Callable, Any]]], *, what: str,
                 fallback: str, release_gil: bool = False) -> None:  # fmt: skip
        self.name = name
        self.directory = Path(directory)
        self.sources = tuple(sources)
        self.functions = functions
        self.what = what
        self.fallback = fallback
        self.release_gil = release_gil

    def source_sha256(self, directory: Path | None = None) -> str:
        """SHA-256 of the sources (in ``directory``, default the package's): what a build is
        current for."""
        return source_sha256(self.directory if directory is None else directory, self.sources)

    def build(self, directory: Path | None = None) -> Path:
        """Compile into ``directory`` (default: the package's); the module's path.

        Raises
        ------
        ImportError
            If this numba has no ``pycc`` (the fallback then runs).
        """
        module = self.name.rsplit(".", 1)[1]
        return build(module, self.functions(), self.directory, self.sources, directory,
                     release_gil=self.release_gil)  # fmt: skip

    def current_module(self) -> ModuleType | None:
        """The package's compiled module if it records today's source hash, else None."""
        return current_module(self.name, self.directory, self.sources)

    def main(self, argv: Sequence[str] | None = None) -> int:
        """The command line ``python -m <build module> [DIR | --if-stale]`` (:func:`main`)."""
        args = sys.argv[1:] if argv is None else argv
        return main(args, self.what, self.build, self.current_module, self.fallback)
