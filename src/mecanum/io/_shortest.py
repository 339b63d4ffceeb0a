"""The shortest round-trip text of float64 values, as Python's ``repr`` writes it, compiled.

Why: a CSV of 10 s at 1 kHz holds 340,034 numbers; ``float.__repr__`` (David Gay's shortest
``dtoa``) takes 0.5–1.3 µs each in CPython, 0.2–0.45 s in all, most of a one-shot
``mecanum simulate``. numpy's own formatting (Dragon4) is slower, and ``%.17g`` is not the
shortest text. This module computes the same digits with Ryū (Ulf Adams, "Ryū: fast
float-to-string conversion", PLDI 2018): the shortest decimal in the value's rounding
interval, the closest to the value among those, ties to an even last digit — which is what
``repr`` returns. It is written for numba (``uint64`` arithmetic, the 128-bit products in
32-bit halves) and compiled ahead of time by :mod:`mecanum.io._shortest_build`, so the CSV
writer needs no numba at run time. ``tests/io/test_shortest.py`` compares it with ``repr``
byte for byte on random bit patterns, on every exponent's boundaries and on the values our
runs write.

The layout is ``repr``'s: positional notation when the decimal point lies within 16 digits
of the first digit and no more than 4 zeros after it (``0.0001``, ``1234567890123456.0``),
else ``d.ddde±XX`` with at least two exponent digits (``1e-05``, ``1.5e+16``, ``5e-324``);
``nan``, ``inf``, ``-inf``; ``-0.0``.

The multiplier tables (⌈2^(⌈log₂5^q⌉ − 1 + 125) / 5^q⌉ and ⌊5^i / 2^(⌈log₂5^i⌉ − 125)⌋,
as in the paper) are computed here with Python's exact integers.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mecanum.io._shortest_build import MAX_CHARS

__all__ = ["MAX_CHARS", "format_rows"]

_INV_BITS = 125
_POW5_BITS = 125
_INV_SIZE = 342
_POW5_SIZE = 326


def _pow5bits(e: int) -> int:
    """⌈log₂ 5^e⌉ for e ≥ 1, and 1 for e = 0 (valid for 0 ≤ e ≤ 3528)."""
    return ((e * 1217359) >> 19) + 1


def _split(value: int) -> tuple[int, int]:
    return value & (2**64 - 1), value >> 64


def _tables() -> tuple[np.ndarray, np.ndarray]:
    inv = [_split(((1 << (_pow5bits(q) - 1 + _INV_BITS)) // 5**q) + 1) for q in range(_INV_SIZE)]
    pow5 = []
    for i in range(_POW5_SIZE):
        shift = _pow5bits(i) - _POW5_BITS
        value = 5**i >> shift if shift >= 0 else 5**i << -shift
        pow5.append(_split(value))
    return np.array(inv, dtype=np.uint64), np.array(pow5, dtype=np.uint64)


_INV, _POW5 = _tables()

_U0 = np.uint64(0)
_U1 = np.uint64(1)
_U2 = np.uint64(2)
_U4 = np.uint64(4)
_U5 = np.uint64(5)
_U10 = np.uint64(10)
_U100 = np.uint64(100)
_U32 = np.uint64(32)
_U52 = np.uint64(52)
_U64 = np.uint64(64)
_LOW32 = np.uint64(0xFFFFFFFF)
_MANTISSA = np.uint64((1 << 52) - 1)
_HIDDEN = np.uint64(1 << 52)
_EXPONENT = np.uint64(0x7FF)
_SIGN = np.uint64(63)


@njit(cache=True)
def _umul128(a, b):
    """The 128-bit product a·b of two uint64, as (high, low)."""
    a_lo = a & _LOW32
    a_hi = a >> _U32
    b_lo = b & _LOW32
    b_hi = b >> _U32
    b00 = a_lo * b_lo
    b01 = a_lo * b_hi
    b10 = a_hi * b_lo
    b11 = a_hi * b_hi
    mid1 = b10 + (b00 >> _U32)
    mid2 = b01 + (mid1 & _LOW32)
    high = b11 + (mid1 >> _U32) + (mid2 >> _U32)
    low = ((mid2 & _LOW32) << _U32) | (b00 & _LOW32)
    return high, low


@njit(cache=True)
def _mul_shift(m, mul_lo, mul_hi, j):
    """⌊m · (mul_hi·2⁶⁴ + mul_lo) / 2^j⌋ for 64 < j < 128 (the result fits in 64 bits)."""
    hi0, _ = _umul128(m, mul_lo)
    hi2, lo2 = _umul128(m, mul_hi)
    low = lo2 + hi0
    high = hi2 + (_U1 if low < lo2 else _U0)
    shift = np.uint64(j - 64)
    return (high << (_U64 - shift)) | (low >> shift)


@njit(cache=True)
def _pow5_factor(value):
    count = 0
    while value % _U5 == _U0:
        value //= _U5
        count += 1
    return count


@njit(cache=True)
def _log10_pow2(e):
    """⌊log₁₀ 2^e⌋ for 0 ≤ e ≤ 1650."""
    return (e * 78913) >> 18


@njit(cache=True)
def _log10_pow5(e):
    """⌊log₁₀ 5^e⌋ for 0 ≤ e ≤ 2620."""
    return (e * 732923) >> 20


@njit(cache=True)
def _shortest(mantissa, exponent):
    """The shortest decimal of a finite nonzero double: (digits, power of ten), exact.

    ``mantissa`` and ``exponent`` are the IEEE fields (52 and 11 bits). The value is
    digits · 10^power, the shortest in the rounding interval, the nearest among those.
    """
    if exponent == 0:
        e2 = 1 - 1023 - 52 - 2
        m2 = mantissa
    else:
        e2 = exponent - 1023 - 52 - 2
        m2 = _HIDDEN | mantissa
    accept = (m2 & _U1) == _U0  # round-half-even reading: an even value owns its bounds
    mv = _U4 * m2
    mm_shift = _U1 if (mantissa != _U0 or exponent <= 1) else _U0
    # The interval: (mv - 1 - mm_shift, mv + 2) in units of 2^e2 (the lower gap is half as
    # wide at a power of two). vr, vp, vm: mv, mv + 2, mv - 1 - mm_shift scaled to 10^e10.
    vm_zeros = False
    vr_zeros = False
    if e2 >= 0:
        q = _log10_pow2(e2) - (1 if e2 > 3 else 0)
        e10 = q
        k = _INV_BITS + ((q * 1217359) >> 19)  # _INV_BITS + pow5bits(q) - 1
        j = -e2 + q + k
        lo, hi = _INV[q, 0], _INV[q, 1]
        vr = _mul_shift(mv, lo, hi, j)
        vp = _mul_shift(mv + _U2, lo, hi, j)
        vm = _mul_shift(mv - _U1 - mm_shift, lo, hi, j)
        # Exact quotients: only one of mv - 1 - mm_shift, mv, mv + 2 can be a multiple of 5;
        # none of them (< 2^55 + 3) is a multiple of 5^24.
        if q <= 23:
            if mv % _U5 == _U0:
                vr_zeros = _pow5_factor(mv) >= q
            elif accept:
                vm_zeros = _pow5_factor(mv - _U1 - mm_shift) >= q
            elif _pow5_factor(mv + _U2) >= q:
                vp -= _U1  # the upper bound is exact and not ours
    else:
        q = _log10_pow5(-e2) - (1 if -e2 > 1 else 0)
        e10 = q + e2
        i = -e2 - q
        k = ((i * 1217359) >> 19) + 1 - _POW5_BITS  # pow5bits(i) - _POW5_BITS
        j = q - k
        lo, hi = _POW5[i, 0], _POW5[i, 1]
        vr = _mul_shift(mv, lo, hi, j)
        vp = _mul_shift(mv + _U2, lo, hi, j)
        vm = _mul_shift(mv - _U1 - mm_shift, lo, hi, j)
        if q <= 1:
            # mv, mv + 2 and mv - 1 - mm_shift divided by 2^q (q ≤ 1): mv is even, so the
            # quotient of mv is exact, that of mv - 1 - mm_shift when mm_shift is 1.
            vr_zeros = True
            if accept:
                vm_zeros = mm_shift == _U1
            else:
                vp -= _U1
        elif q < 63:
            # vr is exact when 2^q divides mv (5^i is odd).
            vr_zeros = (mv & ((_U1 << np.uint64(q)) - _U1)) == _U0
    removed = 0
    last = _U0
    if vm_zeros or vr_zeros:
        # The general case (rare): track whether the removed digits were all zeros; two at
        # a time while two can go (the same digits and flags as one at a time).
        while vp // _U100 > vm // _U100:
            vm_zeros = vm_zeros and vm % _U100 == _U0
            vr_zeros = vr_zeros and last == _U0 and vr % _U10 == _U0
            last = (vr % _U100) // _U10
            vr //= _U100
            vp //= _U100
            vm //= _U100
            removed += 2
        while vp // _U10 > vm // _U10:
            vm_zeros = vm_zeros and vm % _U10 == _U0
            vr_zeros = vr_zeros and last == _U0
            last = vr % _U10
            vr //= _U10
            vp //= _U10
            vm //= _U10
            removed += 1
        if vm_zeros:
            while vm % _U100 == _U0:
                vr_zeros = vr_zeros and last == _U0 and vr % _U10 == _U0
                last = (vr % _U100) // _U10
                vr //= _U100
                vp //= _U100
                vm //= _U100
                removed += 2
            while vm % _U10 == _U0:
                vr_zeros = vr_zeros and last == _U0
                last = vr % _U10
                vr //= _U10
                vp //= _U10
                vm //= _U10
                removed += 1
        if vr_zeros and last == _U5 and vr % _U2 == _U0:
            last = np.uint64(4)  # an exact tie: round to even
        up = (vr == vm and (not accept or not vm_zeros)) or last >= _U5
        digits = vr + (_U1 if up else _U0)
    else:
        # Only the last removed digit decides the rounding here; while two digits can go,
        # they go together (the same digits as one at a time, half the divisions).
        while vp // _U100 > vm // _U100:
            last = (vr % _U100) // _U10
            vr //= _U100
            vp //= _U100
            vm //= _U100
            removed += 2
        while vp // _U10 > vm // _U10:
            last = vr % _U10
            vr //= _U10
            vp //= _U10
            vm //= _U10
            removed += 1
        digits = vr + (_U1 if (vr == vm or last >= _U5) else _U0)
    return digits, e10 + removed


#: "00" "01" … "99": two digits a division.
_PAIRS = np.frombuffer("".join(f"{i:02d}" for i in range(100)).encode(), dtype=np.uint8).copy()


#: 10^0 … 10^16.
_POW10 = np.array([10**k for k in range(17)], dtype=np.uint64)
_E8 = np.uint64(10**8)


@njit(cache=True)
def _put_short(out, at, digits, count):
    """Write the ``count`` (≤ 9) decimal digits of ``digits`` at out[at : at + count]."""
    p = at + count
    while p - at >= 2:
        pair = 2 * np.int64(digits % _U100)
        digits //= _U100
        out[p - 2] = _PAIRS[pair]
        out[p - 1] = _PAIRS[pair + 1]
        p -= 2
    if p > at:
        out[at] = 48 + np.uint8(digits)


@njit(cache=True)
def _put_digits(out, at, digits, count):
    """Write the ``count`` decimal digits of ``digits`` at out[at : at + count]."""
    if count <= 8:
        _put_short(out, at, digits, count)
    else:  # two independent halves: the divisions of each run side by side
        high = digits // _E8
        _put_short(out, at + count - 8, digits - high * _E8, 8)
        _put_short(out, at, high, count - 8)


@njit(cache=True)
def _put(out, at, bits):
    """Write repr() of the double with IEEE ``bits`` at ``out[at:]``; the position after it."""
    negative = (bits >> _SIGN) != _U0
    exponent = np.int64((bits >> _U52) & _EXPONENT)
    mantissa = bits & _MANTISSA
    if exponent == 0x7FF:
        if mantissa != _U0:
            out[at] = 110  # nan
            out[at + 1] = 97
            out[at + 2] = 110
            return at + 3
        if negative:
            out[at] = 45
            at += 1
        out[at] = 105  # inf
        out[at + 1] = 110
        out[at + 2] = 102
        return at + 3
    if negative:
        out[at] = 45
        at += 1
    if exponent == 0 and mantissa == _U0:
        out[at] = 48  # 0.0
        out[at + 1] = 46
        out[at + 2] = 48
        return at + 3
    digits, power = _shortest(mantissa, exponent)
    count = 17  # most values need 16 or 17 digits: count down
    while count > 1 and digits < _POW10[count - 1]:
        count -= 1
    point = count + power  # the value is 0.d1d2… × 10^point
    if point <= -4 or point > 16:
        _put_digits(out, at + 1, digits, count)
        out[at] = out[at + 1]
        if count > 1:
            out[at + 1] = 46
            at += count + 1
        else:
            at += 1
        out[at] = 101  # e
        e = point - 1
        out[at + 1] = 45 if e < 0 else 43
        e = -e if e < 0 else e
        at += 2
        width = 3 if e >= 100 else 2
        for p in range(width - 1, -1, -1):
            out[at + p] = 48 + e % 10
            e //= 10
        return at + width
    if point <= 0:
        out[at] = 48
        out[at + 1] = 46
        for p in range(-point):
            out[at + 2 + p] = 48
        at += 2 - point
        _put_digits(out, at, digits, count)
        return at + count
    if point >= count:
        _put_digits(out, at, digits, count)
        at += count
        for _ in range(point - count):
            out[at] = 48
            at += 1
        out[at] = 46
        out[at + 1] = 48
        return at + 2
    _put_digits(out, at + 1, digits, count)
    for p in range(point):  # the integer part one place left, then the point
        out[at + p] = out[at + 1 + p]
    out[at + point] = 46
    return at + count + 1


@njit(cache=True)
def format_rows(bits, out):
    """CSV text of a table of doubles: ``repr`` of each, ``,`` between, ``\\n`` after each row.

    ``bits`` (rows, columns) uint64 holds the values' IEEE bit patterns (a float64 array
    viewed as uint64); ``out`` a uint8 buffer of at least rows · columns · (MAX_CHARS + 1)
    bytes. Returns the number of bytes written.
    """
    at = 0
    rows, columns = bits.shape
    for r in range(rows):
        for c in range(columns):
            at = _put(out, at, bits[r, c])
            out[at] = 44 if c < columns - 1 else 10
            at += 1
    return at
