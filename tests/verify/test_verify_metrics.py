"""ATE and RPE as the odometry benchmarks define them, against a second formulation.

evo (Grupp, github.com/MichaelGrupp/evo) is not a dependency; its definitions are
re-implemented here independently with 3×3 homogeneous SE(2) matrices — evo's own
representation, in 2-D — and an SVD (Umeyama) alignment, and mecanum's figures must equal
them on the same data: the relative error E_ij = (Q_i⁻¹Q_j)⁻¹(P_i⁻¹P_j) over pairs whose
ground-truth path first reaches Δ, and the aligned position RMSE.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.verify.compare import compare
from mecanum.verify.logs import realistic_log
from mecanum.verify.metrics import ate, path_distance, rpe

#: Two float64 formulations of the same sums: round-off only.
TOL = 1e-10


def _mat(p):
    c, s = math.cos(p[2]), math.sin(p[2])
    return np.array([[c, -s, p[0]], [s, c, p[1]], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def paths():
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 12.0, 601)
    truth = np.column_stack([np.cos(t / 3) * t / 4, np.sin(t / 2), 0.3 * t])
    est = truth + np.cumsum(rng.normal(0, 2e-3, truth.shape), axis=0)
    return t, est, truth


def test_rpe_per_metre_equals_the_matrix_definition(paths):
    t, est, truth = paths
    got = rpe(est, truth, t, delta=1.0, unit="m")
    dist = path_distance(truth)
    errors, angles = [], []
    for i in range(t.size):
        j = int(np.argmax(dist >= dist[i] + 1.0 - 1e-12))
        if dist[j] < dist[i] + 1.0 - 1e-12:
            continue
        E = np.linalg.inv(np.linalg.inv(_mat(truth[i])) @ _mat(truth[j])) @ (
            np.linalg.inv(_mat(est[i])) @ _mat(est[j])
        )
        errors.append(math.hypot(E[0, 2], E[1, 2]))
        angles.append(abs(math.atan2(E[1, 0], E[0, 0])))
    assert got["pairs"] == len(errors)
    assert got["translation_rmse_m"] == pytest.approx(
        math.sqrt(np.mean(np.square(errors))), rel=TOL
    )
    assert got["rotation_rmse_rad"] == pytest.approx(math.sqrt(np.mean(np.square(angles))), rel=TOL)


def test_ate_equals_umeyama_alignment(paths):
    _, est, truth = paths
    a, b = est[:, :2], truth[:, :2]
    ma, mb = a.mean(0), b.mean(0)
    U, _, Vt = np.linalg.svd((b - mb).T @ (a - ma))
    S = np.diag([1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ S @ Vt
    aligned = (a - ma) @ R.T + mb
    want = math.sqrt(np.mean(np.sum((aligned - b) ** 2, axis=1)))
    assert ate(est, truth) == pytest.approx(want, rel=TOL)


def test_drift_per_metre_comes_from_the_rpe_and_sees_a_return_to_start():
    # The mixed excitation goes forward and back, left and right, turns both ways: it ends
    # near its start, and the final error hides the drift the RPE sees.
    nominal = preset("competition")
    log = realistic_log(nominal, excitation="mixed", duration=24.0, counts_per_rev=None,
                        tracker_noise=(1e-5, 1e-5))  # fmt: skip
    from mecanum.verify.calibrate import apply_parameters

    wrong = apply_parameters(nominal, {"radius_1": 0.0762 * 1.03})  # the model 3 % off
    c = compare(wrong, log.run())
    per_m = c.metrics["rpe_per_metre"]
    assert c.drift_per_metre == pytest.approx(per_m["relative_rmse"], rel=1e-12)
    assert c.drift_per_metre > 0.003
    assert c.metrics["final_drift_per_metre"] == pytest.approx(
        c.final_position_error_m / c.path_length_m, rel=1e-12
    )
    assert c.metrics["final_drift_per_metre"] < 0.6 * c.drift_per_metre  # about half
