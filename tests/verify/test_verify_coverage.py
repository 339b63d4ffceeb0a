"""Calibration you can trust: honest intervals, unexcited parameters, implausible results.

The coverage test of issue 14: on 200 seeded generated runs with the defects of real logs
(1024-count encoders at 50 Hz, tracker jitter at 170 Hz, a corrupt stretch, outliers) the
95 % intervals of the calibrated radii contain the truth 90–98 % of the time. It runs the
pipeline verify runs — diagnose (window from the data, screening), the screened windows,
the kinematic fit with the noise model — without the before/after comparisons (which do
not change σ), so that 400 intervals cost ~5 s.
"""

from __future__ import annotations

import numpy as np
import pytest

from mecanum.geometry import preset
from mecanum.verify.calibrate import _kinematic_fit, apply_parameters, calibrate
from mecanum.verify.compare import window_increments
from mecanum.verify.diagnostics import diagnose
from mecanum.verify.logs import realistic_log

NOMINAL = preset("competition")
TRUTH = {"radius_1": 0.0762 * 0.98, "radius_2": 0.0762 * 1.01}
TRUE = apply_parameters(NOMINAL, TRUTH)
RUNS = 200
#: The issue's band for the coverage of 95 % intervals. With 400 intervals the binomial
#: scatter of the observed coverage is ±1.1 % (1σ), so an honest estimator lands inside.
COVERAGE = (0.90, 0.98)


def _defects(seed: int) -> dict:
    rng = np.random.default_rng(1000 + seed)
    t0 = float(rng.uniform(2.0, 5.0))
    return {
        "corrupt": ((t0, t0 + 0.5, 0.1, -0.05),),
        "outliers": 1,
        "tracker_noise": (1e-3, 3e-3),
        "counts_per_rev": 1024.0,
    }


@pytest.mark.slow
def test_95_percent_intervals_cover_the_truth():
    z = []
    for seed in range(RUNS):
        run = realistic_log(TRUE, duration=8.0, seed=seed, **_defects(seed)).run()
        d, run = diagnose(NOMINAL, run)
        inc = window_increments(run, d.window_s, excluded=d.excluded_intervals_s)
        x, sigma, status, _ = _kinematic_fit(
            NOMINAL, inc, list(TRUTH), [], d.jitter, d.quantisation_rad
        )
        assert all(s == "identified" for s in status.values())
        z += [(x[i] - v) / sigma[p] for i, (p, v) in enumerate(TRUTH.items())]
    z = np.array(z)
    coverage = float(np.mean(np.abs(z) < 1.959964))
    assert COVERAGE[0] <= coverage <= COVERAGE[1], coverage
    assert abs(float(np.mean(z))) < 0.25  # no bias beyond a quarter σ


def test_strafe_efficiency_needs_strafing():
    # Forward and turning only (the figure-eight's sideways part removed by a forward
    # excitation): η is reported as not excited, not "identified 1.47 ± 0.12".
    run = realistic_log(TRUE, excitation="forward", duration=10.0, seed=1).run()
    d, run = diagnose(NOMINAL, run)
    cal = calibrate(NOMINAL, run, parameters=["radius", "strafe_efficiency"],
                    window=d.window_s, noise=(d.quantisation_rad, *d.jitter))  # fmt: skip
    assert cal.status["strafe_efficiency"] == "not excited"
    assert cal.sigma["strafe_efficiency"] is None


def test_window_is_chosen_from_the_data():
    quiet = (1e-5, 1e-5)  # a quiet tracker: only the encoders' quantisation matters
    coarse = realistic_log(TRUE, duration=24.0, counts_per_rev=64.0, seed=2,
                           tracker_noise=quiet).run()  # fmt: skip
    fine = realistic_log(TRUE, duration=24.0, counts_per_rev=65536.0, seed=2,
                         tracker_noise=quiet).run()  # fmt: skip
    w_coarse = diagnose(NOMINAL, coarse)[0].window_s
    w_fine = diagnose(NOMINAL, fine)[0].window_s
    assert w_fine == 0.25  # the floor
    assert w_coarse > w_fine  # 64 counts per revolution need longer windows
