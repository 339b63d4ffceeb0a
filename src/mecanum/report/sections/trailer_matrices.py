"""Demo section of thesis §2.6: the robot–trailer constraint matrices, printed and built.

The four scenarios' matrices as printed (transcribed in
:mod:`~mecanum.report.sections.trailer_rows`) beside the rows the model builds, evaluated
at one configuration with the differing entries marked (ERRATA TR1, TR4, TR6/TR7, TR9);
scenario 2's rearranged 7 × 7 system against the model's solved block; the degrees of
freedom and the solvable known wheel sets (TR2, TR3, TR5, TR8, TR10); and, in the figure,
where the thesis' known sets turn singular, model against printed.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from mecanum.articulated import ArticulatedModel
from mecanum.geometry import RobotSpec
from mecanum.io.trailer_file import trailer_to_dict
from mecanum.plotting import figure_png, new_figure
from mecanum.report.html import ReportTable
from mecanum.report.sections.piece import Piece, _deg, _e, _g, _set
from mecanum.report.sections.trailer_inputs import (
    HALF_TRACK,
    ROD_LENGTH,
    TRAILER_ROLLERS_DEG,
    TRAILER_WHEEL_RADIUS,
    thesis_trailer,
    trailer_sidecar,
)
from mecanum.report.sections.trailer_rows import (
    MODEL_ROBOT_ROWS,
    MODEL_ROWS,
    PRINTED,
    PRINTED_ROBOT_ROWS,
    PRINTED_SCENARIO_2_SOLVED,
    MatrixRow,
    Values,
    columns_of,
)

__all__ = ["MATRIX_ANGLES", "matrices_piece"]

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
_KIND_WORDS = {"rolling": "rolling", "side": "no side slip", "roller": "roller"}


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


def _cell(text: str, value: float) -> str:
    value = float(value)
    if text == "0":
        return "0"
    return f"{text} = {_g(value, 5)}"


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


def _trailer_table(scenario: int, model: ArticulatedModel, v: Values) -> tuple[ReportTable, dict]:
    """The printed trailer rows of one scenario beside the model's, differing cells marked."""
    A = model.constraint_matrix(_configuration(model))
    printed = PRINTED[scenario]
    cols = columns_of(model.fixed)
    header = ["constraint (row of A)", "source", *cols, "× φ̇_k on the right", "erratum"]
    rows: list[list[str]] = []
    marked: set[tuple[int, int]] = set()
    record: dict = {"rows": []}
    symbolic_gap = 0.0
    keys = _row_keys(model)
    for key in dict.fromkeys(r.constraint for r in printed.rows):
        wheel, kind = key.split()
        got = _model_row(model, A, key)
        sym = MODEL_ROWS[scenario][key]
        symbolic_gap = max(symbolic_gap, float(np.max(np.abs(_values(sym, v) - got))))
        texts = [t for t, _ in sym.entries] + [sym.rhs[0]]
        rows.append(
            [
                f"wheel {wheel} {_KIND_WORDS[kind]} (row {keys.index(key) + 1})",
                f"model {sym.source}",
                *(_cell(t, x) for t, x in zip(texts, got, strict=True)),
                "",
            ]
        )
        entry = {"constraint": key, "model": got.tolist(), "printed": []}
        for pr in (r for r in printed.rows if r.constraint == key):
            vals = _values(pr, v)
            differ = [j for j in range(vals.size) if abs(vals[j] - got[j]) > SAME_ENTRY]
            if bool(differ) != bool(pr.erratum):
                raise RuntimeError(
                    f"scenario {scenario}, {pr.source}: the transcription and the errata "
                    f"disagree (entries {differ} differ, erratum {pr.erratum!r})"
                )
            marked |= {(len(rows), 2 + j) for j in differ}
            ptexts = [t for t, _ in pr.entries] + [pr.rhs[0]]
            rows.append(
                [
                    "",
                    f"printed: {pr.source}",
                    *(_cell(t, x) for t, x in zip(ptexts, vals, strict=True)),
                    pr.erratum or "—",
                ]
            )
            names = [*cols, "rhs"]
            entry["printed"].append(
                {"source": pr.source, "values": vals.tolist(), "differ": [names[j] for j in differ]}
            )
        record["rows"].append(entry)
    record["symbolic_vs_model_max_diff"] = symbolic_gap
    caption = (
        f"Scenario {scenario} ({printed.where}): the trailer rows at ψ = {MATRIX_ANGLES[0]:g}, "
        + ("" if model.fixed else f"β = {MATRIX_ANGLES[1]:g}, ")
        + f"θ = {MATRIX_ANGLES[2]:g} rad — marked: printed entries that differ from the model's"
    )
    return ReportTable(header, rows, caption=caption, marked=marked), record


def _robot_table(model: ArticulatedModel, v: Values) -> tuple[ReportTable, float]:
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
        wheel = pr.constraint.split()[0]
        for who, row, x in (("model (T5)", sym, got), ("printed", pr, vals)):
            texts = [t for t, _ in row.entries] + [row.rhs[0]]
            rows.append(
                [
                    f"wheel {wheel} (row {wheel})" if who.startswith("model") else "",
                    who,
                    *(_cell(t, y) for t, y in zip(texts, x, strict=True)),
                ]
            )
    table = ReportTable(
        ["constraint", "source", "ẋ_G", "ẏ_G", "ψ̇", "× φ̇_i on the right"],
        rows,
        caption=f"Rows 1–4, the robot (the same in all four printed matrices; zero in the "
        f"trailer columns), at ψ = {MATRIX_ANGLES[0]:g} rad",
    )
    return table, worst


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


def _zero_words(zeros: list[float] | None) -> str:
    if zeros is None:
        return "every angle (identically zero)"
    return ", ".join(_deg(z, 5) for z in zeros) if zeros else "no angle"


def _sweep_figure(models: dict[int, ArticulatedModel], robot: RobotSpec):
    """det A_U of the model and of the printed matrix against the angle it depends on, (T11).

    Returns the figure, its CSV columns, a JSON record and one sentence per scenario.
    """
    a = np.linspace(-math.pi, math.pi, SWEEP_SAMPLES)
    fig = new_figure(figsize=(15.0, 4.4), layout=None)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.14, top=0.8, wspace=0.25)
    axes = fig.subplots(1, 4)
    cols: dict[str, np.ndarray] = {"angle_rad": a}
    words, record = [], {}
    for ax, (s, (known, rel)) in zip(axes, SWEEPS.items(), strict=True):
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
            raise RuntimeError(
                f"scenario {s}, {_set(known)}: det A_U vanishes at {z_model}, the model's "
                f"analysis lists {listed}"
            )
        deg = np.degrees(a)
        ax.plot(deg, d_model / scale, color="tab:blue", lw=2.0, label="model")
        ax.plot(
            deg,
            d_printed / scale,
            color="tab:red",
            lw=1.6,
            ls="--",
            label="as printed" + (" (≡ 0)" if z_printed is None else ""),
        )
        for zs, color, mk in ((z_model, "tab:blue", "o"), (z_printed, "tab:red", "x")):
            shown = [z + k * 2 * math.pi for z in zs or () for k in (-1, 0, 1)]
            shown = np.degrees([z for z in shown if abs(z) <= math.pi + 1e-9])
            ax.plot(shown, np.zeros(shown.size), mk, color=color, ms=8, mew=1.8)
        ax.axhline(0.0, color="0.5", lw=0.8)
        note = []
        if not z_model:
            note.append("model: never singular")
        if z_printed is None:
            note.append("printed: singular everywhere")
        if note:
            ax.text(
                0.5,
                0.36,
                "\n".join(note),
                transform=ax.transAxes,
                ha="center",
                fontsize="small",
                bbox={"facecolor": "white", "edgecolor": "0.7"},
            )
        ax.set_xticks(np.arange(-180, 181, 90))
        ax.set_xlim(-180, 180)
        ax.set_xlabel(f"{rel} [°]")
        ax.set_title(f"scenario {s}, known {_set(known)}", fontsize="medium")
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.set_ylim(-1.2, 1.75)  # every curve is within ±1: room for the legend
        ax.legend(loc="upper center", fontsize="small", ncol=2)
        cols[f"s{s}_det_model_normalised"] = d_model / scale
        cols[f"s{s}_det_printed_normalised"] = d_printed / scale
        record[f"scenario_{s}"] = {
            "known_wheels": [k + 1 for k in known],
            "angle": rel,
            "zeros_model_rad": z_model,
            "zeros_printed_rad": "identically zero" if z_printed is None else z_printed,
            "max_abs_det_model": scale,
        }
        words.append(
            f"scenario {s}, {_set(known)}: det A_U vanishes at {rel} = {_zero_words(z_model)} "
            f"(the model, as its known_set analysis says) and at {_zero_words(z_printed)} "
            "(printed)"
        )
    axes[0].set_ylabel("det A_U / max |det A_U (model)| [1]")
    fig.suptitle(
        "Where the known wheel sets stop determining the motion: the solved block's "
        "determinant (T10), model against the printed matrices"
    )
    return fig, cols, record, words


def matrices_piece(robot: RobotSpec, dpi: int) -> Piece:
    models = {s: ArticulatedModel.of(robot, thesis_trailer(s)) for s in (1, 2, 3, 4)}
    tables, records, gaps = [], {}, []
    robot_table, robot_gap = _robot_table(models[1], _matrix_values(robot, 1))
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
    tables.append(robot_table)
    for s, model in models.items():
        table, rec = _trailer_table(s, model, _matrix_values(robot, s))
        tables.append(table)
        records[f"scenario_{s}"] = rec
        gaps.append(rec["symbolic_vs_model_max_diff"])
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
    differ = np.argwhere(np.abs(solved - block) > SAME_ENTRY)
    solved_names = ["ẋ_G", "ẏ_G", "ψ̇", "θ̇", "φ̇4", "φ̇5", "φ̇6"]
    differ_words = "; ".join(
        f"row {i + 1}, {solved_names[j]}: printed {_g(solved[i, j], 4)}, model {_g(block[i, j], 4)}"
        for i, j in differ
    )
    det_printed, det_model = np.linalg.det(solved), np.linalg.det(block)

    # Degrees of freedom and known sets.
    dof_rows, set_rows = [], []
    for s, model in models.items():
        sets = model.solvable_known_sets()
        always = sum(a.never_singular for a in sets)
        some = sum(a.solvable and not a.never_singular for a in sets)
        never = [a for a in sets if not a.solvable]
        (nq, neq, dof), claim = THESIS_CLAIMS[s]
        tr = model.trailer
        dof_rows.append(
            [
                str(s),
                f"{tr.wheel_type}, {tr.joint}",
                f"{len(model.coordinates)} ({nq})",
                f"{len(model.mechanism.row_labels)}, {len(model.rows)} independent ({neq})",
                str(model.dof),
                str(dof),
                f"{len(sets)}: {always} always, {some} except where singular, "
                f"{len(never)} never"
                + (f" ({', '.join(_set(a.known) for a in never)})" if never else ""),
                claim,
                f"{max(model.dof - 3, 0)}",
            ]
        )
    for s, known, thesis in KNOWN_SETS:
        a = models[s].known_set(known)
        set_rows.append([str(s), _set(known), thesis, a.description.split(": ", 1)[1]])
    dof_table = ReportTable(
        [
            "scenario",
            "trailer wheels, rod–trailer joint",
            "coordinates n_q (thesis)",
            "wheel constraints (thesis)",
            "DOF (model)",
            "DOF (thesis)",
            "known sets of DOF wheels (model)",
            "the thesis on which rates to give",
            "trailer wheel rates needed",
        ],
        dof_rows,
        caption="Degrees of freedom = n_q − rank A (T9), and the known wheel sets that "
        "determine the motion (ArticulatedModel.solvable_known_sets)",
    )
    sets_table = ReportTable(
        ["scenario", "known wheels", "thesis", "model (ArticulatedModel.known_set)"],
        set_rows,
        caption="The thesis' known sets, and others, as the model analyses them",
    )
    tables += [dof_table, sets_table]

    # Where the known sets of the thesis turn singular: det A_U along the relevant angle.
    fig, cols, sweeps, sweep_words = _sweep_figure(models, robot)
    l, p = ROD_LENGTH, HALF_TRACK
    dofs = [m.dof for m in models.values()]
    paragraphs = [
        "Thesis §2.6 couples the robot to a two-wheel trailer by a rod from G to the trailer "
        "centre T and studies four scenarios: conventional (1, 2) or Mecanum (3, 4) trailer "
        "wheels, the rod–trailer joint free (1, 3) or fixed with the rod perpendicular to the "
        "axle, β = θ (2, 4). It prints each scenario's constraint matrix, counts the degrees "
        "of freedom and says which wheel rates may be given. It gives no simulation inputs "
        f"(ERRATA TR11); ours: rod l = {l:g} m, half track p = {p:g} m, trailer wheel radius "
        f"R_t = {TRAILER_WHEEL_RADIUS:g} m (the TU Ilmenau wheel of Fig 3.1 is Ø129 mm), "
        f"trailer rollers ({TRAILER_ROLLERS_DEG[0]:g}°, {TRAILER_ROLLERS_DEG[1]:g}°) for the "
        "Mecanum trailer, the `thesis` robot preset, the hitch at G and the joint at T "
        "(thesis_trailer(1..4)). β is the direction of the rod from T to G, θ the trailer "
        "heading, wheel 5 the trailer's left wheel (docs/theory/trailers.md).",
        "The model types in none of the printed matrices: ArticulatedModel composes the "
        "velocity of every wheel centre body by body and applies the wheel laws (T3), (T4). "
        f"Below, its rows are evaluated at ψ = {MATRIX_ANGLES[0]:g}, β = {MATRIX_ANGLES[1]:g}, "
        f"θ = {MATRIX_ANGLES[2]:g} rad (β = θ for a fixed joint) beside the printed rows "
        "(transcribed with their symbols as data, mecanum.report.sections.trailer_rows), "
        "each cell as 'symbols = value'; marked cells are printed entries that differ from the "
        f"model's by more than {SAME_ENTRY:g}. The model's rows in symbols, (T5)–(T8), "
        f"reproduce its numbers to {_e(max([*gaps, robot_gap]))}; the robot's rows 1–4 are "
        f"printed right in all four matrices (largest difference {_e(robot_gap)}; the model's "
        f"rows 1–4 are the same in every scenario to {_e(same_robot)}).",
        "What differs: scenario 1's matrix is right, but its scalar equation of wheel 5 has "
        "−β̇ l sin(β − θ) (TR1). Scenario 2's no-side-slip row has +l where its own scalar "
        "equation and scenario 1 at β = θ give −l (TR4); the rearranged 7 × 7 system for "
        f"{{1, 2, 3}} (line 870) equals the model's solved block A_U except in "
        f"{len(differ)} entr{'y' if len(differ) == 1 else 'ies'} ({differ_words}), so its "
        f"determinant changes sign ({_g(det_printed, 4)} against {_g(det_model, 4)}). "
        "Scenario 3's θ̇ entries are scenario 4's, row 6 has δ5 for δ6 and the right side R "
        "for R_t (TR6, TR7). Scenario 4's rows are right (TR9) — only its scalar equations "
        "write ẋ_O for ẋ_G and R for R_t. The two no-side-slip rows of a conventional axle "
        f"are one constraint (the two rows agree to {_e(tr2)}), so the model solves with one "
        "(TR2).",
        "Degrees of freedom: the model's rank gives "
        + ", ".join(f"{d}" for d in dofs)
        + " for scenarios 1–4, the thesis' counts. Since the robot's four rates obey "
        "φ̇1 + φ̇2 = φ̇3 + φ̇4, at most three known rates can be robot wheels: scenarios 1, 3 "
        "and 4 need "
        + ", ".join(str(max(d - 3, 0)) for d in (dofs[0], dofs[2], dofs[3]))
        + " trailer wheel rates, and the thesis' conclusion that 'only three angular "
        "velocities corresponding to the robot kinematics are to be specified' (line 1186) "
        "holds for scenario 2 alone (TR10). Scenario 3 can only be driven by three robot "
        "wheels and both trailer wheels, and with mirrored rollers that set is singular at "
        "β = θ, straight towing itself (TR8).",
        "The figure sweeps the one angle each block depends on (T11) — the others at the "
        "values above: " + "; ".join(sweep_words) + ". The printed +l moves scenario 2's "
        "singular headings of {1, 2, 5} to the mirror images. The printed scenario-3 rows make "
        "{1, 2, 3, 5, 6} singular in every configuration: with mirrored rollers, δ6 = −δ5, "
        "their rows 5 and 6 have the same β̇ entry, l cos(β − θ − δ5), and the same θ̇ entry, "
        "l cos δ5 − p sin δ5 = l cos δ6 + p sin δ6, so the printed system could never be "
        "solved for the trailer. Scenarios 1 and 4 print the model's determinant.",
    ]
    sidecar = trailer_sidecar(
        robot,
        thesis_trailer(1),
        "§2.6 constraint matrices, printed and corrected",
        {
            "angles_rad": dict(zip(("psi", "beta", "theta"), MATRIX_ANGLES, strict=True)),
            "trailers": {f"scenario_{s}": trailer_to_dict(thesis_trailer(s)) for s in models},
        },
        matrices=records,
        scenario_2_solved_block={
            "printed": solved.tolist(),
            "model": block.tolist(),
            "columns": solved_names,
        },
        sweeps=sweeps,
        columns_note="angle_rad: the swept angle of each scenario (beta - theta for 1 and 3, "
        "psi - theta for 2 and 4, the other angles at angles_rad); s<k>_det_*: det A_U of the "
        "known set of sweeps, divided by the largest |det| of the model's",
        dof={f"scenario_{s}": m.dof for s, m in models.items()},
    )
    return Piece(
        key="trailer_matrices",
        title="Robot–trailer constraint matrices (§2.6) — printed beside the model's, degrees "
        "of freedom, known wheel rates",
        paragraphs=paragraphs,
        png=figure_png(fig, dpi=dpi),
        caption="det A_U of the solved block for the known sets of the thesis' figures and a "
        "mixed set, against the angle it depends on: the model (solid, zeros ○) and the "
        "printed matrices (dashed, zeros ×), on one scale per panel.",
        csv_columns=cols,
        sidecar=sidecar,
        tables=tables,
    )
