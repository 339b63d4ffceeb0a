"""Compile the dynamic runs' RK4 kernel ahead of time into an extension module (``make install``).

Why: ``mecanum simulate --robot thesis --torques ... --t-end 10 --dt 0.001 --method rk4
--step 0.001`` must finish in 0.25 s as a whole process (issue 18). The numba kernel
:func:`mecanum.simulate._kernels.rk4_dynamics` does those 10,000 substeps in a few
milliseconds, but importing numba and loading its cached machine code costs 0.4–0.6 s in a new
process, so a one-shot run took the Python-float copies instead (the twist-split RK4 of
:mod:`mecanum.simulate._twist_rk4`, 0.13–0.15 s for that run, or the plain loop of
:mod:`mecanum.simulate._plain` under voltages). numba's own ahead-of-time compiler
(``numba.pycc``) turns the same function into ``mecanum/simulate/_kernels_compiled*.so``, which
loads in about a millisecond and needs no numba at run time.
:mod:`mecanum.simulate._kernels_engine` takes it when its recorded source hash is that of
today's kernel, and the JIT or the Python-float copies otherwise (no build, a stale build, or a
numba without ``pycc``, which numba has announced it will retire).

Both are the same Python function compiled by the same LLVM without fast-math, so both give the
same bits (``tests/simulate/test_kernels_compiled.py`` compares them on several robots, both
drives and the stopping cases).

The build itself is :mod:`mecanum._aot`'s. Run ``python -m mecanum.simulate._kernels_build
[DIR]``; it writes into the package directory by default and prints what it wrote. With
``--if-stale`` it builds only when the package's module is missing or records another hash.
"""

from __future__ import annotations

from pathlib import Path

from mecanum import _aot

__all__ = ["MODULE", "build", "current_module", "source_sha256"]

#: The extension module's name, inside mecanum.simulate.
MODULE = "_kernels_compiled"
_HERE = Path(__file__).resolve().parent
#: The files whose text decides the compiled module: the kernel and this signature.
_SOURCES = ("_kernels.py", "_kernels_build.py")


def _signatures():
    from numba.core import types

    # The arguments as dynamic._rk4_compiled passes them: y0, times, u_start, u_mid, record,
    # J, Minv, m, bx, by, voltage_drive, cu, cv, has_motor, ra, ken, kteff, limit.
    # C-contiguous arrays: the kernel took 2.5 ms for the 10,000 substeps of the thesis run
    # against 4.0 ms with layout "A" (any strides). A compiled module does not check the
    # layout it is given (a strided array gives wrong numbers, not an error), so the caller
    # passes every array through np.ascontiguousarray.
    f8_1, f8_2 = types.Array(types.float64, 1, "C"), types.Array(types.float64, 2, "C")
    b1_1 = types.Array(types.boolean, 1, "C")
    f8, i8, b1 = types.float64, types.int64, types.boolean
    args = (f8_1, f8_1, f8_2, f8_2, b1_1, f8_2, f8_2, f8, f8, f8, b1, f8_1, f8_1, b1)
    args += (f8_1, f8_1, f8_1, f8)
    rows = types.Array(types.float64, 2, "A")  # a slice of the output when the run stops
    return {"rk4_dynamics": types.Tuple((rows, i8, i8))(*args)}


def _functions():
    from mecanum.simulate import _kernels as kernels

    return {name: (getattr(kernels, name), sig) for name, sig in _signatures().items()}


_BUILD = _aot.Build(f"mecanum.simulate.{MODULE}", _HERE, _SOURCES, _functions,
                    what="dynamic RK4 kernel",
                    fallback="the numba JIT and the Python-float RK4 run instead")  # fmt: skip
source_sha256 = _BUILD.source_sha256
build = _BUILD.build
current_module = _BUILD.current_module
main = _BUILD.main


if __name__ == "__main__":
    raise SystemExit(main())
