"""The numbers the reports show, read back and compared with the analysis they came from.

Issue 10: deliberately wrong Campbell and Response chart data, or wrong Summary rows
(stress, backward critical), passed the whole suite. Here every chart-source cell of the
Campbell and Response sheets, the Summary's critical-speed, bearing, mount and stress rows
and a few rows of the text report are compared with the analysis objects (``.frame()``) and
with ``sizer analyze --json``.

Cheap by construction: the FE ``analyze`` (ms) of the two shipped layouts and the reduced
model's analysis; the sheet writers are called directly on those results (the case objects
carry only what the writers read), so no sizing is run.

Tolerances: workbook cells are the floats written, so rel 1e-9 once the display unit is
undone (kN, mm, mrad, MPa; rpm = rad/s * 60 / (2 pi)). Text-report numbers are rounded to
their printed digits, so half a unit of the last printed digit.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from types import SimpleNamespace

import numpy as np
import openpyxl
import pytest
from openpyxl import Workbook

from sizer import cli
from sizer.analysis import analyze
from sizer.architecture import load_architecture
from sizer.reports.excel.curves import (
    write_fe_campbell,
    write_fe_response,
    write_reduced_campbell,
    write_reduced_response,
)
from sizer.reports.excel.summary import fe_rows, reduced_rows, write_summary
from sizer.reports.text import fe_analysis_report

REL = 1e-9
TO_RPM = 60.0 / (2.0 * math.pi)   # written out here, independent of sizer.units
LAYOUTS = ("architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml")
CAMPBELL_POINTS = 61    # write_fe_campbell's default
RESPONSE_POINTS = 150   # write_fe_response's default


def _analyze_json(workdir, layout, *extra):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(workdir), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(["analyze", layout, "--json", *extra])
    assert rc == 0, err.getvalue()
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def fe(repo_root, repo_copy):
    """layout -> (FE analysis, its `sizer analyze --json`)."""
    out = {}
    for layout in LAYOUTS:
        arch = load_architecture(repo_root / layout)
        out[layout] = (analyze(arch, model="fe"), _analyze_json(repo_copy, layout))
    return out


def _case(metrics, baseline_metrics, name, cons="baseline"):
    """What the sheet writers read of a trade-study case, filled from analyses (no sizing)."""
    return SimpleNamespace(
        architecture=name, constraint_set=cons, metrics=metrics, baseline_metrics=baseline_metrics,
        objective_name="shaft mass", objective_unit="kg", objective_value=metrics.shaft_mass_kg, bounds={},
        baseline_objective=baseline_metrics.shaft_mass_kg, optimal=True, verification=None, design={},
        baseline_design={}, active_constraints=[], baseline_feasible=True, status="optimal",
        solver={"return_status": "Solve_Succeeded", "iterations": 1, "solve_wall_time_s": 0.0,
                "converged_starts": 1, "starts": 1},
        windmill_side=None, branches=None, transient=None)


# ----------------------------------------------------------------------------- sheet readers
def _find(ws, text, col=None):
    """Every (row, col) whose cell value equals ``text``."""
    return [(c.row, c.column) for row in ws.iter_rows() for c in row
            if c.value == text and (col is None or c.column == col)]


def _block(ws, header_row, col):
    """The titled data block whose header starts at (header_row, col): (title, {name: column array})."""
    names = []
    j = col
    while ws.cell(row=header_row, column=j).value is not None:
        names.append(ws.cell(row=header_row, column=j).value)
        j += 1
    rows = []
    r = header_row + 1
    while any(ws.cell(row=r, column=col + k).value is not None for k in range(len(names))):
        rows.append([ws.cell(row=r, column=col + k).value for k in range(len(names))])
        r += 1
    data = np.array([[np.nan if v is None else float(v) for v in row] for row in rows])
    return ws.cell(row=header_row - 1, column=col).value, {n: data[:, k] for k, n in enumerate(names)}, r


def _blocks(ws):
    """title -> (columns, first row after the block, column) for every chart-data block."""
    return {t: (cols, end, c) for (r, c) in _find(ws, "spin speed [rad/s]")
            for t, cols, end in [_block(ws, r, c)]}


def _close(a, b, rel=REL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    np.testing.assert_allclose(a[ok], b[ok], rtol=rel, atol=0.0)


# ----------------------------------------------------------------------------- FE workbook
@pytest.fixture(scope="module")
def fe_book(fe, tmp_path_factory):
    """Campbell, Response and Summary sheets of two FE 'cases' (one per layout; the other layout's
    analysis stands in as the layout design so optimum and layout rows cannot be swapped unseen),
    saved and read back."""
    a1, a2 = fe[LAYOUTS[0]][0], fe[LAYOUTS[1]][0]
    cases = [_case(a1, a2, a1.architecture), _case(a2, a1, a2.architecture)]
    bands = {id(c): tuple(fe[lay][1]["windmill"]["band_rad_s"]) for c, lay in zip(cases, LAYOUTS)}
    wb = Workbook()
    study = SimpleNamespace(cases=cases, architectures=[SimpleNamespace(name=c.architecture) for c in cases])
    write_summary(wb, study, fe_rows(cases), [])
    write_fe_campbell(wb, cases, bands)
    write_fe_response(wb, cases, bands)
    path = tmp_path_factory.mktemp("report_values") / "fe.xlsx"
    wb.save(path)
    return openpyxl.load_workbook(path), cases, bands


def _title(case):
    return f"{case.architecture} | {case.constraint_set} (optimum)"


def test_fe_campbell_chart_data_equal_analysis(fe_book):
    wb, cases, bands = fe_book
    ws = wb["Campbell"]
    blocks = _blocks(ws)
    assert set(blocks) == {_title(c) for c in cases}
    for case in cases:
        cols, end, col = blocks[_title(case)]
        frame = case.metrics.campbell(points=CAMPBELL_POINTS).frame()
        _close(cols["spin speed [rad/s]"], frame["spin_speed_rad_s"])
        _close(cols["1x line [rad/s]"], frame["spin_speed_rad_s"])
        modes = [n for n in frame.columns if re.fullmatch(r"(forward|backward)_\d+_rad_s", n)]
        assert modes and len(cols) == len(modes) + 2
        for name in modes:
            whirl, j = name.split("_")[:2]
            _close(cols[f"{whirl} {j} [rad/s]"], frame[name])
        # the windmill band outline: up the low edge, across the top (the ceiling), down the high edge
        (r, c), = [rc for rc in _find(ws, "windmill band outline") if rc[1] == col]
        lo, hi = bands[id(case)]
        top = case.metrics.ceiling_rad_s
        got = [(ws.cell(row=r + 1 + m, column=c).value, ws.cell(row=r + 1 + m, column=c + 1).value) for m in range(4)]
        _close(np.array(got), np.array([(lo, 0.0), (lo, top), (hi, top), (hi, 0.0)]))


def test_fe_campbell_critical_speed_table_rad_s_and_rpm(fe_book, fe):
    wb, cases, _ = fe_book
    ws = wb["Campbell"]
    for case, layout in zip(cases, LAYOUTS):
        _, _, col = _blocks(ws)[_title(case)]
        (r, c), = [rc for rc in _find(ws, "critical speed [rad/s]") if rc[1] == col]
        assert ws.cell(row=r, column=c + 2).value == "[rpm]"
        table = []
        rr = r + 1
        while ws.cell(row=rr, column=c).value is not None:
            table.append([ws.cell(row=rr, column=c + k).value for k in range(4)])
            rr += 1
        want = fe[layout][1]["critical_speeds"]
        # forward first, then backward (the chart's two marker series)
        want = [x for x in want if x["whirl"] == "forward"] + [x for x in want if x["whirl"] == "backward"]
        assert [t[3] for t in table] == [f"{x['whirl']} {x['index']}" for x in want]
        _close([t[0] for t in table], [x["speed_rad_s"] for x in want])
        _close([t[1] for t in table], [x["speed_rad_s"] for x in want])
        _close([t[2] for t in table], [x["speed_rad_s"] * TO_RPM for x in want])
        _close([t[2] for t in table], [x["speed_rpm"] for x in want])


def test_fe_response_chart_data_equal_analysis(fe_book):
    wb, cases, bands = fe_book
    ws = wb["Response"]
    blocks = _blocks(ws)
    assert set(blocks) == {_title(c) for c in cases}
    for case in cases:
        cols, _, _ = blocks[_title(case)]
        frame = case.metrics.unbalance_response(points=RESPONSE_POINTS).frame()
        bearings, mounts = list(case.metrics.bearings), list(case.metrics.mounts)
        want = {"spin speed [rad/s]": frame["spin_speed_rad_s"], "fan orbit |r| [mm]": frame["fan_orbit_m"] * 1e3}
        for b in bearings:
            want[f"{b} bearing orbit |x| [mm]"] = frame[f"bearing_{b}_deflection_m"] * 1e3
            want[f"{b} bearing force [kN]"] = frame[f"bearing_{b}_force_N"] / 1e3
        for m in mounts:
            want[f"{m} mount load [kN]"] = frame[f"mount_{m}_peak_N"] / 1e3
        assert set(cols) == set(want)
        for name, values in want.items():
            _close(cols[name], values)


def test_fe_response_charts_one_unit_each(fe_book):
    """Two charts per case; the curves of a chart (series whose y data lie in a chart-data
    block) all have one unit in their column header: orbits [mm] or forces [kN]."""
    wb, cases, _ = fe_book
    ws = wb["Response"]
    charts = ws._charts
    assert len(charts) == 2 * len(cases)
    seen = set()
    for chart in charts:
        units = set()
        for s in chart.series:
            m = re.fullmatch(r"'?Response'?!\$([A-Z]+)\$(\d+):\$[A-Z]+\$(\d+)", s.yVal.numRef.f)
            assert m, s.yVal.numRef.f
            head = ws[f"{m.group(1)}{int(m.group(2)) - 1}"].value
            if isinstance(head, str) and head.endswith("]"):
                units.add(head.rsplit("[", 1)[1].rstrip("]"))
                seen.add(head)
        assert len(units) == 1, units
    assert any(h.endswith("[mm]") for h in seen) and any(h.endswith("[kN]") for h in seen)


def _summary_rows(ws):
    """(group, label, unit) -> [value per case column] of the Summary sheet."""
    layout_row = next(r for r in range(1, 40) if ws.cell(row=r, column=1).value == "layout")
    assert ws.cell(row=layout_row + 1, column=1).value == "status"         # the last header row
    rows, group = {}, None
    for r in range(layout_row + 2, ws.max_row + 1):
        a, b = ws.cell(row=r, column=1).value, ws.cell(row=r, column=2).value
        values = [ws.cell(row=r, column=c).value for c in range(3, ws.max_column + 1)]
        if a is None:
            continue
        if b is None and all(v is None for v in values):
            group = a
            continue
        key = (group, a, b)
        assert key not in rows, key
        rows[key] = values
    return rows


def _check_row(rows, group, label, unit, want):
    assert (group, label, unit) in rows, (group, label, unit)
    got = rows[(group, label, unit)]
    assert len(got) == len(want)
    for g, w in zip(got, want):
        if w is None:
            assert g is None, (label, unit, g)
        else:
            assert g == pytest.approx(w, rel=REL, abs=0.0), (group, label, unit)


def test_fe_summary_rows_equal_analyze_json(fe_book, fe):
    wb, cases, _ = fe_book
    rows = _summary_rows(wb["Summary"])
    jsons = [fe[layout][1] for layout in LAYOUTS]
    for which, order in (("at the optimum", (0, 1)), ("layout design", (1, 0))):
        js = [jsons[k] for k in order]
        g = f"Critical speeds, FE ({which})"
        for whirl, label, n in (("forward", "forward critical", 2), ("backward", "backward critical", 1)):
            for j in range(1, n + 1):
                speeds = [[x["speed_rad_s"] for x in d["critical_speeds"] if x["whirl"] == whirl] for d in js]
                want = [s[j - 1] if len(s) >= j else None for s in speeds]
                _check_row(rows, g, f"{label} {j}", "rad/s", want)
                _check_row(rows, g, f"{label} {j}", "rpm", [None if w is None else w * TO_RPM for w in want])
        g = f"FBO loads at redline, FE ({which})"
        for b in js[0]["bearings"]:
            _check_row(rows, g, f"{b} bearing force", "kN", [d["bearings"][b]["force_N"] / 1e3 for d in js])
            _check_row(rows, g, f"{b} bearing orbit |x|", "mm", [d["bearings"][b]["deflection_m"] * 1e3 for d in js])
        for m in js[0]["mounts"]:
            _check_row(rows, g, f"{m} mount load (peak |static| + |rotating|)", "kN",
                       [d["mounts"][m]["peak_N"] / 1e3 for d in js])
        for s in js[0]["stress"]:
            _check_row(rows, g, f"{s}: max von Mises (1x torque)", "MPa",
                       [d["stress"][s]["max_von_mises_Pa"] / 1e6 for d in js])
        _check_row(rows, g, "fan orbit |r|", "mm", [d["response"]["orbit_m"] * 1e3 for d in js])
        _check_row(rows, g, "fan tilt |phi|", "mrad", [d["response"]["tilt_amplitude_rad"] * 1e3 for d in js])
        _check_row(rows, g, "shaft mass", "kg", [d["shaft_mass_kg"] for d in js])


# ----------------------------------------------------------------------------- reduced model sheets
@pytest.fixture(scope="module")
def reduced_book(repo_root, tmp_path_factory):
    results = [analyze(load_architecture(repo_root / lay), "corrected", model="reduced") for lay in LAYOUTS]
    cases = [_case(results[0], results[1], results[0].architecture),
             _case(results[1], results[0], results[1].architecture)]
    wb = Workbook()
    study = SimpleNamespace(cases=cases, architectures=[SimpleNamespace(name=c.architecture) for c in cases])
    write_summary(wb, study, reduced_rows(cases), [])
    bands = {id(cases[0]): (90.0, 150.0)}   # the first case's set has a windmill band, the second's none
    write_reduced_campbell(wb, cases, bands=bands)
    write_reduced_response(wb, cases, bands=bands)
    path = tmp_path_factory.mktemp("report_values") / "reduced.xlsx"
    wb.save(path)
    return openpyxl.load_workbook(path), cases


def test_reduced_campbell_and_response_chart_data_equal_analysis(reduced_book):
    wb, cases = reduced_book
    camp, resp = _blocks(wb["Campbell"]), _blocks(wb["Response"])
    for case in cases:
        a = case.metrics
        cols, _, _ = camp[_title(case)]
        frame = a.campbell(points=121).frame()
        _close(cols["spin speed [rad/s]"], frame["spin_speed_rad_s"])
        _close(cols["1x line [rad/s]"], frame["spin_speed_rad_s"])
        for name in ("forward upper", "forward lower", "backward lower", "backward upper"):
            _close(cols[f"{name} [rad/s]"], frame[f"{name.replace(' ', '_')}_rad_s"])
        cols, _, _ = resp[_title(case)]
        frame = a.unbalance_response(points=240).frame()
        _close(cols["spin speed [rad/s]"], frame["spin_speed_rad_s"])
        _close(cols["|r0| [mm]"], np.abs(frame["displacement_m"]) * 1e3)
        _close(cols["|phi0| [mrad]"], np.abs(frame["tilt_rad"]) * 1e3)
        _close(cols["|F_dyn| [kN]"], np.abs(frame["dynamic_unbalance_force_N"]) / 1e3)


def test_reduced_campbell_marker_cells_equal_analysis(reduced_book):
    wb, cases = reduced_book
    ws = wb["Campbell"]
    for case in cases:
        a = case.metrics
        _, _, col = _blocks(ws)[_title(case)]
        for label, want in (("forward critical speed", a.critical_speed_rad_s),
                            ("backward critical speed", a.backward_critical_speed_rad_s),
                            ("operating speed line", a.operating_speed_rad_s)):
            (r, c), = [rc for rc in _find(ws, label) if rc[1] == col]
            assert ws.cell(row=r + 1, column=c).value == pytest.approx(want, rel=REL)


def test_reduced_summary_rows_equal_analyze_json(reduced_book, repo_copy):
    wb, _ = reduced_book
    rows = _summary_rows(wb["Summary"])
    jsons = [_analyze_json(repo_copy, lay, "--model", "reduced") for lay in LAYOUTS]
    for which, order in (("at the optimum", (0, 1)), ("layout design", (1, 0))):
        js = [jsons[k] for k in order]
        g = f"Critical speeds ({which})"
        for key, label in (("critical_speed_rad_s", "forward critical speed"),
                           ("backward_critical_speed_rad_s", "backward critical speed")):
            _check_row(rows, g, label, "rad/s", [d[key] for d in js])
            _check_row(rows, g, label, "rpm", [d[key] * TO_RPM for d in js])
        _check_row(rows, g, "critical speed / FBO speed", "-", [d["critical_speed_fraction_of_operating"] for d in js])
        g = f"FBO loads ({which}), signed"
        for case in ("static", "dynamic"):
            for key, label in (("bearing_front_N", "front bearing"), ("bearing_rear_N", "rear bearing"),
                               ("mount_front_N", "front mount"), ("mount_rear_N", "rear mount")):
                _check_row(rows, g, f"{label}, {case} unbalance", "kN", [d["loads"][case][key] / 1e3 for d in js])
        for part in ("a", "b"):
            _check_row(rows, g, f"part {part.upper()} von Mises (dynamic)", "MPa",
                       [d["shaft_stress"]["dynamic"][f"shaft_{part}_von_mises_Pa"] / 1e6 for d in js])
        _check_row(rows, g, "fan orbit r0", "mm", [d["response"]["displacement_m"] * 1e3 for d in js])
        _check_row(rows, g, "fan tilt phi0", "mrad", [d["response"]["tilt_rad"] * 1e3 for d in js])
        _check_row(rows, g, "shaft mass", "kg", [d["shaft_mass_kg"] for d in js])


# ----------------------------------------------------------------------------- text report
def _text_value(text, label):
    """The number in the value column of the row labelled ``label`` (the 2-space indented rows)."""
    m = re.search(rf"^  {re.escape(label)}\s+([-+]?[\d,]+\.?\d*) ", text, re.M)
    assert m, label
    return float(m.group(1).replace(",", ""))


def test_fe_text_report_rows_equal_json(fe):
    for layout in LAYOUTS:
        result, data = fe[layout]
        text = fe_analysis_report(result)
        for c in data["critical_speeds"]:
            label = f"{c['whirl']} {c['index']}"
            assert _text_value(text, label) == pytest.approx(c["speed_rad_s"], abs=0.005 + 1e-9)
            m = re.search(rf"^  {label}\s+[\d,.]+ rad/s  \(([\d,]+) rpm", text, re.M)
            assert abs(float(m.group(1).replace(",", "")) - c["speed_rad_s"] * TO_RPM) <= 0.5 + 1e-9
        assert _text_value(text, "FBO speed (redline)") == pytest.approx(data["operating_speed_rad_s"], abs=0.005)
        assert _text_value(text, "fan orbit |r|") == pytest.approx(data["response"]["orbit_m"] * 1e3, abs=5e-4)
        assert _text_value(text, "LP-shaft mass") == pytest.approx(data["shaft_mass_kg"], abs=0.005)
        for name, b in data["bearings"].items():
            m = re.search(rf"^  {name}\s+([-\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([-+\d.]+)$", text,
                          re.M)
            assert m, name
            assert float(m.group(4)) == pytest.approx(b["deflection_m"] * 1e3, abs=5e-4 + 1e-9)
            assert float(m.group(5)) == pytest.approx(b["force_N"] / 1e3, abs=0.005 + 1e-9)
        for name, s in data["stress"].items():
            m = re.search(rf"^  {name}\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)$", text, re.M)
            assert m, name
            assert float(m.group(3)) == pytest.approx(s["max_von_mises_Pa"] / 1e6, abs=0.05 + 1e-9)


def _series_titles(ws):
    return [[s.tx.v if s.tx.strRef is None else s.tx.strRef.f for s in chart.series] for chart in ws._charts]


def test_reduced_charts_draw_the_windmill_band(reduced_book):
    """The case whose set has a band gets it on both charts (cells and series); the other none."""
    wb, cases = reduced_book
    for sheet, per_case in (("Campbell", 1), ("Response", 3)):
        ws = wb[sheet]
        titles = _series_titles(ws)
        assert len(titles) == per_case * len(cases)
        for t in titles[:per_case]:
            assert any("windmill band" in x for x in t), (sheet, t)
        for t in titles[per_case:]:
            assert not any("windmill band" in x for x in t), (sheet, t)
    ws = wb["Campbell"]
    _, _, col = _blocks(ws)[_title(cases[0])]
    (r, c), = [rc for rc in _find(ws, "windmill band outline") if rc[1] == col]
    xs = [ws.cell(row=r + 1 + m, column=c).value for m in range(4)]
    assert xs == [90.0, 90.0, 150.0, 150.0]
    ws = wb["Response"]
    _, _, col = _blocks(ws)[_title(cases[0])]
    for label, x in (("windmill band low edge", 90.0), ("windmill band high edge", 150.0)):
        for unit in ("|r0| [mm]", "|phi0| [mrad]", "|F_dyn| [kN]"):
            (r, c), = [rc for rc in _find(ws, f"{label} line ({unit})") if rc[1] == col]
            assert ws.cell(row=r + 1, column=c).value == ws.cell(row=r + 2, column=c).value == x


def test_reduced_response_one_chart_per_unit(reduced_book):
    """Three charts per case, each drawing one data column: mm, mrad and kN never share an axis."""
    wb, cases = reduced_book
    ws = wb["Response"]
    assert len(ws._charts) == 3 * len(cases)
    for chart in ws._charts:
        heads = set()
        for s in chart.series:
            m = re.fullmatch(r"'?Response'?!\$([A-Z]+)\$(\d+):\$[A-Z]+\$(\d+)", s.yVal.numRef.f)
            head = ws[f"{m.group(1)}{int(m.group(2)) - 1}"].value
            if isinstance(head, str) and head.startswith("|"):
                heads.add(head)
        assert len(heads) == 1, heads


def test_fe_summary_windmill_rows_readable_and_equal_json(fe_book, fe):
    """The windmill-band maxima: readable row names (no raw keys), values and speeds as in the JSON."""
    wb, _, _ = fe_book
    rows = _summary_rows(wb["Summary"])
    names = {"fan_orbit_m": ("fan orbit |r|", "mm", 1e3), "fan_tilt_rad": ("fan tilt |phi|", "mrad", 1e3)}
    jsons = [fe[layout][1] for layout in LAYOUTS]
    for b in jsons[0]["bearings"]:
        names[f"bearing_{b}_N"] = (f"{b} bearing force", "kN", 1e-3)
        names[f"bearing_{b}_deflection_m"] = (f"{b} bearing orbit |x|", "mm", 1e3)
    for m in jsons[0]["mounts"]:
        names[f"mount_{m}_N"] = (f"{m} mount load", "kN", 1e-3)
    for which, order in (("at the optimum", (0, 1)), ("layout design", (1, 0))):
        js = [jsons[k]["windmill"] for k in order]
        g = f"Windmilling: largest damped response over the band ({which})"
        labels = [a for (grp, a, _) in rows if grp == g]
        assert not [a for a in labels if "_" in a], labels
        assert set(k for k in js[0] if k not in ("band_rad_s", "points", "refined_maxima", "unbounded_at_rad_s")) \
            == set(names)
        for key, (label, unit, f) in names.items():
            cells = rows[(g, label, unit)]
            for d, cell in zip(js, cells):
                if d[key]["value"] is None:         # an undamped critical in the band: no finite maximum
                    assert cell == "unbounded (undamped critical in the band)", (label, cell)
                else:
                    assert cell == pytest.approx(d[key]["value"] * f, rel=REL, abs=0.0), (g, label)
            _check_row(rows, g, f"{label}: at speed", "rad/s", [d[key]["speed_rad_s"] for d in js])
            _check_row(rows, g, f"{label}: at speed", "rad/s", [d[key]["speed_rad_s"] for d in js])


def test_reduced_campbell_lists_criticals_above_the_chart(reduced_book):
    wb, cases = reduced_book
    ws = wb["Campbell"]
    for case in cases:
        a = case.metrics
        _, _, col = _blocks(ws)[_title(case)]
        top = a.campbell(points=121).speeds_rad_s[-1]
        off = sorted(c for c in [*a.critical_speeds_rad_s, *a.backward_critical_speeds_rad_s] if c > top)
        notes = [ws.cell(row=r, column=c).value for r, c in
                 ((c.row, c.column) for row in ws.iter_rows() for c in row
                  if isinstance(c.value, str) and c.value.startswith("critical speeds above the chart"))
                 if c == col]
        assert off and len(notes) == 1
        listed = [float(x.split(" rad/s")[0]) for x in notes[0].split(": ", 1)[1].split(", ") if "rad/s" in x]
        assert listed == pytest.approx(off, abs=0.05)


def _series_values(wb, ref):
    """The numbers a chart series refers to ("'Sheet'!$A$10:$A$12")."""
    sheet, cells = ref.rsplit("!", 1)
    ws = wb[sheet.strip("'")]
    return [c.value for row in ws[cells.replace("$", "")] for c in row]


@pytest.mark.parametrize("sheet", ["Campbell", "Response"])
def test_marker_lines_stay_inside_the_plot_area(fe_book, sheet):
    """Every straight line a chart draws on top of its curves (the windmill band, the FBO speed,
    the critical speeds) lies inside the chart's axes, so no spreadsheet draws it past the plot
    area; and each axis has its limits set (none left to the application)."""
    wb, _, _ = fe_book
    checked = 0
    for chart in wb[sheet]._charts:
        x_axis, y_axis = chart.x_axis.scaling, chart.y_axis.scaling
        assert None not in (x_axis.min, x_axis.max, y_axis.min, y_axis.max)
        for s in chart.series:
            name = s.tx.v if s.tx.strRef is None else s.tx.strRef.f
            if not any(w in name for w in ("windmill band", "FBO speed", "critical")):
                continue
            xs, ys = _series_values(wb, s.xVal.numRef.f), _series_values(wb, s.yVal.numRef.f)
            assert all(x_axis.min <= x <= x_axis.max for x in xs), (name, xs, x_axis.min, x_axis.max)
            assert all(y_axis.min <= y <= y_axis.max for y in ys), (name, ys, y_axis.min, y_axis.max)
            checked += 1
    assert checked >= 2 * len(wb[sheet]._charts)     # the band and the FBO speed on every chart at least


#: matplotlib's tab10 (written out here) and black
TAB10 = {"1F77B4", "FF7F0E", "2CA02C", "D62728", "9467BD", "8C564B", "E377C2", "7F7F7F", "BCBD22", "17BECF"}


def _line_colour(series):
    props = series.graphicalProperties
    fill = props.line.solidFill if props.line is not None and props.line.solidFill is not None else None
    if fill is None and series.marker is not None and series.marker.graphicalProperties is not None:
        fill = series.marker.graphicalProperties.solidFill
    rgb = getattr(fill, "srgbClr", None)
    return str(getattr(rgb, "val", rgb) if rgb is not None else fill).upper()


def test_one_colour_per_quantity_in_every_chart_and_figure(fe_book):
    """tab10 (or black) everywhere; a quantity (the front bearing, the fan, the FBO speed...) has one
    colour in every chart of both sheets, a bearing's orbit the colour of its force, and the
    matplotlib response figure draws each curve in the colour the workbook gives it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_hex

    wb, cases, _ = fe_book
    seen = {}
    for sheet in ("Campbell", "Response"):
        for chart in wb[sheet]._charts:
            for s in chart.series:
                name = s.tx.v if s.tx.strRef is None else s.tx.strRef.f
                colour = _line_colour(s)
                assert colour in TAB10 | {"000000"}, (sheet, name, colour)
                quantity = re.sub(r" [\d.-]+ rad/s$| \(.*\)$", "", name)      # "FBO speed 448.9 rad/s"
                quantity = re.sub(r" (orbit \|x\||force)$", "", quantity) if "bearing" in quantity else quantity
                seen.setdefault(quantity, set()).add(colour)
    assert {"front bearing", "rear bearing", "fan orbit |r|", "front mount load", "FBO speed",
            "windmill band low edge"} <= set(seen), sorted(seen)
    assert all(len(c) == 1 for c in seen.values()), {q: c for q, c in seen.items() if len(c) > 1}
    assert len({next(iter(seen[q])) for q in ("front bearing", "rear bearing", "fan orbit |r|", "front mount load",
                                              "rear mount load", "FBO speed")}) == 6
    from sizer.reports.figures import response_figure

    fig = response_figure(cases[0].metrics.unbalance_response(points=40))
    try:
        drawn = {ln.get_label(): to_hex(ln.get_color()).lstrip("#").upper() for ax in fig.axes for ln in ax.get_lines()}
    finally:
        plt.close(fig)
    for label in ("fan orbit |r|", "front bearing force", "rear bearing force", "front mount load", "rear mount load"):
        quantity = label.removesuffix(" force") if "bearing" in label else label
        assert drawn[label] in seen[quantity], (label, drawn[label], seen[quantity])
    assert drawn["FBO speed"] in seen["FBO speed"]
