"""How the text report writes a limit an infeasible sizing needs moved (the fresh-user run read
"1.200 -> 1.200 (-0.02 %)" and "0.150 -> -0.411" without comment)."""

from __future__ import annotations

from sizer.reports.text_common import limit_move_text
from sizer.sizing.result import REQUIRED_LIMIT_MARGIN, limit_move


def test_a_move_below_the_printed_digits_gets_the_digits_to_show_it():
    # exclusion band edge 1.2 x redline, met by a mode at 1.19976 x: required 1.19976 (1 - 1e-5)
    move = limit_move("exclusion_band_1_above (forward 2)", "critical_speed.exclusion_bands_fraction_of_redline",
                      "-", "upper", 1.2, 1.19976)
    text = limit_move_text(move)
    required = 1.19976 + REQUIRED_LIMIT_MARGIN * 1.2
    assert f"1.2 -> {required:.6g} -" in text, text
    assert "(-0.02 %)" in text


def test_a_lower_limit_that_would_have_to_be_negative_says_no_value_is_enough():
    # windmill separation >= 0.15 with the critical 41.1 % inside the band: separation -0.411
    move = limit_move("windmill_separation_above (forward 1)", "critical_speed.windmill_separation", "-", "lower",
                      0.15, -0.411)
    text = limit_move_text(move)
    assert "0.150 -> -0.411 -" in text and "below zero: no value of this limit is enough" in text, text


def test_an_ordinary_move_reads_as_before():
    move = limit_move("bearing_front_N (dynamic)", "limits.bearing_front_N", "N", "upper", 600e3, 650e3)
    text = limit_move_text(move)
    # 650 kN (1 + 1e-5) = 650.0065 kN, which in binary floating point lies just below the half
    assert text.startswith("limits.bearing_front_N 600.000 -> 650.006 kN (+8.33 %)"), text
    assert "below zero" not in text
