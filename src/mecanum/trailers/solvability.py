"""Solvability and singularities: which known wheel rates determine the motion, and where not.

Decided from A(q) alone (``docs/theory/trailers.md`` (T10)–(T12)): a set of known wheel
rates determines the motion generically when its solved block has full rank at random
configurations; it is singular where the block's determinant vanishes, found by scanning
the two relative angles it depends on (ψ − θ, β − θ), refining sign changes by bisection
to round-off and double zeros by minimisation. The degrees of freedom are the number of
rates that must be given (:attr:`ArticulatedModel.dof`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mecanum.errors import ConfigError, ShapeError, SingularConfigurationError
from mecanum.frames import wrap_angle
from mecanum.trailers.descriptions import (
    SCENARIO_NAMES,
    coordinate_words,
    dependence_phrase,
    known_set_sentence,
    set_name,
    undetermined_phrase,
    unsolvable_sentence,
)
from mecanum.trailers.equations import (
    RANK_TOLERANCE,
    condition_number,
    generic_configurations,
    matrix_rank,
    solved_block,
    split_columns,
)

__all__ = [
    "LINE_MATCH",
    "NEAR_SINGULAR_CONDITION",
    "ROOT_MATCH",
    "SCAN_LINES",
    "SCAN_SAMPLES",
    "SINGULAR_CONDITION",
    "KnownSetAnalysis",
    "KnownSets",
]

#: A solved block whose scaled condition number exceeds this is singular: the known wheel
#: rates no longer determine the motion (the solution would lose half of float64's digits,
#: and the rates it gives grow without bound as the configuration approaches the set).
SINGULAR_CONDITION = 1e8
#: A run whose rates diverge (> DIVERGENCE_RATE) while the solved block's condition number
#: exceeds this has met a singular configuration: near one the unknown rates grow like the
#: condition number, and at a fold of the motion like 1/√(t* − t), so the adaptive
#: integrator reaches the rate limit (condition ~1e5-1e6) before it reaches
#: SINGULAR_CONDITION. A well-conditioned run with such rates diverges for another reason.
NEAR_SINGULAR_CONDITION = 1e3
#: Samples per line when scanning the configuration angles for singularities (0.5° apart).
SCAN_SAMPLES = 720
#: Lines of the other angle in a 2-D scan; offset from round angles so that no line lies on
#: a singular set by construction.
SCAN_LINES = 24
#: Two roots on one line closer than this [rad] are the same root (bisection refines each
#: to ~1e-15; a double root found by minimisation to ~1e-8).
ROOT_MATCH = 1e-7
#: A root on every scan line within this [rad] of a value is a singular value of that angle.
LINE_MATCH = 1e-6


@dataclass(frozen=True, slots=True)
class KnownSetAnalysis:
    """Whether a set of known wheel rates determines the motion, and where it fails.

    Attributes
    ----------
    known : tuple of int
        0-based wheel indices (as ``simulate_trailer(known=...)`` takes them).
    solvable : bool
        True if the set determines the motion in generic configurations.
    reason : str
        Why not (empty when solvable).
    singular_beta_theta : tuple of float
        Values of β − θ [rad], in [−π, π), at which the set is singular whatever the other
        angles (free joint only; ±π/2: the rod along the trailer axle).
    singular_beta_psi : tuple of float
        Values of β − ψ [rad] (the rod relative to the robot) at which the set is singular
        whatever the other angles (free joint only).
    singular_psi_theta : tuple of float
        Values of ψ − θ [rad] at which the set is singular whatever the other angles (for a
        fixed joint: every singular configuration).
    singular_curve : tuple of (float, float)
        Further singular configurations (ψ − θ, β − θ) [rad] on curves, as the scan
        sampled them (empty when there are none).
    description : str
        All of it in words.
    """

    known: tuple[int, ...]
    solvable: bool
    reason: str
    singular_beta_theta: tuple[float, ...] = ()
    singular_beta_psi: tuple[float, ...] = ()
    singular_psi_theta: tuple[float, ...] = ()
    singular_curve: tuple[tuple[float, float], ...] = ()
    description: str = ""

    @property
    def wheels(self) -> tuple[int, ...]:
        """The known wheels, 1-based as messages, files and the CLI number them."""
        return tuple(k + 1 for k in self.known)

    @property
    def never_singular(self) -> bool:
        """Solvable in every configuration."""
        return (
            self.solvable
            and not self.singular_beta_theta
            and not self.singular_beta_psi
            and not self.singular_psi_theta
            and not self.singular_curve
        )


class KnownSets:
    """Which sets of known wheel rates determine a model's motion, and where they fail.

    Parameters
    ----------
    model : ArticulatedModel
        Its :meth:`~ArticulatedModel.constraint_matrix` (as the model defines it),
        independent ``rows``, ``column_scale``, coordinates and ``dof``.

    Notes
    -----
    Analyses are cached per set, and the scan's constraint matrices once per model.
    """

    def __init__(self, model) -> None:
        self.model = model
        self._analyses: dict[tuple[int, ...], KnownSetAnalysis] = {}
        self._lines: list | None = None
        self._grid = np.zeros(0)

    def checked(self, known: Sequence[int]) -> tuple[int, ...]:
        """``known`` sorted, after checking the wheels exist, differ and number ``dof``.

        Raises
        ------
        ConfigError
            For wheels that do not exist, repeats, or the wrong number of wheels.
        """
        model = self.model
        try:
            idx = tuple(int(k) for k in known)
        except (TypeError, ValueError):
            raise ConfigError(f"known must be wheel indices, got {known!r}") from None
        bad = [k + 1 for k in idx if not 0 <= k < model.n_wheels]
        if bad:
            raise ConfigError(
                f"known wheels {bad} do not exist; robot and trailer have wheels "
                f"1..{model.n_wheels}"
            )
        if len(set(idx)) != len(idx):
            raise ConfigError(f"known wheels {set_name(idx)} repeat a wheel")
        if len(idx) != model.dof:
            raise ConfigError(
                f"known wheels {set_name(idx)}: scenario {model.scenario} "
                f"({SCENARIO_NAMES[model.scenario]}) has {model.dof} degrees of freedom, so "
                f"exactly {model.dof} wheel rates must be known, got {len(idx)}"
            )
        return tuple(sorted(idx))

    def analysis(self, known: Sequence[int]) -> KnownSetAnalysis:
        """:meth:`ArticulatedModel.known_set`."""
        idx = self.checked(known)
        cached = self._analyses.get(idx)
        if cached is None:
            cached = self._analyse(idx)
            self._analyses[idx] = cached
        return cached

    def every(self) -> tuple[KnownSetAnalysis, ...]:
        """:meth:`ArticulatedModel.solvable_known_sets`."""
        model = self.model
        return tuple(
            self.analysis(k) for k in itertools.combinations(range(model.n_wheels), model.dof)
        )

    def check(self, known: Sequence[int], q=None) -> tuple[int, ...]:
        """:meth:`ArticulatedModel.check_known_set`."""
        model = self.model
        analysis = self.analysis(known)
        if not analysis.solvable:
            raise SingularConfigurationError(analysis.description, kind="unsolvable")
        if q is not None:
            q = model.mechanism.as_coordinates(q)
            if q.shape != (len(model.coordinates),):
                raise ShapeError(f"q must have shape ({len(model.coordinates)},), got {q.shape}")
            _, cols_u = self.split(analysis.known)
            cond = condition_number(self._block(model.constraint_matrix(q), cols_u))
            if cond > SINGULAR_CONDITION:
                raise SingularConfigurationError(
                    f"known wheels {set_name(analysis.known)} cannot determine the motion at "
                    f"{model.describe_angles(q)} (condition number {cond:.3g} > "
                    f"{SINGULAR_CONDITION:g}): {analysis.description.split(': ', 1)[1]}",
                    state=q,
                    kind="singular",
                )
        return analysis.known

    def split(self, known: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
        """Columns of the known wheel rates (in the order of ``known``), and of the unknowns
        (sorted)."""
        model = self.model
        return split_columns(model.wheel_index, len(model.coordinates), known)

    # -- the analysis ------------------------------------------------------------------------
    def _block(self, A: np.ndarray, cols_u: np.ndarray) -> np.ndarray:
        return solved_block(A, self.model.rows, cols_u, self.model.column_scale)

    def _analyse(self, idx: tuple[int, ...]) -> KnownSetAnalysis:
        model = self.model
        cols_k, cols_u = self.split(idx)
        qs = generic_configurations(len(model.coordinates), model.n_configuration)
        A = model.constraint_matrix(qs)
        B = self._block(A, cols_u)
        ranks = [matrix_rank(b) for b in B]
        if max(ranks) < B.shape[-1]:
            reason, description = unsolvable_sentence(
                idx, self._why_unsolvable(idx, A[np.argmax(ranks)], cols_k, cols_u)
            )
            return KnownSetAnalysis(
                known=idx, solvable=False, reason=reason, description=description
            )
        return self._scan(idx, cols_u)

    def _why_unsolvable(self, idx, A, cols_k, cols_u) -> list[str]:
        model = self.model
        rows = model.rows
        Ar = A[list(rows)]
        B = Ar[:, cols_u] * model.column_scale[cols_u]
        u, s, vt = np.linalg.svd(B)
        tol = s[0] * RANK_TOLERANCE
        null_right = vt[s <= tol] if s.size else vt
        null_left = u[:, s <= tol].T
        parts = []
        # A left null vector w of the block gives w·A_K φ̇_K = 0: a relation that the known
        # rates must obey, so they cannot all be chosen.
        for w in null_left:
            coef = w @ Ar[:, cols_k]
            if np.max(np.abs(coef)) < 1e-9 * np.max(np.abs(Ar)):
                continue
            involved = np.flatnonzero(np.abs(w) > 1e-9 * np.max(np.abs(w)))
            robot_rows = [r for r in range(len(rows)) if rows[r] < model.robot.n_wheels]
            parts.append(dependence_phrase(coef, idx, set(involved) <= set(robot_rows)))
        moved = set()
        for v in null_right:
            moved |= {int(cols_u[j]) for j in np.flatnonzero(np.abs(v) > 1e-9)}
        if moved:
            names = [coordinate_words(model.coordinates[j]) for j in sorted(moved)]
            parts.append(undetermined_phrase(names))
        return parts

    def _det(self, q: np.ndarray, cols_u: np.ndarray) -> np.ndarray:
        return np.linalg.det(self._block(self.model.constraint_matrix(q), cols_u))

    def _scan_q(self, a, b) -> np.ndarray:
        """Configurations at ψ − θ = a, β − θ = b (θ = 0, x = y = 0), shape (..., n).

        Solvability depends on these two angles only: turning or moving the whole system
        in the world changes no known rate (``docs/theory/trailers.md`` (T11)).
        """
        model = self.model
        a = np.asarray(a, dtype=float)
        q = np.zeros((*a.shape, len(model.coordinates)))
        q[..., model.psi_index] = a
        if not model.fixed:
            q[..., model.beta_index] = np.broadcast_to(np.asarray(b, dtype=float), a.shape)
        return q

    def _scan_lines(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """The scan: lines of configurations and A on them, computed once per model.

        Each entry: (which angle varies along the line, the line's fixed values (L,),
        A on the grid, shape (L, SCAN_SAMPLES + 1, m, n)).
        """
        if self._lines is None:
            A_of = self.model.constraint_matrix
            # One period, its points off the round angles so that a root there is bracketed.
            grid = -math.pi + 2 * math.pi * (np.arange(SCAN_SAMPLES + 1) + 0.37) / SCAN_SAMPLES
            if self.model.fixed:
                lines = np.zeros(1)
                self._lines = [("a", lines, A_of(self._scan_q(grid[None], 0)))]
            else:
                # Lines off the round angles, so that none lies on a singular set by design.
                lines = -math.pi + 0.0123 + 2 * math.pi * (np.arange(SCAN_LINES) + 0.5) / SCAN_LINES
                a_grid, b_line = np.meshgrid(grid, lines)
                self._lines = [
                    ("b", lines, A_of(self._scan_q(b_line, a_grid))),
                    ("a", lines, A_of(self._scan_q(a_grid, b_line))),
                ]
            self._grid = grid
        return self._lines

    def _line_q(self, along: str, fixed_values: np.ndarray, x: np.ndarray) -> np.ndarray:
        if along == "a":
            return self._scan_q(x, fixed_values)
        return self._scan_q(fixed_values, x)

    def _line_roots(
        self, along: str, lines: np.ndarray, A: np.ndarray, cols_u: np.ndarray
    ) -> list[list[float]]:
        """Zeros in [−π, π) of the block determinant along each line, (T12).

        Sign changes on the grid are refined by bisection, all brackets at once, to
        round-off; a zero the sign does not show (a local minimum of |det| that reaches
        round-off) is found by minimisation.
        """
        grid = self._grid
        values = np.linalg.det(self._block(A, cols_u))  # (L, K + 1)
        top = np.max(np.abs(values), axis=1)
        found: list[list[float]] = [[] for _ in lines]
        li, j = np.nonzero(values[:, :-1] * values[:, 1:] < 0)
        lo, hi, flo = grid[j].copy(), grid[j + 1].copy(), values[li, j].copy()
        for _ in range(48):  # 2π/720 · 2⁻⁴⁸ ≈ 3e-17: to the last bit
            mid = 0.5 * (lo + hi)
            fm = self._det(self._line_q(along, lines[li], mid), cols_u)
            left = fm * flo <= 0
            hi = np.where(left, mid, hi)
            lo = np.where(left, lo, mid)
            flo = np.where(left, flo, fm)
        for line, r in zip(li, 0.5 * (lo + hi), strict=True):
            found[line].append(float(r))
        for line, k in zip(*np.nonzero(values == 0.0), strict=True):
            found[line].append(float(grid[k]))
        mag = np.abs(values)
        touch = (
            (mag[:, 1:-1] <= mag[:, :-2])
            & (mag[:, 1:-1] <= mag[:, 2:])
            & (mag[:, 1:-1] < 1e-2 * top[:, None])
            & (values[:, :-2] * values[:, 2:] > 0)
        )
        if np.any(touch):
            from scipy.optimize import minimize_scalar

            for line, k in zip(*np.nonzero(touch), strict=True):

                def size(x, line=line):
                    return abs(
                        float(
                            self._det(
                                self._line_q(along, lines[line : line + 1], np.array([x])), cols_u
                            )[0]
                        )
                    )

                res = minimize_scalar(
                    size, bounds=(grid[k], grid[k + 2]), method="bounded", options={"xatol": 1e-12}
                )
                if res.fun < 1e-9 * top[line]:
                    found[line].append(float(res.x))
        return [_merge_roots(r) for r in found]

    def _scan(self, idx: tuple[int, ...], cols_u: np.ndarray) -> KnownSetAnalysis:
        scans = {
            along: (lines, self._line_roots(along, lines, A, cols_u))
            for along, lines, A in self._scan_lines()
        }
        if self.model.fixed:
            heads = tuple(scans["a"][1][0])
            return KnownSetAnalysis(
                known=idx,
                solvable=True,
                reason="",
                singular_psi_theta=heads,
                description=known_set_sentence(idx, fixed=True, heads=heads),
            )
        # Roots b = β − θ on lines of fixed a = ψ − θ, and roots a on lines of fixed b. A
        # singular value of one of the three relative angles is a root on every line.
        (a_lines, by_a), (b_lines, by_b) = scans["b"], scans["a"]
        rods = _common(by_a)
        heads = _common(by_b)
        hitch = _common([[b - a for b in rs] for a, rs in zip(a_lines, by_a, strict=True)])
        points = [(a, b) for a, rs in zip(a_lines, by_a, strict=True) for b in rs]
        points += [(a, b) for b, rs in zip(b_lines, by_b, strict=True) for a in rs]
        curve = sorted(
            (float(wrap_angle(a)), float(wrap_angle(b)))
            for a, b in points
            if not (_near(b, rods) or _near(a, heads) or _near(b - a, hitch))
        )
        return KnownSetAnalysis(
            known=idx,
            solvable=True,
            reason="",
            singular_beta_theta=rods,
            singular_beta_psi=hitch,
            singular_psi_theta=heads,
            singular_curve=tuple(curve),
            description=known_set_sentence(
                idx, fixed=False, rods=rods, hitch=hitch, heads=heads, curve=curve
            ),
        )


def _near(value: float, values: Sequence[float]) -> bool:
    return any(abs(wrap_angle(value - v)) <= LINE_MATCH for v in values)


def _merge_roots(roots: list[float]) -> list[float]:
    """Roots wrapped to [−π, π), duplicates merged, round angles snapped, sorted."""
    merged: list[float] = []
    for r in sorted(float(wrap_angle(r)) for r in roots):
        if not merged or abs(wrap_angle(r - merged[-1])) > ROOT_MATCH:
            merged.append(r)
    if len(merged) > 1 and abs(wrap_angle(merged[0] - merged[-1])) <= ROOT_MATCH:
        merged.pop()
    out = []
    for r in merged:
        # A root at a multiple of 15° found to round-off is that angle exactly.
        snap = round(math.degrees(r) / 15.0) * math.radians(15.0)
        out.append(float(wrap_angle(snap)) if abs(r - snap) < 1e-9 else r)
    return sorted(out)


def _common(root_lists: list[list[float]]) -> tuple[float, ...]:
    """The values (wrapped to [−π, π), sorted) that are a root on every line."""
    if not root_lists:
        return ()
    return tuple(
        _merge_roots([r for r in root_lists[0] if all(_near(r, other) for other in root_lists[1:])])
    )
