"""API 617 (8th ed., 4.8.2.10) / API RP 684 separation margins, both sides, with their caps.

Hand calculations: SM = 17 (1 - 1 / (AF - 1.5)) % below the operating range, or 16 %, whichever
is less; SM = 10 + 17 (1 - 1 / (AF - 1.5)) % above it, or 26 %, whichever is less; none for an
amplification factor below 2.5.
  AF = 2.4: none on either side
  AF = 3:   1 / 1.5 = 0.6667: below 17 x 0.3333 = 5.667 %, above 15.667 %
  AF = 10:  1 / 8.5 = 0.11765: below 17 x 0.88235 = 15.000 %, above 25.000 %
  AF = 100: 1 / 98.5 = 0.010152: formula 16.827 % / 26.827 %: capped at 16 % / 26 %
"""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from sizer.analysis.fe import analyze_fe, peak_amplification
from sizer.constraints import constraints_from_dict
from sizer.model.fe import modes
from sizer.model.fe import response as fe_response
from sizer.model.fe.rotor import assemble
from sizer.quantities import point_values
from sizer.sizing.fe_rows import Branch, damping_rows

HAND = {2.4: (0.0, 0.0), 3.0: (0.056667, 0.156667), 10.0: (0.150000, 0.250000), 100.0: (0.16, 0.26)}


@pytest.mark.parametrize("af", sorted(HAND))
def test_required_margin_by_hand(af):
    below, above = HAND[af]
    assert modes.api684_required_margin(af, "below") == pytest.approx(below, abs=5e-7)
    assert modes.api684_required_margin(af, "above") == pytest.approx(above, abs=5e-7)


def test_caps_exemption_and_undamped():
    # the caps bind from AF = 18.5 (17 (1 - 1/17) = 16)
    assert modes.api684_margin_formula(18.5, "below") == pytest.approx(0.16, rel=1e-12)
    assert modes.api684_required_margin(18.4, "below") < 0.16 == modes.api684_required_margin(18.6, "below")
    assert modes.api684_required_margin(None, "below") == 0.16 and modes.api684_required_margin(None, "above") == 0.26
    assert modes.api684_required_margin(2.5, "below") == pytest.approx(0.0, abs=1e-15)
    assert modes.api684_required_margin(2.5, "above") == pytest.approx(0.10, rel=1e-12)
    assert modes.api684_required_margin(2.4999, "above") == 0.0
    with pytest.raises(ValueError):
        modes.api684_required_margin(3.0, "inside")
    # actual margins as fractions of the range's edge on the critical's side, negative inside it
    assert modes.api684_actual_margin(80.0, 90.0, 150.0, "below") == pytest.approx(10.0 / 90.0, rel=1e-12)
    assert modes.api684_actual_margin(180.0, 90.0, 150.0, "above") == pytest.approx(0.2, rel=1e-12)
    assert modes.api684_actual_margin(140.0, 90.0, 150.0, "above") == pytest.approx(-10.0 / 150.0, rel=1e-12)


def _api_row(branch_api):
    cons = constraints_from_dict({"objective": {"minimize": "shaft_mass"},
                                  "critical_speed": {"max_fraction_of_redline": 0.45, "windmill_band_rad_s": [90, 150],
                                                     "windmill_separation": 0.15, "windmill_side": "above",
                                                     "api684_margin": True}})
    rows = damping_rows(cons, Branch(0, (), None, branch_api))
    return next(r for r in rows if r.name.startswith("api684_excess"))


@pytest.mark.parametrize("zeta,speed", [(0.01, 200.0), (0.05, 185.0), (0.1, 160.0), (0.25, 150.0)])
def test_sizing_row_is_the_standard(zeta, speed):
    """The row's value is the separation minus the standard's margin at AF = 1 / (2 zeta); its residual
    (<= 0 to hold) in the formula branch and the cap branch: the standard holds exactly when one of the
    two does, apart from AF < 2.5 (zeta > 0.2), where the formula branch still asks 10 %."""
    omega = speed / np.sqrt(1 - zeta**2)
    ctx = SimpleNamespace(damped_mode=(-zeta * omega, speed), params={"windmill_high_rad_s": 150.0}, forward=[0.3],
                          omega=448.9336)
    sep = speed / 150.0 - 1.0
    af = 1.0 / (2.0 * zeta)
    required = modes.api684_required_margin(af, "above")
    formula, cap = _api_row("formula"), _api_row("cap")
    assert formula.value(ctx) == pytest.approx(sep - required, rel=1e-12, abs=1e-15)
    assert cap.value(ctx) == pytest.approx(sep - required, rel=1e-12, abs=1e-15)
    holds_formula = formula.residuals(ctx)[0] <= 0
    holds_cap = cap.residuals(ctx)[0] <= 0
    assert holds_cap == (sep >= 0.26)
    assert holds_formula == (sep >= modes.api684_margin_formula(af, "above"))
    if af >= 2.5:
        assert (holds_formula or holds_cap) == (sep >= required)


def test_analysis_judges_criticals_in_the_band_and_crossed(nsa_architectures):
    """NSA-2HPT with 5e4 N s/m at both bearings: forward 1 (about 176 rad/s) is crossed in the run-down
    from redline to 120 rad/s; NSA-1HPT's forward 1 (126 rad/s) lies inside the 90-150 rad/s band,
    undamped, and its margin is negative against the 26 % cap."""
    arch = nsa_architectures["NSA-2HPT"]
    rotor = replace(arch.rotor, bearings=tuple(replace(b, damping_Ns_per_m=5e4) for b in arch.rotor.bearings))
    r = analyze_fe(arch, rotor=rotor, windmill_band_rad_s=(90.0, 150.0), windmill_speed_rad_s=120.0)
    (c,) = r.crossed_criticals
    assert (c.index, c.where, c.side) == (1, "crossed", "above")
    # the peak and half-power speeds by a dense scan (independent of the search): AF = N_c / (N_2 - N_1),
    # the half-power speeds interpolated linearly between scan points 2.5e-4 rad/s apart
    mats = assemble(rotor)
    w = np.linspace(c.peak_speed_rad_s - 5.0, c.peak_speed_rad_s + 5.0, 40001)
    orbit = fe_response.response_amplitudes(rotor, mats, w, values=point_values())["fan_orbit_m"]
    af, n_c, _, _ = modes.half_power_amplification(w, orbit)
    assert c.peak_speed_rad_s == pytest.approx(n_c, abs=w[1] - w[0])
    assert c.amplification_factor == pytest.approx(af, rel=1e-5)
    assert c.required_margin == pytest.approx(modes.api684_required_margin(c.amplification_factor, "above"), rel=1e-12)
    assert c.actual_margin == pytest.approx(c.peak_speed_rad_s / 150.0 - 1.0, rel=1e-12)
    assert peak_amplification(rotor, mats, c.speed_rad_s) == pytest.approx((c.amplification_factor, c.peak_speed_rad_s))
    inside = analyze_fe(nsa_architectures["NSA-1HPT"], windmill_band_rad_s=(90.0, 150.0), windmill_speed_rad_s=120.0)
    (c,) = inside.crossed_criticals
    assert "in band" in c.where and c.amplification_factor is None and c.required_margin == 0.26
    assert c.actual_margin == pytest.approx((c.peak_speed_rad_s - 150.0) / 150.0, rel=1e-12) and c.actual_margin < 0
    assert c.meets_api684 is False
