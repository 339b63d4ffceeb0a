"""Robot–trailer runs (thesis §2.6): paths to scale, hitch angles, the swept path."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Polygon

from mecanum.articulated import TrailerRun
from mecanum.plotting.figures import _axes
from mecanum.plotting.outlines import _ROD_COLOR, _TRAILER_COLOR, draw_robot, draw_trailer
from mecanum.plotting.runs import _outline_indices

__all__ = ["plot_hitch_angle", "plot_swept_path", "plot_trailer_paths"]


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
    >>> from mecanum.articulated import TrailerSpec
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
