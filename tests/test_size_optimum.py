"""The reported reduced-model optimum of every layout x set, checked from outside the NLP.

The sets are the ones written for the reduced (thesis) model, tests/data/reduced_sets
(the shipped constraints/*.toml are the FE sets). Each optimum (from
``sizer size --model reduced --json``, in process) is re-evaluated with the numpy
model: every limit of the constraint file is recomputed here from the model outputs
(not through sizer.sizing.rows) and must hold to 1e-6 relative; the reported row
values and the ``metrics`` block must match the re-evaluation (and ``sizer analyze`` on
a layout carrying the optimum design) to 1e-9 relative. Also the JSON contract, the
"done when" of the issue (optimal, a physical constraint active) and the improvement
on the thesis design.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from sizer import analyze, load_architecture
from sizer.analysis import with_design
from sizer.cli import main
from sizer.model import evaluate

ROOT = Path(__file__).resolve().parent.parent
LAYOUT_FILES = {"NSA-1HPT": ROOT / "architectures" / "nsa_1hpt.toml",
                "NSA-2HPT": ROOT / "architectures" / "nsa_2hpt.toml"}
# the constraint sets written for the reduced (thesis) model (constraints/*.toml are the FE sets now)
SETS = {name: ROOT / "tests" / "data" / "reduced_sets" / f"{name}.toml"
        for name in ("baseline", "windmill_below", "min_shaft_mass")}
COMBOS = [(e, s) for e in LAYOUT_FILES for s in SETS]
IDS = [f"{e}-{s}" for e, s in COMBOS]

# [load_cases] defaults (README "Constraint files", thesis section 6)
LOAD_CASE_DEFAULTS = {"bearings": "static", "mounts": "dynamic", "bearing_deflection": "dynamic",
                      "shaft_strength": "dynamic"}
DESIGN_KEYS = {"shaft_a_outer_radius_m", "shaft_a_wall_m", "shaft_b_outer_radius_m", "shaft_b_wall_m",
               "bearing_rear_stiffness_N_per_m", "bearing_front_stiffness_N_per_m", "bearing_span_m",
               "shaft_a_inner_radius_m", "shaft_b_inner_radius_m"}
TOL = 1e-6


def run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def sized():
    """(engine, set) -> JSON of `sizer size ARCH -c SET --model reduced --json`."""
    results = {}
    for engine, cset in COMBOS:
        rc, out, err = run_cli(["size", LAYOUT_FILES[engine], "-c", SETS[cset], "--model", "reduced", "--json"])
        results[engine, cset] = (rc, json.loads(out), err)
    return results


@pytest.fixture(scope="module")
def archs():
    return {name: load_architecture(path) for name, path in LAYOUT_FILES.items()}


def _cases(setting):
    return ("static", "dynamic") if setting == "both" else (setting,)


def independent_checks(cset_tree, out, design, arch_params):
    """Every limit of a constraint file at one design, from the numpy outputs.

    Returns {row name: (value, satisfied within TOL relative)} with the row names the
    JSON uses: "<limit> (<case>)" for loads, "shaft_x_von_mises_Pa (<case>)", the bare
    key for scalars, "critical_speed_fraction" and "windmill_separation_<side>".
    """
    lc = dict(LOAD_CASE_DEFAULTS, **cset_tree.get("load_cases", {}))
    checks = {}
    for key, limit in cset_tree.get("limits", {}).items():
        if key in ("mount_front_N", "mount_rear_N"):
            for c in _cases(lc["mounts"]):
                v = float(out[f"{c}.{key}"])
                checks[f"{key} ({c})"] = (v, abs(v) <= limit * (1 + TOL))
        elif key in ("bearing_front_N", "bearing_rear_N"):
            for c in _cases(lc["bearings"]):
                v = float(out[f"{c}.{key}"])
                checks[f"{key} ({c})"] = (v, abs(v) <= limit * (1 + TOL))
        elif key in ("bearing_front_deflection_m", "bearing_rear_deflection_m"):
            end = key.split("_")[1]
            for c in _cases(lc["bearing_deflection"]):
                v = float(out[f"{c}.bearing_{end}_N"]) / design[f"bearing_{end}_stiffness_N_per_m"]
                checks[f"{key} ({c})"] = (v, abs(v) <= limit * (1 + TOL))
        elif key == "shaft_mass_kg":
            v = float(out["shaft_mass_kg"])
            checks[key] = (v, v <= limit * (1 + TOL))
        elif key == "fan_orbit_m":
            v = float(out["displacement_m"])
            checks[key] = (v, abs(v) <= limit * (1 + TOL))
        elif key == "fan_tilt_rad":
            v = float(out["tilt_rad"])
            checks[key] = (v, abs(v) <= limit * (1 + TOL))
        else:
            raise AssertionError(f"limit {key} not handled by this test")
    # strength: sigma = M Ro / I, tau = T Ro / (2 I), sigma_vM = sqrt(sigma^2 + 3 tau^2), by hand
    torque = float(arch_params.lp_shaft_torque_Nm)
    for key, allow in cset_tree.get("strength", {}).items():
        part = key.split("_")[1]
        ro = design[f"shaft_{part}_outer_radius_m"]
        ri = ro - design[f"shaft_{part}_wall_m"]
        inertia = math.pi / 4 * (ro**4 - ri**4)
        for c in _cases(lc["shaft_strength"]):
            moment = float(out[f"{c}.front_bearing_moment_Nm"])
            v = math.hypot(moment * ro / inertia, math.sqrt(3) * torque * ro / (2 * inertia))
            checks[f"shaft_{part}_von_mises_Pa ({c})"] = (v, v <= allow * (1 + TOL))
    crit = cset_tree.get("critical_speed", {})
    wcr = float(out["critical_speed_rad_s"])
    if "max_fraction_of_redline" in crit:
        v = wcr / float(arch_params.operating_speed_rad_s)
        checks["critical_speed_fraction"] = (v, v <= crit["max_fraction_of_redline"] * (1 + TOL))
    if "windmill_band_rad_s" in crit:
        lo, hi = crit["windmill_band_rad_s"]
        sep = crit.get("windmill_separation", 0.0)
        side = crit["windmill_side"]
        below = (1 - wcr / lo, wcr <= lo * (1 - sep) * (1 + TOL))
        above = (wcr / hi - 1, wcr >= hi * (1 + sep) * (1 - TOL))
        if side in ("below", "either"):
            checks["windmill_separation_below"] = below
        if side in ("above", "either"):
            checks["windmill_separation_above"] = above
    return checks


def _layout_overrides(design):
    return {"shaft.a.outer_radius_m": design["shaft_a_outer_radius_m"],
            "shaft.a.inner_radius_m": design["shaft_a_inner_radius_m"],
            "shaft.b.outer_radius_m": design["shaft_b_outer_radius_m"],
            "shaft.b.inner_radius_m": design["shaft_b_inner_radius_m"],
            "bearings.rear_stiffness_N_per_m": design["bearing_rear_stiffness_N_per_m"],
            "bearings.front_stiffness_N_per_m": design["bearing_front_stiffness_N_per_m"],
            "rotor.bearing_span_m": design["bearing_span_m"]}


def _assert_close_tree(actual, expected, path=""):
    if isinstance(expected, dict):
        assert set(actual) == set(expected), path
        for k in expected:
            _assert_close_tree(actual[k], expected[k], f"{path}.{k}")
    elif isinstance(expected, list):
        assert len(actual) == len(expected), path
        for i, (a, e) in enumerate(zip(actual, expected)):
            _assert_close_tree(a, e, f"{path}[{i}]")
    elif isinstance(expected, (int, float)) and not isinstance(expected, bool):
        assert actual == pytest.approx(expected, rel=1e-9, abs=1e-300), path
    else:
        assert actual == expected, path


# ------------------------------------------------------------------------------------- (2)

@pytest.mark.parametrize("engine,cset", COMBOS, ids=IDS)
def test_optimum_meets_every_limit_on_numpy_model(engine, cset, sized, archs):
    rc, res, _ = sized[engine, cset]
    assert rc == 0 and res["status"] == "optimal"
    arch = archs[engine]
    design = res["design"]
    out = evaluate(with_design(arch.parameters, design))
    tree = tomllib.loads(SETS[cset].read_text(encoding="utf-8"))
    checks = independent_checks(tree, out, design, arch.parameters)
    reported = {c["name"]: c for c in res["constraints"] if c["physical"]}
    # one row per limit of the file, no more, no fewer
    assert set(reported) == set(checks)
    for name, (value, ok) in checks.items():
        assert ok, f"{name} = {value} violates its limit"
        assert reported[name]["value"] == pytest.approx(value, rel=1e-9), name
    # geometry: bores open (inner radius >= 0) and inner = outer - wall
    for part in ("a", "b"):
        assert design[f"shaft_{part}_inner_radius_m"] >= 0
        assert design[f"shaft_{part}_inner_radius_m"] == pytest.approx(
            design[f"shaft_{part}_outer_radius_m"] - design[f"shaft_{part}_wall_m"], rel=1e-12)
    # the design lies within its bounds
    for v, b in res["bounds"].items():
        assert b["lower"] * (1 - 1e-12) <= design[v] <= b["upper"] * (1 + 1e-12), v
    # the objective, recomputed
    if tree["objective"]["minimize"] == "shaft_mass":
        expected = float(out["shaft_mass_kg"])
    else:
        expected = max(abs(float(out["dynamic.mount_front_N"])), abs(float(out["dynamic.mount_rear_N"])))
    assert res["objective"]["value"] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("engine,cset", COMBOS, ids=IDS)
def test_metrics_reproduce_numpy_model_and_analyze(engine, cset, sized, archs):
    _, res, _ = sized[engine, cset]
    arch = archs[engine]
    design = res["design"]
    metrics = res["metrics"]
    # sizer analyze on the layout file carrying the optimum design
    reanalysed = analyze(load_architecture(LAYOUT_FILES[engine], _layout_overrides(design)), "corrected").to_dict()
    _assert_close_tree(metrics, reanalysed)

    params = with_design(arch.parameters, design)
    out = evaluate(params)
    assert metrics["critical_speed_rad_s"] == pytest.approx(float(out["critical_speed_rad_s"]), rel=1e-9)
    assert metrics["response"]["displacement_m"] == pytest.approx(float(out["displacement_m"]), rel=1e-9)
    assert metrics["response"]["tilt_rad"] == pytest.approx(float(out["tilt_rad"]), rel=1e-9)
    assert metrics["shaft_mass_kg"] == pytest.approx(float(out["shaft_mass_kg"]), rel=1e-9)
    for case in ("static", "dynamic"):
        for k in ("bearing_front_N", "bearing_rear_N", "mount_front_N", "mount_rear_N", "unbalance_force_N"):
            assert metrics["loads"][case][k] == pytest.approx(float(out[f"{case}.{k}"]), rel=1e-9), (case, k)

    # by hand from k1, k2, k3 and the fan: eq. 121 as a quadratic in s = omega^2,
    # -(Jp - Jt) m s^2 + ((Jp - Jt) k1 - m k3) s + (k1 k3 - k2^2) = 0, the positive root
    k1, k2, k3 = (metrics["stiffness"][k] for k in ("k1_N_per_m", "k2_N_per_rad", "k3_Nm_per_rad"))
    m, jp, jt = metrics["fan_mass_kg"], metrics["fan_polar_inertia_kg_m2"], metrics["fan_transverse_inertia_kg_m2"]
    dj = jp - jt
    roots = np.roots([-dj * m, dj * k1 - m * k3, k1 * k3 - k2**2])
    s = max(r.real for r in roots if abs(r.imag) < 1e-9 * abs(r.real) and r.real > 0)
    assert metrics["critical_speed_rad_s"] == pytest.approx(math.sqrt(s), rel=1e-9)
    # eq. 119: r0 = m eps w^2 (dJ w^2 + k3) / chi(w)
    w, eps = metrics["operating_speed_rad_s"], metrics["eccentricity_m"]
    chi = -dj * m * w**4 + (dj * k1 - m * k3) * w**2 + (k1 * k3 - k2**2)
    assert metrics["response"]["displacement_m"] == pytest.approx(m * eps * w**2 * (dj * w**2 + k3) / chi, rel=1e-9)
    # static unbalance force m eps w^2
    assert metrics["loads"]["static"]["unbalance_force_N"] == pytest.approx(m * eps * w**2, rel=1e-12)


# ------------------------------------------------------------------------------------- (8)

@pytest.mark.parametrize("engine,cset", COMBOS, ids=IDS)
def test_optimal_with_a_physical_active_constraint(engine, cset, sized):
    rc, res, _ = sized[engine, cset]
    assert rc == 0
    assert res["status"] == "optimal"
    assert res["solver"]["return_status"] == "Solve_Succeeded"
    active_physical = [c for c in res["constraints"] if c["physical"] and c["active"] and c["limit_key"]]
    assert active_physical, "no physical constraint active"
    for c in active_physical:
        # active means on the limit: |value| (or value) equals it to 1e-6 relative
        bound = c["upper"] if c["upper"] is not None else c["lower"]
        value = abs(c["value"]) if c["kind"] == "abs_upper" else c["value"]
        assert value == pytest.approx(bound, rel=1e-6, abs=1e-12), c["name"]


@pytest.mark.parametrize("engine,cset", COMBOS, ids=IDS)
def test_baseline_feasibility_and_improvement(engine, cset, sized, archs):
    _, res, _ = sized[engine, cset]
    arch = archs[engine]
    tree = tomllib.loads(SETS[cset].read_text(encoding="utf-8"))
    layout = arch.design()
    out = evaluate(arch.parameters)
    checks = independent_checks(tree, out, layout, arch.parameters)
    feasible = all(ok for _, ok in checks.values())
    assert res["baseline_feasible"] is feasible
    if tree["objective"]["minimize"] == "shaft_mass":
        baseline = float(out["shaft_mass_kg"])
    else:
        baseline = max(abs(float(out["dynamic.mount_front_N"])), abs(float(out["dynamic.mount_rear_N"])))
    assert res["objective"]["baseline_value"] == pytest.approx(baseline, rel=1e-12)
    if feasible:
        assert res["objective"]["value"] < res["objective"]["baseline_value"]


def test_windmill_below_layouts_are_infeasible_by_hand(sized):
    # windmill_below.toml: omega_cr <= 90 x (1 - 0.15) = 76.5 rad/s; the thesis designs run at
    # 136 and 191 rad/s (sizer analyze), so neither layout design meets the set.
    for engine in LAYOUT_FILES:
        _, res, _ = sized[engine, "windmill_below"]
        assert res["baseline_feasible"] is False
        assert res["metrics"]["critical_speed_rad_s"] <= 76.5 * (1 + 1e-6)


# ------------------------------------------------------------------------------------ (10)

def test_json_contract(sized):
    rc, res, _ = sized["NSA-2HPT", "baseline"]
    for key in ("architecture", "constraint_set", "status", "objective", "baseline_feasible", "design",
                "baseline_design", "constraints", "metrics", "solver"):
        assert key in res, key
    assert res["architecture"] == "NSA-2HPT"
    assert res["constraint_set"] == "baseline"
    assert res["status"] == "optimal"
    assert set(res["objective"]) >= {"name", "value", "unit", "baseline_value"}
    assert res["objective"]["name"] == "peak_mount_load" and res["objective"]["unit"] == "N"
    assert isinstance(res["baseline_feasible"], bool)
    assert set(res["design"]) == DESIGN_KEYS
    assert set(res["baseline_design"]) == DESIGN_KEYS
    # baseline_design is the layout file's design
    tree = tomllib.loads(LAYOUT_FILES["NSA-2HPT"].read_text(encoding="utf-8"))
    assert res["baseline_design"]["shaft_a_outer_radius_m"] == tree["shaft"]["a"]["outer_radius_m"]
    assert res["baseline_design"]["shaft_b_inner_radius_m"] == tree["shaft"]["b"]["inner_radius_m"]
    assert res["baseline_design"]["bearing_span_m"] == tree["rotor"]["bearing_span_m"]
    assert res["baseline_design"]["bearing_front_stiffness_N_per_m"] == tree["bearings"]["front_stiffness_N_per_m"]
    assert res["constraints"]
    for c in res["constraints"]:
        assert set(c) >= {"name", "value", "lower", "upper", "unit", "active", "multiplier"}
        assert isinstance(c["active"], bool)
        if not c["active"]:
            assert c["multiplier"] == 0.0
    solver = res["solver"]
    assert set(solver) >= {"return_status", "iterations", "wall_time_s", "starts", "converged_starts"}
    # default multistart: the layout design plus three Halton points (sizer.sizing.solve.DEFAULT_STARTS)
    assert solver["starts"] == 4 and 1 <= solver["converged_starts"] <= 4
    assert isinstance(solver["iterations"], int) and solver["iterations"] > 0
    assert solver["wall_time_s"] > 0
    # metrics carries the same keys as `sizer analyze --json`
    rc2, out, _ = run_cli(["analyze", LAYOUT_FILES["NSA-2HPT"], "--model", "reduced", "--json"])
    assert rc2 == 0

    def keys(node, prefix=""):
        if isinstance(node, dict):
            return {f"{prefix}{k}" for k in node} | set().union(*(keys(v, f"{prefix}{k}.") for k, v in node.items()))
        return set()

    assert keys(res["metrics"]) == keys(json.loads(out))


# ------------------------------------------------------------------------------ (5), mass
# NSA-2HPT under min_shaft_mass: tighten limits.mount_rear_N to halfway between the rear
# mount load of the baseline optimum (peak-mount objective) and that of the lightest shaft.
# baseline.toml and min_shaft_mass.toml carry the same limits, so the baseline optimum is a
# witness that the tightened set is feasible; the row must bind and the mass must rise.

def _rear(res):
    (row,) = [c for c in res["constraints"] if c["name"] == "mount_rear_N (dynamic)"]
    return row


@pytest.fixture(scope="module")
def tightened_mass_case(sized):
    base_tree = tomllib.loads(SETS["baseline"].read_text(encoding="utf-8"))
    mass_tree = tomllib.loads(SETS["min_shaft_mass"].read_text(encoding="utf-8"))
    for section in ("limits", "strength", "critical_speed", "load_cases"):
        assert base_tree[section] == mass_tree[section]
    _, peak_opt, _ = sized["NSA-2HPT", "baseline"]
    _, free, _ = sized["NSA-2HPT", "min_shaft_mass"]
    rear_low, rear_free = abs(_rear(peak_opt)["value"]), abs(_rear(free)["value"])
    assert rear_low < rear_free
    new_limit = 0.5 * (rear_low + rear_free)
    tree = dict(mass_tree, limits=dict(mass_tree["limits"], mount_rear_N=new_limit))
    return tree, peak_opt["design"], free, new_limit


def test_tightened_rear_mount_set_has_a_feasible_witness(tightened_mass_case, archs):
    tree, witness, free, new_limit = tightened_mass_case
    arch = archs["NSA-2HPT"]
    out = evaluate(with_design(arch.parameters, witness))
    checks = independent_checks(tree, out, witness, arch.parameters)
    assert all(ok for _, ok in checks.values()), {k: v for k, (v, ok) in checks.items() if not ok}
    assert abs(checks["mount_rear_N (dynamic)"][0]) < new_limit
    # and the free mass optimum violates the new limit, so the row has to bind
    assert abs(_rear(free)["value"]) > new_limit


def test_set_tightens_mount_rear_limit_mass_objective(tightened_mass_case):
    tree, witness, free, new_limit = tightened_mass_case
    rc, out, err = run_cli(["size", LAYOUT_FILES["NSA-2HPT"], "-c", SETS["min_shaft_mass"], "--model", "reduced",
                            "--set", f"limits.mount_rear_N={new_limit!r}", "--json"])
    res = json.loads(out)
    assert (rc, res["status"]) == (0, "optimal"), err
    row = _rear(res)
    assert row["active"] and row["limit"] == new_limit and row["upper"] == new_limit
    assert abs(row["value"]) == pytest.approx(new_limit, rel=1e-6)
    assert res["objective"]["value"] > free["objective"]["value"] * (1 + 1e-6)
