"""The Constraints and Design sheets: every limit and every design variable of every case."""

from __future__ import annotations

import io

from openpyxl.drawing.image import Image
from openpyxl.formatting.rule import FormulaRule
from openpyxl.utils import get_column_letter
from openpyxl.worksheet.pagebreak import Break

from ...units import display_ratio
from ..labels import label as quantity_label
from .common import (
    AMBER_FILL,
    BOLD,
    NOTE_FONT,
    RED_FILL,
    TITLE,
    design_display,
    design_names,
    fit_columns,
    header,
    landscape,
    shown,
)


def constraint_table(ws, start_row, cases, label_cols):
    cols = label_cols + ["constraint", "load case", "value", "lower", "upper", "unit", "margin %", "active",
                         "d objective / d limit", "multiplier unit", "limit key", "meaning"]
    header(ws, start_row, cols)
    r = start_row + 1
    first = r
    for labels, case in cases:
        for c in case.constraints:
            value, unit = shown(c.value, c.unit)
            lower = shown(c.lower, c.unit)[0] if c.lower is not None else None
            upper = shown(c.upper, c.unit)[0] if c.upper is not None else None
            mult, mult_unit = display_ratio(c.multiplier, case.objective_unit, c.unit)
            row = list(labels) + [c.name, c.load_case or "", value, lower, upper, unit, c.margin_percent,
                                  "yes" if c.active else "no", mult if case.optimal else None, mult_unit,
                                  c.limit_key, c.description]
            for j, v in enumerate(row):
                cell = ws.cell(row=r, column=1 + j, value=v)
                if isinstance(v, float):
                    cell.number_format = "0.000E+00" if (v != 0 and (abs(v) >= 1e5 or abs(v) < 1e-2)) else "#,##0.000"
            r += 1
    last = r - 1
    ncol = len(cols)
    if last >= first:
        span = f"A{first}:{get_column_letter(ncol)}{last}"
        mcol = get_column_letter(len(label_cols) + 7)
        acol = get_column_letter(len(label_cols) + 8)
        ws.conditional_formatting.add(span, FormulaRule(formula=[f"${mcol}{first}<-0.0001"], fill=RED_FILL,
                                                        stopIfTrue=True))
        ws.conditional_formatting.add(span, FormulaRule(formula=[f'${acol}{first}="yes"'], fill=AMBER_FILL))
    return r


def write_constraints(wb, cases, title="Constraints"):
    ws = wb.create_sheet(title)
    landscape(ws, "4:4")
    ws["A1"] = "Constraints at the optimum (at the least-violation design for infeasible cases)"
    ws["A1"].font = TITLE
    ws["A2"] = ("Red: violated (margin < 0). Amber: active (at its limit). d objective / d limit: how much the "
                "optimum objective changes per unit the limit moves (IPOPT multiplier; 0 when inactive).")
    ws["A2"].font = NOTE_FONT
    constraint_table(ws, 4, [((c.architecture, c.constraint_set, c.status), c) for c in cases],
                      ["layout", "constraint set", "status"])
    ws.freeze_panes = "D5"
    fit_columns(ws, {"A": 12, "B": 16, "C": 11, "D": 38, "E": 10, "F": 13, "G": 12, "H": 12, "I": 7,
                      "J": 10, "K": 8, "L": 16, "M": 12, "N": 36, "O": 44})
    return ws


def write_design(wb, cases, architectures=(), drawings=None):
    """Every design variable with its bounds, layout value and optimum; below, each case's rotor
    drawn to scale, the layout above the optimum, one drawing per printed page (``drawings``:
    id(case) -> its :func:`rotor_png`, where already drawn)."""
    ws = wb.create_sheet("Design")
    landscape(ws, "3:3")
    ws["A1"] = "Design variables: bounds, layout (thesis) design and optimum"
    ws["A1"].font = TITLE
    cols = ["layout", "constraint set", "variable", "key", "unit", "lower", "upper", "bound source", "frozen",
            "layout design", "optimum", "change %", "at bound"]
    header(ws, 3, cols)
    r = 4
    for case in cases:
        for v in design_names(case):
            unit, f = design_display(v)
            b = case.bounds.get(v)
            base = case.baseline_design[v] * f
            optv = case.design[v] * f if case.design else None
            at = ""
            if b and optv is not None and not b.frozen:
                if abs(case.design[v] - b.lower) <= 1e-6 * abs(b.lower):
                    at = "lower"
                elif abs(case.design[v] - b.upper) <= 1e-6 * abs(b.upper):
                    at = "upper"
            row = [case.architecture, case.constraint_set, quantity_label(v), v, unit, b.lower * f if b else None,
                   b.upper * f if b else None, b.source if b else "derived", ("yes" if b.frozen else "no") if b else "",
                   base, optv, 100.0 * (optv - base) / base if optv is not None and base else None, at]
            for j, val in enumerate(row):
                cell = ws.cell(row=r, column=1 + j, value=val)
                if isinstance(val, float):
                    cell.number_format = "0.0" if j == 11 else "#,##0.000"
            r += 1
    ws.freeze_panes = "D4"
    widths = {"A": 12, "B": 16, "C": 24, "D": 31, "E": 7, "F": 11, "G": 11, "H": 16, "I": 8, "J": 14, "K": 12,
              "L": 10, "M": 9}
    fit_columns(ws, widths)
    by_name = {a.name: a for a in architectures}
    drawn = [c for c in cases if c.architecture in by_name]
    if drawn:
        # as wide as the table (a column of w characters is about 7 w + 5 pixels)
        _rotor_drawings(ws, r + 1, drawn, by_name, sum(7 * w + 5 for w in widths.values()), drawings or {})
    return ws


def rotor_png(architecture, case) -> bytes:
    """The case's rotor drawing (:func:`sizer.reports.rotor_drawing.plot_rotor`: the layout design
    above the optimum) as the Design sheet shows it, a PNG."""
    # matplotlib on call: the other sheets and workbooks never need it (start-up time)
    from .._mpl import plt
    from ..rotor_drawing import plot_rotor, sizing_rotor_panels

    fig = plot_rotor(sizing_rotor_panels(architecture, case), f"{case.architecture} under '{case.constraint_set}'")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def _rotor_drawings(ws, row, cases, architectures, width_px, drawings):
    """Each case's rotor drawing (:func:`rotor_png`, or ``drawings[id(case)]`` where made already) as a
    picture ``width_px`` wide from ``row`` down, with a page break before each, so each prints on a
    page of its own."""
    ws.cell(row=row, column=1, value="The rotor of each case drawn to scale: the layout design above the optimum "
            "(sizer size --plots and sizer analyze --plots write the same drawing)").font = BOLD
    row += 1
    for case in cases:
        ws.row_breaks.append(Break(id=row - 1))
        ws.cell(row=row, column=1, value=f"{case.architecture} | {case.constraint_set} ({case.status})").font = BOLD
        png = drawings.get(id(case))
        image = Image(io.BytesIO(png if png is not None else rotor_png(architectures[case.architecture], case)))
        image.width, image.height = width_px, image.height * width_px / image.width
        image.anchor = f"A{row + 1}"
        ws.add_image(image)
        row += int(image.height / 20) + 3
