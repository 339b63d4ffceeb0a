"""Compiled fixed-step RK4 of many robots at once: the heading-free formulation (numba).

The fast path of :func:`mecanum.simulate.batch.simulate_batch`. The reduced equations (D7)
of ``docs/theory/dynamics.md`` do not depend on the pose, and with the inputs held over a
step they do not depend on the wheels either once the wheel sums are taken:

    ν̇ = M_r⁻¹ (g − D ν − c(ν)),        g = J_Bᵀ τ_u,  D = J_Bᵀ diag(C_v) J_B,
    τ·φ̇ = (g − D ν)·ν,                   P_el = e₀ + e·ν,

with τ_u the torques (or C_u U under a voltage U; D = 0 under torque drive) and (e₀, e) the
electrical power's constant and linear parts (:func:`_segment_inputs`). The wheel angles are
φ = φ₀ + J_B Θ with Θ = ∫ ν dt, since φ̇ = J_B ν with J_B constant: the kernel integrates
(Θx, Θy) and ψ (Θω = ψ − ψ₀) instead of n angles, so its inner loop has no wheel loop.
Their RK4 update needs no stage velocities: with ν₂ = ν + h/2 k₁, ν₃ = ν + h/2 k₂ and
ν₄ = ν + h k₃, the step's h/6 (ν + 2ν₂ + 2ν₃ + ν₄) is h ν + h²/6 (k₁ + k₂ + k₃), the same
in exact arithmetic, from the accelerations the velocity update sums anyway (:func:`rk4_step`).

The heading enters only through (ẋ, ẏ) = R(ψ) (vx, vy). The kernel carries (c, s) =
(cos ψ, sin ψ) and turns it at every RK4 stage by the stage's small angle a (h/2 ω₁, h/2 ω₂,
h ω₃, then the step's Δψ) with :func:`_turn`, whose sin a and cos a are Taylor polynomials
of degrees 13 and 14: for |a| ≤ :data:`TURN_LIMIT` = 0.5 rad their truncation errors are at
most 0.5¹⁵/15! = 2.3e-17 and 0.5¹⁶/16! = 7.3e-19, below half an ulp of 1 (1.1e-16), so the
turned (c, s) equal the libm values of the general model to round-off. Every
:data:`CHECK_EVERY` steps (c, s) are reset to (cos ψ, sin ψ) from the integrated ψ, which
keeps the round-off of the products from accumulating. RK4 at |ω| h = 0.5 rad would already
be wrong by ~1e-4 per step; a robot whose |ω| h exceeds :data:`TURN_LIMIT` / 2 at a check is
stopped (:data:`TOO_COARSE`), so the polynomials are never used outside their range. (Why not
libm: a cos/sin pair costs about 22 ns here, and the straightforward kernel spends most of its
step in the eight calls; the polynomials are 30 vectorisable flops.)

Robots are integrated in blocks of :data:`CHUNK`: their states and parameters are copied
into block-local arrays (one row per quantity, one column per robot) whose row stride is a
compile-time constant, so the compiler proves the rows apart and vectorises each RK4 stage
across the robots of a block (SIMD lanes, one loop a stage: :func:`_advance`); the threads
of ``prange`` take the blocks one at a time until none is left (:func:`_hand_out`).

Imported only when a batch run is asked for, so that importing mecanum does not load numba.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = [
    "CHECK_EVERY",
    "CHUNK",
    "FLOPS_PER_ROBOT_STEP",
    "TURN_LIMIT",
    "rk4_batch",
    "rk4_step",
]

#: Robots integrated together in one block: their 48 × (12 + 15 + 7 + 22) doubles (state,
#: parameters, inputs, stage rates) = 22 KB stay in L1 (32 KB); 64 fills it.
CHUNK = 48
#: Steps between the checks of divergence and turn rate (and the reset of (c, s) from ψ).
CHECK_EVERY = 128
#: Largest |a| [rad] for which :func:`_turn` is accurate to round-off (module docstring).
TURN_LIMIT = 0.5

# status codes, per robot
OK, DIVERGED, NONFINITE, TOO_COARSE = 0, 1, 2, 3

# rows of the state block
X, Y, PSI, VX, VY, W, TX, TY, WORK, ELEC, C, S = range(12)
N_STATE = 12
#: The rows recorded in trajectories: X..ELEC (not c, s).
N_RECORD = 10
# rows of the parameter block: m, βx, βy, then the upper triangles (00, 01, 02, 11, 12, 22) of
# M_r⁻¹ and of D. Both are symmetric (M_r is, and D = J_Bᵀ diag(C_v) J_B), and six loads a
# stage instead of nine matter: the block loop is bound by its loads (see _advance).
MASS, BX, BY = 0, 1, 2
MINV = 3
DRAG = 9
N_PARAM = 15
#: The entries (row-major 3 × 3) of a symmetric matrix in its upper-triangle rows above.
SYMMETRIC = (0, 1, 2, 1, 3, 4, 2, 4, 5)
# rows of the input block, per segment: g (3), e₀, e (3)
N_SEGMENT = 7
# rows of the work block of _advance: the first stage's rates (ν̇, τ·φ̇, P_el, ẋ, ẏ), the
# sums of the second and third stages' rates (the same seven), the velocity of the next
# stage, the step's Δψ, and the turned (cos, sin) of the next stage: of stages 2 and 4 in
# rows HEAD24, of stage 3 in rows HEAD3 (a stage loop reads one pair and writes the other)
K1, K23, VNEXT, DPSI, HEAD24, HEAD3 = 0, 7, 14, 17, 18, 20
N_WORK = 22

#: Let the compiler fuse a·b + c into one FMA instruction (one rounding instead of two);
#: no other fast-math licence: no reassociation, and NaN/inf keep their meaning.
_CONTRACT = {"contract"}

# Taylor coefficients of sin a = a (1 + a² (S3 + a² (S5 + ...))) and cos a = 1 + a² (C2 + ...)
_S3, _S5, _S7, _S9, _S11, _S13 = (-1 / 6, 1 / 120, -1 / 5040, 1 / 362880, -1 / 39916800,
                                  1 / 6227020800)  # fmt: skip
_C2, _C4, _C6, _C8, _C10, _C12, _C14 = (-1 / 2, 1 / 24, -1 / 720, 1 / 40320, -1 / 3628800,
                                        1 / 479001600, -1 / 87178291200)  # fmt: skip

#: Floating-point operations of one robot's step in :func:`_advance` (additions, subtractions,
#: multiplications; a fused multiply-add counts two): 4 accelerations :func:`_accel` of 59
#: (g − Dν 18, τ·φ̇ 5, c(ν) 15, M_r⁻¹ r 15, P_el 6), 4 turns :func:`_turn` of 36 (a², a⁴,
#: a⁸ 3, sin a 13, cos a 14, the rotation 6), 45 for the stage states and headings and 57 for the
#: update (x, y, ν, W, E_el 6 each; Θx, Θy, ψ by h ν + h²/6 Σk, 5 each); h/2, h/6 and h²/6 are
#: taken once a block (:func:`rk4_step`, one robot, takes them too).
#: ``tests/simulate/test_simulate_batch.py`` counts them by running the Python source of
#: :func:`_advance` on numbers that count their operations.
FLOPS_PER_ROBOT_STEP = 482


@njit(cache=True, inline="always")
def _turn(c, s, a):
    """(c, s) turned by the small angle a: (c cos a − s sin a, s cos a + c sin a), |a| ≤ 0.5.

    The polynomials in z = a² are evaluated by Estrin's scheme, in pairs (x + y z) combined
    with z² and z⁴: at most four dependent operations from z instead of Horner's seven, for
    two more multiplications (z², z⁴). A turn's chain is the longest of a stage loop, and the
    shorter one lets the core overlap the turns with the accelerations (:func:`_advance`).
    """
    z = a * a
    z2 = z * z
    z4 = z2 * z2
    sa = a * ((1.0 + _S3 * z) + z2 * (_S5 + _S7 * z) + z4 * ((_S9 + _S11 * z) + z2 * _S13))
    ca = (1.0 + _C2 * z) + z2 * (_C4 + _C6 * z) + z4 * ((_C8 + _C10 * z) + z2 * (_C12 + _C14 * z))
    return c * ca - s * sa, s * ca + c * sa


@njit(cache=True, inline="always")
def _accel(vx, vy, w, p):
    """(ν̇, τ·φ̇, P_el) of (D7) at the twist ν = (vx, vy, ω); ``p`` as :func:`rk4_step`."""
    f0 = p[15] - p[9] * vx - p[10] * vy - p[11] * w  # g − D ν, D symmetric
    f1 = p[16] - p[10] * vx - p[12] * vy - p[13] * w
    f2 = p[17] - p[11] * vx - p[13] * vy - p[14] * w
    power = f0 * vx + f1 * vy + f2 * w
    mw = p[0] * w
    ww = w * w
    r0 = f0 + mw * vy + ww * p[2]  # g − D ν − c(ν)
    r1 = f1 - mw * vx - ww * p[1]
    r2 = f2 - w * (p[2] * vx - p[1] * vy)
    elec = p[18] + p[19] * vx + p[20] * vy + p[21] * w
    return (p[3] * r0 + p[4] * r1 + p[5] * r2, p[4] * r0 + p[6] * r1 + p[7] * r2,
            p[5] * r0 + p[7] * r1 + p[8] * r2, power, elec)  # fmt: skip


@njit(cache=True, inline="always")
def _rates(vx, vy, w, c, s, p):
    """The rates of one RK4 stage at the twist ν and heading (c, s) = (cos, sin):
    (ν̇, τ·φ̇, P_el) of :func:`_accel`, then (ẋ, ẏ) = R(ψ) (vx, vy)."""
    ax, ay, aw, power, elec = _accel(vx, vy, w, p)
    return ax, ay, aw, power, elec, c * vx - s * vy, s * vx + c * vy


@njit(cache=True, inline="always")
def _combine(x, h6, k1, k23, k4):
    """The RK4 update x + h/6 (k₁ + 2 (k₂ + k₃) + k₄), with k23 = k₂ + k₃ formed already."""
    return x + h6 * (k1 + 2.0 * k23 + k4)


@njit(cache=True, inline="always")
def rk4_step(state, h, p):
    """One classical RK4 step of (x, y, ψ, ν, Θ, W, E_el) with (c, s) = (cos ψ, sin ψ).

    The stages of the general model's RK4 of the state (x, y, ψ, φ, ν, W, E_el), with the
    stage headings ψ + h/2 ω₁, ψ + h/2 ω₂, ψ + h ω₃ reached by :func:`_turn` from (c, s), and
    Θ and ψ advanced by h ν + h²/6 (k₁ + k₂ + k₃) (the module docstring).
    :func:`_advance` computes the same operations, stage by stage over a block of robots;
    this is the step of one robot (and the source whose operations the tests count).

    Parameters
    ----------
    state : 12-tuple of float
        (x, y, ψ, vx, vy, ω, Θx, Θy, W, E_el, c, s), the rows X..S.
    h : float
        Step [s].
    p : 22-tuple of float
        m, βx, βy, the upper triangles of M_r⁻¹ and D (6 each, rows 00, 01, 02, 11, 12,
        22), g (3), e₀, e (3).

    Returns
    -------
    12-tuple of float
        The state after the step.
    """
    x, y, psi, vx, vy, w, tx, ty, work, elec, c, s = state
    hh = 0.5 * h
    a1x, a1y, a1w, p1, q1, x1, y1 = _rates(vx, vy, w, c, s, p)
    vx2 = vx + hh * a1x
    vy2 = vy + hh * a1y
    w2 = w + hh * a1w
    c2, s2 = _turn(c, s, hh * w)
    a2x, a2y, a2w, p2, q2, x2, y2 = _rates(vx2, vy2, w2, c2, s2, p)
    vx3 = vx + hh * a2x
    vy3 = vy + hh * a2y
    w3 = w + hh * a2w
    c3, s3 = _turn(c, s, hh * w2)
    a3x, a3y, a3w, p3, q3, x3, y3 = _rates(vx3, vy3, w3, c3, s3, p)
    vx4 = vx + h * a3x
    vy4 = vy + h * a3y
    w4 = w + h * a3w
    c4, s4 = _turn(c, s, h * w3)
    a4x, a4y, a4w, p4, q4, x4, y4 = _rates(vx4, vy4, w4, c4, s4, p)
    h6 = h / 6.0
    h26 = h * h6
    k23x, k23y, k23w = a2x + a3x, a2y + a3y, a2w + a3w
    dpsi = h * w + h26 * (a1w + k23w)
    cn, sn = _turn(c, s, dpsi)
    return (_combine(x, h6, x1, x2 + x3, x4),
            _combine(y, h6, y1, y2 + y3, y4),
            psi + dpsi,
            _combine(vx, h6, a1x, k23x, a4x),
            _combine(vy, h6, a1y, k23y, a4y),
            _combine(w, h6, a1w, k23w, a4w),
            tx + (h * vx + h26 * (a1x + k23x)),
            ty + (h * vy + h26 * (a1y + k23y)),
            _combine(work, h6, p1, p2 + p3, p4),
            _combine(elec, h6, q1, q2 + q3, q4),
            cn, sn)  # fmt: skip


@njit(cache=True, inline="always")
def _params(pa, sg, j):
    """The 22 parameters of robot ``j`` of a block, as :func:`rk4_step` takes them."""
    return (
        pa[0 * CHUNK + j],
        pa[1 * CHUNK + j],
        pa[2 * CHUNK + j],
        pa[3 * CHUNK + j],
        pa[4 * CHUNK + j],
        pa[5 * CHUNK + j],
        pa[6 * CHUNK + j],
        pa[7 * CHUNK + j],
        pa[8 * CHUNK + j],
        pa[9 * CHUNK + j],
        pa[10 * CHUNK + j],
        pa[11 * CHUNK + j],
        pa[12 * CHUNK + j],
        pa[13 * CHUNK + j],
        pa[14 * CHUNK + j],
        sg[0 * CHUNK + j],
        sg[1 * CHUNK + j],
        sg[2 * CHUNK + j],
        sg[3 * CHUNK + j],
        sg[4 * CHUNK + j],
        sg[5 * CHUNK + j],
        sg[6 * CHUNK + j],
    )


@njit(cache=True, inline="always")
def _three(a, row, j):
    """Rows ``row``, ``row + 1``, ``row + 2`` of robot ``j`` of a block array."""
    return a[row * CHUNK + j], a[(row + 1) * CHUNK + j], a[(row + 2) * CHUNK + j]


@njit(cache=True, inline="always")
def _stage_rates(st, pa, sg, wk, head, j):
    """Robot ``j``'s state velocity ν, and the rates (:func:`_rates`) of the stage whose velocity
    is in rows VNEXT and whose turned heading is in rows ``head``, ``head + 1`` of ``wk``:
    (ν, the stage's ν, its rates)."""
    p = _params(pa, sg, j)
    v = _three(st, VX, j)
    vx, vy, w = _three(wk, VNEXT, j)
    c, s = wk[head * CHUNK + j], wk[(head + 1) * CHUNK + j]
    return v, (vx, vy, w), _rates(vx, vy, w, c, s, p)


@njit(cache=True, inline="always")
def _put_rates(wk, row, j, ax, ay, aw, pw, el, xd, yd):
    """Rows ``row`` … ``row + 6`` of robot ``j``'s work block ← a stage's rates (:func:`_rates`)."""
    wk[row * CHUNK + j] = ax
    wk[(row + 1) * CHUNK + j] = ay
    wk[(row + 2) * CHUNK + j] = aw
    wk[(row + 3) * CHUNK + j] = pw
    wk[(row + 4) * CHUNK + j] = el
    wk[(row + 5) * CHUNK + j] = xd
    wk[(row + 6) * CHUNK + j] = yd


@njit(cache=True, inline="always")
def _put_next(wk, j, vx, vy, w):
    """Rows VNEXT … VNEXT + 2 of robot ``j``'s work block ← the next stage's velocity."""
    wk[VNEXT * CHUNK + j] = vx
    wk[(VNEXT + 1) * CHUNK + j] = vy
    wk[(VNEXT + 2) * CHUNK + j] = w


@njit(cache=True, inline="always")
def _put_head(wk, row, j, cs):
    """Rows ``row``, ``row + 1`` of robot ``j``'s work block ← a turned heading (cos, sin)."""
    wk[row * CHUNK + j] = cs[0]
    wk[(row + 1) * CHUNK + j] = cs[1]


@njit(cache=True, inline="always")
def _update(st, row, j, h6, k1, k23, k4):
    """Row ``row`` of robot ``j``'s state ← its RK4 update (:func:`_combine`)."""
    st[row * CHUNK + j] = _combine(st[row * CHUNK + j], h6, k1, k23, k4)


@njit(cache=True, error_model="numpy", fastmath=_CONTRACT)
def _advance(st, pa, sg, wk, h):
    """One RK4 step of every robot of a block: :func:`rk4_step`'s operations, stage by stage.

    Each stage is a loop over the block's robots that the compiler vectorises across them
    (SIMD lanes), and a fifth loop turns the heading; between the loops the rates wait in
    ``wk`` (rows K1, K23, VNEXT, DPSI, HEAD24, HEAD3, in L1). Written as one loop, as
    :func:`rk4_step` reads, a lane holds about 40 values across a chain of four accelerations:
    its registers spill and the core cannot overlap consecutive iterations, and the step ran
    about 1.4× slower. Each of the first three stage loops also turns the heading of the next
    stage, whose angle it already has (h/2 ω, h/2 ω₂, h ω₃): that turn does not wait for the
    loop's own rates, so the core runs the two chains side by side, where a stage that turned
    its own heading first waited for it (6–9 % faster, side by side, with :func:`_turn`'s
    shorter chain). The stage loops are bound by their loads and stores (two 256-bit a cycle
    on these cores) about as much as by their multiplications, which is why M_r⁻¹ and D are
    stored as upper triangles, and why the last turn has a loop of its own: there the
    compiler keeps the polynomials' coefficients in registers for two vectors at a time.
    """
    hh = 0.5 * h
    h6 = h / 6.0
    h26 = h * h6
    for j in range(CHUNK):  # stage 1, at the state; and the heading of stage 2
        p = _params(pa, sg, j)
        vx, vy, w = _three(st, VX, j)
        c, s = st[C * CHUNK + j], st[S * CHUNK + j]
        ax, ay, aw, pw, el, xd, yd = _rates(vx, vy, w, c, s, p)
        _put_rates(wk, K1, j, ax, ay, aw, pw, el, xd, yd)
        _put_next(wk, j, vx + hh * ax, vy + hh * ay, w + hh * aw)
        _put_head(wk, HEAD24, j, _turn(c, s, hh * w))
    for j in range(CHUNK):  # stage 2, half a step on with stage 1's rates; stage 3's heading
        (vx, vy, w), (_, _, w2), rates = _stage_rates(st, pa, sg, wk, HEAD24, j)
        ax, ay, aw, pw, el, xd, yd = rates
        _put_rates(wk, K23, j, ax, ay, aw, pw, el, xd, yd)
        _put_next(wk, j, vx + hh * ax, vy + hh * ay, w + hh * aw)
        _put_head(wk, HEAD3, j, _turn(st[C * CHUNK + j], st[S * CHUNK + j], hh * w2))
    for j in range(CHUNK):  # stage 3, half a step on with stage 2's rates; stage 4's heading
        (vx, vy, w), (_, _, w3), rates = _stage_rates(st, pa, sg, wk, HEAD3, j)
        ax, ay, aw, pw, el, xd, yd = rates
        wk[(K23 + 0) * CHUNK + j] += ax
        wk[(K23 + 1) * CHUNK + j] += ay
        wk[(K23 + 2) * CHUNK + j] += aw
        wk[(K23 + 3) * CHUNK + j] += pw
        wk[(K23 + 4) * CHUNK + j] += el
        wk[(K23 + 5) * CHUNK + j] += xd
        wk[(K23 + 6) * CHUNK + j] += yd
        _put_next(wk, j, vx + h * ax, vy + h * ay, w + h * aw)
        _put_head(wk, HEAD24, j, _turn(st[C * CHUNK + j], st[S * CHUNK + j], h * w3))
    for j in range(CHUNK):  # stage 4, a step on with stage 3's rates, and the update
        (vx, vy, w), _, rates = _stage_rates(st, pa, sg, wk, HEAD24, j)
        ax, ay, aw, pw, el, xd, yd = rates
        k1, k23 = K1 * CHUNK + j, K23 * CHUNK + j
        _update(st, X, j, h6, wk[k1 + 5 * CHUNK], wk[k23 + 5 * CHUNK], xd)
        _update(st, Y, j, h6, wk[k1 + 6 * CHUNK], wk[k23 + 6 * CHUNK], yd)
        _update(st, WORK, j, h6, wk[k1 + 3 * CHUNK], wk[k23 + 3 * CHUNK], pw)
        _update(st, ELEC, j, h6, wk[k1 + 4 * CHUNK], wk[k23 + 4 * CHUNK], el)
        # each component of ν beside its Θ (ψ for ω): the two accelerations die at once
        a, b = wk[k1], wk[k23]
        st[TX * CHUNK + j] += h * vx + h26 * (a + b)
        st[VX * CHUNK + j] = _combine(vx, h6, a, b, ax)
        a, b = wk[k1 + CHUNK], wk[k23 + CHUNK]
        st[TY * CHUNK + j] += h * vy + h26 * (a + b)
        st[VY * CHUNK + j] = _combine(vy, h6, a, b, ay)
        a, b = wk[k1 + 2 * CHUNK], wk[k23 + 2 * CHUNK]
        dpsi = h * w + h26 * (a + b)
        wk[DPSI * CHUNK + j] = dpsi
        st[PSI * CHUNK + j] += dpsi
        st[W * CHUNK + j] = _combine(w, h6, a, b, aw)
    for j in range(CHUNK):  # the heading's (cos, sin) after the step, in a loop of its own
        cn, sn = _turn(st[C * CHUNK + j], st[S * CHUNK + j], wk[DPSI * CHUNK + j])
        st[C * CHUNK + j] = cn
        st[S * CHUNK + j] = sn


@njit(cache=True)
def _segment_inputs(sg, u, u_index, k, jac, motor, lo, count, voltage_drive, has_motor):
    """g = J_Bᵀ τ_u and the electrical power's (e₀, e) of input segment ``k`` of a block.

    Torque drive: τ_u = u, I = τ/k_t,eff, P_el = Σ R_a I² + k_e φ̇ I, so e₀ = Σ R_a τ²/k_t²
    and e = J_Bᵀ (k_e τ/k_t). Voltage drive: τ_u = C_u U, I = (U − k_e φ̇)/R_a, P_el = Σ U I,
    so e₀ = Σ U²/R_a and e = −J_Bᵀ (k_e U/R_a). ``motor`` rows: C_u, C_v, R_a, k_e, k_t,eff.
    """
    n = jac.shape[1]
    for j in range(CHUNK):
        r = lo + min(j, count - 1)  # the padding columns repeat the block's last robot
        g0 = g1 = g2 = e0 = e1 = e2 = e3 = 0.0
        for i in range(n):
            ui = u[u_index[r], k, i]
            tau = motor[0, r, i] * ui if voltage_drive else ui
            g0 += jac[r, i, 0] * tau
            g1 += jac[r, i, 1] * tau
            g2 += jac[r, i, 2] * tau
            if has_motor:
                if voltage_drive:
                    e0 += ui * ui / motor[2, r, i]
                    lin = -motor[3, r, i] * ui / motor[2, r, i]
                else:
                    e0 += motor[2, r, i] * (tau / motor[4, r, i]) ** 2
                    lin = motor[3, r, i] * tau / motor[4, r, i]
                e1 += jac[r, i, 0] * lin
                e2 += jac[r, i, 1] * lin
                e3 += jac[r, i, 2] * lin
        for q, value in enumerate((g0, g1, g2, e0, e1, e2, e3)):
            sg[q * CHUNK + j] = value


@njit(cache=True)
def _check(st, jac, lo, count, h, rate_limit, status, fail_step, step):
    """Stop robots that diverged, became non-finite or turn too fast; reset (c, s) from ψ."""
    n = jac.shape[1]
    for j in range(count):
        r = lo + j
        if status[r] != OK:
            continue
        finite = True
        for q in range(N_STATE):
            if not np.isfinite(st[q * CHUNK + j]):
                finite = False
        vx, vy, w = _three(st, VX, j)
        fastest = 0.0
        for i in range(n):
            fastest = max(fastest, abs(jac[r, i, 0] * vx + jac[r, i, 1] * vy + jac[r, i, 2] * w))
        if not finite:
            status[r] = NONFINITE
        elif fastest > rate_limit:
            status[r] = DIVERGED
        elif abs(w) * h > 0.5 * TURN_LIMIT:
            status[r] = TOO_COARSE
        if status[r] != OK:
            fail_step[r] = step
    for j in range(CHUNK):
        psi = st[PSI * CHUNK + j]
        st[C * CHUNK + j] = np.cos(psi)
        st[S * CHUNK + j] = np.sin(psi)


@njit(cache=True)
def _record(st, records, row, lo, count):
    """Copy x, y, ψ, vx, vy, ω, Θx, Θy, W, E_el of a block into ``records[:, row]``."""
    for j in range(count):
        for q in range(N_RECORD):
            records[lo + j, row, q] = st[q * CHUNK + j]


@intrinsic
def _hand_out(typingctx, counter):
    """The next block to integrate: ``counter[0]``, incremented atomically (fetch-and-add).

    :func:`rk4_batch` hands its blocks out one at a time to whichever thread asks. ``prange``
    alone would give every thread an equal share up front (numba's OpenMP and workqueue
    layers schedule statically; only its TBB layer balances, and TBB is not among our
    dependencies), and a call would last as long as the slowest thread's share. On a shared
    machine one core is often slower than the other for a while; handed out one by one, the
    faster core takes more blocks. numba offers no atomic operation on the CPU, hence this
    intrinsic: one LLVM ``atomicrmw add``, with monotonic ordering (each value is handed out
    once, and each block reads and writes only its own columns).
    """
    sig = types.int64(counter)

    def codegen(context, builder, signature, args):
        array_type = signature.args[0]
        array = context.make_array(array_type)(context, builder, args[0])
        first = cgutils.get_item_pointer(context, builder, array_type, array,
                                         [context.get_constant(types.intp, 0)])  # fmt: skip
        one = context.get_constant(types.int64, 1)
        return builder.atomic_rmw("add", first, one, "monotonic")

    if not (isinstance(counter, types.Array) and counter.dtype == types.int64):
        return None
    return sig, codegen


@njit(cache=True, error_model="numpy")
def _integrate_block(b, state, params, u, u_index, jac, motor, n_steps, h, steps_per_segment,
                     voltage_drive, has_motor, record_every, records, rate_limit, status,
                     fail_step):  # fmt: skip
    """Block ``b`` of :func:`rk4_batch` (robots b·CHUNK … b·CHUNK + CHUNK − 1), start to end."""
    B = state.shape[1]
    lo = b * CHUNK
    count = min(CHUNK, B - lo)
    st = np.empty(N_STATE * CHUNK)
    pa = np.empty(N_PARAM * CHUNK)
    sg = np.empty(N_SEGMENT * CHUNK)
    wk = np.empty(N_WORK * CHUNK)
    for j in range(CHUNK):
        r = lo + min(j, count - 1)  # the padding columns repeat the block's last robot
        for q in range(N_STATE):
            st[q * CHUNK + j] = state[q, r]
        for q in range(N_PARAM):
            pa[q * CHUNK + j] = params[q, r]
    row = 0
    step = 0
    while step < n_steps:
        if step % CHECK_EVERY == 0:
            _check(st, jac, lo, count, h, rate_limit, status, fail_step, step)
        if step % steps_per_segment == 0:
            _segment_inputs(
                sg,
                u,
                u_index,
                step // steps_per_segment,
                jac,
                motor,
                lo,
                count,
                voltage_drive,
                has_motor,
            )
        if record_every > 0 and step % record_every == 0:
            _record(st, records, row, lo, count)
            row += 1
        # the steps up to the next check, segment or record need none of them
        stop = min(n_steps, (step // CHECK_EVERY + 1) * CHECK_EVERY,
                   (step // steps_per_segment + 1) * steps_per_segment)  # fmt: skip
        if record_every > 0:
            stop = min(stop, (step // record_every + 1) * record_every)
        for _ in range(step, stop):
            _advance(st, pa, sg, wk, h)
        step = stop
    _check(st, jac, lo, count, h, rate_limit, status, fail_step, n_steps)
    if record_every > 0:
        _record(st, records, row, lo, count)
    for j in range(count):
        for q in range(N_STATE):
            state[q, lo + j] = st[q * CHUNK + j]


@njit(cache=True, parallel=True, error_model="numpy")
def rk4_batch(state, params, u, u_index, jac, motor, n_steps, h, steps_per_segment, voltage_drive,
              has_motor, record_every, records, rate_limit, status, fail_step):  # fmt: skip
    """Integrate B robots over ``n_steps`` RK4 steps of ``h`` [s], in place.

    Parameters
    ----------
    state : (N_STATE, B) float64
        Rows X..S of this module (c, s are set from ψ here); overwritten by the final state.
    params : (N_PARAM, B) float64
        m, βx, βy, and the upper triangles of M_r⁻¹ and D (rows 00, 01, 02, 11, 12, 22), per
        robot.
    u : (B_u, K, n) float64
        Torques [N·m] or voltages [V], held over segment k = step // steps_per_segment.
    u_index : (B,) int64
        The row of ``u`` of each robot (a table shared by all robots is one row).
    jac : (B, n, 3) float64
        J_B per robot.
    motor : (5, B, n) float64
        C_u, C_v, R_a, k_e, k_t,eff per wheel (unused without motors).
    record_every : int
        Record the rows X..ELEC into ``records`` (B, R, N_RECORD) every this many steps
        and after the last one (0: never).
    rate_limit : float
        A wheel rate above this [rad/s] at a check means the robot diverged.
    status, fail_step : (B,) int64
        Set per robot: OK or the failure code, and the step it was detected at.
    """
    B = state.shape[1]
    n_blocks = (B + CHUNK - 1) // CHUNK
    handed = np.zeros(1, dtype=np.int64)
    # As many loop iterations as blocks, so that every thread enters the loop whatever their
    # number; the first iteration of each thread integrates blocks until none is left, the
    # others find none left.
    for _ in prange(n_blocks):
        b = _hand_out(handed)
        while b < n_blocks:
            _integrate_block(b, state, params, u, u_index, jac, motor, n_steps, h,
                             steps_per_segment, voltage_drive, has_motor, record_every, records,
                             rate_limit, status, fail_step)  # fmt: skip
            b = _hand_out(handed)
