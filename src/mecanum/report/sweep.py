"""Figures of a parameter sweep: each objective against each swept parameter.

:func:`plot_objective` draws one objective against one parameter; :func:`objective_figure`
puts one panel per parameter side by side; :func:`sweep_figures` renders one PNG per
objective (``mecanum sweep`` writes them as ``OUT_DIR/<objective>.png``).

On a grid with more than one parameter, the runs that share the values of the other
parameters are joined by a line (one line per combination, up to
:data:`MAX_LINES`; more are drawn as points). Random samples are drawn as points. Runs
that failed (NaN objective) are left out and counted in the panel's title. ``motor``
and ``scenario`` parameters are categorical: one x position per name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from mecanum.errors import InputError
from mecanum.plotting import figure_png, new_figure
from mecanum.studies.sweep import OBJECTIVES, SweepResult, canonical_name

__all__ = ["MAX_LINES", "objective_figure", "objective_label", "plot_objective", "sweep_figures"]

#: The most lines a grid panel draws (one per combination of the other parameters).
MAX_LINES = 8
#: Positive values spread over more than this factor are drawn on a logarithmic axis.
_LOG_RATIO = 30.0
_PANEL_WIDTH_IN = 4.2
_PANEL_HEIGHT_IN = 3.6


def objective_label(name: str) -> str:
    """An axis label for an objective: its name and unit, ``electrical_energy_J [J]``.

    Examples
    --------
    >>> objective_label("peak_current_A")
    'peak_current_A [A]'
    """
    unit = OBJECTIVES[name][0] if name in OBJECTIVES else ""
    return f"{name} [{unit}]" if unit else name


def _parameter_index(result: SweepResult, parameter: str) -> int:
    names = [p.name for p in result.spec.parameters]
    if parameter not in names:
        raise InputError(f"no swept parameter {parameter!r}; swept: {', '.join(names)}")
    return names.index(parameter)


def _x_values(result: SweepResult, k: int) -> tuple[np.ndarray, list[str] | None]:
    """The x positions of parameter k per run, and the category names (or None)."""
    p = result.spec.parameters[k]
    column = [row[k] for row in result.values]
    if canonical_name(p.name) in ("motor", "scenario"):
        names = list(dict.fromkeys(p.values))
        return np.array([names.index(v) for v in column], dtype=float), names
    return np.array(column, dtype=float), None


def plot_objective(
    result: SweepResult, objective: str, parameter: str, *, ax: Axes | None = None
) -> Axes:
    """One objective of a sweep against one of its parameters.

    Parameters
    ----------
    result : SweepResult
    objective : str
        One of the sweep's objectives.
    parameter : str
        One of the sweep's parameter names, as the spec writes it.
    ax : Axes, optional

    Returns
    -------
    Axes
        x: the parameter (its name, unit in the suffix), y: the objective with its unit.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.studies.sweep import ParameterSpec, ScenarioSpec, SweepSpec
    >>> from mecanum.sweeps import run_sweep
    >>> spec = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="radius_m", values=(0.01, 0.02)),),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="0.1*t", y="0",
    ...                             t_end=1.0, dt=0.5),))
    >>> ax = plot_objective(run_sweep(spec), "peak_wheel_rate_rad_s", "radius_m")
    >>> ax.get_xlabel(), ax.get_ylabel(), ax.lines[0].get_ydata().round(6).tolist()
    ('radius_m', 'peak_wheel_rate_rad_s [rad/s]', [10.0, 5.0])
    """
    if objective not in result.spec.objectives:
        raise InputError(
            f"no objective {objective!r} in this sweep; it has {', '.join(result.spec.objectives)}"
        )
    k = _parameter_index(result, parameter)
    ax = new_figure().add_subplot() if ax is None else ax
    x, categories = _x_values(result, k)
    y = result.objectives[:, result.spec.objectives.index(objective)]
    ok = np.isfinite(y)
    groups = _groups(result, k) if result.spec.sampling == "grid" else None
    if groups is not None and len(groups) <= MAX_LINES:
        for label, members in groups.items():
            members = [m for m in members if ok[m]]
            if not members:
                continue
            order = sorted(members, key=lambda m: x[m])
            ax.plot(x[order], y[order], "o-", ms=4, lw=1.4, label=label or None)
        if any(groups):
            ax.legend(loc="best", fontsize="small")
    else:
        ax.plot(x[ok], y[ok], "o", ms=3, alpha=0.7, label=f"{int(ok.sum())} runs")
    if categories is not None:
        ax.set_xticks(range(len(categories)), categories)
        ax.set_xlim(-0.5, len(categories) - 0.5)
    ax.set_xlabel(parameter)
    ax.set_ylabel(objective_label(objective))
    finite = y[ok]
    if finite.size and finite.min() > 0 and finite.max() > _LOG_RATIO * finite.min():
        ax.set_yscale("log")  # values over decades: the minimum stays visible
    failed = int((~ok).sum())
    title = objective
    if failed:
        title += f"\n({failed} failed run{'s' if failed > 1 else ''} not shown)"
    ax.set_title(title, fontsize="medium")
    ax.grid(True, lw=0.4, alpha=0.5)
    return ax


def _groups(result: SweepResult, k: int) -> dict[str, list[int]]:
    """Runs grouped by the values of the parameters other than k (label → run numbers)."""
    others = [j for j in range(len(result.spec.parameters)) if j != k]
    groups: dict[str, list[int]] = {}
    for run, row in enumerate(result.values):
        label = ", ".join(f"{result.spec.parameters[j].name}={_show(row[j])}" for j in others)
        groups.setdefault(label, []).append(run)
    return groups


def _show(value: float | str) -> str:
    return value if isinstance(value, str) else f"{value:.4g}"


def objective_figure(result: SweepResult, objective: str) -> Figure:
    """One objective against every swept parameter, one panel each, side by side.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.studies.sweep import ParameterSpec, ScenarioSpec, SweepSpec
    >>> from mecanum.sweeps import run_sweep
    >>> spec = SweepSpec(robot=preset("thesis"), objectives=("peak_wheel_rate_rad_s",),
    ...     parameters=(ParameterSpec(name="l_m", values=(0.1, 0.2)),
    ...                 ParameterSpec(name="d_m", values=(0.05, 0.1))),
    ...     scenarios=(ScenarioSpec(name="s", analysis="inverse", x="0", y="0", psi="t",
    ...                             t_end=1.0, dt=0.5),))
    >>> fig = objective_figure(run_sweep(spec), "peak_wheel_rate_rad_s")
    >>> [ax.get_xlabel() for ax in fig.axes], len(fig.axes[0].lines)
    (['l_m', 'd_m'], 2)
    """
    n = len(result.spec.parameters)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = new_figure(figsize=(_PANEL_WIDTH_IN * cols, _PANEL_HEIGHT_IN * rows))
    axes: Sequence[Axes] = fig.subplots(rows, cols, squeeze=False).ravel().tolist()
    for ax, p in zip(axes, result.spec.parameters, strict=False):
        plot_objective(result, objective, p.name, ax=ax)
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig


def sweep_figures(result: SweepResult) -> dict[str, bytes]:
    """PNG bytes of :func:`objective_figure` for every objective, keyed ``<objective>.png``."""
    return {
        f"{name}.png": figure_png(objective_figure(result, name)) for name in result.spec.objectives
    }
