"""The roller-angle study together: the replay, the line fits and the required rates."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.studies.roller_angle.closed_forms import (
    DEFAULT_DELTAS_DEG,
    TABLE_T_END,
    _check_deltas,
    _readonly,
    straight_line_angle,
)
from mecanum.studies.roller_angle.fits import LineFitResult, fit_line_inputs
from mecanum.studies.roller_angle.replay import ReplayResult, replay_printed_rows
from mecanum.studies.roller_angle.required import RequiredRatesResult, required_rates

__all__ = ["RollerStudyResult", "format_table", "roller_study"]


@dataclass(frozen=True, slots=True)
class RollerStudyResult:
    """The roller-angle study: replay of Table 2.1, line fits, required rates.

    Attributes
    ----------
    replay : ReplayResult
        The printed rows run through the model.
    fits : LineFitResult
        Least-squares and initial-tangent inputs per δ of ``rates``.
    rates : RequiredRatesResult
        Rates needed per δ for the study trajectory.
    straight_angle : ndarray, shape (m,)
        Body-frame travel direction of the straight-line inputs per δ [rad]
        (:func:`straight_line_angle`).
    """

    replay: ReplayResult
    fits: LineFitResult
    rates: RequiredRatesResult
    straight_angle: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """The per-δ table as CSV columns (unit-suffixed headers), one row per δ.

        The replay of the printed rows has its own: ``result.replay.columns()``.
        """
        cols = dict(self.rates.columns())
        cols["straight_line_angle_deg"] = np.degrees(self.straight_angle)
        fit = self.fits.columns()
        del fit["delta_deg"]
        cols.update(fit)
        return cols

    def rows(self) -> list[dict[str, float]]:
        """The per-δ table as one dict per δ (same keys as :meth:`columns`)."""
        cols = self.columns()
        n = len(cols["delta_deg"])
        return [{k: float(v[i]) for k, v in cols.items()} for i in range(n)]


def roller_study(
    robot_base: RobotSpec | None = None,
    deltas_deg: Sequence[float] = DEFAULT_DELTAS_DEG,
    trajectory=None,
    t_end: float = TABLE_T_END,
    dt: float = 0.01,
) -> RollerStudyResult:
    """The roller-angle study of thesis §2.3, corrected.

    Parameters
    ----------
    robot_base : RobotSpec, optional
        Four-wheel geometry (positions, radii) to use; default the thesis robot.
    deltas_deg : sequence of float
        Roller angles of the fits and the rate table [deg], each in (0, 90); default
        10° to 80° in 5° steps. The replay always uses the printed rows.
    trajectory : Trajectory, optional
        Trajectory of the rate table; default x = y = 0.00125 t² m.
    t_end : float
        Duration of the fits and the rate table [s] (the replay uses the table's 10 s).
    dt : float
        Output interval of every run [s].

    Returns
    -------
    RollerStudyResult

    Examples
    --------
    >>> res = roller_study(deltas_deg=[30.0, 45.0], dt=0.5)
    >>> res.rates.peak_overall.round(6)
    array([6.830127, 5.      ])
    """
    deltas = _check_deltas(deltas_deg)
    return RollerStudyResult(
        replay=replay_printed_rows(robot_base=robot_base, dt=dt),
        fits=fit_line_inputs(deltas, robot_base=robot_base, t_end=t_end),
        rates=required_rates(
            deltas, robot_base=robot_base, trajectory=trajectory, t_end=t_end, dt=dt
        ),
        straight_angle=_readonly(
            np.array([straight_line_angle(d, robot_base=robot_base) for d in deltas])
        ),
    )


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    line = "  ".join(h.rjust(w) for h, w in zip(header, widths, strict=True))
    out = [line, "-" * len(line)]
    out += ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return out


def format_table(result: RollerStudyResult) -> str:
    """The study as plain text: Table 2.1 beside the model, the fits, the rate table.

    Lengths in mm, rates in rad/s, angles in degrees.

    Examples
    --------
    >>> text = format_table(roller_study(deltas_deg=[45.0], dt=1.0))
    >>> print(text.splitlines()[0])
    Table 2.1 (thesis §2.3) replayed: φ̇1 = 0, φ̇2 = a2·t, φ̇3 = a3·t, t = 0..10 s
    """
    rp, ft, rt = result.replay, result.fits, result.rates
    lines = ["Table 2.1 (thesis §2.3) replayed: φ̇1 = 0, φ̇2 = a2·t, φ̇3 = a3·t, t = 0..10 s"]
    lines += _table(
        [
            "δ [°]",
            "a2",
            "a3",
            "printed x=y [mm]",
            "250·a2 [mm]",
            "printed/250a2",
            "x(10) [mm]",
            "y(10) [mm]",
            "max|x−y| [mm]",
            "φ̇4/t",
        ],
        [
            [
                f"{rp.delta_deg[i]:g}",
                f"{rp.a2[i]:g}",
                f"{rp.a3[i]:g}",
                f"{rp.printed_x_end[i] * 1e3:.2f}",
                f"{rp.body_forward[i] * 1e3:.2f}",
                f"{rp.printed_over_body_forward[i]:.4f}",
                f"{rp.x_end[i] * 1e3:.2f}",
                f"{rp.y_end[i] * 1e3:.2f}",
                f"{rp.max_abs_x_minus_y[i] * 1e3:.2f}",
                f"{rp.phidot4_slope[i]:+.4f}",
            ]
            for i in range(len(rp.delta_deg))
        ],
    )
    lines += [
        "",
        f"Inputs with a2 + a3 = 1 for the line x = y over 0..{ft.t_end:g} s "
        "(x ≡ y is reachable only at 45°)",
    ]
    lines += _table(
        [
            "δ [°]",
            "travel angle [°]",
            "LSQ a2",
            "LSQ a3",
            "LSQ rms(x−y) [mm]",
            "tangent a2",
            "tangent a3",
            "tangent rms(x−y) [mm]",
        ],
        [
            [
                f"{ft.delta_deg[i]:g}",
                f"{math.degrees(result.straight_angle[i]):.2f}",
                f"{ft.a2[i]:.4f}" + ("*" if ft.at_bound[i] else ""),
                f"{ft.a3[i]:.4f}",
                f"{ft.rms[i] * 1e3:.3f}",
                f"{ft.a2_tangent[i]:.4f}",
                f"{ft.a3_tangent[i]:.4f}",
                f"{ft.rms_tangent[i] * 1e3:.3f}",
            ]
            for i in range(len(ft.delta_deg))
        ],
    )
    if ft.at_bound.any():
        lines.append("* on the bound a2 ∈ [0, 1]")
    n = rt.peak.shape[1]
    lines += ["", f"Wheel rates needed to follow {rt.trajectory} exactly"]
    lines += _table(
        [
            "δ [°]",
            *(f"peak φ̇{i + 1}" for i in range(n)),
            "peak [rad/s]",
            "rms [rad/s]",
            "travel [rad]",
        ],
        [
            [
                f"{rt.delta_deg[i]:g}",
                *(f"{rt.peak[i, j]:.3f}" for j in range(n)),
                f"{rt.peak_overall[i]:.3f}",
                f"{rt.rms_overall[i]:.3f}",
                f"{rt.travel[i]:.2f}",
            ]
            for i in range(len(rt.delta_deg))
        ],
    )
    return "\n".join(lines)
