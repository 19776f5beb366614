"""Trade and what-if studies on the FE model.

References:
* the envelope theorem on a what-if sweep: the optimum is non-increasing in a relaxed upper
  limit and its slope is the reported multiplier (central differences, 2 %); each point equals
  an independent cold `sizer size --set` of it;
* the FE trade's --json against its workbook (display units undone, rel 1e-9), and the
  reduced model's answer re-checked on the FE rotor against a separate FE analysis of that
  design;
* the workbook opens in a real spreadsheet client: LibreOffice converts it to a PDF headless
  (one page at least per sheet), and the printed pages read back (poppler's pdftotext): each
  chart on a page of its own, the Summary's readable row names and the optimum of each case as
  the --json has it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import numpy as np
import openpyxl
import pytest

from sizer import load_architecture
from sizer.analysis import analyze_fe
from sizer.design import apply_design

KEY = "limits.bearing_front_deflection_m"
TO_SI = {"kN": 1e3, "mm": 1e-3, "kg": 1.0, "MPa": 1e6, "-": 1.0, "rad/s": 1.0, "mrad": 1e-3, "MN/m": 1e6}


@pytest.fixture(scope="module")
def sweep(repo_copy):
    import contextlib
    import io

    from sizer.cli import main

    out = io.StringIO()
    with contextlib.chdir(repo_copy), contextlib.redirect_stdout(out):
        rc = main(["whatif", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                   # below 4.4 mm of front-bearing room NSA-2HPT has no design under the baseline set
                   "--vary", f"{KEY}=4.4e-3:5.4e-3:6", "--json"])
    assert rc == 0
    return json.loads(out.getvalue())


def test_fe_sweep_is_monotone_and_its_slope_is_the_multiplier(sweep):
    assert sweep["model"] == "fe"
    pts = sweep["points"]
    assert all(p["status"] == "optimal" for p in pts)
    x = [p["values"][KEY] for p in pts]
    f = [p["objective"]["value"] for p in pts]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(f, f[1:]))
    checked = 0
    for i in range(1, len(pts) - 1):
        rows = [next(c for c in p["constraints"] if c["limit_key"] == KEY) for p in pts[i - 1:i + 2]]
        if not all(r["active"] for r in rows):
            continue
        slope = (f[i + 1] - f[i - 1]) / (x[i + 1] - x[i - 1])
        assert rows[1]["multiplier"] < 0 and slope < 0
        assert rows[1]["multiplier"] == pytest.approx(slope, rel=0.02)
        checked += 1
    assert checked == len(pts) - 2          # every interior point of the 6-point sweep


@pytest.mark.parametrize("i", [0, 5])
def test_fe_sweep_points_equal_cold_solves(sweep, run_main, in_repo, i):
    value = sweep["points"][i]["values"][KEY]
    rc, out, err = run_main(["size", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                             "--set", f"{KEY}={value!r}", "--json"])
    assert rc == 0, err
    assert json.loads(out)["objective"]["value"] == pytest.approx(sweep["points"][i]["objective"]["value"], rel=1e-6)


@pytest.fixture(scope="module")
def fe_trade(repo_copy, tmp_path_factory):
    """A two-case FE trade (both NSA layouts under baseline), workbook and --json."""
    import contextlib
    import io

    from sizer.cli import main

    path = tmp_path_factory.mktemp("fe_trade") / "fe.xlsx"
    out = io.StringIO()
    with contextlib.chdir(repo_copy), contextlib.redirect_stdout(out):
        rc = main(["trade", "architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml", "-c",
                   "constraints/baseline.toml", "-o", str(path), "--json"])
    assert rc == 0
    return {"json": json.loads(out.getvalue()), "wb": openpyxl.load_workbook(path), "path": path}


def test_fe_trade_json_and_reduced_comparison(fe_trade, repo_root):
    data = fe_trade["json"]
    assert data["model"] == "fe"
    assert [(c["architecture"], c["status"]) for c in data["cases"]] == [("NSA-1HPT", "optimal"),
                                                                          ("NSA-2HPT", "optimal")]
    assert all(c["verification"]["passed"] for c in data["cases"])
    reduced = {r["architecture"]: r for r in data["reduced"]}
    assert set(reduced) == {"NSA-1HPT", "NSA-2HPT"}
    r1 = reduced["NSA-1HPT"]
    assert r1["status"] == "optimal"
    check = r1["checked_on_fe"]
    # re-check it here: the reduced design analysed by the FE rotor
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    design = dict(arch.design("fe"), **{k: v for k, v in r1["design"].items() if k in arch.design("fe")})
    fe = analyze_fe(arch, rotor=apply_design(arch.rotor, arch.variables("fe"), design))
    rows = {c["name"]: c for c in check["constraints"]}
    assert rows["bearing_front_deflection_m (dynamic)"]["value"] == pytest.approx(fe.bearings["front"].deflection_m,
                                                                                  rel=1e-9)
    assert rows["fan_orbit_m"]["value"] == pytest.approx(fe.orbit_m, rel=1e-9)
    assert check["objective_on_fe"] == pytest.approx(fe.peak_mount_load_N, rel=1e-9)
    # the reduced model's optimum misses the FE front-bearing orbit limit
    assert "bearing_front_deflection_m (dynamic)" in check["missed"]
    assert check["worst_margin_percent"] < -20


def test_fe_workbook_matches_json(fe_trade):
    wb, data = fe_trade["wb"], fe_trade["json"]
    assert wb.sheetnames == ["Summary", "Constraints", "Design", "Campbell", "Response", "Reduced vs FE", "Inputs"]
    ws = wb["Summary"]
    labels = {ws.cell(row=r, column=1).value: r for r in range(1, ws.max_row + 1)}
    r = labels["objective at the optimum"]
    for j, case in enumerate(data["cases"]):
        assert ws.cell(row=r, column=3 + j).value * 1e3 == pytest.approx(case["objective"]["value"], rel=1e-9)
    assert [ws.cell(row=labels["passed"], column=3 + j).value for j in range(2)] == ["yes", "yes"]
    # the Design sheet draws each case's rotor (the layout above the optimum)
    assert len(wb["Design"]._images) == len(data["cases"])
    # every binding limit is listed with its value next to its limit
    text = ws.cell(row=labels["binding limits at the optimum (value / limit)"], column=4).value
    active = [c for c in data["cases"][1]["constraints"] if c["active"] and c["physical"]]
    assert text.count("\n") + 1 == len(active)
    for c in active:
        assert c["name"] in text
    # Constraints sheet: values in display units equal the JSON
    cs = wb["Constraints"]
    header = [cs.cell(row=4, column=j).value for j in range(1, cs.max_column + 1)]
    col = {h: j + 1 for j, h in enumerate(header)}
    seen = 0
    for row in range(5, cs.max_row + 1):
        layout, name = cs.cell(row=row, column=col["layout"]).value, cs.cell(row=row, column=col["constraint"]).value
        if layout is None:
            continue
        case = next(c for c in data["cases"] if c["architecture"] == layout)
        ref = next(c for c in case["constraints"] if c["name"] == name)
        unit = cs.cell(row=row, column=col["unit"]).value
        assert cs.cell(row=row, column=col["value"]).value * TO_SI[unit] == pytest.approx(ref["value"], rel=1e-9)
        seen += 1
    assert seen == sum(len(c["constraints"]) for c in data["cases"])
    # Campbell data: the criticals listed under each chart are the FE analysis's, damped (where the
    # damped curves meet the 1x line) and, beside them, undamped
    cam = wb["Campbell"]
    marks = sorted((c.column, c.row) for row in cam.iter_rows() for c in row
                   if isinstance(c.value, str) and c.value.startswith("critical speed [rad/s]"))
    assert len(marks) == 2           # one block per case, side by side
    col0, row0 = marks[0]
    metrics = data["cases"][0]["metrics"]
    n = len(metrics["critical_speeds"])
    listed = [cam.cell(row=row0 + 1 + k, column=col0).value for k in range(n)]
    undamped = [cam.cell(row=row0 + 1 + k, column=col0 + 5).value for k in range(n)]
    by_whirl = {w: [c for c in metrics["critical_speeds"] if c["whirl"] == w] for w in ("forward", "backward")}
    assert undamped == pytest.approx([c["speed_rad_s"] for c in by_whirl["forward"] + by_whirl["backward"]],
                                     rel=1e-12)
    damped = {(d["whirl"], d["index"]): d["speed_rad_s"] for d in metrics["damped_critical_speeds"]}
    expected = [damped[(c["whirl"], c["index"])] for c in by_whirl["forward"] + by_whirl["backward"]]
    assert [v for v in listed] == [pytest.approx(e, rel=1e-12) if e is not None else None for e in expected]
    # Reduced vs FE: the FE value of the reduced design's front orbit
    rv = wb["Reduced vs FE"]
    rows = [[rv.cell(row=r, column=j).value for j in range(1, 9)] for r in range(5, rv.max_row + 1)]
    hit = [r for r in rows if r[0] == "NSA-1HPT" and r[2] == "bearing_front_deflection_m (dynamic)"]
    assert len(hit) == 1
    red = next(r for r in data["reduced"] if r["architecture"] == "NSA-1HPT")
    ref = next(c for c in red["checked_on_fe"]["constraints"] if c["name"] == "bearing_front_deflection_m (dynamic)")
    assert hit[0][6] * 1e-3 == pytest.approx(ref["value"], rel=1e-9)
    assert hit[0][7] < 0 and np.isclose(hit[0][7], ref["margin_percent"])


def test_fe_workbook_records_the_options_of_each_model_run(fe_trade):
    """The FE cases ran with FE_IPOPT_OPTIONS (tol 1e-9), the reduced comparison with IPOPT_OPTIONS
    (tol 1e-10): the Inputs sheet gives each its own rows."""
    ws = fe_trade["wb"]["Inputs"]
    rows = {ws.cell(row=r, column=1).value: ws.cell(row=r, column=2).value for r in range(1, ws.max_row + 1)}
    assert rows["solver option ipopt.tol"] == "1e-09"
    assert rows["reduced model's solver option ipopt.tol"] == "1e-10"


def test_summary_counts_each_kind_of_solve_once(fe_trade):
    """The Solver group: starts run, converged and verified, the other solves by kind, the
    branches and every solve, each the --json solver value of its case (once "starts converged /
    run: 8 / 4")."""
    ws, data = fe_trade["wb"]["Summary"], fe_trade["json"]
    labels = {ws.cell(row=r, column=1).value: r for r in range(1, ws.max_row + 1)}
    keys = {"starts run (kept branch)": "starts", "starts converged": "converged_starts",
            "starts verified": "verified_starts", "branches": "branches",
            "NLP solves in all branches": "solves_all_branches",
            "solves with the windmill limits relaxed first": "relaxed_presolves"}
    for label, key in keys.items():
        if key == "relaxed_presolves" and not any(c["solver"][key] for c in data["cases"]):
            assert label not in labels          # a kind of solve no case took has no row
            continue
        assert [ws.cell(row=labels[label], column=3 + j).value for j in range(len(data["cases"]))] == \
            [c["solver"][key] for c in data["cases"]], label
    for c in data["cases"]:
        s = c["solver"]
        assert s["verified_starts"] <= s["converged_starts"] <= s["starts"] <= s["solves"] <= s["solves_all_branches"]


def _amber(cell) -> bool:
    return cell.fill is not None and str(cell.fill.fgColor.rgb).endswith("FFEB9C")


def test_resonance_flags_in_the_json_and_the_summary(fe_trade):
    """Every case's --json carries its flags (sizer/analysis/flags.py), and the Summary shows them:
    the group 'Flags' holds their messages, and each value a flag is behind is amber with the
    message as its comment; no other windmilling or transient value is amber. The thesis's
    NSA-1HPT layout has its undamped first critical inside the 90-150 rad/s band (126 rad/s), so
    its layout column's windmilling maxima are flagged (the 51 m fan orbit among them)."""
    ws, data = fe_trade["wb"]["Summary"], fe_trade["json"]
    cases = data["cases"]
    layout_row = next(r for r in range(1, 40) if ws.cell(row=r, column=1).value == "layout")
    cells, group = {}, None           # (group, label) -> [cell per case]
    for r in range(layout_row + 2, ws.max_row + 1):
        label = ws.cell(row=r, column=1).value
        row = [ws.cell(row=r, column=3 + j) for j in range(len(cases))]
        if label is not None and ws.cell(row=r, column=2).value is None and all(c.value is None for c in row):
            group = label
        elif label is not None:
            cells[(group, label)] = row
    flags_group = "Flags: values that come from a resonance (amber cells)"
    for j, case in enumerate(cases):
        for design, label in (("optimum", "at the optimum (its analysis and its blade-off transient)"),
                              ("layout", "at the layout design")):
            messages = [f["message"] for f in case["flags"] if f["design"] == design]
            assert cells[(flags_group, label)][j].value == ("\n".join(messages) or "none"), (case["architecture"],
                                                                                            design)
    one = next(j for j, c in enumerate(cases) if c["architecture"] == "NSA-1HPT")
    band = [f for f in cases[one]["flags"] if f["design"] == "layout" and f["kind"] == "critical_in_windmill_band"]
    assert len(band) == 1 and band[0]["mode"] == "forward 1" and 90.0 < band[0]["speed_rad_s"] < 150.0
    windmill_keys = [k for k in cases[one]["metrics"]["windmill"]
                     if k not in ("band_rad_s", "points", "refined_maxima", "unbounded_at_rad_s")]
    for j, case in enumerate(cases):
        for design, where in (("layout", "layout design"), ("optimum", "at the optimum")):
            flags = [f for f in case["flags"] if f["design"] == design and
                     any(a.startswith("windmill.") for a in f["applies_to"])]
            amber = [(label, row[j].comment.text) for (g, label), row in cells.items()
                     if g.startswith("Windmilling") and g.endswith(f"({where})") and _amber(row[j])]
            if flags:
                assert len(amber) == len(windmill_keys)           # each maximum, not the speed it is at
                assert all(text == "\n".join(f["message"] for f in flags) for _, text in amber)
            else:
                assert amber == [], (case["architecture"], design, amber)
    assert any(f["design"] == "layout" for f in cases[one]["flags"])
    for j, case in enumerate(cases):
        flags = [f for f in case["flags"] if f["kind"] == "transient_peak_at_crossing"]
        flagged = {a.rsplit(".", 1)[1] for f in flags for a in f["applies_to"]}
        amber = [row[j] for (g, label), row in cells.items() if g.startswith("Blade-off transient") and _amber(row[j])]
        # the peak, its ratio to the steady value and the crossing peak of each flagged key
        assert len(amber) == 3 * len(flagged), (case["architecture"], flagged)
        assert all(c.comment.text == "\n".join(f["message"] for f in flags) for c in amber)


def test_fe_workbook_converts_to_pdf(fe_trade, soffice, tmp_path):
    """The FE trade workbook (both layouts, the reduced-model comparison) renders in LibreOffice.
    It is this module's workbook rather than the no-argument study's: the same writer and sheets,
    without running the eight-case default study (about 100 s) a second time in CI."""
    book = tmp_path / "trade_study.xlsx"
    shutil.copyfile(fe_trade["path"], book)
    outdir = tmp_path / "pdf"
    outdir.mkdir()
    profile = (tmp_path / "lo-profile").as_uri()        # private profile: no lock shared with other runs
    proc = subprocess.run([soffice, f"-env:UserInstallation={profile}", "--headless", "--convert-to", "pdf",
                           "--outdir", str(outdir), str(book)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    pdf = outdir / "trade_study.pdf"
    assert pdf.is_file(), proc.stdout + proc.stderr
    assert pdf.stat().st_size > 10_000
    assert pdf.read_bytes()[:5] == b"%PDF-"
    pages = _page_texts(pdf)
    wb, data = fe_trade["wb"], fe_trade["json"]
    # at least one page per sheet: Summary, Constraints, Design, Campbell, Response, Reduced vs FE, Inputs
    assert len(pages) >= len(wb.sheetnames)
    # one chart per printed page, in the sheets' order: the topmost chart title of each page that has
    # one is a chart of its own (pdftotext also reads the text the page clips away: the top of the
    # next chart, below)
    titles = [_chart_title(ch) for name in ("Campbell", "Response") for ch in wb[name]._charts]
    assert len(titles) == 3 * len(data["cases"])           # a Campbell chart, an orbit and a force chart each
    flat = [" ".join(p.split()) for p in pages]
    topmost = [min((p.index(t), t) for t in titles if t in p)[1] for p in flat if any(t in p for t in titles)]
    assert topmost == titles
    # the printed Summary: readable row names, not raw keys, and the optimum as the --json has it
    summary = " ".join(flat[:next(k for k, p in enumerate(flat) if p.startswith("Constraints at the optimum"))])
    assert "rear bearing stiffness: optimum" in summary and "front bearing force" in summary
    assert "bearing_rear_stiffness_N_per_m" not in summary
    for case in data["cases"]:
        assert f"{case['objective']['value'] / 1e3:,.3f}" in summary, case["architecture"]


def _chart_title(chart) -> str:
    return "".join(run.t for p in chart.title.tx.rich.p for run in (p.r or []))


def _page_texts(pdf) -> list:
    """The text of each page of a PDF (poppler's pdftotext; pages end with a form feed)."""
    exe = shutil.which("pdftotext")
    if exe is None:
        if os.environ.get("SIZER_REQUIRE_SOFFICE") == "1":
            pytest.fail("SIZER_REQUIRE_SOFFICE=1 but pdftotext (poppler-utils) is not on PATH")
        pytest.skip("pdftotext (poppler-utils) is not on PATH: the rendered pages are not read")
    proc = subprocess.run([exe, "-layout", str(pdf), "-"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return [p for p in proc.stdout.split("\f") if p.strip()]
