"""The worked example of docs/architecture.md: a new limit on a new quantity, in at most three files.

A toy quantity, a segment's outer radius over its wall thickness R/t, is declared once in a
temporary registry (file 1: here, where a real one goes into ``sizer/quantities.py``), limited in a
constraint file (file 2) and sized with on the FE model. Nothing else is edited: the constraint-file
schema, the NLP's residual, the numpy check, the report label and the reduced model's note come from
the declaration.

Hand calculation (NSA-1HPT, architectures/nsa_1hpt.toml, minimum shaft mass, R_A/t_A <= 6 the only
limit). The shaft mass rho pi L (R^2 - (R - t)^2) falls with R, t and L; at fixed R/t = U it is
rho pi L R^2 (2/U - 1/U^2), still falling with R. So every radius and wall sits at its lower bound
(part A 30 mm, part B 100 mm and 6 mm: sizer/design.py NSA_BOUNDS) and the span at 0.8 x 1.63 m
= 1.304 m, except part A's wall, which the limit holds at t_A = R_A / 6 = 5 mm (the bound is 4 mm,
R/t = 7.5 there). The multiplier, d mass / d U at U = 6, with part A steel (8000 kg/m^3):

    rho pi L R^2 (-2/U^2 + 2/U^3) = 8000 pi 1.304 0.03^2 (-2/36 + 2/216) = -1.36555 kg per unit of R/t

A second toy, a quantity at a speed point: the fan blade tip's axial movement R_tip |phi| from the
fan's tilt phi (R_tip = 0.9 m), limited in [limits.windmill] and [transient.limits]. Its declaration
alone gives its maximum over the windmill band (the analysis's band search), its peak in the
blade-off simulation and both rows of a sizing, checked here against hand evaluations: the band's
maximum against the largest of R_tip |phi(w)| on a grid of 30001 speeds solved directly, the peak
against the largest value of the simulated history.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sizer.analysis.fe import analyze_fe
from sizer.architecture import load_architecture
from sizer.constraints import load_constraints
from sizer.errors import InputError
from sizer.model.fe import response as fe_response
from sizer.model.fe.rotor import assemble
from sizer.quantities import REGISTRY, Quantity, active, using
from sizer.reports.labels import label
from sizer.sizing import size
from sizer.sizing.fe_transient import TRANSIENT_TOLERANCE
from sizer.sizing.rows import build_rows
from sizer.transient.event import event_from_constraints
from sizer.transient.simulation import simulate, with_damping
from sizer.uncertainty.evaluate import BatchEvaluator, design_architecture
from sizer.uncertainty.sampling import monte_carlo
from sizer.uncertainty.spec import bind, uncertainty_from_dict

LIMIT = 6.0
R_A, L_A, RHO_A = 0.030, 0.8 * 1.63, 8000.0
MULTIPLIER = RHO_A * math.pi * L_A * R_A**2 * (-2 / LIMIT**2 + 2 / LIMIT**3)


def _radius_to_wall(ctx, segment):
    s = ctx.rotor.segment(segment)
    return s.outer_radius_m / (s.outer_radius_m - s.inner_radius_m)


#: the declaration: key grammar, unit, kind, label, JSON name, documentation and the expression
RADIUS_TO_WALL = Quantity("{segment}_radius_to_wall", "-", "total", "{} outer radius / wall",
                          "geometry.{}.radius_to_wall", "segment {}: outer radius / wall thickness (a toy limit)",
                          design=_radius_to_wall, tables=("limits",))

CONSTRAINTS = f"""
[objective]
minimize = "shaft_mass"

[limits]
shaft_a_radius_to_wall = {LIMIT}
"""


@pytest.fixture(scope="module")
def sized(repo_root, tmp_path_factory):
    path = tmp_path_factory.mktemp("registry") / "toy.toml"
    path.write_text(CONSTRAINTS)
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    with using(REGISTRY.extended(RADIUS_TO_WALL)):
        cons = load_constraints(path)
        result = size(arch, cons, starts=2, transient=False, analysis=False)
        labelled = label("shaft_a_radius_to_wall")
    return path, arch, result, labelled


def test_the_limit_is_active_at_the_hand_checked_wall(sized):
    _, _, result, _ = sized
    assert result.status == "optimal"
    d = result.design
    assert d["shaft_a_outer_radius_m"] == pytest.approx(R_A, rel=1e-6)
    assert d["shaft_a_wall_m"] == pytest.approx(R_A / LIMIT, rel=1e-6)        # 5 mm, above its 4 mm bound
    assert d["bearing_span_m"] == pytest.approx(L_A, rel=1e-6)
    row = next(c for c in result.constraints if c.limit_key == "limits.shaft_a_radius_to_wall")
    assert row.name == "shaft_a_radius_to_wall" and row.unit == "-" and row.kind == "upper"
    assert row.active and row.value == pytest.approx(LIMIT, rel=1e-6)
    assert row.description == "segment shaft_a: outer radius / wall thickness (a toy limit)"
    assert MULTIPLIER == pytest.approx(-1.36555, abs=1e-5)
    assert row.multiplier == pytest.approx(MULTIPLIER, rel=1e-3)


def test_the_label_and_the_reduced_model_come_from_the_declaration(sized):
    path, _, result, labelled = sized
    assert labelled == "shaft_a outer radius / wall"
    with using(REGISTRY.extended(RADIUS_TO_WALL)):
        rows = build_rows(load_constraints(path), "reduced")
    assert [r.name for r in rows] == ["shaft_a_inner_radius_m", "shaft_b_inner_radius_m"]      # not in the thesis model


def test_the_temporary_registry_leaves_nothing_behind(sized):
    path, arch, _, _ = sized
    assert active() is REGISTRY
    assert REGISTRY.find("shaft_a_radius_to_wall") == (None, None)
    with pytest.raises(InputError, match="limits.shaft_a_radius_to_wall.*unknown key"):
        load_constraints(path)


def test_a_segment_the_layout_does_not_have_is_named(tmp_path, repo_root):
    path = tmp_path / "toy.toml"
    path.write_text(CONSTRAINTS.replace("shaft_a_radius", "shaft_c_radius"))
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    with using(REGISTRY.extended(RADIUS_TO_WALL)):
        cons = load_constraints(path)
        with pytest.raises(InputError, match="limits.shaft_c_radius_to_wall.*no segment 'shaft_c'"):
            size(arch, cons, starts=1, transient=False, analysis=False)


# ---------------------------------------------------------------- a quantity at a speed point
R_TIP = 0.9         # m: the toy fan's blade-tip radius


def _tip_axial(outputs, subject):
    tilt_re, tilt_im = outputs["tilt"]
    return R_TIP * tilt_re, R_TIP * tilt_im


#: the declaration: an amplitude (re, im) at one speed point, limited in the band and in the event
TIP_AXIAL = Quantity("fan_tip_axial_m", "m", "amplitude", "fan tip axial |R phi|", "response.tip_axial_m",
                     "fan blade tip's axial movement R_tip |phi| from the fan's tilt (a toy limit)",
                     point=_tip_axial, tables=("limits.windmill", "transient.limits"))

POINT_CONSTRAINTS = """
[objective]
minimize = "shaft_mass"

[critical_speed]
windmill_band_rad_s = [90.0, 150.0]
windmill_separation = 0.15
windmill_side = "either"

[limits.windmill]
fan_tip_axial_m = 0.15

[transient.limits]
fan_tip_axial_m = 0.5
"""


def _hand_band_maximum(rotor, band, points=30001, chunk=1000):
    """max over a grid of ``points`` speeds of R_tip |phi(w)|, phi the fan's rotation of a direct
    solve D(w) q = F at each speed (no registry, no band search): (value, speed)."""
    mats = assemble(rotor)
    w = np.linspace(band[0], band[1], points)
    tip = np.concatenate([R_TIP * np.abs(fe_response.solve_responses(rotor, mats, w[i:i + chunk])[mats.fan_dof + 1])
                          for i in range(0, points, chunk)])
    k = int(np.argmax(tip))
    return float(tip[k]), float(w[k])


@pytest.fixture(scope="module")
def point_constraints(tmp_path_factory):
    path = tmp_path_factory.mktemp("registry_point") / "toy_point.toml"
    path.write_text(POINT_CONSTRAINTS)
    return path


def test_a_point_quantity_gets_its_windmill_band_maximum(repo_root):
    """NSA-1HPT with 3e5 N s/m at both bearings: its first forward critical (about 126 rad/s,
    zeta about 0.009) peaks inside the 90-150 rad/s band, between the search's 61 grid speeds. The
    30001-point grid steps 2e-3 rad/s, so its largest value lies within 1e-3 rad/s of the peak and
    below it by at most (1e-3 / (zeta w))^2 / 2 ~ 4e-7 relative: the search's refined maximum must
    be at least the grid's (to rounding, 1e-12) and above it by less than 1e-6."""
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    rotor = with_damping(arch.rotor, 3e5)
    with using(REGISTRY.extended(TIP_AXIAL)):
        loads = analyze_fe(arch, rotor=rotor, windmill_band_rad_s=(90.0, 150.0)).windmill
    value, speed = loads.maxima["fan_tip_axial_m"]
    hand, at = _hand_band_maximum(rotor, (90.0, 150.0))
    assert 100.0 < at < 150.0 and loads.refined > 0           # an interior peak, found by the refinement
    assert hand * (1 - 1e-12) <= value <= hand * (1 + 1e-6)
    assert speed == pytest.approx(at, abs=2e-3)
    # the registered tilt's maximum is the same peak, 1 / R_tip of it (the expressions differ by R_tip)
    assert loads.maxima["fan_tilt_rad"][0] == pytest.approx(value / R_TIP, rel=1e-9)
    assert list(loads.maxima)[:3] == ["fan_orbit_m", "fan_tilt_rad", "fan_tip_axial_m"]
    assert "fan_tip_axial_m" not in analyze_fe(arch, rotor=rotor, windmill_band_rad_s=(90.0, 150.0)).windmill.maxima


def test_a_point_quantity_gets_its_transient_peak(repo_root, point_constraints):
    """The blade-off event of the set on NSA-2HPT: the toy's history is recorded, its peak is the
    largest value of that history (at that sample's time and speed), and its steady value at redline
    is R_tip |phi| of a direct solve (1e-12 relative)."""
    arch = load_architecture(repo_root / "architectures" / "nsa_2hpt.toml")
    with using(REGISTRY.extended(TIP_AXIAL)):
        cons = load_constraints(point_constraints)
        sim = simulate(arch, event=event_from_constraints(arch, cons), check_convergence=False)
    history = sim.history["fan_tip_axial_m"]
    assert history.shape == sim.history["t_s"].shape and np.all(history >= 0.0)
    k = int(np.argmax(history))
    assert sim.peaks["fan_tip_axial_m"] == {"value": float(history[k]), "time_s": float(sim.history["t_s"][k]),
                                            "speed_rad_s": float(sim.history["speed_rad_s"][k])}
    rotor, redline = arch.rotor, float(arch.rotor.operating_speed_rad_s)
    mats = assemble(rotor)
    q = fe_response.solve_response(rotor, mats, redline)
    assert sim.steady_redline["fan_tip_axial_m"] == pytest.approx(R_TIP * abs(q[mats.fan_dof + 1]), rel=1e-12)
    assert sim.peaks["fan_tip_axial_m"]["value"] > sim.steady_redline["fan_tip_axial_m"]     # the release overshoot
    # the shipped keys keep their order, the toy joining the quantities of no subject
    assert list(sim.history)[:6] == ["t_s", "speed_rad_s", "fan_orbit_m", "fan_x_m", "fan_y_m", "fan_tip_axial_m"]
    assert sim.event.limits == {"fan_tip_axial_m": 0.5}


def test_a_sizing_carries_both_rows_of_a_point_quantity(repo_root, point_constraints):
    """Minimum shaft mass of NSA-2HPT with the toy limited in the band and in the event: the sizing's
    windmill row is checked against the band search at the optimum, its transient row against the
    optimum's own simulation: the row holds the surrogate beta max S_i, its factor beta from the last
    simulation of the sizing's sequence, which stops when beta moves by less than TRANSIENT_TOLERANCE
    (5e-3), so the row and the final simulation's peak agree to that tolerance."""
    arch = load_architecture(repo_root / "architectures" / "nsa_2hpt.toml")
    with using(REGISTRY.extended(TIP_AXIAL)):
        cons = load_constraints(point_constraints)
        result = size(arch, cons, starts=1, analysis=False)
    assert result.status == "optimal"
    rows = {c.limit_key: c for c in result.constraints}
    windmill, transient = rows["limits.windmill.fan_tip_axial_m"], rows["transient.limits.fan_tip_axial_m"]
    assert windmill.name == "fan_tip_axial_m (windmill)" and windmill.unit == "m"
    check = next(w for w in result.verification["windmill_check"] if w["row"] == windmill.name)
    assert check["grid_max"] == pytest.approx(windmill.value, rel=1e-12)
    assert windmill.value <= check["fine_max"] * (1 + 1e-12) and check["fine_max"] <= 0.15
    limit = next(x for x in result.transient["limits"] if x["key"] == "transient.limits.fan_tip_axial_m")
    assert limit["holds"] and transient.value == pytest.approx(limit["peak"], rel=TRANSIENT_TOLERANCE)


def test_the_batched_band_maximum_is_the_analysis(repo_root, point_constraints):
    """The Monte-Carlo path's band search (a batch of 3 samples with no spread, the analysis's 61
    band speeds) reports the toy's maximum as the analysis does, to 1e-10."""
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    design = {"bearing_front_damping_Ns_per_m": 3e5, "bearing_rear_damping_Ns_per_m": 3e5}
    zero = {"distribution": "normal", "relative": True, "mean": 1.0, "std": 0.0}
    spec = uncertainty_from_dict({"name": "zero", "inputs": {"fan.hub_mass_kg": zero}})
    with using(REGISTRY.extended(TIP_AXIAL)):
        cons = load_constraints(point_constraints)
        arch_d = design_architecture(arch, design)
        bound = bind(spec, arch_d, cons, layout=arch)
        batch = BatchEvaluator(arch_d, cons, bound, windmill_speeds=61)(monte_carlo(bound, 3, seed=1).values)
        analysis = analyze_fe(arch, rotor=with_damping(arch.rotor, 3e5), windmill_band_rad_s=(90.0, 150.0))
    value, _ = analysis.windmill.maxima["fan_tip_axial_m"]
    assert batch.quantities["windmill.fan_tip_axial_m.value"] == pytest.approx(np.full(3, value), rel=1e-10)
