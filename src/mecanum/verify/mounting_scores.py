"""How well each mounting hypothesis explains a run, and which one the run singles out.

The run is cut into windows; the wheel angle increments Δφ are compared with each
hypothesis' prediction E_h Δν — against the ground-truth twist increments Δν when there
is a pose (:class:`_PoseScores`), by the consistency of the wheels with each other when
there is none (:class:`_ConsistencyScores`) — and :func:`_choose` picks the best one and
what the run cannot tell from it (``docs/mounting.md``).
"""

from __future__ import annotations

import numpy as np

from mecanum.verify.mounting_hypotheses import _SAME_ROW, _Table

__all__ = ["DEFAULT_WINDOW", "MARGIN", "MIN_SEPARATION", "MIN_WINDOWS"]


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


#: Default window [s] over which wheel and pose increments are taken: long enough for a
#: motion-capture pose's noise (~0.2 mm, ~2 mrad) to be small against the motion of a
#: robot at 0.1 m/s, short enough for the twist to stay nearly constant inside (test
#: segments last seconds).
DEFAULT_WINDOW = 0.1


#: At least this many windows are used (shorter windows for short runs).
MIN_WINDOWS = 20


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
