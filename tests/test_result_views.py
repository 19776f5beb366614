"""What the reports read from a result, owned by the result: a transient's decimated history,
an uncertainty study's key quantities and its inputs ranked by sensitivity. Worked out by hand
on small made-up results."""

from __future__ import annotations

import math

import numpy as np

from sizer.transient.event import SpeedProfile, TransientEvent
from sizer.transient.result import TransientResult
from sizer.uncertainty.study import UncertaintyResult


def _transient(history):
    event = TransientEvent(SpeedProfile("constant", 400.0, 400.0), duration_s=1.0)
    return TransientResult(architecture="toy", event=event, history=history, peaks={}, crossing_peaks=[],
                           steady_redline={}, fuse_break_time_s=None, fuse_state="broken from the start", modes=2,
                           cutoff_rad_s=8000.0, wall_time_s=0.0, rtol=0.0, critical_speeds_rad_s=[])


def test_decimated_keeps_the_ends_and_each_bins_largest_orbit():
    t = np.arange(100) / 100.0
    orbit = np.full(100, 1e-4)
    orbit[37] = 5e-3                      # the envelope's peak, inside the bin of samples 30-39
    r = _transient({"t_s": t, "fan_orbit_m": orbit, "speed_rad_s": np.full(100, 400.0)})
    h = r.decimated(10)
    # 10 bins of 10 samples; in each the first of its largest orbits (argmax), so samples 0, 10, ...,
    # 37 in place of 30, ..., 90; and the last sample, 99
    assert h["t_s"] == [float(t[i]) for i in (0, 10, 20, 37, 40, 50, 60, 70, 80, 90, 99)]
    assert max(h["fan_orbit_m"]) == 5e-3
    assert all(isinstance(x, float) for x in h["speed_rad_s"])
    # a history no longer than asked for comes back whole
    assert r.decimated(100)["t_s"] == [float(x) for x in t]
    assert r.to_dict(history_points=10)["history"] == h


def _uncertainty(quantities, sensitivities):
    fields = dict.fromkeys(("architecture", "architecture_source", "constraint_set", "constraint_source", "spec",
                            "samples", "design", "design_source", "exceedance", "not_evaluated"))
    return UncertaintyResult(quantities=quantities, sensitivities=sensitivities, **fields)


def test_key_quantities_follow_the_patterns_in_order():
    names = ["stress.shaft_a.max_von_mises_Pa", "mounts.front.peak_N", "bearings.rear.force_N", "critical_speed_rad_s",
             "response.tilt_rad", "bearings.front.force_N", "bearings.front.deflection_m"]
    r = _uncertainty(dict.fromkeys(names), {})
    assert r.key_quantities == ["critical_speed_rad_s", "bearings.rear.force_N", "bearings.front.force_N",
                                "bearings.front.deflection_m", "mounts.front.peak_N", "stress.shaft_a.max_von_mises_Pa"]


def test_ranked_sensitivities_by_total_index_else_by_rank_correlation():
    rho = {"a": 0.2, "b": -0.9, "c": math.nan, "d": 0.5}
    sens = {"spearman": {"q": rho, "k": rho},
            "sobol": {"k": {"ST": {"a": 0.05, "b": 0.6, "d": -0.7}}}}
    r = _uncertainty({}, sens)
    # |rho| largest first, the NaN one (a quantity constant in every sample) left out
    assert r.ranked_sensitivities("q", top=4) == [("b", "rho", -0.9), ("d", "rho", 0.5), ("a", "rho", 0.2)]
    assert r.ranked_sensitivities("q", top=1) == [("b", "rho", -0.9)]
    # where the study computed Sobol indices, the total index ST ranks
    assert r.ranked_sensitivities("k", top=2) == [("d", "ST", -0.7), ("b", "ST", 0.6)]
    assert r.ranked_sensitivities("unknown") == []
