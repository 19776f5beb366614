"""Damped synchronous critical speeds: each continued from its own undamped mode, none shared.

References: the single-DoF damped oscillator (closed form), and the damped Campbell diagram of the
state-space problem scanned independently of the continuation (its crossings of the 1x line).
"""

from __future__ import annotations

import numpy as np
import pytest

from sizer.analysis.fe import analyze_fe
from sizer.design import apply_design
from sizer.model.fe import modes
from sizer.model.fe.rotor import assemble

#: The NSA-1HPT optimum under constraints/baseline.toml before the blade-loss unbalance was
#: corrected (the shipped run of the time): a rotor on which the old fixed-point search reported
#: backward 2 (undamped 444.65 rad/s) and backward 3 (632.47 rad/s) both at 601.826 rad/s.
OLD_BASELINE_OPTIMUM = {
    "shaft_a_outer_radius_m": 0.037117315359458884, "shaft_a_wall_m": 0.012589084274533539,
    "shaft_b_outer_radius_m": 0.1, "shaft_b_wall_m": 0.04, "bearing_rear_stiffness_N_per_m": 999999869.8276256,
    "bearing_front_stiffness_N_per_m": 31705287.206907112, "bearing_span_m": 1.6406894990049334,
    "bearing_rear_damping_Ns_per_m": 499999.8011116848, "bearing_front_damping_Ns_per_m": 177567.61016251068,
}


def test_single_dof_damped_critical_is_the_damped_natural_frequency():
    """m x'' + c x' + k x = 0 (no gyroscopics): the whirl at spin Omega is the ordinary damped mode,
    omega_d = omega_n sqrt(1 - zeta^2), zeta = c / (2 sqrt(k m)): k = 4e6 N/m, m = 100 kg (omega_n =
    200 rad/s), c = 4000 N s/m (zeta = 4000 / (2 x 20000) = 0.1), omega_d = 200 sqrt(0.99) = 198.997 rad/s."""
    K, M, P, C = np.array([[4e6]]), np.array([[100.0]]), np.zeros((1, 1)), np.array([[4000.0]])
    for whirl in ("forward", "backward"):
        d = modes.damped_synchronous_critical(K, M, P, C, 200.0, np.array([1.0]), whirl)
        assert d.status == "tracked"
        assert d.speed_rad_s == pytest.approx(200.0 * np.sqrt(0.99), rel=1e-12)
        assert d.damping_ratio == pytest.approx(0.1, rel=1e-12)
        assert d.mac == pytest.approx(1.0, abs=1e-14)


def test_undamped_critical_is_its_own_damped_critical(nsa_architectures):
    arch = nsa_architectures["NSA-2HPT"]
    r = analyze_fe(arch)
    for c, d in zip(r.critical_speeds, r.damped_criticals):
        assert (d.whirl, d.index, d.status) == (c.whirl, c.index, "tracked")
        assert d.speed_rad_s == c.speed_rad_s and d.damping_ratio == 0.0


def _campbell_crossings(mats, whirl, top=900.0, points=441):
    """Spin speeds where a damped whirl frequency (zeta < 0.9) crosses the 1x line, by a scan of the
    state-space problem (independent of the continuation), each refined by bisection."""
    K, M, P, C = (np.asarray(a, float) for a in (mats.K, mats.M, mats.P, mats.C))
    sign = 1.0 if whirl == "forward" else -1.0

    def gaps(w):
        s = np.linalg.eigvals(modes.state_matrix(K, M, P, C, w))
        f, z = sign * s.imag, -s.real / np.abs(s)
        return np.sort(f[(f > 0) & (z < modes.OVERDAMPED)]) - w

    grid = np.linspace(20.0, top, points)
    out, prev = [], gaps(grid[0])
    for a, b in zip(grid[:-1], grid[1:]):
        cur = gaps(b)
        for k in range(min(prev.size, cur.size)):
            if prev[k] * cur[k] < 0:
                lo, hi = a, b
                for _ in range(45):
                    mid = 0.5 * (lo + hi)
                    g = gaps(mid)
                    if k < g.size and np.sign(g[k]) == np.sign(prev[k]):
                        lo = mid
                    else:
                        hi = mid
                out.append(0.5 * (lo + hi))
        prev = cur
    return out


def test_damped_criticals_are_distinct_zeros_of_the_damped_campbell_curves(nsa_architectures):
    """On the rotor where two criticals were once reported at one eigenvalue: every damped critical
    is distinct, each is a zero of omega_d(Omega) - Omega (an eigenvalue of the state-space problem
    at its own speed, to 1e-6), and they are exactly the crossings of the damped Campbell curves
    with the 1x line found by a scan. Backward 2 becomes overdamped (zeta 0.9) on its way: it has no
    crossing of its own, and its old 'critical' was backward 3's."""
    arch = nsa_architectures["NSA-1HPT"]
    rotor = apply_design(arch.rotor, arch.variables("fe"), OLD_BASELINE_OPTIMUM)
    r = analyze_fe(arch, rotor=rotor)
    mats = assemble(rotor)
    tracked = [d for d in r.damped_criticals if d.status == "tracked"]
    speeds = [d.speed_rad_s for d in tracked]
    for i, a in enumerate(speeds):
        for b in speeds[i + 1:]:
            assert abs(a - b) > 1e-6 * a
    K, M, P, C = (np.asarray(x, float) for x in (mats.K, mats.M, mats.P, mats.C))
    for d in tracked:
        s = np.linalg.eigvals(modes.state_matrix(K, M, P, C, d.speed_rad_s))
        sign = 1.0 if d.whirl == "forward" else -1.0
        assert np.min(np.abs(sign * s.imag - d.speed_rad_s)) <= 1e-6 * d.speed_rad_s, (d.whirl, d.index)
        assert d.mac >= 0.9
    by = {(d.whirl, d.index): d for d in r.damped_criticals}
    assert by[("backward", 2)].status == "overdamped" and by[("backward", 2)].speed_rad_s is None
    assert by[("backward", 3)].speed_rad_s == pytest.approx(601.826, abs=1e-3)
    # forward 2 is the continuation of its undamped mode (538.7 rad/s), moved up by the dampers
    assert by[("forward", 2)].undamped_speed_rad_s == pytest.approx(538.720, abs=1e-3)
    assert by[("forward", 2)].speed_rad_s == pytest.approx(598.718, abs=1e-3)
    for whirl in ("forward", "backward"):
        scanned = _campbell_crossings(mats, whirl)
        ours = sorted(d.speed_rad_s for d in tracked if d.whirl == whirl and d.speed_rad_s < 900.0)
        assert len(scanned) == len(ours), (whirl, scanned, ours)
        assert np.allclose(scanned, ours, rtol=1e-6)
