"""Warnings: a value the physics allows but engines do not use (a unit slip), or a front support
softer intact than after its fuse. One mechanism (``sizer._schema.TYPICAL`` beside the hard
limits, :class:`sizer.errors.InputWarning`, the command line's one line each on stderr): the
value is used as given, ``--no-warnings`` hides the lines, stdout (and ``--json``) never holds
them, and a run refused with exit 2 before its work prints its error line alone. The shipped
inputs give none.
"""

from __future__ import annotations

import glob
import json
import math
import tomllib

import pytest

from conftest import REPO_ROOT
from sizer._schema import QUANTITY_RANGES, TYPICAL
from sizer.architecture import load_architecture
from sizer.constraints import load_constraints
from sizer.uncertainty.spec import bind, load_uncertainty
from toml_writer import dumps

L1 = "architectures/nsa_1hpt.toml"
L3B = "architectures/nsa_1hpt_3brg.toml"
RSET = "tests/data/reduced_sets/baseline.toml"
FESET = "constraints/baseline.toml"
WARNING = "warning: "


def _lines(err):
    return err.strip().splitlines() if err.strip() else []


def _layout(tmp_path, edits, layout=L1, name="layout.toml"):
    tree = tomllib.loads((REPO_ROOT / layout).read_text(encoding="utf-8"))
    for dotted, value in edits.items():
        node = tree
        parts = dotted.split(".")
        for part in parts[:-1]:
            node = node[int(part)] if part.isdigit() else node[part]
        node[parts[-1]] = value
    path = tmp_path / name
    path.write_text(dumps(tree), encoding="utf-8")
    return path


# ---------------------------------------------------------------------------------------------
# the table

def test_every_class_has_a_typical_range_inside_its_hard_range():
    assert set(TYPICAL) == set(QUANTITY_RANGES)
    for name, (lo, hi, slip_low, slip_high) in TYPICAL.items():
        hard_lo, hard_hi = QUANTITY_RANGES[name][:2]
        assert hard_lo <= lo < hi <= hard_hi, name
        assert all(s is None or isinstance(s, str) for s in (slip_low, slip_high)), name


#: a shipped value of a class and the factor its likeliest unit slip multiplies it by: each
#: slipped value must leave the typical range on the side whose slip the table names
SLIPS = [
    # (class, shipped value, factor, the unit the warning must name)
    ("stiffness", 1.10e8, 1e-3, "N/mm"),                 # 110e3: typed in N/mm (issue 20's example)
    ("clearance", 4.6e-3, 1e3, "mm"),                    # 4.6: a deflection limit typed in mm
    ("length", 1.63, 1e3, "mm"),                         # the span in mm
    ("radius", 0.055, 1e3, "mm"),                        # part A's radius in mm
    ("speed", 448.9336, 60 / (2 * math.pi), "rpm"),      # redline 4287 rpm
    ("torque", 33.4e3, 1e-3, "kN m"),                    # 33.4 kN m
    ("force", 117e3, 1e-3, "kN"),                        # net thrust 117 kN
    ("force_limit", 650e3, 1e-3, "kN"),                  # the front-mount limit of baseline.toml
    ("ratio", 0.45, 100.0, "percent"),                   # max_fraction_of_redline as 45 %
    ("stress", 1.6e9, 1 / 6894.757, "psi"),              # 1.6 GPa = 232,060 psi
    ("gravity", 9.82, 1 / 0.3048, "ft/s^2"),             # 32.2 ft/s^2
    ("mass", 98.604, 1e3, "g"),                          # the NSA hub in grams
    ("time", 3.0, 1e3, "ms"),                            # the run-down time constant in ms
    ("angle", 0.1, 180 / math.pi, "degrees"),            # the tilt limit in degrees (5.7)
    ("damping", 5e5, 1e-3, "N s/mm"),                    # the damper bound in N s/mm
]


@pytest.mark.parametrize("quantity,value,factor,unit", SLIPS, ids=[s[0] for s in SLIPS])
def test_each_unit_slip_leaves_the_typical_range_and_is_named(quantity, value, factor, unit):
    from sizer._schema import typical_warning

    lo, hi = TYPICAL[quantity][:2]
    assert lo <= value <= hi, "the shipped value is typical"
    assert typical_warning("f.toml", "k", value, quantity) is None
    warning = typical_warning("f.toml", "k", value * factor, quantity)
    assert warning is not None and f"looks like {unit}" in warning.message, (quantity, value * factor)
    assert f"{lo:g} to {hi:g}" in warning.message and "used as given" in warning.message


def test_zero_is_never_atypical_where_the_class_allows_it():
    from sizer._schema import typical_warning

    for quantity in ("bore", "damping", "torque", "force"):
        assert QUANTITY_RANGES[quantity][0] == 0.0
        assert typical_warning("f.toml", "k", 0.0, quantity) is None


def test_the_shipped_inputs_give_no_warnings():
    layouts = sorted(glob.glob(str(REPO_ROOT / "architectures" / "*.toml")))
    sets = sorted(glob.glob(str(REPO_ROOT / "constraints" / "*.toml"))
                  + glob.glob(str(REPO_ROOT / "tests" / "data" / "reduced_sets" / "*.toml"))
                  + [str(REPO_ROOT / "tests" / "data" / "uncertainty" / "small_set.toml")])
    assert len(layouts) == 5 and len(sets) == 8
    for path in layouts:
        assert load_architecture(path).warnings == (), path
    for path in sets:
        assert load_constraints(path).warnings == (), path
    cons = load_constraints(REPO_ROOT / FESET)
    # the *_on_pylon uncertainty files vary the engine around the rotor: they go with the layouts
    # that have one, on the coupled engine
    files = glob.glob(str(REPO_ROOT / "uncertainty" / "*.toml"))
    for name in ("nsa_1hpt", "nsa_2hpt"):
        arch = load_architecture(REPO_ROOT / "architectures" / f"{name}.toml")
        for unc in files:
            if not unc.endswith("_on_pylon.toml"):
                assert bind(load_uncertainty(unc), arch, cons).warnings == (), unc
        coupled = load_architecture(REPO_ROOT / "architectures" / "coupled" / f"{name}_on_pylon.toml").on_structure()
        for unc in files:
            if unc.endswith("_on_pylon.toml"):
                assert bind(load_uncertainty(unc), coupled, cons).warnings == (), unc
    assert any(f.endswith("_on_pylon.toml") for f in files)


# ---------------------------------------------------------------------------------------------
# issue 20's two examples on the command line

def test_a_stiffness_in_n_per_mm_warns_and_runs(in_repo, run_main, tmp_path):
    """110e3 N/m (N/mm typed for N/m) put NSA-1HPT's critical at 15 rad/s without a word: now one
    line names the file, the key, the value, the typical range and the slip; the JSON is intact."""
    path = _layout(tmp_path, {"bearings.front_stiffness_N_per_m": 110e3})
    rc, out, err = run_main(["analyze", str(path), "--json"])
    assert rc == 0, err
    data = json.loads(out)
    assert data["bearings"]["front"]["stiffness_N_per_m"] == 110e3          # used as given
    (line,) = _lines(err)
    assert line.startswith(f"sizer analyze: {WARNING}{path}: bearings.front_stiffness_N_per_m = 110000.0: ")
    assert "looks like N/mm" in line and "5e+06 to 5e+09 N/m" in line and "used as given" in line


def test_a_deflection_limit_in_mm_warns(in_repo, run_main):
    rc, out, err = run_main(["size", L1, "-c", RSET, "--model", "reduced", "--starts", "1", "--json",
                             "--set", "limits.bearing_front_deflection_m=4.6"])
    assert rc in (0, 3), err
    json.loads(out)
    (line,) = _lines(err)
    assert line.startswith(f"sizer size: {WARNING}--set (for {RSET}): limits.bearing_front_deflection_m = 4.6: ")
    assert "4.6 m looks like mm" in line and "1e-05 to 0.5 m" in line


# ---------------------------------------------------------------------------------------------
# the soft intact support

@pytest.mark.parametrize("layout,edits,key,other", [
    (L1, {"bearings.front_intact_stiffness_N_per_m": 5e7}, "bearings.front_intact_stiffness_N_per_m",
     "bearings.front_stiffness_N_per_m = 1.1e+08"),
    (L3B, {"rotor.bearing.2.intact_stiffness_N_per_m": 5e7, "rotor.bearing.2.fuse_load_N": 250e3},
     "rotor.bearing[2].intact_stiffness_N_per_m", "rotor.bearing[2].stiffness_N_per_m = 1.1e+08"),
])
def test_an_intact_support_softer_than_after_its_fuse_warns(in_repo, run_main, tmp_path, layout, edits, key, other):
    """Intact 5e7 N/m against 1.1e8 N/m after the fuse: the fuse would stiffen the support; more
    likely the two are swapped. A warning (both keys named), not a refusal."""
    path = _layout(tmp_path, edits, layout)
    rc, out, err = run_main(["analyze", str(path), "--json"])
    assert rc == 0, err
    json.loads(out)
    (line,) = _lines(err)
    assert line.startswith(f"sizer analyze: {WARNING}{path}: {key} = 50000000.0: softer than the post-fuse {other}")
    assert "swapped" in line


def test_an_intact_support_as_stiff_as_after_its_fuse_is_no_warning(tmp_path):
    path = _layout(tmp_path, {"bearings.front_intact_stiffness_N_per_m": 1.1e8})
    assert load_architecture(path).warnings == ()


# ---------------------------------------------------------------------------------------------
# every command: --no-warnings, stdout, exit 2, once per run

@pytest.fixture
def slipped(tmp_path):
    return _layout(tmp_path, {"bearings.rear_stiffness_N_per_m": 110e3}, name="slipped.toml")


def _commands(path, tmp_path):
    return {
        "analyze": ["analyze", str(path), "--json"],
        "size": ["size", str(path), "-c", RSET, "--model", "reduced", "--starts", "1", "--json"],
        "trade": ["trade", str(path), "-c", RSET, "-c", "tests/data/reduced_sets/min_shaft_mass.toml", "--model",
                  "reduced", "--starts", "1", "--no-reduced", "-o", str(tmp_path / "t.xlsx"), "--json"],
        "whatif": ["whatif", str(path), "-c", RSET, "--model", "reduced", "--vary", "limits.mount_rear_N=2e5:3e5:2",
                   "--json"],
        "transient": ["transient", str(path), "--duration", "0.05", "--no-check", "--json"],
        "uncertainty": ["uncertainty", str(path), "-c", FESET, "-u", "uncertainty/nsa.toml", "--samples", "2",
                        "--serial", "--json"],
    }


@pytest.mark.parametrize("command", ["analyze", "size", "trade", "whatif", "transient", "uncertainty"])
def test_every_command_warns_once_and_no_warnings_hides_it(in_repo, run_main, tmp_path, slipped, command):
    argv = _commands(slipped, tmp_path)[command]
    rc, out, err = run_main(argv)
    assert rc in (0, 3), err
    json.loads(out)
    lines = _lines(err)
    if command == "trade":              # with --json the workbook's path and the closing count are on stderr
        lines = [x for x in lines if not x.startswith("Workbook: ") and " ran: " not in x]
    (line,) = lines                   # once, though trade loads the layout for each set
    assert line.startswith(f"sizer {command}: {WARNING}{slipped}: bearings.rear_stiffness_N_per_m = 110000.0")
    rc, out, err = run_main(argv + ["--no-warnings"])
    assert rc in (0, 3)
    json.loads(out)
    assert all(not x.startswith(f"sizer {command}: ") for x in _lines(err)), err


def test_robust_sizing_warns_before_its_work(in_repo, run_main, slipped, monkeypatch):
    import sizer.uncertainty.robust
    from sizer.errors import InputError

    def stop(*args, **kwargs):
        raise InputError("robust", allowed="stopped by the test")

    monkeypatch.setattr(sizer.uncertainty.robust, "robust_size", stop)
    argv = ["size", str(slipped), "-c", FESET, "-u", "uncertainty/nsa.toml", "--robust", "P95", "--serial"]
    rc, out, err = run_main(argv)
    assert rc == 2 and out == ""
    first, last = _lines(err)
    assert first.startswith(f"sizer size: {WARNING}{slipped}: bearings.rear_stiffness_N_per_m")
    assert last == "sizer size: error: robust: stopped by the test"
    rc, out, err = run_main(argv + ["--no-warnings"])
    assert rc == 2 and out == ""
    assert _lines(err) == ["sizer size: error: robust: stopped by the test"]


def test_a_run_refused_before_its_work_prints_its_error_alone(in_repo, run_main, slipped):
    rc, out, err = run_main(["size", str(slipped), "-c", RSET, "--model", "reduced", "--set", "limits.fan_orbit_m=-1"])
    assert rc == 2 and out == ""
    (line,) = _lines(err)
    assert line.startswith("sizer size: error: --set")


def test_a_sweep_into_atypical_values_warns_naming_vary(in_repo, run_main):
    rc, out, err = run_main(["whatif", L1, "-c", RSET, "--model", "reduced", "--json",
                             "--vary", "bearings.front_stiffness_N_per_m=1e8:1e5:2"])
    assert rc == 0, err
    assert len(json.loads(out)["points"]) == 2
    (line,) = _lines(err)
    assert line.startswith(f"sizer whatif: {WARNING}--vary: bearings.front_stiffness_N_per_m = 100000.0: value 2 of 2")
    assert "N/mm" in line


def test_a_design_file_warns_on_atypical_values_and_on_what_it_leaves_out(in_repo, run_main, tmp_path):
    arch = load_architecture(REPO_ROOT / L1)
    design = {k: v for k, v in arch.design("fe").items() if "damping" not in k}
    design["bearing_front_stiffness_N_per_m"] = 110e3
    path = tmp_path / "sized.json"
    path.write_text(json.dumps({"architecture": arch.name, "design": design}), encoding="utf-8")
    rc, out, err = run_main(["transient", L1, "--design", str(path), "--duration", "0.05", "--no-check", "--json"])
    assert rc == 0, err
    json.loads(out)
    slip, lacking = _lines(err)
    assert slip.startswith(f"sizer transient: {WARNING}{path}: design.bearing_front_stiffness_N_per_m = 110000.0: ")
    assert lacking.startswith(f"sizer transient: {WARNING}{path}: design: gives no bearing_rear_damping_Ns_per_m, "
                              "bearing_front_damping_Ns_per_m")


def test_an_absolute_uncertain_input_centred_on_a_slip_warns(in_repo, run_main, tmp_path):
    unc = tmp_path / "unc.toml"
    unc.write_text('[inputs."bearings.front_stiffness_N_per_m"]\ndistribution = "uniform"\nlow = 1.0e5\n'
                   'high = 1.2e5\n', encoding="utf-8")
    rc, out, err = run_main(["uncertainty", L1, "-c", FESET, "-u", str(unc), "--samples", "2", "--serial", "--json"])
    assert rc == 0, err
    json.loads(out)
    (line,) = _lines(err)
    assert line.startswith(f'sizer uncertainty: {WARNING}{unc}: inputs."bearings.front_stiffness_N_per_m": '
                           "uniform(")
    assert "is centred at 110000 N/m looks like N/mm" in line
