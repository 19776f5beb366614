"""The windmill band's maxima of the forward/backward form include every synchronous root in the band
(architectures/coupled/nsa_2hpt_anisotropic_mounts.toml at its optimum under constraints/baseline.toml).

At that optimum a nearly backward root (forward share 0.001, 114.35 rad/s) lies inside the windmill band
[90, 150] rad/s: lightly damped, its narrow peak stands between the NLP's 5 grid speeds. References:

* the real-coordinate model of the same design (:func:`sizer.model.fe.structure.coupled_system` on the
  layout's structure with the sized mounts, as :func:`sizer.analysis.coupled_verify.real_model_check`
  builds it; an independent code path, four real DOFs a node): its unbalance response scanned over
  114.0-114.8 rad/s and each peak refined by a bounded scalar search to 1e-9 rad/s; the band maxima of
  the rear bearing's force, the fan's orbit relative to the casing and the rear mount's spring force
  (plus the static load) agree with the reported windmill rows to 1e-6;
* the NLP grid's value is what the rows reported before the fix: 2.2 % and 0.5 % under those maxima.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis.coupled_verify import _real_values, structure_of_design
from sizer.analysis.fe_extras import band_roots, damped_criticals
from sizer.constraints import constraints_from_dict
from sizer.inputs.structure import coefficients_for
from sizer.model.fe import casing_fb
from sizer.model.fe import response as fe_response
from sizer.model.fe.real import complex_modes
from sizer.model.fe.structure import coupled_system
from sizer.sizing import fe_problem, fe_verify

ANISOTROPIC = "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml"
#: the optimum of `sizer size architectures/coupled/nsa_2hpt_anisotropic_mounts.toml -c
#: constraints/baseline.toml` (commit fe420c6; objective 28,795.8 N): its free design values
OPTIMUM = {
    "shaft_a_outer_radius_m": 0.07374562204016556, "shaft_a_wall_m": 0.004,
    "shaft_b_outer_radius_m": 0.1578800113007446, "shaft_b_wall_m": 0.03999999951461944,
    "bearing_rear_stiffness_N_per_m": 999998473.7029407, "bearing_front_stiffness_N_per_m": 108066393.23370661,
    "bearing_span_m": 2.172, "bearing_rear_damping_Ns_per_m": 499996.8827359525,
    "bearing_front_damping_Ns_per_m": 162697.35838227603,
    "mount_front_stiffness_x_N_per_m": 4509999.048951867, "mount_front_stiffness_y_N_per_m": 9019999.36623814,
    "mount_rear_stiffness_x_N_per_m": 1300361.811110606, "mount_rear_stiffness_y_N_per_m": 1820000.0,
}
WINDMILL = {"fan_orbit_m": 80e-3, "bearing_front_N": 450e3, "bearing_rear_N": 130e3, "mount_front_N": 450e3,
            "mount_rear_N": 150e3}


def _real_peak(quantity):
    """The real model's maximum of ``quantity`` (speed -> value) near the root: a scan, then a bounded search."""
    # SciPy on call: a bounded scalar search for the refinement
    from scipy.optimize import minimize_scalar

    speeds = np.linspace(114.0, 114.8, 81)
    values = [quantity(w) for w in speeds]
    k = int(np.argmax(values))
    found = minimize_scalar(lambda w: -quantity(w),
                            bounds=(speeds[k - 1], speeds[k + 1]), method="bounded", options={"xatol": 1e-9})
    return -found.fun, found.x


def test_the_reported_windmill_rows_are_the_band_maxima_at_the_in_band_root(repo_root):
    arch = load_architecture(repo_root / ANISOTROPIC).on_structure()
    tree = {"objective": {"minimize": "peak_mount_load"},
            "critical_speed": {"windmill_band_rad_s": [90.0, 150.0], "windmill_side": "either"},
            "limits": {"windmill": WINDMILL}}
    cons = constraints_from_dict(tree, source="check.toml", default_name="check")
    params = fe_problem.solve_parameters(arch, cons, None)
    nlp = fe_problem.FESizingNLP(arch, cons, fe_problem.Branch(None, (), None), True)
    design = dict(arch.design("fe"), **OPTIMUM)
    state = fe_problem.evaluate_design(arch, nlp.variables, design, params, spec=nlp.eval_spec)
    # the in-band root: nearly backward, so no tracked forward critical; a candidate speed all the same
    (root,) = band_roots(state.mats, (90.0, 150.0))
    assert root == pytest.approx(114.35, abs=0.01)
    (c,) = [c for c in casing_fb.critical_speeds(state.mats, 150.0) if c.speed_rad_s > 90.0]
    assert c.whirl == "backward"
    rows = {r.name: r for r in fe_verify.constraint_results(nlp, state, params)}
    grid = {r.name: float(r.value(state.ctx)) for r in nlp.rows if r.load_case == "windmill"}

    rotor = state.rotor
    structure = structure_of_design(arch, rotor)
    rigid = replace(rotor, casing=None)
    system = coupled_system(rigid, structure.build(rigid, coefficients_for(rigid, arch.bearing_coefficients or {})))
    static = abs(float(fe_response.static_mount_loads(rotor)["rear"]))

    def real(key):
        return lambda w: _real_values(system, structure, rotor, w)[key]

    bearing, at_b = _real_peak(real("bearing_rear_N"))
    orbit, at_o = _real_peak(real("fan_orbit_m"))
    mount, at_m = _real_peak(real("mount_rear_N"))
    assert rows["bearing_rear_N (windmill)"].value == pytest.approx(bearing, rel=1e-6)
    assert rows["fan_orbit_m (windmill)"].value == pytest.approx(orbit, rel=1e-6)
    assert bearing == pytest.approx(77503.5, rel=1e-5) and orbit == pytest.approx(0.0680398, rel=1e-5)
    assert at_b == pytest.approx(114.370, abs=2e-3) and at_o == pytest.approx(114.370, abs=2e-3)
    # the NLP grid's value, which the rows reported before: under the band maxima
    assert grid["bearing_rear_N (windmill)"] < 0.996 * bearing and grid["fan_orbit_m (windmill)"] < 0.98 * orbit
    # the rear mount's (|static| plus the spring force's major): 44.1 kN on the grid, 56.1 kN at the root
    assert grid["mount_rear_N (windmill)"] == pytest.approx(44130.1, rel=1e-4)
    assert rows["mount_rear_N (windmill)"].value == pytest.approx(static + mount, rel=1e-6)
    assert rows["mount_rear_N (windmill)"].value == pytest.approx(56057.9, rel=1e-4)
    assert at_m == pytest.approx(114.467, abs=2e-3)
    # the root's damped critical (continued as a root of the doubled pencil): the real model's damped
    # eigenvalue at that spin, 114.372 rad/s with zeta 0.00405 (before the fix: forward 5's 187.03, 0.0100)
    (d,) = damped_criticals(state.mats, [c])
    modes = complex_modes(system, d.speed_rad_s, 300.0)
    ref = min(modes, key=lambda m: abs(m.eigenvalue - 1j * c.speed_rad_s))
    assert ref.frequency_rad_s == pytest.approx(d.speed_rad_s, rel=1e-6)
    assert ref.damping_ratio == pytest.approx(d.damping_ratio, rel=1e-6)
    assert d.speed_rad_s == pytest.approx(114.3719, rel=1e-6) and d.damping_ratio == pytest.approx(4.0506e-3, rel=1e-4)
    assert rows["mount_rear_N (windmill)"].margin_percent == pytest.approx(100 * (1 - 56057.9 / 150e3), rel=1e-4)


def test_the_trades_why_names_the_in_band_root(repo_root):
    """``sizer trade``'s rigid-vs-coupled explanation (analysis.coupled_check.rigid_and_coupled) at the
    same optimum: beside the engine mode nearest the band, the root inside the band where the band's
    loads peak, at the undamped root's speed of the forward/backward pencil (114.35 rad/s, the test
    above's reference to 1e-3 rad/s: the windmill maxima sit within 0.2 rad/s of it)."""
    from types import SimpleNamespace

    from sizer.analysis.coupled_check import rigid_and_coupled

    arch = load_architecture(repo_root / ANISOTROPIC).on_structure()
    result = SimpleNamespace(architecture=arch.name, constraint_set="baseline", status="optimal", optimal=True,
                             objective_name="peak_mount_load", objective_unit="N", objective_value=28795.8,
                             design=OPTIMUM, constraints=[])
    why = {w["case"]: w for w in rigid_and_coupled(arch, result, result)["why"]}
    assert why["windmill root"]["mode_rad_s"] == pytest.approx(114.35, abs=1e-2)
    assert f"{why['windmill root']['mode_rad_s']:.1f} rad/s" in why["windmill root"]["text"]
    assert why["windmill"]["mode_rad_s"] < 90.0          # the engine mode below the band, as before
