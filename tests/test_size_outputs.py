"""`sizer size -o DESIGN.xlsx --plots DIR` and `sizer analyze --design RESULT.json`.

One FE sizing (NSA-1HPT under constraints/min_shaft_mass.toml, one start: about 15 s) is run
once for the module, with its workbook, its plots and its --json. References:
* the workbook against that --json, display units undone (kN, mm, MN/m, kN s/m -> SI): rel 1e-9,
  only a unit factor between them; the row names are spelled out here, as a reader reads them;
* `sizer analyze --design` of that --json file against the sizing's own analysis of its optimum
  (`metrics`, the `sizer analyze --json` object at the optimum): the same rotor, so rel 1e-9; and
  against `sizer analyze` of a layout file with the optimum's values written into it (the
  design applied through the file instead of the --design path);
* bad output paths: exit 2 with one line, before any work (nothing written, no solve).
"""

from __future__ import annotations

import contextlib
import io
import json
import tomllib

import openpyxl
import pytest

from sizer import cli
from toml_writer import dumps

LAYOUT = "architectures/nsa_1hpt.toml"
SET = "constraints/min_shaft_mass.toml"
SIZE = ["size", LAYOUT, "-c", SET, "--starts", "1"]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TO_SI = {"kN": 1e3, "mm": 1e-3, "mrad": 1e-3, "MPa": 1e6, "MN/m": 1e6, "kN s/m": 1e3, "kg": 1.0, "-": 1.0,
         "rad/s": 1.0, "%": 1.0}
#: the Summary's and Design sheet's name and unit of each design variable, as a reader reads them
READABLE = {"shaft_a_outer_radius_m": ("shaft_a outer radius", "mm"), "shaft_a_wall_m": ("shaft_a wall", "mm"),
            "shaft_b_outer_radius_m": ("shaft_b outer radius", "mm"), "shaft_b_wall_m": ("shaft_b wall", "mm"),
            "bearing_rear_stiffness_N_per_m": ("rear bearing stiffness", "MN/m"),
            "bearing_front_stiffness_N_per_m": ("front bearing stiffness", "MN/m"),
            "bearing_span_m": ("bearing span", "mm"),
            "bearing_rear_damping_Ns_per_m": ("rear bearing damping", "kN s/m"),
            "bearing_front_damping_Ns_per_m": ("front bearing damping", "kN s/m"),
            "shaft_a_inner_radius_m": ("shaft_a inner radius", "mm"),
            "shaft_b_inner_radius_m": ("shaft_b inner radius", "mm")}
KINDS = ("campbell", "response", "modes", "bending_moment", "rotor")


def run_cli(argv, cwd):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main([str(a) for a in argv])
        except SystemExit as exc:
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def sized(repo_copy, tmp_path_factory):
    work = tmp_path_factory.mktemp("size_outputs")
    book, plots = work / "design.xlsx", work / "plots"
    rc, out, err = run_cli(SIZE + ["-o", book, "--plots", plots, "--json"], repo_copy)
    assert rc == 0, err
    data = json.loads(out)
    result = work / "result.json"
    result.write_text(out, encoding="utf-8")
    return {"json": data, "book": book, "wb": openpyxl.load_workbook(book), "plots": plots, "stderr": err,
            "result": result, "work": work}


def _summary(ws):
    layout_row = next(r for r in range(1, 40) if ws.cell(row=r, column=1).value == "layout")
    rows, group = {}, None
    for r in range(layout_row + 2, ws.max_row + 1):
        a, b, c = (ws.cell(row=r, column=k).value for k in (1, 2, 3))
        if a is None:
            continue
        if b is None and c is None:
            group = a
            continue
        rows[(group, a)] = (b, c)
    return layout_row, rows


def test_sizing_workbook_sheets_and_outputs_named(sized):
    assert sized["json"]["status"] == "optimal" and sized["json"]["verification"]["passed"]
    assert sized["wb"].sheetnames == ["Summary", "Constraints", "Design", "Campbell", "Response", "Inputs"]
    stem = "nsa_1hpt_min_shaft_mass"
    assert sorted(p.name for p in sized["plots"].iterdir()) == sorted(f"{stem}_{k}.png" for k in KINDS)
    for p in sized["plots"].iterdir():
        assert p.read_bytes().startswith(PNG_SIGNATURE) and p.stat().st_size > 10_000, p
    # stdout is the JSON alone; where the outputs went is on stderr
    assert f"Workbook: {sized['book']}" in sized["stderr"] and "plots: " in sized["stderr"]


def test_summary_equals_json_with_readable_names(sized):
    data, ws = sized["json"], sized["wb"]["Summary"]
    layout_row, rows = _summary(ws)
    assert [ws.cell(row=layout_row + k, column=3).value for k in (-1, 0, 1)] == ["min_shaft_mass", "NSA-1HPT",
                                                                                "optimal"]
    unit, value = rows[("Objective", "objective at the optimum")]
    assert value == pytest.approx(data["objective"]["value"], rel=1e-9)           # kg
    unit, value = rows[("Objective", "objective at the layout (thesis) design")]
    assert value == pytest.approx(data["objective"]["baseline_value"], rel=1e-9)
    group = "Design variables (layout -> optimum)"
    assert set(data["design"]) == set(READABLE)
    for key, (name, shown) in READABLE.items():
        for which, source in (("optimum", "design"), ("layout", "baseline_design")):
            unit, value = rows[(group, f"{name}: {which}")]
            assert unit == shown, key
            assert value * TO_SI[unit] == pytest.approx(data[source][key], rel=1e-9), (key, which)
    # no raw key (a unit in its name) as a row name
    assert not [label for _, label in rows if "_N_per_m" in label or label.endswith("_m") or "_m:" in label]
    group = "FBO loads at redline, FE (at the optimum)"
    metrics = data["metrics"]
    for b, v in metrics["bearings"].items():
        assert rows[(group, f"{b} bearing force")][1] * 1e3 == pytest.approx(v["force_N"], rel=1e-9)
        assert rows[(group, f"{b} bearing orbit |x|")][1] * 1e-3 == pytest.approx(v["deflection_m"], rel=1e-9)
    for m, v in metrics["mounts"].items():
        got = rows[(group, f"{m} mount load (peak |static| + |rotating|)")][1]
        assert got * 1e3 == pytest.approx(v["peak_N"], rel=1e-9)


def test_constraints_and_design_sheets_equal_json(sized):
    data, wb = sized["json"], sized["wb"]
    ws = wb["Constraints"]
    head = [ws.cell(row=4, column=j).value for j in range(1, ws.max_column + 1)]
    col = {h: j + 1 for j, h in enumerate(head)}
    listed = [r for r in range(5, ws.max_row + 1) if ws.cell(row=r, column=col["constraint"]).value]
    assert [ws.cell(row=r, column=col["constraint"]).value for r in listed] == [c["name"] for c in data["constraints"]]
    for r, c in zip(listed, data["constraints"]):
        unit = ws.cell(row=r, column=col["unit"]).value
        assert ws.cell(row=r, column=col["value"]).value * TO_SI[unit] == pytest.approx(c["value"], rel=1e-9,
                                                                                         abs=1e-12)
        assert (ws.cell(row=r, column=col["active"]).value == "yes") == c["active"]
    ws = wb["Design"]
    head = [ws.cell(row=3, column=j).value for j in range(1, 14)]
    assert head[2:5] == ["variable", "key", "unit"]
    seen = set()
    for r in range(4, ws.max_row + 1):
        key = ws.cell(row=r, column=4).value
        if key not in READABLE:
            continue
        name, unit = READABLE[key]
        assert ws.cell(row=r, column=3).value == name and ws.cell(row=r, column=5).value == unit
        optimum = ws.cell(row=r, column=11).value
        assert optimum * TO_SI[unit] == pytest.approx(data["design"][key], rel=1e-9), key
        seen.add(key)
    assert seen == set(READABLE)
    assert len(ws._images) == 1                     # the rotor at the layout and at the optimum


def test_campbell_lists_the_optimums_criticals(sized):
    data, ws = sized["json"], sized["wb"]["Campbell"]
    (cell,) = [c for row in ws.iter_rows() for c in row if isinstance(c.value, str)
               and c.value.startswith("critical speed [rad/s]")]
    crit = data["metrics"]["critical_speeds"]
    order = [c for c in crit if c["whirl"] == "forward"] + [c for c in crit if c["whirl"] == "backward"]
    undamped = [ws.cell(row=cell.row + 1 + k, column=cell.column + 5).value for k in range(len(order))]
    assert undamped == pytest.approx([c["speed_rad_s"] for c in order], rel=1e-12)


def test_every_number_formatted_and_each_chart_a_printed_page(sized):
    wb = sized["wb"]
    for ws in wb.worksheets:
        if ws.title == "Inputs":            # the inputs as the files give them
            continue
        general = [c.coordinate for row in ws.iter_rows() for c in row
                   if isinstance(c.value, float) and c.number_format == "General"]
        assert not general, (ws.title, general[:5])
    for title in ("Campbell", "Response"):
        ws = wb[title]
        ranges = [r for r in str(ws.print_area).split(",")]
        assert len(ranges) == len(ws._charts) >= 1, (title, ranges)
        for chart, text in zip(ws._charts, ranges):
            top, bottom = (int("".join(ch for ch in part if ch.isdigit())) for part in text.split("!")[1].split(":"))
            # the chart (0-based anchor rows) lies inside its print range (1-based rows)
            assert top <= chart.anchor._from.row + 1 and chart.anchor.to.row + 1 <= bottom, (title, text)
        assert ws.sheet_properties.pageSetUpPr.fitToPage and ws.page_setup.fitToHeight == 1


# ------------------------------------------------------------------------------- analyze --design
def _analyze(repo_copy, *argv):
    rc, out, err = run_cli(["analyze", *argv, "--json"], repo_copy)
    assert rc == 0, err
    return json.loads(out)


def _close(a, b, rel=1e-9):
    assert a == pytest.approx(b, rel=rel, abs=1e-12)


def _same_analysis(got, want):
    assert [(c["whirl"], c["index"]) for c in got["critical_speeds"]] == \
        [(c["whirl"], c["index"]) for c in want["critical_speeds"]]
    _close([c["speed_rad_s"] for c in got["critical_speeds"]], [c["speed_rad_s"] for c in want["critical_speeds"]])
    for key in ("orbit_m", "tilt_amplitude_rad"):
        _close(got["response"][key], want["response"][key])
    for b, v in want["bearings"].items():
        for key in ("stiffness_N_per_m", "damping_Ns_per_m", "force_N", "deflection_m"):
            _close(got["bearings"][b][key], v[key])
    for m, v in want["mounts"].items():
        _close(got["mounts"][m]["peak_N"], v["peak_N"])
    for s, v in want["stress"].items():
        _close(got["stress"][s]["max_von_mises_Pa"], v["max_von_mises_Pa"])
    _close(got["shaft_mass_kg"], want["shaft_mass_kg"])


def test_analyze_design_is_the_sizings_analysis_of_its_optimum(sized, repo_copy):
    data = sized["json"]
    got = _analyze(repo_copy, LAYOUT, "--design", sized["result"])
    assert got["design_source"] == str(sized["result"])
    assert set(got["design"]) == set(data["design"])
    for key, value in data["design"].items():
        _close(got["design"][key], value, rel=1e-12)
    _same_analysis(got, data["metrics"])
    # without --design: the layout's own design, and no source
    plain = _analyze(repo_copy, LAYOUT)
    assert plain["design_source"] is None
    for key, value in data["baseline_design"].items():
        _close(plain["design"][key], value, rel=1e-12)


def test_analyze_design_equals_the_layout_file_edited_to_it(sized, repo_copy, repo_root):
    """The optimum written into a copy of the layout file (radii, walls, span, stiffnesses, dampers)
    and analysed as a layout: the --design path applies the same design."""
    d = sized["json"]["design"]
    tree = tomllib.loads((repo_root / LAYOUT).read_text(encoding="utf-8"))
    for part in ("a", "b"):
        tree["shaft"][part]["outer_radius_m"] = d[f"shaft_{part}_outer_radius_m"]
        tree["shaft"][part]["inner_radius_m"] = d[f"shaft_{part}_outer_radius_m"] - d[f"shaft_{part}_wall_m"]
    tree["rotor"]["bearing_span_m"] = d["bearing_span_m"]
    for b in ("rear", "front"):
        tree["bearings"][f"{b}_stiffness_N_per_m"] = d[f"bearing_{b}_stiffness_N_per_m"]
        tree["bearings"][f"{b}_damping_Ns_per_m"] = d[f"bearing_{b}_damping_Ns_per_m"]
    edited = sized["work"] / "nsa_1hpt_at_its_optimum.toml"
    edited.write_text(dumps(tree), encoding="utf-8")
    rc, out, err = run_cli(["analyze", edited, "--json", "--no-warnings"], repo_copy)
    assert rc == 0, err
    _same_analysis(_analyze(repo_copy, LAYOUT, "--design", sized["result"]), json.loads(out))


def test_analyze_design_text_and_rotor_plot(sized, repo_copy):
    plots = sized["work"] / "analyze_plots"
    rc, out, err = run_cli(["analyze", LAYOUT, "--design", sized["result"], "--plots", plots], repo_copy)
    assert rc == 0, err
    assert f"Design: the design of {sized['result']}" in out
    d = sized["json"]["design"]
    line = next(x for x in out.splitlines() if x.strip().startswith("bearing span"))
    layout_mm, design_mm = (float(v.replace(",", "")) for v in line.split()[-3:-1])
    assert design_mm == pytest.approx(d["bearing_span_m"] * 1e3, abs=0.005)
    assert layout_mm == pytest.approx(sized["json"]["baseline_design"]["bearing_span_m"] * 1e3, abs=0.005)
    assert line.endswith("*")                    # the span moved
    assert (plots / "nsa_1hpt_rotor.png").read_bytes().startswith(PNG_SIGNATURE)


def test_analyze_design_on_the_reduced_model_is_refused(sized, repo_copy):
    for extra in (["--model", "reduced"], ["--convention", "thesis"]):
        rc, out, err = run_cli(["analyze", LAYOUT, "--design", sized["result"], *extra], repo_copy)
        assert rc == 2 and out == "" and err.count("\n") == 1 and "--design" in err and "Traceback" not in err
    rc, out, err = run_cli(["analyze", LAYOUT, "--design-from-other-layout"], repo_copy)
    assert rc == 2 and err.count("\n") == 1 and "--design" in err


# ------------------------------------------------------------------------------- bad output paths
@pytest.mark.parametrize("case", ["folder", "not-xlsx", "input", "plots-file"])
def test_bad_output_paths_refused_before_any_work(repo_copy, tmp_path, case):
    previous = tmp_path / "previous.xlsx"
    previous.write_bytes(b"the previous workbook\n")
    afile = tmp_path / "afile.txt"
    afile.write_text("x")
    extra, named = {"folder": (["-o", tmp_path], tmp_path), "not-xlsx": (["-o", tmp_path / "d.csv"], "d.csv"),
                    "input": (["-o", LAYOUT], LAYOUT), "plots-file": (["-o", previous, "--plots", afile], afile)}[case]
    rc, out, err = run_cli(SIZE + extra, repo_copy)
    assert rc == 2 and out == "", err
    assert err.count("\n") == 1 and str(named) in err and "Traceback" not in err
    assert previous.read_bytes() == b"the previous workbook\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile.txt", "previous.xlsx"]


def test_infeasible_sizing_writes_its_workbook_and_the_layout_drawing(repo_copy, tmp_path):
    """Reduced model (milliseconds): an infeasible set still gets its workbook (why, in the Summary)
    and its plots, the rotor drawn at the layout alone; the exit code stays 3."""
    book, plots = tmp_path / "infeasible.xlsx", tmp_path / "plots"
    rc, out, err = run_cli(["size", LAYOUT, "-c", "tests/data/reduced_sets/baseline.toml", "--model", "reduced",
                            "--set", "limits.bearing_front_N=1e-3", "-o", book, "--plots", plots], repo_copy)
    assert rc == 3, err
    assert f"Workbook: {book}" in out
    wb = openpyxl.load_workbook(book)
    layout_row, rows = _summary(wb["Summary"])
    assert wb["Summary"].cell(row=layout_row + 1, column=3).value == "infeasible"
    assert any(g.startswith("Why there is no optimum") for g, _ in rows)
    assert sorted(p.name for p in plots.iterdir()) == [f"nsa_1hpt_baseline_{k}.png" for k in
                                                       ("campbell", "response", "rotor")]
