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

The package has one module per kind of result: :mod:`~mecanum.plotting.runs`,
:mod:`~mecanum.plotting.dynamics`, :mod:`~mecanum.plotting.allocation`,
:mod:`~mecanum.plotting.roller_study`, :mod:`~mecanum.plotting.trailers`, with the outlines
drawn to scale in :mod:`~mecanum.plotting.outlines` and figure creation and output in
:mod:`~mecanum.plotting.figures`; every name is importable from ``mecanum.plotting``.

Save with :func:`save_figure` (atomic: the complete file or nothing) or get the
PNG bytes with :func:`figure_png`.

Examples
--------
>>> from mecanum.geometry import preset
>>> from mecanum.plotting import plot_path
>>> from mecanum.simulate import simulate_forward
>>> run = simulate_forward(preset("thesis"), [lambda t: 0 * t, lambda t: t, lambda t: t],
...                        t_end=10.0, dt=0.5)
>>> ax = plot_path(run)
>>> ax.get_xlabel(), ax.get_ylabel()
('x [m]', 'y [m]')
"""

from __future__ import annotations

from mecanum.plotting.allocation import (
    POWER_LABELS,
    plot_allocation,
    plot_allocation_comparison,
    plot_currents,
    plot_power,
    plot_tracking_error,
    plot_voltages,
)
from mecanum.plotting.dynamics import (
    ENERGY_LABELS,
    plot_energy,
    plot_paths_compared,
    plot_torques,
    plot_traction,
)
from mecanum.plotting.figures import DEFAULT_DPI, figure_png, new_figure, save_figure
from mecanum.plotting.figures import ROW_MARGINS as ROW_MARGINS  # used by the report
from mecanum.plotting.outlines import draw_robot, draw_trailer, robot_outline, trailer_outline
from mecanum.plotting.roller_study import plot_roller_study
from mecanum.plotting.runs import Run as Run  # the type of a run with a path
from mecanum.plotting.runs import (
    plot_path,
    plot_pose,
    plot_run,
    plot_wheel_angles,
    plot_wheel_rates,
)
from mecanum.plotting.trailers import plot_hitch_angle, plot_swept_path, plot_trailer_paths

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
