"""The roller-angle study (thesis §2.3): rates needed against δ, and Table 2.1 replayed."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.axes import Axes

from mecanum.plotting.figures import ROW_MARGINS, new_figure

__all__ = ["plot_roller_study"]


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
