"""Figures of runs and studies (matplotlib, no pyplot, no global state).

Kinematic runs (:class:`~mecanum.simulate.KinematicRun`) and dynamic runs
(:class:`~mecanum.simulate.DynamicRun`) share the path, pose and wheel panels;
dynamic runs add the torques, the traction forces and the power balance
(:func:`plot_torques`, :func:`plot_traction`, :func:`plot_energy`), and
:func:`plot_paths_compared` draws several runs in one axes. Allocations
(:class:`~mecanum.allocation.AllocationResult`, thesis §2.5) are run-like: the same
per-wheel panels draw them, with :func:`plot_voltages`, :func:`plot_currents`,
:func:`plot_power` and the composite :func:`plot_allocation`;
:func:`plot_allocation_comparison` and :func:`plot_tracking_error` show
:func:`~mecanum.allocation.compare_allocations` and
:func:`~mecanum.allocation.closed_loop`. Robot–trailer runs
(:class:`~mecanum.articulated.TrailerRun`, thesis §2.6) have
:func:`plot_trailer_paths` (robot, rod and trailer drawn to scale with
:func:`draw_robot` and :func:`draw_trailer`) and :func:`plot_hitch_angle`.

Every ``plot_<what>(result, *, ax=None)`` draws on the given axes, or on a new
:class:`matplotlib.figure.Figure` when ``ax`` is None, and returns the axes (a
small tuple of axes for multi-panel plots). Figures are built with
:class:`~matplotlib.figure.Figure` directly: no pyplot, no interactive backend,
nothing shown — rendering goes through the Agg canvas that ``savefig`` picks for
PNG, whatever backend a user has chosen. Axes are labelled with units; lines
carry legend labels; robot outlines are drawn at their true size.

Save with :func:`save_figure` (atomic: the complete file or nothing) or get the
PNG bytes with :func:`figure_png`.

Examples
--------
>>> from mecanum.geometry import preset
>>> from mecanum.simulate import simulate_forward
>>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
...                        t_end=10.0, dt=0.5)
>>> ax = plot_path(run)
>>> ax.get_xlabel(), ax.get_ylabel()
('x [m]', 'y [m]')
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from mecanum.articulated import TrailerRun, TrailerSpec
from mecanum.errors import ConfigError, DomainError, ShapeError
from mecanum.geometry import RobotSpec
from mecanum.io.atomic import atomic_write_bytes
from mecanum.simulate import DynamicRun, KinematicRun

__all__ = [
    "DEFAULT_DPI",
    "ENERGY_LABELS",
    "POWER_LABELS",
    "draw_robot",
    "draw_trailer",
    "figure_png",
    "new_figure",
    "plot_allocation",
    "plot_allocation_comparison",
    "plot_currents",
    "plot_energy",
    "plot_hitch_angle",
    "plot_path",
    "plot_paths_compared",
    "plot_pose",
    "plot_power",
    "plot_roller_study",
    "plot_run",
    "plot_swept_path",
    "plot_torques",
    "plot_tracking_error",
    "plot_traction",
    "plot_trailer_paths",
    "plot_voltages",
    "plot_wheel_angles",
    "plot_wheel_rates",
    "robot_outline",
    "save_figure",
    "trailer_outline",
]

#: A run with a path: ``t`` (N,), ``pose`` (N, 3) and ``robot``.
Run = KinematicRun | DynamicRun

#: Resolution of saved figures [dots per inch]: sharp on screen, small files.
DEFAULT_DPI = 110
#: Number of robot outlines along a path when ``outline_every`` is not given (plus the start).
_DEFAULT_OUTLINES = 4
_BODY_COLOR = "0.35"
_WHEEL_COLOR = "0.15"
_ROLLER_COLOR = "tab:orange"
_WHEEL_STYLES = ("-", "--", "-.", ":")
#: Fixed margins of the 2 × 2 run figure (10 × 7.6 in) with a title and a twin ψ axis.
_RUN_MARGINS = dict(left=0.07, right=0.93, bottom=0.065, top=0.9, wspace=0.3, hspace=0.3)
#: Fixed margins of a 1 × 2 row of panels (10 × 4 in) with a title.
ROW_MARGINS = dict(left=0.07, right=0.98, bottom=0.12, top=0.85, wspace=0.22)


def new_figure(
    *, figsize: tuple[float, float] = (6.4, 4.8), layout: str | None = "constrained"
) -> Figure:
    """A new figure on no backend (PNG output through Agg), constrained layout by default.

    Multi-panel figures of fixed design (:func:`plot_run`, :func:`plot_roller_study`)
    use ``layout=None`` and fixed margins instead: constrained layout measures every
    text and would take about half the rendering time.

    Examples
    --------
    >>> new_figure().get_size_inches().tolist()
    [6.4, 4.8]
    """
    return Figure(figsize=figsize, layout=layout)


def _axes(ax: Axes | None) -> Axes:
    return new_figure().add_subplot() if ax is None else ax


def _wheel_label(run_or_robot, i: int) -> str:
    robot = run_or_robot if isinstance(run_or_robot, RobotSpec) else run_or_robot.robot
    return f"{i + 1} ({robot.wheels[i].name})"


# -- robot outline -------------------------------------------------------------------------


def robot_outline(robot: RobotSpec) -> dict[str, np.ndarray]:
    """Body-frame polylines of the robot's outline, wheels and contact rollers [m].

    Returns
    -------
    dict
        ``"body"``: (k + 1, 2) closed polygon through the wheel centres (their convex
        hull, counter-clockwise); ``"wheels"``: (n, 5, 2) closed rectangles 2R long
        along each wheel's rolling direction and R wide; ``"rollers"``: (n, 2, 2)
        segments 1.6R long through each wheel centre along the axis of the roller in
        contact with the ground, s = (sin θ, −cos θ), θ = heading + δ (the
        direction of the wheel constraint, ``docs/conventions.md``).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> robot_outline(preset("thesis"))["body"].round(3).tolist()
    [[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05], [0.1, 0.05]]
    """
    centres = np.array([(w.x, w.y) for w in robot.wheels], dtype=float)
    mid = centres.mean(axis=0)
    hull = _convex_hull(centres)
    order = np.argsort(np.arctan2(hull[:, 1] - mid[1], hull[:, 0] - mid[0]) % (2 * math.pi))
    body = hull[order]
    body = np.vstack([body, body[:1]])
    wheels, rollers = [], []
    for w, c in zip(robot.wheels, centres, strict=True):
        e1 = np.array([math.cos(w.heading), math.sin(w.heading)])
        e2 = np.array([-e1[1], e1[0]])
        a, b = w.radius * e1, 0.5 * w.radius * e2
        wheels.append([c + a + b, c - a + b, c - a - b, c + a - b, c + a + b])
        theta = w.heading + w.roller_angle
        s = np.array([math.sin(theta), -math.cos(theta)]) * 0.8 * w.radius
        rollers.append([c - s, c + s])
    return {"body": body, "wheels": np.array(wheels), "rollers": np.array(rollers)}


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (Andrew's monotone chain) of 2-D points; collinear points dropped."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _to_world(points: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    x, y, psi = (float(v) for v in pose)
    c, s = math.cos(psi), math.sin(psi)
    out = np.empty_like(points)
    out[..., 0] = x + c * points[..., 0] - s * points[..., 1]
    out[..., 1] = y + s * points[..., 0] + c * points[..., 1]
    return out


def draw_robot(
    ax: Axes,
    robot: RobotSpec,
    pose: Sequence[float],
    *,
    alpha: float = 1.0,
    color: str | None = None,
) -> list:
    """Draw the robot at ``pose`` = (x [m], y [m], ψ [rad]) on ``ax``; returns the artists.

    The outline (a line through the wheel centres, in ``color``, default grey), the
    wheels (filled rectangles) and the contact rollers at their angle
    (:func:`robot_outline`). None of the artists has a legend label.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> ax = new_figure().add_subplot()
    >>> len(draw_robot(ax, preset("thesis"), (0.0, 0.0, 0.0)))   # outline, 4 wheels, 4 rollers
    9
    """
    shape = robot_outline(robot)
    body = _to_world(shape["body"], pose)
    artists = ax.plot(
        body[:, 0],
        body[:, 1],
        color=_BODY_COLOR if color is None else color,
        lw=1.0 if color is None else 1.4,
        alpha=alpha,
        label="_robot outline",
        gid="robot-outline",
    )
    for rect in shape["wheels"]:
        patch = Polygon(
            _to_world(rect, pose),
            closed=True,
            facecolor=_WHEEL_COLOR,
            edgecolor="none",
            alpha=alpha,
            gid="robot-wheel",
        )
        ax.add_patch(patch)
        artists.append(patch)
    for seg in shape["rollers"]:
        seg_w = _to_world(seg, pose)
        artists += ax.plot(
            seg_w[:, 0],
            seg_w[:, 1],
            color=_ROLLER_COLOR,
            lw=1.2,
            alpha=alpha,
            label="_roller",
            gid="robot-roller",
        )
    return artists


# -- runs ----------------------------------------------------------------------------------


def _outline_indices(t: np.ndarray, outline_every: float | None) -> list[int]:
    span = float(t[-1] - t[0])
    if span <= 0:
        return [0]
    every = span / _DEFAULT_OUTLINES if outline_every is None else float(outline_every)
    if not (math.isfinite(every) and every > 0):
        raise DomainError(f"outline_every must be > 0 s, got {outline_every}")
    times = t[0] + every * np.arange(math.floor(span / every * (1 + 1e-12)) + 1)
    idx = np.unique(np.clip(np.searchsorted(t, times - 1e-12 * max(span, 1.0)), 0, t.size - 1))
    return [int(i) for i in idx]


def _extent(points: np.ndarray) -> float:
    return float(np.max(np.ptp(points.reshape(-1, 2), axis=0)))


def plot_path(
    run: Run,
    *,
    ax: Axes | None = None,
    outline_every: float | None = None,
    zoom: bool | None = None,
) -> Axes:
    """Path of G in the world frame, with the robot drawn at intervals.

    Parameters
    ----------
    run : KinematicRun or DynamicRun
    ax : Axes, optional
        Where to draw; a new figure if None.
    outline_every : float, optional
        Time between robot outlines [s]; default a quarter of the run (five outlines
        with the start). The outline is drawn at the sample nearest each time.
    zoom : bool, optional
        Limit the view to the path (the robot, drawn to scale, then mostly lies
        outside it; arrows from G show the heading at the outline times). Default:
        zoom when the path spans less than a third of the robot.

    Returns
    -------
    Axes
        The path is the line labelled ``"path of G"`` (its data are ``run.pose[:, 0]``,
        ``run.pose[:, 1]``); the axes have equal scales.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_forward
    >>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
    ...                        t_end=2.0, dt=1.0)
    >>> [ln.get_label() for ln in plot_path(run).get_lines() if not ln.get_label()[0] == "_"]
    ['path of G', 'start', 'end']
    """
    ax = _axes(ax)
    idx = _outline_indices(run.t, outline_every)
    xy = run.pose[:, :2]
    path_size = _extent(xy)
    robot_size = _extent(robot_outline(run.robot)["body"])
    if zoom is None:
        zoom = path_size < robot_size / 3
    for k, i in enumerate(idx):
        draw_robot(ax, run.robot, run.pose[i], alpha=0.35 + 0.65 * (k + 1) / len(idx))
    ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=1.8, label="path of G")
    ax.plot(xy[:1, 0], xy[:1, 1], "o", color="tab:green", label="start")
    ax.plot(xy[-1:, 0], xy[-1:, 1], "s", color="tab:red", label="end")
    every = (run.t[idx[1]] - run.t[idx[0]]) if len(idx) > 1 else 0.0
    title = f"path of G (robot drawn every {every:.3g} s)"
    if zoom:
        pad = 0.08 * max(path_size, 1e-12)
        lo, hi = xy.min(axis=0) - pad, xy.max(axis=0) + pad
        span = max(hi - lo)
        centre = (lo + hi) / 2
        ax.set_xlim(centre[0] - span / 2, centre[0] + span / 2)
        ax.set_ylim(centre[1] - span / 2, centre[1] + span / 2)
        length = 0.12 * span
        psi = run.pose[idx, 2]
        ax.quiver(
            xy[idx, 0],
            xy[idx, 1],
            length * np.cos(psi),
            length * np.sin(psi),
            angles="xy",
            scale_units="xy",
            scale=1,
            color="0.3",
            width=0.004,
            label="heading",
            gid="heading",
        )
        title = (
            f"path of G, zoomed: the {robot_size:.3g} m robot is outside the view\n"
            f"(heading arrows every {every:.3g} s)"
        )
        ax.set_aspect("equal", adjustable="box")
    else:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize="medium")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


#: A heading that varies less than this over a run is drawn on a ±10 mrad axis, so that
#: round-off (1e-16 rad) is not magnified into wiggles [rad].
_FLAT_HEADING = 1e-6


def _plot_per_wheel(
    run: Run, data: np.ndarray, ax: Axes | None, symbol: str, unit: str, title: str
) -> Axes:
    ax = _axes(ax)
    known = set(getattr(run, "known", None) or ())
    for i in range(data.shape[1]):
        tag = " (given)" if i in known else ""
        # Distinct dashes: symmetric motions make wheels coincide (1 = 4, 2 = 3).
        ax.plot(
            run.t,
            data[:, i],
            lw=2.2 - 0.35 * (i % 4),
            ls=_WHEEL_STYLES[i % 4],
            label=f"{symbol}{_wheel_label(run, i)}{tag}",
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{symbol} [{unit}]")
    ax.set_title(title)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_wheel_angles(run: Run, *, ax: Axes | None = None) -> Axes:
    """Wheel angles φ_i(t) [rad], one line per wheel labelled ``φ<i> (<name>)``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_forward
    >>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
    ...                        t_end=2.0, dt=1.0)
    >>> plot_wheel_angles(run).get_ylabel()
    'φ [rad]'
    """
    return _plot_per_wheel(run, run.wheel_angles, ax, "φ", "rad", "wheel angles")


def plot_wheel_rates(run: Run, *, ax: Axes | None = None) -> Axes:
    """Wheel rates φ̇_i(t) [rad/s], one line per wheel; given (known) wheels are marked.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_forward
    >>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
    ...                        t_end=2.0, dt=1.0)
    >>> [ln.get_label() for ln in plot_wheel_rates(run).get_lines()][3]
    'φ̇4 (rear_right)'
    """
    ax = _plot_per_wheel(run, run.wheel_rates, ax, "φ̇", "rad/s", "wheel rates")
    ax.set_ylabel("φ̇ [rad/s]")
    return ax


def plot_pose(run: Run, *, ax: Axes | None = None) -> tuple[Axes, Axes]:
    """x(t), y(t) [m] on ``ax`` and ψ(t) [rad] on a twin axis at the right.

    Returns
    -------
    (Axes, Axes)
        The position axes (lines ``"x"``, ``"y"``) and the heading axes (line ``"ψ"``).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_forward
    >>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
    ...                        t_end=2.0, dt=1.0)
    >>> ax, ax_psi = plot_pose(run)
    >>> ax.get_ylabel(), ax_psi.get_ylabel()
    ('x, y [m]', 'ψ [rad]')
    """
    ax = _axes(ax)
    ax.plot(run.t, run.pose[:, 0], color="tab:blue", lw=1.5, label="x")
    ax.plot(run.t, run.pose[:, 1], color="tab:green", lw=1.5, label="y")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x, y [m]")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax_psi = ax.twinx()
    ax_psi.plot(run.t, run.pose[:, 2], color="tab:red", lw=1.2, ls="--", label="ψ")
    ax_psi.set_ylabel("ψ [rad]")
    psi = run.pose[:, 2]
    if np.ptp(psi) < _FLAT_HEADING:
        mid = float(np.mean(psi))
        ax_psi.set_ylim(mid - 0.01, mid + 0.01)
    lines = ax.get_lines() + ax_psi.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="best", fontsize="small")
    ax.set_title("pose of G")
    return ax, ax_psi


def plot_run(
    run: Run,
    *,
    title: str | None = None,
    outline_every: float | None = None,
    figsize: tuple[float, float] = (10.0, 7.6),
) -> Figure:
    """Four panels of a run: path with the robot, pose, wheel angles, wheel rates.

    Returns
    -------
    Figure
        Axes in reading order: path, pose (with its ψ twin last), angles, rates.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_forward
    >>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
    ...                        t_end=2.0, dt=1.0)
    >>> len(plot_run(run, title="Fig 2.4").axes)
    5
    """
    fig = new_figure(figsize=figsize, layout=None)
    fig.subplots_adjust(**_RUN_MARGINS)
    (a_path, a_pose), (a_ang, a_rate) = fig.subplots(2, 2)
    plot_path(run, ax=a_path, outline_every=outline_every)
    plot_pose(run, ax=a_pose)
    plot_wheel_angles(run, ax=a_ang)
    plot_wheel_rates(run, ax=a_rate)
    if title:
        fig.suptitle(title)
    return fig


# -- dynamic runs --------------------------------------------------------------------------


def plot_torques(run: DynamicRun, *, ax: Axes | None = None) -> Axes:
    """Wheel torques M_i(t) [N·m] of a dynamic run, one line per wheel ``M<i> (<name>)``.

    Positive torques drive the wheel forward. For a voltage-driven run these are the
    motors' output torques η N (C_u U − C_v N φ̇).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_dynamics
    >>> run = simulate_dynamics(preset("thesis"), torques=[lambda t: 1e-3 + 0 * t] * 4,
    ...                         t_end=1.0, dt=0.5)
    >>> ax = plot_torques(run)
    >>> ax.get_ylabel(), ax.get_lines()[0].get_label()
    ('M [N·m]', 'M1 (front_left)')
    """
    return _plot_per_wheel(run, run.torques, ax, "M", "N·m", "wheel torques")


def plot_traction(run: DynamicRun, *, ax: Axes | None = None) -> Axes:
    """Traction forces λ_i(t) [N]: the ground's force on wheel i along its roller axis.

    One line per wheel, ``λ<i> (<name>)``; (D9) of ``docs/theory/dynamics.md``. The
    no-slip model holds while |λ_i| ≤ μ N_i (:mod:`mecanum.dynamics.traction`).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_dynamics
    >>> run = simulate_dynamics(preset("thesis"), torques=[lambda t: 1e-3 + 0 * t] * 4,
    ...                         t_end=1.0, dt=0.5)
    >>> plot_traction(run).get_ylabel()
    'λ [N]'
    """
    return _plot_per_wheel(run, run.traction, ax, "λ", "N", "traction along the roller axes")


#: Legend labels of :func:`plot_energy`.
ENERGY_LABELS = {
    "kinetic": "ΔT = T − T(0)",
    "work": "W = ∫ Σ M_i φ̇_i dt",
    "electrical": "E = ∫ Σ U_i I_i dt",
    "copper": "copper loss ∫ Σ R_a I_i² dt",
}


def plot_energy(
    run, *, ax: Axes | None = None, label_prefix: str = "", color: str | None = None
) -> Axes:
    """The power balance of a run: kinetic energy gained ΔT(t) against input work W(t) [J].

    (D8) of ``docs/theory/dynamics.md``: along an exact solution T(t) − T(0) = W(t)
    = ∫₀ᵗ Σ M_i φ̇_i dt, so the two lines coincide; a gap is energy the equations
    created (or lost). Where the run has motors, the electrical energy drawn,
    E(t) = ∫ Σ U_i I_i dt, is drawn as well (E − W is the copper loss), and where the
    run carries it (an :class:`~mecanum.allocation.AllocationResult`), the copper loss
    ∫ Σ R_a I_i² dt itself.

    Parameters
    ----------
    run : DynamicRun, PrintedRun or AllocationResult
        Anything with ``t`` (N,), ``kinetic_energy`` (N,) and ``input_work`` (N,) [J];
        ``electrical_energy`` and ``copper_energy`` (N,) [J] are drawn when present and
        not None.
    ax : Axes, optional
    label_prefix : str
        Put in front of every legend label (to tell runs apart in one axes).
    color : str, optional
        One colour for all lines of this run (they differ by dashes); default the
        axes' colour cycle.

    Returns
    -------
    Axes
        Lines labelled ``label_prefix + ENERGY_LABELS[key]`` for ``"kinetic"`` (data
        ``kinetic_energy − kinetic_energy[0]``), ``"work"`` (``input_work``) and, where
        present, ``"electrical"`` and ``"copper"``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_dynamics
    >>> run = simulate_dynamics(preset("thesis"), torques=[lambda t: 1e-3 + 0 * t] * 4,
    ...                         t_end=1.0, dt=0.5)
    >>> ax = plot_energy(run)                  # the preset has motors: E is drawn too
    >>> ax.get_ylabel(), [ln.get_label() for ln in ax.get_lines()]
    ('energy [J]', ['ΔT = T − T(0)', 'W = ∫ Σ M_i φ̇_i dt', 'E = ∫ Σ U_i I_i dt'])
    """
    ax = _axes(ax)
    t = np.asarray(run.t)
    ke = np.asarray(run.kinetic_energy)
    style = {} if color is None else {"color": color}
    ax.plot(t, ke - ke[0], lw=2.4, label=label_prefix + ENERGY_LABELS["kinetic"], **style)
    ax.plot(t, run.input_work, lw=1.4, ls="--", label=label_prefix + ENERGY_LABELS["work"], **style)
    electrical = getattr(run, "electrical_energy", None)
    if electrical is not None:
        ax.plot(
            t,
            electrical,
            lw=1.4,
            ls="-.",
            label=label_prefix + ENERGY_LABELS["electrical"],
            **style,
        )
    copper = getattr(run, "copper_energy", None)
    if copper is not None:
        ax.plot(t, copper, lw=1.2, ls=":", label=label_prefix + ENERGY_LABELS["copper"], **style)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_title("power balance")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_paths_compared(
    runs: Sequence,
    labels: Sequence[str],
    *,
    ax: Axes | None = None,
    draw_robots: bool = True,
    heading_every: float | None = None,
) -> Axes:
    """Paths of G of several runs in one axes, to compare them.

    Parameters
    ----------
    runs : sequence of runs
        Anything with ``t`` (N,) [s], ``pose`` (N, 3) [m, m, rad] and ``robot``
        (:class:`~mecanum.simulate.KinematicRun`, :class:`~mecanum.simulate.DynamicRun`,
        :class:`~mecanum.dynamics.printed.PrintedRun`).
    labels : sequence of str
        One legend label per run.
    ax : Axes, optional
    draw_robots : bool, default True
        Draw each robot, to scale, at its final pose (outline in the run's colour)
        and, once, at the first run's start. Turn off when the robot is large
        against the paths.
    heading_every : float, optional
        Time between heading arrows along each path [s] (arrows from G along the
        body x axis, in the run's colour, gid ``"heading"``); none if None.

    Returns
    -------
    Axes
        Path ``k`` is the line labelled ``labels[k]`` (data ``runs[k].pose[:, 0]``,
        ``runs[k].pose[:, 1]``); equal scales.

    Raises
    ------
    ShapeError
        If ``runs`` is empty or ``labels`` does not have one label per run.
    DomainError
        If ``heading_every`` is not > 0.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.simulate import simulate_forward
    >>> runs = [simulate_forward(preset("thesis"), [lambda t: 0 * t + a, lambda t: 0 * t + 1,
    ...                                             lambda t: 0 * t + 1], t_end=2.0, dt=1.0)
    ...         for a in (0.0, 0.5)]
    >>> ax = plot_paths_compared(runs, ["a", "b"])
    >>> [ln.get_label() for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    ['a', 'b', 'start']
    """
    runs, labels = list(runs), [str(x) for x in labels]
    if not runs or len(labels) != len(runs):
        raise ShapeError(
            f"plot_paths_compared needs one label per run, got {len(runs)} run(s) and "
            f"{len(labels)} label(s)"
        )
    ax = _axes(ax)
    if draw_robots:
        draw_robot(ax, runs[0].robot, runs[0].pose[0], alpha=0.35)
    span = max(_extent(np.asarray(run.pose)[:, :2]) for run in runs)
    colors = ("tab:red", "tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown")
    styles = ("-", "--", "-.", ":")
    for k, (run, label) in enumerate(zip(runs, labels, strict=True)):
        color = colors[k % len(colors)]
        pose = np.asarray(run.pose)
        ax.plot(pose[:, 0], pose[:, 1], color=color, lw=2.0, ls=styles[k % 4], label=label)
        ax.plot(pose[-1:, 0], pose[-1:, 1], "s", color=color, label=f"_end of {label}")
        if draw_robots:
            draw_robot(ax, run.robot, pose[-1], alpha=0.8, color=color)
        if heading_every is not None:
            idx = _outline_indices(np.asarray(run.t), heading_every)
            length = 0.07 * max(span, 1e-12)
            ax.quiver(
                pose[idx, 0],
                pose[idx, 1],
                length * np.cos(pose[idx, 2]),
                length * np.sin(pose[idx, 2]),
                angles="xy",
                scale_units="xy",
                scale=1,
                color=color,
                width=0.004,
                gid="heading",
            )
    start = np.asarray(runs[0].pose)[0]
    ax.plot([start[0]], [start[1]], "o", color="k", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    parts = []
    if draw_robots:
        parts.append("robot at the end of each run")
    if heading_every is not None:
        parts.append(f"heading arrows every {heading_every:.3g} s")
    ax.set_title("paths of G" + (f" ({', '.join(parts)})" if parts else ""))
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


# -- allocations (thesis §2.5) ---------------------------------------------------------------


def _motor_array(run, name: str, what: str) -> np.ndarray:
    data = getattr(run, name, None)
    if data is None:
        raise ConfigError(
            f"robot {run.robot.name!r}: the run has no {what} (no motor on the wheels): "
            "add [motor] to the robot file"
        )
    return np.asarray(data)


def plot_voltages(run, *, ax: Axes | None = None, limit: float | None = None) -> Axes:
    """Motor voltages U_i(t) [V], one line per wheel ``U<i> (<name>)``.

    Parameters
    ----------
    run : DynamicRun or AllocationResult
        Anything with ``t`` (N,) [s], ``robot`` and ``voltages`` (N, n) [V].
    ax : Axes, optional
    limit : float, optional
        U_max [V]: dashed lines at ±U_max, the upper one labelled ``"±U_max = <limit> V"``
        (both with gid ``"limit"``).

    Returns
    -------
    Axes

    Raises
    ------
    ConfigError
        If the run has no voltages (a robot without motors).

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.allocation import allocate
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import diagonal_line
    >>> res = allocate(preset("thesis"), diagonal_line(1.0), np.linspace(0.0, 1.0, 3))
    >>> ax = plot_voltages(res, limit=6.0)
    >>> ax.get_ylabel(), [ln.get_label() for ln in ax.get_lines()][-2:]
    ('U [V]', ['±U_max = 6 V', '_lower limit'])
    """
    volts = _motor_array(run, "voltages", "voltages")
    ax = _plot_per_wheel(run, volts, ax, "U", "V", "motor voltages")
    if limit is not None:
        lim = float(limit)
        if not (math.isfinite(lim) and lim > 0):
            raise DomainError(f"limit must be a voltage > 0, got {limit}")
        ax.axhline(lim, color="tab:red", lw=1.0, ls="--", label=f"±U_max = {lim:g} V", gid="limit")
        ax.axhline(-lim, color="tab:red", lw=1.0, ls="--", label="_lower limit", gid="limit")
        ax.legend(loc="best", fontsize="small")
    return ax


def plot_currents(run, *, ax: Axes | None = None) -> Axes:
    """Armature currents I_i(t) [A], one line per wheel ``I<i> (<name>)``.

    ``run`` is anything with ``t``, ``robot`` and ``currents`` (N, n) [A]
    (:class:`~mecanum.simulate.DynamicRun`, :class:`~mecanum.allocation.AllocationResult`);
    :class:`~mecanum.errors.ConfigError` without motors.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.allocation import allocate
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 3))
    >>> plot_currents(res).get_lines()[0].get_label()
    'I1 (front_left)'
    """
    return _plot_per_wheel(
        run, _motor_array(run, "currents", "currents"), ax, "I", "A", "motor currents"
    )


#: Legend labels of :func:`plot_power`.
POWER_LABELS = {
    "electrical": "P_el = Σ U_i I_i",
    "copper": "copper loss Σ R_a I_i²",
    "mechanical": "P_mech = Σ M_i φ̇_i",
}


def plot_power(result, *, ax: Axes | None = None) -> Axes:
    """Electrical power, copper loss and mechanical power of an allocation against t [W].

    ``docs/theory/allocation.md`` (A7): P_el = copper loss + Σ (k_e/(η k_t)) M_i φ̇_i, so
    for ideal motors (k_t = k_e, η = 1) the gap between the first two lines is P_mech.

    Parameters
    ----------
    result : AllocationResult
        Anything with ``t`` (N,) [s], ``mechanical_power`` (N,) [W] and, with motors,
        ``electrical_power`` and ``copper_loss`` (N,) [W].
    ax : Axes, optional

    Returns
    -------
    Axes
        Lines labelled ``POWER_LABELS[key]`` for ``"electrical"`` and ``"copper"`` (with
        motors) and ``"mechanical"``.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.allocation import allocate
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 3))
    >>> [ln.get_label() for ln in plot_power(res).get_lines()]
    ['P_el = Σ U_i I_i', 'copper loss Σ R_a I_i²', 'P_mech = Σ M_i φ̇_i']
    """
    ax = _axes(ax)
    t = np.asarray(result.t)
    p_el = getattr(result, "electrical_power", None)
    copper = getattr(result, "copper_loss", None)
    if p_el is not None:
        ax.plot(t, p_el, color="tab:blue", lw=2.2, label=POWER_LABELS["electrical"])
    if copper is not None:
        ax.plot(t, copper, color="tab:orange", lw=1.4, ls="--", label=POWER_LABELS["copper"])
    ax.plot(
        t, result.mechanical_power, color="tab:green", lw=1.4, ls="-.",
        label=POWER_LABELS["mechanical"],
    )  # fmt: skip
    ax.set_xlabel("t [s]")
    ax.set_ylabel("power [W]")
    ax.set_title("power")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_allocation(
    result,
    *,
    title: str | None = None,
    limit: float | None = None,
    figsize: tuple[float, float] = (14.0, 7.4),
) -> Figure:
    """The panels of an allocation: torques, voltages, currents, wheel rates, power, energy.

    Parameters
    ----------
    result : AllocationResult
    title : str, optional
        Figure title.
    limit : float, optional
        U_max [V] drawn on the voltage panel (:func:`plot_voltages`).
    figsize : (float, float)
        Inches.

    Returns
    -------
    Figure
        Axes in reading order: torques, voltages, currents, wheel rates, power, energy
        (2 × 3); without motors torques, wheel rates, power, energy (2 × 2).

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.allocation import allocate
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 5))
    >>> [ax.get_ylabel() for ax in plot_allocation(res, limit=6.0).axes]
    ['M [N·m]', 'U [V]', 'I [A]', 'φ̇ [rad/s]', 'power [W]', 'energy [J]']
    """
    motors = getattr(result, "voltages", None) is not None
    fig = new_figure(figsize=figsize, layout=None)
    fig.subplots_adjust(
        left=0.06, right=0.98, bottom=0.07, top=0.9 if title else 0.95, wspace=0.28, hspace=0.35
    )
    if motors:
        (a_tq, a_u, a_i), (a_rate, a_p, a_e) = fig.subplots(2, 3)
    else:
        (a_tq, a_rate), (a_p, a_e) = fig.subplots(2, 2)
    plot_torques(result, ax=a_tq)
    if motors:
        plot_voltages(result, ax=a_u, limit=limit)
        plot_currents(result, ax=a_i)
    plot_wheel_rates(result, ax=a_rate)
    plot_power(result, ax=a_p)
    plot_energy(result, ax=a_e)
    a_e.set_title("energy")
    if title:
        fig.suptitle(title)
    return fig


def plot_allocation_comparison(comparison, *, ax: Axes | None = None) -> Axes:
    """The allocations of :func:`~mecanum.allocation.compare_allocations` side by side.

    One horizontal bar per allocation, in the comparison's order (min-norm at the top):
    the copper-loss energy ∫ Σ R_a I² dt [J] with motors, else Σ ∫ τ² dt [N²·m²·s], each
    annotated with its ratio to the minimum-norm allocation.

    Parameters
    ----------
    comparison : AllocationComparison
    ax : Axes, optional

    Returns
    -------
    Axes
        The bars are ``ax.patches`` in row order (widths the energies), with gid
        ``"allocation-bar"``; the y tick labels are the allocation names.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.allocation import compare_allocations
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> cmp = compare_allocations(preset("thesis"), thesis_lissajous(), np.linspace(0, 6.3, 64))
    >>> ax = plot_allocation_comparison(cmp)
    >>> [t.get_text() for t in ax.get_yticklabels()][:2], ax.get_xlabel()
    (['min-norm', 'proportional'], 'copper loss ∫ Σ R_a I² dt [J]')
    """
    rows = list(comparison.rows)
    if not rows:
        raise ShapeError("plot_allocation_comparison needs at least one allocation")
    motors = rows[0].copper_energy is not None
    values = np.array([r.copper_energy if motors else r.torque_cost for r in rows], dtype=float)
    ax = _axes(ax)
    y = np.arange(len(rows))
    colors = ["tab:green" if k == 0 else "tab:blue" for k in range(len(rows))]
    bars = ax.barh(y, values, color=colors, height=0.6)
    for bar in bars:
        bar.set_gid("allocation-bar")
    base = values[0]
    for k, v in enumerate(values):
        text = f"{v:.5g}" + (f"  ({v / base:.3f}×)" if base > 0 else "")
        ax.text(v, k, "  " + text, va="center", ha="left", fontsize="small")
    ax.set_yticks(y, [r.name for r in rows])
    ax.invert_yaxis()
    ax.set_xlim(0, 1.35 * max(float(values.max()), 1e-300))
    ax.set_xlabel("copper loss ∫ Σ R_a I² dt [J]" if motors else "Σ ∫ τ² dt [N²·m²·s]")
    ax.set_title("energy of each allocation (ratio to min-norm)")
    ax.grid(True, axis="x", lw=0.4, alpha=0.5)
    return ax


def plot_tracking_error(
    loop, *, ax: Axes | None = None, label: str | None = None, color: str | None = None
) -> Axes:
    """Closed-loop position error |Δ(x, y)|(t) [m] on a log scale.

    Parameters
    ----------
    loop : ClosedLoopResult
        :func:`mecanum.allocation.closed_loop`: ``run.t`` (N,) [s] and
        ``position_error`` (N,) [m].
    ax : Axes, optional
    label : str, optional
        Legend label; default ``"<drive> drive"``.
    color : str, optional

    Returns
    -------
    Axes
        The line (data ``loop.position_error``, exact zeros left out: the log scale
        cannot show them) labelled ``label``.

    Examples
    --------
    >>> import numpy as np
    >>> from mecanum.allocation import allocate, closed_loop
    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import thesis_lissajous
    >>> res = allocate(preset("thesis"), thesis_lissajous(), np.linspace(0.0, 1.0, 11))
    >>> ax = plot_tracking_error(closed_loop(preset("thesis"), res))
    >>> ax.get_yscale(), ax.get_lines()[0].get_label()
    ('log', 'torque drive')
    """
    ax = _axes(ax)
    err = np.asarray(loop.position_error, dtype=float)
    shown = np.where(err > 0, err, np.nan)
    style = {} if color is None else {"color": color}
    ax.plot(loop.run.t, shown, lw=1.4, label=f"{loop.drive} drive" if label is None else label,
            **style)  # fmt: skip
    ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error |Δ(x, y)| [m]")
    ax.set_title("closed loop: tracking error")
    ax.grid(True, which="both", lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


# -- the roller-angle study ----------------------------------------------------------------


def plot_roller_study(result, *, axes: Sequence[Axes] | None = None) -> tuple[Axes, Axes]:
    """The roller-angle study (:func:`mecanum.studies.roller_angle.roller_study`).

    Left: peak and RMS wheel rates needed to follow the study trajectory, against δ.
    Right: Table 2.1 — printed x(10) = y(10) beside the model's x(10) and y(10) for
    the printed inputs, and the body-frame forward distance R a2 t²/4, against δ.

    Parameters
    ----------
    result : RollerStudyResult
    axes : two Axes, optional
        Where to draw; a new figure with two panels if None.

    Returns
    -------
    (Axes, Axes)
        Rates panel (lines ``"peak |φ̇|"``, ``"RMS φ̇"``, one ``"peak |φ̇<i>|"`` per wheel)
        and replay panel (lines ``"printed x = y"``, ``"model x(10 s)"``,
        ``"model y(10 s)"``, ``"body forward R·a2·t²/4"``); lengths in mm.

    Examples
    --------
    >>> from mecanum.studies.roller_angle import roller_study
    >>> a, b = plot_roller_study(roller_study(deltas_deg=[30.0, 45.0, 60.0], dt=1.0))
    >>> a.get_xlabel(), b.get_ylabel()
    ('roller angle δ [deg]', 'position at t = 10 s [mm]')
    """
    if axes is None:
        fig = new_figure(figsize=(10.0, 4.2), layout=None)
        fig.subplots_adjust(**ROW_MARGINS)
        a_rates, a_replay = fig.subplots(1, 2)
    else:
        a_rates, a_replay = axes
    rt, rp = result.rates, result.replay
    d = rt.delta_deg
    a_rates.plot(d, rt.peak_overall, "o-", color="tab:red", lw=1.8, label="peak |φ̇|")
    a_rates.plot(d, rt.rms_overall, "s-", color="tab:blue", lw=1.8, label="RMS φ̇")
    for i in range(rt.peak.shape[1]):
        a_rates.plot(d, rt.peak[:, i], lw=0.8, ls=":", label=f"peak |φ̇{i + 1}|")
    a_rates.set_xlabel("roller angle δ [deg]")
    a_rates.set_ylabel("wheel rate [rad/s]")
    a_rates.set_title("rates needed to follow the trajectory", fontsize="medium")
    a_rates.grid(True, lw=0.4, alpha=0.5)
    a_rates.legend(loc="best", fontsize="small")
    mm = 1e3
    a_replay.plot(rp.delta_deg, rp.printed_x_end * mm, "kD", label="printed x = y")
    a_replay.plot(rp.delta_deg, rp.x_end * mm, "o-", color="tab:blue", label="model x(10 s)")
    a_replay.plot(rp.delta_deg, rp.y_end * mm, "s-", color="tab:green", label="model y(10 s)")
    a_replay.plot(
        rp.delta_deg, rp.body_forward * mm, "--", color="0.4", label="body forward R·a2·t²/4"
    )
    a_replay.set_xlabel("roller angle δ [deg]")
    a_replay.set_ylabel("position at t = 10 s [mm]")
    a_replay.set_title("Table 2.1 inputs through the model", fontsize="medium")
    a_replay.grid(True, lw=0.4, alpha=0.5)
    a_replay.legend(loc="best", fontsize="small")
    return a_rates, a_replay


# -- robot and trailer (thesis §2.6) ---------------------------------------------------------

_TRAILER_COLOR = "tab:purple"
_TRAILER_WHEEL_COLOR = "0.45"
_ROD_COLOR = "0.2"


def trailer_outline(trailer: TrailerSpec) -> dict[str, np.ndarray]:
    """Trailer-frame polylines of the trailer's axle, wheels, rollers and joint [m].

    The trailer frame has its origin at the trailer centre T and its x axis along the
    heading e1(θ) (``docs/theory/trailers.md`` (T1)); wheel 5 (left) sits at (0, p),
    wheel 6 (right) at (0, −p).

    Returns
    -------
    dict
        ``"axle"``: (2, 2), wheel 5 centre then wheel 6 centre; ``"wheels"``: (2, 5, 2)
        closed rectangles 2R_t long along e1 and 0.35 R_t wide (a drawing: the spec has
        no wheel width); ``"rollers"``: (2, 2, 2) segments
        1.2R_t long along each ground roller's axis (sin δ, −cos δ) for a Mecanum trailer,
        shape (0, 2, 2) for conventional wheels; ``"joint"``: (2,), the rod's joint
        J = (c, 0).

    Examples
    --------
    >>> from mecanum.articulated import TrailerSpec
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="fixed")
    >>> shape = trailer_outline(tr)
    >>> shape["axle"].tolist(), shape["rollers"].shape
    ([[0.0, 0.1], [0.0, -0.1]], (0, 2, 2))
    """
    p, r = float(trailer.half_track), float(trailer.wheel_radius)
    axle = np.array([[0.0, p], [0.0, -p]])
    wheels, rollers = [], []
    deltas = trailer.roller_angles if trailer.wheel_type == "mecanum" else None
    for k, c in enumerate(axle):
        a, b = np.array([r, 0.0]), np.array([0.0, 0.175 * r])
        wheels.append([c + a + b, c - a + b, c - a - b, c + a - b, c + a + b])
        if deltas is not None:
            s = np.array([math.sin(deltas[k]), -math.cos(deltas[k])]) * 0.6 * r
            rollers.append([c - s, c + s])
    return {
        "axle": axle,
        "wheels": np.array(wheels),
        "rollers": np.array(rollers).reshape(-1, 2, 2),
        "joint": np.array([float(trailer.trailer_hitch), 0.0]),
    }


def draw_trailer(
    ax: Axes,
    trailer: TrailerSpec,
    pose: Sequence[float],
    *,
    alpha: float = 1.0,
    color: str | None = None,
) -> list:
    """Draw the trailer at ``pose`` = (x_T [m], y_T [m], θ [rad]) on ``ax``; returns the artists.

    The axle between the wheel centres (gid ``"trailer-axle"``, in ``color``, default
    purple), a line from T to the joint J when the joint is off the axle, the wheels
    (filled rectangles, gid ``"trailer-wheel"``) and, for a Mecanum trailer, the ground
    rollers at their angle (gid ``"trailer-roller"``), all drawn to scale
    (:func:`trailer_outline`). None of the artists has a legend label.

    Examples
    --------
    >>> from mecanum.articulated import TrailerSpec
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="mecanum", roller_angles=(0.785, -0.785), joint="fixed")
    >>> len(draw_trailer(new_figure().add_subplot(), tr, (0.0, 0.0, 0.0)))  # axle, 2 + 2
    5
    """
    shape = trailer_outline(trailer)
    col = _TRAILER_COLOR if color is None else color
    axle = _to_world(shape["axle"], pose)
    artists = ax.plot(
        axle[:, 0],
        axle[:, 1],
        color=col,
        lw=2.0,
        alpha=alpha,
        label="_trailer axle",
        gid="trailer-axle",
    )
    if shape["joint"][0] != 0.0:
        arm = _to_world(np.array([[0.0, 0.0], shape["joint"]]), pose)
        artists += ax.plot(
            arm[:, 0],
            arm[:, 1],
            color=col,
            lw=1.4,
            alpha=alpha,
            label="_trailer arm",
            gid="trailer-arm",
        )
    for rect in shape["wheels"]:
        patch = Polygon(
            _to_world(rect, pose),
            closed=True,
            facecolor=_TRAILER_WHEEL_COLOR,
            edgecolor="none",
            alpha=alpha,
            gid="trailer-wheel",
        )
        ax.add_patch(patch)
        artists.append(patch)
    for seg in shape["rollers"]:
        seg_w = _to_world(seg, pose)
        artists += ax.plot(
            seg_w[:, 0],
            seg_w[:, 1],
            color=_ROLLER_COLOR,
            lw=1.2,
            alpha=alpha,
            label="_trailer roller",
            gid="trailer-roller",
        )
    return artists


def _rod_ends(run: TrailerRun, i: int) -> np.ndarray:
    """(H, J) of sample i [m]: the robot hitch and the rod's joint on the trailer, (T1)."""
    x, y, psi = (float(v) for v in run.pose[i])
    hx, hy = (float(v) for v in run.trailer.robot_hitch)
    c, s = math.cos(psi), math.sin(psi)
    h = np.array([x + c * hx - s * hy, y + s * hx + c * hy])
    th = float(run.theta[i])
    j = run.trailer_centre[i] + float(run.trailer.trailer_hitch) * np.array(
        [math.cos(th), math.sin(th)]
    )
    return np.array([h, j])


def plot_trailer_paths(
    run: TrailerRun, *, ax: Axes | None = None, outline_every: float | None = None
) -> Axes:
    """Paths of the robot's G and the trailer's T, with robot, rod and trailer at intervals.

    Parameters
    ----------
    run : TrailerRun
        From :func:`mecanum.articulated.simulate_trailer`.
    ax : Axes, optional
        Where to draw; a new figure if None.
    outline_every : float, optional
        Time between drawings of the whole system [s]; default a quarter of the run
        (five drawings with the start), at the sample nearest each time.

    Returns
    -------
    Axes
        Lines ``"path of G (robot)"`` (data ``run.pose[:, 0]``, ``run.pose[:, 1]``) and
        ``"path of T (trailer)"`` (``run.trailer_centre``); one rod per drawing from the
        robot hitch H to the joint J (gid ``"rod"``, the first labelled ``"rod"``), robot
        (:func:`draw_robot`) and trailer (:func:`draw_trailer`) to scale; equal scales.

    Raises
    ------
    DomainError
        If ``outline_every`` is not > 0.

    Examples
    --------
    >>> from mecanum.articulated import TrailerSpec, simulate_trailer
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="fixed")
    >>> run = simulate_trailer(preset("thesis"), tr, [lambda t: 0.5 * t] * 3, known=(0, 1, 2),
    ...                        t_end=10.0, dt=5.0, theta0=0.5)
    >>> ax = plot_trailer_paths(run)
    >>> [ln.get_label() for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    ['rod', 'path of G (robot)', 'path of T (trailer)', 'start', 'end']
    """
    ax = _axes(ax)
    idx = _outline_indices(run.t, outline_every)
    for k, i in enumerate(idx):
        alpha = 0.3 + 0.7 * (k + 1) / len(idx)
        draw_robot(ax, run.robot, run.pose[i], alpha=alpha)
        draw_trailer(ax, run.trailer, (*run.trailer_centre[i], float(run.theta[i])), alpha=alpha)
        ends = _rod_ends(run, i)
        ax.plot(
            ends[:, 0],
            ends[:, 1],
            color=_ROD_COLOR,
            lw=1.6,
            alpha=alpha,
            marker="o",
            ms=3,
            label="rod" if k == 0 else "_rod",
            gid="rod",
        )
    g, tc = run.pose[:, :2], run.trailer_centre
    ax.plot(g[:, 0], g[:, 1], color="tab:blue", lw=1.8, label="path of G (robot)")
    ax.plot(tc[:, 0], tc[:, 1], color=_TRAILER_COLOR, lw=1.8, ls="--", label="path of T (trailer)")
    ax.plot([g[0, 0], tc[0, 0]], [g[0, 1], tc[0, 1]], "o", color="tab:green", label="start")
    ax.plot([g[-1, 0], tc[-1, 0]], [g[-1, 1], tc[-1, 1]], "s", color="tab:red", label="end")
    every = (run.t[idx[1]] - run.t[idx[0]]) if len(idx) > 1 else 0.0
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"robot, rod and trailer (drawn every {every:.3g} s)", fontsize="medium")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


def _continuous_angle(a: np.ndarray) -> np.ndarray:
    """``a`` unwrapped, shifted so that it starts in (−π, π] [rad]."""
    a = np.unwrap(np.asarray(a, dtype=float))
    return a - 2 * math.pi * math.ceil((a[0] - math.pi) / (2 * math.pi))


def plot_hitch_angle(
    run: TrailerRun,
    *,
    ax: Axes | None = None,
    degrees: bool = True,
    reference: Sequence[tuple[float, str]] = (),
    label_prefix: str = "",
    color: str | None = None,
) -> Axes:
    """The articulation of a robot–trailer run against time.

    The rod against the robot, β − ψ (0 when the rod trails straight behind; θ − ψ for a
    fixed rod–trailer joint, β = θ), and for a free joint the rod against the trailer,
    β − θ (0 when trailer and rod are aligned, ±90° with the rod along the axle), as
    ``TrailerSpec.hitch_angle_limit`` measures them, continuous (unwrapped) from a start
    in (−180°, 180°].

    Parameters
    ----------
    run : TrailerRun
    ax : Axes, optional
    degrees : bool, default True
        Angles in degrees, else radians.
    reference : sequence of (float, str)
        Horizontal reference lines: (angle [rad], legend label), e.g. a singular value.
    label_prefix : str
        Put before every line label (to tell several runs apart in one axes).
    color : str, optional
        Colour of this run's lines (robot hitch solid, trailer joint dashed).

    Returns
    -------
    Axes
        Lines ``prefix + "β − ψ (robot hitch)"`` (or ``"θ − ψ (robot hitch, β = θ)"``),
        ``prefix + "β − θ (trailer joint)"`` (free joint), one per reference, and
        ``"hitch-angle limit"`` (±limit) when the trailer has one.

    Examples
    --------
    >>> from mecanum.articulated import TrailerSpec, simulate_trailer
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="free")
    >>> run = simulate_trailer(preset("thesis"), tr, [lambda t: 0.5 * t] * 3 + [lambda t: 0 * t],
    ...                        known=(0, 1, 2, 4), t_end=2.0, dt=1.0, beta0=0.4, theta0=0.1)
    >>> [ln.get_label() for ln in plot_hitch_angle(run).get_lines()]
    ['β − ψ (robot hitch)', 'β − θ (trailer joint)']
    """
    ax = _axes(ax)
    scale = 180.0 / math.pi if degrees else 1.0
    psi = run.pose[:, 2]
    fixed = run.trailer.joint == "fixed"
    robot_label = "θ − ψ (robot hitch, β = θ)" if fixed else "β − ψ (robot hitch)"
    ax.plot(
        run.t,
        scale * _continuous_angle(run.beta - psi),
        color=color,
        lw=1.8,
        label=label_prefix + robot_label,
    )
    if not fixed:
        ax.plot(
            run.t,
            scale * _continuous_angle(run.beta - run.theta),
            color=color,
            lw=1.8,
            ls="--",
            label=label_prefix + "β − θ (trailer joint)",
        )
    for angle, label in reference:
        ax.axhline(scale * float(angle), color="0.4", lw=0.9, ls=":", label=label)
    limit = run.trailer.hitch_angle_limit
    if limit is not None:
        for sign in (1, -1):
            ax.axhline(
                sign * scale * limit,
                color="tab:red",
                lw=0.9,
                ls="-.",
                label="hitch-angle limit" if sign > 0 else "_hitch-angle limit",
            )
    ax.set_xlabel("t [s]")
    ax.set_ylabel("hitch angle [°]" if degrees else "hitch angle [rad]")
    ax.set_title("hitch angles", fontsize="medium")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize="small")
    return ax


# -- output --------------------------------------------------------------------------------


#: Letters with a combining dot (U+0307), which Agg draws without the dot, and their
#: mathtext forms. Labels keep the Unicode (for users and tests); only the rendered
#: image uses mathtext.
_DOTTED = {
    "φ̇": r"$\dot{\varphi}$",
    "ψ̇": r"$\dot{\psi}$",
    "θ̇": r"$\dot{\theta}$",
    "β̇": r"$\dot{\beta}$",
    "ẋ": r"$\dot{x}$",
    "ẏ": r"$\dot{y}$",
}


#: Number of robot–trailer footprint pairs that :func:`plot_swept_path` draws (plus the last).
_SWEPT_FOOTPRINTS = 16


def plot_swept_path(swept, *, ax: Axes | None = None) -> Axes:
    """The swept path of a robot–trailer run: footprints, band edges, the widest station.

    Draws G's path (dotted), the robot and trailer footprints at about
    ``_SWEPT_FOOTPRINTS`` evenly spaced samples (and the last; later ones darker), the
    band's left and right boundaries (:class:`~mecanum.studies.towing.SweptPath`; in a
    left turn the right one is outer), and the largest width as a segment across the band
    at its station, labelled with its value and time. Equal axes, in metres.

    Parameters
    ----------
    swept : SweptPath
        From :func:`mecanum.studies.towing.swept_path`.
    ax : Axes, optional

    Returns
    -------
    Axes
        Lines ``"G (robot centre)"``, ``"left boundary"``, ``"right boundary"`` and
        ``"max width …"``; the footprints as :class:`~matplotlib.patches.Polygon` patches.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from mecanum.geometry import preset
    >>> from mecanum.studies.towing import swept_path
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.05,
    ...                  wheel_type="conventional", joint="fixed")
    >>> x = np.linspace(0.0, 1.0, 201)
    >>> z = np.zeros_like(x)
    >>> run = SimpleNamespace(t=x, pose=np.column_stack([x, z, z]), theta=z,
    ...                       trailer_centre=np.column_stack([x - 0.3, z]))
    >>> ax = plot_swept_path(swept_path(preset("thesis"), tr, run))
    >>> [ln.get_label() for ln in ax.get_lines()][:3]
    ['G (robot centre)', 'left boundary', 'right boundary']
    """
    ax = _axes(ax)
    fp = swept.footprints
    n = len(fp.t)
    stride = max(1, n // _SWEPT_FOOTPRINTS)
    picks = sorted({*range(0, n, stride), n - 1})
    for rank, i in enumerate(picks):
        shade = 0.25 + 0.75 * rank / max(1, len(picks) - 1)
        for corners, color in ((fp.robot[i], "tab:blue"), (fp.trailer[i], "tab:green")):
            ax.add_patch(
                Polygon(
                    corners,
                    closed=True,
                    facecolor=color,
                    edgecolor=color,
                    alpha=0.12 + 0.3 * shade,
                    lw=0.6,
                )
            )
    ax.plot(
        swept.centre[:, 0],
        swept.centre[:, 1],
        color="0.3",
        lw=0.9,
        ls=":",
        label="G (robot centre)",
    )
    ax.plot(*swept.left_boundary.T, color="tab:purple", lw=1.4, label="left boundary")
    ax.plot(*swept.right_boundary.T, color="tab:orange", lw=1.4, label="right boundary")
    k = swept.max_index
    ends = np.array([swept.right_boundary[k], swept.left_boundary[k]])
    ax.plot(
        ends[:, 0],
        ends[:, 1],
        color="tab:red",
        lw=2.4,
        marker="o",
        ms=4,
        label=f"max width {swept.max_width:.4g} m (t = {swept.max_width_time:.4g} s)",
    )
    ax.plot([], [], color="tab:blue", lw=5, alpha=0.4, label="robot footprints")
    ax.plot([], [], color="tab:green", lw=5, alpha=0.4, label="trailer footprints")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.4, alpha=0.5)
    return ax


def _render_dots(fig: Figure) -> None:
    """Replace dotted letters in every text of ``fig`` by their mathtext forms."""
    for text in fig.findobj(lambda a: hasattr(a, "get_text") and hasattr(a, "set_text")):
        value = text.get_text()
        if isinstance(value, str) and "\u0307" in value and "$" not in value:
            for plain, mathtext in _DOTTED.items():
                value = value.replace(plain, mathtext)
            text.set_text(value)


def figure_png(fig: Figure, *, dpi: int = DEFAULT_DPI) -> bytes:
    """The figure rendered as PNG bytes (Agg), without touching the file system.

    Examples
    --------
    >>> figure_png(new_figure(figsize=(1, 1)), dpi=10)[:8]
    b'\\x89PNG\\r\\n\\x1a\\n'
    """
    buf = io.BytesIO()
    _render_dots(fig)
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def save_figure(fig: Figure, path: str | os.PathLike, *, dpi: int = DEFAULT_DPI) -> Path:
    """Write the figure to ``path`` atomically (``mecanum.io.atomic``): whole or not at all.

    The format follows the suffix (``.png``, ``.svg``, ``.pdf``). The figure is
    rendered in memory first, so a rendering error leaves no file behind.

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = save_figure(new_figure(figsize=(1, 1)), pathlib.Path(tempfile.mkdtemp()) / "f.png",
    ...                 dpi=10)
    >>> p.read_bytes()[:4]
    b'\\x89PNG'
    """
    p = Path(path)
    fmt = p.suffix.lstrip(".").lower() or "png"
    buf = io.BytesIO()
    _render_dots(fig)
    fig.savefig(buf, format=fmt, dpi=dpi)
    atomic_write_bytes(p, buf.getvalue())
    return p
