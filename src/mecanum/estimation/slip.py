"""Which wheel slips, when and how much: :class:`SlipDetector` on the parity of the wheel angles."""

from __future__ import annotations

import bisect
import math
from typing import NamedTuple

import numpy as np

from mecanum.errors import DomainError, InputError
from mecanum.estimation._plain import gyro_float, wheel_tuple
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel

__all__ = ["SlipDetector", "SlipResult"]

#: Two wheels whose slip signatures in the parity space are this close to (anti)parallel
#: cannot be told apart by the residual alone (|cos| above it).
_COLLINEAR = 0.999
#: The share of the residual one wheel must explain to be named alone.
_EXPLAINED = 0.8
#: Margin between the per-window false-alarm probability and the target rate: overlapping
#: windows are correlated, and the tails of quantisation and gyro noise are not exactly
#: Gaussian; the factor keeps the measured rate below the target (``docs/theory/estimation.md``).
_MARGIN = 0.1


class SlipResult(NamedTuple):
    """What :meth:`SlipDetector.update` found at one time.

    Attributes
    ----------
    t : float
        Time [s].
    detected : bool
        The windowed residual exceeds the threshold: some wheel does not roll.
    wheels : tuple of int
        1-based wheels named as slipping (one wheel when isolated, else empty).
    candidates : tuple of int
        1-based wheels the residual is consistent with (all wheels a residual of one
        relation cannot tell apart); empty when nothing is detected.
    statistic : float
        The χ² statistic of the windowed, noise-weighted parity vector [1].
    threshold : float
        Its detection threshold [1].
    slip_rate : float
        Excess rate [rad/s] of the named wheel over its rolling rate (positive: turning
        faster, in its own positive sense, than the ground under it); 0 when none.
    slip_ratio : float
        slip_rate over the wheel's rolling rate [1] (NaN when that is below 1e-6 rad/s).
    onset : float or None
        When the current episode was first detected [s]; None outside an episode.
    n_wheels : int
    """

    t: float
    detected: bool
    wheels: tuple[int, ...]
    candidates: tuple[int, ...]
    statistic: float
    threshold: float
    slip_rate: float
    slip_ratio: float
    onset: float | None
    n_wheels: int

    @property
    def isolated(self) -> bool:
        """Whether exactly one wheel is named."""
        return len(self.wheels) == 1

    @property
    def known(self) -> tuple[int, ...]:
        """0-based wheels that roll (all but the named ones): the odometry's known set."""
        out = {w - 1 for w in self.wheels}
        return tuple(i for i in range(self.n_wheels) if i not in out)


class SlipDetector:
    """Per-wheel slip from the compatibility residual of the wheel angles and a gyro.

    Parameters
    ----------
    robot : RobotSpec
    wheel_angles : array_like, shape (n,)
        Encoder angles φ_i [rad] at the start.
    gyro_angle : float, optional
        A gyro's yaw angle [rad]: the estimator's heading motion, one more measurement of
        the motion. Given here, it is required at every update.
    window : float, default 0.04
        Length of the window the angle changes are taken over [s], > 0.
    angle_std : float, optional
        σ of one encoder reading [rad]; default 2π / counts_per_rev / √12 (the
        quantisation of a counter) or, without counts, 1e-3 rad.
    counts_per_rev : float, optional
        Encoder counts per wheel revolution (for ``angle_std``).
    gyro_std : float, default 1e-3
        σ of one gyro reading [rad].
    false_alarms_per_minute : float, default 0.1
        Designed rate of alarms on slip-free driving, > 0.

    Notes
    -----
    Rigid rolling makes the angle changes over any window a = φ(t) − φ(t − W) and the
    gyro's change g satisfy ``[a; g] = H Δν`` for the body displacement Δν, with
    H = [J_B; (0, 0, 1)] — whatever the twist did inside the window. The rows of an
    orthonormal basis N of the left null space of the noise-weighted H (the parity space,
    dimension n + 1 − 3 with a gyro) give the parity vector p = N W [a; g], zero without
    slip and N(0, 2 I) with reading noise; ``statistic`` = ‖p‖² / 2 is χ² and is compared
    with the threshold for the designed false-alarm rate ((E6)–(E8) of
    ``docs/theory/estimation.md``). A wheel slipping by f [rad] adds f times its column
    s_i of N W; the wheel that explains p best is named, and its slip f = s_iᵀ p / ‖s_i‖².
    Wheels whose columns are parallel (on the usual four-wheel robot the diagonal pairs,
    with a gyro) give the same residual; between them the one is named whose hypothesis
    keeps the motion from the other wheels smooth across the onset (a slipping wheel's
    rate jumps, the ground motion does not). Without a gyro the four-wheel robot has one
    relation: slip is detected, but no wheel can be named (``candidates`` lists all).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> det = SlipDetector(preset("competition"), [0.0] * 4, 0.0, counts_per_rev=504)
    >>> phi = [0.0] * 4
    >>> for k in range(1, 61):      # 1 m/s ahead; from 0.2 s on wheel 2 spins 30 % fast
    ...     t = 0.005 * k
    ...     rates = [1 / 0.0762 * (1.3 if i == 1 and t > 0.2 else 1.0) for i in range(4)]
    ...     phi = [p + r * 0.005 for p, r in zip(phi, rates)]
    ...     result = det.update(t, phi, 0.0)
    >>> result.detected, result.wheels, round(result.slip_ratio, 2), round(result.onset, 3)
    (True, (2,), 0.3, 0.215)
    """

    def __init__(
        self,
        robot: RobotSpec,
        wheel_angles,
        gyro_angle=None,
        *,
        window: float = 0.04,
        angle_std: float | None = None,
        counts_per_rev: float | None = None,
        gyro_std: float = 1e-3,
        false_alarms_per_minute: float = 0.1,
    ) -> None:
        if not isinstance(robot, RobotSpec):
            raise InputError(f"robot must be a RobotSpec, got {type(robot).__name__}")
        self.robot = robot
        self.model = KinematicModel.of(robot)
        self.n_wheels = n = robot.n_wheels
        for name, value in (("window", window), ("gyro_std", gyro_std),
                            ("false_alarms_per_minute", false_alarms_per_minute)):  # fmt: skip
            if not (math.isfinite(value) and value > 0):
                raise DomainError(f"{name} must be > 0, got {value!r}")
        if counts_per_rev is not None and not (
            math.isfinite(counts_per_rev) and counts_per_rev > 0
        ):
            raise DomainError(f"counts_per_rev must be > 0, got {counts_per_rev!r}")
        if angle_std is None:
            angle_std = (
                1e-3 if counts_per_rev is None else 2 * math.pi / counts_per_rev / math.sqrt(12)
            )
        if not (math.isfinite(angle_std) and angle_std > 0):
            raise DomainError(f"angle_std must be > 0 rad, got {angle_std!r}")
        self.window = float(window)
        self.angle_std = float(angle_std)
        self.gyro_std = float(gyro_std)
        self.false_alarms_per_minute = float(false_alarms_per_minute)
        self._with_gyro = gyro_angle is not None
        H = self.model.jacobian
        sig = [self.angle_std] * n
        if self._with_gyro:
            H = np.vstack([H, [0.0, 0.0, 1.0]])
            sig.append(self.gyro_std)
        A = H / np.asarray(sig)[:, None]
        u, s, _ = np.linalg.svd(A, full_matrices=True)
        rank = int(np.sum(s > s[0] * 1e-10))
        N = u[:, rank:].T  # (m, rows), orthonormal
        NW = N / np.asarray(sig)[None, :]
        self.dof = N.shape[0]
        self._nw = tuple(tuple(float(v) for v in row) for row in NW)
        sigs = NW[:, :n]  # wheel signatures, one column per wheel
        norms = np.linalg.norm(sigs, axis=0)
        self._sig = tuple(tuple(float(v) for v in sigs[:, i]) for i in range(n))
        self._sig_norm2 = tuple(float(v * v) for v in norms)
        # unit signatures (zero for a wheel the parity space does not see)
        self._unit = tuple(
            tuple(float(v) / float(norms[i]) if norms[i] > 0 else 0.0 for v in sigs[:, i])
            for i in range(n)
        )
        groups = []
        for i in range(n):
            g = []
            for j in range(n):
                if norms[i] > 0 and norms[j] > 0:
                    c = abs(float(sigs[:, i] @ sigs[:, j])) / (norms[i] * norms[j])
                    if c > _COLLINEAR:
                        g.append(j)
            groups.append(tuple(g))
        self._groups = tuple(groups)
        self.threshold = self._threshold()
        self.reset(wheel_angles, gyro_angle)

    def _threshold(self) -> float:
        if self.dof == 0:
            return math.inf
        from scipy.special import chdtri

        per_window = self.false_alarms_per_minute / 60.0 * self.window * _MARGIN
        return float(chdtri(self.dof, per_window))

    def reset(self, wheel_angles, gyro_angle=None) -> None:
        """Forget the history; start again from these angles."""
        phi = wheel_tuple("wheel_angles", wheel_angles, self.n_wheels)
        gyro = gyro_float("gyro_angle", gyro_angle)
        if (gyro is None) == self._with_gyro:
            raise InputError(
                "gyro_angle: the detector was built with a gyro; give its angle"
                if self._with_gyro
                else "gyro_angle: the detector was built without a gyro"
            )
        self._times: list[float] = []
        self._rows: list[tuple[float, ...]] = []
        self._first = (*phi, gyro) if self._with_gyro else phi
        self._w0 = 0
        self._onset: float | None = None
        self._named: int | None = None
        self._margin = 0.0
        #: Episodes detected since construction or reset, as (onset [s], end [s] or None).
        self.episodes: list[list] = []

    def update(self, t: float, wheel_angles, gyro_angle=None) -> SlipResult:
        """Take the angles at time t [s]; return what slips now.

        Parameters
        ----------
        t : float
            Time [s], increasing.
        wheel_angles : array_like, shape (n,)
            Encoder angles φ_i [rad].
        gyro_angle : float, optional
            Required when the detector was built with a gyro.
        """
        t = float(t)
        if not math.isfinite(t):
            raise DomainError(f"t must be finite, got {t}")
        if self._times and not t > self._times[-1]:
            raise DomainError(f"t must increase: t = {t!r} s after {self._times[-1]!r} s")
        phi = wheel_tuple("wheel_angles", wheel_angles, self.n_wheels)
        gyro = gyro_float("gyro_angle", gyro_angle)
        if (gyro is None) == self._with_gyro:
            raise InputError(
                "gyro_angle: the detector was built with a gyro; give its angle at every update"
                if self._with_gyro
                else "gyro_angle given, but the detector was built without a gyro"
            )
        return self._update(t, phi, gyro)

    def statistics(self, t, wheel_angles, gyro_angle=None) -> np.ndarray:
        """The detection statistic along a whole log at once, shape (N − 1,).

        What :attr:`SlipResult.statistic` would be at samples 1..N − 1 of a detector built
        with sample 0 and updated with the others (batch equals loop); compare with
        :attr:`threshold`. The detector's own state is not used or changed.

        Parameters
        ----------
        t : array_like, shape (N,)
            Times [s], strictly increasing.
        wheel_angles : array_like, shape (N, n)
            Encoder angles [rad].
        gyro_angle : array_like, shape (N,), optional
            Gyro angles [rad]; required when the detector was built with a gyro.
        """
        tt = np.asarray(t, dtype=float)
        phi = np.asarray(wheel_angles, dtype=float)
        if tt.ndim != 1 or tt.size < 2 or phi.shape != (tt.size, self.n_wheels):
            raise InputError(
                f"statistics needs t (N,) and wheel_angles (N, {self.n_wheels}) with N >= 2, "
                f"got {tt.shape} and {phi.shape}"
            )
        if not np.all(np.diff(tt) > 0):
            raise DomainError("statistics: t must increase strictly")
        if (gyro_angle is None) == self._with_gyro:
            raise InputError(
                "statistics: the detector was built with a gyro; give gyro_angle"
                if self._with_gyro
                else "statistics: the detector was built without a gyro"
            )
        rows = phi if gyro_angle is None else np.column_stack([phi, np.asarray(gyro_angle, float)])
        # The loop's history: row 0 stands one window before the first update.
        stamps = np.concatenate([[tt[1] - self.window], tt[1:]])
        hist = rows
        w0 = np.searchsorted(stamps, tt[1:] - self.window, side="right") - 1
        z = hist[1:] - hist[np.maximum(w0, 0)]
        p = z @ np.asarray(self._nw).T
        return 0.5 * np.sum(p * p, axis=-1)

    def _update(self, t: float, phi: tuple[float, ...], gyro: float | None) -> SlipResult:
        row = (*phi, gyro) if self._with_gyro else phi
        times, rows = self._times, self._rows
        if not times:
            times.append(t - self.window)  # the start angles stand at one window before
            rows.append(self._first)
        times.append(t)
        rows.append(row)
        w0 = self._w0
        limit = t - self.window
        while times[w0 + 1] <= limit:
            w0 += 1
        if w0 > 512:  # keep two windows before the window's start (to name a wheel)
            keep = times[w0] - 2.5 * self.window
            drop = bisect.bisect_left(times, keep, 0, w0) - 1
            if drop > 0:
                del times[:drop], rows[:drop]
                w0 -= drop
        self._w0 = w0
        base = rows[w0]
        z = list(map(float.__sub__, row, base))
        p = [sum(map(float.__mul__, r, z)) for r in self._nw]
        stat = 0.5 * sum(map(float.__mul__, p, p))
        n = self.n_wheels
        if stat <= self.threshold:
            if self._onset is not None:
                self.episodes[-1][1] = t
            self._onset = self._named = None
            return SlipResult(t, False, (), (), stat, self.threshold, 0.0, 0.0, None, n)
        if self._onset is None:
            self._onset = t
            self._margin = 0.0
            self.episodes.append([t, None])
        # The wheel that explains the parity vector best, and those it cannot be told from.
        best, energy = 0, -1.0
        for i, u in enumerate(self._unit):
            e = sum(map(float.__mul__, u, p)) ** 2
            if e > energy:
                best, energy = i, e
        group = self._groups[best]
        share = energy / (2.0 * stat)
        wheel = None
        if share >= _EXPLAINED:
            if len(group) == 1:
                wheel = best
            elif len(group) > 2:
                wheel = None  # one relation for many wheels: not named (E9 is for pairs)
            elif t - self._onset <= self.window:
                choice, margin = self._smoothest(group, t, w0)
                if choice is not None and margin >= self._margin:
                    self._named, self._margin = choice, margin
                wheel = self._named
            else:
                wheel = self._named
        rate = ratio = 0.0
        if wheel is not None:
            s = self._sig[wheel]
            f = sum(map(float.__mul__, s, p)) / self._sig_norm2[wheel]
            span = t - times[w0]
            rate = f / span
            rolling = (z[wheel] - f) / span
            ratio = rate / rolling if abs(rolling) > 1e-6 else math.nan
        named = () if wheel is None else (wheel + 1,)
        cand = tuple(i + 1 for i in group) if share >= _EXPLAINED else tuple(range(1, n + 1))
        return SlipResult(t, True, named, cand, stat, self.threshold, rate, ratio, self._onset, n)

    def _smoothest(self, group, t: float, w0: int) -> tuple[int | None, float]:
        """Of wheels with parallel signatures, the one whose own reading has the kink.

        The ground motion is smooth, so a rolling wheel's angle follows a smooth curve;
        a wheel that starts to slip turns faster or slower from the onset on. For each
        candidate, a quadratic in time is fitted to its angles over the history before
        the current window and extrapolated over the window; the candidate whose readings
        leave the extrapolation most is named, with the ratio of its departure to the
        runner-up's as the margin (``docs/theory/estimation.md``, (E9)).
        """
        times, rows = self._times, self._rows
        k0 = bisect.bisect_left(times, times[w0] - 4.0 * self.window)
        if w0 - k0 < 4:
            return None, 0.0
        tt = np.asarray(times[k0:], dtype=float) - t
        angles = np.asarray([r[: self.n_wheels] for r in rows[k0:]], dtype=float)
        before = w0 - k0 + 1
        departures = []
        for c in group:
            coef = np.polyfit(tt[:before], angles[:before, c], 2)
            miss = angles[before:, c] - np.polyval(coef, tt[before:])
            departures.append((float(np.sum(miss * miss)), c))
        departures.sort(reverse=True)
        if departures[1][0] == 0:
            return departures[0][1], math.inf
        return departures[0][1], departures[0][0] / departures[1][0]
