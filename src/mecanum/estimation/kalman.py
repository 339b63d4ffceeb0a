"""The Kalman form of the pose estimator: covariance carried with the odometry, late fixes replayed.

:class:`KalmanHistory` is what :class:`~mecanum.estimation.PoseEstimator` runs with
``process_std`` given (``docs/theory/estimation.md``, (E10)–(E12)): the pose of G and its
3 × 3 covariance P in the world frame are propagated through every odometry increment, a fix
valid at an earlier time updates the state there with the full gain P (P + R)⁻¹ — so that a
position fix also corrects the heading through the covariance the motion built up — and the
increments since are replayed, with the later fixes applied again. Plain floats throughout:
one call per control period.
"""

from __future__ import annotations

import bisect
import math

from mecanum.estimation._plain import Pose, exp_step

__all__ = ["KalmanHistory"]

Cov = tuple[float, float, float, float, float, float]  # P00, P01, P02, P11, P12, P22
_COMPACT = 512


def predict(p: Pose, P: Cov, inc: Pose, q: tuple[float, float], s: float = 1.0):
    """State and covariance after the fraction s of a body increment, (E10).

    The Jacobian of p ∘ exp(Δ) in p is [[1, 0, −Δy_W], [0, 1, Δx_W], [0, 0, 1]] (Δ_W the
    world-frame displacement); the process noise is isotropic in translation (q[0]) and
    q[1] in heading, both per unit fraction.
    """
    x, y, psi = p
    nx, ny, npsi = exp_step(x, y, psi, inc[0] * s, inc[1] * s, inc[2] * s)
    a, b = -(ny - y), nx - x
    p00, p01, p02, p11, p12, p22 = P
    qxy, qpsi = q[0] * s, q[1] * s
    return (nx, ny, npsi), (
        p00 + 2 * a * p02 + a * a * p22 + qxy,
        p01 + a * p12 + b * p02 + a * b * p22,
        p02 + a * p22,
        p11 + 2 * b * p12 + b * b * p22 + qxy,
        p12 + b * p22,
        p22 + qpsi,
    )


def correct(p: Pose, P: Cov, z: Pose, r: tuple[float, float, float], gate: float | None):
    """The update by a fix z with variances r, (E11); None when the gate rejects it.

    Innovation ν = z − p (heading wrapped), S = P + diag(r), K = P S⁻¹, p + K ν and
    P − P S⁻¹ P; rejected when νᵀ S⁻¹ ν > gate² (the Mahalanobis distance, (E12)).
    """
    p00, p01, p02, p11, p12, p22 = P
    s00, s01, s02, s11, s12, s22 = p00 + r[0], p01, p02, p11 + r[1], p12, p22 + r[2]
    # the inverse of the symmetric S by cofactors
    c00 = s11 * s22 - s12 * s12
    c01 = s02 * s12 - s01 * s22
    c02 = s01 * s12 - s02 * s11
    det = s00 * c00 + s01 * c01 + s02 * c02
    if not det > 0:
        return None
    c11 = s00 * s22 - s02 * s02
    c12 = s01 * s02 - s00 * s12
    c22 = s00 * s11 - s01 * s01
    i00, i01, i02, i11, i12, i22 = (c / det for c in (c00, c01, c02, c11, c12, c22))
    v0, v1 = z[0] - p[0], z[1] - p[1]
    v2 = math.remainder(z[2] - p[2], 2.0 * math.pi)
    w0 = i00 * v0 + i01 * v1 + i02 * v2  # S⁻¹ ν
    w1 = i01 * v0 + i11 * v1 + i12 * v2
    w2 = i02 * v0 + i12 * v1 + i22 * v2
    if gate is not None and v0 * w0 + v1 * w1 + v2 * w2 > gate * gate:
        return None
    new = (
        p[0] + p00 * w0 + p01 * w1 + p02 * w2,
        p[1] + p01 * w0 + p11 * w1 + p12 * w2,
        p[2] + p02 * w0 + p12 * w1 + p22 * w2,
    )
    # M = S⁻¹ P (columns of P through S⁻¹), P' = P − P M
    m = []
    for c in ((p00, p01, p02), (p01, p11, p12), (p02, p12, p22)):
        m.append((i00 * c[0] + i01 * c[1] + i02 * c[2],
                  i01 * c[0] + i11 * c[1] + i12 * c[2],
                  i02 * c[0] + i12 * c[1] + i22 * c[2]))  # fmt: skip
    # (P M)_ij = sum_k P_ik M_kj, M_kj = m[j][k]
    row = ((p00, p01, p02), (p01, p11, p12), (p02, p12, p22))

    def pm(i, j):
        return row[i][0] * m[j][0] + row[i][1] * m[j][1] + row[i][2] * m[j][2]

    cov = (p00 - pm(0, 0), p01 - pm(0, 1), p02 - pm(0, 2), p11 - pm(1, 1), p12 - pm(1, 2),
           p22 - pm(2, 2))  # fmt: skip
    return new, cov


class KalmanHistory:
    """States, covariances and increments of the last ``history`` seconds, and the fixes.

    Parameters
    ----------
    pose : 3 floats
        The start pose.
    std0 : 3 floats
        Its σ (x [m], y [m], ψ [rad]).
    history : float
        How long samples are kept [s].
    """

    def __init__(self, pose: Pose, std0, history: float) -> None:
        self.history = history
        self.times: list[float] = []
        self.poses: list[Pose] = []
        self.covs: list[Cov] = []
        self.incs: list[Pose] = []
        self.noise: list[tuple[float, float]] = []
        self.start = 0
        self.fixes: list[tuple[float, Pose, tuple[float, float, float]]] = []
        self.pose = pose
        self.cov: Cov = (std0[0] ** 2, 0.0, 0.0, std0[1] ** 2, 0.0, std0[2] ** 2)

    def advance(self, t: float, inc: Pose, q: tuple[float, float]) -> Pose:
        """One odometry increment to time t with process noise q; the new state."""
        if self.times:
            self.pose, self.cov = predict(self.pose, self.cov, inc, q)
        times = self.times
        times.append(t)
        self.poses.append(self.pose)
        self.covs.append(self.cov)
        self.incs.append(inc)
        self.noise.append(q)
        start = self.start
        while t - times[start] >= self.history:
            start += 1
        if start >= _COMPACT:
            for seq in (self.times, self.poses, self.covs, self.incs, self.noise):
                del seq[:start]
            start = 0
        self.start = start
        fixes = self.fixes
        while fixes and fixes[0][0] < times[start]:
            fixes.pop(0)
        return self.pose

    def sample(self, t: float) -> Pose | None:
        """The state at t (along the increment around it), clamped to the history."""
        times, start = self.times, self.start
        if not times:
            return None
        if t <= times[start]:
            return self.poses[start]
        if t >= times[-1]:
            return self.poses[-1]
        k = bisect.bisect_right(times, t, start) - 1
        s = (t - times[k]) / (times[k + 1] - times[k])
        return predict(self.poses[k], self.covs[k], self.incs[k + 1], (0.0, 0.0), s)[0]

    def add(
        self,
        t: float,
        z: Pose,
        r: tuple[float, float, float],
        gate: float | None,
        *,
        reinit: bool = False,
    ) -> bool:
        """Fuse the fix z valid at t; replay what came after. Whether it was used.

        ``reinit``: first widen the covariance at t to the innovation itself (the estimate
        is taken to be wrong: after the gate rejected several fixes in a row).
        """
        times, start = self.times, self.start
        t = min(max(t, times[start]), times[-1])
        k = bisect.bisect_right(times, t, start) - 1
        if times[k] == t:
            s, p, P = 0.0, self.poses[k], self.covs[k]
        else:
            s = (t - times[k]) / (times[k + 1] - times[k])
            p, P = predict(self.poses[k], self.covs[k], self.incs[k + 1], self.noise[k + 1], s)
        # the fixes already applied after t are applied again in the replay
        later = [f for f in self.fixes if f[0] > t]
        if reinit:
            dz = (z[0] - p[0], z[1] - p[1], math.remainder(z[2] - p[2], 2.0 * math.pi))
            P = (max(P[0], dz[0] ** 2), 0.0, 0.0, max(P[3], dz[1] ** 2), 0.0,
                 max(P[5], dz[2] ** 2))  # fmt: skip
        done = correct(p, P, z, r, gate)
        if done is None:
            return False
        self.fixes = [f for f in self.fixes if f[0] <= t] + [(t, z, r)] + later
        p, P = done
        self._replay(k, s, p, P, later)
        return True

    def _replay(self, k: int, s: float, p: Pose, P: Cov, later) -> None:
        times = self.times
        j = 0

        def apply(p, P, upto):
            nonlocal j
            while j < len(later) and later[j][0] <= upto:
                done = correct(p, P, later[j][1], later[j][2], None)
                if done is not None:
                    p, P = done
                j += 1
            return p, P

        if s > 0.0:  # finish the increment the fix fell into
            p, P = predict(p, P, self.incs[k + 1], self.noise[k + 1], 1.0 - s)
            k += 1
            p, P = apply(p, P, times[k])
        self.poses[k], self.covs[k] = p, P
        for i in range(k + 1, len(times)):
            p, P = predict(p, P, self.incs[i], self.noise[i])
            p, P = apply(p, P, times[i])
            self.poses[i], self.covs[i] = p, P
        self.pose, self.cov = p, P
