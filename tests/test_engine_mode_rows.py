"""The critical-speed rows of a branch whose band edge lies among the engine modes, on supports per
direction (the engine modes tracked in any order, ``critical_rows(..., engine_any_order=True)``).

Reference: the rows' definition (sizer/sizing/fe_rows.py): a windmill branch with k modes below the band
keeps k engine modes below it and the other engine modes above it, whatever order the NLP tracks them
in. Hand-computed numbers: redline 448.9336 rad/s, band [90, 150] rad/s, separation 0.15; tracked
fractions of redline (0.10, 0.12, 0.40, 0.20, 0.60), four engine modes, so slots 3 and 4 are the two
engine modes that must lie above: 0.40 x 448.9336 / 150 - 1 = 0.19716 (meets 0.15) and
0.20 x 448.9336 / 150 - 1 = -0.40142 (inside the band's low side: misses).
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from sizer.constraints import constraints_from_dict
from sizer.sizing.fe_rows import Branch, critical_rows

REDLINE = 448.9336
FORWARD = [0.10, 0.12, 0.40, 0.20, 0.60]


def _rows(any_order):
    cons = constraints_from_dict({"objective": {"minimize": "shaft_mass"},
                                  "critical_speed": {"windmill_band_rad_s": [90.0, 150.0], "windmill_side": "either",
                                                     "windmill_separation": 0.15,
                                                     "exclusion_bands_fraction_of_redline": [[0.3, 0.35]]}},
                                 source="check.toml", default_name="check")
    branch = Branch(windmill=2, bands=(2,), intact=None, engine=4)
    ctx = SimpleNamespace(forward=FORWARD, omega=REDLINE,
                          params={"windmill_low_rad_s": 90.0, "windmill_high_rad_s": 150.0,
                                  "windmill_separation": 0.15, "band_0_low": 0.3, "band_0_high": 0.35})
    return {r.name: r for r in critical_rows(cons, branch, engine_any_order=any_order)}, ctx


def test_an_above_row_among_the_engine_modes_holds_every_engine_mode_after_it():
    rows, ctx = _rows(True)
    above = rows["windmill_separation_above (forward 3)"]
    assert [float(v) for v in above.residuals(ctx)] == pytest.approx(
        [0.15 - (0.40 * REDLINE / 150 - 1), 0.15 - (0.20 * REDLINE / 150 - 1)], rel=1e-12)
    assert above.value(ctx) == pytest.approx(0.20 * REDLINE / 150 - 1, rel=1e-12)      # -0.40142: missed
    assert above.value(ctx) == pytest.approx(-0.40142, abs=1e-5)
    band = rows["exclusion_band_1_above (forward 3)"]
    assert [float(v) for v in band.residuals(ctx)] == pytest.approx([1 - 0.40 / 0.35, 1 - 0.20 / 0.35], rel=1e-12)
    assert band.value(ctx) == pytest.approx(0.20, rel=1e-12)
    # the below rows as before: both engine slots below
    below = rows["windmill_separation_below (forward 2)"]
    assert len(below.residuals(ctx)) == 2


def test_in_order_the_rows_read_their_own_mode():
    rows, ctx = _rows(False)
    above = rows["windmill_separation_above (forward 3)"]
    assert [float(v) for v in above.residuals(ctx)] == pytest.approx([0.15 - (0.40 * REDLINE / 150 - 1)], rel=1e-12)
    assert above.value(ctx) == pytest.approx(0.19716, abs=1e-5)
