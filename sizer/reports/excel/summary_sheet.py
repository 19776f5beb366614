"""The Summary sheet written from its rows (:mod:`.summary`): a column per case, the better value of a
constraint set's cases green, a value that comes from a resonance amber with the reason as its comment."""

from __future__ import annotations

from openpyxl.comments import Comment
from openpyxl.styles import Alignment
from openpyxl.utils import get_column_letter

from ...units import display
from .common import (
    AMBER_FILL,
    BETTER_FILL,
    BOLD,
    GROUP_FILL,
    HEADER_FILL,
    NOTE_FONT,
    RED_FILL,
    TITLE,
    fit_columns,
    landscape,
)


def _better(values, rule):
    nums = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if len(nums) != len(values) or len(nums) < 2 or rule is None:
        return None
    keyed = [abs(v) if rule == "abs_lower" else (-v if rule == "higher" else v) for v in nums]
    best = min(keyed)
    if sum(1 for k in keyed if abs(k - best) <= 1e-9 * max(1.0, abs(best))) != 1:
        return None
    return keyed.index(best)


#: width of a case's column [characters]
CASE_COLUMN_WIDTH = 26


def wrapped_lines(text: str, width: float) -> int:
    """Lines a wrapped cell of ``width`` characters needs for ``text`` (each of its lines wrapped)."""
    return sum(max(1, -(-len(line) // int(width))) for line in text.split("\n"))


def write_summary(wb, study, rows, notes, title=None):
    ws = wb.active
    ws.title = "Summary"
    cases = study.cases
    ws["A1"] = title or ("fbo-sizer trade study: fan blade-off sizing of "
                         + " vs ".join(a.name for a in study.architectures))
    ws["A1"].font = TITLE
    for i, text in enumerate(notes):
        cell = ws.cell(row=2 + i, column=1, value=text)
        cell.font = NOTE_FONT
        ws.merge_cells(start_row=2 + i, start_column=1, end_row=2 + i, end_column=2 + len(cases))
        cell.alignment = Alignment(wrap_text=True, vertical="top")
        ws.row_dimensions[2 + i].height = 13 * wrapped_lines(text, 61 + CASE_COLUMN_WIDTH * len(cases)) + 4
    header = 2 + len(notes) + 1
    # three header rows: constraint set, layout, and the case's status (red when it has no optimum)
    ws.cell(row=header, column=1, value="constraint set").font = BOLD
    ws.cell(row=header + 1, column=1, value="layout").font = BOLD
    ws.cell(row=header + 1, column=2, value="unit").font = BOLD
    ws.cell(row=header + 2, column=1, value="status").font = BOLD
    for j, case in enumerate(cases):
        for r, text in ((header, case.constraint_set), (header + 1, case.architecture), (header + 2, case.status)):
            cell = ws.cell(row=r, column=3 + j, value=text)
            cell.font = BOLD
            cell.fill = RED_FILL if r == header + 2 and not case.optimal else HEADER_FILL
            cell.alignment = Alignment(horizontal="center")
    for c in (1, 2):
        for r in range(header, header + 3):
            ws.cell(row=r, column=c).fill = HEADER_FILL
    groups_by_set = {}
    for j, case in enumerate(cases):
        groups_by_set.setdefault(case.constraint_set, []).append(j)
    r = header + 3
    current = None
    for group, label, unit, getter, better, fmt, flag in rows:
        if group != current:
            cell = ws.cell(row=r, column=1, value=group)
            cell.font = BOLD
            for c in range(1, 3 + len(cases)):
                ws.cell(row=r, column=c).fill = GROUP_FILL
            current = group
            r += 1
        ws.cell(row=r, column=1, value=label).alignment = Alignment(indent=1, vertical="top", wrap_text=True)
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
        lines = max((wrapped_lines(v, CASE_COLUMN_WIDTH) for v in values if isinstance(v, str)), default=1)
        if lines > 1:  # lists (binding limits, modes): let the row grow to show them whole
            ws.row_dimensions[r].height = 13 * lines + 2
        for cols in groups_by_set.values():
            idx = _better([values[j] for j in cols], better)
            if idx is not None:
                ws.cell(row=r, column=3 + cols[idx]).fill = BETTER_FILL
        for j, case in enumerate(cases if flag is not None else ()):
            why = flag(case) if values[j] is not None else None
            if why:             # a resonance: amber (over a "better" green), and why in its comment
                cell = ws.cell(row=r, column=3 + j)
                cell.fill = AMBER_FILL
                cell.comment = Comment(why, "fbo-sizer", width=420, height=140)
        r += 1
    ws.freeze_panes = ws.cell(row=header + 3, column=3)
    fit_columns(ws, {"A": 50, "B": 11})
    for j in range(len(cases)):
        ws.column_dimensions[get_column_letter(3 + j)].width = CASE_COLUMN_WIDTH
    ws.sheet_view.zoomScale = 90
    landscape(ws, f"{header}:{header + 2}")
    if len(cases) <= 2:           # a sizing's (or a pair's) columns fit a portrait page at a readable size
        ws.page_setup.orientation = "portrait"
    return ws
