"""Reduced sizing problems whose optimum is worked out here, independently of the NLP.

a) Bounds only, minimise shaft mass: the mass decreases monotonically in every
   geometric variable, so the optimum is every radius, wall and the span at its
   lower bound; the mass there is computed by hand from the layout file.
b) One free variable (part-A outer radius) against the part-A stress limit: the
   optimum is the smallest radius whose von Mises stress equals the allowable,
   found by bisection on the numpy model.
c) One free variable (front bearing stiffness) against a windmill-band limit on
   the critical speed ("above"): the optimum is the stiffness whose critical speed
   equals hi (1 + sep), found by bisection on the numpy model.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis import with_design
from sizer.constraints import DESIGN_VARIABLES, constraints_from_dict
from sizer.model import evaluate
from sizer.sizing import ProblemCache, size
from sizer.sizing.variables import SPECS

ROOT = Path(__file__).resolve().parent.parent
LAYOUT_FILES = {"NSA-1HPT": ROOT / "architectures" / "nsa_1hpt.toml",
                "NSA-2HPT": ROOT / "architectures" / "nsa_2hpt.toml"}
ENGINES = tuple(LAYOUT_FILES)


def _toml(name):
    return tomllib.loads(LAYOUT_FILES[name].read_text(encoding="utf-8"))


def _layout_design(tree):
    """The seven design variables as the layout file gives them (walls = outer - inner)."""
    a, b = tree["shaft"]["a"], tree["shaft"]["b"]
    return {
        "shaft_a_outer_radius_m": a["outer_radius_m"],
        "shaft_a_wall_m": a["outer_radius_m"] - a["inner_radius_m"],
        "shaft_b_outer_radius_m": b["outer_radius_m"],
        "shaft_b_wall_m": b["outer_radius_m"] - b["inner_radius_m"],
        "bearing_rear_stiffness_N_per_m": tree["bearings"]["rear_stiffness_N_per_m"],
        "bearing_front_stiffness_N_per_m": tree["bearings"]["front_stiffness_N_per_m"],
        "bearing_span_m": tree["rotor"]["bearing_span_m"],
    }


def _bisect(f, lo, hi, iterations=200, log=False):
    """Root of f on [lo, hi] (f(lo), f(hi) of opposite signs), to machine precision."""
    flo = f(lo)
    assert flo * f(hi) < 0, "bracket does not contain a sign change"
    for _ in range(iterations):
        mid = math.sqrt(lo * hi) if log else 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        fm = f(mid)
        if fm == 0:
            return mid
        if (fm < 0) == (flo < 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.fixture(scope="module")
def archs():
    return {name: load_architecture(path) for name, path in LAYOUT_FILES.items()}


@pytest.fixture(scope="module")
def cache():
    return ProblemCache()


# ------------------------------------------------------------------------------------- (a)
# m = rho_A pi (ro_A^2 - (ro_A - w_A)^2) span + rho_B pi (ro_B^2 - (ro_B - w_B)^2) overhang
#   dm/d ro = 2 rho pi w L > 0, dm/d w = 2 rho pi (ro - w) L > 0 (bore open: 30 - 4 = 26 mm,
#   100 - 6 = 94 mm at the lower bounds), dm/d span = rho_A A_A > 0: every lower bound is active.
# NSA-1HPT by hand: 8000 pi (0.03^2 - 0.026^2) 1.304 = 8000 pi 2.24e-4 1.304 = 7.3413 kg,
#   4430 pi (0.1^2 - 0.094^2) 0.6506 = 4430 pi 1.164e-3 0.6506 = 10.5394 kg; sum 17.881 kg.

def _hand_mass(tree, ro_a, w_a, ro_b, w_b, span):
    rho_a = tree["shaft"]["a"]["density_kg_per_m3"]
    rho_b = tree["shaft"]["b"]["density_kg_per_m3"]
    overhang = tree["rotor"]["overhang_m"]
    return (rho_a * math.pi * (ro_a**2 - (ro_a - w_a) ** 2) * span
            + rho_b * math.pi * (ro_b**2 - (ro_b - w_b) ** 2) * overhang)


def test_hand_mass_formula_spot_value():
    # the hand formula itself, against the numbers written out above (NSA-1HPT)
    tree = _toml("NSA-1HPT")
    assert _hand_mass(tree, 0.03, 0.004, 0.1, 0.006, 1.304) == pytest.approx(7.3413 + 10.5394, rel=2e-5)


def _default_lower(name, layout):
    spec = SPECS[name]
    lo = spec.lower * layout[name] if spec.relative else spec.lower
    return min(lo, layout[name])  # default bounds are widened to include the layout value


GEOMETRY = ("shaft_a_outer_radius_m", "shaft_a_wall_m", "shaft_b_outer_radius_m", "shaft_b_wall_m",
            "bearing_span_m")


@pytest.mark.parametrize("engine", ENGINES)
def test_bound_constrained_mass_default_bounds(engine, archs, cache):
    tree = _toml(engine)
    layout = _layout_design(tree)
    lower = {v: _default_lower(v, layout) for v in GEOMETRY}
    # the default lower bounds as documented: 30 mm, 4 mm, 100 mm, 6 mm, 0.8 x span
    assert lower["shaft_a_outer_radius_m"] == 0.030 and lower["shaft_a_wall_m"] == 0.004
    assert lower["shaft_b_outer_radius_m"] == 0.100 and lower["shaft_b_wall_m"] == 0.006
    assert lower["bearing_span_m"] == pytest.approx(0.8 * tree["rotor"]["bearing_span_m"], rel=1e-15)
    expected = _hand_mass(tree, lower["shaft_a_outer_radius_m"], lower["shaft_a_wall_m"],
                          lower["shaft_b_outer_radius_m"], lower["shaft_b_wall_m"], lower["bearing_span_m"])

    cons = constraints_from_dict({"objective": {"minimize": "shaft_mass"}})
    result = size(archs[engine], cons, cache=cache, model="reduced")
    assert result.status == "optimal"
    for v in GEOMETRY:
        assert result.design[v] == pytest.approx(lower[v], rel=1e-8), v
    assert result.objective_value == pytest.approx(expected, rel=1e-8)
    # the layout (thesis) design is heavier: the optimum must improve on it
    assert result.objective_value < result.baseline_objective
    # no physical row exists in this set: only the two bore rows, and they are slack
    assert all(not c.physical for c in result.constraints)
    assert not any(c.active for c in result.constraints)


@pytest.mark.parametrize("engine", ENGINES)
def test_bound_constrained_mass_file_bounds(engine, archs, cache):
    """Lower bounds from [design.<var>] replace the defaults (and the optimum follows them)."""
    tree = _toml(engine)
    lower = {"shaft_a_outer_radius_m": 0.036, "shaft_a_wall_m": 0.005, "shaft_b_outer_radius_m": 0.12,
             "shaft_b_wall_m": 0.008, "bearing_span_m": 0.9 * tree["rotor"]["bearing_span_m"]}
    cons = constraints_from_dict({"objective": {"minimize": "shaft_mass"},
                                  "design": {v: {"lower": x} for v, x in lower.items()}})
    result = size(archs[engine], cons, cache=cache, model="reduced")
    assert result.status == "optimal"
    for v in GEOMETRY:
        assert result.design[v] == pytest.approx(lower[v], rel=1e-8), v
    expected = _hand_mass(tree, *(lower[v] for v in GEOMETRY))
    assert result.objective_value == pytest.approx(expected, rel=1e-8)


# ------------------------------------------------------------------------------------- (b)
# Only part A's outer radius free, wall 10 mm fixed. The stress at the front bearing falls
# steeply as the radius grows from 30 mm (I grows ~ r^3) and rises again for large radii
# (the stiffer shaft carries a larger dynamic load); the shaft mass grows with r. The
# allowable lies below sigma(30 mm) and above sigma(40 mm), so the optimum is the root of
# sigma(r) = allowable on [30, 40] mm, where sigma is decreasing.

ALLOWABLE_A = {"NSA-1HPT": 1.2e9, "NSA-2HPT": 1.4e9}
R_LO, R_HI = 0.030, 0.040


def _frozen_except(free):
    return {v: {"frozen": True} for v in DESIGN_VARIABLES if v != free}


def _stress_a(arch, layout, r, case="dynamic"):
    out = evaluate(with_design(arch.parameters, dict(layout, shaft_a_outer_radius_m=r)))
    return math.sqrt(float(out[f"{case}.shaft_a_von_mises_sq_Pa2"]))


@pytest.mark.parametrize("engine", ENGINES)
def test_one_variable_stress_limit(engine, archs, cache):
    arch = archs[engine]
    tree = _toml(engine)
    layout = _layout_design(tree)
    allow = ALLOWABLE_A[engine]
    grid = np.linspace(R_LO, R_HI, 31)
    sig = np.array([_stress_a(arch, layout, r) for r in grid])
    assert np.all(np.diff(sig) < 0), "stress not monotone on the bracket"
    assert sig[0] > allow > sig[-1]
    root = _bisect(lambda r: _stress_a(arch, layout, r) - allow, R_LO, R_HI)

    cons = constraints_from_dict({"objective": {"minimize": "shaft_mass"},
                                  "strength": {"shaft_a_allowable_stress_Pa": allow},
                                  "design": _frozen_except("shaft_a_outer_radius_m")})
    result = size(arch, cons, cache=cache, model="reduced")
    assert result.status == "optimal"
    assert result.design["shaft_a_outer_radius_m"] == pytest.approx(root, rel=1e-6)
    for v in DESIGN_VARIABLES:
        if v != "shaft_a_outer_radius_m":
            assert result.design[v] == layout[v], v
    (row,) = [c for c in result.constraints if c.physical]
    assert row.limit_key == "strength.shaft_a_allowable_stress_Pa"
    assert row.active
    assert row.value == pytest.approx(allow, rel=1e-6)
    # mass at the root, by hand
    span, w_a = layout["bearing_span_m"], layout["shaft_a_wall_m"]
    expected_mass = _hand_mass(tree, root, w_a, layout["shaft_b_outer_radius_m"], layout["shaft_b_wall_m"], span)
    assert result.objective_value == pytest.approx(expected_mass, rel=1e-6)
    # multiplier: d m*/d allowable = (dm/dr) / (d sigma/dr) at the root; dm/dr = 2 rho_A pi w_A span
    dm_dr = 2.0 * tree["shaft"]["a"]["density_kg_per_m3"] * math.pi * w_a * span
    h = 1e-6 * root
    dsig_dr = (_stress_a(arch, layout, root + h) - _stress_a(arch, layout, root - h)) / (2 * h)
    assert row.multiplier == pytest.approx(dm_dr / dsig_dr, rel=1e-4)
    assert row.multiplier < 0  # a larger allowable lets the shaft get lighter


# ------------------------------------------------------------------------------------- (c)
# Only the front bearing stiffness free; minimise the peak dynamic mount load with the
# critical speed above a windmill band: omega_cr / hi - 1 >= sep. Both the critical speed
# and the mount loads grow with k_FB (checked on a grid below), so the optimum is the
# stiffness where omega_cr = hi (1 + sep):
#   NSA-1HPT: 120 x 1.1 = 132 rad/s (omega_cr spans 119-140 rad/s over 2e7-1e9 N/m)
#   NSA-2HPT: 160 x 1.1 = 176 rad/s (omega_cr spans 155-203 rad/s)

BANDS = {"NSA-1HPT": ([90.0, 120.0], 0.10), "NSA-2HPT": ([90.0, 160.0], 0.10)}
K_LO, K_HI = 2e7, 1e9


def _outputs_k(arch, layout, k):
    return evaluate(with_design(arch.parameters, dict(layout, bearing_front_stiffness_N_per_m=k)))


def _peak_mount(out):
    return max(abs(float(out["dynamic.mount_front_N"])), abs(float(out["dynamic.mount_rear_N"])))


@pytest.mark.parametrize("engine", ENGINES)
def test_one_variable_windmill_above(engine, archs, cache):
    arch = archs[engine]
    layout = _layout_design(_toml(engine))
    band, sep = BANDS[engine]
    target = band[1] * (1.0 + sep)
    grid = np.geomspace(K_LO, K_HI, 41)
    outs = [_outputs_k(arch, layout, k) for k in grid]
    wcr = np.array([float(o["critical_speed_rad_s"]) for o in outs])
    peak = np.array([_peak_mount(o) for o in outs])
    assert np.all(np.diff(wcr) > 0) and np.all(np.diff(peak) > 0)
    assert wcr[0] < target < wcr[-1]
    root = _bisect(lambda k: float(_outputs_k(arch, layout, k)["critical_speed_rad_s"]) - target,
                   K_LO, K_HI, log=True)

    cons = constraints_from_dict({
        "objective": {"minimize": "peak_mount_load"},
        "critical_speed": {"windmill_band_rad_s": band, "windmill_separation": sep, "windmill_side": "above"},
        "design": _frozen_except("bearing_front_stiffness_N_per_m")})
    result = size(arch, cons, cache=cache, model="reduced")
    assert result.status == "optimal"
    assert result.windmill_side == "above"
    assert result.design["bearing_front_stiffness_N_per_m"] == pytest.approx(root, rel=1e-6)
    for v in DESIGN_VARIABLES:
        if v != "bearing_front_stiffness_N_per_m":
            assert result.design[v] == layout[v], v
    (row,) = [c for c in result.constraints if c.physical]
    assert row.limit_key == "critical_speed.windmill_separation"
    assert row.active
    assert row.value == pytest.approx(sep, rel=1e-6)
    assert result.metrics.critical_speed_rad_s == pytest.approx(target, rel=1e-7)
    at_root = _outputs_k(arch, layout, root)
    assert result.objective_value == pytest.approx(_peak_mount(at_root), rel=1e-6)
    # multiplier: d peak*/d sep = (d peak/dk) / (d (omega_cr/hi)/dk) at the root
    h = 1e-5 * root
    up, down = _outputs_k(arch, layout, root + h), _outputs_k(arch, layout, root - h)
    dpeak = (_peak_mount(up) - _peak_mount(down)) / (2 * h)
    dsep = (float(up["critical_speed_rad_s"]) - float(down["critical_speed_rad_s"])) / band[1] / (2 * h)
    assert row.multiplier == pytest.approx(dpeak / dsep, rel=1e-4)
    assert row.multiplier > 0  # more separation costs mount load
