"""A job built in Python, without the command line, gives what the command writes.

Each case runs a command through :func:`mecanum.cli.main` and the same analysis as a job;
the job's columns must equal the CSV's bit for bit (the CSV holds ``repr`` of every float,
which reads back exactly) and its sidecar the command's, but for the command line and the
creation time.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mecanum.cli import main
from mecanum.geometry import preset
from mecanum.io.results import read_timeseries_csv
from mecanum.io.trailer_file import load_trailer
from mecanum.jobs import (
    AllocateJob,
    ForwardJob,
    InverseJob,
    RollerStudyJob,
    SimulateJob,
    TowingJob,
    TrailerJob,
    write_result,
)

DATA = Path(__file__).parents[1] / "data"
#: Sidecar fields a job does not know: the command line, and when the files were written.
NOT_THE_JOBS = {"command", "created_utc"}


def _trailer(name: str):
    return load_trailer(DATA / name)


FREE = str(DATA / "trailer_conventional_free.toml")
MASSIVE = str(DATA / "trailer_conventional_fixed_massive.toml")

#: (id, command line without --out, the same analysis as a job).
CASES = [
    (
        "forward",
        "forward --rates 0 sin(t) cos(t) --known 1 2 3 --x0 -0.5 --t-end 2 --dt 0.1",
        lambda: ForwardJob(
            robot=preset("thesis"),
            robot_source="thesis",
            rates=("0", "sin(t)", "cos(t)"),
            known=(1, 2, 3),
            x0=-0.5,
            t_end=2.0,
            dt=0.1,
        ),
    ),
    (
        "inverse-rk4",
        "inverse --x cos(2*t) --y sin(t) --t-end 2 --dt 0.1 --method rk4 --step 0.01",
        lambda: InverseJob(
            robot=preset("thesis"),
            robot_source="thesis",
            x="cos(2*t)",
            y="sin(t)",
            t_end=2.0,
            dt=0.1,
            method="rk4",
            step=0.01,
        ),
    ),
    (
        "simulate",
        "simulate --voltages 3 -1 2*sin(t) 1 --mu 0.5 --t-end 2 --dt 0.1",
        lambda: SimulateJob(
            robot=preset("thesis"),
            robot_source="thesis",
            voltages=("3", "-1", "2*sin(t)", "1"),
            mu=0.5,
            t_end=2.0,
            dt=0.1,
        ),
    ),
    (
        "allocate",
        "allocate --x cos(2*t) --y sin(t) --t-end 6.283185307179586 --dt 0.05 --scale-to-limits",
        lambda: AllocateJob(
            robot=preset("thesis"),
            robot_source="thesis",
            x="cos(2*t)",
            y="sin(t)",
            t_end=6.283185307179586,
            dt=0.05,
            scale_to_limits=True,
        ),
    ),
    (
        "trailer",
        f"trailer --trailer {FREE} --rates 0.5*t 0.5*t 0.5*t 0.05*t --known 1 2 3 5 "
        "--beta0 0.4 --theta0 0.1 --t-end 2 --dt 0.1",
        lambda: TrailerJob(
            robot=preset("thesis"),
            robot_source="thesis",
            trailer=_trailer("trailer_conventional_free.toml"),
            trailer_source=FREE,
            rates=("0.5*t", "0.5*t", "0.5*t", "0.05*t"),
            known=(1, 2, 3, 5),
            beta0=0.4,
            theta0=0.1,
            t_end=2.0,
            dt=0.1,
        ),
    ),
    (
        "towing",
        f"trailer --trailer {MASSIVE} --dynamics --torques 1e-4 1e-4 1e-4 1e-4 "
        "--bearing-friction 1e-5 --theta0 0.5 --t-end 1 --dt 0.1",
        lambda: TowingJob(
            robot=preset("thesis"),
            robot_source="thesis",
            trailer=_trailer("trailer_conventional_fixed_massive.toml"),
            trailer_source=MASSIVE,
            torques=("1e-4",) * 4,
            bearing_friction=1e-5,
            theta0=0.5,
            t_end=1.0,
            dt=0.1,
        ),
    ),
    (
        "roller-study",
        "roller-study --deltas-deg 30 45 60",
        lambda: RollerStudyJob(
            robot=preset("thesis"), robot_source="thesis", deltas_deg=(30.0, 45.0, 60.0)
        ),
    ),
]


def _command(line: str, out: Path, capsys) -> tuple[dict, dict]:
    code = main([*line.split(), "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    capsys.readouterr()
    sidecar = json.loads(out.with_name(out.name + ".json").read_text(encoding="utf-8"))
    return read_timeseries_csv(out), sidecar


@pytest.mark.slow
@pytest.mark.parametrize(("line", "build"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_job_gives_the_commands_columns_and_sidecar(tmp_path, capsys, line, build):
    columns, sidecar = _command(line, tmp_path / "cli.csv", capsys)
    result = build().run()
    assert list(result.columns) == list(columns)
    for name, values in columns.items():
        # Bit for bit: the CSV holds repr of each float; flags (slip, feasible) as 0/1.
        assert np.array_equal(np.asarray(result.columns[name], dtype=float), values), name
    written = tmp_path / "job.csv"
    write_result(result, written, command=["job"])
    again = json.loads(written.with_name(written.name + ".json").read_text(encoding="utf-8"))
    assert again["command"] == ["job"]
    for key in NOT_THE_JOBS | {"csv"}:
        sidecar.pop(key), again.pop(key)
    assert again == sidecar
    assert written.read_bytes() == (tmp_path / "cli.csv").read_bytes()


def test_the_sidecar_of_a_job_starts_where_the_commands_does(thesis):
    result = ForwardJob(robot=thesis, rates=("1", "1", "1"), t_end=1.0, dt=0.5).run()
    assert list(result.sidecar)[:3] == ["subcommand", "robot_source", "robot"]
    assert result.sidecar["subcommand"] == "forward"
    assert result.rows == 3
