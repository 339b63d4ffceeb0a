"""Today's integrators of the trailer runs, with their events (to be replaced by
:mod:`mecanum.simulate.ivp`).

Kinematic runs: :func:`integrate_with_events` (DOP853 or RK4 to the output times, stopping
where an event crosses zero). Towing runs, one chart at a time: :func:`adaptive` and
:func:`rk4` from a start time through the pending outputs, returning the event that stopped
them.
"""

from __future__ import annotations

import math

import numpy as np

from mecanum.errors import SimulationError
from mecanum.simulate._integrate import STEP_SLACK, guard_inputs

__all__ = ["Stop", "adaptive", "integrate_with_events", "rk4"]


class Stop(Exception):
    """Where and why a run stops (an event, or the right-hand side); caught by the runs."""

    def __init__(self, t: float, y: np.ndarray, kind: str, why: str) -> None:
        super().__init__(why)
        self.t, self.y, self.kind, self.why = t, y, kind, why


def integrate_with_events(rhs, events, y0, t, *, method, step, rtol, atol):
    """Integrate y' = rhs(t, y) to the output times t, stopping where an event crosses zero.

    ``events`` are (kind, g) pairs with g(t, y) > 0 at the start; the first g to reach
    zero raises :class:`Stop` with the time and state of the crossing (root-found on
    the dense output for DOP853, interpolated linearly within the step for RK4). ``rhs``
    may raise :class:`Stop` itself.
    """
    rhs = guard_inputs(rhs, float(t[0]), float(t[-1]))  # non-finite inputs after t0, stalls
    if method == "adaptive":
        from scipy.integrate import solve_ivp  # ~0.2 s to import: only when needed

        funcs = []
        for _, g in events:

            def event(tt, y, g=g):
                return g(tt, y)

            event.terminal = True
            funcs.append(event)
        last = [float(t[0])]

        def tracked(tt, y):
            last[0] = float(tt)
            return rhs(tt, y)

        sol = solve_ivp(
            tracked,
            (t[0], t[-1]),
            y0,
            method="DOP853",
            t_eval=t,
            rtol=rtol,
            atol=atol,
            events=funcs,
        )
        if sol.status == 1:
            for (kind, _), te, ye in zip(events, sol.t_events, sol.y_events, strict=True):
                if te.size:
                    raise Stop(
                        float(te[0]),
                        ye[0],
                        kind,
                        "the determinant of the solved block changes sign"
                        if kind == "singular"
                        else kind,
                    )
        if sol.status != 0:
            raise SimulationError(f"integrator failed at t = {last[0]:.9g} s: {sol.message}")
        return sol.y.T.copy(), {
            "method": "DOP853",
            "rtol": rtol,
            "atol": atol.tolist(),
            "nfev": int(sol.nfev),
        }
    out = np.empty((t.size, y0.size))
    out[0] = y = y0.astype(float)
    g_prev = [g(float(t[0]), y) for _, g in events]
    nfev = 0
    for k in range(t.size - 1):
        span = t[k + 1] - t[k]
        m = max(1, math.ceil(span / step * (1 - STEP_SLACK)))
        h = span / m
        for j in range(m):
            tj = t[k] + j * h
            k1 = rhs(tj, y)
            k2 = rhs(tj + h / 2, y + h / 2 * k1)
            k3 = rhs(tj + h / 2, y + h / 2 * k2)
            k4 = rhs(tj + h, y + h * k3)
            y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            for e, (kind, g) in enumerate(events):
                g_new = g(tj + h, y_new)
                if g_new <= 0:
                    f = g_prev[e] / (g_prev[e] - g_new)
                    raise Stop(
                        tj + f * h,
                        y + f * (y_new - y),
                        kind,
                        "the determinant of the solved block changes sign"
                        if kind == "singular"
                        else kind,
                    )
                g_prev[e] = g_new
            y = y_new
        nfev += 4 * m
        out[k + 1] = y
    return out, {"method": "rk4", "step_s": step, "nfev": nfev}


def adaptive(drive, K, events, y0, t0, pending, rtol, atol):
    """DOP853 from t0 until the last pending output or the first event (kind, t, y)."""
    from scipy.integrate import solve_ivp  # ~0.2 s to import: only when needed

    t_final = float(pending[-1])
    funcs = []
    for _, g in events:

        def event(tt, yy, g=g):
            return g(tt, yy)

        event.terminal = True
        funcs.append(event)
    last = [t0]
    guarded = guard_inputs(drive.rhs, t0, float(pending[-1]))  # non-finite inputs, stalls

    def rhs(tt, yy):
        last[0] = float(tt)
        return guarded(tt, yy, K)

    sol = solve_ivp(
        rhs, (t0, t_final), y0, method="DOP853", t_eval=pending, rtol=rtol, atol=atol, events=funcs
    )
    stop = None
    if sol.status == 1:
        hits = [(float(te[0]), k) for k, te in enumerate(sol.t_events) if te.size]
        te, k = min(hits)
        stop = (events[k][0], te, sol.y_events[k][0])
    elif sol.status != 0:
        raise SimulationError(f"integrator failed at t = {last[0]:.9g} s: {sol.message}")
    y_rows = np.asarray(sol.y, dtype=float).reshape(y0.size, -1).T  # [] when none reached
    return np.asarray(sol.t, dtype=float), y_rows, stop, int(sol.nfev)


def rk4(drive, K, events, y0, t0, pending, step):
    """Fixed-step RK4 from t0 through the pending outputs; events are checked after each
    step. A limit crossing is interpolated linearly within the step; a chart change happens
    at the end of the step where the chart degraded."""
    y, tk = y0.astype(float), t0
    rhs = guard_inputs(drive.rhs, t0)  # a non-finite input after t0: exit 1, with the time
    g_prev = [g(tk, y) for _, g in events]
    out_t, out_y, nfev = [], [], 0

    def done(stop):
        return np.array(out_t), np.array(out_y).reshape(-1, y0.size), stop, nfev

    for t_next in pending:
        span = t_next - tk
        m = max(1, math.ceil(span / step * (1 - STEP_SLACK)))
        h = span / m
        for j in range(m):
            tj = tk + j * h
            k1 = rhs(tj, y, K)
            k2 = rhs(tj + h / 2, y + h / 2 * k1, K)
            k3 = rhs(tj + h / 2, y + h / 2 * k2, K)
            k4 = rhs(tj + h, y + h * k3, K)
            nfev += 4
            y_new = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t_new = t_next if j == m - 1 else tj + h
            for e, (kind, g) in enumerate(events[1:], start=1):
                g_new = g(t_new, y_new)
                if g_new <= 0:
                    f = g_prev[e] / (g_prev[e] - g_new)
                    return done((kind, tj + f * h, y + f * (y_new - y)))
                g_prev[e] = g_new
            y = y_new
            if events[0][1](t_new, y) <= 0:  # the chart degraded: change after this step
                if j == m - 1:
                    out_t.append(t_next)
                    out_y.append(y)
                return done(("chart", t_new, y))
        tk = t_next
        out_t.append(t_next)
        out_y.append(y)
    return done(None)
