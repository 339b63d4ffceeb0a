"""Kinematic and dynamic runs: the path with the robot drawn along it, pose, wheel panels.

:func:`plot_run` is the 2 × 2 summary (path, pose, wheel angles, wheel rates).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mecanum.errors import DomainError
from mecanum.plotting.figures import _axes, _wheel_label, new_figure
from mecanum.plotting.outlines import draw_robot, robot_outline
from mecanum.simulate import DynamicRun, KinematicRun

__all__ = ["plot_path", "plot_pose", "plot_run", "plot_wheel_angles", "plot_wheel_rates"]

#: A run with a path: ``t`` (N,), ``pose`` (N, 3) and ``robot``.
Run = KinematicRun | DynamicRun

#: Number of robot outlines along a path when ``outline_every`` is not given (plus the start).
_DEFAULT_OUTLINES = 4

_WHEEL_STYLES = ("-", "--", "-.", ":")
#: Fixed margins of the 2 × 2 run figure (10 × 7.6 in) with a title and a twin ψ axis.
_RUN_MARGINS = dict(left=0.07, right=0.93, bottom=0.065, top=0.9, wspace=0.3, hspace=0.3)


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
