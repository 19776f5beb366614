"""Excel workbooks (openpyxl) for trade studies and what-if sweeps, with native charts.

Numbers are stored in the units shown in the sheet's unit column (kN, kN m, mm,
MN/m, rad/s, rpm, MPa); the ``Inputs`` sheet records SI inputs, hashes and the
solver so that every number can be traced back. Files are written to a
temporary name and renamed (see :mod:`sizer.reports._atomic`).
"""

from __future__ import annotations

import numpy as np
from openpyxl import Workbook
from openpyxl.chart import Reference, ScatterChart, Series
from openpyxl.chart.marker import Marker
from openpyxl.formatting.rule import ColorScaleRule, FormulaRule
from openpyxl.styles import Alignment, Font, PatternFill
from openpyxl.utils import get_column_letter

from ..constraints import DESIGN_VARIABLES
from ..units import RAD_S_TO_RPM, display, display_ratio
from ._atomic import atomic_path

BOLD = Font(bold=True)
TITLE = Font(bold=True, size=14)
GROUP_FILL = PatternFill("solid", fgColor="DDEBF7")
HEADER_FILL = PatternFill("solid", fgColor="BDD7EE")
BETTER_FILL = PatternFill("solid", fgColor="C6EFCE")
RED_FILL = PatternFill("solid", fgColor="FFC7CE")
AMBER_FILL = PatternFill("solid", fgColor="FFEB9C")
NOTE_FONT = Font(italic=True, color="404040")
WRAP = Alignment(wrap_text=True, vertical="top")

DESIGN_DISPLAY = {v: ("MN/m", 1e-6) if "stiffness" in v else ("mm", 1e3)
                  for v in list(DESIGN_VARIABLES) + ["shaft_a_inner_radius_m", "shaft_b_inner_radius_m"]}


def _shown(value, unit):
    if value is None:
        return None, display(1.0, unit)[1]
    v, u = display(value, unit)
    return float(v), u


def _header(ws, row, names, col=1):
    """A row of bold, shaded column headers starting at ``col``; returns the cells."""
    cells = []
    for j, name in enumerate(names):
        cell = ws.cell(row=row, column=col + j, value=name)
        cell.font = BOLD
        cell.fill = HEADER_FILL
        cells.append(cell)
    return cells


def _fit_columns(ws, widths):
    for col, width in widths.items():
        ws.column_dimensions[col].width = width


# --------------------------------------------------------------------------- summary rows
def _case_label(case):
    return f"{case.architecture} | {case.constraint_set}"


def _summary_rows(cases):
    """(group, label, unit, getter, better) rows; getter(case) -> value in the shown unit."""
    rows = []

    def add(group, label, unit, getter, better=None, fmt=None):
        rows.append((group, label, unit, getter, better, fmt))

    def opt(case):
        return case.optimal

    first = cases[0]
    obj_unit_shown = display(1.0, first.objective_unit)[1]
    add("Objective", "objective [unit of the rows below]", "",
        lambda c: f"{c.objective_name} [{display(1.0, c.objective_unit)[1]}]")
    add("Objective", "objective at the layout (thesis) design", None,
        lambda c: _shown(c.baseline_objective, c.objective_unit)[0], "lower")
    add("Objective", "objective at the optimum", None,
        lambda c: _shown(c.objective_value, c.objective_unit)[0] if opt(c) else None, "lower")
    add("Objective", "change from the layout design", "%",
        lambda c: 100.0 * (c.objective_value - c.baseline_objective) / c.baseline_objective if opt(c) else None,
        "lower", "0.0")
    for v in list(DESIGN_VARIABLES) + ["shaft_a_inner_radius_m", "shaft_b_inner_radius_m"]:
        unit, f = DESIGN_DISPLAY[v]
        add("Design variables (layout -> optimum)", f"{v}: layout", unit, lambda c, v=v, f=f: c.baseline_design[v] * f)
        add("Design variables (layout -> optimum)", f"{v}: optimum", unit,
            lambda c, v=v, f=f: c.design[v] * f if c.design else None)

    def metric(c, which, fn):
        m = c.metrics if which == "optimum" else c.baseline_metrics
        return fn(m) if m is not None else None

    for which in ("optimum", "layout"):
        g = f"Critical speeds ({'at the optimum' if which == 'optimum' else 'layout design'})"
        add(g, "forward critical speed", "rad/s", lambda c, w=which: metric(c, w, lambda m: m.critical_speed_rad_s))
        add(g, "forward critical speed", "rpm",
            lambda c, w=which: metric(c, w, lambda m: m.critical_speed_rad_s * RAD_S_TO_RPM), fmt="#,##0")
        add(g, "critical speed / FBO speed", "-", lambda c, w=which: metric(c, w, lambda m: m.critical_speed_fraction),
            fmt="0.000")
        add(g, "margin below the FBO speed, (1 - wcr/w) x 100", "%",
            lambda c, w=which: metric(c, w, lambda m: 100.0 * (1.0 - m.critical_speed_fraction)), "higher", "0.0")
        add(g, "backward critical speed", "rad/s",
            lambda c, w=which: metric(c, w, lambda m: m.backward_critical_speed_rad_s))
    for which in ("optimum", "layout"):
        g = f"FBO loads ({'at the optimum' if which == 'optimum' else 'layout design'}), signed"
        for case_ in ("static", "dynamic"):
            for key, label in (("bearing_front_N", "front bearing"), ("bearing_rear_N", "rear bearing"),
                               ("mount_front_N", "front mount"), ("mount_rear_N", "rear mount")):
                add(g, f"{label}, {case_} unbalance", "kN",
                    lambda c, w=which, k=key, cs=case_: metric(c, w, lambda m: getattr(m.loads[cs], k) / 1e3),
                    "abs_lower")
        add(g, "fan orbit r0", "mm", lambda c, w=which: metric(c, w, lambda m: m.displacement_m * 1e3), "abs_lower")
        add(g, "fan tilt phi0", "mrad", lambda c, w=which: metric(c, w, lambda m: m.tilt_rad * 1e3), "abs_lower")
        add(g, "part A von Mises (dynamic)", "MPa",
            lambda c, w=which: metric(c, w, lambda m: m.shaft_stress["dynamic"].shaft_a_von_mises_Pa / 1e6), "lower")
        add(g, "shaft mass", "kg", lambda c, w=which: metric(c, w, lambda m: m.shaft_mass_kg), "lower")
    add("Constraints", "active constraints at the optimum", "",
        lambda c: ", ".join(x.name for x in c.active_constraints if x.physical) or "(bounds only)" if opt(c) else "-")
    add("Constraints", "layout design meets the set", "", lambda c: "yes" if c.baseline_feasible else "no")
    add("Solver", "status", "", lambda c: c.status)
    add("Solver", "IPOPT return status", "", lambda c: c.solver["return_status"])
    add("Solver", "iterations", "", lambda c: c.solver["iterations"], fmt="0")
    add("Solver", "solve wall time", "ms", lambda c: 1e3 * c.solver["solve_wall_time_s"], fmt="0.0")
    add("Solver", "starts converged / run", "", lambda c: f"{c.solver['converged_starts']} / {c.solver['starts']}")
    if first.windmill_side is not None or any(c.branches for c in cases):
        add("Solver", "windmill side kept", "", lambda c: c.windmill_side or "-")
    return rows, obj_unit_shown


def _better(values, rule):
    nums = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if len(nums) != len(values) or len(nums) < 2 or rule is None:
        return None
    keyed = [abs(v) if rule == "abs_lower" else (-v if rule == "higher" else v) for v in nums]
    best = min(keyed)
    if sum(1 for k in keyed if abs(k - best) <= 1e-9 * max(1.0, abs(best))) != 1:
        return None
    return keyed.index(best)


def _write_summary(wb, study):
    ws = wb.active
    ws.title = "Summary"
    cases = study.cases
    ws["A1"] = "fbo-sizer trade study: fan blade-off sizing of " + " vs ".join(a.name for a in study.architectures)
    ws["A1"].font = TITLE
    notes = [
        "How to read this: one column per case (layout x constraint set), grouped by constraint set so the layouts "
        "sit side by side. Green marks the better layout of each pair for that row (lower load, mass or stress; "
        "higher margin).",
        "'layout' is the design in the layout file (the thesis design); 'optimum' is IPOPT's design for that "
        "constraint set. A case whose status is not 'optimal' has no optimum column values.",
        "Loads are signed (positive in the direction of the unbalance; eqs. 128-135, corrected convention). "
        "Static = m eps w^2 (transient overshoot), dynamic = m (eps + r0) w^2 (self-centred, steady).",
        "Sheets: Constraints (value, limit, margin, multiplier), Design (bounds), Campbell and Response (curves and "
        "charts at the optimum), Inputs (every input, SHA-256 of each file, solver options, tool version).",
    ]
    for i, text in enumerate(notes):
        cell = ws.cell(row=2 + i, column=1, value=text)
        cell.font = NOTE_FONT
        ws.merge_cells(start_row=2 + i, start_column=1, end_row=2 + i, end_column=2 + len(cases))
        cell.alignment = Alignment(wrap_text=True, vertical="top")
        ws.row_dimensions[2 + i].height = 30
    header = 7
    ws.cell(row=header, column=1, value="constraint set").font = BOLD
    ws.cell(row=header + 1, column=1, value="layout").font = BOLD
    ws.cell(row=header + 1, column=2, value="unit").font = BOLD
    for j, case in enumerate(cases):
        for r, text in ((header, case.constraint_set), (header + 1, case.architecture)):
            cell = ws.cell(row=r, column=3 + j, value=text)
            cell.font = BOLD
            cell.fill = HEADER_FILL
            cell.alignment = Alignment(horizontal="center")
    for c in (1, 2):
        ws.cell(row=header, column=c).fill = HEADER_FILL
        ws.cell(row=header + 1, column=c).fill = HEADER_FILL
    rows, obj_unit = _summary_rows(cases)
    groups_by_set = {}
    for j, case in enumerate(cases):
        groups_by_set.setdefault(case.constraint_set, []).append(j)
    r = header + 2
    current = None
    for group, label, unit, getter, better, fmt in rows:
        if group != current:
            cell = ws.cell(row=r, column=1, value=group)
            cell.font = BOLD
            for c in range(1, 3 + len(cases)):
                ws.cell(row=r, column=c).fill = GROUP_FILL
            current = group
            r += 1
        ws.cell(row=r, column=1, value=label).alignment = Alignment(indent=1, vertical="top")
        values = [getter(c) for c in cases]
        row_units = [unit if unit is not None else display(1.0, c.objective_unit)[1] for c in cases]
        ws.cell(row=r, column=2, value=row_units[0] if len(set(row_units)) == 1 else "per column")
        for j, v in enumerate(values):
            cell = ws.cell(row=r, column=3 + j, value=v)
            if isinstance(v, float):
                cell.number_format = fmt or ("#,##0.000" if abs(v) < 1e3 else "#,##0.0")
            elif isinstance(v, int) and fmt:
                cell.number_format = fmt
            cell.alignment = (Alignment(horizontal="right") if not isinstance(v, str)
                              else Alignment(wrap_text=True, vertical="top"))
        longest = max((len(v) for v in values if isinstance(v, str)), default=0)
        if longest > 22:  # lists of active constraints: let the row grow to show them whole
            ws.row_dimensions[r].height = 15 * (1 + longest // 20)
        for cols in groups_by_set.values():
            # compare like with like: same objective unit within a constraint set
            idx = _better([values[j] for j in cols], better)
            if idx is not None:
                ws.cell(row=r, column=3 + cols[idx]).fill = BETTER_FILL
        r += 1
    ws.freeze_panes = ws.cell(row=header + 2, column=3)
    _fit_columns(ws, {"A": 46, "B": 9})
    for j in range(len(cases)):
        ws.column_dimensions[get_column_letter(3 + j)].width = 19
    ws.sheet_view.zoomScale = 90
    _landscape(ws, f"{header}:{header + 1}")
    return ws


# --------------------------------------------------------------------------- constraints / design
def _constraint_table(ws, start_row, cases, label_cols):
    cols = label_cols + ["constraint", "load case", "value", "lower", "upper", "unit", "margin %", "active",
                         "d objective / d limit", "multiplier unit", "limit key", "meaning"]
    _header(ws, start_row, cols)
    r = start_row + 1
    first = r
    for labels, case in cases:
        for c in case.constraints:
            value, unit = _shown(c.value, c.unit)
            lower = _shown(c.lower, c.unit)[0] if c.lower is not None else None
            upper = _shown(c.upper, c.unit)[0] if c.upper is not None else None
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


def _landscape(ws, title_rows=None):
    ws.page_setup.orientation = "landscape"
    ws.page_setup.fitToWidth = 1
    ws.page_setup.fitToHeight = 0
    ws.sheet_properties.pageSetUpPr.fitToPage = True
    if title_rows:
        ws.print_title_rows = title_rows


def _write_constraints(wb, cases, title="Constraints"):
    ws = wb.create_sheet(title)
    _landscape(ws, "4:4")
    ws["A1"] = "Constraints at the optimum (at the least-violation design for infeasible cases)"
    ws["A1"].font = TITLE
    ws["A2"] = ("Red: violated (margin < 0). Amber: active (at its limit). d objective / d limit: how much the "
                "optimum objective changes per unit the limit moves (IPOPT multiplier; 0 when inactive).")
    ws["A2"].font = NOTE_FONT
    _constraint_table(ws, 4, [((c.architecture, c.constraint_set, c.status), c) for c in cases],
                      ["layout", "constraint set", "status"])
    ws.freeze_panes = "D5"
    _fit_columns(ws, {"A": 12, "B": 16, "C": 11, "D": 38, "E": 10, "F": 13, "G": 12, "H": 12, "I": 7,
                      "J": 10, "K": 8, "L": 16, "M": 12, "N": 36, "O": 44})
    return ws


def _write_design(wb, cases):
    ws = wb.create_sheet("Design")
    _landscape(ws, "3:3")
    ws["A1"] = "Design variables: bounds, layout (thesis) design and optimum"
    ws["A1"].font = TITLE
    cols = ["layout", "constraint set", "variable", "unit", "lower", "upper", "bound source", "frozen",
            "layout design", "optimum", "change %", "at bound"]
    _header(ws, 3, cols)
    r = 4
    for case in cases:
        for v in list(DESIGN_VARIABLES) + ["shaft_a_inner_radius_m", "shaft_b_inner_radius_m"]:
            unit, f = DESIGN_DISPLAY[v]
            b = case.bounds.get(v)
            base = case.baseline_design[v] * f
            optv = case.design[v] * f if case.design else None
            at = ""
            if b and optv is not None and not b.frozen:
                if abs(case.design[v] - b.lower) <= 1e-6 * abs(b.lower):
                    at = "lower"
                elif abs(case.design[v] - b.upper) <= 1e-6 * abs(b.upper):
                    at = "upper"
            row = [case.architecture, case.constraint_set, v, unit, b.lower * f if b else None,
                   b.upper * f if b else None, b.source if b else "derived", ("yes" if b.frozen else "no") if b else "",
                   base, optv, 100.0 * (optv - base) / base if optv is not None and base else None, at]
            for j, val in enumerate(row):
                cell = ws.cell(row=r, column=1 + j, value=val)
                if isinstance(val, float):
                    cell.number_format = "#,##0.000"
            r += 1
    ws.freeze_panes = "D4"
    _fit_columns(ws, {"A": 12, "B": 16, "C": 34, "D": 7, "E": 11, "F": 11, "G": 16, "H": 8, "I": 14, "J": 12,
                      "K": 10, "L": 9})
    return ws


# --------------------------------------------------------------------------- charts
def _axis_titles(chart, x, y):
    chart.x_axis.title = x
    chart.y_axis.title = y
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    chart.legend.position = "b"


def _line_series(ws, xcol, ycol, r0, r1, title, color=None, dash=None, marker=None, width=20000):
    s = Series(Reference(ws, min_col=ycol, min_row=r0, max_row=r1),
               Reference(ws, min_col=xcol, min_row=r0, max_row=r1), title=title)
    s.smooth = False
    if marker:
        s.marker = Marker(symbol=marker, size=9)
        s.graphicalProperties.line.noFill = True
        if color:
            s.marker.graphicalProperties.solidFill = color
            s.marker.graphicalProperties.line.solidFill = color
    else:
        s.marker = Marker(symbol="none")
        if color:
            s.graphicalProperties.line.solidFill = color
        s.graphicalProperties.line.width = width
        if dash:
            s.graphicalProperties.line.dashStyle = dash
    return s


#: charts sit in a grid of two per row at the top of a sheet; their data below
_CHART_ROWS = 26
_CHART_COLS = 8


def _chart_anchor(k: int) -> str:
    return f"{get_column_letter(1 + (k % 2) * _CHART_COLS)}{3 + (k // 2) * _CHART_ROWS}"


def _data_start_row(n_charts: int) -> int:
    return 3 + ((n_charts + 1) // 2) * _CHART_ROWS + 3


def _chart_print_setup(ws, n_charts: int) -> None:
    """Print (and PDF) the chart grid, one pair of charts per row, landscape; the data stay in the sheet."""
    last_row = 2 + ((n_charts + 1) // 2) * _CHART_ROWS
    ws.print_area = f"A1:{get_column_letter(2 * _CHART_COLS)}{last_row}"
    _landscape(ws)
    ws.page_setup.fitToHeight = 1   # the whole chart grid on one page: no chart split by a page break
    ws.cell(row=last_row + 2, column=1, value="Chart data (one block per case):").font = BOLD
    ws.merge_cells(start_row=1, start_column=1, end_row=1, end_column=2 * _CHART_COLS)
    ws["A1"].alignment = Alignment(wrap_text=True, vertical="top")
    ws.row_dimensions[1].height = 32


def _which(case) -> str:
    return "optimum" if case.metrics is not None else "layout design"


def _data_block(ws, row0, col, title, names, data, number_format) -> int:
    """A titled table of floats (chart data) at (row0, col); returns its last row."""
    ws.cell(row=row0 - 1, column=col, value=title).font = BOLD
    _header(ws, row0, names, col)
    for i, values in enumerate(data):
        for j, v in enumerate(values):
            ws.cell(row=row0 + 1 + i, column=col + j, value=float(v)).number_format = number_format
    return row0 + len(data)


def _case_analysis(case):
    return case.metrics if case.metrics is not None else case.baseline_metrics


def _write_campbell(wb, cases, points=121):
    ws = wb.create_sheet("Campbell")
    ws["A1"] = ("Campbell diagram per case at the optimum (layout design where there is none): whirl frequency "
                "|lambda| of the four branches of eq. 115 against spin speed, with the 1x line. The upper branches "
                "(above 1000 rad/s) are off the charts' scale; their values are in the tables below.")
    ws["A1"].font = BOLD
    row0 = _data_start_row(len(cases))
    col = 1
    for k, case in enumerate(cases):
        a = _case_analysis(case)
        diagram = a.campbell(points=points)
        which = _which(case)
        lam = np.abs(diagram.whirl_rad_s)
        w = diagram.speeds_rad_s
        r1 = _data_block(ws, row0, col, f"{case.architecture} | {case.constraint_set} ({which})",
                         ["spin speed [rad/s]", "forward upper [rad/s]", "forward lower [rad/s]",
                          "backward lower [rad/s]", "backward upper [rad/s]", "1x line [rad/s]"],
                         np.column_stack([w, lam, w]), "0.00")
        # marker rows: operating speed (vertical line) and critical speeds
        mrow = r1 + 2
        ymax = float(np.max(lam[:, 1])) * 1.3
        ws.cell(row=mrow, column=col, value="operating speed line").font = BOLD
        ws.cell(row=mrow + 1, column=col, value=diagram.operating_speed_rad_s)
        ws.cell(row=mrow + 1, column=col + 1, value=0.0)
        ws.cell(row=mrow + 2, column=col, value=diagram.operating_speed_rad_s)
        ws.cell(row=mrow + 2, column=col + 1, value=ymax)
        ws.cell(row=mrow + 3, column=col, value="forward critical speed").font = BOLD
        crit = a.critical_speed_rad_s or 0.0
        ws.cell(row=mrow + 4, column=col, value=crit)
        ws.cell(row=mrow + 4, column=col + 1, value=crit)
        ws.cell(row=mrow + 5, column=col, value="backward critical speed").font = BOLD
        back = a.backward_critical_speed_rad_s or 0.0
        ws.cell(row=mrow + 6, column=col, value=back)
        ws.cell(row=mrow + 6, column=col + 1, value=back)

        chart = ScatterChart()
        chart.title = f"Campbell: {case.architecture}, {case.constraint_set} ({which})"
        chart.style = 13
        chart.height, chart.width = 12.5, 19
        _axis_titles(chart, "spin speed [rad/s]", "|lambda| [rad/s]")
        chart.series.append(_line_series(ws, col, col + 2, row0 + 1, r1, "forward whirl (lower)", "E46C0A"))
        chart.series.append(_line_series(ws, col, col + 3, row0 + 1, r1, "backward whirl (lower)", "1F77B4",
                                         dash="dash"))
        chart.series.append(_line_series(ws, col, col + 1, row0 + 1, r1, "forward whirl (upper)", "C00000"))
        chart.series.append(_line_series(ws, col, col + 4, row0 + 1, r1, "backward whirl (upper)", "17BECF",
                                         dash="dash"))
        chart.series.append(_line_series(ws, col, col + 5, row0 + 1, r1, "1x line", "000000", dash="sysDot",
                                         width=12000))
        chart.series.append(_line_series(ws, col, col + 1, mrow + 1, mrow + 2,
                                         f"operating speed {diagram.operating_speed_rad_s:.1f} rad/s", "00A000"))
        chart.series.append(_line_series(ws, col, col + 1, mrow + 4, mrow + 4,
                                         f"forward critical speed {crit:.1f} rad/s", "C00000", marker="circle"))
        chart.series.append(_line_series(ws, col, col + 1, mrow + 6, mrow + 6,
                                         f"backward critical speed {back:.1f} rad/s", "1F77B4", marker="square"))
        chart.x_axis.scaling.min = 0
        chart.x_axis.scaling.max = float(diagram.speeds_rad_s[-1])
        chart.y_axis.scaling.min = 0
        chart.y_axis.scaling.max = float(np.ceil(ymax / 50.0) * 50.0)
        ws.add_chart(chart, _chart_anchor(k))
        for j in range(6):
            ws.column_dimensions[get_column_letter(col + j)].width = 14
        col += 8
    _chart_print_setup(ws, len(cases))
    return ws


def _write_response(wb, cases, points=240):
    ws = wb.create_sheet("Response")
    ws["A1"] = ("Unbalance response per case at the optimum (layout design where there is none): |r0|, |phi0| "
                "(eqs. 119-120) and |F_dyn| (eq. 122) against spin speed; log axes.")
    ws["A1"].font = BOLD
    row0 = _data_start_row(len(cases))
    col = 1
    for k, case in enumerate(cases):
        a = _case_analysis(case)
        curve = a.unbalance_response(points=points)
        which = _which(case)
        data = np.column_stack([curve.speeds_rad_s, np.abs(curve.displacement_m) * 1e3, np.abs(curve.tilt_rad) * 1e3,
                                np.abs(curve.dynamic_force_N) / 1e3])
        r1 = _data_block(ws, row0, col, f"{case.architecture} | {case.constraint_set} ({which})",
                         ["spin speed [rad/s]", "|r0| [mm]", "|phi0| [mrad]", "|F_dyn| [kN]"], data, "0.000")
        mrow = r1 + 2
        finite = data[:, 3][np.isfinite(data[:, 3]) & (data[:, 3] > 0)]
        lo = float(10 ** np.floor(np.log10(max(np.percentile(finite, 2), 1e-6))))
        hi = float(10 ** np.ceil(np.log10(np.percentile(finite, 99.5))))
        crit = a.critical_speed_rad_s or 0.0
        ws.cell(row=mrow, column=col, value="critical speed line").font = BOLD
        for m, y in enumerate((lo, hi)):
            ws.cell(row=mrow + 1 + m, column=col, value=crit)
            ws.cell(row=mrow + 1 + m, column=col + 1, value=y)
        ws.cell(row=mrow + 3, column=col, value="operating speed line").font = BOLD
        for m, y in enumerate((lo, hi)):
            ws.cell(row=mrow + 4 + m, column=col, value=a.operating_speed_rad_s)
            ws.cell(row=mrow + 4 + m, column=col + 1, value=y)
        chart = ScatterChart()
        chart.title = f"Unbalance response: {case.architecture}, {case.constraint_set} ({which})"
        chart.style = 13
        chart.height, chart.width = 12.5, 19
        _axis_titles(chart, "spin speed [rad/s]", "amplitude (log)")
        chart.series.append(_line_series(ws, col, col + 1, row0 + 1, r1, "|r0| [mm]", "1F77B4"))
        chart.series.append(_line_series(ws, col, col + 2, row0 + 1, r1, "|phi0| [mrad]", "7030A0"))
        chart.series.append(_line_series(ws, col, col + 3, row0 + 1, r1, "|F_dyn| [kN]", "C00000"))
        chart.series.append(_line_series(ws, col, col + 1, mrow + 1, mrow + 2, f"critical speed {crit:.1f} rad/s",
                                         "C00000", dash="dash", width=12000))
        chart.series.append(_line_series(ws, col, col + 1, mrow + 4, mrow + 5,
                                         f"operating speed {a.operating_speed_rad_s:.1f} rad/s", "00A000"))
        chart.y_axis.scaling.logBase = 10
        chart.y_axis.scaling.min = lo
        chart.y_axis.scaling.max = hi
        chart.x_axis.scaling.min = 0
        chart.x_axis.scaling.max = float(curve.speeds_rad_s[-1])
        ws.add_chart(chart, _chart_anchor(k))
        for j in range(4):
            ws.column_dimensions[get_column_letter(col + j)].width = 14
        col += 6
    _chart_print_setup(ws, len(cases))
    return ws


# --------------------------------------------------------------------------- inputs / provenance
def _write_inputs(wb, architectures, constraint_sets, provenance):
    ws = wb.create_sheet("Inputs")
    _landscape(ws)
    ws["A1"] = "Inputs and provenance"
    ws["A1"].font = TITLE
    r = 3
    ws.cell(row=r, column=1, value="Provenance").font = BOLD
    r += 1
    for key in ("tool", "created", "python", "casadi", "numpy", "solver", "starts_per_case", "workers"):
        if key in provenance:
            ws.cell(row=r, column=1, value=key)
            ws.cell(row=r, column=2, value=str(provenance[key]))
            r += 1
    for item in provenance.get("varied", []):
        ws.cell(row=r, column=1, value="varied")
        ws.cell(row=r, column=2, value=item)
        r += 1
    for k, v in provenance.get("solver_options", {}).items():
        ws.cell(row=r, column=1, value=f"solver option {k}")
        ws.cell(row=r, column=2, value=str(v))
        r += 1
    r += 1
    _header(ws, r, ("input file", "kind", "name", "SHA-256"))
    r += 1
    for item in provenance.get("inputs", []):
        for j, key in enumerate(("file", "kind", "name", "sha256")):
            ws.cell(row=r, column=1 + j, value=item[key])
        r += 1
    r += 1
    _header(ws, r, ("source file", "layout", "key", "value (SI)", "unit"))
    r += 1
    for arch in architectures:
        for key, value, unit in arch.inputs_table():
            for j, v in enumerate((arch.source, arch.name, key, value, unit)):
                ws.cell(row=r, column=1 + j, value=v)
            r += 1
        for key, value, unit in (("derived: fan mass after the loss (eq. 85)", arch.fan.mass_kg, "kg"),
                                 ("derived: eccentricity (eq. 103)", arch.fan.eccentricity_m, "m"),
                                 ("derived: Jp", arch.fan.polar_inertia_kg_m2, "kg m^2"),
                                 ("derived: Jt", arch.fan.transverse_inertia_kg_m2, "kg m^2")):
            for j, v in enumerate((arch.source, arch.name, key, value, unit)):
                ws.cell(row=r, column=1 + j, value=v)
            r += 1
    r += 1
    _header(ws, r, ("source file", "constraint set", "key", "value (SI)"))
    r += 1
    for cons in constraint_sets:
        for key, value in cons.flat():
            for j, v in enumerate((cons.source, cons.name, key, str(value) if isinstance(value, list) else value)):
                ws.cell(row=r, column=1 + j, value=v)
            r += 1
    _fit_columns(ws, {"A": 44, "B": 40, "C": 46, "D": 70, "E": 10})
    return ws


# --------------------------------------------------------------------------- entry points
def write_trade_workbook(study, path, embed_plots=False) -> str:
    """Write the trade-study workbook atomically; returns the path."""
    wb = Workbook()
    _write_summary(wb, study)
    _write_constraints(wb, study.cases)
    _write_design(wb, study.cases)
    _write_campbell(wb, study.cases)
    _write_response(wb, study.cases)
    _write_inputs(wb, study.architectures, study.constraint_sets, study.provenance)
    if embed_plots:
        _embed_plots(wb, study.cases)
    with atomic_path(path) as tmp:
        wb.save(tmp)
    return str(path)


def _embed_plots(wb, cases):
    """A 'Plots' sheet with the matplotlib Campbell and response figures of each case."""
    import io

    from openpyxl.drawing.image import Image

    from .plots import plot_campbell, plot_response

    ws = wb.create_sheet("Plots")
    ws["A1"] = "matplotlib figures per case (the same curves as the Campbell and Response sheets)"
    ws["A1"].font = BOLD
    row = 3
    for case in cases:
        a = _case_analysis(case)
        for j, fig in enumerate((plot_campbell(a.campbell()), plot_response(a.unbalance_response()))):
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=70)
            import matplotlib.pyplot as plt

            plt.close(fig)
            buf.seek(0)
            img = Image(buf)
            ws.add_image(img, f"{'A' if j == 0 else 'P'}{row}")
        ws.cell(row=row - 1, column=1, value=f"{case.architecture} | {case.constraint_set}").font = BOLD
        row += 32


def write_whatif_workbook(study, path) -> str:
    """Write the what-if workbook (WhatIf sheet, chart or colour-scaled grid, Constraints, Inputs)."""
    wb = Workbook()
    ws = wb.active
    ws.title = "WhatIf"
    axes = study.axes
    arch, cons = study.architecture, study.constraints
    ws["A1"] = (f"What-if: {arch.name} under '{cons.name}', varying " + " and ".join(a.key for a in axes))
    ws["A1"].font = TITLE
    ws["A2"] = ("Each row is one point, warm-started from its neighbour. Status other than 'optimal' means the "
                "row has no optimum (kept, never dropped). Multipliers: d objective / d limit, 0 when inactive.")
    ws["A2"].font = NOTE_FONT
    first = study.points[0].result
    obj_f, obj_u = display(1.0, first.objective_unit)
    constraint_names = [c.name for c in first.constraints if c.physical]
    cols = [f"{a.key} [{a.unit}]" for a in axes] + ["status", "IPOPT return status",
                                                    f"objective {first.objective_name} [{obj_u}]"]
    cols += [f"{v} [{DESIGN_DISPLAY[v][0]}]" for v in DESIGN_VARIABLES]
    for name in constraint_names:
        unit = next(c.unit for c in first.constraints if c.name == name)
        cols += [f"{name} [{display(1.0, unit)[1]}]", f"{name}: multiplier [{obj_u}/{display(1.0, unit)[1]}]"]
    hr = 4
    for cell in _header(ws, hr, cols):
        cell.alignment = WRAP
    _landscape(ws, f"{hr}:{hr}")
    ws.row_dimensions[hr].height = 60
    r = hr + 1
    for p in study.points:
        res = p.result
        row = [p.values[a.key] for a in axes] + [res.status, res.solver["return_status"],
                                                 res.objective_value * obj_f if res.optimal else None]
        row += [res.design[v] * DESIGN_DISPLAY[v][1] if res.design else None for v in DESIGN_VARIABLES]
        by_name = {c.name: c for c in res.constraints}
        for name in constraint_names:
            c = by_name.get(name)
            if c is None:
                row += [None, None]
                continue
            row += [_shown(c.value, c.unit)[0] if res.optimal else None,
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
        _axis_titles(chart, f"{axes[0].key} [{axes[0].unit}]", f"{first.objective_name} [{obj_u}]")
        chart.series.append(_line_series(ws, 1, obj_col, hr + 1, last, f"{first.objective_name} [{obj_u}]",
                                         "C00000"))
        charts = wb.create_sheet("Charts")
        charts["A1"] = f"What-if charts: {arch.name} under '{cons.name}' (data: sheet WhatIf)"
        charts["A1"].font = TITLE
        charts.add_chart(chart, "A3")
        # design variables relative to the layout design, on one chart
        rel_col0 = len(cols) + 2
        ws.cell(row=hr, column=rel_col0, value="design / layout design [-]").font = BOLD
        for k, v in enumerate(DESIGN_VARIABLES):
            ws.cell(row=hr, column=rel_col0 + 1 + k, value=f"{v} / layout").font = BOLD
            base = first.baseline_design[v]
            for i, p in enumerate(study.points):
                d = p.result.design
                ws.cell(row=hr + 1 + i, column=rel_col0 + 1 + k,
                        value=(d[v] / base) if d else None).number_format = "0.0000"
        chart2 = ScatterChart()
        chart2.title = "Design variables / layout design"
        chart2.style = 13
        chart2.height, chart2.width = 12, 18
        _axis_titles(chart2, f"{axes[0].key} [{axes[0].unit}]", "optimum / layout value [-]")
        palette = ["1F77B4", "FF7F0E", "2CA02C", "D62728", "9467BD", "8C564B", "E377C2"]
        for k, v in enumerate(DESIGN_VARIABLES):
            chart2.series.append(_line_series(ws, 1, rel_col0 + 1 + k, hr + 1, last, v, palette[k]))
        charts.add_chart(chart2, "A23")
        _landscape(charts)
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
        g.conditional_formatting.add(span, ColorScaleRule(start_type="min", start_color="63BE7B", mid_type="percentile",
                                                          mid_value=50, mid_color="FFEB84", end_type="max",
                                                          end_color="F8696B"))
        g.column_dimensions["A"].width = 28
    _write_constraints(wb, [p.result for p in study.points], title="Constraints")
    _write_inputs(wb, [arch], [cons], study.provenance)
    with atomic_path(path) as tmp:
        wb.save(tmp)
    return str(path)
