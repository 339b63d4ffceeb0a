"""Dynamic runs: torques, traction forces, the power balance, several paths compared."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes

from mecanum.errors import ShapeError
from mecanum.plotting.figures import _axes
from mecanum.plotting.outlines import draw_robot
from mecanum.plotting.runs import _extent, _outline_indices, _plot_per_wheel
from mecanum.simulate import DynamicRun

__all__ = ["ENERGY_LABELS", "plot_energy", "plot_paths_compared", "plot_torques", "plot_traction"]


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
