"""Campbell and Response sheets: native scatter charts at the top, their data below.

The reduced model's four whirl branches (eq. 115) and its response (eqs. 119-122), or the FE
rotor's damped modes up to the ceiling and its damped response, at the optimum of each case
(the layout design where there is none). The windmill band, where the case has one, is drawn
as an outline on the Campbell charts and two vertical lines on the response charts; criticals
above a chart's range are listed under it.
"""

from __future__ import annotations

import numpy as np
from openpyxl.chart import ScatterChart
from openpyxl.utils import get_column_letter

from ...units import RAD_S_TO_RPM
from .. import palette
from ..labels import label as quantity_label
from .common import (
    BOLD,
    axis_titles,
    case_analysis,
    chart_anchor,
    chart_print_setup,
    data_block,
    data_start_row,
    header,
    line_series,
    which,
)


def _vertical_line(ws, row, col, x, y0, y1, label):
    ws.cell(row=row, column=col, value=label).font = BOLD
    ws.cell(row=row + 1, column=col, value=float(x))
    ws.cell(row=row + 1, column=col + 1, value=float(y0))
    ws.cell(row=row + 2, column=col, value=float(x))
    ws.cell(row=row + 2, column=col + 1, value=float(y1))
    return row + 1, row + 2


def _band_outline(ws, row, col, band, top):
    """The windmill band as one series: up its low edge, across the top, down its high edge;
    returns the rows of its four points."""
    ws.cell(row=row, column=col, value="windmill band outline").font = BOLD
    for m, (x, y) in enumerate(((band[0], 0.0), (band[0], top), (band[1], top), (band[1], 0.0))):
        ws.cell(row=row + 1 + m, column=col, value=float(x))
        ws.cell(row=row + 1 + m, column=col + 1, value=float(y))
    return row + 1, row + 4


def write_reduced_campbell(wb, cases, points=121, bands=None):
    ws = wb.create_sheet("Campbell")
    ws["A1"] = ("Campbell diagram per case at the optimum (layout design where there is none): whirl frequency "
                "|lambda| of the four branches of eq. 115 against spin speed, with the 1x line. The upper branches "
                "(above 1000 rad/s) are off the charts' scale; their values are in the tables below. The windmill "
                "band, where the constraint set has one, is outlined in olive.")
    ws["A1"].font = BOLD
    row0 = data_start_row(len(cases))
    col = 1
    for k, case in enumerate(cases):
        a = case_analysis(case)
        diagram = a.campbell(points=points)
        state = which(case)
        lam = np.abs(diagram.whirl_rad_s)
        w = diagram.speeds_rad_s
        r1 = data_block(ws, row0, col, f"{case.architecture} | {case.constraint_set} ({state})",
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
        band = (bands or {}).get(id(case))
        y_top = float(np.ceil(ymax / 50.0) * 50.0)
        band_rows = _band_outline(ws, mrow + 8, col, band, y_top) if band is not None else None
        off = sorted(c for c in [*a.critical_speeds_rad_s, *a.backward_critical_speeds_rad_s]
                     if c > diagram.speeds_rad_s[-1])
        if off:
            ws.cell(row=mrow + 14, column=col, value="critical speeds above the chart: "
                    + ", ".join(f"{c:.1f} rad/s ({c * RAD_S_TO_RPM:,.0f} rpm)" for c in off))

        chart = ScatterChart()
        chart.title = f"Campbell: {case.architecture}, {case.constraint_set} ({state})"
        chart.style = 13
        chart.height, chart.width = 12.5, 19
        axis_titles(chart, "spin speed [rad/s]", "|lambda| [rad/s]", "0", "0")
        chart.series.append(line_series(ws, col, col + 2, row0 + 1, r1, "forward whirl (lower)", palette.mode(1)))
        chart.series.append(line_series(ws, col, col + 3, row0 + 1, r1, "backward whirl (lower)", palette.mode(1),
                                         dash="dash"))
        chart.series.append(line_series(ws, col, col + 1, row0 + 1, r1, "forward whirl (upper)", palette.mode(2)))
        chart.series.append(line_series(ws, col, col + 4, row0 + 1, r1, "backward whirl (upper)", palette.mode(2),
                                         dash="dash"))
        chart.series.append(line_series(ws, col, col + 5, row0 + 1, r1, "1x line", palette.SYNCHRONOUS,
                                         dash="sysDot", width=12000))
        chart.series.append(line_series(ws, col, col + 1, mrow + 1, mrow + 2,
                                         f"operating speed {diagram.operating_speed_rad_s:.1f} rad/s", palette.REDLINE))
        chart.series.append(line_series(ws, col, col + 1, mrow + 4, mrow + 4,
                                         f"forward critical speed {crit:.1f} rad/s", palette.CRITICAL, marker="circle"))
        chart.series.append(line_series(ws, col, col + 1, mrow + 6, mrow + 6,
                                        f"backward critical speed {back:.1f} rad/s", palette.CRITICAL,
                                        marker="square"))
        if band_rows is not None:
            chart.series.append(line_series(ws, col, col + 1, *band_rows, f"windmill band {band[0]:.0f}-{band[1]:.0f} "
                                            "rad/s", palette.WINDMILL_BAND, dash="dash", width=15000))
        chart.x_axis.scaling.min = 0
        chart.x_axis.scaling.max = float(diagram.speeds_rad_s[-1])
        chart.y_axis.scaling.min = 0
        chart.y_axis.scaling.max = y_top
        ws.add_chart(chart, chart_anchor(k))
        for j in range(6):
            ws.column_dimensions[get_column_letter(col + j)].width = 14
        col += 8
    chart_print_setup(ws, len(cases))
    return ws


def write_reduced_response(wb, cases, points=240, bands=None):
    """Reduced-model unbalance response per case, one chart per unit: |r0| [mm], |phi0| [mrad]
    and |F_dyn| [kN] against spin speed, log axes, with the critical and operating speeds and
    the windmill band's edges (``bands``: case -> (lo, hi)) marked."""
    ws = wb.create_sheet("Response")
    ws["A1"] = ("Unbalance response per case at the optimum (layout design where there is none), one chart per unit: "
                "|r0| [mm] and |phi0| [mrad] (eqs. 119-120), |F_dyn| [kN] (eq. 122), against spin speed; log axes; "
                "the windmill band's edges, where the constraint set has one, in olive.")
    ws["A1"].font = BOLD
    n_charts = 3 * len(cases)
    row0 = data_start_row(n_charts)
    col = 1
    units = (("|r0| [mm]", "fan displacement", palette.FAN), ("|phi0| [mrad]", "fan tilt", palette.FAN),
             ("|F_dyn| [kN]", "dynamic unbalance force", palette.UNBALANCE))
    for k, case in enumerate(cases):
        a = case_analysis(case)
        curve = a.unbalance_response(points=points)
        state = which(case)
        data = np.column_stack([curve.speeds_rad_s, np.abs(curve.displacement_m) * 1e3, np.abs(curve.tilt_rad) * 1e3,
                                np.abs(curve.dynamic_force_N) / 1e3])
        r1 = data_block(ws, row0, col, f"{case.architecture} | {case.constraint_set} ({state})",
                         ["spin speed [rad/s]", *(u[0] for u in units)], data, "0.000")
        mrow = r1 + 2
        crit = a.critical_speed_rad_s or 0.0
        band = (bands or {}).get(id(case))
        for i, (name, what, colour) in enumerate(units):
            values = data[:, 1 + i]
            finite = values[np.isfinite(values) & (values > 0)]
            lo = float(10 ** np.floor(np.log10(max(np.percentile(finite, 2), 1e-6))))
            hi = float(10 ** np.ceil(np.log10(np.percentile(finite, 99.5))))
            lines = [(crit, "critical speed", palette.CRITICAL),
                     (a.operating_speed_rad_s, "operating speed", palette.REDLINE)]
            if band is not None:
                lines += [(band[0], "windmill band low edge", palette.WINDMILL_BAND),
                          (band[1], "windmill band high edge", palette.WINDMILL_BAND)]
            chart = ScatterChart()
            chart.title = f"{what.capitalize()}: {case.architecture}, {case.constraint_set} ({state})"
            chart.style = 13
            chart.height, chart.width = 12.5, 19
            axis_titles(chart, "spin speed [rad/s]", f"{name} (log)", "0")
            chart.series.append(line_series(ws, col, col + 1 + i, row0 + 1, r1, name, colour))
            for x, label, line_colour in lines:
                rr = _vertical_line(ws, mrow, col, x, lo, hi, f"{label} line ({name})")
                mrow += 3
                chart.series.append(line_series(ws, col, col + 1, *rr, f"{label} {x:.1f} rad/s", line_colour,
                                                dash=None if label == "operating speed" else "dash", width=12000))
            chart.y_axis.scaling.logBase = 10
            chart.y_axis.scaling.min = lo
            chart.y_axis.scaling.max = hi
            chart.x_axis.scaling.min = 0
            chart.x_axis.scaling.max = float(curve.speeds_rad_s[-1])
            ws.add_chart(chart, chart_anchor(3 * k + i))
        for j in range(4):
            ws.column_dimensions[get_column_letter(col + j)].width = 14
        col += 6
    chart_print_setup(ws, n_charts)
    return ws




#: speeds of the FE Campbell sheet's curves
FE_CAMPBELL_POINTS = 61


def fe_campbell_diagram(case, points=FE_CAMPBELL_POINTS):
    """The damped FE Campbell diagram the Campbell sheet shows of a case (at its optimum, the layout
    design where there is none)."""
    return case_analysis(case).campbell(points=points)


def write_fe_campbell(wb, cases, bands, points=FE_CAMPBELL_POINTS, diagrams=None):
    """Damped FE Campbell diagram per case: every mode up to the ceiling, the 1x line, the FBO
    speed, the synchronous critical speeds and the windmill band (``bands``: case -> (lo, hi));
    ``diagrams``: id(case) -> its :func:`fe_campbell_diagram` at ``points``, where made already."""
    ws = wb.create_sheet("Campbell")
    ws["A1"] = ("Campbell diagram per case, FE rotor, at the optimum (layout design where there is none): damped whirl "
                "frequency of every mode up to the ceiling (2 x FBO speed) against spin speed, forward solid, backward "
                "dashed, with the 1x line; circles forward and squares backward synchronous critical speeds where a "
                "damped curve meets the 1x line, grey crosses the undamped ones when dampers move them (rpm and "
                "damping ratio in the tables below); the windmill band between the two olive lines.")
    ws["A1"].font = BOLD
    row0 = data_start_row(len(cases))
    col = 1
    for k, case in enumerate(cases):
        a = case_analysis(case)
        band = bands.get(id(case))
        d = (diagrams or {}).get(id(case))
        d = fe_campbell_diagram(case, points) if d is None else d
        d = type(d)(**{**d.__dict__, "windmill_band_rad_s": band})
        w = d.speeds_rad_s
        names = ["spin speed [rad/s]"] + [f"forward {j + 1} [rad/s]" for j in range(d.forward.shape[1])] + \
            [f"backward {j + 1} [rad/s]" for j in range(d.backward.shape[1])] + ["1x line [rad/s]"]
        data = np.column_stack([w, d.forward, d.backward, w])
        data = np.where(np.isfinite(data), data, np.nan)
        r1 = _nan_block(ws, row0, col, f"{case.architecture} | {case.constraint_set} ({which(case)})", names, data)
        top = float(d.ceiling_rad_s)
        mrow = r1 + 2
        fbo = _vertical_line(ws, mrow, col, d.operating_speed_rad_s, 0.0, top, "FBO speed line")
        mrow += 3
        band_rows = None
        if band is not None:
            band_rows = _band_outline(ws, mrow, col, band, top)
            mrow += 6
        crit_rows = {}
        damped = d.damped
        for j, head in enumerate(("critical speed [rad/s]" + (" damped" if damped else ""), "(same, on 1x)", "[rpm]",
                                  "mode", "zeta [-]", "undamped [rad/s]", "(same, on 1x)")):
            ws.cell(row=mrow, column=col + j, value=head).font = BOLD
        mrow += 1
        by_mode = {(c.whirl, c.index): c for c in a.damped_criticals}
        first_all = mrow
        for whirl in ("forward", "backward"):
            first_row = mrow
            for c in (c for c in a.critical_speeds if c.whirl == whirl):
                dc = by_mode.get((c.whirl, c.index))
                speed = c.speed_rad_s if dc is None else dc.speed_rad_s
                if speed is not None:
                    ws.cell(row=mrow, column=col, value=speed).number_format = "0.0"
                    ws.cell(row=mrow, column=col + 1, value=speed).number_format = "0.0"
                    ws.cell(row=mrow, column=col + 2, value=speed * RAD_S_TO_RPM).number_format = "#,##0"
                ws.cell(row=mrow, column=col + 3, value=f"{c.whirl} {c.index}"
                        + ("" if dc is None or dc.status == "tracked" else f" ({dc.status})"))
                if dc is not None and dc.damping_ratio is not None:
                    ws.cell(row=mrow, column=col + 4, value=dc.damping_ratio).number_format = "0.0000"
                ws.cell(row=mrow, column=col + 5, value=c.speed_rad_s).number_format = "0.0"
                ws.cell(row=mrow, column=col + 6, value=c.speed_rad_s).number_format = "0.0"
                mrow += 1
            if mrow > first_row:
                crit_rows[whirl] = (first_row, mrow - 1)
        undamped_rows = (first_all, mrow - 1) if damped and mrow > first_all else None
        chart = ScatterChart()
        chart.title = f"Campbell (FE): {case.architecture}, {case.constraint_set} ({which(case)})"
        chart.style = 13
        chart.height, chart.width = 12.5, 19
        axis_titles(chart, "spin speed [rad/s]", "whirl frequency [rad/s]", "0", "0")
        nf, nb = d.forward.shape[1], d.backward.shape[1]
        for j in range(nf):
            chart.series.append(line_series(ws, col, col + 1 + j, row0 + 1, r1, f"forward {j + 1}",
                                            palette.mode(j + 1)))
        for j in range(nb):
            chart.series.append(line_series(ws, col, col + 1 + nf + j, row0 + 1, r1, f"backward {j + 1}",
                                            palette.mode(j + 1), dash="dash"))
        chart.series.append(line_series(ws, col, col + 1 + nf + nb, row0 + 1, r1, "1x line", palette.SYNCHRONOUS,
                                        dash="sysDot", width=12000))
        chart.series.append(line_series(ws, col, col + 1, *fbo, f"FBO speed {d.operating_speed_rad_s:.1f} rad/s",
                                        palette.REDLINE))
        if band_rows is not None:
            chart.series.append(line_series(ws, col, col + 1, *band_rows, f"windmill band {band[0]:.0f}-{band[1]:.0f} "
                                            "rad/s", palette.WINDMILL_BAND, dash="dash", width=15000))
        for whirl, rows in crit_rows.items():
            shown = [ws.cell(row=r, column=col).value for r in range(rows[0], rows[1] + 1)]
            speeds = ", ".join(f"{w:.0f}" for w in shown if w is not None)
            chart.series.append(line_series(ws, col, col + 1, *rows, f"{whirl} criticals{' damped' if damped else ''} "
                                            f"({speeds} rad/s)", palette.CRITICAL,
                                            marker="circle" if whirl == "forward" else "square"))
        if undamped_rows is not None:
            chart.series.append(line_series(ws, col + 5, col + 6, *undamped_rows, "undamped criticals",
                                            palette.UNDAMPED_CRITICAL, marker="x"))
        chart.x_axis.scaling.min, chart.x_axis.scaling.max = 0, float(w[-1])
        chart.y_axis.scaling.min, chart.y_axis.scaling.max = 0, top
        chart.legend.position = "r"
        ws.add_chart(chart, chart_anchor(k))
        for j in range(len(names)):
            ws.column_dimensions[get_column_letter(col + j)].width = 13
        col += len(names) + 2
    chart_print_setup(ws, len(cases))
    return ws


def _nan_block(ws, row0, col, title, names, data):
    """Like data_block, but empty cells where a mode lies above the ceiling at that speed."""
    ws.cell(row=row0 - 1, column=col, value=title).font = BOLD
    header(ws, row0, names, col)
    for i, values in enumerate(data):
        for j, v in enumerate(values):
            if np.isfinite(v):
                ws.cell(row=row0 + 1 + i, column=col + j, value=float(v)).number_format = "0.00"
    return row0 + len(data)


def write_fe_response(wb, cases, bands, points=150):
    """Damped FE unbalance response per case, one chart per unit: amplitudes [mm] (fan orbit,
    bearing orbits) and forces [kN] (bearing forces, mount peak loads), log axes."""
    ws = wb.create_sheet("Response")
    ws["A1"] = ("Unbalance response per case, FE rotor (damped), at the optimum (layout design where there is none): "
                "left, orbits [mm]; right, forces [kN]; log axes; the forward critical speeds, the FBO speed and the "
                "windmill band marked.")
    ws["A1"].font = BOLD
    n_charts = 2 * len(cases)
    row0 = data_start_row(n_charts)
    col = 1
    for k, case in enumerate(cases):
        a = case_analysis(case)
        band = bands.get(id(case))
        curve = a.unbalance_response(points=points)
        bearings = list(curve.bearing_force_N)
        mm_cols = {"fan_orbit_m": curve.orbit_m * 1e3}
        mm_cols.update({f"bearing_{n}_deflection_m": v * 1e3 for n, v in curve.bearing_deflection_m.items()})
        kn_cols = {f"bearing_{n}_N": v / 1e3 for n, v in curve.bearing_force_N.items()}
        kn_cols.update({f"mount_{n}_N": v / 1e3 for n, v in curve.mount_peak_N.items()})
        names = (["spin speed [rad/s]"] + [f"{quantity_label(n)} [mm]" for n in mm_cols]
                 + [f"{quantity_label(n)} [kN]" for n in kn_cols])
        data = np.column_stack([curve.speeds_rad_s, *mm_cols.values(), *kn_cols.values()])
        r1 = data_block(ws, row0, col, f"{case.architecture} | {case.constraint_set} ({which(case)})", names, data,
                        "0.000")
        mrow = r1 + 2
        for unit_cols, offset, ylabel, kk in ((mm_cols, 1, "orbit [mm] (log)", 2 * k),
                                              (kn_cols, 1 + len(mm_cols), "force [kN] (log)", 2 * k + 1)):
            values = np.concatenate([v for v in unit_cols.values()])
            finite = values[np.isfinite(values) & (values > 0)]
            lo = float(10 ** np.floor(np.log10(max(np.percentile(finite, 1), 1e-6))))
            hi = float(10 ** np.ceil(np.log10(np.max(finite))))
            chart = ScatterChart()
            chart.title = f"{'Orbits' if offset == 1 else 'Forces'}: {case.architecture}, {case.constraint_set}"
            chart.style = 13
            chart.height, chart.width = 12.5, 19
            axis_titles(chart, "spin speed [rad/s]", ylabel, "0")
            for j, key in enumerate(unit_cols):
                chart.series.append(line_series(ws, col, col + offset + j, row0 + 1, r1, quantity_label(key),
                                                palette.quantity(key, bearings)))
            lines = [(c, "forward critical", palette.CRITICAL) for c in curve.critical_speeds_rad_s
                     if c <= curve.speeds_rad_s[-1]]
            lines.append((curve.operating_speed_rad_s, "FBO speed", palette.REDLINE))
            if band is not None:
                lines += [(band[0], "windmill band low edge", palette.WINDMILL_BAND),
                          (band[1], "windmill band high edge", palette.WINDMILL_BAND)]
            for x, what, colour in lines:
                rr = _vertical_line(ws, mrow, col, x, lo, hi, what)
                mrow += 3
                chart.series.append(line_series(ws, col, col + 1, *rr, f"{what} {x:.1f} rad/s", colour,
                                                dash=None if what == "FBO speed" else "dash", width=12000))
            chart.y_axis.scaling.logBase = 10
            chart.y_axis.scaling.min, chart.y_axis.scaling.max = lo, hi
            chart.x_axis.scaling.min, chart.x_axis.scaling.max = 0, float(curve.speeds_rad_s[-1])
            chart.legend.position = "r"
            ws.add_chart(chart, chart_anchor(kk))
        off = [c for c in curve.critical_speeds_rad_s if c > curve.speeds_rad_s[-1]]
        if off:
            ws.cell(row=mrow, column=col, value="forward criticals above the charts: "
                    + ", ".join(f"{c:.1f} rad/s" for c in off))
        for j in range(len(names)):
            ws.column_dimensions[get_column_letter(col + j)].width = 13
        col += len(names) + 2
    chart_print_setup(ws, n_charts)
    return ws
