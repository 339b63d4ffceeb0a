"""Calibration: the robot's effective parameters identified from a measured run.

:func:`calibrate` fits, by ``scipy.optimize.least_squares``, the parameters a user of a
Mecanum robot finds off in practice — per-wheel effective radius, per-wheel effective
roller angle, the lever arms l1, l2, d1, d2 (or one scale of all wheel positions for other
layouts), a strafe efficiency η — and, from voltage logs, the motor constants and the
wheel friction (Coulomb and viscous). ``docs/theory/calibration.md`` derives it.

Kinematics (C1)–(C3): the run is cut into windows that share no sample; in window k the
encoders turned Δφ_k and the ground truth moved the body by D_k = ∫ν dt. Rigid rolling
gives Δφ_k = J_B(θ) D_k exactly, so the residual

    r_k(θ) = Δφ_k − J_B(θ) D_k          (n per window)

is exact for any motion, linear in 1/R_i, and uses no derivative of noisy data. (The
alternative, the odometry pose against the ground truth, accumulates the encoder noise
into a random walk whose residuals are correlated over the whole run, and its
sensitivities grow with time: worse conditioned and with no valid σ²(JᵀJ)⁻¹.) The
ground truth's noise enters through D_k, so the residuals are weighted by their
covariance Σ_r(θ) = S₀ + J_B(θ) Σ_D J_B(θ)ᵀ per window (Σ_D from the pose noise, S₀ from
a first, unweighted fit): the maximum-likelihood estimate of this errors-in-variables
problem (C3). The covariance of the estimate is the sandwich form of s² (JᵀJ)⁻¹ at the
solution (C4).

Identifiability (C5): the singular values of the Jacobian with columns scaled by each
parameter's natural size show directions the run cannot see. A direction along one
parameter is a parameter the run does not excite (a forward-only run cannot see η or
the lever arms); a direction across several is a set of parameters that enter only in
combination (l1, l2, d1, d2 enter a Mecanum robot's kinematics only through the four
sums l·cot δ' + d: three combinations of four). Those directions are held fixed and
reported. The ground truth's noise makes a column that should be zero (the lateral motion
of a forward-only run) merely small, so each parameter is also screened: its sensitivity
must clearly exceed what the noise alone gives, its linearised σ must stay below
EXCITATION_LIMIT of its size, and the fit must not move it by more than MAX_CHANGE;
otherwise it is reported as not excited and held at its nominal value.

Motor and friction (C6)–(C8): the reduced dynamics M_r ν̇ + c(ν) = J_Bᵀ τ integrated over
short windows (no differentiation of noisy data),

    M_r Δν_k + ∫c(ν) dt = J_Bᵀ [a ∫U dt − c Δφ_k − τ_c ∫tanh(φ̇/ω_s) dt],

is linear in the motor gain a = η N k_t/R_a, the damping c = η N² k_t k_e/R_a + b and the
Coulomb friction τ_c. Back-EMF damping and viscous friction b enter only as their sum c
unless currents are logged; then U = R_a I + k_e N φ̇ gives R_a and k_e, hence k_t and b.
The dynamics of :mod:`mecanum.dynamics` have no friction term, so friction is identified
from this balance driven by the measured rates (no simulation whose drift would swamp the
fit) and reported; the robot file has no friction keys.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from mecanum.errors import ComputationError, ConfigError, DataFormatError, InputError
from mecanum.geometry import RobotSpec
from mecanum.kinematics import KinematicModel
from mecanum.motor import MotorSpec
from mecanum.verify.compare import (
    COULOMB_SMOOTHING,
    DEFAULT_WINDOW,
    Comparison,
    DriveFriction,
    Increments,
    compare,
)
from mecanum.verify.measured import MeasuredRun

__all__ = [
    "EXCITATION_LIMIT",
    "GROUPS",
    "MOTOR_WINDOW",
    "Calibration",
    "MotorFit",
    "apply_parameters",
    "calibrate",
    "parameter_names",
]

#: The parameter groups :func:`calibrate` accepts (besides single parameter names).
GROUPS = ("radius", "roller_angle", "lever_arms", "strafe_efficiency", "motor")
#: A parameter whose 1-σ uncertainty exceeds this fraction of its natural size (the
#: nominal radius or lever arm; 1 for η and the lever scale; 1 rad for a roller angle)
#: is not excited by the run: it is held at its nominal value, with a warning. 5 % is
#: coarser than any useful calibration (radius errors of practical interest are 1–5 %).
EXCITATION_LIMIT = 0.05
#: Singular values of the scaled Jacobian below this fraction of the largest are exact
#: null directions (parameters that only enter in combination, or not at all): algebraic
#: combinations give 1e-15, the weakest real excitation in a noisy run ~1e-3.
RANK_RTOL = 1e-8
#: Window length [s] of the motor identification: short enough to resolve the step
#: responses (mechanical time constants of 0.05–0.5 s), long enough to average noise.
MOTOR_WINDOW = 0.05
#: Screening: a direction is informative only if its information exceeds the noise's own
#: by this many standard deviations of the noise part (which scatters by √(2/K)).
NOISE_MARGIN = 4.0
#: Electrical fit: a change of the voltage by more than this fraction of its largest value
#: between two samples is a step, and the windows across it are left out.
VOLTAGE_STEP = 0.05
#: A fit that moves a parameter by more than this fraction of its size (a radius to 1.5×
#: nominal, η to 0.5 or 1.5) is explaining noise with it: it is held instead.
MAX_CHANGE = 0.5
#: A null-space projector entry above this links two parameters into a combination.
_LINK = 1e-6
#: What excites each group, for the warnings.
_NEEDS = {
    "radius": "any driving of the wheel",
    "roller_angle": "sideways (strafe) motion",
    "strafe_efficiency": "sideways (strafe) motion",
    "lever_arms": "rotation of the robot",
    "lever_scale": "rotation of the robot",
    "motor": "voltage steps of several sizes (accelerations at several speeds)",
}


def _rectangular(robot: RobotSpec) -> bool:
    """True for the four-wheel layout of thesis §2.2 (wheels at (±l, ±d), heading 0)."""
    if robot.n_wheels != 4 or any(abs(w.heading) > 1e-12 for w in robot.wheels):
        return False
    w = robot.wheels
    same = math.isclose
    return (w[0].x > 0 and w[2].x < 0 and w[0].y > 0 and w[1].y < 0
            and same(w[0].x, w[1].x) and same(w[2].x, w[3].x)
            and same(w[0].y, w[2].y) and same(w[1].y, w[3].y))  # fmt: skip


def _mecanum_wheels(robot: RobotSpec) -> bool:
    return any(abs(math.cos(w.roller_angle)) > 1e-9 for w in robot.wheels)


def _kinematic_names(robot: RobotSpec, group: str) -> list[str]:
    n = robot.n_wheels
    if group == "radius":
        return [f"radius_{i}" for i in range(1, n + 1)]
    if group == "roller_angle":
        return [f"roller_angle_{i}" for i in range(1, n + 1)]
    if group == "lever_arms":
        return ["l1", "l2", "d1", "d2"] if _rectangular(robot) else ["lever_scale"]
    if group == "strafe_efficiency":
        return ["strafe_efficiency"]
    return []


def parameter_names(
    robot: RobotSpec, parameters: Iterable[str] | None = None, run: MeasuredRun | None = None
) -> tuple[list[str], bool]:
    """The kinematic parameters to fit, and whether to fit the motor.

    Parameters
    ----------
    robot : RobotSpec
    parameters : iterable of str, optional
        Group names (:data:`GROUPS`) or single names (``radius_2``, ``l1``, ...).
        Default: every radius, the lever arms, the strafe efficiency (Mecanum wheels
        only) and, when ``run`` has voltages and the robot a ``[body]`` and motors, the
        motor.
    run : MeasuredRun, optional
        Decides the default motor fit.

    Raises
    ------
    ConfigError
        For an unknown name, listing the known ones.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> parameter_names(preset("thesis"))
    (['radius_1', 'radius_2', 'radius_3', 'radius_4', 'l1', 'l2', 'd1', 'd2', \
'strafe_efficiency'], False)
    """
    if parameters is None:
        groups = ["radius", "lever_arms"]
        if _mecanum_wheels(robot):
            groups.append("strafe_efficiency")
        names = [p for g in groups for p in _kinematic_names(robot, g)]
        motor = (
            run is not None
            and run.voltage is not None
            and robot.body is not None
            and not robot.wheels_without_motor()
        )
        return names, motor
    known = [p for g in GROUPS[:4] for p in _kinematic_names(robot, g)]
    names: list[str] = []
    motor = False
    bad = []
    for p in parameters:
        if p == "motor":
            motor = True
        elif p in GROUPS:
            names += [q for q in _kinematic_names(robot, p) if q not in names]
        elif p in known:
            if p not in names:
                names.append(p)
        else:
            bad.append(p)
    if bad:
        raise ConfigError(
            f"unknown calibration parameter(s) {', '.join(map(repr, bad))}; known: groups "
            f"{', '.join(GROUPS)} or single parameters {', '.join(known)}"
        )
    return names, motor


def _nominal_values(robot: RobotSpec, names: list[str]) -> np.ndarray:
    w = robot.wheels
    out = []
    for p in names:
        if p.startswith("radius_"):
            out.append(w[int(p[7:]) - 1].radius)
        elif p.startswith("roller_angle_"):
            out.append(w[int(p[13:]) - 1].roller_angle)
        elif p == "l1":
            out.append(w[0].x)
        elif p == "l2":
            out.append(-w[2].x)
        elif p == "d1":
            out.append(w[0].y)
        elif p == "d2":
            out.append(-w[1].y)
        else:  # strafe_efficiency, lever_scale
            out.append(1.0)
    return np.array(out, dtype=float)


def _scales(robot: RobotSpec, names: list[str], nominal: np.ndarray) -> np.ndarray:
    """Natural size of each parameter (for the scaled Jacobian and the excitation test)."""
    out = []
    for p, v in zip(names, nominal, strict=True):
        if p.startswith("roller_angle_"):
            out.append(1.0)
        elif p in ("l1", "l2", "d1", "d2"):
            out.append(abs(v) if v != 0 else KinematicModel.of(robot).length_scale)
        else:
            out.append(abs(v) if v != 0 else 1.0)
    return np.array(out)


def apply_parameters(robot: RobotSpec, values: dict[str, float]) -> RobotSpec:
    """``robot`` with kinematic parameters replaced: a new, validated RobotSpec.

    ``radius_i`` [m] and ``roller_angle_i`` [rad] replace wheel i's; ``l1, l2, d1, d2`` [m]
    place the wheels of the four-wheel layout at (l1, d1), (l1, −d2), (−l2, d1),
    (−l2, −d2); ``lever_scale`` multiplies every wheel position; ``strafe_efficiency`` η
    turns every roller angle to the effective δ' with tan δ' = η tan δ (the lateral
    speed per wheel rate grows by 1/η for the model, i.e. the robot achieves η times the
    lateral speed the nominal model expects), applied after the roller angles.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> r = apply_parameters(preset("thesis"), {"radius_2": 0.0095, "strafe_efficiency": 0.9})
    >>> r.wheels[1].radius, round(math.degrees(r.wheels[0].roller_angle), 4)
    (0.0095, 41.9872)
    """
    wheels = list(robot.wheels)
    for p, v in values.items():
        if p.startswith("radius_"):
            i = int(p[7:]) - 1
            wheels[i] = replace(wheels[i], radius=float(v))
        elif p.startswith("roller_angle_"):
            i = int(p[13:]) - 1
            wheels[i] = replace(wheels[i], roller_angle=float(v))
    if any(p in values for p in ("l1", "l2", "d1", "d2")):
        nominal = dict(
            zip(
                ("l1", "l2", "d1", "d2"),
                _nominal_values(robot, ["l1", "l2", "d1", "d2"]),
                strict=True,
            )
        )
        lv = {k: float(values.get(k, nominal[k])) for k in nominal}
        places = ((lv["l1"], lv["d1"]), (lv["l1"], -lv["d2"]),
                  (-lv["l2"], lv["d1"]), (-lv["l2"], -lv["d2"]))  # fmt: skip
        wheels = [replace(w, x=x, y=y) for w, (x, y) in zip(wheels, places, strict=True)]
    if "lever_scale" in values:
        s = float(values["lever_scale"])
        wheels = [replace(w, x=w.x * s, y=w.y * s) for w in wheels]
    if "strafe_efficiency" in values:
        eta = float(values["strafe_efficiency"])
        wheels = [replace(w, roller_angle=math.atan2(eta * math.sin(w.roller_angle),
                                                     math.cos(w.roller_angle)))
                  for w in wheels]  # fmt: skip
    return replace(robot, wheels=tuple(wheels))


def _jacobian_derivatives(robot, names, x0, idx, scale) -> np.ndarray:
    """∂J_B/∂u_j for the active parameters (scaled), shape (p, n, 3), central differences."""
    eps = 1e-6
    out = []
    for j in idx:
        xp, xm = x0.copy(), x0.copy()
        xp[j] += eps * scale[j]
        xm[j] -= eps * scale[j]
        out.append((_jacobian_of(robot, names, xp) - _jacobian_of(robot, names, xm)) / (2 * eps))
    return np.array(out)


def _jacobian_of(robot: RobotSpec, names: list[str], x: np.ndarray) -> np.ndarray:
    """J_B of the robot with parameters ``x`` (no cached model: x changes every call)."""
    from mecanum.kinematics import wheel_jacobian

    return wheel_jacobian(apply_parameters(robot, dict(zip(names, x, strict=True))))


# -- weighted linear-or-not least squares with covariance ---------------------------------


@dataclass(frozen=True, slots=True)
class _Fit:
    x: np.ndarray
    cov: np.ndarray
    s2: float
    rms_raw: np.ndarray
    m: int
    singular_values: np.ndarray


def _whitener(S: np.ndarray) -> np.ndarray:
    """L⁻¹ with L Lᵀ = S, a residual covariance (floored so that it stays invertible)."""
    floor = max(np.trace(S) / S.shape[0], 1e-300) * 1e-10
    L = np.linalg.cholesky(S + floor * np.eye(S.shape[0]))
    return np.linalg.inv(L)


def _psd_part(S: np.ndarray) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (S + S.T))
    return (v * np.clip(w, 0.0, None)) @ v.T


def _weighted_fit(
    rows_of, x0: np.ndarray, scale: np.ndarray, basis: np.ndarray, noise_of=None
) -> _Fit:
    """Minimise Σ_k r_kᵀ Σ_r⁻¹ r_k, x = x0 + scale ⊙ (basis z); two passes (FGLS).

    Pass 1 is unweighted. Its residuals estimate the per-window covariance; with
    ``noise_of`` (x ↦ J(x) Σ_D J(x)ᵀ, the part the ground truth's noise contributes
    through the model) that part follows the parameters in pass 2 and the rest S₀ is held:
    Σ_r(x) = S₀ + J(x) Σ_D J(x)ᵀ. Minimising with this weight is the maximum-likelihood
    estimate of the errors-in-variables problem (docs/theory/calibration.md (C3)); with a
    fixed weight the noisy regressor D would bias the radii up.
    """
    from scipy.optimize import least_squares

    r = basis.shape[1]

    def x_of(z):
        return x0 + scale * (basis @ z)

    def run(weight_of, z0):
        def fun(z):
            x = x_of(z)
            return (rows_of(x) @ weight_of(x).T).ravel()

        return least_squares(
            fun,
            z0,
            method="lm",
            jac="3-point",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=200 * (r + 1),
        )

    n_cols = rows_of(x0).shape[1]
    eye = np.eye(n_cols)
    first = run(lambda x: eye, np.zeros(r))
    x1 = x_of(first.x)
    rows = rows_of(x1)
    k = rows.shape[0]
    S = rows.T @ rows / max(k - r / n_cols, 1.0)
    if noise_of is None:
        W = _whitener(S)

        def weight_of(x):
            return W
    else:
        S0 = _psd_part(S - noise_of(x1))

        def weight_of(x):
            return _whitener(S0 + noise_of(x))

    second = run(weight_of, first.x)
    m = second.fun.size
    Jz = second.jac
    s2 = float(second.fun @ second.fun) / max(m - r, 1)
    sv = np.linalg.svd(Jz, compute_uv=False)
    # Covariance: the sandwich (JᵀJ)⁻¹ (Σ_k g_k g_kᵀ) (JᵀJ)⁻¹ with g_k = J_kᵀ r_k summed
    # over window k. It equals s² (JᵀJ)⁻¹ when the estimated weight is the true residual
    # covariance, and stays right when it is not (the weight is itself estimated from
    # the residuals; docs/theory/calibration.md (C4)).
    bread = np.linalg.pinv(Jz.T @ Jz)
    g = (Jz * second.fun[:, None]).reshape(k, n_cols, r).sum(axis=1)
    cov_z = bread @ (g.T @ g) @ bread * k / max(k - r, 1)
    cov_u = basis @ cov_z @ basis.T
    cov = cov_u * np.outer(scale, scale)
    rows = rows_of(x_of(second.x))
    return _Fit(
        x=x_of(second.x),
        cov=cov,
        s2=s2,
        rms_raw=np.sqrt(np.mean(rows**2, axis=0)),
        m=m,
        singular_values=sv,
    )


def _scaled_jacobian(rows_of, x0: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """d r / d u at x0 with x = x0 + scale ⊙ u, shape (K, n, p) (central differences)."""
    eps = 1e-6
    cols = []
    for j in range(x0.size):
        xp, xm = x0.copy(), x0.copy()
        xp[j] += eps * scale[j]
        xm[j] -= eps * scale[j]
        cols.append((rows_of(xp) - rows_of(xm)) / (2 * eps))
    return np.stack(cols, axis=-1)


def _null_space(A: np.ndarray) -> np.ndarray:
    """Orthonormal null directions (columns) of the scaled Jacobian A (K, n, p)."""
    A = A.reshape(-1, A.shape[-1])
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    smax = s[0] if s.size and s[0] > 0 else 1.0
    rank = int(np.sum(s > RANK_RTOL * smax))
    return vt[rank:].T


def pose_noise(pose) -> tuple[float, float]:
    """σ of white noise on a ground-truth pose series: (position [m], heading [rad]).

    From fourth differences, which remove smooth motion (a fourth difference of the motion
    is x⁗ Δt⁴, negligible at log rates; second differences would still see the
    centripetal acceleration of a fast turn): for white noise of σ, Δ⁴p has σ √70. The
    median absolute deviation (× 1.4826) ignores the few samples where the motion itself
    changes abruptly.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.linspace(0, 10, 2001)
    >>> pose = np.stack([0.1 * t, np.sin(t), 0 * t], 1) + rng.normal(0, 1e-3, (2001, 3))
    >>> [round(v, 4) for v in pose_noise(pose)]
    [0.001, 0.001]
    """
    p = np.asarray(pose, dtype=float)
    if p.shape[0] < 9:
        return 0.0, 0.0
    d4 = np.diff(p, n=4, axis=0)
    mad = 1.4826 * np.median(np.abs(d4 - np.median(d4, axis=0)), axis=0) / math.sqrt(70)
    return float(math.sqrt(0.5 * (mad[0] ** 2 + mad[1] ** 2))), float(mad[2])


def _linear_sigma(rows_of, x0, A, basis, G, cov_D) -> np.ndarray:
    """σ of u (scaled parameters) of the Gauss–Newton step from x0: the screening.

    The information AᵀA is corrected for the ground truth's noise: a regressor that is
    pure noise (the lateral displacement of a forward-only run) has a non-zero column,
    and without the correction the fit would "explain" the ground-truth noise with it
    (errors in variables). E[noise part of AᵀA]_jl = K tr(G_jᵀ WᵀW G_l Σ_D).
    """
    r0 = rows_of(x0)
    K, n, _ = A.shape
    Az = A @ basis  # (K, n, r)
    z, *_ = np.linalg.lstsq(Az.reshape(K * n, -1), -r0.ravel(), rcond=None)
    r1 = r0 + Az @ z
    W = _whitener(r1.T @ r1 / max(K - basis.shape[1] / n, 1.0))
    Aw = np.einsum("ij,kjr->kir", W, A).reshape(K * n, -1)
    rw = (r1 @ W.T).ravel()
    s2 = float(rw @ rw) / max(rw.size - basis.shape[1], 1)
    WG = np.einsum("ij,pjk->pik", W, G)  # (p, n, 3)
    noise = K * np.einsum("pik,kl,qil->pq", WG, cov_D, WG)
    raw = Aw.T @ Aw
    # A parameter whose sensitivity is not clearly above what the noise alone gives (its
    # ratio raw / noise below 1 + NOISE_MARGIN·√(2/K): the noise part itself scatters by
    # √(2/K)) is not excited: its column is the ground truth's noise.
    with np.errstate(over="ignore"):
        snr = np.diag(raw) / np.maximum(np.diag(noise), 1e-300)
    flat = (snr < 1.0 + NOISE_MARGIN * math.sqrt(2.0 / K)) & (np.diag(noise) > 0)
    if flat.any():
        return np.where(flat, 1e300 / np.maximum(snr, 1e-300), 0.0)
    info = basis.T @ (raw - noise) @ basis
    w, v = np.linalg.eigh(0.5 * (info + info.T))
    good = w > max(w.max(), 1e-300) * 1e-12
    out = np.sqrt(
        np.clip(np.diag(basis @ (s2 * (v[:, good] / w[good]) @ v[:, good].T) @ basis.T), 0, None)
    )
    if good.all():
        return out
    # A direction with no information beyond the noise: infinite σ along it; the
    # parameter that carries most of it is the one to hold first.
    weight = np.abs(basis @ v[:, ~good]).max(axis=1)
    return np.where(weight > 0.5 * weight.max(), 1e300 * weight, out)


def _groups(null: np.ndarray, names: list[str]) -> list[list[int]]:
    """Parameters linked by the null space, as connected groups of indices."""
    if null.size == 0:
        return []
    P = null @ null.T
    p = len(names)
    seen: set[int] = set()
    out = []
    for j in range(p):
        if j in seen or P[j, j] <= _LINK:
            continue
        group, stack = [], [j]
        while stack:
            k = stack.pop()
            if k in seen:
                continue
            seen.add(k)
            group.append(k)
            stack += [m for m in range(p) if m not in seen and abs(P[k, m]) > _LINK]
        out.append(sorted(group))
    return out


def _group_of(name: str) -> str:
    if name.startswith("radius_"):
        return "radius"
    if name.startswith("roller_angle_"):
        return "roller_angle"
    if name in ("l1", "l2", "d1", "d2"):
        return "lever_arms"
    return name


def _describe_combination(names, idx, null, scale) -> str:
    """The undetermined change of a combination group, in the parameters' own units."""
    v = np.linalg.svd(null[idx], full_matrices=False)[0][:, 0] * scale[idx]
    v = v / v[np.argmax(np.abs(v))]
    terms = " ".join(
        f"{'+' if c >= 0 else '−'} {abs(c):.3g}·{names[i]}"
        for c, i in zip(v, idx, strict=True)
        if abs(c) > 1e-6
    )
    return terms.lstrip("+ ")


# -- motor and friction --------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MotorFit:
    """Motor constants and wheel friction identified from a voltage log.

    Attributes
    ----------
    values, sigma : dict
        ``motor_gain_Nm_V`` a = η N k_t/R_a, ``motor_damping_Nm_s_rad`` c (back-EMF
        damping η N² k_t k_e/R_a plus viscous friction), ``coulomb_friction_Nm`` τ_c; with
        currents also ``armature_resistance_ohm`` R_a, ``back_emf_constant_V_s_rad`` k_e,
        ``torque_constant_Nm_A`` k_t and ``viscous_friction_Nm_s_rad`` b (σ by linear
        propagation).
    nominal : dict
        The same quantities of the nominal motor (friction 0).
    motor : MotorSpec or None
        The identified motor for the robot file (None if the fit is not physical).
    friction : DriveFriction
    """

    values: dict
    sigma: dict
    nominal: dict
    motor: MotorSpec | None
    friction: DriveFriction


def _window_indices(t: np.ndarray, window: float) -> list[tuple[int, int]]:
    out, k = [], 0
    while k < t.size - 1:
        stop = max(int(np.searchsorted(t, t[k] + window * (1 - 1e-9))), k + 1)
        if stop > t.size - 1:
            break
        out.append((k, stop))
        k = stop + 1
    return out


def _fit_motor(
    robot: RobotSpec, run: MeasuredRun, warnings: list[str], smoothing: float
) -> MotorFit | None:
    from scipy.integrate import trapezoid

    if robot.body is None:
        warnings.append(
            f"motor: not identified: robot {robot.name!r} has no [body] (the "
            "dynamics need the mass and inertia)"
        )
        return None
    if robot.wheels_without_motor():
        warnings.append(
            "motor: not identified: the robot file needs a [motor] (its gear "
            "ratio and efficiency are kept)"
        )
        return None
    motors = [robot.motor_of(i) for i in range(robot.n_wheels)]
    if any(m != motors[0] for m in motors):
        warnings.append("motor: the wheels have different motors; one motor is fitted for all")
    m0 = motors[0]
    N, eta = m0.gear_ratio, m0.efficiency
    from mecanum.dynamics.reduced import DynamicModel

    dyn = DynamicModel(robot)
    J = dyn.kinematics.jacobian
    P = dyn.kinematics.solver(tuple(range(robot.n_wheels)))
    t = run.t
    rates = run.wheel_rates()
    phi = run.wheel_angles()
    nu = rates @ P.T
    bias = dyn.bias(nu)
    sat = np.tanh(rates / smoothing)
    dt = np.diff(t)
    lhs, A_u, A_c, A_f = [], [], [], []
    for a, b in _window_indices(t, MOTOR_WINDOW):
        sl = slice(a, b + 1)
        lhs.append(dyn.reduced_mass @ (nu[b] - nu[a]) + trapezoid(bias[sl], t[sl], axis=0))
        # The logged voltage is held from its sample to the next (zero-order hold).
        A_u.append(J.T @ (run.voltage[a:b] * dt[a:b, None]).sum(axis=0))
        A_c.append(-J.T @ (phi[b] - phi[a]))
        A_f.append(-J.T @ trapezoid(sat[sl], t[sl], axis=0))
    lhs, A = np.array(lhs), np.stack([np.array(A_u), np.array(A_c), np.array(A_f)], axis=-1)
    if lhs.shape[0] < 6:
        warnings.append("motor: not identified: the run is too short for the motor windows")
        return None
    a_nom = eta * N * m0.torque_constant_per_volt
    c_nom = eta * N**2 * m0.speed_constant
    x0 = np.array([a_nom, c_nom, 0.0])
    scale = np.array([a_nom, c_nom, max(a_nom * m0.nominal_voltage * 0.01, 1e-12)])

    def rows_of(x):
        return A @ x - lhs

    fit = _weighted_fit(rows_of, x0, scale, np.eye(3))
    sig = np.sqrt(np.clip(np.diag(fit.cov), 0, None))
    names = ("motor_gain_Nm_V", "motor_damping_Nm_s_rad", "coulomb_friction_Nm")
    values = dict(zip(names, (float(v) for v in fit.x), strict=True))
    sigma = dict(zip(names, (float(v) for v in sig), strict=True))
    nominal = {names[0]: a_nom, names[1]: c_nom, names[2]: 0.0}
    for name, v, s, sc in zip(names, fit.x, sig, scale, strict=True):
        if not s < EXCITATION_LIMIT * max(abs(v), sc) * 4:
            warnings.append(
                f"{name}: not excited by this run (σ = {s:.3g}); it needs {_NEEDS['motor']}"
            )
    a, c, tau_c = fit.x
    viscous = 0.0
    motor = None
    if run.current is not None:
        ra, ke_n, sra, ske_n = _fit_electrical(run, _window_indices(t, MOTOR_WINDOW))
        ke = ke_n / N
        kt = a * ra / (eta * N)
        b_visc = c - a * N * ke
        skt = abs(kt) * math.hypot(sigma[names[0]] / a, sra / ra)
        sb = math.hypot(sigma[names[1]], N * math.hypot(ke * sigma[names[0]], a * ske_n / N))
        values.update(
            armature_resistance_ohm=ra,
            back_emf_constant_V_s_rad=ke,
            torque_constant_Nm_A=kt,
            viscous_friction_Nm_s_rad=b_visc,
        )
        sigma.update(
            armature_resistance_ohm=sra,
            back_emf_constant_V_s_rad=ske_n / N,
            torque_constant_Nm_A=skt,
            viscous_friction_Nm_s_rad=sb,
        )
        nominal.update(
            armature_resistance_ohm=m0.resistance,
            back_emf_constant_V_s_rad=m0.back_emf_constant,
            torque_constant_Nm_A=m0.torque_constant,
            viscous_friction_Nm_s_rad=0.0,
        )
        viscous = max(b_visc, 0.0)
        if ra > 0 and kt > 0 and ke > 0:
            motor = MotorSpec.from_electrical(
                resistance=ra,
                torque_constant=kt,
                back_emf_constant=ke,
                nominal_voltage=m0.nominal_voltage,
                gear_ratio=N,
                efficiency=eta,
                max_current=m0.max_current,
                max_speed=m0.max_speed,
            )
    else:
        warnings.append(
            "motor_damping_Nm_s_rad: the back-EMF damping η N² k_t k_e / R_a and the viscous "
            "friction b appear only in combination (their sum); log the currents I{i}_A to "
            "separate them. The robot file gets an ideal motor (k_e = k_t) with this total "
            "damping; k_t and R_a appear only as k_t / R_a"
        )
        if a > 0 and c > 0:
            k = c / (a * N)
            motor = MotorSpec.from_electrical(
                resistance=eta * N * k / a,
                torque_constant=k,
                back_emf_constant=k,
                nominal_voltage=m0.nominal_voltage,
                gear_ratio=N,
                efficiency=eta,
                max_current=m0.max_current,
                max_speed=m0.max_speed,
            )
    if motor is None:
        warnings.append(
            "motor: the identified constants are not physical (not all > 0); "
            "the robot file keeps the nominal motor"
        )
    friction = DriveFriction(coulomb=max(float(tau_c), 0.0), viscous=viscous, smoothing=smoothing)
    return MotorFit(values=values, sigma=sigma, nominal=nominal, motor=motor, friction=friction)


def _fit_electrical(run: MeasuredRun, windows):
    """R_a [Ω] and k_e N [V·s/rad] from U = R_a I + k_e N φ̇, with σ.

    Integrated over each window, so that no derivative of the encoder angles is needed:
    Σ U_j Δt_j (voltages held, zero-order hold) = R_a ∫I dt + k_e N (φ_b − φ_a); one row
    per window and wheel (windows share no sample, so the rows are independent).
    """
    from scipy.integrate import trapezoid
    from scipy.optimize import least_squares

    t, phi = run.t, run.wheel_angles()
    dt = np.diff(t)
    lhs, a_i, a_w = [], [], []
    step = VOLTAGE_STEP * max(float(np.abs(run.voltage).max()), 1e-300)
    for a, b in windows:
        # Across a voltage step the current jumps (no inductance in the model): no
        # quadrature over the samples integrates it, so such windows are left out.
        if np.abs(np.diff(run.voltage[a : b + 1], axis=0)).max(initial=0.0) > step:
            continue
        lhs.append((run.voltage[a:b] * dt[a:b, None]).sum(axis=0))
        a_i.append(trapezoid(run.current[a : b + 1], t[a : b + 1], axis=0))
        a_w.append(phi[b] - phi[a])
    U = np.concatenate(lhs)
    A = np.stack([np.concatenate(a_i), np.concatenate(a_w)], axis=1)
    colscale = np.maximum(np.sqrt(np.mean(A**2, axis=0)), 1e-300)

    def fun(x):
        return A @ (x / colscale) - U

    res = least_squares(fun, np.zeros(2), method="lm")
    s2 = float(res.fun @ res.fun) / max(U.size - 2, 1)
    cov = s2 * np.linalg.pinv(res.jac.T @ res.jac)
    x = res.x / colscale
    sig = np.sqrt(np.clip(np.diag(cov), 0, None)) / colscale
    return float(x[0]), float(x[1]), float(sig[0]), float(sig[1])


# -- the calibration -----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Calibration:
    """A calibration's result.

    Attributes
    ----------
    robot : RobotSpec
        The calibrated robot (roller angles carry η; motor identified where possible).
    nominal : RobotSpec
    values, nominal_values : dict of str → float
        Estimated and nominal parameters, SI (radii and lever arms [m], roller angles
        [rad], η [1]); motor quantities are in ``motor``.
    sigma : dict of str → float or None
        1-σ uncertainty of each estimate, from the covariance at the solution; None for a
        parameter held at its nominal value.
    status : dict of str → str
        ``identified``; ``combination`` (only a combination is determined; the
        undetermined direction is held at nominal and σ is conditional on it);
        ``not excited`` (held at nominal).
    warnings : tuple of str
    before, after : Comparison
        The nominal and the calibrated model against the run.
    strafe_efficiency : float or None
        η, the ratio of achieved to model lateral speed (1 without the parameter).
    motor : MotorFit or None
    fit : dict
        ``windows``, ``residual_rms_rad`` (per wheel), ``whitened_variance`` s²,
        ``singular_values`` (scaled Jacobian), ``condition_number``.
    """

    robot: RobotSpec
    nominal: RobotSpec
    values: dict
    nominal_values: dict
    sigma: dict
    status: dict
    warnings: tuple[str, ...]
    before: Comparison
    after: Comparison
    strafe_efficiency: float | None
    motor: MotorFit | None
    fit: dict

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix (p, p) of the kinematic estimates (order of ``values``); NaN
        rows and columns for parameters held at nominal."""
        return self.fit.get("correlation", np.zeros((0, 0)))

    @property
    def covariance(self) -> np.ndarray:
        """Covariance (p, p) of the kinematic estimates, SI (order of ``values``); NaN for
        parameters held at nominal. For ``combination`` parameters it is conditional on
        the undetermined direction held at nominal."""
        return self.fit.get("covariance", np.zeros((0, 0)))

    def to_dict(self) -> dict:
        """JSON-ready: parameters with σ and status, warnings, before/after metrics."""
        params = {}
        for p, v in self.values.items():
            params[p] = {
                "value": float(v),
                "nominal": float(self.nominal_values[p]),
                "sigma": None if self.sigma[p] is None else float(self.sigma[p]),
                "status": self.status[p],
                "unit": "rad"
                if p.startswith("roller_angle_")
                else "1"
                if p in ("strafe_efficiency", "lever_scale")
                else "m",
            }
        motor = None
        if self.motor is not None:
            motor = {
                k: {
                    "value": float(v),
                    "sigma": float(self.motor.sigma[k]),
                    "nominal": float(self.motor.nominal.get(k, math.nan)),
                }
                for k, v in self.motor.values.items()
            }
        fit = {k: v for k, v in self.fit.items() if k not in ("correlation", "covariance")}
        return {
            "parameters": params,
            "strafe_efficiency": self.strafe_efficiency,
            "motor": motor,
            "warnings": list(self.warnings),
            "fit": fit,
            "before": self.before.to_dict(),
            "after": self.after.to_dict(),
        }


def _kinematic_fit(robot, inc: Increments, names, warnings, noise):
    """Fit, check identifiability, hold what the run cannot see; return the pieces."""
    x_nom = _nominal_values(robot, names)
    scale = _scales(robot, names, x_nom)
    D, dphi = inc.displacement_body, inc.wheel_increments
    sp, spsi = noise
    # Window displacements difference two noisy poses: Σ_D = 2 diag(σp², σp², σψ²).
    cov_D = 2.0 * np.diag([sp**2, sp**2, spsi**2])
    status = dict.fromkeys(names, "identified")
    active = list(range(len(names)))

    def rows_for(idx):
        def rows_of(xa):
            x = x_nom.copy()
            x[idx] = xa
            return dphi - D @ _jacobian_of(robot, names, x).T

        return rows_of

    def noise_for(idx):
        def noise_of(xa):
            x = x_nom.copy()
            x[idx] = xa
            J = _jacobian_of(robot, names, x)
            return J @ cov_D @ J.T

        return noise_of

    for _ in range(len(names) + 1):
        idx = np.array(active, dtype=int)
        if idx.size == 0:
            return x_nom, {p: None for p in names}, status, None
        rows_of = rows_for(idx)
        A = _scaled_jacobian(rows_of, x_nom[idx], scale[idx])
        null = _null_space(A)
        sub = [names[i] for i in idx]
        combos = _groups(null, sub)
        basis = np.eye(idx.size)
        if null.size:
            basis = np.linalg.svd(np.eye(idx.size) - null @ null.T)[0][
                :, : idx.size - null.shape[1]
            ]
        dropped = [int(idx[g[0]]) for g in combos if len(g) == 1]
        if dropped:
            for j in dropped:
                status[names[j]] = "not excited"
                warnings.append(
                    f"{names[j]}: not excited by this run (no sensitivity at "
                    f"all); it needs {_NEEDS[_group_of(names[j])]}; held at "
                    "its nominal value"
                )
            active = [j for j in active if j not in dropped]
            continue
        # Screening on the linearised problem: a parameter the run barely sees would wander
        # far in the nonlinear fit (η → ∞ turns the rollers parallel to the wheel plane).
        G = _jacobian_derivatives(robot, names, x_nom, idx, scale)
        rel = _linear_sigma(rows_of, x_nom[idx], A, basis, G, cov_D)
        worst = int(np.argmax(np.where(np.isfinite(rel), rel, np.inf)))
        if not rel[worst] <= EXCITATION_LIMIT:
            # Hold the least determined parameter and screen again: one at a time, since
            # holding one may make the others determinable.
            j = int(idx[worst])
            status[names[j]] = "not excited"
            warnings.append(
                f"{names[j]}: not excited by this run: "
                + (
                    f"it is determined only to ±{rel[worst]:.1%} of its size"
                    if rel[worst] < 1e100
                    else "its motion is below the ground truth's noise"
                )
                + f"; it needs {_NEEDS[_group_of(names[j])]}; held at its nominal value"
            )
            active = [k for k in active if k != j]
            continue
        for g in combos:
            for k in g:
                status[sub[k]] = "combination"
            cnull = null[g]
            warnings.append(
                f"{', '.join(sub[k] for k in g)}: appear only in combination; the run "
                f"determines {len(g) - np.linalg.matrix_rank(cnull, 1e-6)} of {len(g)} "
                f"combinations, and cannot see the change "
                f"{_describe_combination(sub, g, null, scale[idx])} × ε, which is held fixed "
                "(the fit moves only across it, from the nominal values)"
            )
        fit = _weighted_fit(rows_of, x_nom[idx], scale[idx], basis, noise_for(idx))
        # The undetermined directions depend on the other parameters (l/η + d: the
        # direction turns with η), so the fit is relinearised where it landed until the
        # null space is that of the solution.
        for _ in range(5 if null.size else 0):
            null2 = _null_space(_scaled_jacobian(rows_of, fit.x, scale[idx]))
            if null2.shape != null.shape or np.abs(null2 @ null2.T - null @ null.T).max() < 1e-9:
                break
            null = null2
            basis = np.linalg.svd(np.eye(idx.size) - null @ null.T)[0][
                :, : idx.size - null.shape[1]
            ]
            fit = _weighted_fit(rows_of, fit.x, scale[idx], basis, noise_for(idx))
        sig = np.sqrt(np.clip(np.diag(fit.cov), 0, None))
        moved = np.abs(fit.x - x_nom[idx]) / scale[idx]
        worst = int(np.argmax(moved))
        if moved[worst] > MAX_CHANGE:
            # Effective parameters stay within ±50 % of nominal on any real robot; a fit
            # that moves one further is explaining noise with it (errors in variables).
            j = int(idx[worst])
            status[names[j]] = "not excited"
            warnings.append(
                f"{names[j]}: not determined by this run: the fit moved it by "
                f"{moved[worst]:.0%} of its size; it needs {_NEEDS[_group_of(names[j])]}; "
                "held at its nominal value"
            )
            for k in active:
                if status[names[k]] == "combination":
                    status[names[k]] = "identified"
            warnings[:] = [w for w in warnings if "appear only in combination" not in w]
            active = [k for k in active if k != j]
            continue
        x = x_nom.copy()
        x[idx] = fit.x
        sigma = {p: None for p in names}
        for k, j in enumerate(idx):
            sigma[names[j]] = float(sig[k])
        info = {
            "windows": inc.count,
            "residual_rms_rad": [float(v) for v in fit.rms_raw],
            "whitened_variance": fit.s2,
            "singular_values": [float(v) for v in fit.singular_values],
            "condition_number": float(fit.singular_values[0] / fit.singular_values[-1])
            if fit.singular_values.size and fit.singular_values[-1] > 0
            else None,
            "correlation": _correlation(fit.cov, idx, len(names)),
            "covariance": _embed(fit.cov, idx, len(names)),
        }
        return x, sigma, status, info
    raise ComputationError("calibration: the identifiability check did not settle")


def _embed(cov: np.ndarray, idx: np.ndarray, p: int) -> np.ndarray:
    out = np.full((p, p), np.nan)
    out[np.ix_(idx, idx)] = cov
    return out


def _correlation(cov: np.ndarray, idx: np.ndarray, p: int) -> np.ndarray:
    out = np.full((p, p), np.nan)
    d = np.sqrt(np.clip(np.diag(cov), 1e-300, None))
    c = cov / np.outer(d, d)
    out[np.ix_(idx, idx)] = c
    return out


def calibrate(
    robot: RobotSpec,
    run: MeasuredRun,
    *,
    parameters: Iterable[str] | None = None,
    window: float = DEFAULT_WINDOW,
    coulomb_smoothing: float = COULOMB_SMOOTHING,
) -> Calibration:
    """Identify the robot's effective parameters from a measured run.

    Parameters
    ----------
    robot : RobotSpec
        The nominal robot.
    run : MeasuredRun
        With ground-truth pose and wheel angles or rates; voltages (and currents) for the
        motor.
    parameters : iterable of str, optional
        Groups (:data:`GROUPS`: ``radius``, ``roller_angle``, ``lever_arms``,
        ``strafe_efficiency``, ``motor``) or single names (``radius_3``, ``l1``, ...);
        default see :func:`parameter_names`.
    window : float
        Window length [s] of the kinematic residuals.
    coulomb_smoothing : float
        ω_s [rad/s] of the Coulomb friction model tanh(φ̇/ω_s).

    Returns
    -------
    Calibration

    Raises
    ------
    ConfigError
        Unknown parameter names.
    DataFormatError
        A run without ground truth, with the wrong number of wheels, or too short.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> from mecanum.verify.synthetic import synthetic_run
    >>> nominal = preset("thesis")
    >>> true = apply_parameters(nominal, {"radius_1": 0.0097})
    >>> cal = calibrate(nominal, synthetic_run(true, excitation="mixed"), parameters=["radius"])
    >>> round(cal.values["radius_1"], 9), cal.after.position_rmse_m < 1e-9
    (0.0097, True)
    """
    if run.n_wheels != robot.n_wheels:
        raise DataFormatError(
            f"{run.source}: the log has {run.n_wheels} wheels, robot "
            f"{robot.name!r} has {robot.n_wheels}"
        )
    names, fit_motor = parameter_names(robot, parameters, run)
    if fit_motor and run.voltage is None:
        raise DataFormatError(f"{run.source}: the motor calibration needs voltages U{{i}}_V")
    warnings: list[str] = []
    before = compare(robot, run, window=window)
    inc = before.increments
    x_nom = _nominal_values(robot, names)
    info: dict = {"windows": inc.count}
    if names:
        x, sigma, status, info = _kinematic_fit(robot, inc, names, warnings, pose_noise(run.pose))
        info = info or {"windows": inc.count}
    else:
        x, sigma, status = x_nom, {}, {}
    values = dict(zip(names, (float(v) for v in x), strict=True))
    try:
        calibrated = apply_parameters(robot, values)
    except InputError as exc:
        raise ComputationError(f"calibration gave an impossible robot: {exc}") from exc
    motor_fit = None
    if fit_motor:
        motor_fit = _fit_motor(calibrated, run, warnings, coulomb_smoothing)
        if motor_fit is not None and motor_fit.motor is not None:
            calibrated = replace(
                calibrated,
                motor=motor_fit.motor,
                wheels=tuple(replace(w, motor=None) for w in calibrated.wheels),
            )
    calibrated = replace(
        calibrated,
        description=(
            f"calibrated from {run.source} by mecanum verify --calibrate; nominal {robot.name!r}"
        ),
    )
    after = compare(
        calibrated, run, window=window, friction=None if motor_fit is None else motor_fit.friction
    )
    eta = values.get("strafe_efficiency")
    return Calibration(
        robot=calibrated,
        nominal=robot,
        values=values,
        nominal_values=dict(zip(names, (float(v) for v in x_nom), strict=True)),
        sigma=sigma,
        status=status,
        warnings=tuple(warnings),
        before=before,
        after=after,
        strafe_efficiency=None if eta is None else float(eta),
        motor=motor_fit,
        fit=info,
    )
