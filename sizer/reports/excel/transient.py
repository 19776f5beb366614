"""The Transient sheet: the simulated blade-off event, its peaks and its history with charts."""

from __future__ import annotations

from openpyxl import Workbook
from openpyxl.chart import ScatterChart

from .common import BOLD, NOTE_FONT, TITLE, axis_titles, fit_columns, header, landscape, line_series, save
from .inputs import write_inputs

PALETTE = ("C00000", "1F77B4", "2CA02C", "FF7F0E", "7030A0", "8C564B", "17BECF")


def _unit(key):
    return ("mm", 1e3) if key.endswith("_m") else ("kN", 1e-3)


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
    header(ws, 4, ["peak", "value", "unit", "time [s]", "speed [rad/s]", "steady at redline", "peak / steady"])
    row = 5
    for key, pk in r.peaks.items():
        unit, f = _unit(key)
        steady = r.steady_redline.get(key)
        vals = [key, pk["value"] * f, unit, pk["time_s"], pk["speed_rad_s"], steady * f if steady else None,
                pk["value"] / steady if steady else None]
        for j, v in enumerate(vals):
            ws.cell(row=row, column=1 + j, value=v)
        row += 1
    for cross in r.crossing_peaks:
        row += 1
        lo, hi = cross["window_rad_s"]
        ws.cell(row=row, column=1, value=f"crossing the forward critical at {cross['critical_rad_s']:.1f} rad/s "
                f"(speeds {lo:.0f}-{hi:.0f} rad/s)").font = BOLD
        row += 1
        for key, pk in cross["peaks"].items():
            unit, f = _unit(key)
            for j, v in enumerate([key, pk["value"] * f, unit, pk["time_s"], pk["speed_rad_s"]]):
                ws.cell(row=row, column=1 + j, value=v)
            row += 1
    if r.event.limits:
        row += 1
        ws.cell(row=row, column=1, value="transient limits").font = BOLD
        row += 1
        for key, limit in r.event.limits.items():
            pk = r.peaks.get(key)
            if pk is None:
                continue
            unit, f = _unit(key)
            for j, v in enumerate([key, pk["value"] * f, unit, "limit", limit * f,
                                   "ok" if pk["value"] <= limit * (1 + 1e-9) else "EXCEEDED"]):
                ws.cell(row=row, column=1 + j, value=v)
            row += 1
    # decimated history
    from ...transient.simulation import decimate

    h = decimate(r.history, history_points)
    keys = ["t_s", "speed_rad_s", "fan_orbit_m"] + sorted(k for k in h if k.startswith("bearing_") and k.endswith("_N")) \
        + sorted(k for k in h if k.startswith("mount_"))
    r0 = row + 30
    ws.cell(row=r0 - 1, column=1, value=f"history ({len(h['t_s'])} samples, the envelope kept)").font = BOLD
    names = ["time [s]", "speed [rad/s]"] + [f"{k} [{_unit(k)[0]}]" for k in keys[2:]]
    header(ws, r0, names)
    for i in range(len(h["t_s"])):
        for j, k in enumerate(keys):
            f = 1.0 if k in ("t_s", "speed_rad_s") else _unit(k)[1]
            ws.cell(row=r0 + 1 + i, column=1 + j, value=h[k][i] * f)
    last = r0 + len(h["t_s"])
    load_cols = [j for j, k in enumerate(keys) if k not in ("t_s", "speed_rad_s", "fan_orbit_m")]
    for n, (xcol, xtitle, anchor) in enumerate(((1, "time after the release [s]", f"A{row + 2}"),
                                                (2, "speed [rad/s]", f"J{row + 2}"))):
        chart = ScatterChart()
        chart.title = f"loads against {'time' if xcol == 1 else 'speed'}"
        chart.style = 13
        chart.height, chart.width = 12, 17
        axis_titles(chart, xtitle, "load amplitude [kN] (log)")
        for c, j in enumerate(load_cols):
            chart.series.append(line_series(ws, xcol, 1 + j, r0 + 1, last, keys[j], PALETTE[c % len(PALETTE)],
                                            width=9000))
        chart.y_axis.scaling.logBase = 10
        chart.legend.position = "r"
        ws.add_chart(chart, anchor)
    fit_columns(ws, {"A": 34, "B": 14, "C": 8, "D": 12, "E": 14, "F": 18, "G": 14})
    return ws


def write_transient_workbook(result, path, architecture, constraints=None, provenance=None) -> str:
    wb = Workbook()
    wb.remove(wb.active)
    write_transient_sheet(wb, result)
    write_inputs(wb, [architecture], [constraints] if constraints is not None else [], provenance or {})
    return save(wb, path)
