"""Bad input, table-driven: every command meets its exit-code contract.

Exit 2 comes with exactly one line on stderr naming the file or flag, the key, the value
and what is allowed (for a number: its quantity class's physical range); no traceback;
nothing on stdout; no output file written and no output folder made. Everything runs
in-process on inputs that fail before any solve, or on the reduced model, so the whole
file takes a few seconds.
"""

from __future__ import annotations

import json
import math
import os
import tomllib

import pytest

from conftest import REPO_ROOT
from sizer._schema import QUANTITY_RANGES, Field, Table, TableList
from sizer.architecture import _top_schema, layout_form, load_architecture
from sizer.errors import InputError
from sizer.uncertainty.spec import tree_set
from toml_writer import dumps

L1 = "architectures/nsa_1hpt.toml"
L3B = "architectures/nsa_1hpt_3brg.toml"
RSET = "tests/data/reduced_sets/baseline.toml"
FESET = "constraints/baseline.toml"
SIZE_R = ["size", L1, "-c", RSET, "--model", "reduced"]


def _one_line_error(rc, out, err, command, *words):
    assert rc == 2, err
    assert out == "", out
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"sizer {command}: error: "), lines[0]
    for word in words:
        assert str(word) in lines[0], f"{word!r} not in {lines[0]!r}"
    for repr_ in ("datetime.", "{'", "OverflowError", "ZeroDivisionError", "nan)", "Inf"):
        assert repr_ not in lines[0], lines[0]
    return lines[0]


def _numeric_keys(tree, schema, prefix=()):
    """(path, Field) of every number in a layout tree that has a quantity class."""
    for key, value in tree.items():
        spec = schema.get(key) if isinstance(schema, dict) else None
        if isinstance(value, dict):
            yield from _numeric_keys(value, spec.fields if isinstance(spec, Table) else {}, prefix + (key,))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                yield from _numeric_keys(item, spec.fields if isinstance(spec, TableList) else {}, prefix + (key, i))
        elif isinstance(spec, Field) and spec.quantity and spec.kind in ("float", "int"):
            yield prefix + (key,), spec


def _dotted(path) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def _layout_cases():
    cases = []
    for layout in (L1, L3B):
        tree = tomllib.loads((REPO_ROOT / layout).read_text(encoding="utf-8"))
        schema = _top_schema(tree["fan"]["method"], layout_form(tree))
        for path, spec in _numeric_keys(tree, schema):
            for value in (1e308, 5e-324, -1e308, 1e-300):
                lo, hi = spec.physical_range()
                if lo <= value <= hi:
                    continue
                cases.append((layout, path, spec.kind, value))
    return cases


LAYOUT_CASES = _layout_cases()


def test_every_layout_number_has_a_range():
    """Every number of the shipped layouts is checked against a physical range (the table)."""
    assert len({(c[0], c[1]) for c in LAYOUT_CASES}) >= 60
    for layout in (L1, L3B, "architectures/nsa_1hpt_geometry_fan.toml", "architectures/nsa_1hpt_scaled_fan.toml"):
        tree = tomllib.loads((REPO_ROOT / layout).read_text(encoding="utf-8"))
        schema = _top_schema(tree["fan"]["method"], layout_form(tree))
        ranged = {_dotted(p) for p, _ in _numeric_keys(tree, schema)}
        numbers = set()

        def walk(node, prefix=()):
            for k, v in node.items():
                if isinstance(v, dict):
                    walk(v, prefix + (k,))
                elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                    for i, item in enumerate(v):
                        walk(item, prefix + (k, i))
                elif isinstance(v, (int, float)) and not isinstance(v, bool):
                    numbers.add(_dotted(prefix + (k,)))

        walk(tree)
        exempt = {k for k in numbers if k.endswith(("poisson_ratio", "thrust_angle_rad", "airfoil_cm_fraction",
                                                    "elements"))}
        assert numbers - exempt <= ranged, sorted(numbers - exempt - ranged)


@pytest.mark.parametrize("layout,path,kind,value", LAYOUT_CASES,
                         ids=[f"{c[0].split('/')[-1]}:{_dotted(c[1])}={c[3]:g}" for c in LAYOUT_CASES])
def test_absurd_layout_number_in_the_file_exit_2(in_repo, run_main, tmp_path, layout, path, kind, value):
    tree = tomllib.loads((REPO_ROOT / layout).read_text(encoding="utf-8"))
    tree_set(tree, path, int(value) if kind == "int" and abs(value) > 1 else value)
    bad = tmp_path / "layout.toml"
    bad.write_text(dumps(tree), encoding="utf-8")
    rc, out, err = run_main(["analyze", str(bad), "--json"])
    line = _one_line_error(rc, out, err, "analyze", bad, _dotted(path))
    assert " from " in line and " to " in line, line          # the physical range is stated


@pytest.mark.parametrize("key,value,words", [
    ("rotor.bearing_span_m", "1e308", ["from 0.0001 to 100 m"]),
    ("rotor.bearing_span_m", "5e-324", ["5e-324"]),
    ("shaft.a.youngs_modulus_Pa", "5e-324", ["Young's modulus"]),
    ("rotor.operating_speed_rad_s", "1e-300", ["rotational speed"]),
    ("bearings.front_stiffness_N_per_m", "1e-3", ["support stiffness"]),
    ("fan.polar_inertia_kg_m2", "1e30", ["moment of inertia"]),
    ("fan.hub_mass_kg", "1e308", ["fan.hub_mass_kg", "a mass"]),
    ("shaft.a.outer_radius_m", "1e-6", ["shaft.a.outer_radius_m"]),            # not the inner radius
    ("shaft.a.outer_radius_m", "0.01", ["shaft.a.outer_radius_m", "greater than shaft.a.inner_radius_m"]),
    ("fan.airfoil_count", "1" + "0" * 400, ["401-digit"]),
    ("rotor.bearing_span_m", "{ value = 1.63 }", ["{ value = 1.63 }"]),         # TOML, not a Python repr
    ("rotor.bearing_span_m", "2024-01-02", ["2024-01-02"]),
    ("rotor.bearing_span_m", "nan", ["= nan"]),
    ("rotor.bearing_span_m", "-inf", ["= -inf"]),
    ("rotor.bearing_span_m", "true", ["= true"]),
    ("fan.method", '"guess"', ["fan.method"]),
])
def test_layout_set_blames_set(in_repo, run_main, key, value, words):
    rc, out, err = run_main(SIZE_R + ["--set", f"{key}={value}"])
    _one_line_error(rc, out, err, "size", f"--set (for {L1})", key, *words)


@pytest.mark.parametrize("key,value", [
    ("limits.mount_front_N", "1e-300"), ("limits.mount_front_N", "1e300"), ("limits.fan_orbit_m", "1e-300"),
    ("limits.fan_tilt_rad", "1e300"), ("limits.shaft_mass_kg", "5e-324"), ("limits.bearing_rear_deflection_m", "inf"),
    ("strength.shaft_a_allowable_stress_Pa", "1e308"), ("critical_speed.max_fraction_of_redline", "1e-300"),
    ("critical_speed.windmill_band_rad_s", "[1e-300, 1e300]"), ("design.bearing_span_m.upper", "1e308"),
    ("design.bearing_front_stiffness_N_per_m.lower", "5e-324"), ("strength.buckling_knockdown", "1e-300"),
    ("strength.max_diameter_to_wall", "1e308"), ("limits.mount_rear_N", "-1"), ("limits.mount_rear_N", '"big"'),
])
def test_absurd_limit_exit_2(in_repo, run_main, key, value):
    rc, out, err = run_main(SIZE_R + ["--set", f"{key}={value}"])
    _one_line_error(rc, out, err, "size", "--set", RSET, key)


@pytest.mark.parametrize("table,key,value", [
    ("transient", "rundown_time_constant_s", 1e308), ("transient", "duration_s", 1e308),
    ("transient", "windmill_speed_rad_s", 5e-324), ("transient", "release_time_s", 1e300),
    ("limits.windmill", "fan_orbit_m", 1e-300), ("limits.windmill", "mount_front_N", 1e300),
    ("transient.limits", "fan_orbit_m", 1e-300), ("transient.limits", "bearing_front_N", 1e300),
    ("critical_speed", "min_damping_ratio", 1e-300),
])
def test_absurd_fe_only_keys_exit_2(in_repo, run_main, tmp_path, table, key, value):
    """The FE keys of the transient and windmill tables are ranged too (checked at load)."""
    tree = tomllib.loads((REPO_ROOT / FESET).read_text(encoding="utf-8"))
    node = tree
    for part in table.split("."):
        node = node.setdefault(part, {})
    node[key] = value
    path = tmp_path / "set.toml"
    path.write_text(dumps(tree), encoding="utf-8")
    rc, out, err = run_main(SIZE_R[:2] + ["-c", str(path), "--model", "reduced"])
    _one_line_error(rc, out, err, "size", path, f"{table}.{key}")


def test_a_tiny_limit_that_can_be_met_is_optimal(in_repo, run_main):
    """The reduced model can null the front-mount load: a 1 N limit is met (IPOPT's relaxed
    bounds used to make its answer miss it by 1e-4 N, which read FAILED with no reason)."""
    rc, out, err = run_main(SIZE_R + ["--set", "limits.mount_front_N=1", "--json"])
    assert rc == 0, err
    data = json.loads(out)
    assert data["status"] == "optimal"
    front = next(c for c in data["constraints"] if c["name"].startswith("mount_front_N"))
    assert abs(front["value"]) <= 1.0 * (1 + 1e-6)


def test_a_limit_that_cannot_be_met_ends_in_the_diagnosis(in_repo, run_main):
    rc, out, err = run_main(SIZE_R + ["--set", "limits.bearing_front_N=1e-3"])
    assert rc == 3, out + err
    assert "Traceback" not in err
    assert "Infeasible:" in out and "limits.bearing_front_N" in out.split("Infeasible:")[1]


def test_rejected_answer_says_why(in_repo, run_main, monkeypatch):
    """IPOPT Solve_Succeeded but rejected by the check: the report gives the reason."""
    from sizer.sizing import solve

    real = solve._verified

    def reject(*args, **kwargs):
        ok, rows, design, objective = real(*args, **kwargs)
        return False, rows, design, objective

    monkeypatch.setattr(solve, "_verified", reject)
    monkeypatch.setattr(solve.ReducedBranchRun, "elastic", lambda run, seeds: (None, []))
    rc, out, err = run_main(SIZE_R)
    assert rc == 1 and "Traceback" not in err
    status = next(line for line in out.splitlines() if line.startswith("Status:"))
    assert "FAILED" in status and "Solve_Succeeded" in status
    why = next(line for line in out.splitlines() if line.startswith("Why not optimal:"))
    assert "numpy re-check" in why


# ---------------------------------------------------------------------------------------------
# counts

@pytest.mark.parametrize("argv,words", [
    (SIZE_R + ["--starts", "1000000000000"], ["--starts", "from 1 to 1000"]),
    (SIZE_R + ["--starts", "9" * 400], ["--starts", "400-digit", "1000"]),
    (SIZE_R + ["--starts", "0"], ["--starts"]),
    (SIZE_R + ["--starts", "2.5"], ["--starts"]),
    (["analyze", L1, "--ceiling", "1e400"], ["--ceiling", "20"]),
    (["analyze", L1, "--ceiling", "nan"], ["--ceiling"]),
    (["whatif", L1, "-c", RSET, "--model", "reduced", "--vary", "limits.mount_rear_N=7e4:8e4:10000000"],
     ["--vary", "at most 1000"]),
    (["whatif", L1, "-c", RSET, "--model", "reduced", "--vary", "limits.mount_rear_N=7e4:8e4:" + "9" * 400],
     ["--vary", "at most 1000"]),
    (["whatif", L1, "-c", RSET, "--model", "reduced", "--vary", "limits.mount_rear_N=7e4:8e4:1000",
      "--vary", "limits.mount_front_N=4e5:5e5:11"], ["--vary", "11000 points", "10000"]),
    (["whatif", L1, "-c", RSET, "--model", "reduced", "--vary", "limits.mount_rear_N=7e4:8e4:3", "--workers",
      "100000"], ["--workers", "64"]),
    (["trade", L1, "-c", RSET, "--model", "reduced", "--starts", "100000"], ["--starts", "1000"]),
])
def test_counts_refused_with_the_limit(in_repo, run_main, tmp_path, argv, words):
    if argv[0] == "trade":
        argv = argv + ["-o", str(tmp_path / "t.xlsx")]
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, argv[0], *words)


# ---------------------------------------------------------------------------------------------
# files: TOML troubles, swapped arguments

def _write(tmp_path, name, text, mode="w"):
    path = tmp_path / name
    if mode == "wb":
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def test_duplicate_key_names_it(in_repo, run_main, tmp_path):
    text = (REPO_ROOT / L1).read_text(encoding="utf-8").replace(
        "overhang_m = 0.6506", "overhang_m = 0.6506\noverhang_m = 0.7", 1)
    path = _write(tmp_path, "dup.toml", text)
    rc, out, err = run_main(["analyze", str(path)])
    _one_line_error(rc, out, err, "analyze", path, "rotor.overhang_m", "twice")


def test_duplicate_table_names_it(in_repo, run_main, tmp_path):
    path = _write(tmp_path, "dup.toml", (REPO_ROOT / L1).read_text(encoding="utf-8") + "\n[mounts]\nL1_m = 1.0\n")
    rc, out, err = run_main(["analyze", str(path)])
    _one_line_error(rc, out, err, "analyze", path, "[mounts]", "twice")


def test_byte_order_mark_is_accepted(in_repo, run_main, tmp_path):
    path = _write(tmp_path, "bom.toml", b"\xef\xbb\xbf" + (REPO_ROOT / L1).read_bytes(), "wb")
    rc, out, err = run_main(["analyze", str(path), "--json"])
    assert rc == 0, err
    assert json.loads(out)["architecture"] == "NSA-1HPT"


def test_json_passed_as_toml(in_repo, run_main, tmp_path):
    tree = tomllib.loads((REPO_ROOT / L1).read_text(encoding="utf-8"))
    path = _write(tmp_path, "layout.toml", json.dumps(tree, indent=2))
    rc, out, err = run_main(["analyze", str(path)])
    _one_line_error(rc, out, err, "analyze", path, "is JSON, not TOML")


def test_not_utf8(in_repo, run_main, tmp_path):
    path = _write(tmp_path, "latin1.toml", 'name = "Hozi\xe6"\n'.encode("latin-1"), "wb")
    rc, out, err = run_main(["analyze", str(path)])
    _one_line_error(rc, out, err, "analyze", path, "UTF-8")


@pytest.mark.parametrize("command", ["size", "whatif", "transient"])
def test_swapped_arguments_get_a_hint(in_repo, run_main, command):
    argv = [command, RSET, "-c", L1] + (["--vary", "limits.mount_rear_N=1e5:2e5:3"] if command == "whatif" else [])
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, command, "swapped", f"sizer {command} ARCH.toml -c CONS.toml")


def test_layout_as_constraint_file_gets_a_hint(in_repo, run_main):
    rc, out, err = run_main(["size", L1, "-c", L1])
    _one_line_error(rc, out, err, "size", "is a layout file; -c takes a constraint file")


def test_constraint_file_to_analyze_gets_a_hint(in_repo, run_main):
    rc, out, err = run_main(["analyze", RSET])
    _one_line_error(rc, out, err, "analyze", "is a constraint file", "sizer analyze ARCH.toml")


# ---------------------------------------------------------------------------------------------
# sweeps: an error at a point names --vary and the point, before any solve

def test_error_inside_a_sweep_names_vary_and_the_point(in_repo, run_main, monkeypatch):
    from sizer.studies import whatif

    solved = []
    monkeypatch.setattr(whatif, "size", lambda *a, **k: solved.append(1))
    rc, out, err = run_main(["whatif", L1, "-c", RSET, "--model", "reduced",
                             "--vary", "shaft.a.inner_radius_m=0.040:0.060:5"])
    _one_line_error(rc, out, err, "whatif", "--vary", "at point 4 of 5", "shaft.a.inner_radius_m = 0.055",
                    "must be less than shaft.a.outer_radius_m")
    assert solved == []


def test_error_in_a_grid_names_both_keys(in_repo, run_main):
    rc, out, err = run_main(["whatif", L1, "-c", RSET, "--model", "reduced",
                             "--vary", "limits.mount_rear_N=1e5:2e5:2", "--vary", "limits.mount_front_N=1e5:-1:2"])
    _one_line_error(rc, out, err, "whatif", "at point 2 of 4", "limits.mount_rear_N = 100000",
                    "limits.mount_front_N = -1")


# ---------------------------------------------------------------------------------------------
# output paths

@pytest.mark.parametrize("command", ["trade", "whatif", "transient"])
def test_output_path_equal_to_an_input_is_refused(in_repo, run_main, tmp_path, command):
    layout = tmp_path / "layout.toml"
    layout.write_bytes((REPO_ROOT / L1).read_bytes())
    cons = tmp_path / "set.toml"
    cons.write_bytes((REPO_ROOT / RSET).read_bytes())
    before = layout.read_bytes(), cons.read_bytes()
    for target in (layout, cons):
        argv = {"trade": ["trade", str(layout), "-c", str(cons), "--model", "reduced"],
                "whatif": ["whatif", str(layout), "-c", str(cons), "--model", "reduced",
                           "--vary", "limits.mount_rear_N=1e5:2e5:2"],
                "transient": ["transient", str(layout), "-c", str(cons)]}[command]
        # the same file by another name
        rc, out, err = run_main(argv + ["-o", str(tmp_path / "." / target.name)])
        _one_line_error(rc, out, err, command, target.name, "is an input file")
    assert (layout.read_bytes(), cons.read_bytes()) == before


def test_uncertainty_output_equal_to_any_input_is_refused(in_repo, run_main, tmp_path):
    """sizer uncertainty: the layout, the set and the uncertainty file are inputs too."""
    files = {}
    for name, src in (("layout.toml", "architectures/nsa_2hpt.toml"), ("set.toml", "constraints/baseline.toml"),
                      ("unc.toml", "uncertainty/nsa.toml")):
        files[name] = tmp_path / name
        files[name].write_bytes((REPO_ROOT / src).read_bytes())
    before = {k: p.read_bytes() for k, p in files.items()}
    for target in files.values():
        rc, out, err = run_main(["uncertainty", str(files["layout.toml"]), "-c", str(files["set.toml"]), "-u",
                                 str(files["unc.toml"]), "--samples", "10", "--serial", "-o", str(target)])
        _one_line_error(rc, out, err, "uncertainty", target.name, "is an input file")
    assert {k: p.read_bytes() for k, p in files.items()} == before


def test_transient_output_equal_to_its_speed_table_is_refused(in_repo, run_main, tmp_path):
    """The run-down table a set's [transient] names is an input of sizer transient (named .xlsx
    here, so that the refusal is the input check's and not the workbook suffix's)."""
    table = tmp_path / "rundown.xlsx"
    table.write_text("time_s,speed_rad_s\n0,448.9\n15,120\n", encoding="utf-8")
    cons = tmp_path / "set.toml"
    cons.write_text('name = "t"\n[objective]\nminimize = "peak_mount_load"\n'
                    '[transient]\nspeed_table = "rundown.xlsx"\n', encoding="utf-8")
    before = table.read_bytes()
    rc, out, err = run_main(["transient", "architectures/nsa_2hpt.toml", "-c", str(cons), "--duration", "1",
                             "-o", str(table)])
    _one_line_error(rc, out, err, "transient", table.name, "is an input file")
    assert table.read_bytes() == before


def test_a_failed_run_makes_no_output_folder(in_repo, run_main, tmp_path):
    out_dir = tmp_path / "new" / "deeper"
    rc, out, err = run_main(["trade", L1, "-c", RSET, "--model", "reduced", "--set", "x=1",
                             "-o", str(out_dir / "t.xlsx")])
    assert rc == 2
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 1\n", encoding="utf-8")
    rc, out, err = run_main(["trade", str(bad), "-c", RSET, "--model", "reduced", "-o", str(out_dir / "t.xlsx")])
    _one_line_error(rc, out, err, "trade", bad)
    rc, out, err = run_main(["analyze", str(bad), "--plots", str(out_dir)])
    _one_line_error(rc, out, err, "analyze", bad)
    assert not (tmp_path / "new").exists()


def test_a_failure_while_writing_removes_the_folder_it_made(in_repo, run_main, tmp_path, monkeypatch):
    """The Campbell plot is staged (folder made), then the next plot fails: nothing is left."""
    from sizer.reports import plots

    def broken(analysis, path):
        raise InputError("plot", allowed="made to fail")

    monkeypatch.setattr(plots, "plot_bending_moment", broken)
    folder = tmp_path / "plots" / "here"
    rc, out, err = run_main(["analyze", L1, "--plots", str(folder)])
    assert rc == 2 and "made to fail" in err
    assert not (tmp_path / "plots").exists()


def test_unwritable_output_found_before_any_work(in_repo, run_main, tmp_path, monkeypatch):
    from sizer import studies

    monkeypatch.setattr(studies, "trade_study", lambda *a, **k: pytest.fail("the study ran"))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    rc, out, err = run_main(["trade", L1, "-c", RSET, "--model", "reduced", "-o", str(blocker / "a" / "t.xlsx")])
    _one_line_error(rc, out, err, "trade", "is not a directory")


def test_trade_json_says_where_the_workbook_went(in_repo, run_main, tmp_path):
    book = tmp_path / "t.xlsx"
    rc, out, err = run_main(["trade", L1, "-c", RSET, "--model", "reduced", "-o", str(book), "--json"])
    assert rc == 0, err
    assert json.loads(out)["cases"]
    assert err.strip().splitlines() == [f"Workbook: {book}", "1 case ran: 1 optimal, 0 infeasible, 0 failed"]
    assert book.is_file()


# ---------------------------------------------------------------------------------------------
# results: never NaN or Inf

def test_non_finite_result_is_exit_2_naming_the_input(in_repo):
    from sizer.cli import checked_result

    arch = load_architecture(L1, {"bearings.front_stiffness_N_per_m": 1.5e3})
    with pytest.raises(InputError) as info:
        checked_result({"metrics": {"critical_speeds": [{"speed_rad_s": math.nan}]}}, [arch])
    message = info.value.message
    assert "bearings.front_stiffness_N_per_m" in message and "non-finite" in message
    assert "metrics.critical_speeds[0].speed_rad_s" in message
    assert checked_result({"a": [1.0, {"b": 2}]}, [arch]) == {"a": [1.0, {"b": 2}]}


def test_quantity_table_is_consistent():
    for name, (lo, hi, unit, what) in QUANTITY_RANGES.items():
        assert lo < hi and math.isfinite(lo) and math.isfinite(hi), name
        assert what.startswith(("a ", "an ")), name


# ---------------------------------------------------------------------------------------------
# --set overrides are recorded wherever the inputs are

def test_overrides_are_recorded(in_repo, run_main, tmp_path):
    import openpyxl

    book = tmp_path / "w.xlsx"
    rc, out, err = run_main(["whatif", L1, "-c", RSET, "--model", "reduced",
                             "--vary", "limits.mount_rear_N=1.5e5:2e5:2",
                             "--set", "rotor.lp_shaft_torque_Nm=40e3", "--set", "limits.fan_orbit_m=0.06",
                             "-o", str(book), "--json"])
    assert rc == 0, err
    sheet = openpyxl.load_workbook(book)["Inputs"]
    rows = [[c for c in row if c is not None] for row in sheet.iter_rows(values_only=True)]
    layout_row = next(r for r in rows if r and r[0] == L1 and len(r) >= 5)
    assert layout_row[4] == "rotor.lp_shaft_torque_Nm = 40000.0"
    set_row = next(r for r in rows if r and r[0] == RSET and len(r) >= 5)
    assert set_row[4] == "limits.fan_orbit_m = 0.06"
    rc, out, err = run_main(SIZE_R + ["--set", "rotor.lp_shaft_torque_Nm=40e3", "--json"])
    sources = json.loads(out)["sources"]
    assert sources["architecture"] == f"{L1} (with --set rotor.lp_shaft_torque_Nm=40000.0)"
    assert sources["constraint_set"] == RSET
    rc, out, err = run_main(SIZE_R + ["--set", "rotor.lp_shaft_torque_Nm=40e3"])
    assert out.splitlines()[0].endswith(f"({L1} (with --set rotor.lp_shaft_torque_Nm=40000.0), {RSET})")


@pytest.mark.parametrize("where", ["device", "suffix", "proc"])
def test_output_that_is_no_workbook_file_is_refused(in_repo, run_main, tmp_path, where):
    """A device (written over by the rename, as root), a name without .xlsx, a folder that takes no
    files although os.access says it does (/proc as root): exit 2 before any work."""
    target = {"device": "/dev/null", "suffix": str(tmp_path / "study.csv"), "proc": "/proc/sizer-study.xlsx"}[where]
    if where == "proc" and not os.path.isdir("/proc"):
        pytest.skip("no /proc here")
    rc, out, err = run_main(["trade", L1, "-c", RSET, "--model", "reduced", "-o", target])
    expected = {"device": "not a regular file", "suffix": "ends in .xlsx", "proc": "no file can be created"}[where]
    _one_line_error(rc, out, err, "trade", expected)
    assert os.path.exists("/dev/null") and not os.path.isfile("/dev/null")


# ---------------------------------------------------------------------------------------------
# --design RESULT.json (sizer transient, sizer uncertainty): every field of the file

L2 = "architectures/nsa_2hpt.toml"
#: the two commands that read a design, each as cheap as it gets (a 50 ms event, two samples)
DESIGN_COMMANDS = {
    "transient": ["transient", L1, "-c", FESET, "--no-check", "--duration", "0.05"],
    "uncertainty": ["uncertainty", L1, "-c", FESET, "-u", "uncertainty/nsa.toml", "--samples", "2", "--serial"],
}


def _sized(layout=L1, status="optimal"):
    """A ``sizer size --json`` result of the layout's own design: what --design reads."""
    arch = load_architecture(REPO_ROOT / layout)
    return {"architecture": arch.name, "status": status, "model": "fe", "design": arch.design("fe")}


def _design_file(tmp_path, data, text=None):
    path = tmp_path / "sized.json"
    path.write_text(text if text is not None else json.dumps(data), encoding="utf-8")
    return path


def _edit(data, key, value):
    data = json.loads(json.dumps(data))
    if value is DELETED:
        data.pop(key)
    elif "." in key:
        data["design"][key.split(".", 1)[1]] = value
    else:
        data[key] = value
    return data


DELETED = object()
BAD_DESIGNS = [
    # (what, edit, words in the error line)
    ("a 400-digit integer", ("design.bearing_front_stiffness_N_per_m", 10**400),
     ["design.bearing_front_stiffness_N_per_m", "401-digit", "N/m"]),
    ("a 400-digit integer in a bore", ("design.shaft_a_inner_radius_m", -(10**400)),
     ["design.shaft_a_inner_radius_m", "401-digit"]),
    ("a string", ("design.shaft_a_wall_m", "10 mm"), ["design.shaft_a_wall_m", '"10 mm"', "a number"]),
    ("a boolean", ("design.bearing_span_m", True), ["design.bearing_span_m", "true"]),
    ("null", ("design.bearing_span_m", None), ["design.bearing_span_m"]),
    ("a list", ("design.bearing_span_m", [1.63]), ["design.bearing_span_m", "[1.63]"]),
    ("beyond its class", ("design.shaft_a_outer_radius_m", 1e308),
     ["design.shaft_a_outer_radius_m", "from 0.001 to 10 m"]),
    ("below its class", ("design.bearing_rear_stiffness_N_per_m", 1e-300), ["design.bearing_rear_stiffness_N_per_m",
                                                                            "support stiffness"]),
    ("a negative damper", ("design.bearing_front_damping_Ns_per_m", -1.0), ["design.bearing_front_damping_Ns_per_m"]),
    ("a wall thicker than the radius", ("design.shaft_a_wall_m", 0.08),
     ["design.shaft_a_wall_m", "shaft_a_outer_radius_m"]),
    ("no design", ("design", DELETED), ["design", "missing"]),
    ("a design that is no table", ("design", [1, 2]), ["design", "a table"]),
    ("no layout name", ("architecture", DELETED), ["architecture", "missing", "NSA-1HPT"]),
    ("a layout name that is no string", ("architecture", 3), ["architecture", "NSA-1HPT"]),
    ("another layout's", ("architecture", "NSA-2HPT"), ["NSA-2HPT", "NSA-1HPT", "--design-from-other-layout"]),
    ("a variable the layout has not", ("design.bearing_lpt_stiffness_N_per_m", 1e8),
     ["design.bearing_lpt_stiffness_N_per_m", "not a design variable of NSA-1HPT"]),
    ("a top level that is no table", None, ["a JSON object"]),
]


@pytest.mark.parametrize("command", sorted(DESIGN_COMMANDS))
@pytest.mark.parametrize("what,edit,words", BAD_DESIGNS, ids=[b[0] for b in BAD_DESIGNS])
def test_bad_design_file_exit_2(in_repo, run_main, tmp_path, command, what, edit, words):
    """Every field of a --design file is checked like a layout value: one line naming the file,
    the field, the value and what is allowed (a 400-digit integer used to be an OverflowError)."""
    data = _edit(_sized(), *edit) if edit is not None else [_sized()]
    path = _design_file(tmp_path, data)
    rc, out, err = run_main(DESIGN_COMMANDS[command] + ["--design", str(path)])
    _one_line_error(rc, out, err, command, path, *words)


@pytest.mark.parametrize("text,words", [("{", ["not JSON"]), ('{"design": NaN}', ["design", "nan"]),
                                        ('{"architecture": "NSA-1HPT", "design": {"bearing_span_m": NaN}}',
                                         ["design.bearing_span_m", "nan"]),
                                        ('{"architecture": "NSA-1HPT", "design": {"bearing_span_m": Infinity}}',
                                         ["design.bearing_span_m", "inf"])])
def test_design_file_that_is_not_a_result_exit_2(in_repo, run_main, tmp_path, text, words):
    path = _design_file(tmp_path, None, text)
    rc, out, err = run_main(DESIGN_COMMANDS["transient"] + ["--design", str(path)])
    _one_line_error(rc, out, err, "transient", path, *words)


@pytest.mark.parametrize("command", sorted(DESIGN_COMMANDS))
def test_design_of_another_layout_needs_the_flag(in_repo, run_main, tmp_path, command, monkeypatch):
    """An NSA-2HPT optimum given to NSA-1HPT: refused, naming the file and both layouts; with
    --design-from-other-layout (the variables are the same seven plus the dampers) it is used."""
    path = _design_file(tmp_path, _sized(L2))
    rc, out, err = run_main(DESIGN_COMMANDS[command] + ["--design", str(path)])
    _one_line_error(rc, out, err, command, path, "NSA-2HPT", "NSA-1HPT", "--design-from-other-layout")
    rc, out, err = run_main(DESIGN_COMMANDS[command] + ["--design", str(path), "--design-from-other-layout", "--json"])
    assert rc in (0, 3), err
    if command == "uncertainty":       # the NSA-2HPT span, 1.81 m, is what was evaluated
        assert json.loads(out)["design"]["bearing_span_m"] == pytest.approx(1.81, rel=1e-12)


def test_design_of_a_layout_with_other_variables_is_refused_even_with_the_flag(in_repo, run_main, tmp_path):
    path = _design_file(tmp_path, _sized(L3B))
    rc, out, err = run_main(DESIGN_COMMANDS["transient"] + ["--design", str(path), "--design-from-other-layout"])
    _one_line_error(rc, out, err, "transient", path, "NSA-1HPT-3B", "NSA-1HPT", "variables")


# ---------------------------------------------------------------------------------------------
# every flag of sizer transient, sizer uncertainty and sizer size --robust: refused before any work

UNC = ["uncertainty", L1, "-c", FESET, "-u", "uncertainty/nsa.toml"]
ROBUST = ["size", L1, "-c", FESET, "-u", "uncertainty/nsa.toml", "--robust", "P95"]
TRANSIENT = ["transient", L1, "-c", FESET]


@pytest.fixture
def no_work(monkeypatch):
    """Any study, simulation, robust sizing or cluster start fails the test: the flag must be
    refused before it."""
    import sizer.transient
    import sizer.uncertainty.robust
    import sizer.uncertainty.study
    from sizer._distributed import DaskExecutor

    def work(*args, **kwargs):
        pytest.fail("the work started")

    for module, name in ((sizer.transient, "simulate"), (sizer.uncertainty.study, "run_uncertainty"),
                         (sizer.uncertainty.robust, "robust_size"), (DaskExecutor, "_enter")):
        monkeypatch.setattr(module, name, work)


@pytest.mark.parametrize("argv,words", [
    (UNC + ["--workers", "1000"], ["--workers", "1000", "from 1 to 64"]),
    (UNC + ["--workers", "65"], ["--workers", "from 1 to 64"]),
    (UNC + ["--workers", "0"], ["--workers", "from 1 to 64"]),
    (UNC + ["--workers", "9" * 400], ["--workers", "400-digit"]),
    (UNC + ["--samples", "1"], ["--samples"]),
    (UNC + ["--samples", "0"], ["--samples"]),
    (UNC + ["--samples", "1" + "0" * 30], ["--samples"]),
    (UNC + ["--samples", "2.5"], ["--samples"]),
    (UNC + ["--seed", "-1"], ["--seed"]),
    (UNC + ["--chunk", "0"], ["--chunk"]),
    (UNC + ["--transient-samples", "-1"], ["--transient-samples"]),
    (UNC + ["--transient-samples", "9" * 30], ["--transient-samples"]),
    (UNC + ["--windmill-speeds", "2"], ["--windmill-speeds"]),
    (UNC + ["--windmill-speeds", "1000000"], ["--windmill-speeds"]),
    (UNC + ["--scheduler", "localhost:8786"], ["--scheduler", "tcp://"]),
    (UNC + ["--serial", "--workers", "2"], ["--workers", "not allowed with"]),
    (UNC + ["--set", "limits.fan_orbit_m=-1"], ["--set", "limits.fan_orbit_m"]),
    (UNC + ["--set", "nope=1"], ["--set", "nope"]),
    (UNC + ["-o", "study.csv"], ["study.csv", ".xlsx"]),
    (ROBUST + ["--workers", "1000"], ["--workers", "1000", "from 1 to 64"]),
    (ROBUST + ["--workers", "0"], ["--workers", "from 1 to 64"]),
    (ROBUST + ["--check-samples", "0"], ["--check-samples", "check-samples = 0"]),
    (ROBUST + ["--check-samples", "1" + "0" * 30], ["--check-samples"]),
    (ROBUST + ["--check-transient-samples", "-1"], ["--check-transient-samples"]),
    (ROBUST + ["--check-samples", "10", "--check-transient-samples", "11"], ["--check-transient-samples", "10"]),
    (ROBUST + ["--seed", "-1"], ["--seed"]),
    (ROBUST + ["--scheduler", "localhost:8786"], ["--scheduler"]),
    (ROBUST + ["--starts", "0"], ["--starts"]),
    (ROBUST + ["--model", "reduced"], ["--model", "FE rotor"]),
    (["size", L1, "-c", FESET, "--robust", "P95"], ["--robust", "-u UNC.toml"]),
    (["size", L1, "-c", FESET, "--workers", "2"], ["--workers", "robust sizing"]),
    (["size", L1, "-c", FESET, "--serial"], ["--serial", "robust sizing"]),
    (["size", L1, "-c", FESET, "--seed", "0"], ["--seed", "robust sizing"]),
    (["size", L1, "-c", FESET, "--check-samples", "100"], ["--check-samples", "robust sizing"]),
    (["size", L1, "-c", FESET, "-u", "uncertainty/nsa.toml"], ["-u", "--robust"]),
    (ROBUST[:-1] + ["P0"], ["--robust", "P0"]),
    (ROBUST[:-1] + ["P100"], ["--robust", "P100"]),
    (ROBUST[:-1] + ["Pnan"], ["--robust", "Pnan"]),
    (TRANSIENT + ["--duration", "0"], ["--duration", "600"]),
    (TRANSIENT + ["--duration", "601"], ["--duration", "600"]),
    (TRANSIENT + ["--duration", "nan"], ["--duration", "nan"]),
    (TRANSIENT + ["--duration", "inf"], ["--duration", "inf"]),
    (TRANSIENT + ["--duration", "-1e308"], ["--duration"]),
    (TRANSIENT + ["--set", "transient.duration_s=0"], ["--set", "transient.duration_s"]),
    (TRANSIENT + ["--set", "transient.rundown_time_constant_s=1e308"], ["--set", "transient.rundown_time_constant_s"]),
    (TRANSIENT + ["--set", "transient.speed_table=3"], ["--set", "transient.speed_table"]),
    (TRANSIENT + ["--set", "rotor.operating_speed_rad_s=0"], ["--set", "rotor.operating_speed_rad_s"]),
    (["transient", L1, "--set", "transient.duration_s=5"], ["--set", "transient.duration_s", "-c CONS.toml"]),
    (TRANSIENT + ["--plots", "uncertainty/nsa.toml"], ["uncertainty/nsa.toml", "folder"]),     # a file of the copy
    (TRANSIENT + ["-o", "out.csv"], ["out.csv", ".xlsx"]),
])
def test_every_flag_of_the_new_commands_is_checked_before_any_work(in_repo, run_main, no_work, argv, words):
    """--workers 1000 used to start a 1000-process LocalCluster; --check-samples 0 was called
    --samples."""
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, argv[0], *words)


# ---------------------------------------------------------------------------------------------
# limits on a bearing or segment the layout does not have: named as written, on every command

def _set_plus(tmp_path, extra: str, base=FESET):
    path = tmp_path / "set.toml"
    path.write_text((REPO_ROOT / base).read_text(encoding="utf-8") + "\n" + extra, encoding="utf-8")
    return path


@pytest.mark.parametrize("table,extra", [
    ("transient.limits", "[transient.limits]\nbearing_mid_N = 5e5\n"),
    ("transient.limits", "[transient.limits]\nbearing_mid_deflection_m = 5e-3\nfan_orbit_m = 0.14\n"),
    ("limits.windmill", ""),
    ("limits", ""),
])
@pytest.mark.parametrize("command", ["transient", "size", "uncertainty"])
def test_a_limit_on_a_bearing_the_layout_has_not_is_named_as_written(in_repo, run_main, tmp_path, no_work,
                                                                     monkeypatch, table, extra, command):
    """sizer transient ignored a [transient.limits] key on a bearing NSA-1HPT does not have (exit 0
    with limits: [], or exit 3 with nothing said); sizer size called it limits.<key>."""
    if table == "limits.windmill":
        path = _set_plus(tmp_path, "")
        text = path.read_text(encoding="utf-8").replace("[limits.windmill]", "[limits.windmill]\nbearing_mid_N = 5e5")
        path.write_text(text, encoding="utf-8")
    elif table == "limits":
        path = _set_plus(tmp_path, "")
        text = path.read_text(encoding="utf-8").replace("[limits]", "[limits]\nbearing_mid_N = 5e5", 1)
        path.write_text(text, encoding="utf-8")
    else:
        path = _set_plus(tmp_path, extra)
    key = next(k for k in ("bearing_mid_N", "bearing_mid_deflection_m") if k in path.read_text(encoding="utf-8"))
    argv = {"transient": ["transient", L1, "-c", str(path), "--no-check", "--duration", "0.05"],
            "size": ["size", L1, "-c", str(path)],
            "uncertainty": ["uncertainty", L1, "-c", str(path), "-u", "uncertainty/nsa.toml", "--samples", "2",
                            "--serial"]}[command]
    from sizer.sizing import fe_solve

    monkeypatch.setattr(fe_solve, "branches_for", lambda *a, **k: pytest.fail("the sizing started"))
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, command, path, f"{table}.{key}", "no bearing 'mid'", "rear, front")


# ---------------------------------------------------------------------------------------------
# run-down tables ([transient] speed_table): every cell, the header, the keys beside it

def _table_set(tmp_path, table_text, extra="", encoding="utf-8"):
    table = tmp_path / "rundown.csv"
    if isinstance(table_text, bytes):
        table.write_bytes(table_text)
    else:
        table.write_text(table_text, encoding=encoding)
    cons = tmp_path / "set.toml"
    cons.write_text('name = "t"\n[objective]\nminimize = "peak_mount_load"\n[transient]\nspeed_table = "rundown.csv"\n'
                    + extra, encoding="utf-8")
    return table, cons


BAD_TABLES = [
    # (what, table text, words in the error line)
    ("a speed of 1e308", "time_s,speed_rad_s\n0,448.9336\n1,1e308\n2,120\n", ["line 3", "speed_rad_s", "1e+308",
                                                                            "from 1 to 100000 rad/s"]),
    ("a speed of 5e-324", "0,448.9336\n1,5e-324\n", ["line 2", "speed_rad_s", "5e-324"]),
    ("a negative speed", "0,448.9336\n1,-120\n", ["line 2", "speed_rad_s", "-120"]),
    ("a speed that is nan", "0,448.9336\n1,nan\n", ["line 2", "speed_rad_s", "nan"]),
    ("a speed that is inf", "0,448.9336\n1,inf\n", ["line 2", "speed_rad_s", "inf"]),
    ("a speed above redline", "0,448.9336\n1,900\n2,120\n", ["line 2", "speed_rad_s", "900", "redline", "448.934"]),
    ("a start below redline", "0,300\n1,120\n", ["line 1", "speed_rad_s", "300", "redline"]),
    ("a time of 1e308", "0,448.9336\n1e308,120\n", ["line 2", "time_s", "1e+308"]),
    ("a time that is nan", "0,448.9336\nnan,120\n", ["line 2", "time_s", "nan"]),
    ("a first time that is not 0", "1,448.9336\n2,120\n", ["line 1", "time_s", "0"]),
    ("times that go back", "0,448.9336\n2,300\n1,120\n", ["line 3", "time_s", "increasing"]),
    ("a repeated time", "0,448.9336\n1,300\n1,120\n", ["line 3", "time_s", "increasing"]),
    ("text in a cell", "0,448.9336\n1,fast\n", ["line 2", "speed_rad_s", '"fast"']),
    ("a row of one cell", "0,448.9336\n1\n", ["line 2", "two numbers"]),
    ("a row of three cells", "0,448.9336\n1,300,5\n", ["line 2", "two numbers"]),
    ("swapped columns", "speed_rad_s,time_s\n448.9336,0\n120,1\n", ["line 1", "time_s, speed_rad_s"]),
    ("an unknown column", "t,w\n0,448.9336\n1,120\n", ["line 1", "time_s, speed_rad_s"]),
    ("one row", "0,448.9336\n", ["at least two rows"]),
    ("no rows", "time_s,speed_rad_s\n", ["at least two rows"]),
    ("an empty file", "", ["at least two rows"]),
    ("not UTF-8", "0,448.9336\n1,120 \xb0\n".encode("latin-1"), ["UTF-8"]),
]


@pytest.mark.parametrize("what,text,words", BAD_TABLES, ids=[b[0] for b in BAD_TABLES])
def test_bad_run_down_table_exit_2(in_repo, run_main, tmp_path, no_work, what, text, words):
    """One line naming the CSV, the set's key and the row and column; a speed of 1e308 used to give
    25 lines of numpy overflow warnings and a non-finite result, naming neither."""
    table, cons = _table_set(tmp_path, text)
    rc, out, err = run_main(["transient", L1, "-c", str(cons), "--no-check"])
    _one_line_error(rc, out, err, "transient", table, "transient.speed_table", cons, *words)


@pytest.mark.parametrize("extra,key", [("windmill_speed_rad_s = 120.0\n", "transient.windmill_speed_rad_s"),
                                       ("rundown_time_constant_s = 3.0\n", "transient.rundown_time_constant_s")])
def test_a_run_down_table_and_the_exponential_keys_are_not_both_given(in_repo, run_main, tmp_path, no_work, extra,
                                                                       key):
    """With a table the exponential's keys would be ignored: refused, naming both."""
    _, cons = _table_set(tmp_path, "0,448.9336\n1,120\n", extra)
    rc, out, err = run_main(["transient", L1, "-c", str(cons), "--no-check"])
    _one_line_error(rc, out, err, "transient", cons, key, "speed_table")


def test_a_missing_or_folder_table_exit_2(in_repo, run_main, tmp_path, no_work):
    _, cons = _table_set(tmp_path, "")
    (tmp_path / "rundown.csv").unlink()
    rc, out, err = run_main(["transient", L1, "-c", str(cons), "--no-check"])
    _one_line_error(rc, out, err, "transient", "rundown.csv", "transient.speed_table", "cannot be read")
    (tmp_path / "rundown.csv").mkdir()
    rc, out, err = run_main(["transient", L1, "-c", str(cons), "--no-check"])
    _one_line_error(rc, out, err, "transient", "rundown.csv", "transient.speed_table", "cannot be read")


def test_a_table_with_a_header_and_a_byte_order_mark_is_read(in_repo, run_main, tmp_path):
    _, cons = _table_set(tmp_path, b"\xef\xbb\xbf time_s , speed_rad_s \n0,448.9\n# comment\n0.04,300\n")
    rc, out, err = run_main(["transient", L1, "-c", str(cons), "--no-check", "--duration", "0.05", "--json"])
    assert rc == 0, err
    assert json.loads(out)["event"]["profile"] == "table"


# ---------------------------------------------------------------------------------------------
# uncertainty files: every key

_TWO_INPUTS = ('[inputs."fan.hub_mass_kg"]\ndistribution = "uniform"\nrelative = true\nlow = 0.9\nhigh = 1.1\n'
               '[inputs."fan.polar_inertia_kg_m2"]\ndistribution = "uniform"\nrelative = true\nlow = 0.9\nhigh = 1.1\n'
               '[inputs."fan.transverse_inertia_kg_m2"]\ndistribution = "uniform"\nrelative = true\nlow = 0.9\n'
               'high = 1.1\n')
_THREE_KEYS = 'keys = ["fan.hub_mass_kg", "fan.polar_inertia_kg_m2", "fan.transverse_inertia_kg_m2"]\n'


@pytest.mark.parametrize("correlation,words", [
    ('[correlation]\n' + _THREE_KEYS + 'matrix = [[1, 1.0, 0], [1.0, 1, 0], [0, 0, 1]]\n',
     ["fan.hub_mass_kg and fan.polar_inertia_kg_m2", "1e-10"]),
    ('[correlation]\nmeasure = "normal-scores"\n' + _THREE_KEYS + 'matrix = [[1, 0, 0], [0, 1, -1.0], [0, -1.0, 1]]\n',
     ["fan.polar_inertia_kg_m2 and fan.transverse_inertia_kg_m2", "-1"]),
    ('[correlation]\nmethod = "iman-conover"\n' + _THREE_KEYS + 'matrix = [[1, 0, 0.99999999999], '
     '[0, 1, 0], [0.99999999999, 0, 1]]\n', ["fan.hub_mass_kg and fan.transverse_inertia_kg_m2"]),
    # three correlations each allowed alone, singular together: rho_13 = rho_12 rho_23 + the rest
    ('[correlation]\nmeasure = "normal-scores"\n' + _THREE_KEYS + 'matrix = [[1, 0.6, 0.8], [0.6, 1, 0.0], '
     '[0.8, 0.0, 1]]\n', ["smallest eigenvalue", "fan.hub_mass_kg and fan.transverse_inertia_kg_m2"]),
])
def test_a_singular_correlation_matrix_is_refused(in_repo, run_main, tmp_path, no_work, correlation, words):
    """A rank correlation of 1 is 2 sin(pi/6) = 0.9999999999999999 as the copula converts it, which
    the Cholesky factorisation accepted: the smallest eigenvalue is held to 1e-10, and the pair
    nearest +-1 is named."""
    path = tmp_path / "unc.toml"
    path.write_text(_TWO_INPUTS + correlation, encoding="utf-8")
    rc, out, err = run_main(["uncertainty", L2, "-c", FESET, "-u", str(path), "--samples", "10", "--serial"])
    _one_line_error(rc, out, err, "uncertainty", path, "correlation.matrix", "positive definite", *words)


def test_a_strong_but_regular_correlation_is_accepted(in_repo, repo_root, tmp_path):
    from sizer.uncertainty.spec import load_uncertainty

    path = tmp_path / "unc.toml"
    path.write_text(_TWO_INPUTS + '[correlation]\n' + _THREE_KEYS
                    + 'matrix = [[1, 0.99, 0], [0.99, 1, 0], [0, 0, 1]]\n', encoding="utf-8")
    assert load_uncertainty(path).correlation.matrix[0, 1] == 0.99
    for shipped in ("nsa.toml", "nsa_correlated.toml"):
        load_uncertainty(repo_root / "uncertainty" / shipped)


# ---------------------------------------------------------------------------------------------
# sweeps: every point's whole input, bounds and the model's own rules included, before any solve

@pytest.fixture
def no_solve(monkeypatch):
    import sizer.sizing
    from sizer.studies import whatif

    def solve(*args, **kwargs):
        pytest.fail("a point was solved")

    monkeypatch.setattr(whatif, "size", solve)
    monkeypatch.setattr(sizer.sizing, "size", solve)


@pytest.mark.parametrize("argv,words", [
    # point 4's lower bound 2.0 is above the default upper bound, 1.2 x 1.63 = 1.956 m
    (["whatif", L1, "-c", FESET, "--vary", "design.bearing_span_m.lower=1.4:2.0:4"],
     ["at point 4 of 4", "design.bearing_span_m.lower = 2", "empty range [2, 1.956]"]),
    (["whatif", L1, "-c", RSET, "--model", "reduced", "--vary", "design.bearing_span_m.lower=1.4:2.0:4"],
     ["at point 4 of 4", "empty range [2, 1.956]"]),
    # the reduced NLP needs a disk-like fan, Jp >= Jt = 18.3463 kg m^2: point 3's Jp is 10
    (["whatif", L1, "-c", RSET, "--model", "reduced", "--vary", "fan.polar_inertia_kg_m2=30:10:3"],
     ["at point 3 of 3", "fan.polar_inertia_kg_m2 = 10", "Jp >= Jt"]),
    (["whatif", L1, "-c", FESET, "--vary", "limits.mount_rear_N=1e5:2e5:2",
      "--vary", "design.bearing_front_stiffness_N_per_m.upper=5e8:1e7:3"],
     ["at point 3 of 6", "design.bearing_front_stiffness_N_per_m.upper"]),
])
def test_every_point_of_a_sweep_is_checked_before_the_first_solve(in_repo, run_main, no_solve, argv, words):
    """The last point's empty range used to be found after points 1-3 were solved (2 minutes)."""
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, "whatif", "--vary", *words)


# ---------------------------------------------------------------------------------------------
# physically inconsistent speeds: the event runs down from redline

@pytest.mark.parametrize("argv,words", [
    # NSA-1HPT's redline is 448.9336 rad/s
    (["transient", L1, "--set", "rotor.windmill_speed_rad_s=500"],
     ["--set", "rotor.windmill_speed_rad_s = 500", "below", "rotor.operating_speed_rad_s = 448.934", "run-up"]),
    (["transient", L1, "--set", "rotor.windmill_speed_rad_s=448.9336"], ["rotor.windmill_speed_rad_s", "below"]),
    (["transient", L1, "--set", "rotor.operating_speed_rad_s=100"],
     ["--set", "rotor.operating_speed_rad_s = 100", "rotor.windmill_speed_rad_s = 120"]),
    (["transient", L1, "--set", "rotor.idle_speed_rad_s=600"], ["rotor.idle_speed_rad_s = 600", "below"]),
    (["transient", L1, "--set", "rotor.windmill_band_rad_s=[90, 500]"], ["rotor.windmill_band_rad_s", "below"]),
    (["transient", L1, "-c", FESET, "--set", "transient.windmill_speed_rad_s=900"],
     ["--set", "transient.windmill_speed_rad_s = 900", "rotor.operating_speed_rad_s = 448.934", "run-up"]),
    (["size", L1, "-c", FESET, "--set", "transient.windmill_speed_rad_s=900"],
     ["transient.windmill_speed_rad_s = 900", "run-up"]),
    (["size", L1, "-c", RSET, "--model", "reduced", "--set", "critical_speed.windmill_band_rad_s=[90, 600]",
      "--set", "critical_speed.windmill_side=either"],
     ["critical_speed.windmill_band_rad_s", "rotor.operating_speed_rad_s = 448.934"]),
    (["size", L1, "-c", FESET, "--set", "critical_speed.windmill_band_rad_s=[400, 600]"],
     ["critical_speed.windmill_band_rad_s", "below"]),
    (["whatif", L1, "-c", FESET, "--vary", "rotor.operating_speed_rad_s=448:110:3"],
     ["--vary", "at point 3 of 3", "rotor.windmill_speed_rad_s = 120"]),
    (["uncertainty", L1, "-c", FESET, "-u", "uncertainty/nsa.toml", "--set", "transient.windmill_speed_rad_s=900"],
     ["transient.windmill_speed_rad_s = 900"]),
])
def test_a_windmill_speed_above_redline_is_refused(in_repo, run_main, no_work, no_solve, monkeypatch, argv, words):
    """A windmill speed above redline makes the run-down a run-up; it ran silently."""
    from sizer.sizing import fe_solve

    monkeypatch.setattr(fe_solve, "branches_for", lambda *a, **k: pytest.fail("the sizing started"))
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, argv[0], *words)


_ONE = '[inputs."fan.hub_mass_kg"]\ndistribution = "normal"\nrelative = true\nmean = 1.0\nstd = 0.05\n'
_UNIFORM = '[inputs."fan.hub_mass_kg"]\ndistribution = "uniform"\nrelative = true\nlow = 0.9\nhigh = 1.1\n'
BAD_UNCERTAINTY = [
    # every key of an uncertainty file, each wrong once: (what, text, the key named)
    ("name not a string", 'name = 3\n' + _ONE, "name"),
    ("description not a string", 'description = [1]\n' + _ONE, "description"),
    ("no inputs", 'name = "x"\n', "inputs"),
    ("inputs not a table", 'inputs = 3\n', "inputs"),
    ("an input not a table", 'inputs = { "fan.hub_mass_kg" = 3 }\n', 'inputs."fan.hub_mass_kg"'),
    ("no distribution", '[inputs."fan.hub_mass_kg"]\nmean = 1.0\nstd = 0.1\n', "distribution"),
    ("distribution not a string", _ONE.replace('"normal"', "3"), "distribution"),
    ("relative not a boolean", _ONE.replace("relative = true", 'relative = "yes"'), "relative"),
    ("mean missing", _ONE.replace("mean = 1.0\n", ""), ".mean"),
    ("mean nan", _ONE.replace("mean = 1.0", "mean = nan"), ".mean"),
    ("mean a huge integer", _ONE.replace("mean = 1.0", "mean = " + "9" * 400), ".mean"),
    ("std a string", _ONE.replace("std = 0.05", 'std = "5 %"'), ".std"),
    ("std inf", _ONE.replace("std = 0.05", "std = inf"), ".std"),
    ("lognormal mean <= 0", _ONE.replace('"normal"', '"lognormal"').replace("mean = 1.0", "mean = 0.0"), ".mean"),
    ("uniform low > high", _UNIFORM.replace("low = 0.9", "low = 1.2"), ".low"),
    ("triangular mode outside", ('[inputs."fan.hub_mass_kg"]\ndistribution = "triangular"\nrelative = true\n'
                                 'low = 0.9\nmode = 1.5\nhigh = 1.1\n'), ".mode"),
    ("truncate not a pair", _ONE + "truncate = 0.9\n", ".truncate"),
    ("truncate with nan", _ONE + "truncate = [nan, 1.1]\n", ".truncate"),
    ("truncate with a huge integer", _ONE + "truncate = [0, " + "9" * 400 + "]\n", ".truncate"),
    ("truncate outside the mass", _ONE + "truncate = [5.0, 6.0]\n", ".truncate"),
    ("a spread past zero", ('[inputs."fan.hub_mass_kg"]\ndistribution = "normal"\nrelative = true\nmean = 1.0\n'
                            'std = 0.5\n'), 'inputs."fan.hub_mass_kg"'),
    ("an unknown key in a correlation", _UNIFORM + '[correlation]\nkeys = ["fan.hub_mass_kg"]\nmatrx = 1\n',
     "correlation.matrx"),
    ("a method", _UNIFORM + '[correlation]\nmethod = "pearson"\n', "correlation.method"),
    ("a measure", _UNIFORM + '[correlation]\nmeasure = "kendall"\n', "correlation.measure"),
    ("Iman-Conover on normal scores", _UNIFORM + '[correlation]\nmethod = "iman-conover"\nmeasure = "normal-scores"\n',
     "correlation.measure"),
    ("one key", _UNIFORM + '[correlation]\nkeys = ["fan.hub_mass_kg"]\nmatrix = [[1]]\n', "correlation.keys"),
    ("a key twice", _TWO_INPUTS + '[correlation]\nkeys = ["fan.hub_mass_kg", "fan.hub_mass_kg"]\n'
     'matrix = [[1, 0], [0, 1]]\n', "correlation.keys"),
    ("a matrix of the wrong size", _TWO_INPUTS + '[correlation]\n' + _THREE_KEYS + 'matrix = [[1, 0], [0, 1]]\n',
     "correlation.matrix"),
    ("a huge integer entry", _TWO_INPUTS + '[correlation]\n' + _THREE_KEYS
     + 'matrix = [[1, ' + "9" * 400 + ', 0], [0, 1, 0], [0, 0, 1]]\n', "correlation.matrix"),
    ("an entry above 1", _TWO_INPUTS + '[correlation]\n' + _THREE_KEYS
     + 'matrix = [[1, 1.5, 0], [1.5, 1, 0], [0, 0, 1]]\n', "correlation.matrix"),
    ("not symmetric", _TWO_INPUTS + '[correlation]\n' + _THREE_KEYS
     + 'matrix = [[1, 0.5, 0], [0.4, 1, 0], [0, 0, 1]]\n', "correlation.matrix"),
    ("a diagonal not 1", _TWO_INPUTS + '[correlation]\n' + _THREE_KEYS
     + 'matrix = [[0.9, 0, 0], [0, 1, 0], [0, 0, 1]]\n', "correlation.matrix"),
    ("a key of no layout", ('[inputs."bearings.mid_stiffness_N_per_m"]\ndistribution = "uniform"\nrelative = true\n'
                            'low = 0.9\nhigh = 1.1\n'), "bearings.mid_stiffness_N_per_m"),
    ("the windmill speed", '[inputs."rotor.windmill_speed_rad_s"]\ndistribution = "uniform"\nlow = 100\nhigh = 130\n',
     "rotor.windmill_speed_rad_s"),
    ("a constraint key that is no limit", ('[inputs."critical_speed.windmill_side"]\ndistribution = "uniform"\n'
                                           'low = 0\nhigh = 1\n'), "critical_speed.windmill_side"),
]


@pytest.mark.parametrize("what,text,key", BAD_UNCERTAINTY, ids=[b[0] for b in BAD_UNCERTAINTY])
def test_every_key_of_an_uncertainty_file_is_checked(in_repo, run_main, tmp_path, no_work, what, text, key):
    path = tmp_path / "unc.toml"
    path.write_text(text, encoding="utf-8")
    for argv in (["uncertainty", L1, "-c", FESET, "-u", str(path), "--serial"],
                 ["size", L1, "-c", FESET, "-u", str(path), "--robust", "P95"]):
        rc, out, err = run_main(argv)
        _one_line_error(rc, out, err, argv[0], path, key)


@pytest.mark.parametrize("argv, flag", [(["trade", "--workers", "0"], "--workers"),
                                        (["analyze", L1, "--set", "x=1"], "--set x=1")])
def test_a_flag_the_subcommand_does_not_take_names_the_subcommand(run_main, argv, flag):
    """argparse alone said "sizer: error: unrecognized arguments: --workers", naming neither the
    subcommand that refuses it nor where its options are listed."""
    rc, out, err = run_main(argv)
    _one_line_error(rc, out, err, argv[0], f"unrecognized arguments: {flag}", f"'sizer {argv[0]} --help'")
