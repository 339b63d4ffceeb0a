"""``mecanum.animation`` and ``mecanum animate``: scenes, GIF and MP4 export.

Independent facts: the files are read back by other decoders (Pillow for the GIF, the
ffmpeg of imageio-ffmpeg for the MP4) and their frame count is what was asked for
(fps × duration); the robot moves, so the first and last frames differ; the rod of a
towed trailer keeps its length l between the robot hitch and the trailer joint (the
constraint the trailer model integrates, ``docs/theory/trailers.md`` (T1)); the frame
shown at video time τ is the last sample at or before it.
"""

from __future__ import annotations

import io

import numpy as np
import pytest

from cli_support import run as _run
from mecanum.animation import frame_indices, frame_rows, load_scene, scene_from_columns
from mecanum.cli import main
from mecanum.geometry import preset
from mecanum.io.results import read_timeseries_csv, write_timeseries_csv

#: The rod length is held by the integrator to its rtol 1e-12 relative on lengths ~0.3 m;
#: 1e-9 m leaves room for the CSV's repr round trip (exact) and the cos/sin of θ.
ROD = 1e-9
#: Mean absolute difference of two frames' pixels (0–255) above which they differ visibly:
#: the robot moves by many pixels; codec noise between equal frames is below 1.
DIFFERENT = 1.0


@pytest.fixture(scope="module")
def run_csv(tmp_path_factory):
    """A forward run of the thesis robot: 2 s, turning while it drives (pose changes)."""
    d = tmp_path_factory.mktemp("anim")
    out = d / "run.csv"
    code = main(
        [
            "forward",
            "--rates",
            "20",
            "30",
            "10",
            "--t-end",
            "2",
            "--dt",
            "0.01",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    return out


@pytest.fixture(scope="module")
def trailer_csv(tmp_path_factory):
    """A towed run (scenario 1, free joint) through ``mecanum trailer``."""
    from pathlib import Path

    d = tmp_path_factory.mktemp("trailer")
    out = d / "tow.csv"
    data = Path(__file__).parents[1] / "data"
    toml = next(iter(sorted(data.glob("*trailer*.toml"))))
    code = main(
        ["trailer", "--trailer", str(toml), "--rates", "20", "20", "20", "--known", "1", "2",
         "3", "--t-end", "2", "--dt", "0.01", "--theta0", "0.3", "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    return out


def test_frame_rows_keep_first_and_last_and_bound_the_count():
    for n, m in ((10, 10), (11, 4), (1001, 300), (2, 2)):
        rows = frame_rows(n, m)
        assert rows[0] == 0 and rows[-1] == n - 1 and rows.size <= m
        assert np.all(np.diff(rows) > 0)
    assert frame_rows(7, 50).tolist() == list(range(7))


def test_video_frames_show_the_last_sample_at_or_before_their_time():
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    cols = {"t_s": t, "x_m": t, "y_m": 0 * t, "psi_rad": 0 * t}
    scene = scene_from_columns(cols, preset("thesis"))
    # 9 video frames over 2 s: τ = 0, 0.25, …, 2 → samples 0, 0, 1, 1, 2, 2, 3, 3, 4
    assert frame_indices(scene, 4.5, 2.0).tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4]


def test_rod_keeps_its_length_between_hitch_and_joint(trailer_csv):
    scene = load_scene(trailer_csv)
    rod = scene.trailer.rod(scene.pose)
    length = np.linalg.norm(rod[:, 0] - rod[:, 1], axis=1)
    np.testing.assert_allclose(length, scene.trailer.spec.rod_length, rtol=0, atol=ROD)
    assert scene.frames == read_timeseries_csv(trailer_csv)["t_s"].size


def _gif_frames(path) -> list[np.ndarray]:
    from PIL import Image, ImageSequence

    with Image.open(path) as im:
        return [np.asarray(f.convert("RGB"), dtype=float) for f in ImageSequence.Iterator(im)]


def _mp4_frames(path) -> list[np.ndarray]:
    """The MP4's frames decoded by the ffmpeg of imageio-ffmpeg, scaled to 64 × 48 RGB."""
    import subprocess

    import imageio_ffmpeg

    w, h = 64, 48
    argv = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path), "-vf",
            f"scale={w}:{h}", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"]  # fmt: skip
    raw = subprocess.run(argv, capture_output=True, check=True).stdout
    frames = np.frombuffer(raw, dtype=np.uint8).reshape(-1, h, w, 3).astype(float)
    return list(frames)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("suffix", "fps", "duration", "reader"),
    [(".gif", 10, 1.2, _gif_frames), (".mp4", 12, 1.0, _mp4_frames)],
)
def test_video_has_the_frames_asked_for_and_the_robot_moves(
    run_csv, tmp_path, capsys, suffix, fps, duration, reader
):
    out = tmp_path / f"run{suffix}"
    argv = ["animate", str(run_csv), "--out", str(out), "--fps", str(fps)]
    code = main([*argv, "--duration", str(duration), "--dpi", "50"])
    captured = capsys.readouterr()
    assert (code, captured.err) == (0, ""), captured.err
    frames = reader(out)
    assert len(frames) == round(fps * duration)
    assert captured.out == f"wrote {out} ({len(frames)} frames at {fps:g} frames/s)\n"
    assert np.mean(np.abs(frames[0] - frames[-1])) > DIFFERENT


@pytest.mark.slow
def test_trailer_video(trailer_csv, tmp_path):
    from mecanum.animation import write_animation

    out = write_animation(load_scene(trailer_csv), tmp_path / "tow.gif", fps=5, dpi=40)
    frames = _gif_frames(out)
    assert len(frames) == 10  # 2 s of run at 5 frames/s (real time)
    assert np.mean(np.abs(frames[0] - frames[-1])) > DIFFERENT


def test_animate_bad_inputs_exit_2_and_write_nothing(run_csv, tmp_path, capsys):
    bare = tmp_path / "bare.csv"
    bare.write_bytes(run_csv.read_bytes())
    out = tmp_path / "v.gif"
    code, _, err = _run(capsys, "animate", str(bare), "--out", str(out))
    assert code == 2 and f"{tmp_path}/bare.csv.json: no such file" in err and not out.exists()
    code, _, err = _run(capsys, "animate", str(run_csv), "--out", str(tmp_path / "v.avi"))
    assert code == 2 and "expected a .gif or .mp4 file" in err
    code, _, err = _run(capsys, "animate", str(tmp_path / "no.csv"), "--out", str(out),
                        "--fps", "-1", "--duration", "x")  # fmt: skip
    lines = err.splitlines()
    assert code == 2 and len(lines) == 3 and "Traceback" not in err
    assert "RESULT.csv" in lines[0] and "--fps must be > 0" in err and "--duration must be" in err
    assert not out.exists() and not (tmp_path / "v.avi").exists()
    # A CSV that has no pose to animate
    flat = tmp_path / "flat.csv"
    write_timeseries_csv(flat, {"t_s": [0.0, 1.0], "q_m": [0.0, 1.0]}, {"robot": None})
    code, _, err = _run(capsys, "animate", str(flat), "--out", str(out))
    assert code == 2 and "records no robot" in err and not out.exists()


def test_animate_refuses_an_existing_video(run_csv, tmp_path, capsys):
    out = tmp_path / "v.gif"
    out.write_bytes(b"keep")
    code, _, err = _run(capsys, "animate", str(run_csv), "--out", str(out))
    assert code == 2 and "exists already; give --force" in err and out.read_bytes() == b"keep"


def test_scene_without_pose_columns_names_them():
    from mecanum.errors import DataFormatError

    with pytest.raises(DataFormatError, match=r"r\.csv: an animation needs the columns psi_rad"):
        scene_from_columns({"t_s": [0.0], "x_m": [0.0], "y_m": [0.0]}, preset("thesis"),
                           source="r.csv")  # fmt: skip


def test_gif_bytes_are_a_gif(run_csv, tmp_path):
    from mecanum.animation import write_animation

    out = write_animation(load_scene(run_csv), tmp_path / "a.gif", fps=4, duration=0.5, dpi=30)
    assert out.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert len(_gif_frames(io.BytesIO(out.read_bytes()))) == 2


def test_rows_of_nan_are_left_out_of_the_picture_not_fatal(run_csv, tmp_path):
    from mecanum.animation import write_animation
    from mecanum.io.results import read_sidecar

    cols = read_timeseries_csv(run_csv)
    cols["x_m"][50:60] = np.nan  # e.g. a logged run with a gap
    side = {k: v for k, v in read_sidecar(run_csv).items() if k not in ("columns", "rows")}
    gap = tmp_path / "gap.csv"
    write_timeseries_csv(gap, cols, side)
    scene = load_scene(gap)
    assert np.isnan(scene.pose[:, 0]).sum() == 10  # every row kept (201 <= max frames)
    out = write_animation(scene, tmp_path / "gap.gif", fps=2, duration=1.0, dpi=20)
    assert len(_gif_frames(out)) == 2
