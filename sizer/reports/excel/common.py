"""Styles, table and chart helpers shared by every sheet."""

from __future__ import annotations

from openpyxl.chart import Reference, Series
from openpyxl.chart.data_source import NumFmt
from openpyxl.chart.marker import Marker
from openpyxl.drawing.spreadsheet_drawing import AnchorMarker, TwoCellAnchor
from openpyxl.styles import Alignment, Font, PatternFill
from openpyxl.utils import get_column_letter

from ...units import display
from .._atomic import atomic_path
from ..labels import unit as quantity_unit

BOLD = Font(bold=True)
TITLE = Font(bold=True, size=14)
GROUP_FILL = PatternFill("solid", fgColor="DDEBF7")
HEADER_FILL = PatternFill("solid", fgColor="BDD7EE")
BETTER_FILL = PatternFill("solid", fgColor="C6EFCE")
RED_FILL = PatternFill("solid", fgColor="FFC7CE")
AMBER_FILL = PatternFill("solid", fgColor="FFEB9C")
NOTE_FONT = Font(italic=True, color="404040")
WRAP = Alignment(wrap_text=True, vertical="top")


def design_display(name: str) -> tuple[str, float]:
    """Display unit and factor of a design variable (or an inner radius) by its name."""
    return quantity_unit(name)


def design_names(case) -> list:
    """The case's design variables, then the derived inner radii."""
    return list(case.bounds) + [k for k in case.baseline_design if k not in case.bounds]


def shown(value, unit):
    if value is None:
        return None, display(1.0, unit)[1]
    v, u = display(value, unit)
    return float(v), u


def header(ws, row, names, col=1):
    """A row of bold, shaded column headers starting at ``col``; returns the cells."""
    cells = []
    for j, name in enumerate(names):
        cell = ws.cell(row=row, column=col + j, value=name)
        cell.font = BOLD
        cell.fill = HEADER_FILL
        cells.append(cell)
    return cells


def fit_columns(ws, widths):
    for col, width in widths.items():
        ws.column_dimensions[col].width = width


def landscape(ws, title_rows=None):
    ws.page_setup.orientation = "landscape"
    ws.page_setup.fitToWidth = 1
    ws.page_setup.fitToHeight = 0
    ws.sheet_properties.pageSetUpPr.fitToPage = True
    if title_rows:
        ws.print_title_rows = title_rows


def axis_titles(chart, x, y, x_format="General", y_format="General"):
    """Axis titles and the number format of each axis' labels (not linked to the data cells, whose
    format is for the table: an axis of speeds reads 200, not 200.000)."""
    chart.x_axis.title = x
    chart.y_axis.title = y
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    chart.x_axis.numFmt = NumFmt(formatCode=x_format, sourceLinked=False)
    chart.y_axis.numFmt = NumFmt(formatCode=y_format, sourceLinked=False)
    chart.legend.position = "b"


def line_series(ws, xcol, ycol, r0, r1, title, color=None, dash=None, marker=None, width=20000):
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


#: charts sit one below the other at the top of a sheet, each in a block of CHART_COLS x CHART_ROWS cells
#: (about a landscape page's shape) over CHART_SPAN of its rows; their data below
CHART_ROWS = 38
CHART_SPAN = 27
CHART_COLS = 8


def chart_anchor(k: int) -> TwoCellAnchor:
    """Chart k's cells: it is stretched over them (in every spreadsheet, whatever its font metrics),
    so that its print range holds it; the empty rows under it keep the next chart off its printed
    page, should the page be taller than the range."""
    top = 3 + k * CHART_ROWS          # a row into its block: its frame never touches the block above
    return TwoCellAnchor(_from=AnchorMarker(col=0, row=top), to=AnchorMarker(col=CHART_COLS, row=top + CHART_SPAN))


def data_start_row(n_charts: int) -> int:
    return 3 + n_charts * CHART_ROWS + 3


def chart_print_setup(ws, n_charts: int) -> None:
    """Print (and PDF) one chart per page: each chart's cells are a print range of their own, fitted
    to a landscape page; the data below the charts stay in the sheet, off the printed pages."""
    last_row = 2 + n_charts * CHART_ROWS
    col = get_column_letter(CHART_COLS)
    ws.print_area = [f"A{1 if k == 0 else 3 + k * CHART_ROWS}:{col}{2 + (k + 1) * CHART_ROWS}"
                     for k in range(n_charts)]
    landscape(ws)
    ws.page_setup.fitToHeight = 1
    ws.cell(row=last_row + 2, column=1, value="Chart data (one block per case):").font = BOLD
    ws.merge_cells(start_row=1, start_column=1, end_row=1, end_column=CHART_COLS)
    ws["A1"].alignment = Alignment(wrap_text=True, vertical="top")
    ws.row_dimensions[1].height = 15 * max(2, -(-len(str(ws["A1"].value or "")) // (CHART_COLS * 12)))


def which(case) -> str:
    return "optimum" if case.metrics is not None else "layout design"


def data_block(ws, row0, col, title, names, data, number_format) -> int:
    """A titled table of floats (chart data) at (row0, col); returns its last row."""
    ws.cell(row=row0 - 1, column=col, value=title).font = BOLD
    header(ws, row0, names, col)
    for i, values in enumerate(data):
        for j, v in enumerate(values):
            ws.cell(row=row0 + 1 + i, column=col + j, value=float(v)).number_format = number_format
    return row0 + len(data)


def case_analysis(case):
    return case.metrics if case.metrics is not None else case.baseline_metrics


def number_format(value: float) -> str:
    """The format of a number no writer gave one: three decimals, or three significant digits in
    scientific notation for the very large and the very small (SI inputs: 1.100E+08 N/m)."""
    if value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
        return "0.000E+00"
    return "#,##0.000"


#: sheets whose numbers are the inputs as the files give them, shown as given (General)
AS_GIVEN = ("Inputs",)


def save(wb, path) -> str:
    """Write the workbook atomically; every computed number a writer left in the General format
    gets :func:`number_format` (no cell shows a float's full precision)."""
    for ws in wb.worksheets:
        if ws.title in AS_GIVEN:
            continue
        # the cells written, not ws.iter_rows(): that makes an empty cell at every blank of the
        # sheet's rectangle (100,000 in the trade workbook, half of its save time)
        for cell in ws._cells.values():
            if isinstance(cell.value, float) and cell.number_format == "General":
                cell.number_format = number_format(cell.value)
    with atomic_path(path) as tmp:
        wb.save(tmp)
    return str(path)
