"""Allocations (thesis §2.5): voltages, currents, power, the composite, comparison, tracking.

Allocation results are run-like: the per-wheel panels of :mod:`mecanum.plotting.runs`
draw them.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mecanum.errors import ConfigError, DomainError, ShapeError
from mecanum.plotting.dynamics import plot_energy, plot_torques
from mecanum.plotting.figures import _axes, new_figure
from mecanum.plotting.runs import _plot_per_wheel, plot_wheel_rates

__all__ = [
    "POWER_LABELS",
    "plot_allocation",
    "plot_allocation_comparison",
    "plot_currents",
    "plot_power",
    "plot_tracking_error",
    "plot_voltages",
]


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
