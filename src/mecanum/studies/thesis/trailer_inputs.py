"""The inputs of the demo's robot–trailer runs, which the thesis does not give (ERRATA TR11).

The trailer of each §2.6 scenario (:func:`thesis_trailer`), the wheel rates and initial
angles of the runs. Every section of the demo states them.
"""

from __future__ import annotations

import math

from mecanum.articulated import TrailerSpec
from mecanum.expressions import parse_expression

__all__ = [
    "HALF_TRACK",
    "PHIDOT6_SLOPE",
    "ROD_LENGTH",
    "SCENARIO_4_PHIDOT6",
    "TOWED_THETA0",
    "TOW_RATE",
    "TOW_SLOPE",
    "TR3_BETA0",
    "TR3_MARGIN",
    "TR3_PHIDOT5",
    "TR3_THETA0",
    "TR3_T_END",
    "TRAILER_ROLLERS_DEG",
    "TRAILER_WHEEL_RADIUS",
    "rate_functions",
    "thesis_trailer",
]

#: Rod length l [m] (ERRATA TR11: not given by the thesis).
ROD_LENGTH = 0.3
#: Half track p of the trailer [m] (TR11).
HALF_TRACK = 0.1
#: Trailer wheel radius R_t [m]: the TU Ilmenau Mecanum wheel is Ø129 mm (thesis Fig 3.1).
TRAILER_WHEEL_RADIUS = 0.0645
#: Roller angles (δ5, δ6) of the Mecanum trailer [deg], mirrored like the robot's (TR11).
TRAILER_ROLLERS_DEG = (45.0, -45.0)
#: φ̇1 = φ̇2 = φ̇3 = TOW_SLOPE·t in every trailer run [rad/s]: the thesis' input for
#: Figs 2.16–2.18 (line 872); with it the robot drives straight ahead, x_G = R t²/4.
TOW_SLOPE = 0.5
TOW_RATE = f"{TOW_SLOPE!r}*t"
#: Initial trailer heading θ0 of scenario 2 [rad]: misaligned, so that the trailer has to
#: swing in behind the robot (our choice; the thesis does not say).
TOWED_THETA0 = 0.5
#: φ̇6 = PHIDOT6_SLOPE·t of scenario 4 [rad/s] (our choice: the thesis gives none, TR11).
#: Less than the rate of a wheel rolling behind the robot, (R/R_t)·0.5 t.
PHIDOT6_SLOPE = 0.05
SCENARIO_4_PHIDOT6 = f"{PHIDOT6_SLOPE!r}*t"
#: The run of ERRATA TR3: φ̇5(t) [rad/s], β0 and θ0 [rad], and a span that passes t*.
TR3_PHIDOT5 = "0.05*t"
TR3_BETA0, TR3_THETA0 = 0.4, 0.1
TR3_T_END = 12.0
#: The run shown for TR3 stops this long before the singular time t* [s].
TR3_MARGIN = 1e-6


def thesis_trailer(scenario: int) -> TrailerSpec:
    """The trailer of thesis §2.6 scenario 1–4, with the inputs of ERRATA TR11.

    l = 0.3 m, p = 0.1 m, R_t = 0.0645 m; conventional wheels (scenarios 1, 2) or Mecanum
    wheels with rollers (45°, −45°) (3, 4); a free rod–trailer joint (1, 3) or fixed at
    β = θ (2, 4); the hitch at G and the joint at T.

    Examples
    --------
    >>> [thesis_trailer(s).scenario for s in (1, 2, 3, 4)]
    [1, 2, 3, 4]
    >>> thesis_trailer(4).roller_angles == (math.pi / 4, -math.pi / 4)
    True
    """
    mecanum = scenario in (3, 4)
    return TrailerSpec(
        rod_length=ROD_LENGTH,
        half_track=HALF_TRACK,
        wheel_radius=TRAILER_WHEEL_RADIUS,
        wheel_type="mecanum" if mecanum else "conventional",
        roller_angles=tuple(math.radians(d) for d in TRAILER_ROLLERS_DEG) if mecanum else None,
        joint="fixed" if scenario in (2, 4) else "free",
    )


def rate_functions(texts) -> list:
    """The rate expressions φ̇_k(t) as functions of t (the sidecars record the texts)."""
    return [parse_expression(t, name=f"phidot{i + 1}") for i, t in enumerate(texts)]
