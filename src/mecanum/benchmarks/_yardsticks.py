"""Compiled yardsticks of the batch benchmark (numba; imported only by it).

- :func:`straightforward_batch`: the general model's compiled RK4 kernel
  (``mecanum.simulate._kernels.rk4_dynamics``: the wheel loop and libm cos/sin of ψ at every
  stage) run for B robots with ``prange`` — the kernel one writes first, which the
  heading-free batch kernel is measured against.
- :func:`evenly_split_batch`: the batch kernel's own blocks, split evenly among the threads
  up front (``prange``'s schedule), where ``rk4_batch`` hands them out one at a time.
- :func:`fma_peak`: a floating-point rate as the compiler reaches it: every thread runs
  :data:`LANES` independent chains of fused multiply-adds. The chains live in an array, which
  the compiler holds in registers or not depending on their count; on the AMD guests it
  reaches about half of OpenBLAS's matrix product, which the batch benchmark measures beside
  it and takes as the roof where it is higher.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mecanum.simulate._batch_kernels import CHUNK, _integrate_block
from mecanum.simulate._kernels import rk4_dynamics

__all__ = ["LANES", "evenly_split_batch", "fma_peak", "straightforward_batch"]

#: Independent FMA chains per thread: 16 vectors of 4 doubles, enough to cover the FMA
#: latency (4 cycles) on both FMA ports (2 per cycle needs 8 chains in flight).
LANES = 64

# The two yardsticks that run another module's kernel are compiled afresh in every run, not
# cached: numba keys a cached function on the file that defines it, not on the functions it
# calls, so after an edit of ``_batch_kernels`` or ``_kernels`` a cached copy here would
# still run the former kernel, and the benchmark would compare the kernel with its own past.
# Compiling them costs a few seconds of a benchmark run, outside the timed calls.


@njit(cache=False, parallel=True)
def straightforward_batch(y0, u, jac, minv, mass, bx, by, voltage_drive, cu, cv, has_motor, ra,
                          ken, kteff, n_steps, h, limit):  # fmt: skip
    """RK4 of B robots, state (x, y, ψ, φ, ν, W, E_el) (B, 8 + n), inputs constant (B, n).

    Every robot runs the general model's kernel ``rk4_dynamics`` (as ``simulate_dynamics``
    with ``method="rk4"`` does, recording only the final state) on its own thread's share.
    Returns the final states (B, 8 + n) and a status per robot (0 ok, else the kernel's
    failure code).
    """
    B = y0.shape[0]
    n = jac.shape[1]
    out = y0.copy()
    status = np.zeros(B, dtype=np.int64)
    times = h * np.arange(n_steps + 1.0)
    record = np.zeros(n_steps + 1, dtype=np.bool_)
    record[-1] = True
    for b in prange(B):
        # the constant inputs at every stage time, without storing them per step
        u_start = np.broadcast_to(u[b], (n_steps + 1, n))
        u_mid = np.broadcast_to(u[b], (n_steps, n))
        rows, code, _ = rk4_dynamics(y0[b], times, u_start, u_mid, record, jac[b], minv[b],
                                     mass[b], bx[b], by[b], voltage_drive, cu[b], cv[b],
                                     has_motor, ra[b], ken[b], kteff[b], limit)  # fmt: skip
        status[b] = code
        if code == 0:
            out[b] = rows[-1]
    return out, status


@njit(cache=False, parallel=True, error_model="numpy")
def evenly_split_batch(state, params, u, u_index, jac, motor, n_steps, h, steps_per_segment,
                       voltage_drive, has_motor, record_every, records, rate_limit, status,
                       fail_step):  # fmt: skip
    """``rk4_batch``, its arguments and its blocks, with the blocks split evenly among the
    threads before the loop starts, as ``prange`` does: each thread integrates its share
    whatever the speed of its core, and the call waits for the slowest share."""
    n_blocks = (state.shape[1] + CHUNK - 1) // CHUNK
    for b in prange(n_blocks):
        _integrate_block(b, state, params, u, u_index, jac, motor, n_steps, h,
                         steps_per_segment, voltage_drive, has_motor, record_every, records,
                         rate_limit, status, fail_step)  # fmt: skip


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _fma_chains(a, b, repeats):
    x = np.ones(LANES)
    for _ in range(repeats):
        for j in range(LANES):
            x[j] = x[j] * a + b
    return x.sum()


@njit(cache=True, parallel=True)
def fma_peak(threads, a, b, repeats):
    """Run ``threads`` × :data:`LANES` chains of ``repeats`` FMAs x ← a x + b; 2 flops each.

    Returns the chains' sums (B,), so that the work cannot be optimised away.
    """
    out = np.empty(threads)
    for t in prange(threads):
        out[t] = _fma_chains(a, b, repeats)
    return out
