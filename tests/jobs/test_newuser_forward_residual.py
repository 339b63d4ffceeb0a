"""Issue 17, item 1: forward rates that are no rigid motion say so, with the residual."""

from __future__ import annotations

import json

import numpy as np

from cli_support import run
from mecanum.geometry import preset
from mecanum.io import read_timeseries_csv
from mecanum.jobs import ForwardJob

#: The thesis robot's compatibility relation φ̇1 + φ̇2 − φ̇3 − φ̇4 = 0 is broken by 2 rad/s by
#: (1, 1, 1, −1); its least-squares fit moves each rate by 2/4 = 0.5 rad/s (the residual is the
#: projection onto the relation (1, 1, −1, −1)/2), so ‖r‖ = 1 rad/s and ‖φ̇‖ = 2 rad/s.
RESIDUAL_NORM = 1.0
RELATIVE = 0.5
#: Round-off of a 4 × 3 least-squares solve on rates of order 1.
ROUND_OFF = 1e-12


def test_inconsistent_rates_warn_and_record_the_residual(capsys, tmp_path):
    out = tmp_path / "f.csv"
    code, stdout, err = run(
        capsys,
        "forward",
        "--rates",
        "1",
        "1",
        "1",
        "-1",
        "--t-end",
        "1",
        "--dt",
        "0.5",
        "--out",
        str(out),
    )
    assert code == 0
    assert stdout.startswith(f"wrote {out}")
    (line,) = err.splitlines()
    assert line.startswith("mecanum: warning: --rates of wheels 1 2 3 4 are no rigid motion")
    assert "relative residual 0.5" in line and "least-squares" in line and "(K7)" in line
    cols = read_timeseries_csv(out)
    np.testing.assert_allclose(cols["residual_rad_s"], RESIDUAL_NORM, atol=ROUND_OFF)
    # What was solved: the fitted rates, independently J_B J_B⁺ φ̇ by numpy's lstsq.
    from mecanum.kinematics import wheel_jacobian

    J = wheel_jacobian(preset("thesis"))
    nu = np.linalg.lstsq(J, [1.0, 1.0, 1.0, -1.0], rcond=None)[0]
    np.testing.assert_allclose(cols["phidot3_rad_s"], (J @ nu)[2], atol=ROUND_OFF)
    record = json.loads((tmp_path / "f.csv.json").read_text())["residual"]
    assert record["solved"].startswith("least squares")
    assert abs(record["relative"] - RELATIVE) < ROUND_OFF
    assert abs(record["max_rad_s"] - RESIDUAL_NORM) < ROUND_OFF


def test_consistent_over_determined_rates_have_no_warning():
    job = ForwardJob(robot=preset("thesis"), rates=("1", "2*t", "2*t", "1"), t_end=1.0, dt=0.5)
    # 1 + 2t − 2t − 1 = 0: a rigid motion, residual round-off only.
    result = job.run()
    assert result.warnings == ()
    assert result.sidecar["residual"]["relative"] < ROUND_OFF
    assert float(np.max(result.columns["residual_rad_s"])) < ROUND_OFF


def test_three_known_wheels_keep_their_columns():
    result = ForwardJob(robot=preset("thesis"), rates=("1", "1", "1"), t_end=1.0, dt=0.5).run()
    assert "residual_rad_s" not in result.columns and "residual" not in result.sidecar
