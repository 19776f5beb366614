"""The largest response over the windmill band is found, not sampled (sizer.model.fe.band).

References: the single-DoF damped oscillator's closed-form peak; a brute-force scan of the FE
response on a dense grid around the resonance; and the maxima an independent check of NSA-1HPT
found (with the thesis's unbalance, eq. 103 over the total fan mass): c = 3e5 N s/m at both
bearings, fan orbit 1.408 m where 61 band speeds give 1.346 m; c = 5e4 N s/m with a front
stiffness of 2.6e8 N/m, 31.2 m where 61 speeds give 4.57 m.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sizer.analysis.fe import analyze_fe
from sizer.model.fe import response as fe_response
from sizer.model.fe.band import band_maxima
from sizer.model.fe.rotor import assemble
from sizer.quantities import point_values

BAND = (90.0, 150.0)


def test_single_dof_oscillator_peak():
    """|H(r)| = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2) peaks at r = sqrt(1 - 2 zeta^2) with the value
    1 / (2 zeta sqrt(1 - zeta^2)); zeta = 0.002, omega_n = 120 rad/s in a 90-150 rad/s band whose
    7-point grid steps 10 rad/s (the peak is 0.48 rad/s wide)."""
    zeta, wn = 0.002, 120.0

    def evaluate(rows, w):
        r = np.asarray(w) / wn
        return {"amplitude": 1.0 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)}

    speeds = np.array([[90.0, 100.0, 110.0, 125.0, 130.0, 140.0, 150.0]])     # no grid point at the peak
    found = band_maxima(evaluate, speeds, evaluate(None, speeds))
    exact = 1.0 / (2 * zeta * np.sqrt(1 - zeta**2))
    assert found.value["amplitude"][0] == pytest.approx(exact, rel=1e-6)
    assert found.speed["amplitude"][0] == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=1e-7)
    # an edge maximum is the edge itself: no search
    slope = band_maxima(lambda rows, w: {"a": np.asarray(w, float)}, speeds, {"a": speeds.copy()})
    assert (slope.value["a"][0], slope.speed["a"][0], slope.refined) == (150.0, 150.0, 0)


def _nsa_1hpt(arch, damping, front=None, thesis=False):
    bearings = tuple(replace(b, damping_Ns_per_m=damping,
                             **({"stiffness_N_per_m": front} if front and b.name == "front" else {}))
                     for b in arch.rotor.bearings)
    rotor = replace(arch.rotor, bearings=bearings)
    return replace(rotor, eccentricity_m=arch.fan.thesis_eccentricity_m) if thesis else rotor


def _scan_max(rotor, centre, half_width, points=20001):
    mats = assemble(rotor)
    w = np.linspace(centre - half_width, centre + half_width, points)
    amp = fe_response.response_amplitudes(rotor, mats, w, values=point_values())
    return {k: float(np.max(v)) for k, v in amp.items()}


@pytest.mark.parametrize("damping,front,reference,grid_value", [(3e5, None, 1.408, 1.346), (5e4, 2.6e8, 31.2, 4.57)])
def test_lightly_damped_resonance_in_the_band(nsa_architectures, damping, front, reference, grid_value):
    arch = nsa_architectures["NSA-1HPT"]
    result = analyze_fe(arch, rotor=_nsa_1hpt(arch, damping, front), windmill_band_rad_s=BAND)
    wm = result.windmill
    speed = wm.maxima["fan_orbit_m"][1]
    assert BAND[0] < speed < BAND[1] and wm.refined > 0 and wm.unbounded_at_rad_s is None
    # a scan 0.05 rad/s either side of the peak, 20,001 points (5e-6 rad/s apart)
    scan = _scan_max(result.rotor, speed, 0.05)
    for key, (value, _) in wm.maxima.items():
        assert value == pytest.approx(scan[key], rel=1e-6), key
    # the independent check's numbers, on its (the thesis's) unbalance; the 61-point grid misses them
    thesis = analyze_fe(arch, rotor=_nsa_1hpt(arch, damping, front, thesis=True), windmill_band_rad_s=BAND)
    assert thesis.windmill.maxima["fan_orbit_m"][0] == pytest.approx(reference, abs=0.05 if reference > 10 else 5e-4)
    grid = fe_response.response_amplitudes(thesis.rotor, assemble(thesis.rotor), np.linspace(*BAND, 61),
                                         values=point_values())
    assert float(np.max(grid["fan_orbit_m"])) == pytest.approx(grid_value, abs=5e-3)


def test_undamped_critical_in_the_band_is_unbounded(nsa_architectures):
    """NSA-1HPT as the thesis gives it has no damper and its forward 1 (125.96 rad/s) in the band."""
    result = analyze_fe(nsa_architectures["NSA-1HPT"], windmill_band_rad_s=BAND)
    forward_1 = result.forward_critical_speeds_rad_s[0]
    assert result.windmill.unbounded_at_rad_s == pytest.approx(forward_1, rel=1e-12)
    assert all(np.isinf(v) and w == forward_1 for v, w in result.windmill.maxima.values())
    assert all(d["value"] is None for k, d in result.windmill.to_dict().items() if isinstance(d, dict))


def test_batched_search_equals_the_single_rotor_search(nsa_architectures):
    """Three rotors in one stack (the Monte-Carlo's route: one search, sample rows advancing
    together) give each rotor's own maxima."""
    arch = nsa_architectures["NSA-1HPT"]
    rotors = [_nsa_1hpt(arch, c) for c in (3e5, 1e5, 2e6)]
    singles = [analyze_fe(arch, rotor=r, windmill_band_rad_s=BAND).windmill for r in rotors]
    stack = replace(rotors[0], bearings=tuple(replace(b, damping_Ns_per_m=np.array([3e5, 1e5, 2e6]))
                                              for b in rotors[0].bearings),
                    eccentricity_m=np.full(3, rotors[0].eccentricity_m))
    mats = assemble(stack)
    grid = np.linspace(*BAND, 61)
    values = [fe_response.response_amplitudes(stack, mats, w, fe_response.solve_response(stack, mats, w),
                                             values=point_values())
              for w in grid]
    found = band_maxima(lambda rows, w: fe_response.response_amplitudes(stack.take(rows), mats.take(rows), w,
                                                                        values=point_values()),
                        np.tile(grid, (3, 1)), {k: np.column_stack([v[k] for v in values]) for k in values[0]})
    for i, single in enumerate(singles):
        for key, (value, _) in single.maxima.items():
            assert found.value[key][i] == pytest.approx(value, rel=1e-8), (i, key)


def test_bracketed_root():
    """The half-power points' root finder on closed forms: x^3 - 2 (the cube root of 2) and cos x - x
    (0.7390851332151607, the Dottie number), to 1e-14."""
    from sizer.model.fe.band import bracketed_root

    assert bracketed_root(lambda x: x**3 - 2.0, 0.0, 2.0, 1e-15) == pytest.approx(2 ** (1 / 3), abs=1e-14)
    assert bracketed_root(lambda x: np.cos(x) - x, 0.0, 1.0, 1e-15) == pytest.approx(0.7390851332151607, abs=1e-14)
    with pytest.raises(ValueError):
        bracketed_root(lambda x: x * x + 1.0, -1.0, 1.0, 1e-12)
