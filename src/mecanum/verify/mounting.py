"""The mounting check: swapped wheels, inverted motors and mirrored rollers, from a short log.

The most common Mecanum bugs are not in the model but in the robot: two wheels whose
cables (or robot-file entries) are swapped, a motor that turns the wrong way, rollers
mounted in O instead of X, or a single wheel of the wrong hand. Each is a *hypothesis*
about how the logged wheel channels relate to the robot file (``docs/mounting.md``):

* a permutation — log channel j (the robot file's wheel j) carries the signal of
  physical wheel ``channels[j]``;
* a sign per channel — the channel reads the wheel's rate with the opposite sign;
* a roller hand per wheel position — the wheel there has δ_k → −δ_k.

Under a hypothesis h the wheel angle increments over a window are Δφ = E_h Δν, with
E_h the robot's Jacobian rows permuted, signed and mirrored, and Δν = ∫ ν dt the body
twist integrated over the window. With a ground-truth pose Δν is measured, and each
hypothesis is scored by the least-squares residual Σ‖Δφ − E_h Δν‖²; without one, by
how far Δφ leaves the column space of E_h (the kinematic consistency of redundant
wheels, (K8) of ``docs/theory/kinematics.md``). The best hypothesis is reported when it
beats every different one by a clear margin; otherwise the report says which
explanations the run cannot tell apart and which motion would.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np

from mecanum.errors import InputError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.verify.measured import MeasuredRun
from mecanum.verify.mounting_hypotheses import _SAME_ROW as _SAME_ROW
from mecanum.verify.mounting_hypotheses import _rows, _Table
from mecanum.verify.mounting_report import (
    POOR_FIT,
    Hypothesis,
    MountingReport,
    _findings,
)
from mecanum.verify.mounting_report import SCALE_WARNING as SCALE_WARNING
from mecanum.verify.mounting_scores import (
    DEFAULT_WINDOW,
    MARGIN,
    MIN_SEPARATION,
    _body_increments,
    _choose,
    _ConsistencyScores,
    _excitation,
    _PoseScores,
    _windows,
)
from mecanum.verify.mounting_scores import MIN_WINDOWS as MIN_WINDOWS

__all__ = [
    "MARGIN",
    "MIN_SEPARATION",
    "Hypothesis",
    "MountingReport",
    "check_mounting",
    "detectable_faults",
]
# The check's parts live in mounting_report, mounting_hypotheses and mounting_scores;
# POOR_FIT, SCALE_WARNING, DEFAULT_WINDOW and MIN_WINDOWS stay importable from here.


def check_mounting(
    robot: RobotSpec, run: MeasuredRun, *, window: float = DEFAULT_WINDOW, excluded=()
) -> MountingReport:
    """Test a logged run for swapped wheels, inverted motors and mirrored rollers.

    Parameters
    ----------
    robot : RobotSpec
        The robot file as it is.
    run : MeasuredRun
        A short run — ideally forward, sideways and turning — with wheel angles or
        rates and, for the full check, the ground-truth pose.
    window : float
        Length [s] of the windows over which increments are compared (shortened so
        that there are at least 20 windows).
    excluded : sequence of [t0, t1]
        Intervals [s] screened out of the ground truth (``verify``'s screening,
        :mod:`mecanum.verify.diagnostics`): windows that overlap one are left out.

    Returns
    -------
    MountingReport
        ``findings`` in plain words; ``ok`` when the mounting conclusively matches.

    Raises
    ------
    InputError
        If the run has another number of wheels than the robot, or does not move.

    Notes
    -----
    With ground truth, every combination of wheel permutation, channel sign and roller
    hand (6144 for four Mecanum wheels) is scored by Σ_w ‖Δφ_w − E_h Δν_w‖², computed
    from the sufficient statistics G = Σ Δν Δνᵀ, B = Σ Δφ Δνᵀ. Without it, by
    Σ_w ‖N_hᵀ Δφ_w‖², N_h the left null space of E_h: only faults that change the
    compatibility relations (K8) can be seen, and X versus O mounting never.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.kinematics import KinematicModel
    >>> robot = preset("thesis")
    >>> t = np.linspace(0.0, 3.0, 301)
    >>> nu = np.where(t[:, None] < 1, [0.1, 0, 0], np.where(t[:, None] < 2, [0, 0.1, 0], [0, 0, 1]))
    >>> phidot = KinematicModel.of(robot).inverse(nu) * [1, -1, 1, 1]   # wheel 2 inverted
    >>> report = check_mounting(robot, MeasuredRun(t=t, phidot=phidot))
    >>> report.verdict, report.best.to_dict()["inverted_wheels"]
    ('fault', [2])
    """
    if not isinstance(run, MeasuredRun):
        raise InputError(f"run must be a MeasuredRun, got {type(run).__name__}")
    n = robot.n_wheels
    if run.n_wheels != n:
        raise InputError(
            f"{run.source}: the run has {run.n_wheels} wheels, robot {robot.name!r} has {n}"
        )
    if not (isinstance(window, (int, float)) and math.isfinite(window) and window > 0):
        raise InputError(f"window must be > 0 s, got {window!r}")
    idx = _windows(run.t, float(window))
    dphi = np.diff(run.wheel_angles()[idx], axis=0)  # (W, n)
    keep = np.ones(dphi.shape[0], bool)
    for lo, hi in excluded:
        keep &= ~((run.t[idx[:-1]] <= hi) & (run.t[idx[1:]] >= lo))
    dphi = dphi[keep]
    total = float(np.sum(dphi**2))
    if not total > 0:
        raise InputError(f"{run.source}: the wheels do not turn: nothing to check")
    table = _Table(robot)
    length = KinematicModel.of(robot).length_scale
    dnu = None if run.pose is None else _body_increments(run.pose, idx)[keep]
    scores = _ConsistencyScores(table, dphi) if dnu is None else _PoseScores(table, dphi, dnu)
    best, eq, alt, runner = _choose(table, scores, total)

    def rms(h: int) -> float:
        return math.sqrt(float(scores.cost[h]) / total)

    residual = rms(best)
    if alt.size or residual > POOR_FIT:
        verdict = "inconclusive"
    elif scores.equal_to(best)[0]:  # hypothesis 0 is the robot file as it is
        # The robot file fits; without ground truth some faults fit exactly as well.
        verdict = "inconclusive" if eq.size else "matches"
    else:
        verdict = "fault"
    if dnu is None:  # the motion as the wheels report it under the best hypothesis
        twists = np.linalg.lstsq(table.E[best], dphi.T, rcond=None)[0].T
    else:
        twists = dnu
    report = MountingReport(
        robot=robot,
        verdict=verdict,
        findings=[],
        best=table[best],
        residual=residual,
        identity_residual=rms(0),
        runner_up=None if runner is None else table[runner],
        runner_up_residual=None if runner is None else rms(runner),
        alternatives=tuple(table[h] for h in alt[:20]),
        equivalent=tuple(table[h] for h in eq[:20]),
        ground_truth=dnu is not None,
        excitation=_excitation(twists, length),
        wheel_scale=None if dnu is None else _wheel_scale(dnu @ table.E[best].T, dphi),
        windows=int(dphi.shape[0]),
        source=run.source,
    )
    return replace(report, findings=_findings(report, table, best, eq, alt, scores, length))


def _wheel_scale(pred: np.ndarray, dphi: np.ndarray) -> tuple[float, ...]:
    """Per channel, the least-squares factor g with Δφ ≈ g · prediction (NaN if still)."""
    pp = np.sum(pred**2, axis=0)
    num = np.sum(pred * dphi, axis=0)
    return tuple(float(a / b) if b > 0 else math.nan for a, b in zip(num, pp, strict=True))


def detectable_faults(robot: RobotSpec, twist_body) -> dict[str, bool]:
    """Which single faults a steady motion reveals, with ground truth.

    Parameters
    ----------
    robot : RobotSpec
    twist_body : array_like, shape (3,)
        The motion (vx [m/s], vy [m/s], ω [rad/s]).

    Returns
    -------
    dict of str to bool
        For every swap ``"swap a-b"``, inversion ``"invert a"``, single wrong hand
        ``"hand a"`` (1-based) and ``"mirror all"``: whether the motion changes the
        wheel rates by at least :data:`MIN_SEPARATION` of their size.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> faults = detectable_faults(preset("thesis"), [0.1, 0.0, 0.0])   # forward only
    >>> faults["invert 2"], faults["swap 1-2"], faults["mirror all"]
    (True, False, False)
    """
    nu = np.asarray(twist_body, dtype=float).reshape(3)
    rows, matters = _rows(robot)
    n = robot.n_wheels
    base = rows[:, 0] @ nu
    size = float(np.linalg.norm(base))
    if size == 0:
        raise InputError("twist_body turns no wheel: give a motion")
    out: dict[str, bool] = {}

    def seen(E: np.ndarray) -> bool:
        return bool(np.linalg.norm(E @ nu - base) >= MIN_SEPARATION * size)

    for a, b in itertools.combinations(range(n), 2):
        E = rows[:, 0].copy()
        E[[a, b]] = E[[b, a]]
        out[f"swap {a + 1}-{b + 1}"] = seen(E)
    for a in range(n):
        E = rows[:, 0].copy()
        E[a] *= -1
        out[f"invert {a + 1}"] = seen(E)
    for a in range(n):
        if matters[a]:
            E = rows[:, 0].copy()
            E[a] = rows[a, 1]
            out[f"hand {a + 1}"] = seen(E)
    if matters.any():
        out["mirror all"] = seen(np.where(matters[:, None], rows[:, 1], rows[:, 0]))
    return out
