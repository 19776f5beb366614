"""The what-if workbook: one row per sweep point, a chart sheet (one key) or a grid (two keys)."""

from __future__ import annotations

from openpyxl import Workbook
from openpyxl.chart import ScatterChart
from openpyxl.formatting.rule import ColorScaleRule
from openpyxl.utils import get_column_letter

from ...units import display, display_ratio
from .. import palette
from ..labels import label as quantity_label
from .common import (
    BOLD,
    NOTE_FONT,
    RED_FILL,
    TITLE,
    WRAP,
    axis_titles,
    design_display,
    header,
    landscape,
    line_series,
    save,
    shown,
)
from .inputs import write_inputs
from .tables import write_constraints


def write_whatif_workbook(study, path) -> str:
    """Write the what-if workbook (WhatIf sheet, chart or colour-scaled grid, Constraints, Inputs)."""
    wb = Workbook()
    ws = wb.active
    ws.title = "WhatIf"
    axes = study.axes
    arch, cons = study.architecture, study.constraints
    ws["A1"] = (f"What-if: {arch.name} under '{cons.name}', varying " + " and ".join(a.key for a in axes))
    ws["A1"].font = TITLE
    ws["A2"] = (f"Model: {study.model}. Each row is one point, warm-started from its neighbour. "
                "Status other than 'optimal' means the row has no optimum (kept, never dropped). "
                "Multipliers: d objective / d limit, 0 when inactive.")
    ws["A2"].font = NOTE_FONT
    first = study.points[0].result
    obj_f, obj_u = display(1.0, first.objective_unit)
    constraint_names = [c.name for c in first.constraints if c.physical]
    cols = [f"{a.key} [{a.unit}]" for a in axes] + ["status", "IPOPT return status",
                                                    f"objective {first.objective_name} [{obj_u}]"]
    variables = list(first.bounds)
    cols += [f"{quantity_label(v)} [{design_display(v)[0]}]" for v in variables]
    for name in constraint_names:
        unit = next(c.unit for c in first.constraints if c.name == name)
        cols += [f"{name} [{display(1.0, unit)[1]}]", f"{name}: multiplier [{obj_u}/{display(1.0, unit)[1]}]"]
    hr = 4
    for cell in header(ws, hr, cols):
        cell.alignment = WRAP
    landscape(ws, f"{hr}:{hr}")
    # printed at full size across as many pages as the columns need, the varied keys and the status on each
    ws.sheet_properties.pageSetUpPr.fitToPage = False
    ws.print_title_cols = f"A:{get_column_letter(len(axes) + 1)}"
    ws.row_dimensions[hr].height = 60
    r = hr + 1
    for p in study.points:
        res = p.result
        row = [p.values[a.key] for a in axes] + [res.status, res.solver["return_status"],
                                                 res.objective_value * obj_f if res.optimal else None]
        row += [res.design[v] * design_display(v)[1] if res.design else None for v in variables]
        by_name = {c.name: c for c in res.constraints}
        for name in constraint_names:
            c = by_name.get(name)
            if c is None:
                row += [None, None]
                continue
            row += [shown(c.value, c.unit)[0] if res.optimal else None,
                    display_ratio(c.multiplier, res.objective_unit, c.unit)[0] if res.optimal else None]
        for j, v in enumerate(row):
            cell = ws.cell(row=r, column=1 + j, value=v)
            if isinstance(v, float):
                cell.number_format = "0.000E+00" if (v != 0 and (abs(v) >= 1e6 or abs(v) < 1e-3)) else "#,##0.0000"
        if res.status != "optimal":
            for j in range(len(row)):
                ws.cell(row=r, column=1 + j).fill = RED_FILL
        r += 1
    last = r - 1
    ws.freeze_panes = ws.cell(row=hr + 1, column=len(axes) + 1)
    for j in range(len(cols)):
        ws.column_dimensions[get_column_letter(1 + j)].width = 15
    obj_col = len(axes) + 3
    if len(axes) == 1:
        chart = ScatterChart()
        chart.title = f"Optimum {first.objective_name} against {axes[0].key}"
        chart.style = 13
        chart.height, chart.width = 9, 18
        axis_titles(chart, f"{axes[0].key} [{axes[0].unit}]", f"{first.objective_name} [{obj_u}]",
                    y_format="#,##0.0##")
        chart.series.append(line_series(ws, 1, obj_col, hr + 1, last, f"{first.objective_name} [{obj_u}]",
                                         palette.BLACK))
        charts = wb.create_sheet("Charts")
        charts["A1"] = f"What-if charts: {arch.name} under '{cons.name}' (data: sheet WhatIf)"
        charts["A1"].font = TITLE
        charts.add_chart(chart, "A3")
        # design variables relative to the layout design, on one chart
        rel_col0 = len(cols) + 2
        ws.cell(row=hr, column=rel_col0, value="design / layout design [-]").font = BOLD
        free = [v for v in variables if not first.bounds[v].frozen]
        for k, v in enumerate(free):
            ws.cell(row=hr, column=rel_col0 + 1 + k, value=f"{v} / layout").font = BOLD
            base = first.baseline_design[v]
            for i, p in enumerate(study.points):
                d = p.result.design
                ws.cell(row=hr + 1 + i, column=rel_col0 + 1 + k,
                        value=(d[v] / base) if d and base else None).number_format = "0.0000"
        chart2 = ScatterChart()
        chart2.title = "Design variables / layout design"
        chart2.style = 13
        chart2.height, chart2.width = 12, 18
        axis_titles(chart2, f"{axes[0].key} [{axes[0].unit}]", "optimum / layout value [-]", y_format="0.00")
        for k, v in enumerate(free):
            chart2.series.append(line_series(ws, 1, rel_col0 + 1 + k, hr + 1, last, quantity_label(v),
                                             palette.TAB10[k % len(palette.TAB10)], dash="dash" if k >= 10 else None))
        charts.add_chart(chart2, "A23")
        landscape(charts)
        charts.page_setup.fitToHeight = 1
    else:
        g = wb.create_sheet("Grid")
        a0, a1 = axes
        g["A1"] = f"Optimum {first.objective_name} [{obj_u}]: rows {a0.key}, columns {a1.key}"
        g["A1"].font = TITLE
        g.cell(row=3, column=1, value=f"{a0.key} \\ {a1.key}").font = BOLD
        for j, v in enumerate(a1.values):
            g.cell(row=3, column=2 + j, value=v).font = BOLD
        for i, v in enumerate(a0.values):
            g.cell(row=4 + i, column=1, value=v).font = BOLD
        for p in study.points:
            i, j = p.index
            res = p.result
            g.cell(row=4 + i, column=2 + j, value=res.objective_value * obj_f if res.optimal else res.status)
        span = f"B4:{get_column_letter(1 + len(a1.values))}{3 + len(a0.values)}"
        # light blue (low) through white to light orange (high): a scale colour-blind readers read too
        g.conditional_formatting.add(span, ColorScaleRule(start_type="min", start_color="9ECAE1", mid_type="percentile",
                                                          mid_value=50, mid_color="F7F7F7", end_type="max",
                                                          end_color="FDAE6B"))
        g.column_dimensions["A"].width = max(28, len(f"{a0.key} \\ {a1.key}") + 2)
        for j in range(len(a1.values)):
            g.column_dimensions[get_column_letter(2 + j)].width = 14
        g.merge_cells(start_row=1, start_column=1, end_row=1, end_column=1 + len(a1.values))
        g["A1"].alignment = WRAP
        g.row_dimensions[1].height = 40
        landscape(g)
    write_constraints(wb, [p.result for p in study.points], title="Constraints")
    write_inputs(wb, [arch], [cons], study.provenance)
    return save(wb, path)
