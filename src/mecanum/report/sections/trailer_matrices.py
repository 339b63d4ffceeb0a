"""Demo section of thesis §2.6: the robot–trailer constraint matrices, printed and built.

The four scenarios' matrices as printed (transcribed in
:mod:`~mecanum.report.sections.trailer_rows`) beside the rows the model builds, evaluated
at one configuration with the differing entries marked (ERRATA TR1, TR4, TR6/TR7, TR9);
scenario 2's rearranged 7 × 7 system against the model's solved block; the degrees of
freedom and the solvable known wheel sets (TR2, TR3, TR5, TR8, TR10); and, in the figure,
where the thesis' known sets turn singular, model against printed. The comparisons are
computed in :mod:`mecanum.studies.thesis.trailer_matrices`; this module renders them.
"""

from __future__ import annotations

import math

import numpy as np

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
from mecanum.report.sections.trailer_rows import PRINTED, columns_of
from mecanum.studies.thesis.trailer_matrices import (
    KNOWN_SETS,
    MATRIX_ANGLES,
    SAME_ENTRY,
    SWEEP_SAMPLES,
    SWEEPS,
    THESIS_CLAIMS,
    ScenarioRows,
    TrailerMatricesResult,
    trailer_matrices,
)

__all__ = [
    "KNOWN_SETS",
    "MATRIX_ANGLES",
    "SAME_ENTRY",
    "SWEEPS",
    "SWEEP_SAMPLES",
    "THESIS_CLAIMS",
    "matrices_piece",
]

_KIND_WORDS = {"rolling": "rolling", "side": "no side slip", "roller": "roller"}


# -- the matrices --------------------------------------------------------------------------------


def _cell(text: str, value: float) -> str:
    value = float(value)
    if text == "0":
        return "0"
    return f"{text} = {_g(value, 5)}"


def _trailer_table(rows_of: ScenarioRows) -> tuple[ReportTable, dict]:
    """The printed trailer rows of one scenario beside the model's, differing cells marked."""
    scenario = rows_of.scenario
    printed = PRINTED[scenario]
    cols = columns_of(rows_of.fixed)
    header = ["constraint (row of A)", "source", *cols, "× φ̇_k on the right", "erratum"]
    rows: list[list[str]] = []
    marked: set[tuple[int, int]] = set()
    record: dict = {"rows": []}
    for check in rows_of.rows:
        wheel, kind = check.key.split()
        got = check.values
        rows.append(
            [
                f"wheel {wheel} {_KIND_WORDS[kind]} (row {check.row})",
                f"model {check.source}",
                *(_cell(t, x) for t, x in zip(check.texts, got, strict=True)),
                "",
            ]
        )
        entry = {"constraint": check.key, "model": got.tolist(), "printed": []}
        for pr in check.printed:
            vals, differ = pr.values, list(pr.differ)
            marked |= {(len(rows), 2 + j) for j in differ}
            rows.append(
                [
                    "",
                    f"printed: {pr.source}",
                    *(_cell(t, x) for t, x in zip(pr.texts, vals, strict=True)),
                    pr.erratum or "—",
                ]
            )
            names = [*cols, "rhs"]
            entry["printed"].append(
                {"source": pr.source, "values": vals.tolist(), "differ": [names[j] for j in differ]}
            )
        record["rows"].append(entry)
    record["symbolic_vs_model_max_diff"] = rows_of.symbolic_gap
    caption = (
        f"Scenario {scenario} ({printed.where}): the trailer rows at ψ = {MATRIX_ANGLES[0]:g}, "
        + ("" if rows_of.fixed else f"β = {MATRIX_ANGLES[1]:g}, ")
        + f"θ = {MATRIX_ANGLES[2]:g} rad — marked: printed entries that differ from the model's"
    )
    return ReportTable(header, rows, caption=caption, marked=marked), record


def _robot_table(res: TrailerMatricesResult) -> ReportTable:
    rows = []
    for check in res.robot_rows:
        wheel = check.wheel
        for who, texts, x in (
            ("model (T5)", check.model_texts, check.model_values),
            ("printed", check.printed_texts, check.printed_values),
        ):
            rows.append(
                [
                    f"wheel {wheel} (row {wheel})" if who.startswith("model") else "",
                    who,
                    *(_cell(t, y) for t, y in zip(texts, x, strict=True)),
                ]
            )
    return ReportTable(
        ["constraint", "source", "ẋ_G", "ẏ_G", "ψ̇", "× φ̇_i on the right"],
        rows,
        caption=f"Rows 1–4, the robot (the same in all four printed matrices; zero in the "
        f"trailer columns), at ψ = {MATRIX_ANGLES[0]:g} rad",
    )


def _zero_words(zeros: list[float] | None) -> str:
    if zeros is None:
        return "every angle (identically zero)"
    return ", ".join(_deg(z, 5) for z in zeros) if zeros else "no angle"


def _sweep_figure(res: TrailerMatricesResult):
    """det A_U of the model and of the printed matrix against the angle it depends on, (T11).

    Returns the figure, its CSV columns, a JSON record and one sentence per scenario.
    """
    a = res.sweeps[1].a
    fig = new_figure(figsize=(15.0, 4.4), layout=None)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.14, top=0.8, wspace=0.25)
    axes = fig.subplots(1, 4)
    cols: dict[str, np.ndarray] = {"angle_rad": a}
    words, record = [], {}
    for ax, (s, sweep) in zip(axes, res.sweeps.items(), strict=True):
        known, rel = sweep.known, sweep.angle
        d_model, d_printed, scale = sweep.det_model, sweep.det_printed, sweep.scale
        z_model, z_printed = sweep.zeros_model, sweep.zeros_printed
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
    res = trailer_matrices(robot)
    models = res.models
    tables, records = [_robot_table(res)], {}
    for s, rows_of in res.scenarios.items():
        table, rec = _trailer_table(rows_of)
        tables.append(table)
        records[f"scenario_{s}"] = rec
    gaps = [rows_of.symbolic_gap for rows_of in res.scenarios.values()]
    robot_gap, same_robot, tr2 = res.robot_gap, res.same_robot, res.tr2
    solved, block, differ = res.solved, res.block, res.differ
    solved_names = ["ẋ_G", "ẏ_G", "ψ̇", "θ̇", "φ̇4", "φ̇5", "φ̇6"]
    differ_words = "; ".join(
        f"row {i + 1}, {solved_names[j]}: printed {_g(solved[i, j], 4)}, model {_g(block[i, j], 4)}"
        for i, j in differ
    )
    det_printed, det_model = res.det_printed, res.det_model

    # Degrees of freedom and known sets.
    dof_rows, set_rows = [], []
    for s, d in res.dof.items():
        (nq, neq, dof), claim = THESIS_CLAIMS[s]
        dof_rows.append(
            [
                str(s),
                f"{d.wheel_type}, {d.joint}",
                f"{d.n_coordinates} ({nq})",
                f"{d.n_constraints}, {d.n_independent} independent ({neq})",
                str(d.dof),
                str(dof),
                f"{d.n_sets}: {d.always} always, {d.some} except where singular, "
                f"{len(d.never)} never"
                + (f" ({', '.join(_set(k) for k in d.never)})" if d.never else ""),
                claim,
                f"{max(d.dof - 3, 0)}",
            ]
        )
    for s, known, thesis, description in res.known_sets:
        set_rows.append([str(s), _set(known), thesis, description.split(": ", 1)[1]])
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
    fig, cols, sweeps, sweep_words = _sweep_figure(res)
    l, p = ROD_LENGTH, HALF_TRACK
    dofs = [d.dof for d in res.dof.values()]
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
        dof={f"scenario_{s}": d.dof for s, d in res.dof.items()},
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
