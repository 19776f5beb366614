"""`sizer trade`: the study's Excel workbook and its --json contract.

The numbers are the reduced (thesis) model's: the module runs the study of the two shipped
layouts under the three reduced-model constraint sets (tests/data/reduced_sets, the
constraint files these checks were written against) with `--model reduced`. The
no-argument form (the FE model on constraints/*.toml) is checked at the end.

References used here:
* the workbook must reproduce the `--json` numbers of the same run once the display
  units are undone (kN, mm, MPa, MN/m -> SI), to rel 1e-9 (only a unit factor between
  them);
* every case of `sizer trade --json` must equal a separate `sizer size --json` of that
  case (same keys; objective to rel 1e-9);
* the Inputs sheet must carry the SHA-256 of each input file, computed here with hashlib.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import operator
import subprocess
import sys
import tomllib
from importlib.metadata import version as dist_version
from pathlib import Path

import openpyxl
import pandas as pd
import pytest

from sizer import cli

SHEETS = ["Summary", "Constraints", "Design", "Campbell", "Response", "Inputs"]
FE_SHEETS = ["Summary", "Constraints", "Design", "Campbell", "Response", "Reduced vs FE", "Inputs"]
N_CASES = 6  # 2 shipped layouts x 3 constraint sets (the first release's, in tests/data/reduced_sets)
N_SETS = 4  # constraints/*.toml: baseline, min_shaft_mass, transient, windmill_below

LAYOUT_FILES = ["architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml"]
REDUCED_SETS = "tests/data/reduced_sets"
SET_NAMES = ("baseline", "min_shaft_mass", "windmill_below")
#: the reduced-model study: both layouts x the three reduced-model sets
REDUCED_TRADE = ["trade", *LAYOUT_FILES, *(a for n in SET_NAMES for a in ("-c", f"{REDUCED_SETS}/{n}.toml")),
                 "--model", "reduced"]
GREEN = "C6EFCE"
#: the Summary's row name of each variable of the reduced model's design, as a reader reads it
READABLE_DESIGN = {"shaft_a_outer_radius_m": "shaft_a outer radius", "shaft_a_wall_m": "shaft_a wall",
                   "shaft_b_outer_radius_m": "shaft_b outer radius", "shaft_b_wall_m": "shaft_b wall",
                   "bearing_rear_stiffness_N_per_m": "rear bearing stiffness",
                   "bearing_front_stiffness_N_per_m": "front bearing stiffness", "bearing_span_m": "bearing span",
                   "shaft_a_inner_radius_m": "shaft_a inner radius", "shaft_b_inner_radius_m": "shaft_b inner radius"}

#: display unit -> factor to SI (independent of sizer.units.DISPLAY)
TO_SI = {"kN": 1e3, "kN m": 1e3, "mm": 1e-3, "mrad": 1e-3, "MPa": 1e6, "MN/m": 1e6, "kg": 1.0, "-": 1.0,
         "rad/s": 1.0, "%": 1.0}


def run_cli(argv, cwd):
    """sizer.cli.main in-process; (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main(argv)
        except SystemExit as exc:       # argparse errors
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def trade_run(repo_copy, tmp_path_factory):
    """The reduced-model study (inputs from the copy of the repository), written to a temp workbook, with --json."""
    path = tmp_path_factory.mktemp("trade") / "trade_study.xlsx"
    rc, out, err = run_cli(REDUCED_TRADE + ["-o", str(path), "--json"], repo_copy)
    assert rc == 0, err
    return {"path": path, "json": json.loads(out), "stderr": err}


@pytest.fixture(scope="module")
def wb(trade_run):
    return openpyxl.load_workbook(trade_run["path"])


@pytest.fixture(scope="module")
def cases(trade_run):
    return trade_run["json"]["cases"]


def _summary(ws):
    """Summary sheet -> (header row of layouts, {(group, label, unit): [value per case column]})."""
    layout_row = next(r for r in range(1, 30) if ws.cell(row=r, column=1).value == "layout")
    assert ws.cell(row=layout_row + 1, column=1).value == "status"         # the last header row
    ncols = ws.max_column
    rows = {}
    group = None
    for r in range(layout_row + 2, ws.max_row + 1):
        a, b = ws.cell(row=r, column=1).value, ws.cell(row=r, column=2).value
        values = [ws.cell(row=r, column=c).value for c in range(3, ncols + 1)]
        if a is None:
            continue
        if b is None and all(v is None for v in values):
            group = a
            continue
        rows.setdefault((group, a, b), []).append((r, values))
    return layout_row, rows


def _row(rows, group_prefix, label, unit):
    hits = [v for (g, a, b), v in rows.items() if g.startswith(group_prefix) and a == label and b == unit]
    assert len(hits) == 1 and len(hits[0]) == 1, (group_prefix, label, unit, hits)
    return hits[0][0]


# --------------------------------------------------------------------------- 1. structure
def test_reduced_run_sheets_and_cases(wb, cases, trade_run):
    assert wb.sheetnames == SHEETS
    assert set(trade_run["json"]) == {"model", "cases"}
    assert trade_run["json"]["model"] == "reduced"
    assert len(cases) == N_CASES
    pairs = {(c["architecture"], c["constraint_set"]) for c in cases}
    assert pairs == {(a, s) for a in ("NSA-1HPT", "NSA-2HPT")
                     for s in ("baseline", "min_shaft_mass", "windmill_below")}
    assert all(c["status"] == "optimal" for c in cases)
    assert "Traceback" not in trade_run["stderr"]


def _chart_title(chart) -> str:
    return "".join(run.t for p in chart.title.tx.rich.p for run in (p.r or []))


@pytest.mark.parametrize("sheet", ["Campbell", "Response"])
def test_native_chart_per_case(wb, cases, sheet):
    per_case = {"Campbell": 1, "Response": 3}[sheet]     # Response: one chart per unit (mm, mrad, kN)
    charts = wb[sheet]._charts
    assert len(charts) == per_case * N_CASES
    titles = [_chart_title(ch) for ch in charts]
    for c in cases:      # per_case charts per case, named after it
        tag = f"{c['architecture']}, {c['constraint_set']}"
        assert sum(tag in t for t in titles) == per_case, (tag, titles)
    # every chart draws from cells of its own sheet
    for ch in charts:
        assert len(ch.series) >= 3


def test_summary_one_column_per_case_and_frozen_panes(wb, cases):
    ws = wb["Summary"]
    layout_row, _ = _summary(ws)
    header = [ws.cell(row=layout_row, column=c).value for c in range(3, ws.max_column + 1)]
    sets = [ws.cell(row=layout_row - 1, column=c).value for c in range(3, ws.max_column + 1)]
    assert len(header) == N_CASES
    assert list(zip(header, sets)) == [(c["architecture"], c["constraint_set"]) for c in cases]
    assert [ws.cell(row=layout_row + 1, column=c).value for c in range(3, ws.max_column + 1)] == \
        [c["status"] for c in cases]
    # headers (constraint set, layout, status) and the label/unit columns stay in view
    assert ws.freeze_panes == f"C{layout_row + 2}"


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _flat(tree, prefix=""):
    for k, v in tree.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from _flat(v, key + ".")
        else:
            yield key, v


def test_inputs_sheet_keys_hashes_version_solver(wb, repo_root):
    ws = wb["Inputs"]
    cells = [[c for c in row] for row in ws.iter_rows(values_only=True)]
    flat_text = {str(v) for row in cells for v in row if v is not None}

    # SHA-256 of every input file, computed independently
    files = [repo_root / "architectures" / "nsa_1hpt.toml", repo_root / "architectures" / "nsa_2hpt.toml"]
    files += sorted((repo_root / REDUCED_SETS).glob("*.toml"))
    assert len(files) == 5
    for f in files:
        digest = _sha256(f)
        rows = [row for row in cells if digest in row]
        assert len(rows) == 1, f
        assert any(isinstance(v, str) and v.replace("\\", "/").endswith(f"{f.parent.name}/{f.name}")
                   for v in rows[0]), rows[0]

    # every layout key of each layout file with its value (SI, as in the file)
    by_layout = {}
    for row in cells:
        if len(row) >= 4 and row[1] in ("NSA-1HPT", "NSA-2HPT") and isinstance(row[2], str):
            by_layout.setdefault(row[1], {})[row[2]] = row[3]
    for name, fname in (("NSA-1HPT", "nsa_1hpt.toml"), ("NSA-2HPT", "nsa_2hpt.toml")):
        tree = tomllib.loads((repo_root / "architectures" / fname).read_text(encoding="utf-8"))
        keys = dict(_flat(tree))
        assert "rotor.bearing_span_m" in keys and "mounts.L7_m" in keys
        for key, value in keys.items():
            assert key in by_layout[name], (name, key)
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                assert by_layout[name][key] == pytest.approx(value, rel=1e-12), (name, key)
            elif isinstance(value, list):            # a list cell holds its text
                assert by_layout[name][key] == str(value), (name, key)
            else:
                assert by_layout[name][key] == value, (name, key)

    # tool version (from the installed distribution's metadata) and the IPOPT options
    assert f"fbo-sizer {dist_version('fbo-sizer')}" in flat_text
    from sizer.sizing.problem import IPOPT_OPTIONS

    opt_rows = {row[0]: row[1] for row in cells if isinstance(row[0], str) and row[0].startswith("solver option")}
    for k, v in IPOPT_OPTIONS.items():
        match = [label for label in opt_rows if label.endswith(k)]
        assert len(match) == 1, k
        assert str(opt_rows[match[0]]) == str(v), k
    assert "ipopt.tol" in " ".join(opt_rows)


# --------------------------------------------------------------------------- 2. workbook == JSON
def test_summary_values_equal_json(wb, cases):
    _, rows = _summary(wb["Summary"])
    obj_row = [v for (g, a, b), v in rows.items() if a == "objective at the optimum"]
    assert len(obj_row) == 1
    _, obj_vals = obj_row[0][0]
    for j, c in enumerate(cases):
        unit_shown = {"N": "kN", "kg": "kg"}[c["objective"]["unit"]]
        assert obj_vals[j] * TO_SI[unit_shown] == pytest.approx(c["objective"]["value"], rel=1e-9)

    design_keys = list(cases[0]["design"])
    assert set(design_keys) == set(READABLE_DESIGN)
    for key in design_keys:
        unit = "MN/m" if "stiffness" in key else "mm"
        _, vals = _row(rows, "Design variables", f"{READABLE_DESIGN[key]}: optimum", unit)
        _, base = _row(rows, "Design variables", f"{READABLE_DESIGN[key]}: layout", unit)
        for j, c in enumerate(cases):
            assert vals[j] * TO_SI[unit] == pytest.approx(c["design"][key], rel=1e-9), (key, j)
            assert base[j] * TO_SI[unit] == pytest.approx(c["baseline_design"][key], rel=1e-9), (key, j)

    _, wcr = _row(rows, "Critical speeds (at the optimum)", "forward critical speed", "rad/s")
    _, wcr_rpm = _row(rows, "Critical speeds (at the optimum)", "forward critical speed", "rpm")
    for j, c in enumerate(cases):
        assert wcr[j] == pytest.approx(c["metrics"]["critical_speed_rad_s"], rel=1e-9)
        assert wcr_rpm[j] == pytest.approx(c["metrics"]["critical_speed_rad_s"] * 60 / (2 * math.pi), rel=1e-9)


def test_summary_matches_pandas(wb, trade_run):
    """pandas.read_excel sees the same cells as openpyxl (no formulas, no cached-value gaps)."""
    df = pd.read_excel(trade_run["path"], sheet_name="Summary", header=None)
    ws = wb["Summary"]
    hits = df.index[df[0] == "objective at the optimum"].tolist()
    assert len(hits) == 1
    r = hits[0]
    got = df.iloc[r, 2:2 + N_CASES].astype(float).tolist()
    want = [ws.cell(row=r + 1, column=3 + j).value for j in range(N_CASES)]
    assert got == pytest.approx(want, rel=1e-12)


def test_constraints_sheet_equals_json(trade_run, cases):
    df = pd.read_excel(trade_run["path"], sheet_name="Constraints", header=3)
    for col in ("layout", "constraint set", "constraint", "value", "lower", "upper", "unit", "margin %",
                "active", "d objective / d limit", "multiplier unit", "limit key"):
        assert col in df.columns, col
    assert len(df) == sum(len(c["constraints"]) for c in cases)
    for c in cases:
        part = df[(df["layout"] == c["architecture"]) & (df["constraint set"] == c["constraint_set"])]
        assert list(part["constraint"]) == [x["name"] for x in c["constraints"]]
        obj_shown = {"N": "kN", "kg": "kg"}[c["objective"]["unit"]]
        for (_, row), x in zip(part.iterrows(), c["constraints"]):
            f = TO_SI[row["unit"]]
            where = (c["architecture"], c["constraint_set"], x["name"])
            assert row["value"] * f == pytest.approx(x["value"], rel=1e-9, abs=1e-12), where
            for bound in ("lower", "upper"):
                if x[bound] is None:
                    assert pd.isna(row[bound]), where
                else:
                    assert row[bound] * f == pytest.approx(x[bound], rel=1e-9), where
            assert row["margin %"] == pytest.approx(x["margin_percent"], rel=1e-9, abs=1e-12), where
            assert (row["active"] == "yes") == x["active"], where
            num, den = row["multiplier unit"].split("/", 1)
            assert num == obj_shown and den == row["unit"], where
            # d obj/d limit [shown] = d obj/d limit [SI] * (limit factor / objective factor)
            mult_si = row["d objective / d limit"] * TO_SI[num] / TO_SI[den]
            assert mult_si == pytest.approx(x["multiplier"], rel=1e-9, abs=1e-15), where
            # an empty string is an empty cell in Excel
            assert (None if pd.isna(row["limit key"]) else row["limit key"]) == (x["limit_key"] or None), where
    # the check is not vacuous: some active constraint carries a non-zero multiplier
    assert any(x["active"] and abs(x["multiplier"]) > 0 for c in cases for x in c["constraints"])


# --------------------------------------------------------------------------- 3. better layout in green
def _is_green(cell) -> bool:
    return cell.fill is not None and cell.fill.fill_type == "solid" and str(cell.fill.fgColor.rgb).endswith(GREEN)


def test_better_layout_highlighted(wb, cases):
    ws = wb["Summary"]
    _, rows = _summary(ws)
    sets = {}
    for j, c in enumerate(cases):
        sets.setdefault(c["constraint_set"], []).append(j)
    assert all(len(v) == 2 for v in sets.values())
    checked = 0
    for (group, label, unit), entries in rows.items():
        for r, values in entries:
            if unit == "kN" and "unbalance" in label:
                key = abs                              # signed loads: smaller magnitude is better
            elif label in ("shaft mass", "part A von Mises (dynamic)"):
                key = float                            # lower is better
            elif label.startswith("margin below the FBO speed"):
                key = operator.neg                     # higher margin is better
            else:
                continue
            for cols in sets.values():
                a, b = (values[j] for j in cols)
                ka, kb = key(a), key(b)
                if abs(ka - kb) <= 1e-6 * max(abs(ka), abs(kb)):
                    continue
                better, worse = (cols[0], cols[1]) if ka < kb else (cols[1], cols[0])
                assert _is_green(ws.cell(row=r, column=3 + better)), (group, label, values)
                assert not _is_green(ws.cell(row=r, column=3 + worse)), (group, label, values)
                checked += 1
    assert checked >= 30


def test_better_layout_example_row(wb):
    """Baseline, optimum: NSA-1HPT's rear mount carries -66.7 kN against NSA-2HPT's -149.8 kN."""
    ws = wb["Summary"]
    _, rows = _summary(ws)
    r, values = _row(rows, "FBO loads (at the optimum)", "rear mount, dynamic unbalance", "kN")
    assert abs(values[0]) < abs(values[1])
    assert _is_green(ws.cell(row=r, column=3)) and not _is_green(ws.cell(row=r, column=4))


# --------------------------------------------------------------------------- 6. trade --json == sizer size --json
def _same_keys(a, b, path="") -> None:
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), (path, set(a) ^ set(b) if isinstance(b, dict) else b)
        for k in a:
            _same_keys(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and a and isinstance(a[0], (dict, list)):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same_keys(x, y, f"{path}[{i}]")


def test_trade_json_cases_equal_sizer_size(cases, repo_copy):
    files = {"NSA-1HPT": "architectures/nsa_1hpt.toml", "NSA-2HPT": "architectures/nsa_2hpt.toml"}
    for c in cases:
        rc, out, err = run_cli(["size", files[c["architecture"]], "-c",
                                f"{REDUCED_SETS}/{c['constraint_set']}.toml", "--model", "reduced", "--json"],
                               repo_copy)
        assert rc == 0, err
        s = json.loads(out)
        _same_keys(c, s)
        assert c["status"] == s["status"]
        assert c["objective"]["value"] == pytest.approx(s["objective"]["value"], rel=1e-9)
        for k, v in s["design"].items():
            assert c["design"][k] == pytest.approx(v, rel=1e-8), k
        assert c["metrics"]["critical_speed_rad_s"] == pytest.approx(s["metrics"]["critical_speed_rad_s"], rel=1e-8)


# --------------------------------------------------------------------------- the no-argument form
def test_no_argument_form_writes_default_workbook(tmp_path):
    """`sizer trade` on its defaults (every shipped layout under every constraints/*.toml), from
    a folder laid out as the repository (a temporary copy of its inputs, never the checkout):
    real exit code, no traceback, outputs/trade_study.xlsx replaced.

    The FE run of the defaults is the README's main job and takes minutes (it sizes the
    transient set through repeated simulations), too long for the suite: here the defaults run
    end to end on the reduced model (--model reduced: the same inputs, the same writer), and
    the FE defaults are checked as the FE run checks them before its first solve."""
    from conftest import copy_inputs
    from sizer.architecture import load_architecture
    from sizer.constraints import load_constraints
    from sizer.studies import default_inputs
    from sizer.studies.trade import check_case

    work = copy_inputs(tmp_path / "repo")
    layouts, sets = default_inputs(work)
    assert sorted(p.name for p in layouts) == ["nsa_1hpt.toml", "nsa_2hpt.toml"]
    assert len(sets) == N_SETS
    for cons in (load_constraints(p) for p in sets):
        for arch in (load_architecture(p) for p in layouts):
            check_case(arch, cons, "fe")
    target = work / "outputs" / "trade_study.xlsx"
    target.write_bytes(b"the previous study\n")
    before = target.stat().st_mtime_ns
    proc = subprocess.run([sys.executable, "-m", "sizer.cli", "trade", "--model", "reduced"], cwd=work,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr      # every case ran: infeasible ones are results
    assert "Traceback" not in proc.stderr
    assert target.read_bytes() != b"the previous study\n" and target.stat().st_mtime_ns != before
    assert "outputs/trade_study.xlsx" in proc.stdout
    book = openpyxl.load_workbook(target)
    assert book.sheetnames == SHEETS
    assert book["Summary"].max_column == 2 + 2 * N_SETS        # infeasible cases keep their column
