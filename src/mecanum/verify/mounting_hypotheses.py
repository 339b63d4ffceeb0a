"""The hypotheses of the mounting check: every wheel permutation, channel sign and roller hand.

All hypotheses of a robot as arrays over hypotheses h (identity first): the wheel on
each channel, the mirrored wheel positions, the inverted channels, the Jacobian rows
E_h each predicts with, and the order of preference among equally good ones.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np

from mecanum.geometry import RobotSpec
from mecanum.kinematics import wheel_jacobian
from mecanum.verify.mounting_report import Hypothesis

#: Two Jacobian rows that agree to this fraction of the largest entry are the same row
#: (round-off of wheel_jacobian): the hypotheses they distinguish are equivalent.
_SAME_ROW = 1e-9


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
