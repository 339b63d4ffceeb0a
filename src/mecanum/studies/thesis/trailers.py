"""The robot–trailer runs of thesis §2.6, checked against their closed forms.

* scenario 1 driven into its singular configuration, the rod along the trailer axle
  (:func:`singularity_run`, ERRATA TR3), with the fold's power laws (T14);
* Figs 2.16–2.18, scenario 2 towed from a misaligned start (:func:`scenario_2_run`),
  against tan(θ/2) = tan(θ0/2) e^(−x_G/l), beside the run of the printed +l row (TR4);
* Figs 2.19–2.21, scenario 4 with wheel 6 given (:func:`scenario_4_run`), against its
  closed form in s = x_G.

The inputs, which the thesis does not give (TR11), are those of
:mod:`~mecanum.studies.thesis.trailer_inputs`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from mecanum.articulated import ArticulatedModel, TrailerRun, TrailerSpec, simulate_trailer
from mecanum.errors import SingularConfigurationError
from mecanum.geometry import RobotSpec
from mecanum.studies.thesis import DEMO_T_END
from mecanum.studies.thesis.trailer_inputs import (
    HALF_TRACK,
    PHIDOT6_SLOPE,
    ROD_LENGTH,
    SCENARIO_4_PHIDOT6,
    TOW_RATE,
    TOW_SLOPE,
    TOWED_THETA0,
    TR3_BETA0,
    TR3_MARGIN,
    TR3_PHIDOT5,
    TR3_T_END,
    TR3_THETA0,
    TRAILER_WHEEL_RADIUS,
    rate_functions,
    thesis_trailer,
)

__all__ = [
    "FOLD_WINDOW",
    "Scenario2Result",
    "Scenario4Result",
    "SingularityResult",
    "scenario_2_run",
    "scenario_4_run",
    "singularity_run",
]

#: Span before t* over which the fold's power laws (T14) are fitted [s].
FOLD_WINDOW = 0.2


class _PrintedLateralRow(ArticulatedModel):
    """Scenario 2 with its no-side-slip rows as printed: +l in the θ̇ column (ERRATA TR4).

    The model's entry is −l by construction (hitch at G, joint at T); this model puts the
    printed +l there and changes nothing else, so that its runs show what the printed
    matrix does.
    """

    def constraint_matrix(self, q) -> np.ndarray:
        A = super().constraint_matrix(q).copy()
        for i, label in enumerate(self.mechanism.row_labels):
            if label.endswith("no side slip"):
                A[..., i, self.theta_index] = +self.trailer.rod_length
        return A


# -- scenario 1: the singular configuration (TR3) ---------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class SingularityResult:
    """Scenario 1 with wheels {1, 2, 3, 5} known, run into the fold of ERRATA TR3.

    Attributes
    ----------
    trailer : TrailerSpec
    texts : tuple of str
        φ̇1, φ̇2, φ̇3, φ̇5 [rad/s].
    known : tuple of int
        The known wheels (0-based).
    message : str
        The :class:`~mecanum.errors.SingularConfigurationError` of the run to TR3_T_END.
    t_star : float
        The singular time it names [s].
    run : TrailerRun
        The run to t* − TR3_MARGIN.
    gamma, tau : ndarray, shape (N,)
        β − θ [rad] and t* − t [s] along it.
    spread : float
        Relative spread of det A_U / cos(β − θ) along the run (0 in closed form).
    window : float
        The span of the fits [s].
    slope_cos, slope_rate : float
        Exponents of cos(β − θ) and |β̇| in (t* − t) (1/2 and −1/2 in the limit).
    description : str
        The model's analysis of the known set (``ArticulatedModel.known_set``).
    """

    trailer: TrailerSpec
    texts: tuple[str, ...]
    known: tuple[int, ...]
    message: str
    t_star: float
    run: TrailerRun
    gamma: np.ndarray
    tau: np.ndarray
    spread: float
    window: float
    slope_cos: float
    slope_rate: float
    description: str


def singularity_run(robot: RobotSpec, dt: float) -> SingularityResult:
    """Scenario 1, known {1, 2, 3, 5}: the run that stops at β − θ = −90° (TR3).

    Raises
    ------
    RuntimeError
        If the run does not reach its singular configuration, or its message names no time.
    """
    trailer = thesis_trailer(1)
    texts = [TOW_RATE] * 3 + [TR3_PHIDOT5]
    known = (0, 1, 2, 4)
    kw = dict(known=known, dt=dt, beta0=TR3_BETA0, theta0=TR3_THETA0)
    try:
        simulate_trailer(robot, trailer, rate_functions(texts), t_end=TR3_T_END, **kw)
    except SingularConfigurationError as exc:
        message = str(exc)
    else:
        raise RuntimeError("the TR3 run did not reach its singular configuration")
    found = re.match(r"t = (\S+) s", message)
    if found is None:
        raise RuntimeError(f"no time in the singular-configuration message: {message}")
    t_star = float(found.group(1))
    run = simulate_trailer(robot, trailer, rate_functions(texts), t_end=t_star - TR3_MARGIN, **kw)
    model = ArticulatedModel.of(robot, trailer)
    gamma = run.beta - run.theta
    tau = t_star - run.t
    # det A_U ∝ −l p cos(β − θ) (docs/theory/trailers.md §4) along the run.
    q = np.column_stack([run.pose, run.beta, run.theta, run.wheel_angles])
    A = model.constraint_matrix(q)[:, list(model.rows), :]
    known_cols = {model.wheel_index[k] for k in known}
    cols_u = [j for j in range(len(model.coordinates)) if j not in known_cols]
    dets = np.linalg.det(A[..., cols_u])
    ratio = dets / np.cos(gamma)
    # The fits use the samples of the last FOLD_WINDOW, at least the last three.
    near = np.flatnonzero((tau > 0) & (tau < FOLD_WINDOW))
    if near.size < 3:
        near = np.arange(tau.size - 3, tau.size)
    return SingularityResult(
        trailer=trailer,
        texts=tuple(texts),
        known=known,
        message=message,
        t_star=t_star,
        run=run,
        gamma=gamma,
        tau=tau,
        spread=float(np.ptp(ratio) / np.max(np.abs(ratio))),
        window=float(tau[near[0]]),
        slope_cos=float(np.polyfit(np.log(tau[near]), np.log(np.cos(gamma[near])), 1)[0]),
        slope_rate=float(np.polyfit(np.log(tau[near]), np.log(np.abs(run.beta_rate[near])), 1)[0]),
        description=model.known_set(known).description,
    )


# -- scenario 2: Figs 2.16–2.18 and the printed +l (TR4) ---------------------------------------


def _towed(theta0: float, x: np.ndarray, sign: float) -> np.ndarray:
    """tan(θ/2) = tan(θ0/2) e^(∓x/l), (T13): towed (sign −1) or, as printed, pushed (+1)."""
    return 2 * np.arctan(math.tan(theta0 / 2) * np.exp(sign * x / ROD_LENGTH))


@dataclass(frozen=True, slots=True, eq=False)
class Scenario2Result:
    """Scenario 2 (Figs 2.16–2.18): wheels 1–3 at TOW_RATE, θ0 = TOWED_THETA0.

    Attributes
    ----------
    trailer : TrailerSpec
    texts : tuple of str
        φ̇1, φ̇2, φ̇3 [rad/s].
    run, printed : TrailerRun
        The model, and the same with the printed +l lateral row (TR4).
    x_closed_form : ndarray, shape (N,)
        x_G = R t²/4 [m].
    theta_closed_form, printed_theta_closed_form : ndarray, shape (N,)
        θ of (T13), towed and pushed [rad].
    x_error, theta_error, printed_theta_error : float
        Largest relative errors.
    rates_closed_form : ndarray, shape (N, 2)
        φ̇5,6 = ẋ_G (cos θ ± (p/l) sin θ)/R_t [rad/s].
    rates_error : float
        max |φ̇5,6 − closed form| [rad/s].
    speed : ndarray, shape (N,)
        ẋ_G [m/s].
    rolling : float
        ẋ_G/R_t at the end [rad/s].
    """

    trailer: TrailerSpec
    texts: tuple[str, ...]
    run: TrailerRun
    printed: TrailerRun
    x_closed_form: np.ndarray
    theta_closed_form: np.ndarray
    printed_theta_closed_form: np.ndarray
    x_error: float
    theta_error: float
    printed_theta_error: float
    rates_closed_form: np.ndarray
    rates_error: float
    speed: np.ndarray
    rolling: float


def scenario_2_run(robot: RobotSpec, dt: float) -> Scenario2Result:
    """Figs 2.16–2.18: scenario 2 towed in from a misaligned start, and the printed +l row."""
    trailer = thesis_trailer(2)
    texts = [TOW_RATE] * 3
    kw = dict(known=(0, 1, 2), t_end=DEMO_T_END, dt=dt, theta0=TOWED_THETA0)
    run = simulate_trailer(robot, trailer, rate_functions(texts), **kw)
    printed = _PrintedLateralRow(robot, trailer).simulate(rate_functions(texts), **kw)
    R, l, p, Rt = robot.wheels[0].radius, ROD_LENGTH, HALF_TRACK, TRAILER_WHEEL_RADIUS
    t, x = run.t, run.pose[:, 0]
    x_cf = R * t**2 / 4
    th_cf = _towed(TOWED_THETA0, x, -1.0)
    th_pr_cf = _towed(TOWED_THETA0, printed.pose[:, 0], +1.0)
    # Rolling rows with ψ ≡ 0, ẏ = 0, θ̇ = −ẋ sin θ / l: φ̇5,6 = ẋ (cos θ ± (p/l) sin θ)/R_t.
    xd = run.velocity_world[:, 0]
    rates_cf = np.column_stack(
        [xd * (np.cos(th_cf) + s * p / l * np.sin(th_cf)) / Rt for s in (1, -1)]
    )
    return Scenario2Result(
        trailer=trailer,
        texts=tuple(texts),
        run=run,
        printed=printed,
        x_closed_form=x_cf,
        theta_closed_form=th_cf,
        printed_theta_closed_form=th_pr_cf,
        x_error=float(np.max(np.abs(x - x_cf) / np.where(x_cf > 0, x_cf, 1.0))),
        theta_error=float(np.max(np.abs(run.theta - th_cf) / np.abs(th_cf))),
        printed_theta_error=float(np.max(np.abs(printed.theta - th_pr_cf) / np.abs(th_pr_cf))),
        rates_closed_form=rates_cf,
        rates_error=float(np.max(np.abs(run.wheel_rates[:, 4:] - rates_cf))),
        speed=xd,
        rolling=xd[-1] / Rt,
    )


# -- scenario 4: Figs 2.19–2.21 ----------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class Scenario4Result:
    """Scenario 4 (Figs 2.19–2.21): wheels 1–3 at TOW_RATE and wheel 6 at SCENARIO_4_PHIDOT6.

    Attributes
    ----------
    trailer : TrailerSpec
    texts : tuple of str
        φ̇1, φ̇2, φ̇3, φ̇6 [rad/s].
    known : tuple of int
    run : TrailerRun
    a, k6 : float
        a = 2c R_t sin δ6 / R [1] and k6 = l cos δ6 + p sin δ6 [m] of row 6 in s = x_G.
    theta_closed_form : ndarray, shape (N,)
        θ from row 6 [rad].
    theta_inf : float
        The crab angle asin a − δ6 [rad].
    theta_error : float
        max |θ − closed form| [rad].
    rate4, rate5 : ndarray, shape (N,)
        φ̇4 = φ̇1 + φ̇2 − φ̇3 and φ̇5 from row 5 [rad/s].
    rate4_error, rate5_error : float
        Their largest differences from the run [rad/s].
    rolling : float
        R·TOW_SLOPE/R_t: the rate of a wheel 6 rolling behind the robot, per t [rad/s²].
    """

    trailer: TrailerSpec
    texts: tuple[str, ...]
    known: tuple[int, ...]
    run: TrailerRun
    a: float
    k6: float
    theta_closed_form: np.ndarray
    theta_inf: float
    theta_error: float
    rate4: np.ndarray
    rate5: np.ndarray
    rate4_error: float
    rate5_error: float
    rolling: float


def scenario_4_run(robot: RobotSpec, dt: float) -> Scenario4Result:
    """Figs 2.19–2.21: scenario 4 with wheels 1, 2, 3, 6 known, from θ0 = 0."""
    trailer = thesis_trailer(4)
    texts = [TOW_RATE] * 3 + [SCENARIO_4_PHIDOT6]
    known = (0, 1, 2, 5)
    run = simulate_trailer(
        robot, trailer, rate_functions(texts), known=known, t_end=DEMO_T_END, dt=dt, theta0=0.0
    )
    R, l, p, Rt = robot.wheels[0].radius, ROD_LENGTH, HALF_TRACK, TRAILER_WHEEL_RADIUS
    d5, d6 = trailer.roller_angles
    x = run.pose[:, 0]
    # Row 6 with ψ ≡ 0, v_G = (ẋ, 0), ẋ = R(0.5 t), φ̇6 = c t: in s = x_G,
    # dθ/ds = (a − sin(θ + δ6))/k6, a = 2 c R_t sin δ6 / R, k6 = l cos δ6 + p sin δ6; with
    # w = tan((θ + δ6)/2) and the roots w1,2 = (1 ± √(1 − a²))/a of a w² − 2w + a:
    # (w − w1)/(w − w2) = (w0 − w1)/(w0 − w2) e^(√(1 − a²) s/k6).
    c_rate, c_tow = PHIDOT6_SLOPE, TOW_SLOPE
    a = c_rate * Rt * math.sin(d6) / (R * c_tow)
    k6 = l * math.cos(d6) + p * math.sin(d6)
    k5 = l * math.cos(d5) - p * math.sin(d5)
    root = math.sqrt(1 - a * a)
    w1, w2 = (1 + root) / a, (1 - root) / a
    w0 = math.tan((0.0 + d6) / 2)
    r = (w0 - w1) / (w0 - w2) * np.exp(root * x / k6)
    th_cf = 2 * np.arctan((w1 - r * w2) / (1 - r)) - d6
    # Fig 2.21: φ̇4 from the robot alone, φ̇4 = φ̇1 + φ̇2 − φ̇3 (kinematics.md (K8)).
    r4 = run.wheel_rates[:, 0] + run.wheel_rates[:, 1] - run.wheel_rates[:, 2]
    # Row 5: R_t sin δ5 φ̇5 = ẋ sin(θ + δ5) + θ̇ k5.
    xd = run.velocity_world[:, 0]
    r5 = (xd * np.sin(run.theta + d5) + run.theta_rate * k5) / (Rt * math.sin(d5))
    return Scenario4Result(
        trailer=trailer,
        texts=tuple(texts),
        known=known,
        run=run,
        a=a,
        k6=k6,
        theta_closed_form=th_cf,
        theta_inf=math.asin(a) - d6,
        theta_error=float(np.max(np.abs(run.theta - th_cf))),
        rate4=r4,
        rate5=r5,
        rate4_error=float(np.max(np.abs(run.wheel_rates[:, 3] - r4))),
        rate5_error=float(np.max(np.abs(run.wheel_rates[:, 4] - r5))),
        rolling=R * c_tow / Rt,
    )
