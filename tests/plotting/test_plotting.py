"""Plots: the artists carry the run's data and labels with units; files are written atomically.

Figures are :class:`matplotlib.figure.Figure` objects rendered through Agg; no pyplot.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from mecanum.allocation import allocate, closed_loop, compare_allocations
from mecanum.articulated import TrailerSpec, simulate_trailer
from mecanum.dynamics.printed import simulate_printed
from mecanum.errors import ConfigError, DomainError, ShapeError
from mecanum.expressions import parse_expression
from mecanum.geometry import BodySpec, mecanum_robot, preset
from mecanum.plotting import (
    ENERGY_LABELS,
    POWER_LABELS,
    draw_robot,
    draw_trailer,
    figure_png,
    new_figure,
    plot_allocation,
    plot_allocation_comparison,
    plot_currents,
    plot_energy,
    plot_hitch_angle,
    plot_path,
    plot_paths_compared,
    plot_pose,
    plot_power,
    plot_roller_study,
    plot_run,
    plot_torques,
    plot_tracking_error,
    plot_traction,
    plot_trailer_paths,
    plot_voltages,
    plot_wheel_angles,
    plot_wheel_rates,
    robot_outline,
    save_figure,
    trailer_outline,
)
from mecanum.simulate import inverse_trajectory, simulate_dynamics, simulate_forward
from mecanum.studies.roller_angle import roller_study
from mecanum.trajectory import circle, thesis_lissajous

#: Plotted data are the run's arrays, unchanged.
SAME = dict(rtol=0, atol=0)


@pytest.fixture(scope="module")
def run_24(thesis):
    """Thesis Fig 2.4: φ̇1 = 0, φ̇2 = φ̇3 = t."""
    rates = [parse_expression(e) for e in ("0", "t", "t")]
    return simulate_forward(thesis, rates, known=(0, 1, 2), t_end=10.0, dt=0.1)


@pytest.fixture(scope="module")
def run_25(thesis):
    """Thesis Fig 2.5: φ̇1 = 0, φ̇2 = sin t, φ̇3 = cos t (a path of about 1 cm)."""
    rates = [parse_expression(e) for e in ("0", "sin(t)", "cos(t)")]
    return simulate_forward(thesis, rates, known=(0, 1, 2), t_end=10.0, dt=0.1)


def _line(ax: Axes, label: str):
    lines = [ln for ln in ax.get_lines() if ln.get_label() == label]
    assert len(lines) == 1, [ln.get_label() for ln in ax.get_lines()]
    return lines[0]


def test_plotting_needs_no_pyplot():
    code = "import mecanum.plotting, sys; print('matplotlib.pyplot' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_plot_path_draws_the_run_and_the_robot(run_24):
    ax = plot_path(run_24, outline_every=2.5)
    assert isinstance(ax, Axes) and isinstance(ax.figure, Figure)
    path = _line(ax, "path of G")
    np.testing.assert_allclose(path.get_xdata(), run_24.pose[:, 0], **SAME)
    np.testing.assert_allclose(path.get_ydata(), run_24.pose[:, 1], **SAME)
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    assert ax.get_aspect() == 1.0
    outlines = [ln for ln in ax.get_lines() if ln.get_gid() == "robot-outline"]
    assert len(outlines) == 5  # t = 0, 2.5, 5, 7.5, 10 s
    # The outline at t = 10 s is the body rectangle moved to (0.25, 0.25), ψ = 0.
    last = np.column_stack([outlines[-1].get_xdata(), outlines[-1].get_ydata()])
    body = robot_outline(run_24.robot)["body"] + run_24.pose[-1, :2]
    np.testing.assert_allclose(last, body, atol=1e-12)
    wheels = [p for p in ax.patches if isinstance(p, Polygon) and p.get_gid() == "robot-wheel"]
    assert len(wheels) == 5 * 4
    rollers = [ln for ln in ax.get_lines() if ln.get_gid() == "robot-roller"]
    assert len(rollers) == 5 * 4
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["path of G", "start", "end"]


def test_plot_path_zooms_on_a_path_smaller_than_the_robot(run_25):
    ax = plot_path(run_25)
    x0, x1 = ax.get_xlim()
    assert x1 - x0 < 0.05  # the 1 cm path, not the 0.2 m robot
    assert "zoomed" in ax.get_title()
    assert any(c.get_gid() == "heading" for c in ax.collections)
    assert "zoomed" not in plot_path(run_25, zoom=False).get_title()


def test_plot_path_refuses_a_bad_interval(run_24):
    with pytest.raises(DomainError, match="outline_every"):
        plot_path(run_24, outline_every=-1.0)


def test_robot_outline_rollers_lie_along_the_constraint_direction(thesis):
    shape = robot_outline(thesis)
    np.testing.assert_allclose(
        shape["body"],
        [[0.1, 0.05], [-0.1, 0.05], [-0.1, -0.05], [0.1, -0.05], [0.1, 0.05]],
        atol=1e-15,
    )
    assert shape["wheels"].shape == (4, 5, 2) and shape["rollers"].shape == (4, 2, 2)
    for w, seg in zip(thesis.wheels, shape["rollers"], strict=True):
        d = seg[1] - seg[0]
        theta = w.heading + w.roller_angle
        np.testing.assert_allclose(
            d / np.linalg.norm(d), [math.sin(theta), -math.cos(theta)], atol=1e-15
        )
        np.testing.assert_allclose(seg.mean(axis=0), [w.x, w.y], atol=1e-15)


def test_draw_robot_rotates_with_the_heading(thesis):
    ax = new_figure().add_subplot()
    artists = draw_robot(ax, thesis, (1.0, 2.0, math.pi / 2))
    body = np.column_stack([artists[0].get_xdata(), artists[0].get_ydata()])
    # Front-left wheel centre (0.1, 0.05) turned by 90° about G at (1, 2) → (0.95, 2.1).
    np.testing.assert_allclose(body[0], [0.95, 2.1], atol=1e-12)


def test_robot_outline_of_a_three_wheel_robot_is_a_triangle():
    assert robot_outline(preset("kiwi"))["body"].shape == (4, 2)


def test_wheel_angles_and_rates_are_the_run_arrays(run_24):
    ax = plot_wheel_angles(run_24)
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "φ [rad]"
    lines = ax.get_lines()
    assert len(lines) == 4
    for i, ln in enumerate(lines):
        np.testing.assert_allclose(ln.get_xdata(), run_24.t, **SAME)
        np.testing.assert_allclose(ln.get_ydata(), run_24.wheel_angles[:, i], **SAME)
    ax = plot_wheel_rates(run_24)
    assert ax.get_ylabel() == "φ̇ [rad/s]"
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert labels == [
        "φ̇1 (front_left) (given)",
        "φ̇2 (front_right) (given)",
        "φ̇3 (rear_left) (given)",
        "φ̇4 (rear_right)",
    ]
    for i, ln in enumerate(ax.get_lines()):
        np.testing.assert_allclose(ln.get_ydata(), run_24.wheel_rates[:, i], **SAME)
    # Coinciding wheels stay distinguishable.
    assert len({ln.get_linestyle() for ln in ax.get_lines()}) == 4


def test_an_inverse_run_marks_no_wheel_as_given(thesis):
    run = inverse_trajectory(thesis, circle(0.1, 10.0), t_end=10.0, dt=0.5)
    assert not any("given" in ln.get_label() for ln in plot_wheel_rates(run).get_lines())


def test_plot_pose(run_24, run_25):
    ax, ax_psi = plot_pose(run_25)
    assert ax.get_ylabel() == "x, y [m]" and ax_psi.get_ylabel() == "ψ [rad]"
    assert ax.get_xlabel() == "t [s]"
    np.testing.assert_allclose(_line(ax, "x").get_ydata(), run_25.pose[:, 0], **SAME)
    np.testing.assert_allclose(_line(ax, "y").get_ydata(), run_25.pose[:, 1], **SAME)
    np.testing.assert_allclose(_line(ax_psi, "ψ").get_ydata(), run_25.pose[:, 2], **SAME)
    # Fig 2.4 has ψ ≡ 0 up to round-off: the heading axis is not blown up to 1e-16 rad.
    _, ax_psi = plot_pose(run_24)
    lo, hi = ax_psi.get_ylim()
    assert hi - lo == pytest.approx(0.02)


def test_plot_pose_on_given_axes(run_24):
    ax = new_figure().add_subplot()
    got, _ = plot_pose(run_24, ax=ax)
    assert got is ax


def test_plot_run_has_four_panels(run_24):
    fig = plot_run(run_24, title="Fig 2.4")
    assert isinstance(fig, Figure)
    assert len(fig.axes) == 5  # path, pose (+ its ψ twin), angles, rates
    assert fig.get_suptitle() == "Fig 2.4"


def test_plot_roller_study():
    result = roller_study(deltas_deg=[20.0, 45.0, 70.0], dt=0.5)
    a_rates, a_replay = plot_roller_study(result)
    assert a_rates.get_xlabel() == "roller angle δ [deg]"
    assert a_rates.get_ylabel() == "wheel rate [rad/s]"
    peak = _line(a_rates, "peak |φ̇|")
    np.testing.assert_allclose(peak.get_xdata(), [20.0, 45.0, 70.0], **SAME)
    np.testing.assert_allclose(peak.get_ydata(), result.rates.peak_overall, **SAME)
    np.testing.assert_allclose(
        _line(a_rates, "RMS φ̇").get_ydata(), result.rates.rms_overall, **SAME
    )
    assert a_replay.get_ylabel() == "position at t = 10 s [mm]"
    printed = _line(a_replay, "printed x = y")
    np.testing.assert_allclose(printed.get_ydata(), result.replay.printed_x_end * 1e3, rtol=1e-15)
    np.testing.assert_allclose(
        _line(a_replay, "model y(10 s)").get_ydata(), result.replay.y_end * 1e3, rtol=1e-15
    )


def test_figure_png_is_a_png(run_24):
    data = figure_png(plot_run(run_24), dpi=40)
    assert data.startswith(b"\x89PNG\r\n\x1a\n")


def test_save_figure_writes_atomically(tmp_path, run_24):
    fig = plot_path(run_24).figure
    p = save_figure(fig, tmp_path / "path.png", dpi=40)
    assert p.read_bytes().startswith(b"\x89PNG")
    svg = save_figure(fig, tmp_path / "path.svg")
    assert b"<svg" in svg.read_bytes()[:400]
    assert sorted(f.name for f in tmp_path.iterdir()) == ["path.png", "path.svg"]


def test_save_figure_leaves_nothing_when_rendering_fails(tmp_path, run_24):
    fig = plot_path(run_24).figure
    with pytest.raises(ValueError):
        save_figure(fig, tmp_path / "path.unknownformat")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(OSError):
        save_figure(fig, tmp_path / "missing" / "path.png")
    assert list(tmp_path.iterdir()) == []


# -- dynamic runs ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def dyn_run(thesis):
    """The thesis preset under four different torques [N·m]: it turns, and has motors."""
    torques = [parse_expression(e) for e in ("1e-3", "2e-3", "-0.5e-3", "1e-3*t")]
    return simulate_dynamics(thesis, torques=torques, t_end=2.0, dt=0.05)


@pytest.fixture(scope="module")
def printed_pair():
    """The off-centre case of ERRATA D11 (docs/theory/dynamics.md §12), printed and corrected."""
    robot = mecanum_robot(
        l1=2.4,
        l2=1.6,
        d1=1.2,
        d2=0.8,
        radius=1.0,
        body=BodySpec(mass=2.0, inertia=3.0),
        wheel_mass=0.5,
        wheel_inertia_vertical=0.2,
        wheel_inertia_axle=0.3,
    )
    torques = [parse_expression(e) for e in ("-0.5 + 0.5*sin(t)", "1", "-0.3*t", "0.8+0.4*cos(t)")]
    return [simulate_printed(robot, torques, t_end=2.0, dt=0.1, corrected=c) for c in (False, True)]


WHEELS = ("front_left", "front_right", "rear_left", "rear_right")


def test_plot_torques_are_the_run_torques(dyn_run):
    ax = plot_torques(dyn_run)
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "M [N·m]"
    lines = ax.get_lines()
    assert [ln.get_label() for ln in lines] == [f"M{i + 1} ({w})" for i, w in enumerate(WHEELS)]
    for i, ln in enumerate(lines):
        np.testing.assert_allclose(ln.get_xdata(), dyn_run.t, **SAME)
        np.testing.assert_allclose(ln.get_ydata(), dyn_run.torques[:, i], **SAME)
    np.testing.assert_allclose(lines[3].get_ydata(), 1e-3 * dyn_run.t, rtol=1e-15)


def test_plot_traction_is_the_run_traction(dyn_run):
    ax = plot_traction(dyn_run)
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "λ [N]"
    lines = ax.get_lines()
    assert [ln.get_label() for ln in lines] == [f"λ{i + 1} ({w})" for i, w in enumerate(WHEELS)]
    for i, ln in enumerate(lines):
        np.testing.assert_allclose(ln.get_ydata(), dyn_run.traction[:, i], **SAME)
    assert len({ln.get_linestyle() for ln in lines}) == 4


def test_plot_energy_draws_the_power_balance(dyn_run):
    ax = plot_energy(dyn_run)
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "energy [J]"
    kinetic = _line(ax, ENERGY_LABELS["kinetic"])
    np.testing.assert_allclose(kinetic.get_xdata(), dyn_run.t, **SAME)
    ke = dyn_run.kinetic_energy
    np.testing.assert_allclose(kinetic.get_ydata(), ke - ke[0], **SAME)
    np.testing.assert_allclose(
        _line(ax, ENERGY_LABELS["work"]).get_ydata(), dyn_run.input_work, **SAME
    )
    # The preset has motors: the electrical energy they would draw is drawn too.
    np.testing.assert_allclose(
        _line(ax, ENERGY_LABELS["electrical"]).get_ydata(), dyn_run.electrical_energy, **SAME
    )
    assert ENERGY_LABELS["work"] == "W = ∫ Σ M_i φ̇_i dt"


def test_plot_energy_of_two_printed_runs_in_one_axes(printed_pair):
    bad, good = printed_pair
    ax = new_figure().add_subplot()
    plot_energy(bad, ax=ax, label_prefix="printed: ", color="tab:red")
    plot_energy(good, ax=ax, label_prefix="corrected: ", color="tab:blue")
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert labels == [
        "printed: ΔT = T − T(0)",
        "printed: W = ∫ Σ M_i φ̇_i dt",
        "corrected: ΔT = T − T(0)",
        "corrected: W = ∫ Σ M_i φ̇_i dt",
    ]  # a PrintedRun has no electrical energy
    assert {ln.get_color() for ln in ax.get_lines()[:2]} == {"tab:red"}
    np.testing.assert_allclose(
        _line(ax, "printed: W = ∫ Σ M_i φ̇_i dt").get_ydata(), bad.input_work, **SAME
    )
    gained = _line(ax, "printed: ΔT = T − T(0)").get_ydata()
    assert gained[-1] > 1.05 * bad.input_work[-1]  # the printed form creates energy (D11)


def test_plot_paths_compared(printed_pair):
    bad, good = printed_pair
    ax = plot_paths_compared([bad, good], ["printed", "corrected"], heading_every=0.5)
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    assert ax.get_aspect() == 1.0
    for run, label in ((bad, "printed"), (good, "corrected")):
        line = _line(ax, label)
        np.testing.assert_allclose(line.get_xdata(), run.pose[:, 0], **SAME)
        np.testing.assert_allclose(line.get_ydata(), run.pose[:, 1], **SAME)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["printed", "corrected", "start"]
    arrows = [c for c in ax.collections if c.get_gid() == "heading"]
    assert len(arrows) == 2 and all(len(a.get_offsets()) == 5 for a in arrows)  # 0, 0.5, …, 2 s
    np.testing.assert_allclose(arrows[0].get_offsets(), bad.pose[::5, :2], atol=1e-12)
    # Robots: one at the start, one at each end, outlined in the run's colour.
    outlines = [ln for ln in ax.get_lines() if ln.get_gid() == "robot-outline"]
    assert len(outlines) == 3
    assert outlines[1].get_color() == _line(ax, "printed").get_color()
    end = np.column_stack([outlines[2].get_xdata(), outlines[2].get_ydata()])
    x, y, psi = good.pose[-1]
    c, s = math.cos(psi), math.sin(psi)
    expected = robot_outline(good.robot)["body"] @ np.array([[c, s], [-s, c]]) + (x, y)
    np.testing.assert_allclose(end, expected, atol=1e-12)  # the body at the final pose
    bare = plot_paths_compared([bad, good], ["a", "b"], draw_robots=False)
    assert not [ln for ln in bare.get_lines() if ln.get_gid() == "robot-outline"]


def test_plot_paths_compared_refuses_bad_arguments(printed_pair):
    with pytest.raises(ShapeError, match="one label per run, got 2 run"):
        plot_paths_compared(printed_pair, ["only one"])
    with pytest.raises(ShapeError, match="got 0 run"):
        plot_paths_compared([], [])
    with pytest.raises(DomainError, match="outline_every must be > 0"):
        plot_paths_compared(printed_pair, ["a", "b"], heading_every=0.0)


def test_path_pose_and_rates_accept_a_dynamic_run(dyn_run):
    path = _line(plot_path(dyn_run), "path of G")
    np.testing.assert_allclose(path.get_ydata(), dyn_run.pose[:, 1], **SAME)
    _, ax_psi = plot_pose(dyn_run)
    np.testing.assert_allclose(_line(ax_psi, "ψ").get_ydata(), dyn_run.pose[:, 2], **SAME)
    labels = [ln.get_label() for ln in plot_wheel_rates(dyn_run).get_lines()]
    assert not any("given" in x for x in labels)  # a dynamic run has no given wheels


def test_rendering_draws_dotted_symbols_through_mathtext(dyn_run):
    ax = plot_energy(dyn_run)
    assert figure_png(ax.figure, dpi=30).startswith(b"\x89PNG")
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[1] == r"W = ∫ Σ M_i $\dot{\varphi}$_i dt"  # the rendered text
    assert _line(ax, ENERGY_LABELS["work"]).get_label() == "W = ∫ Σ M_i φ̇_i dt"  # the data


# -- allocations (thesis §2.5) ------------------------------------------------------------------


@pytest.fixture(scope="module")
def lissajous_allocation(thesis):
    """Thesis Fig 2.12 on the thesis preset: min ΣM² torques, their voltages and currents."""
    return allocate(thesis, thesis_lissajous(), np.linspace(0.0, 2 * np.pi, 64))


def test_plot_voltages_are_the_allocation_voltages_with_the_limit(lissajous_allocation):
    res = lissajous_allocation
    ax = plot_voltages(res, limit=6.0)
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "U [V]"
    for i, w in enumerate(WHEELS):
        line = _line(ax, f"U{i + 1} ({w})")
        np.testing.assert_allclose(line.get_xdata(), res.t, **SAME)
        np.testing.assert_allclose(line.get_ydata(), res.voltages[:, i], **SAME)
    limits = [ln for ln in ax.get_lines() if ln.get_gid() == "limit"]
    assert sorted(float(ln.get_ydata()[0]) for ln in limits) == [-6.0, 6.0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[-1] == "±U_max = 6 V" and len(legend) == 5
    assert not [ln for ln in plot_voltages(res).get_lines() if ln.get_gid() == "limit"]
    with pytest.raises(DomainError, match="limit must be a voltage > 0"):
        plot_voltages(res, limit=-1.0)


def test_plot_voltages_and_currents_of_a_voltage_driven_run(thesis):
    volts = [parse_expression("6") for _ in range(4)]
    run = simulate_dynamics(thesis, voltages=volts, t_end=1.0, dt=0.1)
    np.testing.assert_allclose(plot_voltages(run).get_lines()[0].get_ydata(), 6.0, **SAME)
    np.testing.assert_allclose(
        plot_currents(run).get_lines()[2].get_ydata(), run.currents[:, 2], **SAME
    )


def test_plot_currents_are_the_allocation_currents(lissajous_allocation):
    res = lissajous_allocation
    ax = plot_currents(res)
    assert ax.get_ylabel() == "I [A]"
    lines = ax.get_lines()
    assert [ln.get_label() for ln in lines] == [f"I{i + 1} ({w})" for i, w in enumerate(WHEELS)]
    for i, ln in enumerate(lines):
        np.testing.assert_allclose(ln.get_ydata(), res.currents[:, i], **SAME)


def test_motor_plots_refuse_a_robot_without_motors(thesis):
    bare = dataclasses.replace(thesis, motor=None)
    res = allocate(bare, thesis_lissajous(), np.linspace(0.0, 1.0, 5))
    for plot in (plot_voltages, plot_currents):
        with pytest.raises(ConfigError, match=r"no motor on the wheels.*\[motor\]"):
            plot(res)
    # Power and the composite figure fall back to what exists.
    assert [ln.get_label() for ln in plot_power(res).get_lines()] == [POWER_LABELS["mechanical"]]
    fig = plot_allocation(res)
    assert [a.get_ylabel() for a in fig.axes] == ["M [N·m]", "φ̇ [rad/s]", "power [W]", "energy [J]"]


def test_plot_power_is_the_allocation_power(lissajous_allocation):
    res = lissajous_allocation
    ax = plot_power(res)
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "power [W]"
    for key, data in (
        ("electrical", res.electrical_power),
        ("copper", res.copper_loss),
        ("mechanical", res.mechanical_power),
    ):
        np.testing.assert_allclose(_line(ax, POWER_LABELS[key]).get_ydata(), data, **SAME)
    # (A7), k_t = k_e, η = 1: P_el − copper loss = P_mech, sample by sample.
    gap = _line(ax, POWER_LABELS["electrical"]).get_ydata() - res.copper_loss
    np.testing.assert_allclose(
        gap, res.mechanical_power, rtol=0, atol=1e-12 * res.copper_loss.max()
    )


def test_plot_energy_of_an_allocation_adds_the_copper_loss(lissajous_allocation):
    res = lissajous_allocation
    ax = plot_energy(res)
    np.testing.assert_allclose(
        _line(ax, ENERGY_LABELS["copper"]).get_ydata(), res.copper_energy, **SAME
    )
    np.testing.assert_allclose(
        _line(ax, ENERGY_LABELS["electrical"]).get_ydata(), res.electrical_energy, **SAME
    )


def test_plot_allocation_has_six_panels(lissajous_allocation):
    res = lissajous_allocation
    fig = plot_allocation(res, title="Fig 2.12", limit=6.0)
    assert isinstance(fig, Figure) and fig.get_suptitle() == "Fig 2.12"
    a_m, a_u, a_i, a_rate, a_p, a_e = fig.axes
    assert [a.get_ylabel() for a in fig.axes] == [
        "M [N·m]",
        "U [V]",
        "I [A]",
        "φ̇ [rad/s]",
        "power [W]",
        "energy [J]",
    ]
    np.testing.assert_allclose(a_m.get_lines()[1].get_ydata(), res.torques[:, 1], **SAME)
    np.testing.assert_allclose(a_rate.get_lines()[3].get_ydata(), res.wheel_rates[:, 3], **SAME)
    np.testing.assert_allclose(a_i.get_lines()[0].get_ydata(), res.currents[:, 0], **SAME)
    np.testing.assert_allclose(
        _line(a_p, POWER_LABELS["copper"]).get_ydata(), res.copper_loss, **SAME
    )
    np.testing.assert_allclose(
        _line(a_e, ENERGY_LABELS["copper"]).get_ydata(), res.copper_energy, **SAME
    )
    assert len([ln for ln in a_u.get_lines() if ln.get_gid() == "limit"]) == 2
    assert figure_png(fig, dpi=20).startswith(b"\x89PNG")


def test_plot_allocation_comparison_draws_one_bar_per_allocation(thesis):
    cmp = compare_allocations(thesis, thesis_lissajous(), np.linspace(0.0, 2 * np.pi, 65))
    ax = plot_allocation_comparison(cmp)
    bars = [p for p in ax.patches if p.get_gid() == "allocation-bar"]
    assert [t.get_text() for t in ax.get_yticklabels()] == [r.name for r in cmp.rows]
    np.testing.assert_allclose(
        [b.get_width() for b in bars], [r.copper_energy for r in cmp.rows], **SAME
    )
    texts = [t.get_text() for t in ax.texts]
    assert texts[0].endswith("(1.000×)") and texts[-1].endswith(
        f"({cmp.rows[-1].copper_energy / cmp.rows[0].copper_energy:.3f}×)"
    )
    assert ax.get_xlabel() == "copper loss ∫ Σ R_a I² dt [J]"
    # Without motors: the torque cost.
    bare = dataclasses.replace(thesis, motor=None)
    cmp0 = compare_allocations(bare, thesis_lissajous(), np.linspace(0.0, 2 * np.pi, 65))
    ax0 = plot_allocation_comparison(cmp0)
    assert ax0.get_xlabel() == "Σ ∫ τ² dt [N²·m²·s]"
    np.testing.assert_allclose(
        [p.get_width() for p in ax0.patches if p.get_gid() == "allocation-bar"],
        [r.torque_cost for r in cmp0.rows],
        **SAME,
    )


def test_plot_tracking_error_is_the_closed_loop_error(thesis, lissajous_allocation):
    loop = closed_loop(thesis, lissajous_allocation)
    ax = plot_tracking_error(loop)
    line = _line(ax, "torque drive")
    assert ax.get_yscale() == "log" and ax.get_ylabel() == "position error |Δ(x, y)| [m]"
    err = loop.position_error
    shown = line.get_ydata()
    np.testing.assert_allclose(shown[err > 0], err[err > 0], **SAME)
    assert np.all(np.isnan(shown[err == 0]))  # the log scale cannot show exact zeros
    np.testing.assert_allclose(line.get_xdata(), loop.run.t, **SAME)
    assert _line(plot_tracking_error(loop, label="x"), "x") is not None


# -- robot and trailer (thesis §2.6) -------------------------------------------------------------

#: Positions built from the run's arrays by a rotation and a sum: a few ulps of 0.3 m.
POSITION = dict(rtol=0, atol=1e-14)
L_ROD, P_HALF, R_T = 0.3, 0.1, 0.0645


def _trailer(wheel_type="conventional", joint="fixed", **kw) -> TrailerSpec:
    return TrailerSpec(
        rod_length=L_ROD,
        half_track=P_HALF,
        wheel_radius=R_T,
        wheel_type=wheel_type,
        roller_angles=(math.pi / 4, -math.pi / 4) if wheel_type == "mecanum" else None,
        joint=joint,
        **kw,
    )


@pytest.fixture(scope="module")
def towed_run(thesis):
    """Scenario 2 towed straight from θ0 = 0.5 rad (docs/theory/trailers.md (T13))."""
    return simulate_trailer(
        thesis,
        _trailer(),
        [lambda t: 0.5 * t] * 3,
        known=(0, 1, 2),
        t_end=10.0,
        dt=0.5,
        theta0=0.5,
    )


@pytest.fixture(scope="module")
def free_run(thesis):
    """Scenario 1 with wheel 5 driven (ERRATA TR3's inputs), stopped before the singularity."""
    return simulate_trailer(
        thesis,
        _trailer(joint="free", hitch_angle_limit=math.radians(120)),
        [lambda t: 0.5 * t] * 3 + [lambda t: 0.05 * t],
        known=(0, 1, 2, 4),
        t_end=9.0,
        dt=0.25,
        beta0=0.4,
        theta0=0.1,
    )


def test_plot_trailer_paths_draws_both_paths_robot_rod_and_trailer(towed_run):
    run = towed_run
    ax = plot_trailer_paths(run, outline_every=2.5)
    g = _line(ax, "path of G (robot)")
    np.testing.assert_allclose(g.get_xydata(), run.pose[:, :2], **SAME)
    tc = _line(ax, "path of T (trailer)")
    np.testing.assert_allclose(tc.get_xydata(), run.trailer_centre, **SAME)
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]" and ax.get_aspect() == 1.0
    idx = [0, 5, 10, 15, 20]  # t = 0, 2.5, 5, 7.5, 10 s on the 0.5 s grid
    rods = [ln for ln in ax.get_lines() if ln.get_gid() == "rod"]
    assert len(rods) == len(idx)
    axles = [ln for ln in ax.get_lines() if ln.get_gid() == "trailer-axle"]
    for rod, axle, i in zip(rods, axles, idx, strict=True):
        ends = rod.get_xydata()
        # The hitch is at G and the joint at T: the rod runs from G to T, l long.
        np.testing.assert_allclose(ends, [run.pose[i, :2], run.trailer_centre[i]], **POSITION)
        assert np.hypot(*(ends[1] - ends[0])) == pytest.approx(L_ROD, abs=1e-14)
        # The axle: wheel 5 at T + p e2(θ), wheel 6 at T − p e2(θ).
        e2 = np.array([-math.sin(run.theta[i]), math.cos(run.theta[i])])
        expect = [run.trailer_centre[i] + P_HALF * e2, run.trailer_centre[i] - P_HALF * e2]
        np.testing.assert_allclose(axle.get_xydata(), expect, **POSITION)
    wheels = [p for p in ax.patches if p.get_gid() == "trailer-wheel"]
    assert len(wheels) == 2 * len(idx)
    assert len([ln for ln in ax.get_lines() if ln.get_gid() == "robot-outline"]) == len(idx)
    assert not [ln for ln in ax.get_lines() if ln.get_gid() == "trailer-roller"]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["rod", "path of G (robot)", "path of T (trailer)", "start", "end"]


def test_plot_trailer_paths_refuses_a_bad_interval(towed_run):
    with pytest.raises(DomainError, match="outline_every"):
        plot_trailer_paths(towed_run, outline_every=0.0)


def test_trailer_outline_and_draw_trailer():
    conventional = trailer_outline(_trailer())
    np.testing.assert_array_equal(conventional["axle"], [[0.0, P_HALF], [0.0, -P_HALF]])
    assert conventional["wheels"].shape == (2, 5, 2) and conventional["rollers"].shape == (0, 2, 2)
    # Each wheel is 2 R_t long along the heading.
    np.testing.assert_allclose(np.ptp(conventional["wheels"][0, :, 0]), 2 * R_T, rtol=1e-15)
    # Mecanum rollers lie along the roller axis s = (sin δ, −cos δ) of (T3).
    mecanum = trailer_outline(_trailer("mecanum"))
    for k, delta in enumerate((math.pi / 4, -math.pi / 4)):
        seg = mecanum["rollers"][k]
        direction = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
        np.testing.assert_allclose(direction, [math.sin(delta), -math.cos(delta)], atol=1e-15)
        np.testing.assert_allclose(seg.mean(axis=0), mecanum["axle"][k], atol=1e-15)
    # Drawn at (1, 2) turned by 90°: the axle runs along x, wheel 5 at x = 1 − p.
    ax = new_figure().add_subplot()
    artists = draw_trailer(ax, _trailer("mecanum"), (1.0, 2.0, math.pi / 2))
    assert len(artists) == 5  # axle, two wheels, two rollers
    axle = next(a for a in artists if a.get_gid() == "trailer-axle")
    np.testing.assert_allclose(
        axle.get_xydata(), [[1 - P_HALF, 2.0], [1 + P_HALF, 2.0]], atol=1e-15
    )
    assert all(not a.get_label() or a.get_label().startswith("_") for a in artists)
    # A joint ahead of the axle adds the arm from T to J.
    offset = trailer_outline(_trailer(trailer_hitch=0.05))
    np.testing.assert_array_equal(offset["joint"], [0.05, 0.0])
    arms = draw_trailer(ax, _trailer(trailer_hitch=0.05), (0.0, 0.0, 0.0))
    arm = next(a for a in arms if a.get_gid() == "trailer-arm")
    np.testing.assert_allclose(arm.get_xydata(), [[0.0, 0.0], [0.05, 0.0]], atol=1e-15)


def test_plot_hitch_angle_of_a_free_joint(free_run):
    run = free_run
    ax = plot_hitch_angle(run, reference=[(-math.pi / 2, "singular")])
    robot = _line(ax, "β − ψ (robot hitch)")
    joint = _line(ax, "β − θ (trailer joint)")
    np.testing.assert_allclose(robot.get_ydata(), np.degrees(run.beta - run.pose[:, 2]), rtol=1e-15)
    np.testing.assert_allclose(joint.get_ydata(), np.degrees(run.beta - run.theta), rtol=1e-15)
    np.testing.assert_array_equal(joint.get_xdata(), run.t)
    assert _line(ax, "singular").get_ydata()[0] == pytest.approx(-90.0)
    # The trailer's 120° limit is drawn at ±120°, labelled once.
    limit = _line(ax, "hitch-angle limit")
    assert limit.get_ydata()[0] == pytest.approx(120.0)
    assert ax.get_ylabel() == "hitch angle [°]" and ax.get_xlabel() == "t [s]"


def test_plot_hitch_angle_of_a_fixed_joint_in_radians(towed_run):
    ax = plot_hitch_angle(towed_run, degrees=False, label_prefix="run A: ", color="tab:red")
    line = _line(ax, "run A: θ − ψ (robot hitch, β = θ)")
    # β = θ for a fixed joint; ψ stays at round-off (≤ 1e-15 rad) for this straight run.
    np.testing.assert_allclose(line.get_ydata(), towed_run.theta - towed_run.pose[:, 2], **SAME)
    np.testing.assert_allclose(line.get_ydata(), towed_run.theta, rtol=0, atol=1e-15)
    assert line.get_color() == "tab:red"
    assert len(ax.get_lines()) == 1 and ax.get_ylabel() == "hitch angle [rad]"


def test_plot_hitch_angle_is_continuous_across_180_degrees(free_run):
    """An articulation passing ±180° is drawn unwrapped, from a start in (−180°, 180°]."""
    run = dataclasses.replace(
        free_run, beta=free_run.theta + np.linspace(3.0, 3.4, free_run.t.size) + 2 * math.pi
    )
    joint = _line(plot_hitch_angle(run, degrees=False), "β − θ (trailer joint)").get_ydata()
    np.testing.assert_allclose(joint, np.linspace(3.0, 3.4, run.t.size), rtol=1e-14)


def test_plot_swept_path_draws_footprints_boundaries_and_the_max_width():
    from types import SimpleNamespace

    from mecanum.plotting import plot_swept_path
    from mecanum.studies.towing import swept_path

    tr = TrailerSpec(
        rod_length=0.3, half_track=0.1, wheel_radius=0.05, wheel_type="conventional", joint="fixed"
    )
    s = np.linspace(0.0, 1.0, 101)  # G on a quarter circle of radius 1, trailer on the same
    z = np.zeros_like(s)
    a = s * math.pi / 2
    run = SimpleNamespace(
        t=s,
        pose=np.column_stack([np.cos(a), np.sin(a), a + math.pi / 2]),
        theta=a + math.pi / 2,
        beta=a + math.pi / 2 + z,
        trailer_centre=np.column_stack([np.cos(a) + 0.3 * np.sin(a), np.sin(a) - 0.3 * np.cos(a)]),
    )
    swept = swept_path(preset("thesis"), tr, run)
    ax = plot_swept_path(swept)
    assert isinstance(ax, Axes)
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert labels[:3] == ["G (robot centre)", "left boundary", "right boundary"]
    assert labels[3] == f"max width {swept.max_width:.4g} m (t = {swept.max_width_time:.4g} s)"
    marked = ax.get_lines()[3].get_xydata()
    k = swept.max_index
    np.testing.assert_allclose(np.hypot(*(marked[1] - marked[0])), swept.max_width, rtol=1e-12)
    np.testing.assert_allclose(marked, [swept.right_boundary[k], swept.left_boundary[k]])
    polys = [p for p in ax.patches if isinstance(p, Polygon)]
    assert len(polys) % 2 == 0 and 2 * 10 <= len(polys) <= 2 * 20
    assert ax.get_aspect() == 1.0
