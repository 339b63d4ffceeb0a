"""The thesis' equations of motion (8)–(10) exactly as printed, kept to show where they fail.

Thesis §2.4 writes the dynamics of the four-wheel robot with equal wheels in the
world frame as (its (11)–(13))::

    a11 ẍ + a12 ÿ + a13 ψ̈ + a14 ẋψ̇ + a15 ẏψ̇ + a16 ψ̇² = f1(t, ψ)        (8)
    a21 ẍ + a22 ÿ + a23 ψ̈ + a24 ẋψ̇ + a25 ẏψ̇ + a26 ψ̇² = f2(t, ψ)        (9)
    a31 ẍ + a32 ÿ + a33 ψ̈ + a34 ẋψ̇ + a35 ẏψ̇          = f3(t, ψ)        (10)

i.e. ``A(ψ) (ẍ, ÿ, ψ̈) + B(ψ) (ẋψ̇, ẏψ̇, ψ̇²) = f(t, ψ)``. This module implements
those coefficients as printed, with one exception: the lost bracket of
``ERRATA.md`` D3 — the printed ``(−l1 − l2)`` in a13, a16, a26, a31, a34, a35 is
read as the intended ``−(l1 − l2) = −Δl``, a notation slip whose intent is clear
from the thesis' own derivatives of T. What remains are the real errors:

- D9: a33 lacks the wheels' ``2 m_w (l1² + l2² + d1² + d2²)`` (the thesis' T drops
  ``m_w Σ (x_i² + y_i²) ψ̇²``, D3);
- D10: a34 and a35 carry spurious ``2 m_w`` parts — the ẋψ̇, ẏψ̇ terms of the
  thesis' ψ-equation (3) that cancel against −∂T/∂ψ (D2, D4). The printed a34
  part, ``2 m_w (−Δl cos ψ − Δd sin ψ)``, even differs in the sign of its Δd term
  from eq (3)'s ``+Δd sin ψ``; it is implemented as printed.

D6 (the printed φ̈_i lacks ``+ ẏ ψ̇ S_i``) does **not** enter (8)–(10): the printed
a15, a25, a35 are exactly the ẏψ̇ coefficients that the correct φ̈_i produce
(with the printed φ̈_i they would have no J_w33 part). It enters only
:meth:`PrintedThesisModel.wheel_accelerations`, which gives the printed formula.

``corrected=True`` applies D9 and D10 (and D6 to ``wheel_accelerations``): it is (D9a)
of ``docs/theory/dynamics.md`` and equals :class:`~mecanum.dynamics.reduced.DynamicModel`,
(D7), after converting ν̇ to world accelerations, (ẍ, ÿ) = R(ψ)(v̇ + ω E v). The
printed form violates the power balance (D8) whenever ψ̇ ≠ 0 on an off-centre
robot, or ψ̈ ≠ 0 on any robot with m_w ≠ 0.

Notation (``ERRATA.md``): Δl = l1 − l2, Δd = d1 − d2, S_i = sin(ψ + δ_i),
C_i = cos(ψ + δ_i), s_i = sin δ_i, c_i = −x_i cos δ_i − y_i sin δ_i (the yaw column of
the constraints), k_i = J_w33 / (R² s_i²), m = m_G + 4 m_w.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mecanum._validation import as_float_array
from mecanum.dynamics.reduced import DynamicModel
from mecanum.errors import ConfigError, SimulationError
from mecanum.frames import world_to_body
from mecanum.geometry import RobotSpec
from mecanum.integrate import Adaptive, solve

__all__ = ["PrintedRun", "PrintedThesisModel", "ThesisParameters", "simulate_printed"]

#: Relative tolerance when checking that the robot has the thesis' layout and equal wheels:
#: the values come from the same floats, so only round-off of hand-built specs is allowed.
_LAYOUT_RTOL = 1e-12
#: Absolute tolerances of the integrator are this fraction of rtol times each state's scale.
_ATOL_FRACTION = 1e-3

TorqueFunction = Callable[[float], float]


@dataclass(frozen=True, slots=True, kw_only=True)
class ThesisParameters:
    """The symbols of thesis §2.4 for one robot (equal wheels).

    Attributes
    ----------
    l1, l2 : float
        Front and rear axle distances from G [m] (wheels 1, 2 at +l1; 3, 4 at −l2).
    d1, d2 : float
        Left and right track distances from G [m] (wheels 1, 3 at +d1; 2, 4 at −d2).
    radius : float
        R [m].
    roller_angles : tuple of 4 float
        δ_1..δ_4 [rad].
    body_mass, body_inertia : float
        m_G [kg], J_Gzz [kg·m²].
    wheel_mass, wheel_inertia_vertical, wheel_inertia_axle : float
        m_w [kg], J_w22 [kg·m²], J_w33 [kg·m²] of each wheel.
    """

    l1: float
    l2: float
    d1: float
    d2: float
    radius: float
    roller_angles: tuple[float, float, float, float]
    body_mass: float
    body_inertia: float
    wheel_mass: float
    wheel_inertia_vertical: float
    wheel_inertia_axle: float

    @classmethod
    def of(cls, robot: RobotSpec) -> ThesisParameters:
        """Read the thesis' symbols from a four-wheel robot built like :func:`mecanum_robot`.

        l1 = wheels[0].x, d1 = wheels[0].y, d2 = −wheels[1].y, l2 = −wheels[2].x.

        Raises
        ------
        ConfigError
            Listing every way the robot differs from the thesis' robot: not four
            wheels, no body, wheels not at (l1, d1), (l1, −d2), (−l2, d1), (−l2, −d2),
            headings ≠ 0, or wheels of different radius, mass or inertia.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> p = ThesisParameters.of(preset("thesis"))
        >>> p.l1, p.d2, p.radius
        (0.1, 0.05, 0.01)
        """
        if not isinstance(robot, RobotSpec):
            raise ConfigError(f"robot must be a RobotSpec, got {type(robot).__name__}")
        label = f"robot {robot.name!r}"
        if robot.n_wheels != 4:
            raise ConfigError(
                f"{label}: the printed thesis equations are for 4 wheels, got {robot.n_wheels}"
            )
        w = robot.wheels
        problems = []
        if robot.body is None:
            problems.append(
                f"{label}: dynamics needs the chassis mass and inertia: add [body] "
                "with mass_kg and inertia_kg_m2"
            )
        l1, d1, d2, l2 = w[0].x, w[0].y, -w[1].y, -w[2].x
        expected = ((l1, d1), (l1, -d2), (-l2, d1), (-l2, -d2))
        for i, (wheel, (ex, ey)) in enumerate(zip(w, expected, strict=True)):
            if not (_close(wheel.x, ex) and _close(wheel.y, ey)):
                problems.append(
                    f"{label}: wheels[{i}] ({wheel.name}) is at ({wheel.x:g}, {wheel.y:g}) m; the "
                    f"thesis layout (l1 = {l1:g}, l2 = {l2:g}, d1 = {d1:g}, d2 = {d2:g}) puts it "
                    f"at ({ex:g}, {ey:g}) m"
                )
            if wheel.heading != 0.0:
                problems.append(
                    f"{label}: wheels[{i}] ({wheel.name}): heading_deg must be 0 in "
                    f"the thesis layout, got {math.degrees(wheel.heading):g}"
                )
        for key in ("radius", "mass", "inertia_axle", "inertia_vertical"):
            values = [getattr(x, key) for x in w]
            if not all(_close(v, values[0]) for v in values):
                problems.append(
                    f"{label}: the thesis assumes equal wheels; {key} differs: "
                    f"{', '.join(f'{v:g}' for v in values)}"
                )
        if problems:
            raise ConfigError(problems=problems)
        return cls(
            l1=float(l1),
            l2=float(l2),
            d1=float(d1),
            d2=float(d2),
            radius=float(w[0].radius),
            roller_angles=tuple(float(x.roller_angle) for x in w),
            body_mass=float(robot.body.mass),
            body_inertia=float(robot.body.inertia),
            wheel_mass=float(w[0].mass),
            wheel_inertia_vertical=float(w[0].inertia_vertical),
            wheel_inertia_axle=float(w[0].inertia_axle),
        )


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= _LAYOUT_RTOL * max(abs(a), abs(b), 1e-300)


class PrintedThesisModel:
    """The thesis' (8)–(10) for one robot: printed, or with ERRATA D9/D10 applied.

    Parameters
    ----------
    robot : RobotSpec
        Four equal wheels in the layout of :func:`~mecanum.geometry.mecanum_robot`,
        with a body; see :meth:`ThesisParameters.of`.
    corrected : bool, default False
        False: the coefficients as printed (with only the D3 bracket read as intended).
        True: a33 gains ``2 m_w (l1² + l2² + d1² + d2²)`` (D9), the ``2 m_w`` parts of
        a34, a35 are dropped (D10), and :meth:`wheel_accelerations` includes ẏψ̇ S_i (D6).

    Notes
    -----
    With ``P = 2 m_w (−Δl sin ψ − Δd cos ψ)`` and ``Q = 2 m_w (Δl cos ψ − Δd sin ψ)``
    (so dP/dψ = −Q, dQ/dψ = P), the printed coefficients are::

        a11 = m + Σ k_i S_i²      a12 = −Σ k_i S_i C_i   a13 = P + Σ k_i S_i c_i
        a21 = a12                 a22 = m + Σ k_i C_i²   a23 = Q − Σ k_i C_i c_i
        a31 = a13                 a32 = a23              a33 = J_Gzz + 4 J_w22 + Σ k_i c_i²
        a14 = Σ k_i S_i C_i       a15 = Σ k_i S_i²       a16 = −Q
        a24 = −Σ k_i C_i²         a25 = −Σ k_i S_i C_i   a26 = P
        a34 = 2 m_w (−Δl cos ψ − Δd sin ψ) + Σ k_i c_i C_i
        a35 = P + Σ k_i c_i S_i                          (a36 = 0)
        f = Σ_i M_i / (R s_i) · (S_i, −C_i, c_i)

    Derivation and the corrected equations: ``docs/theory/dynamics.md`` (D1)–(D10)
    and its section "Where the thesis as printed differs".

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> printed = PrintedThesisModel(preset("thesis"))
    >>> acc = printed.accelerations(0.0, [0.0, 0.0, 0.0], [1e-3] * 4)  # equal torques
    >>> bool(acc[0] > 0 and abs(acc[1]) < 1e-15 and abs(acc[2]) < 1e-12)
    True
    """

    def __init__(self, robot: RobotSpec, *, corrected: bool = False) -> None:
        p = ThesisParameters.of(robot)
        self.robot = robot
        self.parameters = p
        self.corrected = bool(corrected)
        delta = np.array(p.roller_angles)
        x = np.array([p.l1, p.l1, -p.l2, -p.l2])
        y = np.array([p.d1, -p.d2, p.d1, -p.d2])
        s = np.sin(delta)
        self._delta = delta
        self._s = s
        self._c = -x * np.cos(delta) - y * np.sin(delta)  # c_i, constraint yaw column
        self._k = p.wheel_inertia_axle / (p.radius**2 * s**2)  # k_i = J_w33 / (R s_i)²
        self._force_scale = 1.0 / (p.radius * s)  # 1 / (R s_i)
        self._m = p.body_mass + 4.0 * p.wheel_mass
        self._dl = p.l1 - p.l2
        self._dd = p.d1 - p.d2
        wheel_yaw = 2.0 * p.wheel_mass * (p.l1**2 + p.l2**2 + p.d1**2 + p.d2**2)
        self._a33_const = (
            p.body_inertia
            + 4.0 * p.wheel_inertia_vertical
            + float(np.sum(self._k * self._c**2))
            + (wheel_yaw if self.corrected else 0.0)
        )
        for a in (self._delta, self._s, self._c, self._k, self._force_scale):
            a.setflags(write=False)

    def coefficients(self, psi) -> tuple[np.ndarray, np.ndarray]:
        """The coefficient matrices A(ψ) and B(ψ) of (8)–(10).

        Parameters
        ----------
        psi : array_like, shape (...)
            Heading ψ [rad].

        Returns
        -------
        A : ndarray, shape (..., 3, 3)
            ``A[..., i−1, j−1] = a_ij`` for j = 1, 2, 3: the coefficients of (ẍ, ÿ, ψ̈)
            [kg, kg, kg·m; …; kg·m, kg·m, kg·m²].
        B : ndarray, shape (..., 3, 3)
            ``B[..., i−1, j−4] = a_ij`` for j = 4, 5, 6: the coefficients of the
            velocity products (ẋψ̇, ẏψ̇, ψ̇²); ``B[..., 2, 2] = a36 = 0``.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> A, B = PrintedThesisModel(preset("thesis")).coefficients(0.0)
        >>> A.shape, bool(np.allclose(A, A.T))
        ((3, 3), True)
        """
        psi = np.asarray(psi, dtype=float)
        theta = psi[..., None] + self._delta
        S, C = np.sin(theta), np.cos(theta)
        k, c, mw2 = self._k, self._c, 2.0 * self.parameters.wheel_mass
        sn, cs = np.sin(psi), np.cos(psi)
        P = mw2 * (-self._dl * sn - self._dd * cs)
        Q = mw2 * (self._dl * cs - self._dd * sn)
        kSS, kCC, kSC = (k * S * S).sum(-1), (k * C * C).sum(-1), (k * S * C).sum(-1)
        kSc, kCc = (k * S * c).sum(-1), (k * C * c).sum(-1)
        a13 = P + kSc
        a23 = Q - kCc
        A = np.empty((*psi.shape, 3, 3))
        A[..., 0, 0] = self._m + kSS
        A[..., 0, 1] = A[..., 1, 0] = -kSC
        A[..., 0, 2] = A[..., 2, 0] = a13
        A[..., 1, 1] = self._m + kCC
        A[..., 1, 2] = A[..., 2, 1] = a23
        A[..., 2, 2] = self._a33_const
        B = np.empty((*psi.shape, 3, 3))
        B[..., 0, 0] = kSC
        B[..., 0, 1] = kSS
        B[..., 0, 2] = -Q
        B[..., 1, 0] = -kCC
        B[..., 1, 1] = -kSC
        B[..., 1, 2] = P
        B[..., 2, 0] = kCc
        B[..., 2, 1] = kSc
        B[..., 2, 2] = 0.0
        if not self.corrected:  # the spurious parts, D10
            B[..., 2, 0] += mw2 * (-self._dl * cs - self._dd * sn)  # sign of Δd as printed
            B[..., 2, 1] += P
        return A, B

    def generalized_forces(self, psi, torques) -> np.ndarray:
        """f(t, ψ) of (8)–(10): Σ_i M_i / (R s_i) · (S_i, −C_i, c_i).

        Parameters
        ----------
        psi : array_like, shape (...)
            Heading ψ [rad].
        torques : array_like, shape (..., 4)
            Wheel torques M_i [N·m], positive driving the wheel forward.

        Returns
        -------
        ndarray, shape (..., 3)
            [N, N, N·m].
        """
        psi = np.asarray(psi, dtype=float)
        tau = as_float_array("torques", torques, 4)
        theta = psi[..., None] + self._delta
        g = tau * self._force_scale
        return np.stack(
            [(g * np.sin(theta)).sum(-1), -(g * np.cos(theta)).sum(-1), (g * self._c).sum(-1)],
            axis=-1,
        )

    def accelerations(self, psi, velocity_world, torques) -> np.ndarray:
        """(ẍ, ÿ, ψ̈) from (11)–(13): A (ẍ, ÿ, ψ̈) = f − B (ẋψ̇, ẏψ̇, ψ̇²).

        Parameters
        ----------
        psi : array_like, shape (...)
            Heading ψ [rad].
        velocity_world : array_like, shape (..., 3)
            (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]) of G in the world frame.
        torques : array_like, shape (..., 4)
            Wheel torques M_i [N·m].

        Returns
        -------
        ndarray, shape (..., 3)
            (ẍ [m/s²], ÿ [m/s²], ψ̈ [rad/s²]) in the world frame.

        Raises
        ------
        numpy.linalg.LinAlgError
            If A(ψ) is singular (possible only for the printed a33 on a strongly
            off-centre robot; the corrected A is a mass matrix, positive definite).
        """
        v = as_float_array("velocity_world", velocity_world, 3)
        A, B = self.coefficients(psi)
        w = v[..., 2]
        products = np.stack([v[..., 0] * w, v[..., 1] * w, w * w], axis=-1)
        rhs = self.generalized_forces(psi, torques) - np.einsum("...ij,...j->...i", B, products)
        return np.linalg.solve(A, rhs[..., None])[..., 0]

    def wheel_accelerations(self, psi, velocity_world, acceleration_world) -> np.ndarray:
        """φ̈_i [rad/s²] from the differentiated constraints, shape (..., 4).

        Printed (``corrected=False``): ``φ̈_i = (ẍ S_i − ÿ C_i + ψ̈ c_i + ẋψ̇ C_i) / (R s_i)``,
        missing ``+ ẏψ̇ S_i`` (ERRATA D6); corrected: (D6) of ``docs/theory/dynamics.md``,
        ``φ̈_i = (ẍ S_i − ÿ C_i + ψ̈ c_i + ψ̇ (ẋ C_i + ẏ S_i)) / (R s_i)``.

        Parameters
        ----------
        psi : array_like, shape (...)
        velocity_world, acceleration_world : array_like, shape (..., 3)
            (ẋ, ẏ, ψ̇) [m/s, m/s, rad/s] and (ẍ, ÿ, ψ̈) [m/s², m/s², rad/s²].
        """
        psi = np.asarray(psi, dtype=float)
        v = as_float_array("velocity_world", velocity_world, 3)
        a = as_float_array("acceleration_world", acceleration_world, 3)
        theta = psi[..., None] + self._delta
        S, C = np.sin(theta), np.cos(theta)
        w = v[..., 2, None]
        num = (
            a[..., 0, None] * S
            - a[..., 1, None] * C
            + a[..., 2, None] * self._c
            + w * v[..., 0, None] * C
        )
        if self.corrected:
            num = num + w * v[..., 1, None] * S
        return num * self._force_scale


@dataclass(frozen=True, slots=True)
class PrintedRun:
    """A run of (11)–(13) sampled at the output times (time-major arrays).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s], 0, dt, …, t_end.
    pose : ndarray, shape (N, 3)
        (x [m], y [m], ψ [rad]) of G in the world frame.
    velocity_world : ndarray, shape (N, 3)
        (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]).
    kinetic_energy : ndarray, shape (N,)
        The true T = ½ νᵀ M_r ν [J] of the state (``DynamicModel.kinetic_energy``),
        whatever equations produced it.
    input_work : ndarray, shape (N,)
        W(t) = ∫₀ᵗ Σ M_i φ̇_i dt [J], with φ̇ from the (correct) constraints.
    robot : RobotSpec
    corrected : bool
        Whether ERRATA D9/D10 were applied.
    solver : dict
        JSON-ready solver settings and statistics.
    """

    t: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    kinetic_energy: np.ndarray
    input_work: np.ndarray
    robot: RobotSpec
    corrected: bool
    solver: dict

    @property
    def energy_residual(self) -> np.ndarray:
        """T(t) − T(0) − W(t) [J], shape (N,): zero for equations that balance power (D8)."""
        return self.kinetic_energy - self.kinetic_energy[0] - self.input_work

    def power_balance_error(self) -> float:
        """|ΔT − W| / max(|ΔT|, |W|) at the final time [1] (0 when both vanish)."""
        dT = float(self.kinetic_energy[-1] - self.kinetic_energy[0])
        W = float(self.input_work[-1])
        scale = max(abs(dT), abs(W))
        return abs(dT - W) / scale if scale > 0 else 0.0


def simulate_printed(
    robot: RobotSpec,
    torque_functions: Sequence[TorqueFunction],
    *,
    t_end: float,
    dt: float,
    initial_pose: Sequence[float] = (0.0, 0.0, 0.0),
    initial_velocity_world: Sequence[float] = (0.0, 0.0, 0.0),
    corrected: bool = False,
    rtol: float = 1e-11,
) -> PrintedRun:
    """Integrate the thesis' (11)–(13) from t = 0 with adaptive DOP853.

    The state is (x, y, ψ, ẋ, ẏ, ψ̇) plus the input work W = ∫ Σ M_i φ̇_i dt, with
    φ̇ = J_B ν from the correct constraints ((D3), (K4); ν the body twist of the state),
    so that the power balance T(t) − T(0) = W(t) of (D8) can be judged along the run.

    Parameters
    ----------
    robot : RobotSpec
        As for :class:`PrintedThesisModel`.
    torque_functions : sequence of 4 callables
        M_i(t) [N·m] of wheels 1..4, each taking the time [s] and returning a float.
    t_end, dt : float
        Final time [s] (> 0) and output spacing [s] (> 0); t_end is always the last row.
    initial_pose : 3 floats
        (x [m], y [m], ψ [rad]) at t = 0.
    initial_velocity_world : 3 floats
        (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]) at t = 0.
    corrected : bool, default False
        Apply ERRATA D9/D10 (then the run is that of the correct dynamics (D7)).
    rtol : float, default 1e-11
        Relative tolerance of DOP853 (ERRATA K4); atol is 1e-3·rtol times the state's scale.

    Returns
    -------
    PrintedRun

    Raises
    ------
    ConfigError
        For invalid arguments (every problem at once).
    SimulationError
        If the integrator fails, a torque or derivative is not finite, or A(ψ) is
        singular — with the time at which it happened.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> run = simulate_printed(preset("thesis"), [lambda t: 1e-4] * 4, t_end=1.0, dt=0.5)
    >>> run.t.tolist(), bool(run.pose[-1, 0] > 0)
    ([0.0, 0.5, 1.0], True)
    >>> run.power_balance_error() < 1e-8      # ψ ≡ 0: printed and correct coincide
    True
    """
    model = PrintedThesisModel(robot, corrected=corrected)
    true_model = DynamicModel(robot)
    funcs = tuple(torque_functions) if isinstance(torque_functions, Sequence) else None
    problems = []
    if funcs is None or len(funcs) != 4 or not all(callable(f) for f in funcs):
        problems.append(
            f"torque_functions must be 4 callables M_i(t) [N·m], got {torque_functions!r}"
        )
    for key, v, ok, need in (
        ("t_end", t_end, lambda x: x > 0, "> 0 s"),
        ("dt", dt, lambda x: x > 0, "> 0 s"),
        ("rtol", rtol, lambda x: 0 < x < 1, "in (0, 1)"),
    ):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            problems.append(f"{key} must be a finite number, got {v!r}")
        elif not ok(v):
            problems.append(f"{key} must be {need}, got {v}")
    pose0 = np.asarray(initial_pose, dtype=float)
    vel0 = np.asarray(initial_velocity_world, dtype=float)
    for key, a in (("initial_pose", pose0), ("initial_velocity_world", vel0)):
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            problems.append(f"{key} must be 3 finite numbers, got {a.tolist()}")
    if problems:
        raise ConfigError(problems=problems)
    t_out = _output_times(float(t_end), float(dt))

    jac = true_model.kinematics.jacobian

    def torques_at(t: float) -> np.ndarray:
        tau = np.array([float(f(t)) for f in funcs])
        if not np.all(np.isfinite(tau)):
            raise SimulationError(f"non-finite torque at t = {t:.9g} s: {tau.tolist()}")
        return tau

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        psi, vel = y[2], y[3:6]
        tau = torques_at(t)
        try:
            acc = model.accelerations(psi, vel, tau)
        except np.linalg.LinAlgError:
            raise SimulationError(
                f"A(ψ) of the printed equations is singular at t = {t:.9g} s, ψ = {psi:.9g} rad"
            ) from None
        rates = jac @ world_to_body(vel, psi)
        dy = np.concatenate([vel, acc, [tau @ rates]])
        if not np.all(np.isfinite(dy)):
            raise SimulationError(
                f"non-finite derivative at t = {t:.9g} s (state {np.array2string(y, precision=6)})"
            )
        return dy

    p = model.parameters
    length = max(abs(p.l1), abs(p.l2), abs(p.d1), abs(p.d2), p.radius)
    scale = np.array([length, length, 1.0, length, length, 1.0, 1.0])
    atol = _ATOL_FRACTION * rtol * scale
    y0 = np.concatenate([pose0, vel0, [0.0]])
    # The one integrator layer: a failure is reported at the time the integrator reached
    # (its last evaluation), not at the last output row.
    sol = solve(rhs, y0, t_out, solver=Adaptive(rtol=rtol, atol=atol))
    y = sol.y
    y[0] = y0
    pose, vel, work = y[:, :3].copy(), y[:, 3:6].copy(), y[:, 6].copy()
    energy = true_model.kinetic_energy(world_to_body(vel, pose[:, 2]))
    return PrintedRun(
        t=t_out,
        pose=pose,
        velocity_world=vel,
        kinetic_energy=energy,
        input_work=work,
        robot=robot,
        corrected=model.corrected,
        solver=sol.info,
    )


def _output_times(t_end: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, …, with t_end always the last row."""
    k = math.floor(t_end / dt * (1 + 1e-12))
    if k + 2 > 10_000_000:
        raise ConfigError(
            f"t_end/dt = {t_end / dt:.4g} output rows exceed the limit of "
            "10000000; choose a larger dt"
        )
    t = dt * np.arange(k + 1, dtype=float)
    if t_end - t[-1] > 1e-9 * max(dt, t_end):
        t = np.append(t, t_end)
    else:
        t[-1] = t_end
    return t
