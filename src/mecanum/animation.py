"""The robot (and its trailer) driving its path: a scene from a result, and GIF/MP4 export.

A result CSV (``docs/formats.md``) and its sidecar hold everything an animation needs:
the pose columns ``x_m, y_m, psi_rad``, the wheel rates ``phidot{i}_rad_s``, the motor
and traction columns ``U{i}_V, I{i}_A, lambda{i}_N`` when the run has them, the trailer
columns ``beta_rad, theta_rad, xT_m, yT_m``, and in the sidecar the robot (and trailer)
that made it. :func:`scene_from_result` turns them into a :class:`Scene`: the frames
(rows of the CSV, decimated to a bounded number, values unchanged), the outline of the
robot and trailer in their own frames (:func:`mecanum.plotting.robot_outline`,
:func:`mecanum.plotting.trailer_outline`) and, per frame and wheel, the highlights:

* **slip** — the wheel asks more traction than friction gives, |λ_i| > μ N_i with the
  static normal loads N_i (:func:`mecanum.dynamics.traction.check_traction`); from the
  ``slip{i}`` flag columns when the run wrote them, else from ``lambda{i}_N`` when the
  robot has a friction coefficient and a body;
* **motor limit** — |U_i| at or above the motor's rated voltage U_n, or |I_i| above its
  current limit (``max_current_A`` of the motor, else the continuous current
  M_n / k_t of a datasheet motor).

The same scene drives the HTML report's canvas animation (:mod:`mecanum.report.interactive`)
and :func:`write_animation`, which renders it with matplotlib's ``FuncAnimation`` to a GIF
(Pillow) or an MP4 (the ffmpeg binary of the ``imageio-ffmpeg`` package: no system
install; ``pip install mecanum[video]``), written atomically.

Examples
--------
>>> import numpy as np
>>> from mecanum.geometry import preset
>>> t = np.linspace(0.0, 1.0, 11)
>>> cols = {"t_s": t, "x_m": 0.1 * t, "y_m": 0 * t, "psi_rad": 0 * t}
>>> scene = scene_from_columns(cols, preset("thesis"), max_frames=6)
>>> scene.rows.tolist(), scene.wheel_rates is None
([0, 2, 4, 6, 8, 10], True)
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mecanum.articulated import TrailerSpec
from mecanum.errors import DataFormatError, DomainError, InputError
from mecanum.geometry import RobotSpec

__all__ = [
    "DEFAULT_MAX_FRAMES",
    "LIMIT_RTOL",
    "Scene",
    "TrailerScene",
    "ffmpeg_path",
    "frame_rows",
    "load_scene",
    "scene_from_columns",
    "write_animation",
]

#: Frames kept from a result by default: smooth at 30 frames/s for 20 s, small to embed.
DEFAULT_MAX_FRAMES = 600
#: |U| counts as "at the rated voltage" from U_n (1 − LIMIT_RTOL): an allocation clipped
#: to U_n lands there up to round-off (a few ulps), not exactly.
LIMIT_RTOL = 1e-9
#: Video formats of :func:`write_animation`, by file suffix.
VIDEO_SUFFIXES = (".gif", ".mp4")


@dataclass(frozen=True, slots=True)
class TrailerScene:
    """The trailer of a :class:`Scene`: its spec, pose per frame and outline.

    Attributes
    ----------
    spec : TrailerSpec
    centre : ndarray, shape (F, 2)
        T = (xT, yT) per frame [m], world frame.
    theta, beta : ndarray, shape (F,)
        Trailer heading θ and rod direction β per frame [rad].
    outline : dict
        :func:`mecanum.plotting.trailer_outline`, trailer frame [m].
    """

    spec: TrailerSpec
    centre: np.ndarray
    theta: np.ndarray
    beta: np.ndarray
    outline: dict[str, np.ndarray]

    def rod(self, pose: np.ndarray) -> np.ndarray:
        """Rod ends (H, J) per frame, shape (F, 2, 2) [m], for robot poses (F, 3).

        H = G + R(ψ) h (the robot hitch), J = T + c e1(θ) (the joint on the trailer).
        """
        hx, hy = (float(v) for v in self.spec.robot_hitch)
        c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        h = np.column_stack([pose[:, 0] + c * hx - s * hy, pose[:, 1] + s * hx + c * hy])
        cc = float(self.spec.trailer_hitch)
        j = self.centre + cc * np.column_stack([np.cos(self.theta), np.sin(self.theta)])
        return np.stack([h, j], axis=1)


@dataclass(frozen=True, slots=True)
class Scene:
    """What an animation of a result shows, frame by frame (SI, world frame).

    Attributes
    ----------
    robot : RobotSpec
    rows : ndarray of int, shape (F,)
        The CSV rows (0-based) the frames show.
    t : ndarray, shape (F,)
        Time of each frame [s].
    pose : ndarray, shape (F, 3)
        (x [m], y [m], ψ [rad]) of G per frame.
    wheel_rates : ndarray, shape (F, n) or None
        φ̇_i [rad/s] per frame; None when the result has no ``phidot{i}_rad_s``.
    slipping, at_voltage_limit, over_current : ndarray of bool, shape (F, n) or None
        The highlights per frame and wheel (module docstring); None when the result
        cannot tell (say why in ``notes``).
    outline : dict
        :func:`mecanum.plotting.robot_outline` of the robot, body frame [m].
    trailer : TrailerScene or None
    columns : dict of str to ndarray, shape (F,)
        The result's columns the scene uses, at ``rows``, values unchanged.
    limits : dict
        ``friction_coefficient``, ``normal_loads_N`` (n,), ``voltage_limit_V`` (n,),
        ``current_limit_A`` (n,) — entries None where unknown.
    notes : tuple of str
        What the scene cannot show, and why.
    """

    robot: RobotSpec
    rows: np.ndarray
    t: np.ndarray
    pose: np.ndarray
    wheel_rates: np.ndarray | None
    slipping: np.ndarray | None
    at_voltage_limit: np.ndarray | None
    over_current: np.ndarray | None
    outline: dict[str, np.ndarray]
    trailer: TrailerScene | None = None
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    limits: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def frames(self) -> int:
        """Number of frames F."""
        return int(self.t.shape[0])

    def flagged(self) -> np.ndarray:
        """(F, n) bool: any highlight on wheel i at frame k."""
        n = len(self.robot.wheels)
        out = np.zeros((self.frames, n), dtype=bool)
        for a in (self.slipping, self.at_voltage_limit, self.over_current):
            if a is not None:
                out |= a
        return out


def frame_rows(n_rows: int, max_frames: int) -> np.ndarray:
    """Rows 0 … n_rows − 1 kept as frames: all of them, or at most ``max_frames`` evenly spread.

    The first and the last row are always kept.

    Examples
    --------
    >>> frame_rows(5, 10).tolist(), frame_rows(11, 4).tolist()
    ([0, 1, 2, 3, 4], [0, 3, 7, 10])
    """
    if max_frames < 2:
        raise DomainError(f"max_frames must be >= 2, got {max_frames}")
    if n_rows <= max_frames:
        return np.arange(n_rows)
    return np.unique(np.round(np.linspace(0, n_rows - 1, max_frames)).astype(np.int64))


def _wheel_columns(columns: Mapping[str, np.ndarray], fmt: str, n: int) -> np.ndarray | None:
    names = [fmt.format(i + 1) for i in range(n)]
    if not all(name in columns for name in names):
        return None
    return np.column_stack([np.asarray(columns[name], dtype=float) for name in names])


def _current_limit(motor) -> float | None:
    if motor is None:
        return None
    if motor.max_current is not None:
        return float(motor.max_current)
    if motor.nominal_torque is not None:  # datasheet motor: continuous current M_n / k_t
        return float(motor.nominal_torque / motor.torque_constant)
    return None


def _motor_flags(robot: RobotSpec, cols: Mapping[str, np.ndarray], notes: list[str], limits):
    n = len(robot.wheels)
    motors = [robot.motor_of(i) for i in range(n)]
    u = _wheel_columns(cols, "U{}_V", n)
    cur = _wheel_columns(cols, "I{}_A", n)
    u_lim = [None if m is None else float(m.nominal_voltage) for m in motors]
    i_lim = [_current_limit(m) for m in motors]
    limits["voltage_limit_V"], limits["current_limit_A"] = u_lim, i_lim
    at_u = over_i = None
    if u is not None:
        if all(v is None for v in u_lim):
            notes.append("voltage limits: the robot has no motor data")
        else:
            lim = np.array([np.inf if v is None else v for v in u_lim])
            at_u = np.abs(u) >= lim * (1 - LIMIT_RTOL)
    if cur is not None:
        if all(v is None for v in i_lim):
            notes.append("current limits: the motors give no max_current_A or nominal torque")
        else:
            lim = np.array([np.inf if v is None else v for v in i_lim])
            over_i = np.abs(cur) > lim
    return at_u, over_i


def _slip_flags(robot: RobotSpec, cols, t, notes: list[str], limits) -> np.ndarray | None:
    n = len(robot.wheels)
    limits["friction_coefficient"] = robot.friction_coefficient
    limits["normal_loads_N"] = None
    flags = _wheel_columns(cols, "slip{}", n)
    if flags is not None:
        return flags != 0
    lam = _wheel_columns(cols, "lambda{}_N", n)
    if lam is None:
        return None
    if robot.friction_coefficient is None or robot.body is None:
        notes.append(
            "slip: the result has traction forces but the robot no friction_coefficient "
            "(and body), so μN is unknown"
        )
        return None
    from mecanum.dynamics.traction import check_traction

    try:
        report = check_traction(robot, t, lam)
    except InputError as exc:
        notes.append(f"slip: {exc}")
        return None
    limits["normal_loads_N"] = [float(v) for v in report.normal_loads]
    return report.slipping


#: Columns a scene carries into its JSON, per wheel ({} the 1-based index) or once.
_WHEEL_FORMATS = ("phidot{}_rad_s", "M{}_Nm", "U{}_V", "I{}_A", "lambda{}_N", "slip{}")
_TRAILER_NAMES = ("beta_rad", "theta_rad", "xT_m", "yT_m")


def scene_from_columns(
    columns: Mapping[str, Any],
    robot: RobotSpec,
    trailer: TrailerSpec | None = None,
    *,
    max_frames: int = DEFAULT_MAX_FRAMES,
    prefix: str = "",
    source: str = "result",
) -> Scene:
    """The :class:`Scene` of a result's columns (``docs/formats.md``) for ``robot``.

    Parameters
    ----------
    columns : mapping of str to array_like, shape (N,)
        Needs ``t_s`` and ``{prefix}x_m``, ``{prefix}y_m``, ``{prefix}psi_rad``; uses
        ``{prefix}phidot{i}_rad_s``, ``U{i}_V``, ``I{i}_A``, ``lambda{i}_N``, ``slip{i}``
        and, with ``trailer``, ``beta_rad, theta_rad, xT_m, yT_m`` (all with ``prefix``).
    robot : RobotSpec
    trailer : TrailerSpec, optional
    max_frames : int
        At most this many frames (:func:`frame_rows`), >= 2.
    prefix : str
        Column-name prefix of the run to show (the demo's ``si_`` columns).
    source : str
        The result's name in error messages.

    Raises
    ------
    DataFormatError
        Naming ``source`` and the missing columns.
    """
    cols = {str(k).removeprefix(prefix): np.asarray(v) for k, v in columns.items()
            if str(k).startswith(prefix) or str(k) == "t_s"}  # fmt: skip
    needed = ["t_s", "x_m", "y_m", "psi_rad"] + (list(_TRAILER_NAMES) if trailer else [])
    missing = [prefix + c if c != "t_s" else c for c in needed if c not in cols]
    if missing:
        raise DataFormatError(
            f"{source}: an animation needs the columns {', '.join(missing)}, which it lacks"
        )
    n_rows = int(cols["t_s"].shape[0])
    if n_rows < 1:
        raise DataFormatError(f"{source}: no rows to animate")
    rows = frame_rows(n_rows, max_frames) if n_rows > 1 else np.array([0])
    n = len(robot.wheels)
    notes: list[str] = []
    limits: dict[str, Any] = {}
    t_all = np.asarray(cols["t_s"], dtype=float)
    slip = _slip_flags(robot, cols, t_all, notes, limits)
    at_u, over_i = _motor_flags(robot, cols, notes, limits)
    kept = {"t_s": t_all[rows]}
    for name in ("x_m", "y_m", "psi_rad"):
        kept[name] = np.asarray(cols[name], dtype=float)[rows]
    for fmt in _WHEEL_FORMATS:
        for i in range(n):
            if fmt.format(i + 1) in cols:
                kept[fmt.format(i + 1)] = np.asarray(cols[fmt.format(i + 1)])[rows]
    pose = np.column_stack([kept["x_m"], kept["y_m"], kept["psi_rad"]])
    rates = _wheel_columns(cols, "phidot{}_rad_s", n)
    if rates is None:
        notes.append("wheel-rate arrows: the result has no phidot{i}_rad_s columns")
    from mecanum.plotting import robot_outline, trailer_outline

    trailer_scene = None
    if trailer is not None:
        for name in _TRAILER_NAMES:
            kept[name] = np.asarray(cols[name], dtype=float)[rows]
        trailer_scene = TrailerScene(
            spec=trailer,
            centre=np.column_stack([kept["xT_m"], kept["yT_m"]]),
            theta=kept["theta_rad"],
            beta=kept["beta_rad"],
            outline=trailer_outline(trailer),
        )
    return Scene(
        robot=robot,
        rows=rows,
        t=kept["t_s"],
        pose=pose,
        wheel_rates=None if rates is None else rates[rows],
        slipping=None if slip is None else slip[rows],
        at_voltage_limit=None if at_u is None else at_u[rows],
        over_current=None if over_i is None else over_i[rows],
        outline=robot_outline(robot),
        trailer=trailer_scene,
        columns=kept,
        limits=limits,
        notes=tuple(notes),
    )


def robot_and_trailer(sidecar: Mapping[str, Any], source: str):
    """(robot, trailer or None) recorded in a result's sidecar.

    The robot takes the run's friction coefficient (``traction.friction_coefficient``,
    from ``--mu``) when its own file gives none.

    Raises
    ------
    DataFormatError
        If the sidecar has no robot, or its robot or trailer is not valid.
    """
    from mecanum.io.robot_file import robot_from_dict
    from mecanum.io.trailer_file import trailer_from_dict

    if not isinstance(sidecar.get("robot"), Mapping):
        raise DataFormatError(f"{source}: the sidecar records no robot (key 'robot')")
    try:
        robot = robot_from_dict(sidecar["robot"], source=f"{source}: robot")
        # A run given --mu records its friction coefficient under "traction".
        traction = sidecar.get("traction")
        mu = traction.get("friction_coefficient") if isinstance(traction, Mapping) else None
        if robot.friction_coefficient is None and isinstance(mu, int | float) and mu > 0:
            import dataclasses

            robot = dataclasses.replace(robot, friction_coefficient=float(mu))
        trailer = None
        if isinstance(sidecar.get("trailer"), Mapping):
            trailer = trailer_from_dict(sidecar["trailer"], source=f"{source}: trailer")
    except InputError as exc:
        raise DataFormatError(str(exc)) from None
    return robot, trailer


def load_scene(path: str | os.PathLike, *, max_frames: int = DEFAULT_MAX_FRAMES) -> Scene:
    """The :class:`Scene` of a result CSV and its sidecar (robot, trailer).

    Raises
    ------
    DataFormatError
        For a missing or malformed CSV, a missing sidecar or one without the robot, or
        missing pose columns — each message names the file.
    """
    from mecanum.io.results import read_sidecar, read_timeseries_csv

    columns = read_timeseries_csv(path)
    sidecar = read_sidecar(path)
    robot, trailer = robot_and_trailer(sidecar, os.fspath(path))
    return scene_from_columns(
        columns, robot, trailer, max_frames=max_frames, source=os.fspath(path)
    )


# -- GIF / MP4 -----------------------------------------------------------------------------


def _extent(scene: Scene) -> tuple[float, float, float, float]:
    """World bounds [m] (xmin, xmax, ymin, ymax) of everything drawn, with a margin."""
    pts = [scene.pose[:, :2]]
    reach = float(np.max(np.hypot(*scene.outline["wheels"].reshape(-1, 2).T)))
    if scene.trailer is not None:
        pts.append(scene.trailer.centre)
        pts.append(scene.trailer.rod(scene.pose).reshape(-1, 2))
        reach = max(
            reach, float(np.max(np.hypot(*scene.trailer.outline["wheels"].reshape(-1, 2).T)))
        )
    allp = np.vstack(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]  # a run may hold NaN rows: not drawn
    if allp.size == 0:
        allp = np.zeros((1, 2))
    lo, hi = allp.min(axis=0) - 1.3 * reach, allp.max(axis=0) + 1.3 * reach
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


def _world(points: np.ndarray, x: float, y: float, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    p = np.asarray(points, dtype=float)
    return np.stack([x + c * p[..., 0] - s * p[..., 1], y + s * p[..., 0] + c * p[..., 1]], -1)


def _arrow_scale(scene: Scene) -> float:
    """Metres of arrow per (m/s) of wheel ground speed φ̇ R: the largest arrow is 0.6 robot size."""
    if scene.wheel_rates is None:
        return 0.0
    radii = np.array([w.radius for w in scene.robot.wheels])
    peak = float(np.max(np.abs(scene.wheel_rates) * radii)) if scene.frames else 0.0
    size = float(np.max(np.ptp(scene.outline["wheels"].reshape(-1, 2), axis=0)))
    return 0.0 if peak == 0 else 0.6 * size / peak


def frame_indices(scene: Scene, fps: float, duration: float | None) -> np.ndarray:
    """Scene frames shown by a video of ``fps`` frames/s lasting ``duration`` s (default real time).

    The video's k-th frame shows the scene at t0 + k (t_end − t0)/(K − 1), K = fps·duration,
    i.e. the last scene frame at or before that time.
    """
    if not (math.isfinite(fps) and fps > 0):
        raise DomainError(f"fps must be > 0, got {fps}")
    span = float(scene.t[-1] - scene.t[0])
    if duration is None:
        duration = span if span > 0 else 1.0
    if not (math.isfinite(duration) and duration > 0):
        raise DomainError(f"duration must be > 0 s, got {duration}")
    k = max(2, round(fps * duration))
    times = scene.t[0] + np.linspace(0.0, span, k)
    idx = np.searchsorted(scene.t, times + 1e-12 * max(abs(span), 1.0), side="right") - 1
    return np.clip(idx, 0, scene.frames - 1)


def _draw_setup(scene: Scene, ax):
    """Artists updated per frame: body, wheels, rollers, arrows, trailer, path, time."""
    from matplotlib.patches import Polygon

    xmin, xmax, ymin, ymax = _extent(scene)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.plot(scene.pose[:, 0], scene.pose[:, 1], color="0.75", lw=1.0, label="path of G")
    art: dict[str, Any] = {}
    (art["done"],) = ax.plot([], [], color="tab:blue", lw=1.6, label="travelled")
    if scene.trailer is not None:
        ax.plot(*scene.trailer.centre.T, color="plum", lw=1.0, label="path of T")
        art["rods"] = scene.trailer.rod(scene.pose)
        (art["rod"],) = ax.plot([], [], color="0.3", lw=1.5)
        (art["axle"],) = ax.plot([], [], color="tab:purple", lw=2.0)
        # The trailer's tongue, T to the joint J (trailer_hitch_m ahead of the axle).
        (art["tongue"],) = ax.plot([], [], color="tab:purple", lw=2.0)
        art["twheels"] = [ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc="0.35"))
                          for _ in scene.trailer.outline["wheels"]]  # fmt: skip
    (art["body"],) = ax.plot([], [], color="0.2", lw=1.4)
    art["wheels"] = [ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc="0.25"))
                     for _ in scene.robot.wheels]  # fmt: skip
    art["rollers"] = [ax.plot([], [], color="tab:orange", lw=1.2)[0] for _ in scene.robot.wheels]
    art["arrows"] = [ax.plot([], [], color="tab:green", lw=2.0)[0] for _ in scene.robot.wheels]
    art["time"] = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize="small")
    ax.legend(loc="lower right", fontsize="x-small")
    return art


def _draw_frame(scene: Scene, art: dict[str, Any], k: int, scale: float, flagged) -> None:
    x, y, psi = (float(v) for v in scene.pose[k])
    art["done"].set_data(scene.pose[: k + 1, 0], scene.pose[: k + 1, 1])
    body = _world(scene.outline["body"], x, y, psi)
    art["body"].set_data(body[:, 0], body[:, 1])
    for i, w in enumerate(scene.robot.wheels):
        art["wheels"][i].set_xy(_world(scene.outline["wheels"][i], x, y, psi))
        art["wheels"][i].set_facecolor("tab:red" if flagged[k, i] else "0.25")
        seg = _world(scene.outline["rollers"][i], x, y, psi)
        art["rollers"][i].set_data(seg[:, 0], seg[:, 1])
        if scene.wheel_rates is not None:
            c = _world(np.array([w.x, w.y]), x, y, psi)
            d = scale * float(scene.wheel_rates[k, i]) * w.radius
            h = psi + w.heading
            art["arrows"][i].set_data(
                [c[0], c[0] + d * math.cos(h)], [c[1], c[1] + d * math.sin(h)]
            )
    if scene.trailer is not None:
        tr = scene.trailer
        rod = art["rods"][k]
        art["rod"].set_data(rod[:, 0], rod[:, 1])
        tx, ty, th = float(tr.centre[k, 0]), float(tr.centre[k, 1]), float(tr.theta[k])
        axle = _world(tr.outline["axle"], tx, ty, th)
        art["axle"].set_data(axle[:, 0], axle[:, 1])
        tongue = _world(tr.outline["tongue"], tx, ty, th)
        art["tongue"].set_data(tongue[:, 0], tongue[:, 1])
        for j, patch in enumerate(art["twheels"]):
            patch.set_xy(_world(tr.outline["wheels"][j], tx, ty, th))
    art["time"].set_text(f"t = {float(scene.t[k]):.3f} s")


def ffmpeg_path() -> str:
    """The ffmpeg of the ``video`` extra (``imageio-ffmpeg``); without it an
    :class:`InputError` with the install line (exit 2 on the command line)."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise InputError(
            "MP4 export needs the video extra (the ffmpeg of imageio-ffmpeg): "
            "pip install 'mecanum[video]', or write a .gif"
        ) from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def write_animation(
    scene: Scene,
    path: str | os.PathLike,
    *,
    fps: float = 20.0,
    duration: float | None = None,
    dpi: int = 100,
) -> Path:
    """Render ``scene`` to a GIF or MP4 (by suffix) of ``round(fps·duration)`` frames, atomically.

    Parameters
    ----------
    scene : Scene
    path : path
        ``*.gif`` (Pillow) or ``*.mp4`` (H.264 by the ``imageio-ffmpeg`` package's ffmpeg).
    fps : float
        Frames per second of the video, > 0.
    duration : float, optional
        Length of the video [s], > 0; default the run's span (real time).
    dpi : int
        Resolution of the 6.4 × 4.8 in frames.

    Returns
    -------
    Path

    Raises
    ------
    DomainError
        For a suffix other than .gif/.mp4, or fps, duration not > 0.
    InputError
        For an MP4 without ``imageio-ffmpeg`` (:func:`ffmpeg_path`).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise DomainError(f"{p}: the video format is taken from the suffix: .gif or .mp4, got "
                          f"{p.suffix or 'none'!r}")  # fmt: skip
    indices = frame_indices(scene, fps, duration)
    import matplotlib
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    from mecanum.io.atomic import write_together
    from mecanum.plotting import new_figure

    if suffix == ".mp4":
        rc = {"animation.ffmpeg_path": ffmpeg_path()}
        # yuv420p (what players expect) needs even frame sizes: pad an odd pixel if any.
        pad = ["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p"]
        writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=pad)
    else:
        rc = {}
        writer = PillowWriter(fps=fps)
    fig = new_figure(figsize=(6.4, 4.8), layout=None)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.1, top=0.93)
    ax = fig.add_subplot()
    ax.set_title(f"{scene.robot.name}: {scene.t[0]:.3g}–{scene.t[-1]:.3g} s", fontsize="medium")
    art = _draw_setup(scene, ax)
    scale, flagged = _arrow_scale(scene), scene.flagged()

    def update(k: int):
        _draw_frame(scene, art, int(indices[k]), scale, flagged)
        return []

    anim = FuncAnimation(fig, update, frames=len(indices), blit=False, repeat=False)

    def write(fh) -> None:
        # The writers need a file name; write to a scratch file beside, then stream it in.
        import tempfile

        with tempfile.TemporaryDirectory(prefix="mecanum-video-") as tmp:
            scratch = Path(tmp) / f"video{suffix}"
            with matplotlib.rc_context(rc):  # the package's ffmpeg, for this save only
                anim.save(scratch, writer=writer, dpi=dpi)
            fh.write(scratch.read_bytes())

    write_together({p: write})
    return p
