"""Dynamics of a robot towing a passive trailer: where does the trailer go?

The kinematics of :mod:`mecanum.articulated` leaves the trailer a free degree of freedom in
scenarios 1, 3 and 4 (thesis §2.6); only the masses decide it. This module writes Lagrange's
equations with multipliers on the same planar mechanism (``docs/theory/trailers.md``,
"Dynamics of the towed trailer", (T-D1)–(T-D13)):

    M(q) q̈ + h(q, q̇) = Q + Aᵀ(q) λ,      A(q) q̇ = 0,

with M built from the bodies' point-velocity matrices (T-D1), h exact from the same matrices
(T-D3) — every column of a point-velocity matrix depends only on its own angle, so derivatives
are exact rotations (T-D2) — and A the wheel constraints of :class:`ArticulatedModel`. Two
solutions of the same equations, required to agree by the tests:

* the KKT system (T-D6), accelerations and multipliers together;
* the reduced form (T-D8) on independent speeds ν = q̇_K, a set K of coordinate rates
  (a *chart*) from which the constraints give every other rate, q̇ = S_K(q) ν (T-D7).
  Runs integrate (q, ν): the constraints hold by construction. Where a chart degrades the
  run changes to the best-conditioned one, an exact change of variables (T-D9).

Drives: wheel torques, motor voltages, or a prescribed robot motion (the robot is a motion
source; the wrench and the least-squares wheel torques it needs are reported, (T-D10)).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mecanum._columns import motion_columns
from mecanum.articulated import (
    NEAR_SINGULAR_CONDITION,
    SINGULAR_CONDITION,
    ArticulatedModel,
    TrailerSpec,
)
from mecanum.errors import ConfigError, ShapeError, SimulationError, SingularConfigurationError
from mecanum.geometry import RobotSpec
from mecanum.simulate._integrate import (
    ATOL_FRACTION,
    DEFAULT_RTOL,
    DIVERGENCE_RATE,
    STEP_SLACK,
    guard_inputs,
    output_times,
)
from mecanum.trajectory import Trajectory

__all__ = [
    "CHART_SWITCH_RATIO",
    "TowingModel",
    "TowingRun",
    "simulate_towing",
]

#: A run keeps its chart of independent speeds until the chart's scaled condition number has
#: grown this many times from its value when chosen; it then changes to the best chart
#: (T-D9). Any ratio ≥ 2 works (the change of variables is exact); 10 changes seldom and
#: keeps every chart's condition number within 10× of the best one's.
CHART_SWITCH_RATIO = 10.0
#: Seed and number of random configurations on which charts are checked for generic rank.
_GENERIC_SEED = 20_26_07
_GENERIC_SAMPLES = 4
#: A chart whose scaled block has a singular value below this fraction of its largest at
#: every random configuration is not a chart (its speeds never determine the motion).
_RANK_TOLERANCE = 1e-9

TimeFunction = Callable[[float], float]


def _perp(v: np.ndarray, axis: int = -1) -> np.ndarray:
    """E v: the +90° rotation of 2-vectors along ``axis``, E(a, b) = (−b, a)."""
    a = np.take(v, 0, axis=axis)
    b = np.take(v, 1, axis=axis)
    return np.stack([-b, a], axis=axis)


@dataclass(frozen=True, slots=True)
class _Evaluation:
    """Everything the equations need at one state (internal)."""

    V: np.ndarray  # (P, 2, n) point-velocity matrices: mass points, then wheel centres
    conv: np.ndarray | None  # (P, 2) convective accelerations E V ω², (T-D3)
    M: np.ndarray  # (n, n)
    h: np.ndarray | None  # (n,)
    A: np.ndarray  # (m, n) independent rows
    adq: np.ndarray | None  # (m,) Ȧ q̇
    u: np.ndarray  # (m, 2) row directions


class TowingModel:
    """Mass matrix, velocity terms, constraints and both solutions of robot + trailer dynamics.

    Parameters
    ----------
    robot : RobotSpec
        Needs ``body`` (chassis mass m_G at G, inertia J_Gzz); wheel masses m_i at the wheel
        centres, spin inertias J_w33,i and yaw inertias J_w22,i from its wheels (default 0).
    trailer : TrailerSpec
        Needs ``mass`` (m_T, at T, its wheels included) and ``inertia`` (J_T about the
        vertical through T, its wheels included); ``rod_mass`` (m_r, at the rod's midpoint
        between the hitch H and the joint J), ``rod_inertia`` (J_r about that midpoint) and
        ``wheel_inertia_axle`` (J_t33 of each trailer wheel) default to 0.

    Attributes
    ----------
    kinematics : ArticulatedModel
        The constraints, coordinates and DOF.
    coordinates : tuple of str
        q, as :attr:`ArticulatedModel.coordinates`: (x, y, ψ, [β], θ, φ1..φ_{n+2}).
    dof : int
        Number of independent speeds.
    rows : tuple of int
        The independent constraint rows (indices into ``kinematics.mechanism.row_labels``);
        their multipliers are λ.
    row_labels : tuple of str
        Labels of the independent rows.

    Raises
    ------
    ConfigError
        Listing every missing mass property (``robot [body]``, ``trailer.mass_kg``,
        ``trailer.inertia_kg_m2``).

    Notes
    -----
    ``docs/theory/trailers.md`` (T-D1)–(T-D13). Shapes: q, q̇, q̈ ``(n,)``; M ``(n, n)``;
    A ``(m, n)``, m = n − dof; λ ``(m,)`` [N]; S ``(n, dof)``. Methods take one state
    (1-D arrays) unless they say otherwise.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="free", mass=0.5, inertia=3e-3)
    >>> model = TowingModel.of(preset("thesis"), tr)
    >>> model.dof, len(model.coordinates)
    (4, 11)
    >>> q = model.kinematics.configuration()                 # aligned, heading along x
    >>> qd = model.initial_rates(q, (0.1, 0.0, 0.0))          # towing straight at 0.1 m/s
    >>> round(model.kinetic_energy(q, qd), 12)    # ½(0.88 + 0.5) v² + ½·4 J_w33 (v/R)²
    0.0071
    """

    def __init__(self, robot: RobotSpec, trailer: TrailerSpec) -> None:
        if not isinstance(robot, RobotSpec):
            raise ConfigError(f"robot must be a RobotSpec, got {type(robot).__name__}")
        if not isinstance(trailer, TrailerSpec):
            raise ConfigError(f"trailer must be a TrailerSpec, got {type(trailer).__name__}")
        problems = []
        if robot.body is None:
            problems.append(
                f"robot {robot.name!r}: dynamics needs the chassis mass and inertia: add "
                "[body] with mass_kg and inertia_kg_m2 to the robot file"
            )
        if trailer.mass is None:
            problems.append(
                "trailer.mass_kg is missing: towing dynamics needs the trailer's mass (its "
                "wheels included, centre of mass at the axle centre T); only rod_mass_kg, "
                "rod_inertia_kg_m2 and wheel_inertia_axle_kg_m2 default to 0"
            )
        if trailer.inertia is None:
            problems.append(
                "trailer.inertia_kg_m2 is missing: towing dynamics needs the trailer's "
                "inertia about the vertical through T (its wheels included)"
            )
        if problems:
            raise ConfigError(problems=problems)
        km = ArticulatedModel.of(robot, trailer)
        self.robot = robot
        self.trailer = trailer
        self.kinematics = km
        self.coordinates = km.coordinates
        self.dof = km.dof
        self.rows = km.rows
        mech = km.mechanism
        self.row_labels = tuple(mech.row_labels[r] for r in self.rows)
        n = len(self.coordinates)
        self.n_coordinates = n
        self._n_robot = robot.n_wheels
        self._body_angle = np.array([b.angle_index for b in mech.bodies])
        self._body_offset = np.array([b.angle_offset for b in mech.bodies])
        self._angle_mask = np.zeros(n)
        self._angle_mask[self._body_angle] = 1.0
        self._wheel_cols = np.array(km.wheel_index)
        self._robot_wheel_cols = self._wheel_cols[: self._n_robot]
        self._trailer_wheel_cols = self._wheel_cols[self._n_robot :]

        # Points (body, r): mass points first, then the wheel centres, (T-D1).
        body = robot.body
        points: list[tuple[int, tuple[float, float]]] = [(0, (0.0, 0.0))]
        masses = [body.mass]
        for w in robot.wheels:
            points.append((0, (w.x, w.y)))
            masses.append(w.mass)
        points.append((1, (-0.5 * trailer.rod_length, 0.0)))  # the rod's midpoint
        masses.append(trailer.rod_mass)
        points.append((2, (0.0, 0.0)))  # T
        masses.append(float(trailer.mass))
        self._n_mass = len(points)
        for w in mech.wheels:
            points.append((w.body, tuple(float(v) for v in w.position)))
        self._points = tuple(points)
        self._point_body = np.array([b for b, _ in points])
        self._point_r = np.array([r for _, r in points], dtype=float)
        self._masses = np.array(masses, dtype=float)

        # Rotational inertias: J ȧ² of each body about its mass point, wheel spins, (T-D1).
        inertia = np.zeros(n)
        inertia[self._body_angle[0]] += body.inertia + sum(w.inertia_vertical for w in robot.wheels)
        inertia[self._body_angle[1]] += trailer.rod_inertia
        inertia[self._body_angle[2]] += float(trailer.inertia)
        for i, w in enumerate(robot.wheels):
            inertia[self._wheel_cols[i]] += w.inertia_axle
        inertia[self._trailer_wheel_cols] += trailer.wheel_inertia_axle
        self._inertia = inertia

        # Constraint rows as directions: row = e1(a_b + α)ᵀ V_O − κ e_φ, (T-D5).
        alpha, kappa, rate, wpoint, wbody = [], [], [], [], []
        for k, w in enumerate(mech.wheels):
            if w.roller_angle is None:
                specs = [(w.heading, w.radius), (w.heading + math.pi / 2, 0.0)]
            else:
                specs = [
                    (w.heading + w.roller_angle - math.pi / 2, w.radius * math.sin(w.roller_angle))
                ]
            for a, kap in specs:
                alpha.append(a)
                kappa.append(kap)
                rate.append(w.rate_index)
                wpoint.append(self._n_mass + k)
                wbody.append(w.body)
        sel = list(self.rows)
        self._row_alpha = np.array(alpha)[sel]
        self._row_kappa = np.array(kappa)[sel]
        self._row_rate = np.array(rate)[sel]
        self._row_point = np.array(wpoint)[sel]
        self._row_body = np.array(wbody)[sel]

        # Column scale D (T-D6): q̇ = D z with z in m/s (angles × L, wheels × R).
        radii = [w.radius for w in robot.wheels] + [trailer.wheel_radius] * 2
        scale = np.ones(n)
        scale[2 : km.n_configuration] = 1.0 / km.length_scale
        scale[km.n_configuration :] = 1.0 / np.array(radii)
        self._scale = scale
        for a in (
            self._angle_mask,
            self._point_r,
            self._masses,
            self._inertia,
            self._scale,
            self._row_alpha,
            self._row_kappa,
            self._row_rate,
            self._row_point,
            self._row_body,
        ):
            a.setflags(write=False)
        self._charts: dict[bool, tuple[tuple[int, ...], ...]] = {}

    @staticmethod
    @lru_cache(maxsize=64)
    def of(robot: RobotSpec, trailer: TrailerSpec) -> TowingModel:
        """The shared model of ``(robot, trailer)`` (cached per pair of specs)."""
        return TowingModel(robot, trailer)

    @property
    def column_scale(self) -> np.ndarray:
        """D, shape (n,), read-only: q̇ = D z with z in m/s (1 for x, y; 1/L for angles; 1/R for
        wheels), the scaling of (T-D6) and of :meth:`chart_condition`."""
        return self._scale

    # -- kinematic building blocks -------------------------------------------------------------
    def _q(self, q, name: str = "q") -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n_coordinates,):
            raise ShapeError(
                f"{name} must have shape ({self.n_coordinates},) "
                f"({', '.join(self.coordinates)}), got {q.shape}"
            )
        return q

    def _body_angles(self, q: np.ndarray) -> np.ndarray:
        return q[self._body_angle] + self._body_offset

    def point_velocity_matrices(self, q) -> np.ndarray:
        """V_P(q), shape (P, 2, n), of the mass points then the wheel centres, (T2).

        Mass points: G, robot wheels 1..n, the rod's midpoint, T; then the wheel centres in
        the mechanism's wheel order. Each body's origin comes from
        :meth:`PlanarMechanism.point_velocity_matrix`; a point r on body b adds
        E R(a_b) r in the column of a_b.
        """
        q = self._q(q)
        mech = self.kinematics.mechanism
        base = np.stack([mech.point_velocity_matrix(b, (0.0, 0.0), q) for b in range(3)])
        a = self._body_angles(q)[self._point_body]
        c, s = np.cos(a), np.sin(a)
        rx, ry = self._point_r[:, 0], self._point_r[:, 1]
        dx, dy = c * rx - s * ry, s * rx + c * ry  # R(a) r
        V = base[self._point_body].copy()
        cols = self._body_angle[self._point_body]
        idx = np.arange(len(self._points))
        V[idx, 0, cols] -= dy
        V[idx, 1, cols] += dx
        return V

    def _geometry(self, q: np.ndarray) -> _Evaluation:
        """V, M, A and the row directions at q (the rate terms left empty)."""
        V = self.point_velocity_matrices(q)
        nm = self._n_mass
        Vm = V[:nm]
        M = np.einsum("p,pin,pik->nk", self._masses, Vm, Vm)
        M[np.diag_indices_from(M)] += self._inertia
        M = 0.5 * (M + M.T)
        a = self._body_angles(q)[self._row_body] + self._row_alpha
        u = np.stack([np.cos(a), np.sin(a)], axis=-1)  # (m, 2)
        A = np.einsum("ri,rin->rn", u, V[self._row_point])
        A[np.arange(len(self.rows)), self._row_rate] -= self._row_kappa
        return _Evaluation(V=V, conv=None, M=M, h=None, A=A, adq=None, u=u)

    def _rates(self, geo: _Evaluation, qd: np.ndarray) -> _Evaluation:
        """Add the velocity terms h and Ȧq̇ at q̇ to a geometry, (T-D3), (T-D5)."""
        V, nm = geo.V, self._n_mass
        w2 = self._angle_mask * qd * qd
        conv = _perp(V @ w2)  # (P, 2): E V ω², (T-D3)
        h = np.einsum("p,pin,pi->n", self._masses, V[:nm], conv[:nm])
        v = V[self._row_point] @ qd  # (m, 2) wheel-centre velocities
        rate = qd[self._body_angle[self._row_body]]
        u = geo.u
        adq = rate * np.einsum("ri,ri->r", _perp(u), v) + np.einsum(
            "ri,ri->r", u, conv[self._row_point]
        )
        return _Evaluation(V=V, conv=conv, M=geo.M, h=h, A=geo.A, adq=adq, u=u)

    def _evaluate(self, q: np.ndarray, qd: np.ndarray | None = None) -> _Evaluation:
        geo = self._geometry(q)
        return geo if qd is None else self._rates(geo, qd)

    # -- the equations -------------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """M(q), shape (n, n), symmetric positive definite, (T-D1).

        M = Σ_P m_P V_Pᵀ V_P + Σ_b J_b e_b e_bᵀ + Σ_i J_33,i e_φi e_φiᵀ [kg, kg·m, kg·m²].
        """
        q = self._q(q)
        return self._evaluate(q).M

    def mass_matrix_gradient(self, q) -> np.ndarray:
        """∂M/∂q_k, shape (n, n, n) indexed [k, i, j], exact, (T-D2).

        Only the angle coordinates give non-zero slices: ∂V_P/∂q_k = E V_P[:, k] e_kᵀ.
        """
        q = self._q(q)
        Vm = self.point_velocity_matrices(q)[: self._n_mass]
        n = self.n_coordinates
        grad = np.zeros((n, n, n))
        for k in np.flatnonzero(self._angle_mask):
            g = np.einsum("p,pin,pi->n", self._masses, Vm, _perp(Vm[:, :, k]))
            grad[k, k, :] += g
            grad[k, :, k] += g
        return grad

    def velocity_terms(self, q, qd) -> np.ndarray:
        """h(q, q̇) = Ṁ q̇ − ∂T/∂q = Σ_P m_P V_Pᵀ E V_P ω², shape (n,) [N, N·m], (T-D3).

        ω² holds q̇_k² in the angle coordinates and 0 elsewhere.
        """
        q, qd = self._q(q), self._q(qd, "qd")
        return self._evaluate(q, qd).h

    def constraint_matrix(self, q) -> np.ndarray:
        """A(q), shape (m, n): the independent rows of :meth:`ArticulatedModel.constraint_matrix`.

        Built here from the row directions of (T-D5) (the tests require it to equal the
        kinematic model's rows).
        """
        q = self._q(q)
        return self._evaluate(q).A

    def constraint_rate_terms(self, q, qd) -> np.ndarray:
        """Ȧ(q, q̇) q̇, shape (m,) [m/s²], exact, (T-D5)."""
        q, qd = self._q(q), self._q(qd, "qd")
        return self._evaluate(q, qd).adq

    def kinetic_energy(self, q, qd) -> float:
        """T = ½ q̇ᵀ M(q) q̇ [J]."""
        q, qd = self._q(q), self._q(qd, "qd")
        return float(0.5 * qd @ self._evaluate(q, qd).M @ qd)

    def generalized_forces(self, qd, torques=None, bearing_friction: float = 0.0) -> np.ndarray:
        """Q, shape (n,): robot wheel torques τ [N·m], trailer wheels −b φ̇ [N·m], (T-D4).

        Parameters
        ----------
        qd : array_like, shape (n,)
        torques : array_like, shape (n_robot,), optional
            τ_i [N·m], positive driving wheel i forward; default zeros.
        bearing_friction : float, default 0
            b [N·m·s/rad], viscous friction in the trailer wheel bearings.
        """
        qd = self._q(qd, "qd")
        Q = np.zeros(self.n_coordinates)
        if torques is not None:
            tau = np.asarray(torques, dtype=float)
            if tau.shape != (self._n_robot,):
                raise ShapeError(f"torques must have shape ({self._n_robot},), got {tau.shape}")
            Q[self._robot_wheel_cols] = tau
        Q[self._trailer_wheel_cols] = -bearing_friction * qd[self._trailer_wheel_cols]
        return Q

    def solve_kkt(self, q, qd, Q) -> tuple[np.ndarray, np.ndarray]:
        """q̈ (n,) and λ (m,) [N] from the KKT system (T-D6).

        [[M, −Aᵀ], [A, 0]] [q̈; λ] = [Q − h; −Ȧq̇], solved in the scaled variables of (T-D6).
        ``qd`` must satisfy A q̇ = 0.
        """
        q, qd = self._q(q), self._q(qd, "qd")
        return self._kkt(self._evaluate(q, qd), np.asarray(Q, dtype=float))

    def _kkt(self, ev: _Evaluation, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n, m = self.n_coordinates, len(self.rows)
        D = self._scale
        AD = ev.A * D
        K = np.zeros((n + m, n + m))
        K[:n, :n] = D[:, None] * ev.M * D
        K[:n, n:] = -AD.T
        K[n:, :n] = AD
        rhs = np.concatenate([D * (Q - ev.h), -ev.adq])
        sol = np.linalg.solve(K, rhs)
        return D * sol[:n], sol[n:]

    # -- charts of independent speeds ----------------------------------------------------------
    def charts(self, prescribed: bool = False) -> tuple[tuple[int, ...], ...]:
        """Candidate sets K of independent speeds ν = q̇_K (coordinate indices), (T-D7).

        Each K is ``dof`` of the body coordinates (x, y, ψ, [β], θ) whose rates determine all
        others in generic configurations; with ``prescribed``, only those containing x, y, ψ
        (the robot's motion is given, the rest of K are the trailer's free speeds).
        """
        key = bool(prescribed)
        if key not in self._charts:
            n_conf = self.kinematics.n_configuration
            rng = np.random.default_rng(_GENERIC_SEED)
            samples = []
            for _ in range(_GENERIC_SAMPLES):
                q = np.zeros(self.n_coordinates)
                q[:n_conf] = rng.uniform(-math.pi, math.pi, n_conf)
                samples.append(self._evaluate(q).A)
            found = []
            for K in itertools.combinations(range(n_conf), self.dof):
                if key and not {0, 1, 2} <= set(K):
                    continue
                conds = [self._condition(A, K) for A in samples]
                if min(conds) < 1.0 / _RANK_TOLERANCE:
                    found.append(K)
            self._charts[key] = tuple(found)
        return self._charts[key]

    def _unknown(self, K: tuple[int, ...]) -> np.ndarray:
        return np.array([j for j in range(self.n_coordinates) if j not in K], dtype=int)

    def _condition(self, A: np.ndarray, K: tuple[int, ...]) -> float:
        U = self._unknown(K)
        sv = np.linalg.svd(A[:, U] * self._scale[U], compute_uv=False)
        return float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf

    def chart_condition(self, q, chart: tuple[int, ...]) -> float:
        """Scaled condition number of the block A_U that ``chart`` solves, (T-D9)."""
        q = self._q(q)
        return self._condition(self._evaluate(q).A, tuple(chart))

    def best_chart(self, q, prescribed: bool = False) -> tuple[tuple[int, ...], float]:
        """The candidate chart with the smallest scaled condition number at q, and that number.

        Raises
        ------
        SingularConfigurationError
            If even the best exceeds :data:`mecanum.articulated.SINGULAR_CONDITION` (with a
            prescribed robot motion: a configuration where the trailer jams, e.g. the rod
            along a conventional axle with the joint at T).
        """
        q = self._q(q)
        A = self._evaluate(q).A
        return self._best(A, prescribed, q)

    def _best(self, A, prescribed, q, t: float | None = None):
        charts = self.charts(prescribed)
        conds = [self._condition(A, K) for K in charts]
        k = int(np.argmin(conds)) if conds else -1
        if k < 0 or conds[k] > SINGULAR_CONDITION:
            when = "" if t is None else f"t = {t:.9g} s: "
            what = (
                "the prescribed robot motion does not leave the trailer a consistent motion "
                "(the trailer jams)"
                if prescribed
                else "no set of independent speeds determines the motion"
            )
            raise SingularConfigurationError(
                f"{when}{what} at {self.kinematics._describe_angles(q)} (best condition "
                f"number {min(conds) if conds else math.inf:.3g} > {SINGULAR_CONDITION:g})"
            )
        return charts[k], conds[k]

    def speed_basis(self, q, chart: tuple[int, ...]) -> np.ndarray:
        """S_K(q), shape (n, dof): q̇ = S_K ν with ν = q̇_K, A S_K = 0, (T-D7)."""
        q = self._q(q)
        return self._basis(self._evaluate(q).A, tuple(chart))

    def _basis(self, A: np.ndarray, K: tuple[int, ...]) -> np.ndarray:
        U = self._unknown(K)
        DU = self._scale[U]
        S = np.zeros((self.n_coordinates, len(K)))
        S[list(K), np.arange(len(K))] = 1.0
        S[U] = DU[:, None] * np.linalg.solve(A[:, U] * DU, -A[:, list(K)])
        return S

    def speed_basis_rate(self, q, qd, chart: tuple[int, ...]) -> np.ndarray:
        """Ṡ_K ν, shape (n,) [per s²]: zero on K, A_U (Ṡν)_U = −Ȧ q̇ on the rest, (T-D7)."""
        q, qd = self._q(q), self._q(qd, "qd")
        ev = self._evaluate(q, qd)
        return self._basis_rate(ev, tuple(chart))

    def _basis_rate(self, ev: _Evaluation, K: tuple[int, ...]) -> np.ndarray:
        U = self._unknown(K)
        DU = self._scale[U]
        w = np.zeros(self.n_coordinates)
        w[U] = DU * np.linalg.solve(ev.A[:, U] * DU, -ev.adq)
        return w

    def reduced_equations(self, q, nu, chart, Q) -> tuple[np.ndarray, np.ndarray]:
        """M_ν = Sᵀ M S (dof, dof) and f = Sᵀ(Q − h − M Ṡν) (dof,): M_ν ν̇ = f, (T-D8)."""
        q = self._q(q)
        K = tuple(chart)
        nu = np.asarray(nu, dtype=float)
        if nu.shape != (len(K),):
            raise ShapeError(f"nu must have shape ({len(K)},), got {nu.shape}")
        S = self.speed_basis(q, K)
        ev = self._evaluate(q, S @ nu)
        return self._reduced(ev, S, K, np.asarray(Q, dtype=float))

    def _reduced(self, ev, S, K, Q):
        w = self._basis_rate(ev, K)
        Mn = S.T @ ev.M @ S
        f = S.T @ (Q - ev.h - ev.M @ w)
        return 0.5 * (Mn + Mn.T), f

    def accelerations(self, q, qd, Q, chart=None) -> np.ndarray:
        """q̈ (n,) from the reduced form: q̈ = S ν̇ + Ṡ ν, M_ν ν̇ = f, (T-D8).

        ``chart`` defaults to :meth:`best_chart` at q.
        """
        q, qd = self._q(q), self._q(qd, "qd")
        ev = self._evaluate(q, qd)
        K = tuple(chart) if chart is not None else self._best(ev.A, False, q)[0]
        S = self._basis(ev.A, K)
        Mn, f = self._reduced(ev, S, K, np.asarray(Q, dtype=float))
        return S @ _spd_solve(Mn, f) + self._basis_rate(ev, K)

    def prescribed_accelerations(
        self, q, qd, pose_acceleration, bearing_friction: float = 0.0, chart=None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The trailer's response to a given robot acceleration, and what the robot supplies.

        Parameters
        ----------
        q, qd : array_like, shape (n,)
            State; q̇ must satisfy A q̇ = 0.
        pose_acceleration : array_like, shape (3,)
            (ẍ [m/s²], ÿ [m/s²], ψ̈ [rad/s²]) of the robot's G, world frame.
        bearing_friction : float
            b [N·m·s/rad] of the trailer wheels.
        chart : tuple of int, optional
            A chart containing x, y, ψ (default: the best at q).

        Returns
        -------
        qdd : ndarray, shape (n,)
        wrench : ndarray, shape (3,)
            (F_x [N], F_y [N], M_z [N·m]): the generalized forces on (x, y, ψ) that the motion
            needs, i.e. the world force at G and the moment about G, (T-D10).
        torques : ndarray, shape (n_robot,)
            The robot wheel torques [N·m] of least Σ τ² that produce it, J_Wᵀ τ = wrench.
        """
        q, qd = self._q(q), self._q(qd, "qd")
        acc = np.asarray(pose_acceleration, dtype=float)
        if acc.shape != (3,):
            raise ShapeError(f"pose_acceleration must have shape (3,), got {acc.shape}")
        ev = self._evaluate(q, qd)
        K = tuple(chart) if chart is not None else self._best(ev.A, True, q)[0]
        S = self._basis(ev.A, K)
        Q = self.generalized_forces(qd, None, bearing_friction)
        Mn, f = self._reduced(ev, S, K, Q)
        nu_dot, wrench, tau = self._prescribed_solve(Mn, f, S, acc)
        return S @ nu_dot + self._basis_rate(ev, K), wrench, tau

    def _prescribed_solve(self, Mn, f, S, acc):
        # (T-D10): ν = (ṙ, μ); the μ rows give μ̇, the ṙ rows the wrench the robot supplies.
        nu_dot = np.empty(len(f))
        nu_dot[:3] = acc
        if len(f) > 3:
            nu_dot[3:] = _spd_solve(Mn[3:, 3:], f[3:] - Mn[3:, :3] @ acc)
        wrench = Mn[:3] @ nu_dot - f[:3]
        JW = S[self._robot_wheel_cols, :3]  # φ̇_R = J_W ṙ
        tau = JW @ np.linalg.solve(JW.T @ JW, wrench)
        return nu_dot, wrench, tau

    # -- states and outputs --------------------------------------------------------------------
    def initial_rates(
        self, q, velocity_world, beta_rate: float | None = None, theta_rate: float | None = None
    ) -> np.ndarray:
        """q̇ (n,) with A q̇ = 0, the robot at ``velocity_world``, trailer rates as close as allowed.

        The trailer angle rates the robot's velocity leaves free take the given values (None:
        0 rad/s); of those it determines, the constraints decide (least squares over the free
        ones, (T-D11)).

        Raises
        ------
        ConfigError
            If a given ``beta_rate`` / ``theta_rate`` cannot be reached, naming the value
            the constraints give.
        SingularConfigurationError
            At a configuration where the robot's velocity cannot be chosen freely.
        """
        q = self._q(q)
        v0 = np.asarray(velocity_world, dtype=float)
        if v0.shape != (3,):
            raise ShapeError(f"velocity_world must have shape (3,), got {v0.shape}")
        km = self.kinematics
        ev = self._evaluate(q)
        K, _ = self._best(ev.A, True, q)
        S = self._basis(ev.A, K)
        trailer_cols = [km.theta_index] if km.fixed else [km.beta_index, km.theta_index]
        names = ["theta_rate"] if km.fixed else ["beta_rate", "theta_rate"]
        given = dict(beta_rate=beta_rate, theta_rate=theta_rate)
        target = np.array([0.0 if given[k] is None else float(given[k]) for k in names])
        if km.fixed and beta_rate is not None and beta_rate != theta_rate:
            raise ConfigError(
                f"the rod–trailer joint is fixed (β = θ): give theta_rate only; "
                f"beta_rate = {beta_rate} rad/s"
            )
        nu = np.zeros(len(K))
        nu[:3] = v0
        if len(K) > 3:
            B = S[trailer_cols, 3:]
            nu[3:] = np.linalg.lstsq(B, target - S[trailer_cols, :3] @ v0, rcond=None)[0]
        qd = S @ nu
        problems = []
        for name, col, want in zip(names, trailer_cols, target, strict=True):
            if given[name] is not None and abs(qd[col] - want) > 1e-9 * max(1.0, abs(want)):
                problems.append(
                    f"{name} = {want:g} rad/s is not possible: with the robot at "
                    f"velocity {v0.tolist()} the constraints give {qd[col]:.9g} rad/s"
                )
        if problems:
            raise ConfigError(problems=problems)
        return qd

    def point_accelerations(self, q, qd, qdd) -> np.ndarray:
        """a_P = V_P q̈ + E V_P ω², shape (P, 2) [m/s²], for the points of
        :meth:`point_velocity_matrices`, (T-D3)."""
        q, qd, qdd = self._q(q), self._q(qd, "qd"), self._q(qdd, "qdd")
        ev = self._evaluate(q, qd)
        return ev.V @ qdd + ev.conv

    def hitch_force(self, q, qd, qdd, lam) -> np.ndarray:
        """Force [N], shape (2,), world frame, that the robot exerts on the rod at the hitch H.

        Newton for rod + trailer: F_H = m_r a_r + m_T a_T − Σ (ground forces on the trailer
        wheels), (T-D12). Positive along the towing direction when it pulls.
        """
        q, qd, qdd = self._q(q), self._q(qd, "qd"), self._q(qdd, "qdd")
        return self._hitch(self._evaluate(q, qd), qdd, np.asarray(lam, dtype=float))

    def _hitch(self, ev: _Evaluation, qdd: np.ndarray, lam: np.ndarray) -> np.ndarray:
        nm = self._n_mass
        acc = ev.V[nm - 2 : nm] @ qdd + ev.conv[nm - 2 : nm]  # rod midpoint, T
        momentum_rate = self._masses[nm - 2] * acc[0] + self._masses[nm - 1] * acc[1]
        on_trailer = self._row_body == 2
        ground = (lam[on_trailer, None] * ev.u[on_trailer]).sum(axis=0)
        return momentum_rate - ground


def _spd_solve(M: np.ndarray, f: np.ndarray) -> np.ndarray:
    """M x = f for symmetric positive definite M, Jacobi-scaled (mixed units)."""
    d = 1.0 / np.sqrt(np.diag(M))
    return d * np.linalg.solve(d[:, None] * M * d, d * f)


# -- runs ------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class TowingRun:
    """A robot towing a trailer under dynamics, sampled at the output times (time-major).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times [s].
    coordinates : tuple of str
        Names of the columns of ``q`` and ``qd``.
    q, qd : ndarray, shape (N, n)
        Generalized coordinates and their rates (x, y [m], angles [rad], wheel angles [rad]).
    pose, velocity_world : ndarray, shape (N, 3)
        (x, y, ψ) of the robot's G and (ẋ, ẏ, ψ̇), world frame.
    beta, theta, beta_rate, theta_rate : ndarray, shape (N,)
        Rod direction β, trailer heading θ [rad] and their rates [rad/s] (β ≡ θ for a fixed
        joint).
    trailer_centre : ndarray, shape (N, 2)
        (x_T, y_T) [m].
    wheel_angles, wheel_rates : ndarray, shape (N, n_robot + 2)
        φ [rad], φ̇ [rad/s]: robot wheels 1..n, then trailer wheels 5 (left), 6 (right).
    torques : ndarray, shape (N, n_robot)
        Robot wheel torques τ [N·m] (prescribed motion: the least-squares torques that
        produce ``source_wrench``).
    bearing_torques : ndarray, shape (N, 2)
        −b φ̇ on the trailer wheels [N·m].
    voltages, currents : ndarray, shape (N, n_robot), or None
        Motor voltages [V] and currents [A] (voltage drive only).
    traction : ndarray, shape (N, n_robot + 2)
        λ [N], the ground force on each wheel along its constrained direction: the roller
        axis of a roller wheel, the rolling direction e1 of a conventional wheel.
    side_force : ndarray, shape (N,), or None
        The ground's lateral force on a conventional trailer axle along e2(θ) [N] (both
        wheels together: how it splits between them is not determined by rigid wheels).
    hitch_force : ndarray, shape (N, 2)
        Force of the robot on the rod at the hitch, world frame [N] (T-D12).
    source_wrench : ndarray, shape (N, 3), or None
        Prescribed motion only: (F_x [N], F_y [N], M_z [N·m]) the robot must supply at G.
    kinetic_energy : ndarray, shape (N,)
        T [J] of the whole system.
    input_work : ndarray, shape (N,)
        W = ∫ Σ τ_i φ̇_i dt over the robot wheels [J].
    dissipated_energy : ndarray, shape (N,)
        D = ∫ b (φ̇5² + φ̇6²) dt [J], ≥ 0; T(t) − T(0) = W − D (T-D11).
    robot : RobotSpec
    trailer : TrailerSpec
    drive : {"torque", "voltage", "trajectory"}
    solver : dict
        JSON-ready solver settings and statistics (charts used, switches).
    checks : dict
        JSON-ready accuracy figures: ``power_balance_error`` (max |ΔT − W + D| over
        max(|ΔT|, |W|, D)), ``constraint_residual_m_s`` (max |A q̇| over every row, including
        dependent ones), ``kkt_reduced_difference`` (max |q̈_KKT − q̈_reduced| in the scaled units
        of (T-D6) over the run's largest scaled |q̈|; meaningless in a run without
        acceleration) and ``kkt_reduced_difference_m_s2`` (the same, absolute).
    """

    t: np.ndarray
    coordinates: tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray
    pose: np.ndarray
    velocity_world: np.ndarray
    beta: np.ndarray
    theta: np.ndarray
    beta_rate: np.ndarray
    theta_rate: np.ndarray
    trailer_centre: np.ndarray
    wheel_angles: np.ndarray
    wheel_rates: np.ndarray
    torques: np.ndarray
    bearing_torques: np.ndarray
    voltages: np.ndarray | None
    currents: np.ndarray | None
    traction: np.ndarray
    side_force: np.ndarray | None
    hitch_force: np.ndarray
    source_wrench: np.ndarray | None
    kinetic_energy: np.ndarray
    input_work: np.ndarray
    dissipated_energy: np.ndarray
    robot: RobotSpec
    trailer: TrailerSpec
    drive: str
    solver: dict
    checks: dict

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns, in order (DESIGN §5, ``docs/formats.md``).

        ``t_s, x_m, y_m, psi_rad, xdot_m_s, ydot_m_s, psidot_rad_s``, ``phi{i}_rad`` and
        ``phidot{i}_rad_s`` for every wheel, ``M{i}_Nm`` for the robot wheels (voltage drive:
        ``U{i}_V``, ``I{i}_A``), ``lambda{i}_N`` for every wheel (conventional trailer:
        ``lambda_side_N``), ``beta_rad, theta_rad, xT_m, yT_m``, ``hitch_Fx_N, hitch_Fy_N``,
        (prescribed motion: ``source_Fx_N, source_Fy_N, source_Mz_Nm``),
        ``kinetic_energy_J, input_work_J, dissipated_energy_J``.
        """
        cols = motion_columns(
            self.t, self.pose, self.velocity_world,
            [("phi{}_rad", self.wheel_angles), ("phidot{}_rad_s", self.wheel_rates),
             ("M{}_Nm", self.torques), ("U{}_V", self.voltages),
             ("I{}_A", None if self.voltages is None else self.currents),
             ("lambda{}_N", self.traction)])
        if self.side_force is not None:
            cols["lambda_side_N"] = self.side_force
        cols["beta_rad"] = self.beta
        cols["theta_rad"] = self.theta
        cols["xT_m"] = self.trailer_centre[:, 0]
        cols["yT_m"] = self.trailer_centre[:, 1]
        cols["hitch_Fx_N"] = self.hitch_force[:, 0]
        cols["hitch_Fy_N"] = self.hitch_force[:, 1]
        if self.source_wrench is not None:
            cols["source_Fx_N"] = self.source_wrench[:, 0]
            cols["source_Fy_N"] = self.source_wrench[:, 1]
            cols["source_Mz_Nm"] = self.source_wrench[:, 2]
        cols["kinetic_energy_J"] = self.kinetic_energy
        cols["input_work_J"] = self.input_work
        cols["dissipated_energy_J"] = self.dissipated_energy
        return cols


class _Limit(Exception):
    """Internal: a run reached the hitch-angle limit."""

    def __init__(self, t: float, y: np.ndarray, kind: str) -> None:
        super().__init__(kind)
        self.t, self.y, self.kind = t, y, kind


class _Drive:
    """The inputs of a run and the right-hand side on one chart (internal)."""

    def __init__(self, model, *, kind, funcs, motors, trajectory, friction):
        self.model = model
        self.kind = kind
        self.funcs = funcs
        self.motors = motors
        self.trajectory = trajectory
        self.friction = friction
        self.n = model.n_coordinates
        self.dof = model.dof

    def robot_torques(self, t: float, qd: np.ndarray) -> np.ndarray:
        u = np.array([float(f(t)) for f in self.funcs])
        if self.kind == "torque":
            return u
        rates = qd[self.model._robot_wheel_cols]
        return np.array(
            [m.wheel_torque(ui, r) for m, ui, r in zip(self.motors, u, rates, strict=True)]
        )

    def state(self, t: float, y: np.ndarray):
        """(q, ν) at (t, y): a prescribed robot's pose and speeds come from its trajectory."""
        q = y[: self.n]
        nu = y[self.n : self.n + self.dof]
        if self.kind == "trajectory":
            q = q.copy()
            nu = nu.copy()
            q[:3] = self.trajectory.pose(t)
            nu[:3] = self.trajectory.velocity(t)
        return q, nu

    def evaluate(self, t: float, y: np.ndarray, K):
        """q, q̇, ν̇, Q (with the robot torques), the evaluation, and the wrench (or None)."""
        model = self.model
        q, nu = self.state(t, y)
        geo = model._geometry(q)
        S = model._basis(geo.A, K)
        qd = S @ nu
        ev = model._rates(geo, qd)
        Q = model.generalized_forces(qd, None, self.friction)
        wrench = None
        if self.kind == "trajectory":
            Mn, f = model._reduced(ev, S, K, Q)
            nu_dot, wrench, tau = model._prescribed_solve(Mn, f, S, self.trajectory.acceleration(t))
            Q[model._robot_wheel_cols] = tau
        else:
            Q[model._robot_wheel_cols] = self.robot_torques(t, qd)
            Mn, f = model._reduced(ev, S, K, Q)
            nu_dot = _spd_solve(Mn, f)
        return q, qd, nu_dot, Q, ev, S, wrench

    def rhs(self, t: float, y: np.ndarray, K) -> np.ndarray:
        model = self.model
        with np.errstate(all="ignore"):
            q, qd, nu_dot, Q, _, _, _ = self.evaluate(t, y, K)
        if not (np.all(np.isfinite(qd)) and np.all(np.isfinite(nu_dot))):
            raise SimulationError(
                f"non-finite state at t = {t:.9g} s ({model.kinematics._describe_angles(q)})"
            )
        fastest = float(np.max(np.abs(qd[model._wheel_cols])))
        if fastest > DIVERGENCE_RATE:
            cond = model.chart_condition(q, K)
            if cond > NEAR_SINGULAR_CONDITION:  # as in mecanum.articulated: a fold, (T14)
                raise SingularConfigurationError(
                    f"t = {t:.9g} s: the motion reaches a singular configuration, "
                    f"{model.kinematics._describe_angles(q)}: the rates grow without bound "
                    f"({fastest:.3g} rad/s at condition number {cond:.3g}); "
                    + (
                        "the prescribed robot motion forces the trailer against its wheels "
                        "(it jams)"
                        if self.kind == "trajectory"
                        else "no independent speeds determine the motion"
                    )
                )
            raise SimulationError(
                f"the run diverges: a wheel rate exceeds {DIVERGENCE_RATE:g} rad/s at "
                f"t = {t:.9g} s ({model.kinematics._describe_angles(q)})"
            )
        rc, tc = model._robot_wheel_cols, model._trailer_wheel_cols
        dy = np.empty_like(y)
        dy[: self.n] = qd
        dy[self.n : self.n + self.dof] = nu_dot
        dy[-2] = Q[rc] @ qd[rc]
        dy[-1] = self.friction * float(qd[tc] @ qd[tc])
        return dy


def simulate_towing(
    robot: RobotSpec,
    trailer: TrailerSpec,
    *,
    torques: Sequence[TimeFunction] | None = None,
    voltages: Sequence[TimeFunction] | None = None,
    robot_trajectory: Trajectory | None = None,
    t_end: float,
    dt: float,
    t_start: float = 0.0,
    initial_pose=None,
    beta0: float | None = None,
    theta0: float | None = None,
    initial_velocity_world=None,
    beta_rate0: float | None = None,
    theta_rate0: float | None = None,
    initial_wheel_angles=None,
    method: str = "adaptive",
    step: float | None = None,
    rtol: float = DEFAULT_RTOL,
    bearing_friction: float = 0.0,
) -> TowingRun:
    """Integrate the dynamics of a robot towing a passive trailer, (T-D1)–(T-D11).

    Parameters
    ----------
    robot : RobotSpec
        Needs ``body``; voltage drive needs a motor for every wheel.
    trailer : TrailerSpec
        Needs ``mass`` and ``inertia`` (:class:`TowingModel`).
    torques, voltages : sequence of n_robot callables, optional
        τ_i(t) [N·m], or U_i(t) [V] acting through each wheel's motor,
        τ = η N (C_u U − C_v N φ̇) (:meth:`mecanum.motor.MotorSpec.wheel_torque`).
    robot_trajectory : Trajectory, optional
        A prescribed robot pose (x, y, ψ)(t) of G, world frame: the robot is a motion
        source, the trailer follows from dynamics, and the wrench and least-squares wheel
        torques that the motion needs are reported (T-D10). Exactly one of ``torques``,
        ``voltages``, ``robot_trajectory``.
    t_end, dt, t_start : float
        End time, output interval and start time [s].
    initial_pose : 3 floats, optional
        (x0 [m], y0 [m], ψ0 [rad]); default (0, 0, 0), or the trajectory's pose at t_start
        (given with a trajectory, it must equal that).
    beta0, theta0 : float, optional
        Initial rod direction and trailer heading [rad]; defaults β0 = ψ0, θ0 = β0 (as
        :func:`mecanum.articulated.simulate_trailer`).
    initial_velocity_world : 3 floats, optional
        (ẋ0 [m/s], ẏ0 [m/s], ψ̇0 [rad/s]); default zeros, or the trajectory's velocity.
    beta_rate0, theta_rate0 : float, optional
        Initial trailer angle rates [rad/s] where the robot's velocity leaves them free
        (default 0); see :meth:`TowingModel.initial_rates`.
    initial_wheel_angles : n_robot + 2 floats, optional
        φ_i(t_start) [rad], default zeros.
    method : {"adaptive", "rk4"}
        Adaptive DOP853 (``rtol``), or fixed-step RK4 with ``step`` [s].
    rtol : float
        Relative tolerance of the adaptive method.
    bearing_friction : float, default 0
        b [N·m·s/rad] ≥ 0: the trailer wheels feel τ_k = −b φ̇_k.

    Returns
    -------
    TowingRun

    Raises
    ------
    ConfigError
        Missing masses or motors (naming the trailer keys), not exactly one drive, wrong
        number of inputs, bad times or initial values.
    SingularConfigurationError
        With a prescribed motion, if the trailer jams (no chart of free trailer speeds).
    SimulationError
        If the articulation reaches the trailer's hitch-angle limit (|β − ψ|, and |β − θ| for
        a free joint), with the time and the angles; a non-finite or diverging state; an
        integrator failure.

    Examples
    --------
    Scenario 2 towed straight by a prescribed motion obeys (T13), tan(θ/2) = tan(θ0/2)e^(−x/l):

    >>> from mecanum.geometry import preset
    >>> from mecanum.trajectory import line
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="fixed", mass=0.5, inertia=3e-3)
    >>> run = simulate_towing(preset("thesis"), tr, robot_trajectory=line(velocity=(0.1, 0.0)),
    ...                       t_end=2.0, dt=1.0, theta0=0.5)
    >>> bool(abs(math.tan(run.theta[-1] / 2) - math.tan(0.25) * math.exp(-0.2 / 0.3)) < 1e-10)
    True
    """
    drives = [d for d in (torques, voltages, robot_trajectory) if d is not None]
    if len(drives) != 1:
        raise ConfigError("give exactly one of torques, voltages or robot_trajectory")
    model = TowingModel.of(robot, trailer)
    km = model.kinematics
    n_robot = robot.n_wheels
    problems = []
    if not (math.isfinite(bearing_friction) and bearing_friction >= 0):
        problems.append(f"bearing_friction must be >= 0 N·m·s/rad, got {bearing_friction}")
    if method not in ("adaptive", "rk4"):
        problems.append(f"method must be 'adaptive' or 'rk4', got {method!r}")
    elif method == "rk4" and (step is None or not math.isfinite(step) or not step > 0):
        problems.append(f"method 'rk4' needs a step > 0 s, got {step}")
    elif method == "adaptive" and not 0 < rtol < 1:
        problems.append(f"rtol must be in (0, 1), got {rtol}")
    kind, funcs, motors = "trajectory", (), None
    if torques is not None or voltages is not None:
        kind = "torque" if torques is not None else "voltage"
        funcs = tuple(torques if torques is not None else voltages)
        if len(funcs) != n_robot:
            problems.append(f"{len(funcs)} {kind} function(s) given for {n_robot} robot wheels")
        if kind == "voltage":
            motors = [robot.motor_of(i) for i in range(n_robot)]
            missing = [robot.wheels[i].name for i, m in enumerate(motors) if m is None]
            if missing:
                problems.append(
                    f"robot {robot.name!r}: voltage drive needs a motor for every wheel; "
                    f"wheels {', '.join(missing)} have none"
                )
    elif not isinstance(robot_trajectory, Trajectory):
        problems.append(
            f"robot_trajectory must be a Trajectory, got {type(robot_trajectory).__name__}"
        )
    if problems:
        raise ConfigError(problems=problems)
    t = output_times(t_start, t_end, dt)
    prescribed = kind == "trajectory"
    if prescribed:
        pose0 = robot_trajectory.pose(t[0])
        vel0 = robot_trajectory.velocity(t[0])
        robot_trajectory.pose(t[-1])  # the domain must cover the run (DomainError)
        for name, given, own in (
            ("initial_pose", initial_pose, pose0),
            ("initial_velocity_world", initial_velocity_world, vel0),
        ):
            if given is not None and not np.allclose(
                np.asarray(given, dtype=float), own, rtol=1e-12, atol=1e-12
            ):
                raise ConfigError(
                    f"{name} {list(given)} differs from the robot trajectory's at t = {t[0]:g} s, "
                    f"{own.tolist()}: leave it out with a prescribed motion"
                )
    else:
        pose0 = np.asarray((0.0, 0.0, 0.0) if initial_pose is None else initial_pose, dtype=float)
        vel0 = np.asarray(
            (0.0, 0.0, 0.0) if initial_velocity_world is None else initial_velocity_world,
            dtype=float,
        )
        for name, v in (("initial_pose", pose0), ("initial_velocity_world", vel0)):
            if v.shape != (3,):
                raise ShapeError(f"{name} must have shape (3,), got {v.shape}")
    q0 = km.configuration(
        x=float(pose0[0]),
        y=float(pose0[1]),
        psi=float(pose0[2]),
        beta=beta0,
        theta=theta0,
        wheel_angles=initial_wheel_angles,
    )
    qd0 = model.initial_rates(q0, vel0, beta_rate0, theta_rate0)
    limit = trailer.hitch_angle_limit
    limits = []
    if limit is not None and limit < math.pi:
        limits.append(("|β − ψ|", km.psi_index))
        if not km.fixed:
            limits.append(("|β − θ|", km.theta_index))
        for what, j in limits:
            if math.cos(q0[km.beta_index] - q0[j]) < math.cos(limit):
                raise SimulationError(
                    f"t = {t[0]:.9g} s: the initial configuration exceeds the hitch-angle "
                    f"limit {math.degrees(limit):.4g}° ({what} > limit; "
                    f"{km._describe_angles(q0)})"
                )
    drive = _Drive(
        model,
        kind=kind,
        funcs=funcs,
        motors=motors,
        trajectory=robot_trajectory,
        friction=float(bearing_friction),
    )
    try:
        segments, info = _integrate(
            model, drive, q0, qd0, t, prescribed, limits, limit, method, step, rtol
        )
    except _Limit as stop:
        raise SimulationError(
            f"t = {stop.t:.9g} s: the articulation reaches the hitch-angle limit "
            f"{math.degrees(limit):.4g}° ({stop.kind}; jackknifing; "
            f"{km._describe_angles(stop.y[: model.n_coordinates])})"
        ) from None
    return _collect(model, drive, t, segments, info)


def _atol(model: TowingModel, K, rtol: float) -> np.ndarray:
    """Absolute tolerances: lengths by the smallest wheel radius, speeds by it per second,
    angles by 1 rad, energies by the kinetic energy of such speeds."""
    robot, tr = model.robot, model.trailer
    rmin = min([w.radius for w in robot.wheels] + [tr.wheel_radius])
    n = model.n_coordinates
    sq = np.ones(n)
    sq[:2] = rmin
    snu = np.array([rmin if k < 2 else 1.0 for k in K])
    qd = np.zeros(n)
    qd[:2] = rmin
    qd[2 : model.kinematics.n_configuration] = 1.0
    energy = max(0.5 * float(qd @ model.mass_matrix(np.zeros(n)) @ qd), 1e-30)
    return ATOL_FRACTION * rtol * np.concatenate([sq, snu, [energy, energy]])


def _integrate(model, drive, q0, qd0, t, prescribed, limits, limit, method, step, rtol):
    """Integrate (q, ν, W, D) chart by chart; returns [(t_rows, y_rows, chart)], info."""
    n, km = model.n_coordinates, model.kinematics
    chart, cond0 = model._best(model._evaluate(q0).A, prescribed, q0, float(t[0]))
    y = np.concatenate([q0, qd0[list(chart)], [0.0, 0.0]])
    t_now = float(t[0])
    segments = [(t[:1], y[None, :].copy(), chart)]
    used, switches, nfev = {chart}, 0, 0

    def limit_g(j):
        def g(tt, yy):  # |β − ψ| or |β − θ| reaches the limit; ψ from a prescribed motion
            q, _ = drive.state(tt, yy)
            return math.cos(q[km.beta_index] - q[j]) - math.cos(limit)

        return g

    while True:
        K, threshold = chart, CHART_SWITCH_RATIO * cond0

        def chart_g(tt, yy, K=K, threshold=threshold):
            q, _ = drive.state(tt, yy)
            with np.errstate(all="ignore"):
                return threshold - model.chart_condition(q, K)

        events = [("chart", chart_g)] + [(what, limit_g(j)) for what, j in limits]
        pending = t[t > t_now + 1e-12 * max(1.0, abs(t_now))]
        if method == "adaptive":
            t_seg, y_seg, stop, n_ev = _adaptive(
                drive, K, events, y, t_now, pending, rtol, _atol(model, K, rtol)
            )
        else:
            t_seg, y_seg, stop, n_ev = _rk4(drive, K, events, y, t_now, pending, step)
        nfev += n_ev
        if t_seg.size:
            segments.append((t_seg, y_seg, K))
        if stop is None:
            break
        kind, t_now, y_ev = stop
        if kind != "chart":
            raise _Limit(t_now, y_ev, kind)
        # (T-D9): the same state in the new chart's speeds, ν' = q̇_K'.
        q, nu = drive.state(t_now, y_ev)
        qd = model.speed_basis(q, K) @ nu
        chart, cond0 = model._best(model._evaluate(q).A, prescribed, q, t_now)
        y = np.concatenate([y_ev[:n], qd[list(chart)], y_ev[-2:]])
        used.add(chart)
        switches += 1
    names = model.coordinates
    info = {
        "method": "DOP853" if method == "adaptive" else "rk4",
        **({"rtol": rtol} if method == "adaptive" else {"step_s": step}),
        "nfev": nfev,
        "charts": [[names[k] for k in c] for c in sorted(used)],
        "chart_switches": switches,
    }
    return segments, info


def _adaptive(drive, K, events, y0, t0, pending, rtol, atol):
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


#: Largest relative constraint residual |A q̇| / max Σ|A_ij q̇_j| a run may end with. The
#: speeds come from the null-space basis, so the residual is round-off (~1e-15); a million
#: times that means the constraints no longer hold and the run is not the model's.
CONSTRAINT_DRIFT_LIMIT = 1e-9


def _check_constraint_drift(residual, terms, t, q) -> None:
    """Raise if the wheel constraints A(q) q̇ = 0 drift beyond :data:`CONSTRAINT_DRIFT_LIMIT`."""
    relative = residual / np.maximum(terms, 1e-300)
    relative[terms <= 1e-300] = 0.0  # at rest: nothing to cancel
    if np.any(relative > CONSTRAINT_DRIFT_LIMIT):
        row = int(np.argmax(relative > CONSTRAINT_DRIFT_LIMIT))
        raise SimulationError(
            f"the wheel constraints drift: |A q̇| = {residual[row]:.3g} m/s at t = {t[row]:.9g} s, "
            f"{relative[row]:.3g} of the terms that must cancel (limit "
            f"{CONSTRAINT_DRIFT_LIMIT:g}; state q = "
            f"{np.array2string(q[row], precision=6, max_line_width=10**6)})"
        )


def _rk4(drive, K, events, y0, t0, pending, step):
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


def _collect(model: TowingModel, drive: _Drive, t, segments, info) -> TowingRun:
    """Outputs at every row: q̇ from the row's chart, λ from the KKT system, checks."""
    n, km = model.n_coordinates, model.kinematics
    rows_t = np.concatenate([s[0] for s in segments])
    if rows_t.size != t.size or not np.allclose(rows_t, t, rtol=0, atol=1e-9 * max(1.0, t[-1])):
        raise SimulationError(f"internal: {rows_t.size} output rows for {t.size} times")
    N, n_robot = t.size, model._n_robot
    q = np.empty((N, n))
    qd = np.empty((N, n))
    tau = np.empty((N, n_robot))
    lam = np.empty((N, len(model.rows)))
    hitch = np.empty((N, 2))
    ke = np.empty(N)
    residual = np.zeros(N)
    terms = np.zeros(N)  # max_i Σ_j |A_ij q̇_j|: the size of what cancels in A q̇ = 0
    z_diff = np.zeros((N, n))  # q̈ in the scaled units of (T-D6), m/s²
    z_acc = np.zeros((N, n))
    energy = np.empty((N, 2))
    wrench = np.empty((N, 3)) if drive.kind == "trajectory" else None
    k = 0
    for t_seg, y_seg, K in segments:
        for tt, yy in zip(t_seg, y_seg, strict=True):
            qq, qdd_q, nu_dot, Q, ev, S, w = drive.evaluate(float(tt), yy, K)
            qdd_red = S @ nu_dot + model._basis_rate(ev, K)
            qdd, lk = model._kkt(ev, Q)
            z_diff[k] = (qdd - qdd_red) / model._scale
            z_acc[k] = qdd / model._scale
            q[k], qd[k], lam[k] = qq, qdd_q, lk
            tau[k] = Q[model._robot_wheel_cols]
            hitch[k] = model._hitch(ev, qdd, lk)
            ke[k] = 0.5 * qdd_q @ ev.M @ qdd_q
            A = km.constraint_matrix(qq)
            residual[k] = np.max(np.abs(A @ qdd_q))
            terms[k] = np.max(np.abs(A) @ np.abs(qdd_q))
            energy[k] = yy[-2:]
            if wrench is not None:
                wrench[k] = w
            k += 1
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(lam))):
        row = int(np.argmax(~np.all(np.isfinite(lam), axis=1)))
        raise SimulationError(f"non-finite state at t = {t[row]:.9g} s")
    _check_constraint_drift(residual, terms, t, q)
    work, dissipated = energy[:, 0], energy[:, 1]
    d_ke = ke - ke[0]
    # The energy scale includes T itself: a run at constant speed (ΔT = W = 0) is not
    # measured against round-off.
    denom = max(
        np.max(np.abs(d_ke)), np.max(np.abs(work)), np.max(dissipated), np.max(ke), 1e-300
    )
    checks = {
        "power_balance_error": float(np.max(np.abs(d_ke - work + dissipated)) / denom),
        "constraint_residual_m_s": float(np.max(residual)),
        "kkt_reduced_difference": float(
            np.max(np.abs(z_diff)) / max(np.max(np.abs(z_acc)), 1e-300)
        ),
        "kkt_reduced_difference_m_s2": float(np.max(np.abs(z_diff))),
    }
    # λ per wheel along its constrained direction; a conventional axle's one side force.
    labels = model.row_labels
    traction = np.zeros((N, n_robot + 2))
    side = None
    for r, label in enumerate(labels):
        wheel = int(label.split()[1]) - 1
        if label.endswith("no side slip"):
            side = lam[:, r].copy()
        else:
            traction[:, wheel] = lam[:, r]
    volts = amps = None
    rates = qd[:, model._robot_wheel_cols]
    if drive.kind == "voltage":
        volts = np.array([[float(f(tt)) for f in drive.funcs] for tt in t])
        amps = np.stack(
            [m.current(volts[:, i], rates[:, i]) for i, m in enumerate(drive.motors)], axis=1
        )
    tc = model._trailer_wheel_cols
    _, beta, theta = km.angles(q)
    return TowingRun(
        t=t,
        coordinates=model.coordinates,
        q=q,
        qd=qd,
        pose=q[:, :3].copy(),
        velocity_world=qd[:, :3].copy(),
        beta=beta.copy(),
        theta=theta.copy(),
        beta_rate=qd[:, km.beta_index].copy(),
        theta_rate=qd[:, km.theta_index].copy(),
        trailer_centre=km.trailer_centre(q),
        wheel_angles=q[:, km.n_configuration :].copy(),
        wheel_rates=qd[:, km.n_configuration :].copy(),
        torques=tau,
        bearing_torques=-drive.friction * qd[:, tc],
        voltages=volts,
        currents=amps,
        traction=traction,
        side_force=side,
        hitch_force=hitch,
        source_wrench=wrench,
        kinetic_energy=ke,
        input_work=work,
        dissipated_energy=dissipated,
        robot=model.robot,
        trailer=model.trailer,
        drive=drive.kind,
        solver=info,
        checks=checks,
    )
