"""The trade-study workbook: Summary, Constraints, Design, Campbell, Response, the reduced model
beside the FE answer, Inputs (and Plots on request)."""

from __future__ import annotations

import io
from types import SimpleNamespace

from openpyxl import Workbook

from ...units import display
from .common import (
    AMBER_FILL,
    BOLD,
    NOTE_FONT,
    RED_FILL,
    TITLE,
    case_analysis,
    fit_columns,
    header,
    landscape,
    save,
    shown,
)
from .coupled import write_rigid_and_coupled_sheet
from .curves import (
    fe_campbell_diagram,
    write_fe_campbell,
    write_fe_response,
    write_reduced_campbell,
    write_reduced_response,
)
from .inputs import write_inputs
from .summary import fe_rows, reduced_rows, write_summary
from .tables import rotor_png, write_constraints, write_design

REDUCED_NOTES = [
    "How to read this: one column per case (layout x constraint set), grouped by constraint set so the layouts "
    "sit side by side. Green marks the better layout of each pair for that row (lower load, mass or stress; "
    "higher margin).",
    "Model: the reduced (thesis) 4-DoF model. 'layout' is the design in the layout file (the thesis design); "
    "'optimum' is IPOPT's design for that constraint set. A case whose status is not 'optimal' has no optimum.",
    "Loads are signed (positive in the direction of the unbalance; eqs. 128-135, corrected convention). "
    "Static = m eps w^2 (transient overshoot), dynamic = m (eps + r0) w^2 (self-centred, steady).",
    "Sheets: Constraints (value, limit, margin, multiplier), Design (bounds), Campbell and Response (curves and "
    "charts at the optimum), Inputs (every input, SHA-256 of each file, solver options, tool version).",
]


def _fe_notes(study):
    meshes = sorted({" + ".join(f"{s.elements} {s.name}" for s in a.rotor.segments) for a in study.architectures})
    return [
        "How to read this: one column per case (layout x constraint set), grouped by constraint set so the layouts "
        "sit side by side. Green marks the better layout of each pair for that row (lower load, mass or stress).",
        f"Model: the FE rotor ({study.architectures[0].rotor.theory} shaft elements with their own mass; mesh "
        f"{'; '.join(meshes)}). Every optimum is re-checked before it is called optimal: every limit by dense numpy "
        "solves, each tracked mode against a dense eigen-solve, and all of it again on a mesh twice as fine "
        "(group 'Verification').",
        "Loads are the damped steady response at the FBO speed: bearing forces |k + i w c| |x|, mount peak = "
        "|static (weight, thrust)| + |rotating| over a revolution. The thesis's quasi-static 'static' case is not "
        "an FE response and is not shown.",
        "The reduced (thesis) model's answer to each case sits in its own group, with its design re-checked on the "
        "FE rotor (sheet 'Reduced vs FE'). Sheets: Constraints, Design, Campbell, Response, Inputs.",
        ("Amber: a value that comes from a resonance (a critical in the windmill band, a transient peak while "
         "crossing a critical); its comment and the group 'Flags' say which critical, at what speed and damping."),
    ]


def _bands(study):
    by_name = {c.name: c for c in study.constraint_sets}
    out = {}
    for case in study.cases:
        cons = by_name.get(case.constraint_set)
        band = cons.critical_speed.get("windmill_band_rad_s") if cons is not None else None
        out[id(case)] = tuple(band) if band else None
    return out


def _write_reduced_vs_fe(wb, study):
    ws = wb.create_sheet("Reduced vs FE")
    landscape(ws, "4:4")
    ws["A1"] = "The reduced model's optimum re-checked on the FE rotor"
    ws["A1"].font = TITLE
    ws["A2"] = ("For each case: the design the reduced (thesis) model calls optimal, evaluated by the FE rotor against "
                "the same limits. 'reduced claims' is the reduced model's own value of that constraint where it has "
                "one. Red: the FE rotor says the limit is missed.")
    ws["A2"].font = NOTE_FONT
    cols = ["layout", "constraint set", "constraint", "unit", "limit", "reduced claims", "FE value", "FE margin %"]
    header(ws, 4, cols)
    r = 5
    for key, check in study.rechecks.items():
        reduced = study.reduced[key]
        claims = {c.name: c for c in reduced.constraints}
        for c in check["rows"]:
            if not c.physical:
                continue
            value, unit = shown(c.value, c.unit)
            claim = claims.get(c.name)
            row = [key[0], key[1], c.name, unit, shown(c.limit, c.unit)[0],
                   shown(claim.value, claim.unit)[0] if claim is not None else None, value, c.margin_percent]
            for j, v in enumerate(row):
                cell = ws.cell(row=r, column=1 + j, value=v)
                if isinstance(v, float):
                    cell.number_format = "#,##0.000"
            if c.margin_percent < -1e-4:
                for j in range(len(row)):
                    ws.cell(row=r, column=1 + j).fill = RED_FILL
            elif claim is not None and claim.active:
                ws.cell(row=r, column=6).fill = AMBER_FILL
            r += 1
        obj = check["objective_on_fe"]
        ws.cell(row=r, column=1, value=key[0])
        ws.cell(row=r, column=2, value=key[1])
        ws.cell(row=r, column=3, value=f"objective {reduced.objective_name}").font = BOLD
        ws.cell(row=r, column=4, value=display(1.0, reduced.objective_unit)[1])
        ws.cell(row=r, column=6, value=shown(reduced.objective_value, reduced.objective_unit)[0])
        ws.cell(row=r, column=7, value=shown(obj, reduced.objective_unit)[0])
        r += 2
    ws.freeze_panes = "D5"
    fit_columns(ws, {"A": 13, "B": 17, "C": 40, "D": 8, "E": 12, "F": 15, "G": 12, "H": 12})
    return ws


def case_figures(architecture, constraints, case) -> dict:
    """What the trade workbook draws and solves for one case, apart from the others: its rotor
    drawing (a PNG) and, on the FE rotor, its Campbell diagram. ``sizer trade`` has the process
    that sized the case make them (``trade_study(case_extras=case_figures)``), in parallel with the
    other cases' sizings; the workbook takes them from ``study.extras``."""
    return {"rotor_png": rotor_png(architecture, case),
            "campbell": fe_campbell_diagram(case) if case.model == "fe" else None}


def _made(study, what) -> dict:
    """id(case) -> the ``what`` of :func:`case_figures` the study's processes made for it."""
    extras = getattr(study, "extras", None) or {}
    made = {id(c): (extras.get((c.architecture, c.constraint_set)) or {}).get(what) for c in study.cases}
    return {k: v for k, v in made.items() if v is not None}


def _write_sheets(wb, study, title, single=False, embed_plots=False):
    """The sheets of a study (``study.cases``, ``.architectures``, ``.constraint_sets``, ``.model``,
    ``.reduced``, ``.rechecks``, ``.provenance``, and ``.extras`` if it has them: the
    :func:`case_figures` of its cases); one case (``single``) is a sizing's workbook."""
    if study.model == "reduced":
        notes = REDUCED_NOTES if not single else [SINGLE_NOTE] + REDUCED_NOTES[1:]
        write_summary(wb, study, reduced_rows(study.cases), notes, title)
    else:
        notes = _fe_notes(study) if not single else [SINGLE_NOTE] + _fe_notes(study)[1:]
        write_summary(wb, study, fe_rows(study.cases, study.reduced, study.rechecks), notes, title)
    write_constraints(wb, study.cases)
    write_design(wb, study.cases, study.architectures, _made(study, "rotor_png"))
    bands = _bands(study)
    if study.model == "reduced":
        write_reduced_campbell(wb, study.cases, bands=bands)
        write_reduced_response(wb, study.cases, bands=bands)
    else:
        write_fe_campbell(wb, study.cases, bands, diagrams=_made(study, "campbell"))
        write_fe_response(wb, study.cases, bands)
        if study.rechecks:
            _write_reduced_vs_fe(wb, study)
    write_inputs(wb, study.architectures, study.constraint_sets, study.provenance)
    if embed_plots:
        _embed_plots(wb, study.cases)


def write_trade_workbook(study, path, embed_plots=False, rigid_and_coupled=None) -> str:
    """Write the trade-study workbook atomically; returns the path. ``rigid_and_coupled``: the layouts
    with a [structure] sized both ways (:func:`sizer.analysis.coupled_check.rigid_and_coupled`), their
    sheet (:mod:`.coupled`)."""
    wb = Workbook()
    _write_sheets(wb, study, "fbo-sizer trade study: fan blade-off sizing of "
                  + " vs ".join(a.name for a in study.architectures), embed_plots=embed_plots)
    write_rigid_and_coupled_sheet(wb, rigid_and_coupled or [])
    return save(wb, path)


SINGLE_NOTE = ("How to read this: one sizing, the layout under one constraint set: the layout design (the design in "
               "the layout file) against IPOPT's optimum, row by row, in the unit of the unit column.")


def write_sizing_workbook(result, path, architecture, constraints, provenance) -> str:
    """The workbook of one ``sizer size``: the trade study's sheets on its one case (Summary,
    Constraints, Design with the rotor drawn, Campbell, Response, Inputs), written atomically."""
    study = SimpleNamespace(cases=[result], architectures=[architecture], constraint_sets=[constraints],
                            model=result.model, reduced={}, rechecks={}, provenance=provenance)
    wb = Workbook()
    _write_sheets(wb, study, f"fbo-sizer sizing: {architecture.name} under '{constraints.name}' "
                  f"({result.status})", single=True)
    return save(wb, path)


def _embed_plots(wb, cases):
    """A 'Plots' sheet with the matplotlib Campbell and response figures of each case."""
    # matplotlib (and the figures, which load it) only for --embed-plots: a workbook without them does not
    import matplotlib.pyplot as plt
    from openpyxl.drawing.image import Image

    from ..figures import campbell_figure, response_figure

    ws = wb.create_sheet("Plots")
    ws["A1"] = "matplotlib figures per case (the same curves as the Campbell and Response sheets)"
    ws["A1"].font = BOLD
    row = 3
    for case in cases:
        a = case_analysis(case)
        for j, fig in enumerate((campbell_figure(a.campbell()), response_figure(a.unbalance_response()))):
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=70)
            plt.close(fig)
            buf.seek(0)
            ws.add_image(Image(buf), f"{'A' if j == 0 else 'P'}{row}")
        ws.cell(row=row - 1, column=1, value=f"{case.architecture} | {case.constraint_set}").font = BOLD
        row += 32
