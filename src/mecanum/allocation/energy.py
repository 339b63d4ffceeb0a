"""Voltages, currents, powers and their time integrals along an allocation, (A5)–(A7), (A16).

The motor quantities of torques τ at wheel rates φ̇ (through each wheel's motor), the
mechanical power τ·φ̇, and the energies, integrated by composite Simpson over the samples.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from mecanum.allocation.model import AllocationModel


def _cumulative(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """∫ y dt from t[0] along axis 0: composite Simpson (A16); zeros for one sample."""
    if t.size < 2:
        return np.zeros_like(y)
    from scipy.integrate import cumulative_simpson

    return cumulative_simpson(y, x=t, axis=0, initial=0.0)


def _energetics(model: AllocationModel, t, torques, rates):
    """Voltages, currents, powers and their integrals of torques at wheel rates, (A5)–(A7)."""
    volts = amps = p_el = copper = e_el = e_cu = None
    if model.motors is not None:
        volts = model.voltages(torques, rates)
        amps = model.currents(volts, rates)
        p_el = np.sum(volts * amps, axis=1)
        copper = np.sum(model._resistance * amps**2, axis=1)
        e_el, e_cu = _cumulative(p_el, t), _cumulative(copper, t)
    p_mech = np.sum(torques * rates, axis=1)
    return volts, amps, p_el, copper, e_el, e_cu, p_mech, _cumulative(p_mech, t)
