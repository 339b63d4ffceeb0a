"""The dynamic runs' RK4 kernel compiled ahead of time, when it is built for today's source.

:func:`mecanum.simulate.dynamic._rk4_compiled` asks :func:`compiled` on every fixed-step run.
The module (``_kernels_compiled``, written by ``make install`` through
:mod:`mecanum.simulate._kernels_build`) is looked up once per process, on the first run (not
when :mod:`mecanum.simulate` is imported), and taken only when it records the source hash of
today's :mod:`mecanum.simulate._kernels`; otherwise (not built, stale, or built by a numba
without ``pycc``) :func:`compiled` is None and the runs take the numba JIT or its Python-float
copies. Loading it imports no numba.

The status codes the kernels return are defined here, with :mod:`mecanum.simulate._kernels`'s
values (``tests/simulate/test_kernels_compiled.py``), so that reading them imports neither
numba nor the Python-float engines (:mod:`mecanum.simulate._plain` takes them from here).
"""

from __future__ import annotations

from types import ModuleType

__all__ = ["DIVERGED", "NONFINITE", "OK", "compiled"]

#: The kernels' status: the run ended, a wheel rate passed the divergence rate, the state
#: became non-finite.
OK, DIVERGED, NONFINITE = 0, 1, 2

_UNSET = object()
#: The module found by the first call (None: no current build); a test may set it to None.
_module: ModuleType | object | None = _UNSET


def compiled() -> ModuleType | None:
    """The ahead-of-time ``rk4_dynamics`` module if current, else None (looked up once)."""
    global _module
    if _module is _UNSET:
        from mecanum.simulate._kernels_build import current_module

        _module = current_module()
    return _module  # type: ignore[return-value]
