"""Exact kinematics of omnidirectional robots with any wheels and any layout.

Every wheel imposes one velocity constraint along its roller axis
(``docs/theory/kinematics.md`` (K1)–(K3)); stacked, they form the body-frame
wheel Jacobian ``J_B`` (n × 3) of (K4)::

    φ̇ = J_B ν,    ν = (vx, vy, ω) the body-frame twist of G.

``J_B`` does not depend on the pose, so one :class:`KinematicModel` per robot
serves every state; its arrays are computed once and read-only.

Shapes: twists ``(..., 3)``, wheel rates ``(..., n)``; leading axes are batches.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mecanum._validation import as_float_array
from mecanum.errors import ConfigError, ShapeError, SingularConfigurationError
from mecanum.frames import world_to_body
from mecanum.geometry import RobotSpec
from mecanum.kinematics_layout import (  # re-exported: part of this module's public names
    MAX_CIRCUIT_WHEELS,  # noqa: F401
    LayoutReport,
    _describe_twist,
    layout_relations,
)

__all__ = [
    "ForwardResult",
    "KinematicModel",
    "LayoutReport",
    "desaturate",
    "forward_kinematics",
    "inverse_kinematics",
    "inverse_kinematics_world",
    "layout_relations",
    "least_squares_forward",
    "wheel_jacobian",
]

#: A known set whose scaled Jacobian has a condition number above this is singular:
#: the solution would lose more than ~10 of the 16 significant digits of float64.
SINGULAR_CONDITION = 1e10
#: Rows per matmul in the batched inverse kinematics. OpenBLAS runs a product of 32,768 rows
#: or fewer (by 3 × 4) on one thread and splits larger ones among its threads: on the 2-core
#: AMD machine chunks of 32,768 rows ran at 1.5-2.0× the memory-copy floor (one thread,
#: compute-bound), chunks of 49,152 or more at 0.94-1.06× (docs/performance.md). 65,536 rows
#: split in two are the blocks of 32,768 rows (768 KiB in, 1 MiB out) whose output stayed in
#: the 2 MiB L2 of the Intel machine, where one unchunked product ran at 1.7-2.5×.
_CHUNK = 65_536


def wheel_jacobian(robot: RobotSpec) -> np.ndarray:
    """The body-frame wheel Jacobian J_B of ``docs/theory/kinematics.md`` (K4).

    Row i maps the twist (vx [m/s], vy [m/s], ω [rad/s]) of G to wheel i's rate
    [rad/s]. With θ_i = h_i + δ_i (heading plus roller angle),

    .. math:: J_{B,i} = \\frac{1}{R_i \\sin δ_i}
              \\left[\\sin θ_i,\\; -\\cos θ_i,\\; -x_i \\cos θ_i - y_i \\sin θ_i\\right]

    Returns
    -------
    ndarray, shape (n, 3)
        A new, writable array.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> (wheel_jacobian(preset("thesis")) * 0.01).round(12)   # R = 0.01 m, l + d = 0.15 m
    array([[ 1.  , -1.  , -0.15],
           [ 1.  ,  1.  ,  0.15],
           [ 1.  ,  1.  , -0.15],
           [ 1.  , -1.  ,  0.15]])
    """
    rows = []
    for w in robot.wheels:
        theta = w.heading + w.roller_angle
        s, c = math.sin(theta), math.cos(theta)
        scale = 1.0 / (w.radius * math.sin(w.roller_angle))
        rows.append((s * scale, -c * scale, (-w.x * c - w.y * s) * scale))
    return np.array(rows, dtype=float)


@dataclass(frozen=True, slots=True)
class ForwardResult:
    """The motion that given wheel rates produce.

    Attributes
    ----------
    twist_body : ndarray, shape (..., 3)
        (vx [m/s], vy [m/s], ω [rad/s]) of G in the body frame.
    rates : ndarray, shape (..., n)
        All wheel rates [rad/s] of that twist, ``J_B ν``; the unknown wheels' rates
        are the solution, the known wheels' are the fitted values.
    residual : ndarray, shape (..., k)
        Given minus fitted rates of the known wheels [rad/s]. Zero (to round-off)
        when the known set is square; with more known wheels than degrees of
        freedom it is the slip / actuator-conflict signal of (K7).
    known : tuple of int
        0-based indices of the known wheels.
    """

    twist_body: np.ndarray
    rates: np.ndarray
    residual: np.ndarray
    known: tuple[int, ...]

    @property
    def relative_residual(self) -> float:
        """The largest residual norm over the largest given-rate norm [1], over the batch.

        0 (to round-off) for rates a rigid motion can produce; 0 for all-zero rates.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> model = KinematicModel.of(preset("thesis"))
        >>> round(model.forward([1.0, 1.0, 1.0, -1.0], known=(0, 1, 2, 3)).relative_residual, 12)
        0.5
        """
        given = self.residual + self.rates[..., list(self.known)]
        scale = float(np.max(np.linalg.norm(given, axis=-1), initial=0.0))
        worst = float(np.max(np.linalg.norm(self.residual, axis=-1), initial=0.0))
        return worst / scale if scale > 0 else 0.0


class KinematicModel:
    """The kinematics of one robot: J_B and what follows from it, computed once.

    Parameters
    ----------
    robot : RobotSpec

    Notes
    -----
    Construct with ``KinematicModel.of(robot)`` to share one model per spec (specs
    are hashable). The arrays are read-only.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> model = KinematicModel.of(preset("thesis"))
    >>> model.inverse([0.1, 0.0, 0.0]).round(9)          # 0.1 m/s forward, R = 0.01 m
    array([10., 10., 10., 10.])
    >>> model.forward([10.0, 10.0, 10.0], known=(0, 1, 2)).twist_body.round(12) + 0.0
    array([0.1, 0. , 0. ])
    """

    def __init__(self, robot: RobotSpec) -> None:
        if not isinstance(robot, RobotSpec):
            raise ConfigError(f"robot must be a RobotSpec, got {type(robot).__name__}")
        self.robot = robot
        J = wheel_jacobian(robot)
        J.setflags(write=False)
        self.jacobian = J
        self._jacobian_t = np.ascontiguousarray(J.T)
        self._jacobian_t.setflags(write=False)
        self.n_wheels = robot.n_wheels
        self.length_scale = float(np.sqrt(np.mean([w.x**2 + w.y**2 for w in robot.wheels])))
        self._scale = np.array([self.length_scale, self.length_scale, 1.0])
        # Plain-float rows for the single-call fast path (no numpy call overhead).
        self._rows = tuple(tuple(float(v) for v in row) for row in J)
        self._solvers: dict[tuple[int, ...], np.ndarray] = {}
        self._report: LayoutReport | None = None

    @staticmethod
    @lru_cache(maxsize=64)
    def of(robot: RobotSpec) -> KinematicModel:
        """The shared model of ``robot`` (cached per spec)."""
        return KinematicModel(robot)

    # -- inverse ---------------------------------------------------------------------------
    def inverse(self, twist_body, *, out: np.ndarray | None = None) -> np.ndarray:
        """Wheel rates [rad/s] of a body twist, (K4).

        Parameters
        ----------
        twist_body : array_like, shape (..., 3)
            (vx [m/s], vy [m/s], ω [rad/s]) of G in the body frame.
        out : ndarray, shape (..., n), optional
            C-contiguous float64 array to write the rates into (and return).

        Returns
        -------
        ndarray, shape (..., n)
        """
        nu = np.ascontiguousarray(as_float_array("twist_body", twist_body, 3))
        n = self.n_wheels
        shape = (*nu.shape[:-1], n)
        if out is None:
            out = np.empty(shape)
        elif out.shape != shape or out.dtype != np.float64 or not out.flags.c_contiguous:
            raise ShapeError(
                f"out must be a C-contiguous float64 array of shape {shape}, "
                f"got {out.dtype} {out.shape}"
            )
        flat, res = nu.reshape(-1, 3), out.reshape(-1, n)
        # A matmul over chunks of _CHUNK rows runs at about the memory-copy floor; broadcast
        # multiply-adds run 10x slower, and on some machines one unchunked matmul 2x.
        for start in range(0, flat.shape[0], _CHUNK):
            np.matmul(
                flat[start : start + _CHUNK], self._jacobian_t, out=res[start : start + _CHUNK]
            )
        return out

    def inverse_world(self, velocity_world, psi) -> np.ndarray:
        """Wheel rates [rad/s] of world-frame velocities at heading ψ, (K5).

        Parameters
        ----------
        velocity_world : array_like, shape (..., 3)
            (ẋ [m/s], ẏ [m/s], ψ̇ [rad/s]) of G in the world frame.
        psi : array_like, shape (...)
            Heading ψ [rad].

        Returns
        -------
        ndarray, shape (..., n)
        """
        return self.inverse(world_to_body(velocity_world, psi))

    def rates_of(self, vx: float, vy: float, omega: float) -> tuple[float, ...]:
        """Wheel rates of one body twist, in plain floats: the single-call fast path.

        Same as :meth:`inverse` for one twist, without numpy's per-call overhead.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> [round(r, 9) for r in KinematicModel.of(preset("thesis")).rates_of(0.0, 0.1, 0.0)]
        [-10.0, 10.0, 10.0, -10.0]
        """
        return tuple(a * vx + b * vy + c * omega for a, b, c in self._rows)

    # -- forward ---------------------------------------------------------------------------
    def _check_known(self, known: Sequence[int] | None) -> tuple[int, ...]:
        if known is None:
            return tuple(range(min(3, self.n_wheels)))
        idx = tuple(int(k) for k in known)
        bad = [k + 1 for k in idx if not 0 <= k < self.n_wheels]
        if bad:
            raise ConfigError(
                f"known wheels {bad} do not exist; the robot has wheels 1..{self.n_wheels}"
            )
        if len(set(idx)) != len(idx):
            raise ConfigError(f"known wheels {[k + 1 for k in idx]} repeat a wheel")
        return idx

    def solver(self, known: Sequence[int] | None = None) -> np.ndarray:
        """The matrix P (3 × k) with ν = P φ̇_K for the known wheels K ((K6), (K7)).

        The (least-squares) inverse of J_B[K], computed once per known set.

        Raises
        ------
        SingularConfigurationError
            When the known wheels do not determine the motion, naming the set and the
            motion they cannot see.
        """
        idx = self._check_known(known)
        cached = self._solvers.get(idx)
        if cached is not None:
            return cached
        names = "{" + ", ".join(str(k + 1) for k in idx) + "}"
        if len(idx) < 3:
            raise SingularConfigurationError(
                f"known wheels {names}: {len(idx)} wheel rate(s) cannot determine a planar "
                "motion (3 degrees of freedom); give at least 3"
            )
        A = self.jacobian[list(idx)] * self._scale
        u, s, vt = np.linalg.svd(A, full_matrices=False)
        cond = s[0] / s[-1] if s[-1] > 0 else math.inf
        if cond > SINGULAR_CONDITION:
            v = vt[-1]
            raise SingularConfigurationError(
                f"known wheels {names} cannot determine the motion: a "
                f"{_describe_twist(v, self.length_scale)} turns none of them "
                f"(condition number {cond:.3g})"
            )
        P = (vt.T / s) @ u.T * self._scale[:, None]
        P.setflags(write=False)
        self._solvers[idx] = P
        return P

    def forward(self, rates_known, known: Sequence[int] | None = None) -> ForwardResult:
        """Body twist and all wheel rates from the rates of the known wheels, (K6)/(K7).

        Parameters
        ----------
        rates_known : array_like, shape (..., k)
            Rates [rad/s] of the known wheels, in the order of ``known``.
        known : sequence of int, optional
            0-based indices of the known wheels; default the first three. Three
            wheels give the exact solution; more give the least-squares twist with
            the residual exposed.

        Returns
        -------
        ForwardResult

        Raises
        ------
        SingularConfigurationError
            When the known set cannot determine the motion.
        """
        idx = self._check_known(known)
        P = self.solver(idx)
        r = as_float_array("rates_known", rates_known, len(idx))
        nu = np.einsum("ij,...j->...i", P, r)
        rates = self.inverse(nu)
        residual = r - rates[..., list(idx)]
        return ForwardResult(twist_body=nu, rates=rates, residual=residual, known=idx)

    # -- accelerations ---------------------------------------------------------------------
    def inverse_acceleration(self, twist_dot_body) -> np.ndarray:
        """Wheel accelerations φ̈ [rad/s²] of a body-frame acceleration ν̇, shape (..., n).

        J_B does not depend on the pose, so differentiating (K4) gives φ̈ = J_B ν̇ exactly
        (``docs/theory/kinematics.md``), with ν̇ = (v̇x, v̇y, ω̇) the derivative of the body
        twist components (not the acceleration of G in the world, which adds ω × v).

        Parameters
        ----------
        twist_dot_body : array_like, shape (..., 3)
            (v̇x [m/s²], v̇y [m/s²], ω̇ [rad/s²]).

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> KinematicModel.of(preset("thesis")).inverse_acceleration([0.0, 0.0, 2.0]).round(9)
        array([-30.,  30., -30.,  30.])
        """
        return self.inverse(as_float_array("twist_dot_body", twist_dot_body, 3))

    def forward_acceleration(self, rate_dots, known: Sequence[int] | None = None) -> np.ndarray:
        """Body-frame acceleration ν̇ from wheel accelerations φ̈, shape (..., 3).

        The least-squares inverse of :meth:`inverse_acceleration`, (K7) applied to φ̈.

        Parameters
        ----------
        rate_dots : array_like, shape (..., k)
            φ̈ [rad/s²] of the known wheels, in the order of ``known``.
        known : sequence of int, optional
            0-based indices of the wheels given; default **all wheels** (least squares,
            as WPILib's ``toChassisAccelerations``), unlike :meth:`forward`, whose default
            is the thesis' first three.

        Returns
        -------
        ndarray, shape (..., 3)
            (v̇x [m/s²], v̇y [m/s²], ω̇ [rad/s²]).

        Raises
        ------
        SingularConfigurationError
            When the wheels given cannot determine the motion.

        Examples
        --------
        >>> from mecanum.geometry import preset
        >>> model = KinematicModel.of(preset("thesis"))
        >>> model.forward_acceleration([-30.0, 30.0, -30.0, 30.0]).round(12) + 0.0
        array([0., 0., 2.])
        """
        idx = tuple(range(self.n_wheels)) if known is None else self._check_known(known)
        P = self.solver(idx)
        r = as_float_array("rate_dots", rate_dots, len(idx))
        return np.einsum("ij,...j->...i", P, r)

    def least_squares(self, rates) -> ForwardResult:
        """Least-squares twist from all wheel rates, with the residual, (K7)."""
        return self.forward(rates, known=tuple(range(self.n_wheels)))

    # -- structure -------------------------------------------------------------------------
    @property
    def compatibility(self) -> np.ndarray:
        """Rows w (orthonormal) with w·φ̇ = 0 for every rigid motion, (K8). Shape (n − rank, n)."""
        return self.report().compatibility

    def report(self) -> LayoutReport:
        """Rank, conditioning, uncontrolled motions and compatibility relations, (K10)."""
        if self._report is None:
            A = self.jacobian * self._scale
            u, s, vt = np.linalg.svd(A, full_matrices=True)
            tol = s[0] * 1e-10
            rank = int(np.sum(s > tol))
            cond = s[0] / s[rank - 1] if rank == 3 else math.inf
            left = u[:, rank:].T.copy()
            # Sign convention: the first non-negligible entry of each relation positive.
            for row in left:
                lead = row[np.abs(row) > 1e-9 * np.abs(row).max()][0]
                if lead < 0:
                    row *= -1
            left.setflags(write=False)
            unctl = tuple(tuple(float(x) for x in vt[k]) for k in range(rank, 3))
            self._report = LayoutReport(
                n_wheels=self.n_wheels,
                rank=rank,
                singular_values=tuple(float(x) for x in s),
                condition_number=float(cond),
                length_scale=self.length_scale,
                uncontrolled=unctl,
                compatibility=left,
            )
        return self._report


def desaturate(rates, max_rate) -> np.ndarray:
    """Wheel rates scaled down together so that none exceeds its limit.

    If any |rate_i| exceeds ``max_rate_i``, every rate is multiplied by the same factor
    1 / max_i(|rate_i| / max_rate_i), so that the largest ratio becomes exactly 1 and the
    direction of the motion (the ratios between the wheels) is kept; otherwise the rates
    are returned unchanged (WPILib's ``MecanumDriveWheelSpeeds.desaturate``, with a limit
    per wheel allowed).

    Parameters
    ----------
    rates : array_like, shape (..., n)
        Wheel rates (any unit: rad/s, or surface speeds in m/s); leading axes are batches,
        each row scaled on its own.
    max_rate : float or array_like, shape (n,)
        The limit, > 0, in the unit of ``rates``: one for every wheel, or one per wheel.

    Returns
    -------
    ndarray, shape (..., n)
        A new array; ``rates`` is never modified.

    Raises
    ------
    ConfigError
        When a limit is not > 0 or not finite, or ``max_rate`` has the wrong length.
    ShapeError
        When ``rates`` is a scalar.

    Examples
    --------
    >>> desaturate([5.0, 6.0, 4.0, -7.0], 5.5).round(6)
    array([ 3.928571,  4.714286,  3.142857, -5.5     ])
    >>> desaturate([1.0, -2.0, 0.5], 3.0)
    array([ 1. , -2. ,  0.5])
    """
    r = np.array(rates, dtype=float)
    if r.ndim == 0:
        raise ShapeError(f"rates must have shape (..., n), got a scalar {r}")
    limit = np.asarray(max_rate, dtype=float)
    if limit.ndim > 1 or (limit.ndim == 1 and limit.shape[0] != r.shape[-1]):
        raise ConfigError(
            f"max_rate must be one number or one per wheel ({r.shape[-1]}), got shape {limit.shape}"
        )
    if not np.all(np.isfinite(limit) & (limit > 0)):
        raise ConfigError(f"max_rate must be > 0 and finite, got {limit.tolist()}")
    ratio = np.max(np.abs(r) / limit, axis=-1, keepdims=True)
    return np.where(ratio > 1.0, r / np.maximum(ratio, 1.0), r)


def inverse_kinematics(robot: RobotSpec, twist_body) -> np.ndarray:
    """Wheel rates [rad/s], shape (..., n), of a body twist (..., 3); see (K4).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> inverse_kinematics(preset("thesis"), [0.0, 0.0, 1.0]).round(9)   # spin CCW 1 rad/s
    array([-15.,  15., -15.,  15.])
    """
    return KinematicModel.of(robot).inverse(twist_body)


def inverse_kinematics_world(robot: RobotSpec, velocity_world, psi) -> np.ndarray:
    """Wheel rates [rad/s] of world velocities (ẋ, ẏ, ψ̇) at heading ψ; see (K5).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> inverse_kinematics_world(preset("thesis"), [0.0, 0.1, 0.0], np.pi / 2).round(9)
    array([10., 10., 10., 10.])
    """
    return KinematicModel.of(robot).inverse_world(velocity_world, psi)


def forward_kinematics(
    robot: RobotSpec, rates_known, known: Sequence[int] | None = None
) -> ForwardResult:
    """Motion from known wheel rates; see :meth:`KinematicModel.forward`.

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> res = forward_kinematics(preset("thesis"), [0.0, 1.0, 1.0], known=(0, 1, 2))
    >>> res.twist_body.round(12) + 0.0, res.rates[3].round(12) + 0.0  # Fig 2.4 at t = 1 s
    (array([0.005, 0.005, 0.   ]), np.float64(0.0))
    """
    return KinematicModel.of(robot).forward(rates_known, known)


def least_squares_forward(robot: RobotSpec, rates) -> ForwardResult:
    """Least-squares motion from all wheel rates, residual included; see (K7).

    Examples
    --------
    >>> from mecanum.geometry import preset
    >>> res = least_squares_forward(preset("thesis"), [1.0, 1.0, 1.0, 2.0])  # wheel 4 slips
    >>> res.residual.round(6)
    array([-0.25, -0.25,  0.25,  0.25])
    """
    return KinematicModel.of(robot).least_squares(rates)
