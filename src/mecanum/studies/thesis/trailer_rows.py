"""The robot–trailer constraint rows of thesis §2.6, as printed and as the model builds them.

Data, transcribed from the thesis text (§2.6, "Analysis of a Truck and Trailer System";
line numbers are those of the thesis text): every trailer row of the four scenarios'
matrices, the scalar equations they come from, the robot's four rows (the same in all
four matrices), and scenario 2's rearranged 7 × 7 system. Each entry is its printed
symbolic form with a function that evaluates it at a configuration (:class:`Values`).

Beside them, :data:`~mecanum.studies.thesis.trailer_model_rows.MODEL_ROWS` writes the rows
the model builds, in symbols: (T5)–(T8) of ``docs/theory/trailers.md``. The model itself
types in none of these (:class:`mecanum.articulated.ArticulatedModel` composes point
velocities); :mod:`mecanum.studies.thesis.trailer_matrices` evaluates both and checks the
symbols against ``constraint_matrix``.

Conventions (the thesis'): a row is ``Σ_j a_j q̇_j = f φ̇_k`` — coefficients ``a_j`` of the
body rates (ẋ_G, ẏ_G, ψ̇[, β̇], θ̇) on the left, the factor ``f`` of one wheel rate φ̇_k on
the right (0 for a no-side-slip row). The model's row ``A q̇ = 0`` holds the same
numbers, with −f in the column of φ̇_k. Robot wheel i sits at (l1, d1), (l1, −d2),
(−l2, d1), (−l2, −d2) for i = 1..4, trailer wheel 5 at T + p e2(θ), 6 at T − p e2(θ).

The scalar equations of scenarios 3 and 4 are written with ẋ_O5, ẏ_O5 (the wheel
centre's velocity) and then add the β̇ and θ̇ terms that are already part of it; they are
read here with ẋ_G, ẏ_G, as ERRATA TR6 and TR9 say they were meant.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mecanum.articulated import TrailerSpec
from mecanum.geometry import RobotSpec

__all__ = [
    "PRINTED",
    "PRINTED_ROBOT_ROWS",
    "PRINTED_SCENARIO_2_SOLVED",
    "Entry",
    "MatrixRow",
    "PrintedScenario",
    "Values",
    "columns_of",
]


@dataclass(frozen=True, slots=True)
class Values:
    """The numbers the entries are evaluated with: configuration angles and geometry.

    Attributes
    ----------
    psi, beta, theta : float or ndarray
        ψ, β, θ [rad] (β = θ for a fixed joint); arrays evaluate many configurations.
    l, p, Rt : float
        Rod length, trailer half track, trailer wheel radius [m].
    d5, d6 : float
        Trailer roller angles δ5, δ6 [rad] (NaN for conventional wheels).
    R, l1, l2, d1, d2 : float
        Robot wheel radius and the half lengths and widths of the thesis layout [m].
    deltas : tuple of 4 floats
        Robot roller angles δ1..δ4 [rad].
    """

    psi: float | np.ndarray
    beta: float | np.ndarray
    theta: float | np.ndarray
    l: float
    p: float
    Rt: float
    d5: float
    d6: float
    R: float
    l1: float
    l2: float
    d1: float
    d2: float
    deltas: tuple[float, float, float, float]

    @classmethod
    def of(cls, robot: RobotSpec, trailer: TrailerSpec, *, psi, beta, theta) -> Values:
        """The values of a four-wheel robot in the thesis layout towing ``trailer``.

        Raises
        ------
        ValueError
            If the robot is not the thesis layout (wheels 1..4 front-left, front-right,
            rear-left, rear-right, rolling forward) or the hitches are not the thesis'.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="free")
        >>> v = Values.of(preset("thesis"), tr, psi=0.0, beta=0.0, theta=0.0)
        >>> v.l1, v.d2, v.R
        (0.1, 0.05, 0.01)
        """
        w = robot.wheels
        signs = [(np.sign(x.x), np.sign(x.y)) for x in w]
        if (
            len(w) != 4
            or signs != [(1, 1), (1, -1), (-1, 1), (-1, -1)]
            or any(x.heading != 0.0 for x in w)
        ):
            raise ValueError(f"robot {robot.name!r} is not in the thesis' four-wheel layout")
        if trailer.robot_hitch != (0.0, 0.0) or trailer.trailer_hitch != 0.0:
            raise ValueError("the thesis' matrices have the hitch at G and the joint at T")
        deltas = trailer.roller_angles or (math.nan, math.nan)
        return cls(
            psi=psi,
            beta=beta,
            theta=theta,
            l=float(trailer.rod_length),
            p=float(trailer.half_track),
            Rt=float(trailer.wheel_radius),
            d5=float(deltas[0]),
            d6=float(deltas[1]),
            R=float(w[0].radius),
            l1=float(w[0].x),
            l2=float(-w[2].x),
            d1=float(w[0].y),
            d2=float(-w[1].y),
            deltas=tuple(float(x.roller_angle) for x in w),
        )


#: One entry: (symbolic form, its value at ``Values``).
Entry = tuple[str, Callable[[Values], float]]


@dataclass(frozen=True, slots=True)
class MatrixRow:
    """One printed row (or one row of the model, in symbols).

    Attributes
    ----------
    constraint : str
        The model row it corresponds to: ``"<wheel> rolling"``, ``"<wheel> side"`` (no side
        slip) or ``"<wheel> roller"``, wheels 1-based.
    source : str
        Where it is printed (``"matrix, row 5 (line 827)"``); for the model, its equation.
    entries : tuple of Entry
        Coefficients of the body rates, in the order of :func:`columns_of`.
    rhs : Entry
        Factor of the wheel rate φ̇_k on the right-hand side ("0" for none).
    erratum : str
        What the errata say about it; empty when the row is right.
    """

    constraint: str
    source: str
    entries: tuple[Entry, ...]
    rhs: Entry
    erratum: str = ""


@dataclass(frozen=True, slots=True)
class PrintedScenario:
    """What the thesis prints for one scenario: its trailer rows and the shape of its system.

    Attributes
    ----------
    scenario : int
    where : str
        The thesis subsection.
    shape : str
        The printed system's shape, in words (with its line).
    rows : tuple of MatrixRow
        The trailer rows of the matrix, then the scalar equations.
    """

    scenario: int
    where: str
    shape: str
    rows: tuple[MatrixRow, ...]


def columns_of(fixed: bool) -> tuple[str, ...]:
    """The body rates of the printed systems: (ẋ_G, ẏ_G, ψ̇, β̇, θ̇), without β̇ if fixed."""
    return ("ẋ_G", "ẏ_G", "ψ̇", "θ̇") if fixed else ("ẋ_G", "ẏ_G", "ψ̇", "β̇", "θ̇")


def _zero(v: Values) -> float:
    return 0.0 * v.theta


_0: Entry = ("0", _zero)
_COS_T: Entry = ("cos θ", lambda v: np.cos(v.theta))
_SIN_T: Entry = ("sin θ", lambda v: np.sin(v.theta))
_MSIN_T: Entry = ("−sin θ", lambda v: -np.sin(v.theta))
_RT: Entry = ("R_t", lambda v: v.Rt + _zero(v))


def _s(k: int) -> tuple[Entry, Entry]:
    """sin(θ + δk), −cos(θ + δk): a trailer roller's axis, k = 5 or 6."""
    return (
        (f"sin(θ + δ{k})", lambda v: np.sin(v.theta + getattr(v, f"d{k}"))),
        (f"−cos(θ + δ{k})", lambda v: -np.cos(v.theta + getattr(v, f"d{k}"))),
    )


def _const(text: str, f: Callable[[Values], float]) -> Entry:
    return (text, lambda v: f(v) + _zero(v))


# -- the robot's rows: thesis §2.2 (line 245) and rows 1–4 of all four §2.6 matrices ---------


def _robot_row(i: int, lever: Entry) -> MatrixRow:
    return MatrixRow(
        constraint=f"{i} roller",
        source="rows 1–4 of every §2.6 matrix (lines 827, 866, 899, 915; §2.2 line 245)",
        entries=(
            (f"sin(ψ + δ{i})", lambda v: np.sin(v.psi + v.deltas[i - 1])),
            (f"−cos(ψ + δ{i})", lambda v: -np.cos(v.psi + v.deltas[i - 1])),
            lever,
        ),
        rhs=_const(f"R sin δ{i}", lambda v: v.R * math.sin(v.deltas[i - 1])),
    )


#: Rows 1–4 as printed: coefficients of (ẋ_G, ẏ_G, ψ̇); zeros in the trailer columns.
PRINTED_ROBOT_ROWS: tuple[MatrixRow, ...] = (
    _robot_row(
        1,
        _const(
            "−l1 cos δ1 − d1 sin δ1",
            lambda v: -v.l1 * math.cos(v.deltas[0]) - v.d1 * math.sin(v.deltas[0]),
        ),
    ),
    _robot_row(
        2,
        _const(
            "−l1 cos δ2 + d2 sin δ2",
            lambda v: -v.l1 * math.cos(v.deltas[1]) + v.d2 * math.sin(v.deltas[1]),
        ),
    ),
    _robot_row(
        3,
        _const(
            "l2 cos δ3 − d1 sin δ3",
            lambda v: v.l2 * math.cos(v.deltas[2]) - v.d1 * math.sin(v.deltas[2]),
        ),
    ),
    _robot_row(
        4,
        _const(
            "l2 cos δ4 + d2 sin δ4",
            lambda v: v.l2 * math.cos(v.deltas[3]) + v.d2 * math.sin(v.deltas[3]),
        ),
    ),
)

# -- the trailer rows as printed ---------------------------------------------------------------

_L_SIN_G: Entry = ("l sin(β − θ)", lambda v: v.l * np.sin(v.beta - v.theta))

_SCENARIO_1 = PrintedScenario(
    scenario=1,
    where="§2.6 a., first scenario",
    shape="7 × 5 matrix for (ẋ_G, ẏ_G, ψ̇, β̇, θ̇), lines 827–828: robot rows 1–4, then wheel "
    "5 rolling, wheel 6 rolling and one no-side-slip row",
    rows=(
        MatrixRow(
            "5 rolling",
            "matrix, row 5 (line 827)",
            (_COS_T, _SIN_T, _0, _L_SIN_G, _const("−p", lambda v: -v.p)),
            _RT,
        ),
        MatrixRow(
            "5 rolling",
            "scalar equation (line 819)",
            (
                _COS_T,
                _SIN_T,
                _0,
                ("−l sin(β − θ)", lambda v: -v.l * np.sin(v.beta - v.theta)),
                _const("−p", lambda v: -v.p),
            ),
            _RT,
            "TR1: the β̇ term is +β̇ l sin(β − θ), as for wheel 6; the matrix has it right",
        ),
        MatrixRow(
            "6 rolling",
            "matrix, row 6 (line 827)",
            (_COS_T, _SIN_T, _0, _L_SIN_G, _const("p", lambda v: v.p)),
            _RT,
        ),
        MatrixRow(
            "6 rolling",
            "scalar equation (line 821)",
            (_COS_T, _SIN_T, _0, _L_SIN_G, _const("p", lambda v: v.p)),
            _RT,
        ),
        MatrixRow(
            "5 side",
            "matrix, row 7 (line 827)",
            (_MSIN_T, _COS_T, _0, ("−l cos(β − θ)", lambda v: -v.l * np.cos(v.beta - v.theta)), _0),
            _0,
        ),
        MatrixRow(
            "5 side",
            "scalar equation (line 823)",
            (_MSIN_T, _COS_T, _0, ("−l cos(β − θ)", lambda v: -v.l * np.cos(v.beta - v.theta)), _0),
            _0,
        ),
    ),
)

_SCENARIO_2 = PrintedScenario(
    scenario=2,
    where="§2.6 b., second scenario",
    shape="7 × 4 matrix for (ẋ_G, ẏ_G, ψ̇, θ̇), line 866, and the same rows rearranged as a "
    "7 × 7 system for the known wheels {1, 2, 3}, line 870",
    rows=(
        MatrixRow(
            "5 rolling",
            "matrix, row 5 (lines 866, 870)",
            (_COS_T, _SIN_T, _0, _const("−p", lambda v: -v.p)),
            _RT,
        ),
        MatrixRow(
            "5 rolling",
            "scalar equation (line 858)",
            (_COS_T, _SIN_T, _0, _const("−p", lambda v: -v.p)),
            _RT,
        ),
        MatrixRow(
            "6 rolling",
            "matrix, row 6 (lines 866, 870)",
            (_COS_T, _SIN_T, _0, _const("p", lambda v: v.p)),
            _RT,
        ),
        MatrixRow(
            "6 rolling",
            "scalar equation (line 860)",
            (_COS_T, _SIN_T, _0, _const("p", lambda v: v.p)),
            _RT,
        ),
        MatrixRow(
            "5 side",
            "matrix, row 7 (lines 866, 870)",
            (_MSIN_T, _COS_T, _0, _const("l", lambda v: v.l)),
            _0,
            "TR4: −l, as the thesis' own scalar equation (line 862) and scenario 1 at β = θ "
            "give; with +l the trailer is pushed, not towed",
        ),
        MatrixRow(
            "5 side",
            "scalar equation (line 862)",
            (_MSIN_T, _COS_T, _0, _const("−l", lambda v: -v.l)),
            _0,
        ),
    ),
)

_SCENARIO_3 = PrintedScenario(
    scenario=3,
    where="§2.6 a. (sic), third scenario",
    shape="6 × 6 matrix for the five rates (ẋ_G, ẏ_G, ψ̇, β̇, θ̇), line 899: its sixth column "
    "is empty (TR7)",
    rows=(
        MatrixRow(
            "5 roller",
            "matrix, row 5 (line 899)",
            (
                *_s(5),
                _0,
                ("l cos(β − θ − δ5)", lambda v: v.l * np.cos(v.beta - v.theta - v.d5)),
                _const(
                    "l cos δ5 − p sin δ5", lambda v: v.l * math.cos(v.d5) - v.p * math.sin(v.d5)
                ),
            ),
            _const("R sin δ5", lambda v: v.R * math.sin(v.d5)),
            "TR7: the θ̇ entry is −p sin δ5 (l cos δ5 − p sin δ5 belongs to scenario 4) and the "
            "radius R_t",
        ),
        MatrixRow(
            "5 roller",
            "scalar equation (line 893), ẋ_G for ẋ_O5",
            (
                *_s(5),
                _0,
                ("l cos(β − θ − δ5)", lambda v: v.l * np.cos(v.beta - v.theta - v.d5)),
                _const("−p sin δ5", lambda v: -v.p * math.sin(v.d5)),
            ),
            _const("R sin δ5", lambda v: v.R * math.sin(v.d5)),
            "TR6: ẋ_G, ẏ_G for ẋ_O5, ẏ_O5; the radius is R_t",
        ),
        MatrixRow(
            "6 roller",
            "matrix, row 6 (line 899)",
            (
                *_s(6),
                _0,
                ("l cos(β − θ − δ5)", lambda v: v.l * np.cos(v.beta - v.theta - v.d5)),
                _const(
                    "l cos δ6 + p sin δ6", lambda v: v.l * math.cos(v.d6) + v.p * math.sin(v.d6)
                ),
            ),
            _const("R sin δ6", lambda v: v.R * math.sin(v.d6)),
            "TR7: the β̇ entry is l cos(β − θ − δ6), the θ̇ entry +p sin δ6, the radius R_t",
        ),
        MatrixRow(
            "6 roller",
            "scalar equation (line 895), ẋ_G for ẋ_O6",
            (
                *_s(6),
                _0,
                ("l cos(β − θ − δ5)", lambda v: v.l * np.cos(v.beta - v.theta - v.d5)),
                _const("p cos δ5", lambda v: v.p * math.cos(v.d5)),
            ),
            _const("R sin δ6", lambda v: v.R * math.sin(v.d6)),
            "TR6: δ6 for δ5 in the β̇ term, +θ̇ p sin δ6 for θ̇ p cos δ5, the radius R_t",
        ),
    ),
)

_SCENARIO_4 = PrintedScenario(
    scenario=4,
    where="§2.6 b. (sic), fourth scenario",
    shape="6 × 6 matrix for the four rates (ẋ_G, ẏ_G, ψ̇, θ̇), line 915: two trailing zero "
    "columns (TR9)",
    rows=(
        MatrixRow(
            "5 roller",
            "matrix, row 5 (line 915)",
            (
                *_s(5),
                _0,
                _const(
                    "l cos δ5 − p sin δ5", lambda v: v.l * math.cos(v.d5) - v.p * math.sin(v.d5)
                ),
            ),
            _const("R_t sin δ5", lambda v: v.Rt * math.sin(v.d5)),
        ),
        MatrixRow(
            "5 roller",
            "scalar equation (line 909), ẋ_G for ẋ_O5",
            (
                *_s(5),
                _0,
                _const(
                    "l cos δ5 − p sin δ5", lambda v: v.l * math.cos(v.d5) - v.p * math.sin(v.d5)
                ),
            ),
            _const("R sin δ5", lambda v: v.R * math.sin(v.d5)),
            "TR9: ẋ_G for ẋ_O5; the scalar equation also has R for R_t (the matrix has R_t)",
        ),
        MatrixRow(
            "6 roller",
            "matrix, row 6 (line 915)",
            (
                *_s(6),
                _0,
                _const(
                    "l cos δ6 + p sin δ6", lambda v: v.l * math.cos(v.d6) + v.p * math.sin(v.d6)
                ),
            ),
            _const("R_t sin δ6", lambda v: v.Rt * math.sin(v.d6)),
        ),
        MatrixRow(
            "6 roller",
            "scalar equation (line 911), ẋ_G for ẋ_O6",
            (
                *_s(6),
                _0,
                _const(
                    "l cos δ6 + p sin δ6", lambda v: v.l * math.cos(v.d6) + v.p * math.sin(v.d6)
                ),
            ),
            _const("R sin δ6", lambda v: v.R * math.sin(v.d6)),
            "TR9: ẋ_G for ẋ_O6; R for R_t, as in row 5's scalar equation",
        ),
    ),
)

#: The trailer rows of thesis §2.6, scenario → what is printed.
PRINTED: dict[int, PrintedScenario] = {
    s.scenario: s for s in (_SCENARIO_1, _SCENARIO_2, _SCENARIO_3, _SCENARIO_4)
}


#: Scenario 2's rearranged system for the known wheels {1, 2, 3} (line 870), 7 × 7, columns
#: (ẋ_G, ẏ_G, ψ̇, θ̇, φ̇4, φ̇5, φ̇6): the solved block A_U of (T10), rows 1–4, 5 and 6
#: rolling, then the no-side-slip row.
PRINTED_SCENARIO_2_SOLVED: tuple[tuple[Entry, ...], ...] = (
    *((*row.entries, _0, _0, _0, _0) for row in PRINTED_ROBOT_ROWS[:3]),
    (
        *PRINTED_ROBOT_ROWS[3].entries,
        _0,
        _const("−R sin δ4", lambda v: -v.R * math.sin(v.deltas[3])),
        _0,
        _0,
    ),
    (_COS_T, _SIN_T, _0, _const("−p", lambda v: -v.p), _0, _const("−R_t", lambda v: -v.Rt), _0),
    (_COS_T, _SIN_T, _0, _const("p", lambda v: v.p), _0, _0, _const("−R_t", lambda v: -v.Rt)),
    (_MSIN_T, _COS_T, _0, _const("l", lambda v: v.l), _0, _0, _0),
)
