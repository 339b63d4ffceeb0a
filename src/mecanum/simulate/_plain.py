"""The fixed-step RK4 of :mod:`mecanum.simulate._kernels` on plain Python floats.

Why a second copy of the kernel: a single short run (the 10 s at 1 kHz of a command-line
``mecanum simulate``) spends about 0.3 s importing numba and 0.3–0.5 s loading the cached
machine code before the first step, while the whole run takes a few milliseconds
compiled. The same loop on Python floats (no numpy in the loop: scalar numpy operations
cost ten times a float's) runs about 3 µs per substep and wheel at load 8, so below
:data:`PLAIN_MAX_WORK` stage-wheels it finishes before numba would have started.

The arithmetic is the kernel's, operation for operation, in the same order and in IEEE
double precision without contraction (numba runs with ``fastmath=False``), and the heading's
cosine and sine come from the same libm through :mod:`math`: the two engines give the same
numbers, which ``tests/simulate/test_simulate_dynamic.py`` checks bit for bit. The loop's
source is generated for each run, with the wheel loop and the state updates unrolled and the
robot's constants written in as literals, the state and the stages held in local variables
(:func:`_loop_source`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PLAIN_MAX_WORK", "rk4_dynamics"]

#: Substeps × wheels up to which a run takes this path rather than the compiled kernel:
#: 160,000 ≈ 40 s at 1 kHz of a four-wheel robot ≈ 0.5 s here at load 8 (0.13 s for 10 s;
#: about 0.06 s idle, from 0.136 s idle before the loop was generated), below the 0.45–0.75 s
#: that importing numba and loading the cached kernel take (docs/performance.md).
PLAIN_MAX_WORK = 160_000

OK, DIVERGED, NONFINITE = 0, 1, 2


def _lit(value) -> str:
    """A float as Python source that evaluates to the same double (repr round-trips)."""
    x = float(value)
    return f"({x!r})" if math.isfinite(x) else f"float('{x!r}')"


def _deriv_lines(
    n, voltage_drive, has_motor, J, Minv, m, bx, by, cu, cv, ra, ken, kteff, limit, state, out, fail
) -> list[str]:
    """Source lines of the kernel's ``_deriv`` at the state named ``state(j)``, writing the
    derivative into locals ``{out}0 …``; a rate over the limit runs ``fail``.

    The wheel loop is unrolled and the robot's constants are written in as literals. Every
    operation is the kernel's, in its order: the sums start from 0.0 as the kernel's do
    (0.0 + (−0.0) is +0.0, so dropping the 0.0 could change a zero's sign).
    """
    L = _lit
    ind = "        "
    lines = [f"{ind}vx = {state(3 + n)}", f"{ind}vy = {state(4 + n)}", f"{ind}w = {state(5 + n)}"]
    for i in range(n):
        a, b, c = (L(v) for v in J[i])
        lines.append(f"{ind}r{i} = {a} * vx + {b} * vy + {c} * w")
        lines.append(f"{ind}if abs(r{i}) > {L(limit)}:")
        lines.append(f"{ind}    {fail}")
        if voltage_drive:
            lines.append(f"{ind}t{i} = {L(cu[i])} * u[{i}] - {L(cv[i])} * r{i}")
        else:
            lines.append(f"{ind}t{i} = u[{i}]")
        if has_motor:
            if voltage_drive:
                lines.append(f"{ind}i{i} = (u[{i}] - {L(ken[i])} * r{i}) / {L(ra[i])}")
            else:
                lines.append(f"{ind}i{i} = t{i} / {L(kteff[i])}")
    for k in range(3):
        terms = "".join(f" + t{i} * {L(J[i][k])}" for i in range(n))
        lines.append(f"{ind}g{k} = 0.0{terms}")
    lines.append(f"{ind}{out}{6 + n} = 0.0" + "".join(f" + t{i} * r{i}" for i in range(n)))
    if not has_motor:
        elec = "0.0"
    elif voltage_drive:
        elec = "0.0" + "".join(f" + u[{i}] * i{i}" for i in range(n))
    else:
        elec = "0.0" + "".join(
            f" + ({L(ra[i])} * i{i} + {L(ken[i])} * r{i}) * i{i}" for i in range(n)
        )
    lines.append(f"{ind}{out}{7 + n} = {elec}")
    mm, bxx, byy = L(m), L(bx), L(by)
    lines += [
        f"{ind}q0 = g0 - (-{mm} * w * vy - w * w * {byy})",
        f"{ind}q1 = g1 - ({mm} * w * vx + w * w * {bxx})",
        f"{ind}q2 = g2 - w * ({byy} * vx - {bxx} * vy)",
        f"{ind}c_ = cos({state(2)})",
        f"{ind}s_ = sin({state(2)})",
        f"{ind}{out}0 = c_ * vx - s_ * vy",
        f"{ind}{out}1 = s_ * vx + c_ * vy",
        f"{ind}{out}2 = w",
    ]
    lines += [f"{ind}{out}{3 + i} = r{i}" for i in range(n)]
    for k in range(3):
        row = Minv[k]
        lines.append(
            f"{ind}{out}{3 + n + k} = {L(row[0])} * q0 + {L(row[1])} * q1 + {L(row[2])} * q2"
        )
    return lines


def _loop_source(n, size, *constants) -> str:
    """Source of ``loop``: the kernel's RK4 over the substeps with the state and the stages
    held in local variables (``y0 …``; stages ``a``, ``b``, ``c``, ``d``; stage states ``z``).

    Why generated: in CPython the loops over wheels and state components, the lists and the
    lookups of the constants cost more than the arithmetic; unrolled into locals, a run takes
    a fraction of the time. The stage states are formed only for the components the
    derivative reads (ψ and the twist): the kernel's other stage components are never read.
    """
    ind = "        "
    used = (2, 3 + n, 4 + n, 5 + n)

    def deriv(state, out, u, step):
        fail = f"return DIVERGED, {step}"
        return [f"{ind}u = {u}", *_deriv_lines(n, *constants, state=state, out=out, fail=fail)]

    def stage(k, f):
        return [f"{ind}z{j} = y{j} + {f} * {k}{j}" for j in used]

    names = ", ".join(f"y{j}" for j in range(size))
    lines = [
        "def loop(tt, us, um, rec, y, rows):",
        f"    {names}, = y",
        "    for s in range(len(tt) - 1):",
        f"{ind}h = tt[s + 1] - tt[s]",
        f"{ind}half = 0.5 * h",
        *deriv(lambda j: f"y{j}", "a", "us[s]", "s"),
        *stage("a", "half"),
        *deriv(lambda j: f"z{j}", "b", "um[s]", "s"),
        *stage("b", "half"),
        *deriv(lambda j: f"z{j}", "c", "um[s]", "s"),
        *stage("c", "h"),
        *deriv(lambda j: f"z{j}", "d", "us[s + 1]", "s"),
        f"{ind}sixth = h / 6.0",
    ]
    lines += [
        f"{ind}y{j} = y{j} + sixth * (a{j} + 2.0 * b{j} + 2.0 * c{j} + d{j})" for j in range(size)
    ]
    lines += [
        f"{ind}if not (" + " and ".join(f"isfinite(y{j})" for j in range(size)) + "):",
        f"{ind}    return NONFINITE, s + 1",
        f"{ind}if rec[s + 1]:",
        f"{ind}    rows.append([{names}])",
        "    return OK, len(tt) - 1",
    ]
    return "\n".join(lines) + "\n"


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
    if size != 8 + n:  # pose, wheel angles, twist, work, electrical energy
        raise ValueError(f"state of {size} components for {n} wheels, expected {8 + n}")
    constants = (bool(voltage_drive), bool(has_motor), rows_J, rows_M, m, bx, by, cu, cv, ra,
                 ken, kteff, limit)  # fmt: skip
    source = _loop_source(n, size, *constants)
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
