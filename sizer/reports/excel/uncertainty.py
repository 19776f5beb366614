"""The ``sizer uncertainty`` workbook: Summary (percentiles, exceedance), Distributions (a
histogram and an exceedance curve per key quantity), Sensitivity (a chart and the table), and
Uncertainty inputs (distributions, correlation, seed, samples) before the usual Inputs sheet."""

from __future__ import annotations

import numpy as np
from openpyxl import Workbook
from openpyxl.chart import BarChart, Reference, ScatterChart
from openpyxl.chart.data_source import NumFmt
from openpyxl.styles import Alignment
from openpyxl.utils import get_column_letter

from ...units import display, rpm
from .. import palette
from .common import BOLD, NOTE_FONT, RED_FILL, TITLE, axis_titles, fit_columns, header, landscape, line_series, save
from .inputs import write_inputs

RIGHT = Alignment(horizontal="right")
HISTOGRAM_BINS = 30
CURVE_POINTS = 60


def _summary(wb, r):
    ws = wb.active
    ws.title = "Summary"
    landscape(ws, "1:3")
    s = r.samples
    ws["A1"] = f"Uncertainty study: {r.architecture} under '{r.constraint_set}', inputs '{r.spec.spec.name}'"
    ws["A1"].font = TITLE
    sampling = "Saltelli design N = " + str(s.base) if s.design == "saltelli" else "Monte Carlo"
    ws["A2"] = (("Design: the sized design of " + str(r.design_source)) if r.design else "Design: the layout's") + (
        f"; {s.count:,} evaluations ({sampling})"
        f", statistics from {r.rows_used.size:,} samples, seed {s.seed}; {r.executor}; {r.wall_time_s:.2f} s")
    ws["A2"].font = NOTE_FONT
    for cell in header(ws, 4, ["quantity (as in sizer analyze --json)", "unit", "deterministic", "mean", "std", "P5",
                               "P50", "P95", "P99", "min", "max", "samples"])[2:]:
        cell.alignment = RIGHT
    row = 5
    for name, q in r.quantities.items():
        if q.get("n", 0) == 0:
            continue
        unit = q["unit"]
        f, shown = display(1.0, unit)
        vals = [name, shown] + [q[k] * f for k in ("deterministic", "mean", "std", "p5", "p50", "p95", "p99", "min",
                                                    "max")] + [q["n"]]
        for j, v in enumerate(vals):
            c = ws.cell(row=row, column=1 + j, value=v)
            if 2 <= j <= 10:
                c.number_format = "0.000"
        row += 1
        if unit == "rad/s":
            vals = [f"{name} [rpm]", "rpm"] + [rpm(q[k]) for k in ("deterministic", "mean", "std", "p5", "p50",
                                                                    "p95", "p99", "min", "max")]
            for j, v in enumerate(vals):
                c = ws.cell(row=row, column=1 + j, value=v)
                if j >= 2:
                    c.number_format = "0"
            row += 1
    row += 1
    ws.cell(row=row, column=1, value="Probability that each limit is exceeded (95 % Clopper-Pearson interval; "
                                     "Wilson's beside it)").font = BOLD
    row += 1
    cells = header(ws, row, ["constraint", "limit key", "limit", "unit", "P(exceeded)", "CI low", "CI high", "exceeded",
                             "samples", "Wilson low", "Wilson high", "nominal design"])
    for j in (2, 4, 5, 6, 7, 8, 9, 10):
        cells[j].alignment = RIGHT
    row += 1
    for name, e in r.exceedance.items():
        lim, unit = (display(e["limit"], e["unit"]) if e.get("limit") is not None else (None, e["unit"]))
        vals = [name, e["limit_key"], lim, unit + (" (uncertain)" if e.get("limit_uncertain") else ""),
                e["probability"], e["ci_low"], e["ci_high"], e["exceeded"], e["samples"], e["wilson_low"],
                e["wilson_high"], "exceeded" if e["deterministic_exceeded"] else "meets it"]
        for j, v in enumerate(vals):
            c = ws.cell(row=row, column=1 + j, value=v)
            if j in (4, 5, 6, 9, 10):
                c.number_format = "0.0000"
            elif j == 2 and isinstance(v, float):
                c.number_format = "#,##0.000"
            elif j == 3:
                c.alignment = Alignment(indent=1)
            if j == 4 and e["probability"] > 0:
                c.fill = RED_FILL
        row += 1
    for skip in r.not_evaluated:
        ws.cell(row=row, column=1, value=skip["constraint"])
        ws.cell(row=row, column=2, value="not evaluated: " + skip["reason"]).font = NOTE_FONT
        row += 1
    for note in r.notes:
        row += 1
        ws.cell(row=row, column=1, value="Note: " + note).font = NOTE_FONT
    fit_columns(ws, {"A": 46, "B": 40, **{get_column_letter(c): 13 for c in range(3, 13)}, "D": 16, "L": 15})
    ws.freeze_panes = "B5"


def _distributions(wb, r, keys):
    """Per key quantity: histogram (bar chart) and exceedance curve P(X > x) (scatter), data below."""
    ws = wb.create_sheet("Distributions")
    landscape(ws)
    ws["A1"] = "Histogram and exceedance curve of each key quantity"
    ws["A1"].font = TITLE
    ws["A2"] = ("Histogram: samples per bin (30 bins). Exceedance curve: the fraction of samples above each value "
                "(the complementary empirical CDF); the percentiles are on the Summary sheet.")
    ws["A2"].font = NOTE_FONT
    per_row = 2
    chart_h = 31            # rows per pair of charts (a 7.5 cm chart spans about 14 rows of 15 pt)
    data_col = 20
    data_row = 3
    for k, name in enumerate(keys):
        x = r.values.quantities[name][r.rows_used]
        x = x[np.isfinite(x)]
        if x.size == 0:
            continue
        unit = r.quantities[name]["unit"]
        f, shown = display(1.0, unit)
        x = np.sort(x * f)
        counts, edges = np.histogram(x, bins=HISTOGRAM_BINS)
        centres = 0.5 * (edges[:-1] + edges[1:])
        c0 = data_col + 4 * k
        ws.cell(row=data_row, column=c0, value=f"{name} [{shown}]").font = BOLD
        header(ws, data_row + 1, ["bin centre", "samples"], c0)
        for i, (c, n) in enumerate(zip(centres, counts)):
            ws.cell(row=data_row + 2 + i, column=c0, value=float(c)).number_format = "0.000"
            ws.cell(row=data_row + 2 + i, column=c0 + 1, value=int(n))
        r1 = data_row + 1 + len(counts)
        bar = BarChart()
        bar.type = "col"
        bar.gapWidth = 10
        bar.title = f"{name} [{shown}]"
        bar.add_data(Reference(ws, min_col=c0 + 1, min_row=data_row + 1, max_row=r1), titles_from_data=True)
        bar.set_categories(Reference(ws, min_col=c0, min_row=data_row + 2, max_row=r1))
        bar.x_axis.title = f"{name} [{shown}]"
        bar.y_axis.title = "samples"
        bar.x_axis.delete = False
        bar.y_axis.delete = False
        bar.x_axis.number_format = "0.0"
        bar.legend = None
        bar.series[0].graphicalProperties.solidFill = palette.BLUE
        bar.series[0].graphicalProperties.line.solidFill = palette.BLUE
        bar.height, bar.width = 7.5, 13
        # exceedance curve on quantiles of the sorted samples
        q = np.linspace(0.0, 1.0, CURVE_POINTS)
        xs = np.quantile(x, q)
        pe = np.array([np.count_nonzero(x > v) / x.size for v in xs])
        e0 = r1 + 3
        header(ws, e0, ["value", "P(X > value)"], c0)
        for i, (v, p) in enumerate(zip(xs, pe)):
            ws.cell(row=e0 + 1 + i, column=c0, value=float(v)).number_format = "0.000"
            ws.cell(row=e0 + 1 + i, column=c0 + 1, value=float(p)).number_format = "0.0000"
        curve = ScatterChart()
        curve.title = f"Exceedance: {name}"
        curve.style = 13
        axis_titles(curve, f"{name} [{shown}]", "P(X > value)")
        curve.series.append(line_series(ws, c0, c0 + 1, e0 + 1, e0 + CURVE_POINTS, "P(X > value)", palette.BLUE))
        curve.legend = None
        curve.height, curve.width = 7.5, 13
        curve.y_axis.number_format = "0.00"
        curve.x_axis.number_format = "0.0"
        curve.y_axis.scaling.min, curve.y_axis.scaling.max = 0.0, 1.0
        anchor_row = 4 + (k // per_row) * chart_h
        col = 1 + (k % per_row) * 9
        ws.add_chart(bar, f"{get_column_letter(col)}{anchor_row}")
        ws.add_chart(curve, f"{get_column_letter(col)}{anchor_row + 15}")
    # a page per row of the grid: two quantities, each with its histogram above its exceedance curve
    rows = (len(keys) + per_row - 1) // per_row
    ws.print_area = [f"A{1 if k == 0 else 4 + k * chart_h}:R{3 + (k + 1) * chart_h}" for k in range(rows)]
    ws.page_setup.fitToHeight = 1


def _sensitivity(wb, r, keys):
    ws = wb.create_sheet("Sensitivity")
    landscape(ws)
    sens = r.sensitivities
    method = sens["method"]
    inputs = sens["inputs"]
    ws["A1"] = "Global sensitivities: " + ("Sobol total indices ST (first-order S1 in the table below)"
                                           if method == "sobol" else "Spearman rank correlations of input and output")
    ws["A1"].font = TITLE
    ws["A2"] = ("Sobol indices: the fraction of the output's variance an input explains, alone (S1) or with its "
                "interactions (ST); SALib on Saltelli's design." if method == "sobol" else
                "Spearman's rho between each uncertain input and each quantity (-1..1): the sign says which way "
                "the quantity moves with the input, the size how much of its rank order the input explains.")
    ws["A2"].font = NOTE_FONT
    table_row = 38
    if method == "sobol":
        measure = {n: sens["sobol"][n]["ST"] for n in keys if n in sens["sobol"]}
    else:
        measure = {n: sens["spearman"][n] for n in keys}
    names = list(measure)
    _quantity_header(ws, table_row, names)
    for i, key in enumerate(inputs):
        ws.cell(row=table_row + 1 + i, column=1, value=key)
        for j, n in enumerate(names):
            ws.cell(row=table_row + 1 + i, column=2 + j, value=float(measure[n][key])).number_format = "0.000"
    chart = BarChart()
    chart.type = "bar"
    chart.grouping = "clustered"
    chart.title = "ST of each key quantity" if method == "sobol" else "Spearman rho of each key quantity"
    chart.add_data(Reference(ws, min_col=2, max_col=1 + len(names), min_row=table_row,
                             max_row=table_row + len(inputs)), titles_from_data=True)
    chart.set_categories(Reference(ws, min_col=1, min_row=table_row + 1, max_row=table_row + len(inputs)))
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    chart.y_axis.title = "ST" if method == "sobol" else "rho"
    chart.legend.position = "b"
    chart.x_axis.tickLblPos = "low"         # the input names left of the plot, not over the bars at 0
    chart.y_axis.numFmt = NumFmt(formatCode="0.0", sourceLinked=False)
    for j, series in enumerate(chart.series):
        series.graphicalProperties.solidFill = palette.TAB10[j % len(palette.TAB10)]
        series.graphicalProperties.line.solidFill = palette.TAB10[j % len(palette.TAB10)]
    chart.height, chart.width = 17, 26
    ws.add_chart(chart, "A4")
    row = table_row + len(inputs) + 3
    if method == "sobol":
        for index, title in (("S1", "First-order indices S1"), ("S1_conf", "S1: 95 % bootstrap half-widths"),
                             ("ST_conf", "ST: 95 % bootstrap half-widths")):
            ws.cell(row=row, column=1, value=title).font = BOLD
            _quantity_header(ws, row + 1, names)
            for i, key in enumerate(inputs):
                ws.cell(row=row + 2 + i, column=1, value=key)
                for j, n in enumerate(names):
                    ws.cell(row=row + 2 + i, column=2 + j,
                            value=float(sens["sobol"][n][index][key])).number_format = "0.000"
            row += len(inputs) + 4
    key_table_end = row - 2
    ws.cell(row=row, column=1, value="Spearman rho of every quantity (a row each) with each input").font = BOLD
    allq = list(sens["spearman"])
    _quantity_header(ws, row + 1, inputs, first="quantity")
    for i, n in enumerate(allq):
        ws.cell(row=row + 2 + i, column=1, value=n)
        for j, key in enumerate(inputs):
            ws.cell(row=row + 2 + i, column=2 + j, value=float(sens["spearman"][n][key])).number_format = "0.000"
    widest = max(len(names), len(inputs))
    fit_columns(ws, {"A": 40, **{get_column_letter(2 + j): 9 for j in range(widest)}})
    # the chart on a page of its own, then the key quantities' tables, then the table of every quantity
    ws.print_area = ["A1:P36", f"A{table_row - 1}:{get_column_letter(1 + len(names))}{key_table_end}",
                     f"A{row}:{get_column_letter(1 + len(inputs))}{row + 1 + len(allq)}"]
    ws.page_setup.fitToHeight = 0


def _quantity_header(ws, row, names, first="input"):
    """The header of a sensitivity table: ``first``, then each name (a quantity's or an input's)
    written upwards, so a long name (stress.shaft_a.max_von_mises_Pa) is read whole above a narrow
    column of indices."""
    header(ws, row, [first] + list(names))
    for j in range(len(names)):
        ws.cell(row=row, column=2 + j).alignment = Alignment(text_rotation=90, vertical="bottom", horizontal="center")
    ws.row_dimensions[row].height = 6.5 * max((len(n) for n in names), default=5) + 8


def _spec_sheet(wb, r):
    ws = wb.create_sheet("Uncertainty inputs")
    landscape(ws)
    ws["A1"] = "Uncertain inputs, sampling and seed (to reproduce the study)"
    ws["A1"].font = TITLE
    s = r.samples
    rows = [("uncertainty file", r.spec.spec.source), ("sha256", r.spec.spec.sha256), ("seed", s.seed),
            ("sample design", s.design), ("evaluations", s.count), ("samples for the statistics", r.rows_used.size),
            ("Saltelli base N", s.base if s.design == "saltelli" else None), ("chunks", r.chunks),
            ("executor", r.executor), ("branch (criticals per band edge)", r.branch),
            ("design", r.design_source or "the layout's")]
    for i, (k, v) in enumerate(rows):
        ws.cell(row=3 + i, column=1, value=k).font = BOLD
        ws.cell(row=3 + i, column=2, value=v)
    row = 4 + len(rows)
    header(ws, row, ["key", "target", "nominal (SI)", "unit", "distribution", "relative", "sample mean (SI)",
                     "sample std (SI)"])
    X = s.values[r.rows_used]
    for i, b in enumerate(r.spec.inputs):
        vals = [b.key, b.target, b.nominal, b.unit, b.input.describe(), b.input.relative,
                float(np.mean(X[:, i])), float(np.std(X[:, i], ddof=1)) if X.shape[0] > 1 else 0.0]
        for j, v in enumerate(vals):
            ws.cell(row=row + 1 + i, column=1 + j, value=v)
    row += len(r.spec.inputs) + 3
    c = r.spec.correlation
    if c is not None:
        ws.cell(row=row, column=1, value=f"Correlation ({c.method}, {c.measure})").font = BOLD
        header(ws, row + 1, [""] + list(c.keys))
        for i, k in enumerate(c.keys):
            ws.cell(row=row + 2 + i, column=1, value=k)
            for j in range(len(c.keys)):
                ws.cell(row=row + 2 + i, column=2 + j, value=float(c.matrix[i, j]))
        row += len(c.keys) + 3
    if r.design:
        ws.cell(row=row, column=1, value="Design evaluated (SI)").font = BOLD
        for i, (k, v) in enumerate(r.design.items()):
            ws.cell(row=row + 1 + i, column=1, value=k)
            ws.cell(row=row + 1 + i, column=2, value=float(v))
    fit_columns(ws, {"A": 40, "B": 28, "E": 60})


def write_uncertainty_workbook(result, path, architecture, constraints, provenance) -> str:
    """The workbook, written to a temporary file and renamed (never half-written)."""
    wb = Workbook()
    _summary(wb, result)
    keys = result.key_quantities
    _distributions(wb, result, keys)
    _sensitivity(wb, result, keys)
    _spec_sheet(wb, result)
    write_inputs(wb, [architecture], [constraints], provenance)
    return save(wb, path)
