"""The fixed-step RK4 of :mod:`mecanum.simulate._kernels` on plain Python floats.

Why a second copy of the kernel: a single short run (the 10 s at 1 kHz of a command-line
``mecanum simulate``) spends about 0.3 s importing numba and 0.3–0.5 s loading the cached
machine code before the first step, while the whole run takes a few milliseconds
compiled. The same loop on Python floats (no numpy in the loop: scalar numpy operations
cost ten times a float's) runs about 1.5 µs per stage and wheel, so below
:data:`PLAIN_MAX_WORK` stage-wheels it finishes before numba would have started.

The arithmetic is the kernel's, operation for operation, in the same order and in IEEE
double precision without contraction (numba runs with ``fastmath=False``), and the heading's
cosine and sine come from the same libm through :mod:`math`: the two engines give the same
numbers, which ``tests/simulate/test_simulate_dynamic.py`` checks bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.simulate._kernels_engine import DIVERGED, NONFINITE, OK

__all__ = ["PLAIN_MAX_WORK", "rk4_dynamics"]

#: Substeps × wheels up to which a run takes this path rather than the compiled kernel:
#: 40,000 stage-wheels ≈ 10 s at 1 kHz of a four-wheel robot ≈ 0.3 s here, about what the
#: compiled kernel needs to load.
PLAIN_MAX_WORK = 48_000


def rk4_dynamics(
    y0,
    times,
    u_start,
    u_mid,
    record,
    J,
    Minv,
    m,
    bx,
    by,
    voltage_drive,
    cu,
    cv,
    has_motor,
    ra,
    ken,
    kteff,
    limit,
):
    """The compiled kernel's ``rk4_dynamics`` (same arguments, same results) in Python."""
    n = J.shape[0]
    size = y0.shape[0]
    Jr = [tuple(float(v) for v in row) for row in J]
    M0, M1, M2 = (tuple(float(v) for v in row) for row in Minv)
    cu_, cv_ = [float(v) for v in cu], [float(v) for v in cv]
    ra_, ken_, kt_ = [float(v) for v in ra], [float(v) for v in ken], [float(v) for v in kteff]
    m, bx, by, limit = float(m), float(bx), float(by), float(limit)
    wheels = range(n)
    cos, sin, isfinite = math.cos, math.sin, math.isfinite

    def deriv(y, u):
        vx, vy, w = y[3 + n], y[4 + n], y[5 + n]
        g0 = g1 = g2 = power = elec = 0.0
        rates = [0.0] * n
        for i in wheels:
            a, b, c = Jr[i]
            rate = a * vx + b * vy + c * w
            if abs(rate) > limit:
                return None
            ui = u[i]
            tau = cu_[i] * ui - cv_[i] * rate if voltage_drive else ui
            rates[i] = rate
            g0 += tau * a
            g1 += tau * b
            g2 += tau * c
            power += tau * rate
            if has_motor:
                if voltage_drive:
                    current = (ui - ken_[i] * rate) / ra_[i]
                    elec += ui * current
                else:
                    current = tau / kt_[i]
                    elec += (ra_[i] * current + ken_[i] * rate) * current
        r0 = g0 - (-m * w * vy - w * w * by)
        r1 = g1 - (m * w * vx + w * w * bx)
        r2 = g2 - w * (by * vx - bx * vy)
        c_, s_ = cos(y[2]), sin(y[2])
        return [
            c_ * vx - s_ * vy,
            s_ * vx + c_ * vy,
            w,
            *rates,
            M0[0] * r0 + M0[1] * r1 + M0[2] * r2,
            M1[0] * r0 + M1[1] * r1 + M1[2] * r2,
            M2[0] * r0 + M2[1] * r1 + M2[2] * r2,
            power,
            elec,
        ]

    rec = record.tolist()
    tt = times.tolist()
    us, um = u_start.tolist(), u_mid.tolist()
    rows = []
    y = [float(v) for v in y0]
    if rec[0]:
        rows.append(list(y))
    idx = range(size)
    for s in range(len(tt) - 1):
        h = tt[s + 1] - tt[s]
        half = 0.5 * h
        k1 = deriv(y, us[s])
        if k1 is None:
            return np.array(rows).reshape(-1, size), DIVERGED, s
        k2 = deriv([y[j] + half * k1[j] for j in idx], um[s])
        if k2 is None:
            return np.array(rows).reshape(-1, size), DIVERGED, s
        k3 = deriv([y[j] + half * k2[j] for j in idx], um[s])
        if k3 is None:
            return np.array(rows).reshape(-1, size), DIVERGED, s
        k4 = deriv([y[j] + h * k3[j] for j in idx], us[s + 1])
        if k4 is None:
            return np.array(rows).reshape(-1, size), DIVERGED, s
        sixth = h / 6.0
        y = [y[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) for j in idx]
        if not all(map(isfinite, y)):
            return np.array(rows).reshape(-1, size), NONFINITE, s + 1
        if rec[s + 1]:
            rows.append(y)
    return np.array(rows).reshape(-1, size), OK, len(tt) - 1
