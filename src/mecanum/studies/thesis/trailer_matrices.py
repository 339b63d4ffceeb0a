"""The robot–trailer constraint matrices of thesis §2.6, printed against the model's.

The four scenarios' rows as printed (:mod:`~mecanum.studies.thesis.trailer_rows`) are
evaluated at one configuration beside the rows the model builds and their symbols
(:mod:`~mecanum.studies.thesis.trailer_model_rows`), entry by entry (ERRATA TR1, TR4,
TR6/TR7, TR9); scenario 2's rearranged 7 × 7 system against the model's solved block; the
degrees of freedom and the solvable known wheel sets (TR2, TR3, TR5, TR8, TR10); and, along
the one angle each depends on, where the thesis' known sets turn singular, model against
printed (:func:`trailer_matrices`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from mecanum.articulated import ArticulatedModel
from mecanum.geometry import RobotSpec
from mecanum.studies.thesis.trailer_inputs import thesis_trailer
from mecanum.studies.thesis.trailer_model_rows import MODEL_ROBOT_ROWS, MODEL_ROWS
from mecanum.studies.thesis.trailer_rows import (
    PRINTED,
    PRINTED_ROBOT_ROWS,
    PRINTED_SCENARIO_2_SOLVED,
    MatrixRow,
    Values,
)

__all__ = [
    "KNOWN_SETS",
    "MATRIX_ANGLES",
    "SAME_ENTRY",
    "SWEEPS",
    "SWEEP_SAMPLES",
    "THESIS_CLAIMS",
    "DofSummary",
    "PrintedRowCheck",
    "RobotRowCheck",
    "RowCheck",
    "ScenarioRows",
    "Sweep",
    "TrailerMatricesResult",
    "trailer_matrices",
]

#: (ψ, β, θ) [rad] at which the matrices are compared: generic (no printed entry equals a
#: corrected one by chance); β is θ for a fixed joint.
MATRIX_ANGLES = (0.3, 0.9, 0.2)
#: Entries of m-sized rows that agree to this are the same [m]: the model composes point
#: velocities, exact to a few ulps (~1e-16 m); the printed errors are ≥ 1e-2.
SAME_ENTRY = 1e-12
#: Samples of the determinant sweeps over (−180°, 180°].
SWEEP_SAMPLES = 721
#: The known sets of the determinant sweeps (0-based) and the angle each depends on, (T11).
SWEEPS = {
    1: ((0, 1, 2, 4), "β − θ"),
    2: ((0, 1, 4), "ψ − θ"),
    3: ((0, 1, 2, 4, 5), "β − θ"),
    4: ((0, 1, 2, 5), "ψ − θ"),
}
#: What the thesis says about solvability, and its counts (n_q, equations, DOF), per scenario.
THESIS_CLAIMS = {
    1: (
        (11, 7, 4),
        "{1, 2, 3, 4} is singular: 'an angular velocity other than φ̇4 should be chosen' (line 834)",
    ),
    2: ((10, 7, 3), "'φ1 through φ3 can still be chosen' (line 868)"),
    3: (
        (11, 6, 5),
        "'at least one angular velocity between φ̇1 and φ̇4 must remain unknown' (line 901)",
    ),
    4: ((10, 6, 4), "φ̇1, φ̇2, φ̇3 and φ̇6 chosen (line 919)"),
}
#: Known sets shown one by one (0-based), with the thesis' word on each.
KNOWN_SETS = (
    (1, (0, 1, 2, 3), "singular (line 832)"),
    (1, (0, 1, 2, 4), "implied by 'other than φ̇4'"),
    (2, (0, 1, 2), "used for Figs 2.16–2.18"),
    (2, (0, 1, 4), "—"),
    (3, (0, 1, 2, 3, 4), "—"),
    (3, (0, 1, 2, 4, 5), "—"),
    (4, (0, 1, 2, 3), "—"),
    (4, (0, 1, 2, 5), "used for Figs 2.19–2.21"),
)
_KINDS = {"rolling": "rolling", "no side slip": "side", "roller": "roller"}


# -- the matrices --------------------------------------------------------------------------------


def _row_keys(model: ArticulatedModel) -> list[str]:
    """The constraint key of each row of A: ``"5 rolling"``, ``"5 side"``, ``"1 roller"``."""
    keys = []
    for label in model.mechanism.row_labels:
        wheel = label.split()[1]
        keys.append(f"{wheel} {_KINDS[label.rsplit(': ', 1)[1]]}")
    return keys


def _model_row(model: ArticulatedModel, A: np.ndarray, key: str) -> np.ndarray:
    """Row ``key`` of A as the thesis writes it: body-rate coefficients, then the φ̇_k factor."""
    k = _row_keys(model).index(key)
    wheel = int(key.split()[0])
    col = model.wheel_index[wheel - 1]
    others = np.delete(A[k, model.n_configuration :], wheel - 1)
    if np.any(others != 0):
        raise RuntimeError(f"model row {key!r} involves other wheels' rates")
    return np.append(A[k, : model.n_configuration], -A[k, col])


def _values(row: MatrixRow, v: Values) -> np.ndarray:
    return np.array([f(v) for _, f in row.entries] + [row.rhs[1](v)], dtype=float)


def _texts(row: MatrixRow) -> tuple[str, ...]:
    return (*(t for t, _ in row.entries), row.rhs[0])


def _matrix_values(robot: RobotSpec, scenario: int, angles=MATRIX_ANGLES) -> Values:
    psi, beta, theta = angles
    fixed = scenario in (2, 4)
    return Values.of(
        robot, thesis_trailer(scenario), psi=psi, beta=theta if fixed else beta, theta=theta
    )


def _configuration(model: ArticulatedModel, angles=MATRIX_ANGLES) -> np.ndarray:
    psi, beta, theta = angles
    if model.fixed:
        return model.configuration(psi=psi, theta=theta)
    return model.configuration(psi=psi, beta=beta, theta=theta)


@dataclass(frozen=True, slots=True, eq=False)
class PrintedRowCheck:
    """One printed row (or scalar equation) beside the model's row of the same constraint.

    Attributes
    ----------
    source : str
        Where it is printed.
    texts : tuple of str
        Its entries in symbols, then the factor of φ̇_k.
    values : ndarray
        The same, evaluated at :data:`MATRIX_ANGLES`.
    differ : tuple of int
        The entries that differ from the model's by more than :data:`SAME_ENTRY`.
    erratum : str
        What the errata say about it ("" when it is right).
    """

    source: str
    texts: tuple[str, ...]
    values: np.ndarray
    differ: tuple[int, ...]
    erratum: str


@dataclass(frozen=True, slots=True, eq=False)
class RowCheck:
    """One trailer constraint: the model's row (numbers and symbols) and the printed ones.

    Attributes
    ----------
    key : str
        ``"<wheel> rolling"``, ``"<wheel> side"`` or ``"<wheel> roller"``.
    row : int
        Its row of A, 1-based.
    source : str
        The model's equation, (T6)–(T8).
    texts : tuple of str
        The model's row in symbols.
    values : ndarray
        The model's row (``constraint_matrix``) as the thesis writes it.
    printed : tuple of PrintedRowCheck
    """

    key: str
    row: int
    source: str
    texts: tuple[str, ...]
    values: np.ndarray
    printed: tuple[PrintedRowCheck, ...]


@dataclass(frozen=True, slots=True, eq=False)
class ScenarioRows:
    """The trailer rows of one scenario, printed beside the model's.

    Attributes
    ----------
    scenario : int
    fixed : bool
        The rod–trailer joint is fixed (no β̇ column).
    rows : tuple of RowCheck
    symbolic_gap : float
        max |model's row in symbols − its numbers|.
    """

    scenario: int
    fixed: bool
    rows: tuple[RowCheck, ...]
    symbolic_gap: float


def _scenario_rows(scenario: int, model: ArticulatedModel, v: Values) -> ScenarioRows:
    A = model.constraint_matrix(_configuration(model))
    printed = PRINTED[scenario]
    keys = _row_keys(model)
    rows, symbolic_gap = [], 0.0
    for key in dict.fromkeys(r.constraint for r in printed.rows):
        got = _model_row(model, A, key)
        sym = MODEL_ROWS[scenario][key]
        symbolic_gap = max(symbolic_gap, float(np.max(np.abs(_values(sym, v) - got))))
        checks = []
        for pr in (r for r in printed.rows if r.constraint == key):
            vals = _values(pr, v)
            differ = [j for j in range(vals.size) if abs(vals[j] - got[j]) > SAME_ENTRY]
            if bool(differ) != bool(pr.erratum):
                raise RuntimeError(
                    f"scenario {scenario}, {pr.source}: the transcription and the errata "
                    f"disagree (entries {differ} differ, erratum {pr.erratum!r})"
                )
            checks.append(PrintedRowCheck(pr.source, _texts(pr), vals, tuple(differ), pr.erratum))
        rows.append(RowCheck(key, keys.index(key) + 1, sym.source, _texts(sym), got, tuple(checks)))
    return ScenarioRows(scenario, model.fixed, tuple(rows), symbolic_gap)


@dataclass(frozen=True, slots=True, eq=False)
class RobotRowCheck:
    """Robot row ``wheel`` (the same in all four printed matrices): model beside printed.

    Attributes
    ----------
    wheel : str
        1-based.
    model_texts, printed_texts : tuple of str
        (T5) and the printed row in symbols: ẋ_G, ẏ_G, ψ̇ coefficients and the φ̇_i factor.
    model_values, printed_values : ndarray, shape (4,)
        The same, evaluated.
    """

    wheel: str
    model_texts: tuple[str, ...]
    model_values: np.ndarray
    printed_texts: tuple[str, ...]
    printed_values: np.ndarray


def _robot_rows(model: ArticulatedModel, v: Values) -> tuple[tuple[RobotRowCheck, ...], float]:
    A = model.constraint_matrix(_configuration(model))
    rows, worst = [], 0.0
    for pr, sym in zip(PRINTED_ROBOT_ROWS, MODEL_ROBOT_ROWS, strict=True):
        got = _model_row(model, A, pr.constraint)
        if np.any(got[3:-1] != 0):
            raise RuntimeError(f"robot row {pr.constraint!r} involves the trailer's rates")
        got = np.append(got[:3], got[-1])
        vals = _values(pr, v)
        worst = max(
            worst,
            float(np.max(np.abs(vals - got))),
            float(np.max(np.abs(_values(sym, v) - got))),
        )
        rows.append(RobotRowCheck(pr.constraint.split()[0], _texts(sym), got, _texts(pr), vals))
    return tuple(rows), worst


# -- the determinant sweeps (T11) ------------------------------------------------------------------


def _printed_full(model: ArticulatedModel, scenario: int, v: Values) -> tuple[np.ndarray, list]:
    """The printed matrix as A(q) q̇ = 0 (wheel rates moved left), shape (..., m, n), and the
    model's row keys in the printed order."""
    rows = [*PRINTED_ROBOT_ROWS] + [
        r for r in PRINTED[scenario].rows if r.source.startswith("matrix")
    ]
    shape = np.shape(v.theta)
    A = np.zeros((*shape, len(rows), len(model.coordinates)))
    for i, r in enumerate(rows):
        for j, (_, f) in enumerate(r.entries):
            A[..., i, j] = f(v)
        wheel = int(r.constraint.split()[0])
        A[..., i, model.wheel_index[wheel - 1]] = -r.rhs[1](v)
    return A, [r.constraint for r in rows]


def _block_dets(model: ArticulatedModel, scenario: int, known, a: np.ndarray, robot: RobotSpec):
    """det A_U of the model and of the printed matrix along a sweep of the angle of SWEEPS."""
    theta0 = MATRIX_ANGLES[2]
    rel = SWEEPS[scenario][1]
    theta = np.full_like(a, theta0)
    if rel == "β − θ":
        psi, beta = theta + (MATRIX_ANGLES[0] - theta0), theta + a
    else:
        psi, beta = theta + a, theta
    v = Values.of(robot, model.trailer, psi=psi, beta=beta, theta=theta)
    printed, keys = _printed_full(model, scenario, v)
    q = np.zeros((a.size, len(model.coordinates)))
    q[:, 2], q[:, model.theta_index] = psi, theta
    if not model.fixed:
        q[:, model.beta_index] = beta
    order = [_row_keys(model).index(k) for k in keys]
    mine = model.constraint_matrix(q)[:, order, :]
    cols_k = {model.wheel_index[k] for k in known}
    cols_u = [j for j in range(len(model.coordinates)) if j not in cols_k]
    return np.linalg.det(mine[..., cols_u]), np.linalg.det(printed[..., cols_u])


def _zeros(f, a: np.ndarray, values: np.ndarray, reference: float) -> list[float] | None:
    """Zeros of f on the sweep [rad]: sign changes of the samples, refined by bisection.

    None if f vanishes identically (every sample below 1e-9 of ``reference``, the
    largest |f| of the model's determinant on the same sweep).
    """
    if float(np.max(np.abs(values))) <= 1e-9 * reference:
        return None
    found = []
    scale = float(np.max(np.abs(values)))
    for i in range(a.size - 1):
        lo, hi = values[i], values[i + 1]
        if abs(lo) <= 1e-13 * scale:
            found.append(float(a[i]))
        elif lo * hi < 0:
            found.append(float(brentq(f, a[i], a[i + 1], xtol=1e-14)))
    merged: list[float] = []
    for z in found:  # the sweep spans a full turn: −180° and 180° are one angle
        if not any(abs(math.remainder(z - m, 2 * math.pi)) <= 1e-9 for m in merged):
            merged.append(z)
    return merged


@dataclass(frozen=True, slots=True, eq=False)
class Sweep:
    """det A_U of one known set along the angle it depends on, model against printed, (T11).

    Attributes
    ----------
    scenario : int
    known : tuple of int
        0-based.
    angle : str
        ``"β − θ"`` or ``"ψ − θ"``.
    a : ndarray, shape (SWEEP_SAMPLES,)
        The swept angle over [−π, π] [rad].
    det_model, det_printed : ndarray, shape (SWEEP_SAMPLES,)
    scale : float
        max |det_model|.
    zeros_model, zeros_printed : list of float, or None
        Where each vanishes [rad]; None if identically zero.
    """

    scenario: int
    known: tuple[int, ...]
    angle: str
    a: np.ndarray
    det_model: np.ndarray
    det_printed: np.ndarray
    scale: float
    zeros_model: list[float] | None
    zeros_printed: list[float] | None


def _sweeps(models: dict[int, ArticulatedModel], robot: RobotSpec) -> dict[int, Sweep]:
    """The sweeps of :data:`SWEEPS`; their model zeros checked against ``known_set``."""
    a = np.linspace(-math.pi, math.pi, SWEEP_SAMPLES)
    out = {}
    for s, (known, rel) in SWEEPS.items():
        model = models[s]
        d_model, d_printed = _block_dets(model, s, known, a, robot)
        scale = float(np.max(np.abs(d_model)))

        def det(x, which, s=s, known=known):
            return _block_dets(models[s], s, known, np.array([x]), robot)[which][0]

        z_model = _zeros(lambda x: det(x, 0), a, d_model, scale)
        z_printed = _zeros(lambda x: det(x, 1), a, d_printed, scale)
        analysis = model.known_set(known)
        listed = analysis.singular_beta_theta if rel == "β − θ" else analysis.singular_psi_theta
        match = (
            z_model is not None
            and len(listed) == len(z_model)
            and all(
                abs(math.remainder(x - y, 2 * math.pi)) < 1e-9
                for x, y in zip(sorted(listed), sorted(z_model), strict=True)
            )
        )
        if not match:
            known_words = "{" + ", ".join(str(k + 1) for k in known) + "}"
            raise RuntimeError(
                f"scenario {s}, {known_words}: det A_U vanishes at {z_model}, the model's "
                f"analysis lists {listed}"
            )
        out[s] = Sweep(s, known, rel, a, d_model, d_printed, scale, z_model, z_printed)
    return out


# -- degrees of freedom and known sets ------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class DofSummary:
    """The model's counts for one scenario, and its known wheel sets.

    Attributes
    ----------
    scenario : int
    wheel_type, joint : str
        Of the trailer.
    n_coordinates, n_constraints, n_independent, dof : int
        n_q, the wheel constraints, the independent ones, n_q − rank A (T9).
    n_sets, always, some : int
        Known sets of ``dof`` wheels: how many, how many determine the motion everywhere,
        how many except where singular.
    never : tuple of tuple of int
        The sets that never determine it (0-based).
    """

    scenario: int
    wheel_type: str
    joint: str
    n_coordinates: int
    n_constraints: int
    n_independent: int
    dof: int
    n_sets: int
    always: int
    some: int
    never: tuple[tuple[int, ...], ...]


def _dof(s: int, model: ArticulatedModel) -> DofSummary:
    sets = model.solvable_known_sets()
    tr = model.trailer
    return DofSummary(
        scenario=s,
        wheel_type=tr.wheel_type,
        joint=tr.joint,
        n_coordinates=len(model.coordinates),
        n_constraints=len(model.mechanism.row_labels),
        n_independent=len(model.rows),
        dof=model.dof,
        n_sets=len(sets),
        always=sum(a.never_singular for a in sets),
        some=sum(a.solvable and not a.never_singular for a in sets),
        never=tuple(a.known for a in sets if not a.solvable),
    )


# -- everything together ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class TrailerMatricesResult:
    """The §2.6 constraint matrices, printed against the model's, and what follows from them.

    Attributes
    ----------
    models : dict of int to ArticulatedModel
        Scenario 1–4 on the robot, with
        :func:`~mecanum.studies.thesis.trailer_inputs.thesis_trailer`.
    robot_rows : tuple of RobotRowCheck
    robot_gap : float
        Largest difference of the printed and the symbolic robot rows from the model's.
    same_robot : float
        Largest difference of the model's robot rows between the scenarios.
    scenarios : dict of int to ScenarioRows
    tr2 : float
        Largest difference of the two no-side-slip rows of a conventional axle (TR2).
    solved, block : ndarray, shape (7, 7)
        Scenario 2's printed rearranged system (line 870) and the model's solved block.
    differ : ndarray, shape (k, 2)
        The (row, column) entries where they differ.
    det_printed, det_model : float
        Their determinants.
    dof : dict of int to DofSummary
    known_sets : tuple of (scenario, known, the thesis' word, the model's analysis)
        The sets of :data:`KNOWN_SETS`.
    sweeps : dict of int to Sweep
    """

    models: dict[int, ArticulatedModel]
    robot_rows: tuple[RobotRowCheck, ...]
    robot_gap: float
    same_robot: float
    scenarios: dict[int, ScenarioRows]
    tr2: float
    solved: np.ndarray
    block: np.ndarray
    differ: np.ndarray
    det_printed: float
    det_model: float
    dof: dict[int, DofSummary]
    known_sets: tuple[tuple[int, tuple[int, ...], str, str], ...]
    sweeps: dict[int, Sweep]


def trailer_matrices(robot: RobotSpec) -> TrailerMatricesResult:
    """The four scenarios' matrices of thesis §2.6 on ``robot``, printed against the model's.

    Raises
    ------
    RuntimeError
        If the transcription disagrees with the errata, a model row involves another
        wheel's rate, or a sweep's zeros disagree with the model's known-set analysis.
    """
    models = {s: ArticulatedModel.of(robot, thesis_trailer(s)) for s in (1, 2, 3, 4)}
    robot_rows, robot_gap = _robot_rows(models[1], _matrix_values(robot, 1))
    same_robot = max(
        float(
            np.max(
                np.abs(
                    models[s].constraint_matrix(_configuration(models[s]))[:4, :3]
                    - models[1].constraint_matrix(_configuration(models[1]))[:4, :3]
                )
            )
        )
        for s in (2, 3, 4)
    )
    scenarios = {
        s: _scenario_rows(s, model, _matrix_values(robot, s)) for s, model in models.items()
    }
    # TR2: the two no-side-slip rows of a conventional axle are one constraint.
    tr2 = 0.0
    for s in (1, 2):
        m = models[s]
        A = m.constraint_matrix(_configuration(m))
        keys = _row_keys(m)
        tr2 = max(tr2, float(np.max(np.abs(A[keys.index("5 side")] - A[keys.index("6 side")]))))
    # Scenario 2's rearranged 7 × 7 system (line 870) against the model's solved block.
    m2, v2 = models[2], _matrix_values(robot, 2)
    A2 = m2.constraint_matrix(_configuration(m2))
    keys2 = _row_keys(m2)
    order = [keys2.index(k) for k in ("1 roller", "2 roller", "3 roller", "4 roller")] + [
        keys2.index(k) for k in ("5 rolling", "6 rolling", "5 side")
    ]
    cols_u = [0, 1, 2, 3, *m2.wheel_index[3:]]
    block = A2[np.ix_(order, cols_u)]
    solved = np.array([[f(v2) for _, f in row] for row in PRINTED_SCENARIO_2_SOLVED])
    return TrailerMatricesResult(
        models=models,
        robot_rows=robot_rows,
        robot_gap=robot_gap,
        same_robot=same_robot,
        scenarios=scenarios,
        tr2=tr2,
        solved=solved,
        block=block,
        differ=np.argwhere(np.abs(solved - block) > SAME_ENTRY),
        det_printed=np.linalg.det(solved),
        det_model=np.linalg.det(block),
        dof={s: _dof(s, model) for s, model in models.items()},
        known_sets=tuple(
            (s, known, thesis, models[s].known_set(known).description)
            for s, known, thesis in KNOWN_SETS
        ),
        sweeps=_sweeps(models, robot),
    )
