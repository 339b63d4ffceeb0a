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
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from mecanum.errors import InputError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel, wheel_jacobian
from mecanum.verify.measured import MeasuredRun

__all__ = [
    "MARGIN",
    "MIN_SEPARATION",
    "Hypothesis",
    "MountingReport",
    "check_mounting",
    "detectable_faults",
]

#: The best hypothesis must leave at most 1/MARGIN of the next one's RMS residual. A
#: factor 2 in RMS (4 in the sum of squares) is far outside what noise alone gives: a
#: run has hundreds of residuals (windows × wheels), and an F ratio of 4 on even 20
#: degrees of freedom has a probability below 1e-3. An alternative whose predictions
#: differ from the best by δ (RMS, relative) is excluded when δ > √3 times the unexplained
#: part, so errors that are not noise (slip, a radius a few per cent off) must stay well
#: below the difference between two explanations to pass for one of them.
MARGIN = 2.0
#: Hypotheses whose predictions on this run differ from the best one's by less than this
#: fraction (RMS) of the predicted wheel motion are not told apart by the run, whatever
#: the noise: the motion does not excite the difference (5 % is about the slip and
#: calibration error of a real log).
MIN_SEPARATION = 0.05
#: Even the best hypothesis leaving more than this fraction (RMS) of the wheel motion
#: unexplained means something the check does not model: slip, a wrong geometry, a
#: ground truth of another point.
POOR_FIT = 0.3
#: A wheel whose rates differ from the prediction by more than this factor gets a
#: calibration warning (radius, gear ratio or encoder resolution).
SCALE_WARNING = 0.1
#: Default window [s] over which wheel and pose increments are taken: long enough for a
#: motion-capture pose's noise (~0.2 mm, ~2 mrad) to be small against the motion of a
#: robot at 0.1 m/s, short enough for the twist to stay nearly constant inside (test
#: segments last seconds).
DEFAULT_WINDOW = 0.1
#: At least this many windows are used (shorter windows for short runs).
MIN_WINDOWS = 20
#: Two Jacobian rows that agree to this fraction of the largest entry are the same row
#: (round-off of wheel_jacobian): the hypotheses they distinguish are equivalent.
_SAME_ROW = 1e-9


@dataclass(frozen=True, slots=True)
class Hypothesis:
    """How the logged wheel channels relate to the robot file.

    Parameters
    ----------
    channels : tuple of int
        0-based: channel j (the robot file's wheel j + 1) carries physical wheel
        ``channels[j]``.
    inverted : tuple of bool
        Per channel: its rates have the opposite sign.
    mirrored : tuple of bool
        Per physical wheel position: the wheel there has the other hand (δ → −δ).
    """

    channels: tuple[int, ...]
    inverted: tuple[bool, ...]
    mirrored: tuple[bool, ...]

    @property
    def is_identity(self) -> bool:
        """Whether this is the robot file as it is."""
        return (
            self.channels == tuple(range(len(self.channels)))
            and not any(self.inverted)
            and not any(self.mirrored)
        )

    def describe(self, robot: RobotSpec) -> list[str]:
        """What is wrong and what to change, in plain words (one sentence per fault)."""
        if self.is_identity:
            return ["the mounting matches the robot file"]
        return _describe(self, robot)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: 1-based wheel numbers."""
        return {
            "channels": [c + 1 for c in self.channels],
            "inverted_wheels": [j + 1 for j, v in enumerate(self.inverted) if v],
            "mirrored_wheels": [k + 1 for k, v in enumerate(self.mirrored) if v],
        }


@dataclass(frozen=True)
class MountingReport:
    """The outcome of :func:`check_mounting`.

    Attributes
    ----------
    verdict : {"matches", "fault", "inconclusive"}
        ``matches``: the robot file explains the run, clearly better than any fault;
        ``fault``: a fault explains it clearly better than anything else;
        ``inconclusive``: the run cannot tell the best explanation from others.
    ok : bool
        ``verdict == "matches"``.
    findings : list of str
        What was found and what to change, in plain sentences, most important first.
    best : Hypothesis
        The best explanation (the simplest of the equivalent ones).
    residual : float
        RMS of its residual relative to the RMS of the wheel motion (0 = perfect).
    identity_residual : float
        The same for the robot file as it is.
    runner_up : Hypothesis or None
        The best explanation that predicts something different, with
        ``runner_up_residual``.
    alternatives : tuple of Hypothesis
        Different explanations the run cannot exclude (empty when conclusive).
    equivalent : tuple of Hypothesis
        Other explanations that predict exactly the same for every motion.
    ground_truth : bool
        Whether a ground-truth pose was used.
    excitation : dict
        Share of the motion (sums of squares, turning scaled by the robot's size) that was
        ``forward``, ``sideways`` and ``turning``.
    wheel_scale : tuple of float or None
        With ground truth: per channel, logged / predicted wheel motion under ``best``.
    """

    robot: RobotSpec
    verdict: str
    findings: list[str]
    best: Hypothesis
    residual: float
    identity_residual: float
    runner_up: Hypothesis | None
    runner_up_residual: float | None
    alternatives: tuple[Hypothesis, ...]
    equivalent: tuple[Hypothesis, ...]
    ground_truth: bool
    excitation: dict[str, float]
    wheel_scale: tuple[float, ...] | None = None
    windows: int = 0
    source: str = field(default="measured run")

    @property
    def ok(self) -> bool:
        """Whether the run shows, conclusively, that the mounting matches the robot file."""
        return self.verdict == "matches"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (1-based wheel numbers)."""
        return {
            "robot": self.robot.name,
            "source": self.source,
            "verdict": self.verdict,
            "ok": self.ok,
            "findings": list(self.findings),
            "best": self.best.to_dict(),
            "residual": self.residual,
            "identity_residual": self.identity_residual,
            "runner_up": None if self.runner_up is None else self.runner_up.to_dict(),
            "runner_up_residual": self.runner_up_residual,
            "alternatives": [h.to_dict() for h in self.alternatives],
            "equivalent": [h.to_dict() for h in self.equivalent],
            "ground_truth": self.ground_truth,
            "excitation": dict(self.excitation),
            "wheel_scale": None
            if self.wheel_scale is None
            else [g if math.isfinite(g) else None for g in self.wheel_scale],
            "windows": self.windows,
        }

    def describe(self) -> str:
        """The findings, one per line."""
        return "\n".join(self.findings)


# -- the hypotheses -----------------------------------------------------------------------


def _mirrored_robot(robot: RobotSpec) -> RobotSpec:
    wheels = tuple(replace(w, roller_angle=-w.roller_angle) for w in robot.wheels)
    return replace(robot, wheels=wheels)


def _rows(robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """Candidate Jacobian rows (n, 2, 3): [k, 0] as in the file, [k, 1] mirrored; and
    which wheels' mirror changes their row (an omni wheel's does not)."""
    J = wheel_jacobian(robot)
    Jm = wheel_jacobian(_mirrored_robot(robot))
    rows = np.stack([J, Jm], axis=1)
    scale = np.abs(J).max()
    matters = np.abs(J - Jm).max(axis=1) > _SAME_ROW * scale
    return rows, matters


class _Table:
    """Every hypothesis tested, as arrays over hypotheses h (identity first).

    ``channels`` (H, n): the wheel on each channel; ``mirrored`` (H, n): per wheel
    position; ``inverted`` (H, n): per channel; ``E`` (H, n, 3): the rows of each
    hypothesis' Jacobian; ``complexity`` (H,): the order of preference.
    """

    def __init__(self, robot: RobotSpec):
        self.robot = robot
        self.rows, self.matters = _rows(robot)
        self.channels, self.mirrored, self.inverted = _enumerate(robot.n_wheels, self.matters)
        self.E = _effective(self.rows, self.channels, self.mirrored, self.inverted)
        self.complexity = _complexities(self.channels, self.mirrored, self.inverted, self.matters)
        self.size = self.E.shape[0]

    def __getitem__(self, h) -> Hypothesis:
        h = int(h)
        return Hypothesis(
            channels=tuple(int(c) for c in self.channels[h]),
            inverted=tuple(bool(v) for v in self.inverted[h]),
            mirrored=tuple(bool(v) for v in self.mirrored[h]),
        )


def _enumerate(n: int, mirror_matters: np.ndarray):
    """All hypotheses as index arrays: channels (H, n), mirrored (H, n), inverted (H, n).

    Every combination for up to five wheels (n!·2ⁿ·2ᵐ, 6144 for four Mecanum wheels);
    beyond, single swaps only, mirrors of one wheel or all, and single inversions from
    nine wheels on — enough for the faults one makes, without a combinatorial explosion.
    The identity comes first.
    """
    identity = tuple(range(n))
    if n <= 5:
        perms = list(itertools.permutations(identity))
    else:
        perms = [identity]
        for a, b in itertools.combinations(identity, 2):
            p = list(identity)
            p[a], p[b] = b, a
            perms.append(tuple(p))
    mm = [k for k in range(n) if mirror_matters[k]]
    if len(mm) <= 5:
        subsets = [c for r in range(len(mm) + 1) for c in itertools.combinations(mm, r)]
    else:
        subsets = [(), tuple(mm), *((k,) for k in mm)]
    masks = np.zeros((len(subsets), n), dtype=bool)
    for i, sub in enumerate(subsets):
        masks[i, list(sub)] = True
    if n <= 8:
        signs = np.array(list(itertools.product((False, True), repeat=n)), dtype=bool)
    else:
        signs = np.vstack([np.zeros(n, bool), np.eye(n, dtype=bool)])
    P = np.array(perms, dtype=np.intp)
    a, b, c = len(P), len(masks), len(signs)
    channels = np.repeat(P, b * c, axis=0)
    mirrored = np.tile(np.repeat(masks, c, axis=0), (a, 1))
    inverted = np.tile(signs, (a * b, 1))
    return channels, mirrored, inverted


def _effective(rows: np.ndarray, channels, mirrored, inverted) -> np.ndarray:
    """E_h (H, n, 3): row j = ±(row of wheel channels[j], mirrored if that wheel is)."""
    hand = np.take_along_axis(mirrored, channels, axis=1).astype(np.intp)
    E = rows[channels, hand]
    return np.where(inverted[..., None], -E, E)


def _cycles(perm: tuple[int, ...]) -> int:
    seen, count = set(), 0
    for start in range(len(perm)):
        if start not in seen:
            count += 1
            j = start
            while j not in seen:
                seen.add(j)
                j = perm[j]
    return count


def _complexities(channels, mirrored, inverted, mattering) -> np.ndarray:
    """Order of preference among explanations that fit equally well.

    10 × the number of faults (a swap or a k-cycle of channels counts k − 1, an inverted
    channel 1, all rollers mirrored 1, each wheel of the wrong hand 1), plus a tie-break
    that prefers the common faults: inverted motors, then swaps, then roller hands.
    """
    n = channels.shape[1]
    perms, where = np.unique(channels, axis=0, return_inverse=True)
    perm_faults = np.array([n - _cycles(tuple(p)) for p in perms])[where.reshape(-1)]
    all_mirrored = np.all(mirrored == mattering, axis=1) & mattering.any()
    hand_faults = np.where(all_mirrored, 1, mirrored.sum(axis=1))
    faults = perm_faults + inverted.sum(axis=1) + hand_faults
    return 10 * faults + perm_faults + 2 * hand_faults


# -- the data -------------------------------------------------------------------------------


def _windows(t: np.ndarray, window: float) -> np.ndarray:
    """Sample indices of the window boundaries: spans of about ``window`` seconds."""
    n = t.size
    dt = float(np.median(np.diff(t)))
    stride = max(1, round(window / dt))
    stride = max(1, min(stride, (n - 1) // MIN_WINDOWS))
    idx = np.arange(0, n, stride)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx


def _body_increments(pose: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """∫ ν dt over each window (W, 3) from the poses at its ends, exact for a constant twist.

    The relative pose (R(ψ_a)ᵀ Δp, Δψ) is the SE(2) exponential of the integrated twist;
    its logarithm is inverted here in closed form — a few lines, where a Lie-group
    library would be a dependency for one formula.
    """
    a, b = pose[idx[:-1]], pose[idx[1:]]
    dpsi = b[:, 2] - a[:, 2]
    c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
    dx, dy = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    bx, by = c * dx + s * dy, -s * dx + c * dy
    # d_body = V(θ) ρ with V = [[A, −B], [B, A]], A = sin θ/θ, B = (1 − cos θ)/θ.
    A = np.sinc(dpsi / np.pi)
    B = 0.5 * dpsi * np.sinc(dpsi / (2 * np.pi)) ** 2
    det = A * A + B * B
    return np.column_stack([(A * bx + B * by) / det, (-B * bx + A * by) / det, dpsi])


def _excitation(twists: np.ndarray, length: float) -> dict[str, float]:
    q = np.sum((twists * np.array([1.0, 1.0, length])) ** 2, axis=0)
    total = float(q.sum())
    if total == 0:
        return {"forward": 0.0, "sideways": 0.0, "turning": 0.0}
    return {k: float(v / total) for k, v in zip(("forward", "sideways", "turning"), q, strict=True)}


# -- the scores ---------------------------------------------------------------------------


class _PoseScores:
    """With ground truth: r_h = Σ_w ‖Δφ_w − E_h Δν_w‖², from the sufficient statistics
    G = Σ Δν Δνᵀ (3, 3) and B = Σ Δφ Δνᵀ (n, 3): two small contractions for all
    hypotheses, whatever the length of the run."""

    def __init__(self, table: _Table, dphi: np.ndarray, dnu: np.ndarray):
        self.E, self.G = table.E, dnu.T @ dnu
        B = dphi.T @ dnu
        cost = np.sum(dphi**2) - 2 * np.einsum("hjk,jk->h", self.E, B)
        cost += np.einsum("hjk,kl,hjl->h", self.E, self.G, self.E)
        self.cost = np.maximum(cost, 0.0)  # round-off can make a perfect fit slightly negative
        self.scale = np.abs(table.rows).max()

    def equal_to(self, h: int) -> np.ndarray:
        """Hypotheses that predict exactly what h predicts, for every motion."""
        D = np.abs(self.E - self.E[h]).reshape(self.E.shape[0], -1)
        return D.max(axis=1) <= _SAME_ROW * self.scale

    def separation(self, h: int) -> np.ndarray:
        """RMS difference of every prediction from h's on this run, relative to h's."""
        D = self.E - self.E[h]
        signal = float(np.einsum("jk,kl,jl->", self.E[h], self.G, self.E[h]))
        diff = np.einsum("hjk,kl,hjl->h", D, self.G, D)
        return np.sqrt(diff / signal) if signal > 0 else np.zeros_like(diff)


class _ConsistencyScores:
    """Without ground truth: r_h = Σ_w ‖N_hᵀ Δφ_w‖², N_h the left null space of E_h: how
    far the wheel increments leave the motions the hypothesis allows."""

    def __init__(self, table: _Table, dphi: np.ndarray):
        n = table.robot.n_wheels
        self.S = dphi.T @ dphi
        self.total = float(np.trace(self.S))
        self.u, sv, _ = np.linalg.svd(table.E, full_matrices=True)  # u (H, n, n)
        singular = np.zeros((table.size, n))
        singular[:, : sv.shape[1]] = sv
        self.null = singular <= 10 * _SAME_ROW * np.abs(table.rows).max()
        cost = np.einsum("hic,ij,hjc,hc->h", self.u, self.S, self.u, self.null)
        self.cost = np.maximum(cost, 0.0)

    def _projector(self, h: int) -> np.ndarray:
        N = self.u[h][:, self.null[h]]
        return N @ N.T

    def equal_to(self, h: int) -> np.ndarray:
        """Hypotheses with the same compatibility relations as h: no log tells them apart."""
        P = np.einsum("hic,hjc,hc->hij", self.u, self.u, self.null)
        return np.abs(P - self._projector(h)).reshape(P.shape[0], -1).max(axis=1) <= 1e-9

    def separation(self, h: int) -> np.ndarray:
        """RMS of the part of the data h explains that the others do not, relative."""
        keep = np.eye(self.S.shape[0]) - self._projector(h)
        Sb = keep @ self.S @ keep
        diff = np.einsum("hic,ij,hjc,hc->h", self.u, Sb, self.u, self.null)
        return np.sqrt(np.maximum(diff, 0.0) / self.total)


def _choose(table: _Table, scores, total: float):
    """(best, its equivalents, alternatives not excluded, runner-up or None).

    The hypotheses the run cannot tell from the least-squares best one are its exact
    equivalents, those within the noise margin and those the motion does not separate;
    the simplest of them stands for them (the robot file itself, if it is among them).
    """
    cost, complexity = scores.cost, table.complexity
    m = int(np.argmin(cost))
    close = cost <= MARGIN**2 * cost[m] + 1e-12 * total  # + the round-off of the sums
    told = ~(scores.equal_to(m) | close | (scores.separation(m) < MIN_SEPARATION))
    cand = np.flatnonzero(~told)
    best = int(cand[np.lexsort((cost[cand], complexity[cand]))][0])
    same = scores.equal_to(best)
    eq = np.flatnonzero(same & (np.arange(table.size) != best))
    eq = eq[np.lexsort((eq, complexity[eq]))]
    alt = np.flatnonzero(~told & ~same)
    alt = alt[np.lexsort((cost[alt], complexity[alt]))]
    rest = np.flatnonzero(told)
    runner = int(rest[np.argmin(cost[rest])]) if rest.size else None
    return best, eq, alt, runner


# -- the check ------------------------------------------------------------------------------


def check_mounting(
    robot: RobotSpec, run: MeasuredRun, *, window: float = DEFAULT_WINDOW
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
    total = float(np.sum(dphi**2))
    if not total > 0:
        raise InputError(f"{run.source}: the wheels do not turn: nothing to check")
    table = _Table(robot)
    length = KinematicModel.of(robot).length_scale
    dnu = None if run.pose is None else _body_increments(run.pose, idx)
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


# -- words ----------------------------------------------------------------------------------


def _wheel(robot: RobotSpec, k: int) -> str:
    return f"{k + 1} ({robot.wheels[k].name})"


def _join(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _pattern(robot: RobotSpec, sign: int = 1) -> str | None:
    """'X' or 'O' for a four-corner Mecanum layout (top rollers seen from above), else None.

    The thesis robot (δ = 45°, −45°, −45°, 45°) is the usual X: δ_i has the sign of
    x_i·y_i at every corner (its ground-contact rollers, seen from above, form an O).
    """
    signs = set()
    for w in robot.wheels:
        if abs(math.cos(w.roller_angle)) < 1e-9 or w.heading != 0 or w.x == 0 or w.y == 0:
            return None
        signs.add(math.copysign(1.0, sign * w.roller_angle) * math.copysign(1.0, w.x * w.y))
    if signs == {1.0}:
        return "X"
    if signs == {-1.0}:
        return "O"
    return None


def _describe(h: Hypothesis, robot: RobotSpec) -> list[str]:
    out: list[str] = []
    n = len(h.channels)
    seen: set[int] = set()
    for start in range(n):
        if start in seen or h.channels[start] == start:
            continue
        cycle = [start]
        j = h.channels[start]
        while j != start:
            cycle.append(j)
            j = h.channels[j]
        seen.update(cycle)
        if len(cycle) == 2:
            a, b = cycle
            out.append(
                f"wheels {_wheel(robot, a)} and {_wheel(robot, b)} are swapped: exchange "
                "their motor (and encoder) cables or their entries in the robot file"
            )
        else:
            parts = [f"wheel {j + 1}'s channel carries wheel {h.channels[j] + 1}" for j in cycle]
            out.append(
                f"the channels of wheels {_join([str(j + 1) for j in cycle])} are rotated "
                f"({'; '.join(parts)}): reconnect them or reorder the robot file's wheels"
            )
    inv = [j for j, v in enumerate(h.inverted) if v]
    if inv:
        names = _join([_wheel(robot, j) for j in inv])
        if len(inv) == 1:
            out.append(
                f"wheel {names} turns the wrong way: invert its motor direction (the encoder "
                "with it) in the drive configuration"
            )
        else:
            out.append(
                f"wheels {names} turn the wrong way: invert their motor directions (the "
                "encoders with them) in the drive configuration"
            )
    mir = [k for k, v in enumerate(h.mirrored) if v]
    mattering = [k for k, w in enumerate(robot.wheels) if abs(math.cos(w.roller_angle)) > 1e-9]
    if mir and mir == mattering and len(mir) > 1:
        have, got = _pattern(robot), _pattern(robot, -1)
        if have and got:
            how = (
                f"in {got} instead of {have} (seen from above, the top rollers form an {got} "
                f"where the robot file's form an {have}; every roller angle has the opposite sign)"
            )
        else:
            how = "mirrored (every roller angle has the opposite sign of the robot file's)"
        out.append(
            f"the rollers are mounted {how}: exchange the wheels left and right on each "
            "axle so that every wheel has the other hand, or, if the robot file is wrong, "
            "negate every roller_angle_deg in it"
        )
    else:
        for k in mir:
            d = math.degrees(robot.wheels[k].roller_angle)
            out.append(
                f"wheel {_wheel(robot, k)} has rollers of the wrong hand (δ = {-d:g}° instead "
                f"of {d:g}°): mount a wheel of the other hand there, or, if the robot file "
                f"is wrong, set its roller_angle_deg to {-d:g}"
            )
    return out


def _kinds(hs, robot: RobotSpec) -> str:
    """The kinds of fault among hypotheses, in words."""
    found = []
    mattering = [k for k, w in enumerate(robot.wheels) if abs(math.cos(w.roller_angle)) > 1e-9]
    if any(h.channels != tuple(range(len(h.channels))) for h in hs):
        found.append("swapped wheels")
    if any(any(h.inverted) for h in hs):
        found.append("inverted motors")
    if any([k for k, v in enumerate(h.mirrored) if v] == mattering for h in hs if any(h.mirrored)):
        found.append("mirrored rollers (X versus O)")
    if any(any(h.mirrored) and [k for k, v in enumerate(h.mirrored) if v] != mattering for h in hs):
        found.append("wheels of the wrong hand")
    return _join(found) if found else "none"


def _said(h: Hypothesis, robot: RobotSpec) -> str:
    return "the robot file as it is" if h.is_identity else "; ".join(_describe(h, robot))


def _findings(
    report: MountingReport, table: _Table, best_h: int, eq, alt, scores, length: float
) -> list[str]:
    complexity = table.complexity
    G = getattr(scores, "G", None)
    robot, best = report.robot, report.best
    alts = [table[h] for h in alt[:400]]
    out: list[str] = []
    pct = lambda v: f"{100 * v:.3g} %"  # noqa: E731
    excited = ", ".join(f"{k} {pct(v)}" for k, v in report.excitation.items())
    truth = report.ground_truth
    basis = (
        "against the ground-truth pose"
        if truth
        else ("without ground truth, from the consistency of the wheels with each other only")
    )
    verdict = report.verdict
    hidden = [table[h] for h in eq[:200]]
    if verdict == "matches":
        out.append(
            "the mounting matches the robot file: wheel order, motor directions and roller "
            "hands agree with the motion"
        )
    elif verdict == "fault":
        out.extend(best.describe(robot))
        # Without ground truth, the common two-fault explanations are listed too (the
        # right-side motors not inverted fits as well as a swap of wheels 2 and 4).
        slack = 0 if truth else 1
        tied = [h for h in eq if complexity[h] // 10 <= complexity[best_h] // 10 + slack]
        if tied:
            others = [_said(table[h], robot) for h in tied[:4]]
            out.append(
                "the run cannot say which of these explanations it is: "
                + " | ".join([_said(best, robot), *others])
            )
    else:
        doubt = list(alts) + hidden
        lead = "no fault found" if best.is_identity else "most likely: " + _said(best, robot)
        out.append(f"{lead}; but this run cannot rule out {_kinds(doubt, robot)}")
    runner = report.runner_up
    detail = f"residual {pct(report.residual)} of the wheel motion ({basis}; motion: {excited})"
    if runner is not None and report.runner_up_residual is not None:
        detail += f"; next best explanation {pct(report.runner_up_residual)}"
    if verdict == "fault":
        detail += f"; the robot file as it is {pct(report.identity_residual)}"
    out.append(detail)
    if report.residual > POOR_FIT:
        out.append(
            f"even the best explanation leaves {pct(report.residual)} of the wheel motion "
            "unexplained: the run has slip, the robot file's geometry is wrong, or the ground "
            "truth is not the pose of G in the robot file's body frame"
        )
    if not truth and robot.n_wheels <= 3:
        out.append(
            f"a robot with {robot.n_wheels} wheels has no redundant wheel: without ground "
            "truth nothing can be checked; log a ground-truth pose (motion capture)"
        )
    if alts:
        shown = [_said(h, robot) for h in alts[:3]]
        more = f" (and {len(alt) - 3} more)" if len(alt) > 3 else ""
        out.append("explanations this run cannot tell apart: " + " | ".join(shown) + more)
        if G is not None:
            motions = _motions_needed(table.E, alt, best_h, length)
            out.append(
                f"the run does not excite enough motion to tell ({excited}); add "
                f"{_join(motions)} to the test run"
            )
    if not truth and hidden and robot.n_wheels > 3:
        out.append(
            f"without ground truth, {_kinds(hidden, robot)} can fit the wheels exactly as well "
            "and cannot be seen (e.g. "
            + " | ".join(_said(h, robot) for h in hidden[:2])
            + "); log a ground-truth pose (motion capture) to check them"
        )
    if truth and hidden:
        out.append(
            "explained exactly as well, for any motion (the robot's symmetry): "
            + " | ".join(_said(h, robot) for h in hidden[:3])
        )
    if report.wheel_scale is not None and verdict != "inconclusive":
        for j, g in enumerate(report.wheel_scale):
            if math.isfinite(g) and abs(g - 1) > SCALE_WARNING:
                out.append(
                    f"wheel {_wheel(robot, j)} turns {g:.3g} times what the robot file predicts "
                    "for the motion: check its radius, gear ratio or encoder resolution "
                    "(mecanum verify --calibrate)"
                )
    return out


def _motions_needed(E: np.ndarray, alt, best_h: int, length: float) -> list[str]:
    """The motions that separate the best hypothesis from the alternatives, in words.

    For each alternative, the twist direction (turning scaled by the robot's size) along
    which its predictions differ most from the best one's: the top eigenvector of
    Σ_j ΔE_jᵀ ΔE_j; its large components name the motion to add.
    """
    need: set[int] = set()
    for h in alt[:200]:
        D = (E[h] - E[best_h]) * np.array([1.0, 1.0, 1.0 / length])
        v = np.linalg.eigh(D.T @ D)[1][:, -1]
        need.update(int(k) for k in np.flatnonzero(np.abs(v) > 0.3 * np.abs(v).max()))
    return [("forward driving", "sideways driving", "turning")[k] for k in sorted(need)]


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
