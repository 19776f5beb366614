"""The Transient sheet: the simulated blade-off event, its peaks and its history with charts."""

from __future__ import annotations

from openpyxl import Workbook
from openpyxl.chart import ScatterChart
from openpyxl.drawing.spreadsheet_drawing import AnchorMarker, TwoCellAnchor
from openpyxl.utils import get_column_letter

from .. import palette
from ..labels import label as quantity_label
from ..labels import unit as quantity_unit
from .common import BOLD, NOTE_FONT, TITLE, axis_titles, fit_columns, header, landscape, line_series, save
from .inputs import write_inputs

#: rows each chart of the Transient sheet is stretched over (one printed page each)
TRANSIENT_CHART_ROWS = 28


def write_transient_sheet(wb, result, title="Transient", history_points=600):
    """Peaks (value, time, speed; against the steady redline response), the crossing of each
    forward critical, and a decimated history with a load-time and a load-speed chart."""
    ws = wb.create_sheet(title)
    landscape(ws)
    r = result
    prof = r.event.profile
    ws["A1"] = f"Blade-off transient: {r.architecture}"
    ws["A1"].font = TITLE
    desc = (f"{r.event.duration_s:g} s from the release; speed {prof.kind}"
            + (f" {prof.initial_rad_s:.1f} -> {prof.final_rad_s:.1f} rad/s" if prof.kind != "constant" else
               f" {prof.initial_rad_s:.1f} rad/s")
            + (f", tau {prof.time_constant_s:g} s" if prof.kind == "exponential" else "")
            + f"; fuse: {r.fuse_state}"
            + (f" at {r.fuse_break_time_s * 1e3:.3f} ms" if r.fuse_break_time_s is not None else "")
            + f"; reduced rotor: {r.basis}"
            + (f"; peaks move {100 * r.convergence['max_relative_change_of_peaks']:.3g} % with twice the modes and "
               "half the step" if r.convergence else ""))
    ws["A2"] = desc
    ws["A2"].font = NOTE_FONT
    header(ws, 4, ["peak", "key", "value", "unit", "time [s]", "speed [rad/s]", "steady at redline",
                   "peak / steady"])
    formats = (None, None, "#,##0.000", None, "0.0000", "0.0", "#,##0.000", "0.00")

    def put(row, values):
        for j, v in enumerate(values):
            cell = ws.cell(row=row, column=1 + j, value=v)
            if isinstance(v, float) and j < len(formats) and formats[j]:
                cell.number_format = formats[j]

    row = 5
    for key, pk in r.peaks.items():
        unit, f = quantity_unit(key)
        steady = r.steady_redline.get(key)
        put(row, [quantity_label(key), key, pk["value"] * f, unit, pk["time_s"], pk["speed_rad_s"],
                  steady * f if steady else None, pk["value"] / steady if steady else None])
        row += 1
    for cross in r.crossing_peaks:
        row += 1
        lo, hi = cross["window_rad_s"]
        ws.cell(row=row, column=1, value=f"crossing the forward critical at {cross['critical_rad_s']:.1f} rad/s "
                f"(speeds {lo:.0f}-{hi:.0f} rad/s)").font = BOLD
        row += 1
        for key, pk in cross["peaks"].items():
            unit, f = quantity_unit(key)
            put(row, [quantity_label(key), key, pk["value"] * f, unit, pk["time_s"], pk["speed_rad_s"]])
            row += 1
    if r.event.limits:
        row += 1
        ws.cell(row=row, column=1, value="transient limits").font = BOLD
        row += 1
        header(ws, row, ["limit on", "key", "peak", "unit", "limit", "verdict"])
        row += 1
        for key, limit in r.event.limits.items():
            pk = r.peaks.get(key)
            if pk is None:
                continue
            unit, f = quantity_unit(key)
            values = [quantity_label(key), key, pk["value"] * f, unit, limit * f,
                      "ok" if pk["value"] <= limit * (1 + 1e-9) else "EXCEEDED"]
            for j, v in enumerate(values):
                cell = ws.cell(row=row, column=1 + j, value=v)
                if isinstance(v, float):
                    cell.number_format = "#,##0.000"
            row += 1
    h = r.decimated(history_points)
    loads = sorted(k for k in h if k.startswith("bearing_") and k.endswith("_N")) + sorted(
        k for k in h if k.startswith("mount_"))
    keys = ["t_s", "speed_rad_s", "fan_orbit_m"] + loads
    r0 = row + 2 + 2 * TRANSIENT_CHART_ROWS + 2
    ws.cell(row=r0 - 1, column=1, value=f"history ({len(h['t_s'])} samples, the envelope kept)").font = BOLD
    names = ["time [s]", "speed [rad/s]"] + [f"{quantity_label(k)} [{quantity_unit(k)[0]}]" for k in keys[2:]]
    header(ws, r0, names)
    for i in range(len(h["t_s"])):
        for j, k in enumerate(keys):
            f = 1.0 if k in ("t_s", "speed_rad_s") else quantity_unit(k)[1]
            ws.cell(row=r0 + 1 + i, column=1 + j, value=float(h[k][i] * f)).number_format = (
                "0.00000" if k == "t_s" else "#,##0.000")
    last = r0 + len(h["t_s"])
    bearings = [k[len("bearing_"):-len("_N")] for k in loads if k.startswith("bearing_") and "_spring_" not in k]
    charts_row = row + 2
    for n, (xcol, xtitle, x_format) in enumerate(((1, "time after the release [s]", "0.0"),
                                                  (2, "speed [rad/s]", "0"))):
        chart = ScatterChart()
        chart.title = f"loads against {'time' if xcol == 1 else 'speed'}"
        chart.style = 13
        axis_titles(chart, xtitle, "load amplitude [kN] (log)", x_format, "#,##0")
        for k in loads:
            j = keys.index(k)
            chart.series.append(line_series(ws, xcol, 1 + j, r0 + 1, last, quantity_label(k),
                                            palette.quantity(k, bearings), dash="dash" if "_spring_" in k else None,
                                            width=9000))
        chart.y_axis.scaling.logBase = 10
        chart.legend.position = "r"
        top = charts_row + n * TRANSIENT_CHART_ROWS
        ws.add_chart(chart, TwoCellAnchor(_from=AnchorMarker(col=0, row=top - 1),
                                          to=AnchorMarker(col=8, row=top - 1 + TRANSIENT_CHART_ROWS - 2)))
    # printed: the tables, then each chart on a page of its own (the history stays in the sheet)
    ws.print_area = [f"A1:H{row}"] + [f"A{charts_row + n * TRANSIENT_CHART_ROWS}:H"
                                      f"{charts_row + (n + 1) * TRANSIENT_CHART_ROWS - 1}" for n in range(2)]
    ws.page_setup.fitToHeight = 1
    fit_columns(ws, {"A": 30, "B": 24, **{get_column_letter(c): 15 for c in range(3, 3 + len(keys))}})
    return ws


def write_transient_workbook(result, path, architecture, constraints=None, provenance=None) -> str:
    wb = Workbook()
    wb.remove(wb.active)
    write_transient_sheet(wb, result)
    write_inputs(wb, [architecture], [constraints] if constraints is not None else [], provenance or {})
    return save(wb, path)
