"""Compile the CSV writer's number formatting ahead of time into an extension module.

Why: :mod:`mecanum.io._shortest` writes ``repr``'s text of float64 values 20–50 times
quicker than ``float.__repr__``, but it is written for numba, whose import alone would cost
a one-shot command more than the formatting saves. ``make kernels`` (part of ``make
install``) compiles it with numba's ``pycc`` into ``mecanum/io/_shortest_compiled*.so``
(:mod:`mecanum._aot`), which loads in about a millisecond without numba.
:func:`current_module` returns it when it records today's source hash; without it (not
built, stale, no ``pycc``) :func:`mecanum.io.results.write_timeseries_csv` formats with
``repr`` — the same bytes, more slowly.

Run ``python -m mecanum.io._shortest_build [DIR | --if-stale]``.
"""

from __future__ import annotations

from pathlib import Path

from mecanum import _aot

__all__ = ["MAX_CHARS", "MODULE", "build", "current_module", "source_sha256"]

#: The extension module's name, inside mecanum.io.
MODULE = "_shortest_compiled"
#: The longest text of one float64 (``-2.2250738585072014e-308``), in bytes.
MAX_CHARS = 24
_HERE = Path(__file__).resolve().parent
_SOURCES = ("_shortest.py", "_shortest_build.py")


def _functions():
    from numba.core import types

    from mecanum.io import _shortest

    bits = types.Array(types.uint64, 2, "C", readonly=True)
    out = types.Array(types.uint8, 1, "C")
    return {"format_rows": (_shortest.format_rows, types.int64(bits, out))}


# without the GIL: io.results formats the two halves of a large table side by side
_BUILD = _aot.Build(f"mecanum.io.{MODULE}", _HERE, _SOURCES, _functions,
                    what="CSV number formatting", fallback="repr formats instead",
                    release_gil=True)  # fmt: skip
source_sha256 = _BUILD.source_sha256
build = _BUILD.build
current_module = _BUILD.current_module
main = _BUILD.main


if __name__ == "__main__":
    raise SystemExit(main())
