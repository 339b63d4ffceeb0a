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
numbers, which ``tests/simulate/test_simulate_dynamic.py`` checks bit for bit. The loop's
source is generated for each run, with the wheel loop and the state updates unrolled and the
robot's constants written in as literals (:func:`_deriv_source`, :func:`_loop_source`): that
halves CPython's time per stage (0.28 → 0.15 s for the 10 s at 1 kHz, same bits).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PLAIN_MAX_WORK", "rk4_dynamics"]

#: Substeps × wheels up to which a run takes this path rather than the compiled kernel:
#: 40,000 stage-wheels ≈ 10 s at 1 kHz of a four-wheel robot ≈ 0.3 s here, about what the
#: compiled kernel needs to load.
PLAIN_MAX_WORK = 48_000

OK, DIVERGED, NONFINITE = 0, 1, 2


def _lit(value) -> str:
    """A float as Python source that evaluates to the same double (repr round-trips)."""
    x = float(value)
    return f"({x!r})" if math.isfinite(x) else f"float('{x!r}')"


def _deriv_source(
    n, voltage_drive, has_motor, J, Minv, m, bx, by, cu, cv, ra, ken, kteff, limit
) -> str:
    """Source of ``deriv(y, u)``: the kernel's ``_deriv`` with the wheel loop unrolled and the
    robot's constants written in as literals.

    Why generated: the loop over wheels, the per-wheel tuple unpacking and the lookups of the
    constants cost more than the arithmetic in CPython; unrolled, a stage takes about half
    the time. Every operation is the kernel's, in its order: the sums start from 0.0 as the
    kernel's do (0.0 + (−0.0) is +0.0, so dropping the 0.0 could change a zero's sign),
    and a rate over the limit returns None before anything is used.
    """
    L = _lit
    lines = [
        "def deriv(y, u):",
        f"    vx = y[{3 + n}]",
        f"    vy = y[{4 + n}]",
        f"    w = y[{5 + n}]",
    ]
    for i in range(n):
        a, b, c = (L(v) for v in J[i])
        lines.append(f"    r{i} = {a} * vx + {b} * vy + {c} * w")
        lines.append(f"    if abs(r{i}) > {L(limit)}:")
        lines.append("        return None")
        if voltage_drive:
            lines.append(f"    t{i} = {L(cu[i])} * u[{i}] - {L(cv[i])} * r{i}")
        else:
            lines.append(f"    t{i} = u[{i}]")
        if has_motor:
            if voltage_drive:
                lines.append(f"    i{i} = (u[{i}] - {L(ken[i])} * r{i}) / {L(ra[i])}")
            else:
                lines.append(f"    i{i} = t{i} / {L(kteff[i])}")
    for k in range(3):
        terms = "".join(f" + t{i} * {L(J[i][k])}" for i in range(n))
        lines.append(f"    g{k} = 0.0{terms}")
    lines.append("    power = 0.0" + "".join(f" + t{i} * r{i}" for i in range(n)))
    if not has_motor:
        lines.append("    elec = 0.0")
    elif voltage_drive:
        lines.append("    elec = 0.0" + "".join(f" + u[{i}] * i{i}" for i in range(n)))
    else:
        lines.append(
            "    elec = 0.0"
            + "".join(f" + ({L(ra[i])} * i{i} + {L(ken[i])} * r{i}) * i{i}" for i in range(n))
        )
    M, mm, bxx, byy = Minv, L(m), L(bx), L(by)
    lines += [
        f"    q0 = g0 - (-{mm} * w * vy - w * w * {byy})",
        f"    q1 = g1 - ({mm} * w * vx + w * w * {bxx})",
        f"    q2 = g2 - w * ({byy} * vx - {bxx} * vy)",
        "    c_ = cos(y[2])",
        "    s_ = sin(y[2])",
        "    return [c_ * vx - s_ * vy, s_ * vx + c_ * vy, w, "
        + "".join(f"r{i}, " for i in range(n))
        + ", ".join(f"{L(M[k][0])} * q0 + {L(M[k][1])} * q1 + {L(M[k][2])} * q2" for k in range(3))
        + ", power, elec]",
    ]
    return "\n".join(lines) + "\n"


def _loop_source(size: int) -> str:
    """Source of the RK4 loop over the substeps with the state updates unrolled."""

    def stage(k: str, f: str) -> str:
        return "[" + ", ".join(f"y[{j}] + {f} * {k}[{j}]" for j in range(size)) + "]"

    update = (
        "["
        + ", ".join(
            f"y[{j}] + sixth * (k1[{j}] + 2.0 * k2[{j}] + 2.0 * k3[{j}] + k4[{j}])"
            for j in range(size)
        )
        + "]"
    )
    return f"""def loop(tt, us, um, rec, y, rows):
    for s in range(len(tt) - 1):
        h = tt[s + 1] - tt[s]
        half = 0.5 * h
        k1 = deriv(y, us[s])
        if k1 is None:
            return DIVERGED, s
        k2 = deriv({stage("k1", "half")}, um[s])
        if k2 is None:
            return DIVERGED, s
        k3 = deriv({stage("k2", "half")}, um[s])
        if k3 is None:
            return DIVERGED, s
        k4 = deriv({stage("k3", "h")}, us[s + 1])
        if k4 is None:
            return DIVERGED, s
        sixth = h / 6.0
        y = {update}
        if not all(map(isfinite, y)):
            return NONFINITE, s + 1
        if rec[s + 1]:
            rows.append(y)
    return OK, len(tt) - 1
"""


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
    rows_J = [[float(v) for v in row] for row in J]
    rows_M = [[float(v) for v in row] for row in Minv]
    source = _deriv_source(
        n,
        bool(voltage_drive),
        bool(has_motor),
        rows_J,
        rows_M,
        m,
        bx,
        by,
        cu,
        cv,
        ra,
        ken,
        kteff,
        limit,
    ) + _loop_source(size)
    namespace = {
        "cos": math.cos,
        "sin": math.sin,
        "isfinite": math.isfinite,
        "OK": OK,
        "DIVERGED": DIVERGED,
        "NONFINITE": NONFINITE,
    }
    exec(compile(source, "<mecanum.simulate._plain>", "exec"), namespace)
    rows: list[list[float]] = []
    y = [float(v) for v in y0]
    if bool(record[0]):
        rows.append(list(y))
    status, reached = namespace["loop"](
        times.tolist(), u_start.tolist(), u_mid.tolist(), record.tolist(), y, rows
    )
    return np.array(rows).reshape(-1, size), status, reached
