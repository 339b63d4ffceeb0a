"""The swept path of a robot–trailer run: footprints, swept-path width and area.

Works on any robot–trailer run that carries the fields of
:class:`~mecanum.trailers.ArticulatedRun` (the result of every trailer run:
:class:`~mecanum.trailers.TrailerRun`, kinematic, and :class:`~mecanum.trailers.TowingRun`,
dynamic), duck-typed on

* ``t`` (N,) [s], ``pose`` (N, 3) (x [m], y [m], ψ [rad]) of the robot's G,
* ``beta``, ``theta`` (N,) [rad] rod direction and trailer heading,
* ``trailer_centre`` (N, 2) (x_T, y_T) [m],
* ``velocity_world`` (N, 3) (ẋ, ẏ, ψ̇) and ``trailer`` (:class:`TrailerSpec`), for the
  hitch angle and jackknife detection.

All positions are in the world frame, SI units, angles counter-clockwise from world +x
(``docs/conventions.md``, trailer angles: β points from the trailer joint towards the
robot hitch, θ is the trailer heading).

Definitions
-----------
Footprint
    A rectangle per body per sample. The robot's, by default, is the bounding box of its
    wheel centres (body frame) grown by the wheel radius on every side; the trailer's,
    by default, follows the same rule: the wheel centres (0, ±p) grown by R_t, i.e.
    length 2 R_t along e1(θ) × width 2 p + 2 R_t, centred at T. An explicit
    ``(length, width)`` gives a rectangle centred at G (robot, along e1(ψ)) or at T
    (trailer, along e1(θ)).
Swept-path width (the vehicle engineer's definition)
    Let P(s) be the path of the robot's centre G, s its arc length (the station), t(s)
    its unit tangent along the direction of travel and n(s) = e3 × t(s) the left normal.
    Each footprint point p of every sample is projected on the path: its station s_p is
    that of the nearest path point, its offset d_p = (p − P(s_p))·n(s_p). The width at
    station s_k is max d_p − min d_p over the points with |s_p − s_k| ≤ h/2 (h the bin
    width): the width of the swept band measured perpendicular to the path. Points
    whose projection falls beyond either end of the path have no station and do not
    count (the band in front of the start and behind the end is not measured).

Discretisation (what the numbers are accurate to)
-------------------------------------------------
* Station bin h: the boundary offset moves by up to (h/2)·|dd/ds| within a bin, so the
  width at a station is that of the band over [s_k − h/2, s_k + h/2]; on a straight
  band the error is zero.
* Footprint edges are sampled every ``h/2`` (corners included), so an edge's extreme
  is missed by at most (h/4)²/(2ρ) at radius ρ from a centre of curvature.
* The path is resampled linearly between the run's samples every h/8; a point's
  station is that of the nearest resampled vertex (error ≤ h/16) and the chord of a
  sample interval lies inside the arc by its sagitta κ Δs²/8.
* A path that overlaps itself (more than a lap, a figure eight) has two stations at
  one place: a point there goes to the nearer of the two passes only, so the width at
  each of them may be that of part of the band (never more than the band).
* Time: only the sampled poses are used. :attr:`SweptPath.max_corner_step` (largest
  move of a footprint corner between consecutive samples) says how far apart they
  are; the band between samples is missed where it is comparable to the footprint.
* Area: the union of the sampled footprint rectangles on a square raster of cell
  ``area_resolution``, counting the cells whose centres lie in a rectangle; the error
  is about ± perimeter × resolution / 2 at worst (usually far less: edge errors
  cancel), plus the time sampling above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from mecanum.errors import ConfigError, DomainError, ShapeError
from mecanum.geometry import RobotSpec
from mecanum.trailers.spec import TrailerSpec

__all__ = ["MAX_RASTER_CELLS", "Footprints", "SweptPath", "footprints", "swept_path"]

#: Largest raster for the swept area (a 2-D boolean grid, ~20 MB): a finer request is an
#: input problem, not a reason to run out of memory.
MAX_RASTER_CELLS = 20_000_000
#: Fraction of the bin width between resampled path vertices (station error ≤ h/16).
_PATH_RESAMPLE = 1 / 8
#: Fraction of the bin width between sampled points on the footprint edges.
_EDGE_SPACING = 1 / 2


# -- footprints -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Footprints:
    """The robot and trailer rectangles at every sample, world frame.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    robot, trailer : ndarray, shape (N, 4, 2)
        Corner positions (x, y) [m], counter-clockwise, starting at the rear-right
        corner (body/trailer frame (−, −)), then front-right, front-left, rear-left.
    robot_box, trailer_box : (float, float, float, float)
        The rectangles in their own frames, (x_min, x_max, y_min, y_max) [m]: the robot
        about G along (e1(ψ), e2(ψ)), the trailer about T along (e1(θ), e2(θ)).
    """

    t: np.ndarray
    robot: np.ndarray
    trailer: np.ndarray
    robot_box: tuple[float, float, float, float]
    trailer_box: tuple[float, float, float, float]

    @property
    def robot_width(self) -> float:
        """Robot footprint width, across e2(ψ) [m]."""
        return self.robot_box[3] - self.robot_box[2]

    @property
    def trailer_width(self) -> float:
        """Trailer footprint width, across e2(θ) [m]."""
        return self.trailer_box[3] - self.trailer_box[2]


def _box_of(size, default, name: str) -> tuple[float, float, float, float]:
    if size is None:
        return default
    try:
        length, width = (float(v) for v in size)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be (length, width) [m], got {size!r}") from None
    if not (length > 0 and width > 0 and math.isfinite(length) and math.isfinite(width)):
        raise ConfigError(f"{name} must be two finite lengths > 0 m, got {size!r}")
    return (-length / 2, length / 2, -width / 2, width / 2)


def _place(box, origin: np.ndarray, angle: np.ndarray) -> np.ndarray:
    x0, x1, y0, y1 = box
    local = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])  # (4, 2), counter-clockwise
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    x = origin[:, None, 0] + c * local[:, 0] - s * local[:, 1]
    y = origin[:, None, 1] + s * local[:, 0] + c * local[:, 1]
    return np.stack([x, y], axis=-1)


def _run_arrays(run) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    try:
        t = np.asarray(run.t, dtype=float)
        pose = np.asarray(run.pose, dtype=float)
        theta = np.asarray(run.theta, dtype=float)
        centre = np.asarray(run.trailer_centre, dtype=float)
    except AttributeError as exc:
        raise ConfigError(
            f"run must carry t, pose, theta and trailer_centre (a TrailerRun or a TowingRun), {exc}"
        ) from None
    n = t.shape[0] if t.ndim == 1 else -1
    for name, a, shape in (
        ("pose", pose, (n, 3)),
        ("theta", theta, (n,)),
        ("trailer_centre", centre, (n, 2)),
    ):
        if n < 1 or a.shape != shape:
            raise ShapeError(f"run.{name} must have shape {shape} for {n} samples, got {a.shape}")
    return t, pose, theta, centre


def footprints(
    robot: RobotSpec, trailer: TrailerSpec, run, *, robot_size=None, trailer_size=None
) -> Footprints:
    """The robot and trailer footprint rectangles at every sample of a run, world frame.

    Parameters
    ----------
    robot : RobotSpec
    trailer : TrailerSpec
    run : TrailerRun or TowingRun
        Anything with ``t`` (N,), ``pose`` (N, 3), ``theta`` (N,), ``trailer_centre`` (N, 2).
    robot_size, trailer_size : (float, float), optional
        (length along the heading, width across it) [m] of a rectangle centred at G
        (robot) or T (trailer). Default: the bounding box of the wheel centres grown by
        the wheel radius (robot: about G, possibly off-centre; trailer: 2 R_t × (2 p + 2 R_t)).

    Returns
    -------
    Footprints
        Corners, shape (N, 4, 2) each [m].

    Raises
    ------
    ConfigError, ShapeError
        A size that is not two positive lengths; a run without the fields above.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.05,
    ...                  wheel_type="conventional", joint="fixed")
    >>> run = SimpleNamespace(t=np.zeros(1), pose=np.zeros((1, 3)), theta=np.zeros(1),
    ...                       trailer_centre=np.array([[-0.3, 0.0]]))
    >>> fp = footprints(preset("thesis"), tr, run)
    >>> fp.robot[0].round(3).tolist()
    [[-0.11, -0.06], [0.11, -0.06], [0.11, 0.06], [-0.11, 0.06]]
    >>> round(fp.trailer_width, 3), fp.trailer_box[:2]
    (0.3, (-0.05, 0.05))
    """
    t, pose, theta, centre = _run_arrays(run)
    xs = [w.x for w in robot.wheels]
    ys = [w.y for w in robot.wheels]
    rmax = max(w.radius for w in robot.wheels)
    robot_default = (min(xs) - rmax, max(xs) + rmax, min(ys) - rmax, max(ys) + rmax)
    rt, p = trailer.wheel_radius, trailer.half_track
    trailer_default = (-rt, rt, -p - rt, p + rt)
    robot_box = _box_of(robot_size, robot_default, "robot_size")
    trailer_box = _box_of(trailer_size, trailer_default, "trailer_size")
    return Footprints(
        t=t,
        robot=_place(robot_box, pose[:, :2], pose[:, 2]),
        trailer=_place(trailer_box, centre, theta),
        robot_box=tuple(float(v) for v in robot_box),
        trailer_box=tuple(float(v) for v in trailer_box),
    )


# -- swept path -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SweptPath:
    """The band swept by robot and trailer, measured perpendicular to the robot's path.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time the robot's centre G passes each station [s].
    station : ndarray, shape (N,)
        s_k, arc length of G's path [m], from 0.
    centre : ndarray, shape (N, 2)
        P(s_k), G's position [m].
    normal : ndarray, shape (N, 2)
        n(s_k), unit left normal of the direction of travel.
    left_offset, right_offset : ndarray, shape (N,)
        Largest and smallest offset d along n of the footprint points at each station
        [m] (left of the direction of travel positive); NaN where no point projects on
        the station. In a left turn the right side is the outer one.
    width : ndarray, shape (N,)
        left_offset − right_offset [m].
    left_boundary, right_boundary : ndarray, shape (N, 2)
        P + left_offset·n and P + right_offset·n [m], the band's edges.
    area : float
        Area of the union of the sampled footprints [m²], raster estimate.
    bin_width, area_resolution : float
        Station bin h and raster cell [m].
    max_corner_step : float
        Largest displacement of a footprint corner between consecutive samples [m].
    footprints : Footprints
    """

    t: np.ndarray
    station: np.ndarray
    centre: np.ndarray
    normal: np.ndarray
    left_offset: np.ndarray
    right_offset: np.ndarray
    width: np.ndarray
    left_boundary: np.ndarray
    right_boundary: np.ndarray
    area: float
    bin_width: float
    area_resolution: float
    max_corner_step: float
    footprints: Footprints

    @property
    def max_index(self) -> int:
        """Index of the station of the largest width."""
        return int(np.nanargmax(self.width))

    @property
    def max_width(self) -> float:
        """Largest swept-path width over the manoeuvre [m]."""
        return float(self.width[self.max_index])

    @property
    def max_width_station(self) -> float:
        """Station of the largest width [m]."""
        return float(self.station[self.max_index])

    @property
    def max_width_time(self) -> float:
        """Time G passes the station of the largest width [s]."""
        return float(self.t[self.max_index])

    def columns(self) -> dict[str, np.ndarray]:
        """CSV columns, unit-suffixed."""
        return {
            "t_s": self.t,
            "station_m": self.station,
            "x_m": self.centre[:, 0],
            "y_m": self.centre[:, 1],
            "left_offset_m": self.left_offset,
            "right_offset_m": self.right_offset,
            "width_m": self.width,
        }

    def describe(self) -> str:
        """One paragraph in words."""
        return (
            f"swept path over {self.station[-1]:.4g} m of the robot's path: largest width "
            f"{self.max_width:.4g} m at station {self.max_width_station:.4g} m "
            f"(t = {self.max_width_time:.4g} s); swept area {self.area:.4g} m² "
            f"(bin {self.bin_width:.3g} m, raster {self.area_resolution:.3g} m, "
            f"largest corner step between samples {self.max_corner_step:.3g} m)"
        )


def _edge_points(polygons: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ≤ spacing along the edges of (M, 4, 2) rectangles, corners included."""
    out = []
    for k in range(4):
        a, b = polygons[:, k], polygons[:, (k + 1) % 4]
        length = float(np.max(np.linalg.norm(b - a, axis=-1)))
        m = max(1, math.ceil(length / spacing))
        f = np.arange(m) / m  # the corner at f = 0, the next edge starts with the next one
        out.append(a[:, None] + f[None, :, None] * (b - a)[:, None])
    return np.concatenate(out, axis=1).reshape(-1, 2)


def _raster_area(polygons: np.ndarray, resolution: float) -> float:
    """Area of the union of convex counter-clockwise quadrilaterals (M, 4, 2), on a raster."""
    lo = polygons.reshape(-1, 2).min(axis=0)
    hi = polygons.reshape(-1, 2).max(axis=0)
    shape = np.ceil((hi - lo) / resolution).astype(int) + 1
    if int(shape[0]) * int(shape[1]) > MAX_RASTER_CELLS:
        raise DomainError(
            f"area_resolution {resolution:g} m needs a {shape[0]} × {shape[1]} raster "
            f"(> {MAX_RASTER_CELLS:g} cells); give a coarser one"
        )
    grid = np.zeros(shape, dtype=bool)
    for poly in polygons:
        i0 = np.floor((poly.min(axis=0) - lo) / resolution).astype(int)
        i1 = np.ceil((poly.max(axis=0) - lo) / resolution).astype(int) + 1
        cx = lo[0] + (np.arange(i0[0], i1[0]) + 0.5) * resolution
        cy = lo[1] + (np.arange(i0[1], i1[1]) + 0.5) * resolution
        X, Y = np.meshgrid(cx, cy, indexing="ij")
        inside = np.ones(X.shape, dtype=bool)
        for k in range(4):
            a, b = poly[k], poly[(k + 1) % 4]
            inside &= (b[0] - a[0]) * (Y - a[1]) - (b[1] - a[1]) * (X - a[0]) >= 0
        grid[i0[0] : i1[0], i0[1] : i1[1]] |= inside
    return float(grid.sum()) * resolution**2


def swept_path(
    robot: RobotSpec,
    trailer: TrailerSpec,
    run,
    *,
    robot_size=None,
    trailer_size=None,
    bin_width: float | None = None,
    area_resolution: float | None = None,
) -> SweptPath:
    """The swept path of robot and trailer: width perpendicular to G's path, and area.

    Parameters
    ----------
    robot, trailer, run, robot_size, trailer_size
        As for :func:`footprints`.
    bin_width : float, optional
        h, station bin [m], > 0. Default: the median station step of the run, so that
        every sample's footprint passes through every bin once.
    area_resolution : float, optional
        Raster cell for the area [m], > 0. Default h / 2.

    Returns
    -------
    SweptPath

    Raises
    ------
    DomainError
        If G does not move (the path has no length), or stops between two samples (no
        direction of travel there), or the raster would be too large.
    ConfigError
        A bin width or resolution that is not a positive length.

    Notes
    -----
    The definition and its discretisation errors are in the module docstring.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.05,
    ...                  wheel_type="conventional", joint="fixed")
    >>> x = np.linspace(0.0, 1.0, 201)          # straight ahead along x, trailer aligned
    >>> z = np.zeros_like(x)
    >>> run = SimpleNamespace(t=x, pose=np.column_stack([x, z, z]), theta=z,
    ...                       trailer_centre=np.column_stack([x - 0.3, z]))
    >>> sp = swept_path(preset("thesis"), tr, run)
    >>> round(sp.max_width, 12)                 # the trailer, 2 p + 2 R_t
    0.3
    """
    fp = footprints(robot, trailer, run, robot_size=robot_size, trailer_size=trailer_size)
    t, pose, _, _ = _run_arrays(run)
    P = pose[:, :2]
    if P.shape[0] < 2:
        raise DomainError(f"a swept path needs at least 2 samples, got {P.shape[0]}")
    steps = np.linalg.norm(np.diff(P, axis=0), axis=-1)
    station = np.concatenate([[0.0], np.cumsum(steps)])
    if not station[-1] > 0:
        raise DomainError("the robot's centre does not move: its path has no length")
    stopped = np.flatnonzero(steps == 0)
    if stopped.size:
        k = int(stopped[0])
        raise DomainError(
            f"the robot's centre stands still between t = {t[k]:.9g} s and "
            f"t = {t[k + 1]:.9g} s: its path has no direction there (resample the run "
            "where it moves)"
        )
    h = float(np.median(steps)) if bin_width is None else float(bin_width)
    if not (h > 0 and math.isfinite(h)):
        raise ConfigError(f"bin_width must be a length > 0 m, got {bin_width}")
    res = h * _EDGE_SPACING if area_resolution is None else float(area_resolution)
    if not (res > 0 and math.isfinite(res)):
        raise ConfigError(f"area_resolution must be a length > 0 m, got {area_resolution}")

    # Sample tangents (direction of travel) and left normals.
    grad = np.gradient(P, station, axis=0)
    tangent = grad / np.linalg.norm(grad, axis=-1, keepdims=True)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])

    # The path resampled every h/8, with interpolated unit tangents.
    delta = h * _PATH_RESAMPLE
    s_fine = np.linspace(0.0, station[-1], max(2, math.ceil(station[-1] / delta) + 1))
    P_fine = np.column_stack([np.interp(s_fine, station, P[:, i]) for i in range(2)])
    t_fine = np.column_stack([np.interp(s_fine, station, tangent[:, i]) for i in range(2)])
    t_fine /= np.linalg.norm(t_fine, axis=-1, keepdims=True)
    n_fine = np.column_stack([-t_fine[:, 1], t_fine[:, 0]])
    step_fine = s_fine[1] - s_fine[0]

    pts = np.concatenate(
        [_edge_points(fp.robot, h * _EDGE_SPACING), _edge_points(fp.trailer, h * _EDGE_SPACING)]
    )
    _, j = cKDTree(P_fine).query(pts)
    rel = pts - P_fine[j]
    along = np.einsum("ij,ij->i", rel, t_fine[j])
    keep = np.abs(along) <= step_fine  # beyond the ends the nearest vertex is no foot
    s_pts = s_fine[j][keep]
    d_pts = np.einsum("ij,ij->i", rel, n_fine[j])[keep]

    order = np.argsort(s_pts, kind="stable")
    s_pts, d_pts = s_pts[order], d_pts[order]
    lo = np.searchsorted(s_pts, station - h / 2, side="left")
    hi = np.searchsorted(s_pts, station + h / 2, side="right")
    left = np.full(station.shape, np.nan)
    right = np.full(station.shape, np.nan)
    filled = hi > lo
    if np.any(filled):
        idx = np.flatnonzero(filled)
        left[idx] = [d_pts[a:b].max() for a, b in zip(lo[idx], hi[idx], strict=True)]
        right[idx] = [d_pts[a:b].min() for a, b in zip(lo[idx], hi[idx], strict=True)]

    corners = np.concatenate([fp.robot, fp.trailer], axis=1)
    corner_step = float(np.max(np.linalg.norm(np.diff(corners, axis=0), axis=-1)))
    area = _raster_area(np.concatenate([fp.robot, fp.trailer]), res)
    return SweptPath(
        t=t,
        station=station,
        centre=P.copy(),
        normal=normal,
        left_offset=left,
        right_offset=right,
        width=left - right,
        left_boundary=P + left[:, None] * normal,
        right_boundary=P + right[:, None] * normal,
        area=area,
        bin_width=h,
        area_resolution=res,
        max_corner_step=corner_step,
        footprints=fp,
    )
