"""The robot–trailer constraint rows the model builds, in symbols: (T5)–(T8) of the theory.

``docs/theory/trailers.md`` (T5)–(T8) written as
:class:`~mecanum.studies.thesis.trailer_rows.MatrixRow` entries, symbol and value, in the
thesis' conventions (see
:mod:`~mecanum.studies.thesis.trailer_rows`), so that they can stand beside the printed
rows; :mod:`mecanum.studies.thesis.trailer_matrices` checks them against
``ArticulatedModel.constraint_matrix``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from mecanum.studies.thesis.trailer_rows import (
    _COS_T,
    _L_SIN_G,
    _MSIN_T,
    _RT,
    _SIN_T,
    PRINTED_ROBOT_ROWS,
    Entry,
    MatrixRow,
    Values,
    _0,
    _const,
    _s,
    _zero,
)

__all__ = ["MODEL_ROBOT_ROWS", "MODEL_ROWS"]


def _lever(i: int) -> Callable[[Values], float]:
    """c_i = −x_i cos δ_i − y_i sin δ_i of robot wheel i at (x_i, y_i), (K3)."""

    def lever(v: Values) -> float:
        x = (v.l1, v.l1, -v.l2, -v.l2)[i - 1]
        y = (v.d1, -v.d2, v.d1, -v.d2)[i - 1]
        d = v.deltas[i - 1]
        return -x * math.cos(d) - y * math.sin(d) + _zero(v)

    return lever


#: Rows 1–4, (T5) = kinematics.md (K3): c_i = −x_i cos δ_i − y_i sin δ_i at (x_i, y_i).
MODEL_ROBOT_ROWS: tuple[MatrixRow, ...] = tuple(
    MatrixRow(
        row.constraint,
        "(T5)",
        (row.entries[0], row.entries[1], (f"−x{i} cos δ{i} − y{i} sin δ{i}", _lever(i))),
        row.rhs,
    )
    for i, row in enumerate(PRINTED_ROBOT_ROWS, start=1)
)


_M_L_COS_G: Entry = ("−l cos(β − θ)", lambda v: -v.l * np.cos(v.beta - v.theta))

#: The model's trailer rows, scenario → constraint → row in symbols.
MODEL_ROWS: dict[int, dict[str, MatrixRow]] = {
    1: {
        "5 rolling": MatrixRow(
            "5 rolling", "(T6)", (_COS_T, _SIN_T, _0, _L_SIN_G, _const("−p", lambda v: -v.p)), _RT
        ),
        "6 rolling": MatrixRow(
            "6 rolling", "(T6)", (_COS_T, _SIN_T, _0, _L_SIN_G, _const("p", lambda v: v.p)), _RT
        ),
        **{
            f"{k} side": MatrixRow(f"{k} side", "(T6)", (_MSIN_T, _COS_T, _0, _M_L_COS_G, _0), _0)
            for k in (5, 6)
        },
    },
    2: {
        "5 rolling": MatrixRow(
            "5 rolling", "(T7)", (_COS_T, _SIN_T, _0, _const("−p", lambda v: -v.p)), _RT
        ),
        "6 rolling": MatrixRow(
            "6 rolling", "(T7)", (_COS_T, _SIN_T, _0, _const("p", lambda v: v.p)), _RT
        ),
        **{
            f"{k} side": MatrixRow(
                f"{k} side", "(T7)", (_MSIN_T, _COS_T, _0, _const("−l", lambda v: -v.l)), _0
            )
            for k in (5, 6)
        },
    },
    3: {
        "5 roller": MatrixRow(
            "5 roller",
            "(T8)",
            (
                *_s(5),
                _0,
                ("l cos(β − θ − δ5)", lambda v: v.l * np.cos(v.beta - v.theta - v.d5)),
                _const("−p sin δ5", lambda v: -v.p * math.sin(v.d5)),
            ),
            _const("R_t sin δ5", lambda v: v.Rt * math.sin(v.d5)),
        ),
        "6 roller": MatrixRow(
            "6 roller",
            "(T8)",
            (
                *_s(6),
                _0,
                ("l cos(β − θ − δ6)", lambda v: v.l * np.cos(v.beta - v.theta - v.d6)),
                _const("p sin δ6", lambda v: v.p * math.sin(v.d6)),
            ),
            _const("R_t sin δ6", lambda v: v.Rt * math.sin(v.d6)),
        ),
    },
    4: {
        "5 roller": MatrixRow(
            "5 roller",
            "(T8), β = θ",
            (
                *_s(5),
                _0,
                _const(
                    "l cos δ5 − p sin δ5", lambda v: v.l * math.cos(v.d5) - v.p * math.sin(v.d5)
                ),
            ),
            _const("R_t sin δ5", lambda v: v.Rt * math.sin(v.d5)),
        ),
        "6 roller": MatrixRow(
            "6 roller",
            "(T8), β = θ",
            (
                *_s(6),
                _0,
                _const(
                    "l cos δ6 + p sin δ6", lambda v: v.l * math.cos(v.d6) + v.p * math.sin(v.d6)
                ),
            ),
            _const("R_t sin δ6", lambda v: v.Rt * math.sin(v.d6)),
        ),
    },
}
