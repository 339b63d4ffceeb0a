"""Compile the time law's kernels ahead of time into an extension module (``make install``).

Why: a plan in a new process paid about 0.4 s to import numba and load its cached kernels
(numba builds its CPU target context first), more than the cold plan's whole budget of issue
15 (0.3 s). numba's own ahead-of-time compiler (``numba.pycc``) turns the same functions of
:mod:`mecanum.planning._topp_kernels` into ``mecanum/planning/_topp_compiled*.so``, which loads
in a millisecond and needs no numba at run time. :mod:`mecanum.planning._topp_engine` takes it
when its recorded source hash is that of today's kernels, and the numba JIT otherwise (no
build, a stale build, or a numba without ``pycc``, which numba has announced it will retire).

The kernels are the same Python functions compiled by the same LLVM without fast-math, so
both give the same bits (``tests/planning/test_topp_compiled.py`` compares them call by call
on the kernels' inputs of a real plan).

The build itself is :mod:`mecanum._aot`'s. Run ``python -m mecanum.planning._topp_build [DIR]``;
it writes into the package directory by default and prints what it wrote. ``make install``
runs it with ``--if-stale``: it then builds only when the package's module is missing or
records another source hash.
"""

from __future__ import annotations

from pathlib import Path

from mecanum import _aot

__all__ = ["MODULE", "build", "current_module", "source_sha256"]

#: The extension module's name, inside mecanum.planning.
MODULE = "_topp_compiled"
_HERE = Path(__file__).resolve().parent
#: The files whose text decides the compiled module: the kernels and these signatures.
_SOURCES = ("_topp_kernels.py", "_topp_build.py")


def _signatures():
    from numba.core import types

    f8_1, f8_2 = types.Array(types.float64, 1, "A"), types.Array(types.float64, 2, "A")
    # The Fourier–Motzkin pairs are cached per robot and read-only (topp._pairs).
    i8_1r = types.Array(types.int64, 1, "A", readonly=True)
    f8_1r = types.Array(types.float64, 1, "A", readonly=True)
    rows = types.UniTuple(f8_2, 3)
    i8, f8 = types.int64, types.float64
    return {
        "backward": f8_1(f8_2, f8_2, f8_2, f8_2, f8_2, f8_2, f8_1, f8_1),
        "forward": types.Tuple((f8_1, f8_1, i8))(f8_2, f8_2, f8_2, f8_1, f8_1, i8),
        "combine": f8_2(f8_2, i8_1r, i8_1r, f8_1r, f8_1r, i8_1r),
        "split": types.Tuple((rows, rows, rows))(f8_2, f8_2, f8_2, f8_2, f8, f8),
        "max_velocity": types.Tuple((f8_1, i8))(*([f8_2] * 9), f8_1, i8, i8),
    }


def _functions():
    from mecanum.planning import _topp_kernels as kernels

    return {name: (getattr(kernels, name), sig) for name, sig in _signatures().items()}


_BUILD = _aot.Build(f"mecanum.planning.{MODULE}", _HERE, _SOURCES, _functions,
                    what="time-law kernels", fallback="the numba JIT runs instead")  # fmt: skip
source_sha256 = _BUILD.source_sha256
build = _BUILD.build
current_module = _BUILD.current_module
main = _BUILD.main


if __name__ == "__main__":
    raise SystemExit(main())
