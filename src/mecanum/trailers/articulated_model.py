"""The kinematic model of a robot towing a trailer, and its run: :class:`ArticulatedModel`.

Ties the pieces together as sympy.physics.mechanics/PyDy do — build (the mechanism,
:mod:`mecanum.trailers.mechanism`), derive (the constraint matrix and its independent rows,
:mod:`mecanum.trailers.equations`), choose the independent rates and decide where they
work (:mod:`mecanum.trailers.solvability`), solve (:mod:`mecanum.trailers.simulation`) —
each inspectable on its own (``docs/theory/trailers.md``). Each wheel imposes velocity
constraints on the generalized rates q̇, stacked as A(q) q̇ = 0:

* a Mecanum / omni wheel one, along the axis of its ground roller, (T3);
* a conventional wheel two: rolling, v·e1 = R φ̇, and no side slip, v·e2 = 0, (T4).

The rank of A gives the degrees of freedom, the square blocks of A tell which known wheel
rates determine the motion and where they stop doing so. Python indices are 0-based
(``known=(0, 1, 2, 4)`` is wheels {1, 2, 3, 5}); every message names wheels 1-based, as
files and the command line do.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from mecanum.errors import ShapeError
from mecanum.geometry import RobotSpec
from mecanum.simulate._integrate import DEFAULT_RTOL
from mecanum.trailers.descriptions import analysis_report, angles_sentence
from mecanum.trailers.equations import (
    generic_configurations,
    independent_rows,
    split_columns,
)
from mecanum.trailers.mechanism import TrailerMechanism
from mecanum.trailers.simulation.kinematic import RateFunction, integrate_trailer
from mecanum.trailers.simulation.results import TrailerRun
from mecanum.trailers.solvability import KnownSetAnalysis, KnownSets
from mecanum.trailers.spec import TrailerSpec

__all__ = ["ArticulatedModel", "simulate_trailer"]


class ArticulatedModel(TrailerMechanism):
    """The kinematics of a robot towing a trailer: A(q), DOF, known sets, singularities.

    A :class:`~mecanum.trailers.mechanism.TrailerMechanism` (its mechanism, coordinates,
    configurations and constraint matrix) with what the constraints decide.

    Parameters
    ----------
    robot : RobotSpec
        Its wheels are 1..n; they are roller wheels (δ_i), mounted as in the robot spec.
    trailer : TrailerSpec
        Its wheels are n + 1 (left) and n + 2 (right).

    Attributes
    ----------
    mechanism : PlanarMechanism
        Bodies 0 robot, 1 rod, 2 trailer.
    coordinates : tuple of str
        Names of q: ``("x", "y", "psi", "beta", "theta", "phi1", ...)`` for a free joint;
        without ``"beta"`` for a fixed joint (the rod's direction is θ).
    scenario : int
        1..4 (:func:`~mecanum.trailers.spec.scenario_of`).
    rows : tuple of int
        Indices of a set of rows of A independent in generic configurations (the second
        no-side-slip row of a conventional axle repeats the first and is dropped).
    rank : int
        The generic rank of A.
    dof : int
        n_coordinates − rank A, the number of wheel rates that must be given.
    known_sets : KnownSets
        The analyses of the known sets (cached).

    Notes
    -----
    Construct with ``ArticulatedModel.of(robot, trailer)`` to share one model per pair of
    specs. A subclass may redefine :meth:`constraint_matrix`: the rows, the analyses and
    the runs all use it. ``docs/theory/trailers.md`` has the derivation.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> trailer = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                       wheel_type="conventional", joint="free")
    >>> model = ArticulatedModel.of(preset("thesis"), trailer)
    >>> model.dof, len(model.coordinates), len(model.rows)
    (4, 11, 7)
    >>> model.known_set((0, 1, 2, 4)).singular_beta_theta      # β − θ = ±90°
    (-1.5707963267948966, 1.5707963267948966)
    """

    def __init__(self, robot: RobotSpec, trailer: TrailerSpec) -> None:
        super().__init__(robot, trailer)
        n = len(self.coordinates)
        A = self.constraint_matrix(generic_configurations(n, self.n_configuration))
        self.rows, self.rank = independent_rows(A * self.column_scale)
        self.dof = n - self.rank
        self.known_sets = KnownSets(self)

    @staticmethod
    @lru_cache(maxsize=64)
    def of(robot: RobotSpec, trailer: TrailerSpec) -> ArticulatedModel:
        """The shared model of ``(robot, trailer)`` (cached per pair of specs)."""
        return ArticulatedModel(robot, trailer)

    # -- known sets --------------------------------------------------------------------------
    def known_set(self, known: Sequence[int]) -> KnownSetAnalysis:
        """Whether the known wheels determine the motion generically, and where they fail.

        Decided from A(q) alone: the rank of the solved block at random configurations,
        then a scan of the configuration angles for its determinant's zeros (sign changes,
        refined to round-off; double zeros by minimisation), (T10)–(T12).

        Parameters
        ----------
        known : sequence of int
            0-based wheel indices, exactly :attr:`dof` of them.

        Raises
        ------
        ConfigError
            For wheels that do not exist, repeats, or the wrong number of wheels.
        """
        return self.known_sets.analysis(known)

    def solvable_known_sets(self) -> tuple[KnownSetAnalysis, ...]:
        """:meth:`known_set` of every set of :attr:`dof` wheels, in lexicographic order.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="free")
        >>> sets = ArticulatedModel.of(preset("thesis"), tr).solvable_known_sets()
        >>> [a.wheels for a in sets if not a.solvable]
        [(1, 2, 3, 4)]
        """
        return self.known_sets.every()

    def singularities(self, known: Sequence[int]) -> str:
        """Where ``known`` stops determining the motion, in words (see :meth:`known_set`).

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="free")
        >>> print(ArticulatedModel.of(preset("thesis"), tr).singularities((0, 1, 2, 4)))
        known wheels {1, 2, 3, 5}: solvable except when β − θ = ±90° (the rod along the
        trailer axle), whatever the other angles
        """
        return self.known_set(known).description

    def check_known_set(self, known: Sequence[int], q=None) -> tuple[int, ...]:
        """Check that ``known`` determines the motion (generically, or at q); return it sorted.

        Parameters
        ----------
        known : sequence of int
            0-based wheel indices.
        q : array_like, shape (n,), optional
            A configuration to check the set at.

        Raises
        ------
        ConfigError
            For wheels that do not exist, repeats, or a count other than :attr:`dof`.
        SingularConfigurationError
            If the set never determines the motion (naming the dependence), or, with q,
            if the solved block's scaled condition number at q exceeds
            :data:`~mecanum.trailers.solvability.SINGULAR_CONDITION` (naming the angles;
            ``kind="singular"``, ``state`` q).
        """
        return self.known_sets.check(known, q)

    def describe_angles(self, q) -> str:
        """The angles of configuration q (n,) in words: ``ψ = …, β = …, θ = … (β − θ = …)``.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="free")
        >>> model = ArticulatedModel.of(preset("thesis"), tr)
        >>> model.describe_angles(model.configuration(beta=1.0, theta=1.0))
        'ψ = 0°, β = 57.3°, θ = 57.3° (β − θ = 0°, ψ − θ = -57.3°)'
        """
        psi, beta, theta = (float(v) for v in self.angles(q))
        return angles_sentence(psi, beta, theta, self.fixed)

    # -- solving -----------------------------------------------------------------------------
    def rate_map(self, q, known: Sequence[int]) -> np.ndarray:
        """P(q), shape (n, k): q̇ = P φ̇_K, the rates of everything from the known wheels', (T10).

        Rows follow :attr:`coordinates`; columns follow ``known`` as given.

        Raises
        ------
        SingularConfigurationError
            As :meth:`check_known_set` at q.
        """
        order = tuple(int(k) for k in known)
        idx = self.check_known_set(order, q)
        cols_k, cols_u = split_columns(self.wheel_index, len(self.coordinates), idx)
        A = self.constraint_matrix(q)[list(self.rows)]
        B = A[:, cols_u] * self.column_scale[cols_u]
        sol = np.linalg.solve(B, -A[:, cols_k]) * self.column_scale[cols_u][:, None]
        P = np.zeros((len(self.coordinates), len(idx)))
        P[cols_u] = sol
        P[cols_k, np.arange(len(idx))] = 1.0
        return P[:, [idx.index(k) for k in order]]

    def rates(self, q, known: Sequence[int], rates_known) -> np.ndarray:
        """q̇, shape (n,), of configuration q when the known wheels turn at ``rates_known``.

        Parameters
        ----------
        q : array_like, shape (n,)
        known : sequence of int
            0-based wheel indices, :attr:`dof` of them.
        rates_known : array_like, shape (k,)
            Their rates [rad/s], in the order of ``known``.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
        ...                  wheel_type="conventional", joint="fixed")
        >>> model = ArticulatedModel.of(preset("thesis"), tr)
        >>> qd = model.rates(model.configuration(theta=0.5), (0, 1, 2), [1.0, 1.0, 1.0])
        >>> qd[:4].round(6) + 0.0        # ẋ = R φ̇ = 0.01 m/s; θ̇ = −ẋ sin θ / l
        array([ 0.01    ,  0.      ,  0.      , -0.015981])
        """
        r = np.asarray(rates_known, dtype=float)
        if r.shape != (len(tuple(known)),):
            raise ShapeError(f"rates_known must have shape ({len(tuple(known))},), got {r.shape}")
        return self.rate_map(q, known) @ r

    # -- words and runs ----------------------------------------------------------------------
    def analyze(self, known: Sequence[int] | None = None) -> str:
        """What ``mecanum trailer --analyze`` prints: DOF, the known sets that work, where not.

        Parameters
        ----------
        known : sequence of int, optional
            0-based wheels to report on in particular.
        """
        return analysis_report(self, known)

    def simulate(self, rate_functions, **kwargs) -> TrailerRun:
        """:func:`simulate_trailer` with this model (same parameters after ``trailer``)."""
        return integrate_trailer(self, rate_functions, **kwargs)


def simulate_trailer(
    robot: RobotSpec,
    trailer: TrailerSpec,
    rate_functions: Sequence[RateFunction],
    *,
    known: Sequence[int],
    t_end: float,
    dt: float,
    t_start: float = 0.0,
    initial_pose=(0.0, 0.0, 0.0),
    beta0: float | None = None,
    theta0: float | None = None,
    initial_wheel_angles=None,
    method: str = "adaptive",
    step: float | None = None,
    rtol: float = DEFAULT_RTOL,
) -> TrailerRun:
    """Drive robot and trailer with the rates of the known wheels and integrate the motion.

    The state is q (:attr:`ArticulatedModel.coordinates`: pose, rod and trailer angles,
    every wheel angle); q̇ = P(q) φ̇_K(t) solves the independent rows of A(q) q̇ = 0 for
    the unknown rates ((T10), ``docs/theory/trailers.md``).

    Parameters
    ----------
    robot : RobotSpec
    trailer : TrailerSpec
    rate_functions : sequence of callables
        φ̇_k(t) [rad/s] of each known wheel, in the order of ``known``.
    known : sequence of int
        0-based indices of the known wheels (robot wheels 0..n−1, trailer n, n+1), exactly
        ``dof`` of them.
    t_end, dt, t_start : float
        End time, output interval and start time [s].
    initial_pose : 3 floats
        (x0 [m], y0 [m], ψ0 [rad]).
    beta0, theta0 : float, optional
        Initial rod direction and trailer heading [rad]; defaults β0 = ψ0, θ0 = β0. For a
        fixed joint give ``theta0`` (a ``beta0`` that differs is an error).
    initial_wheel_angles : n + 2 floats, optional
        φ_i(t_start) [rad], default zeros.
    method : {"adaptive", "rk4"}
        Adaptive DOP853 (``rtol``), or fixed-step RK4 with ``step`` [s].

    Returns
    -------
    TrailerRun

    Raises
    ------
    ConfigError
        For a wrong known set size, bad times or initial angles.
    SingularConfigurationError
        If the known set never determines the motion, is singular at t_start, or the motion
        reaches a configuration where it is singular, with the time and the angles: the
        determinant of the solved block changes sign (located by root finding), its scaled
        condition number exceeds :data:`~mecanum.trailers.SINGULAR_CONDITION`, or the rates
        diverge while it exceeds :data:`~mecanum.trailers.NEAR_SINGULAR_CONDITION` (the way a
        run meets a fold of the singular set: the rates grow like 1/√(t* − t));
        ``kind="singular"``, ``t`` and ``state`` (q) where it happens.
    SimulationError
        If the articulation reaches the trailer's hitch-angle limit (``kind="limit"``), a
        rate becomes non-finite (``"non-finite"``) or diverges away from a singularity
        (``"diverged"``), or the integrator fails (``"failed"``), with ``t`` and ``state``.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> tr = TrailerSpec(rod_length=0.3, half_track=0.1, wheel_radius=0.0645,
    ...                  wheel_type="conventional", joint="fixed")
    >>> run = simulate_trailer(preset("thesis"), tr, [lambda t: 0.5 * t] * 3, known=(0, 1, 2),
    ...                        t_end=10.0, dt=5.0, theta0=0.5)
    >>> run.theta.round(4)           # towed: tan(θ/2) = tan(θ0/2) exp(−x/l), x = R t²/4
    array([0.5   , 0.4089, 0.221 ])
    """
    return ArticulatedModel.of(robot, trailer).simulate(
        rate_functions,
        known=known,
        t_end=t_end,
        dt=dt,
        t_start=t_start,
        initial_pose=initial_pose,
        beta0=beta0,
        theta0=theta0,
        initial_wheel_angles=initial_wheel_angles,
        method=method,
        step=step,
        rtol=rtol,
    )
