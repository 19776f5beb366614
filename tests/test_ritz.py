"""The certified Ritz route to the lowest synchronous critical speeds of a batch of rotors.

References:
* the dense route on the same matrices (:func:`sizer.model.fe.modes.synchronous_eigenvalues`:
  Cholesky standard form, every eigenvalue), to the certified tolerance 1e-10 in omega^2;
* a two-mass, two-spring chain whose omega^2 are the roots of a quadratic, written out;
* the certificate itself: a start basis that lacks the lowest mode must not be accepted
  (the inertia count sees the missing mode), and the answer is still the dense one;
* the damped forward-1 eigenvalue by Newton's method against the state-space eigen-solve of
  the sizing's verification (:func:`sizer.model.fe.modes.damped_mode_near`), 1e-9; started on
  the wrong mode, the shape check sends every sample to that dense solve.
"""

from __future__ import annotations

import numpy as np
import pytest

from sizer.constraints import load_constraints
from sizer.model.fe import ritz
from sizer.model.fe.modes import damped_mode_near, synchronous_eigenpairs, synchronous_eigenvalues
from sizer.model.fe.rotor import Matrices, assemble
from sizer.sizing.fe_problem import intact_stiffness
from sizer.uncertainty.evaluate import BatchEvaluator
from sizer.uncertainty.sampling import monte_carlo
from sizer.uncertainty.spec import bind, load_uncertainty

TOL = ritz.RELATIVE_TOLERANCE


@pytest.fixture(scope="module")
def batches(repo_root, nsa_architectures):
    """400 samples of uncertainty/nsa.toml per NSA layout: the batch's matrices and the nominal's."""
    cons = load_constraints(repo_root / "constraints" / "baseline.toml")
    spec = load_uncertainty(repo_root / "uncertainty" / "nsa.toml")
    out = {}
    for name, arch in nsa_architectures.items():
        ev = BatchEvaluator(arch, cons, bind(spec, arch, cons), eigen="dense")
        rotor, _ = ev._inputs(monte_carlo(ev.bound, 400, seed=3).values)
        out[name] = (arch, ev, rotor, assemble(rotor), assemble(arch.rotor))
    return out


def _start(nominal, counts, intact=None):
    pencils = {"forward": (nominal.K, nominal.M, nominal.P, "forward"),
               "backward": (nominal.K, nominal.M, nominal.P, "backward")}
    if intact is not None:
        pencils["intact"] = (intact.K, intact.M, intact.P, "forward")
    return ritz.RitzStart.from_nominal(pencils, counts)


@pytest.mark.parametrize("layout", ["NSA-1HPT", "NSA-2HPT"])
def test_ritz_equals_the_dense_route(batches, layout):
    arch, _, rotor, mats, nominal = batches[layout]
    stiff = intact_stiffness(arch.rotor)
    intact0 = assemble(arch.rotor, bearing_stiffness=stiff)
    intact = assemble(rotor, bearing_stiffness=intact_stiffness(rotor))
    counts = {"forward": 3, "backward": 2, "intact": 2}
    spectra, dense = ritz.lowest_synchronous_eigenvalues(mats.K, mats.M, mats.P, _start(nominal, counts, intact0),
                                                         {"intact": intact.K})
    ref = synchronous_eigenvalues(mats.K, mats.M, mats.P)
    ref_intact = synchronous_eigenvalues(intact.K, intact.M, intact.P, ("forward",))
    for name, exact in (("forward", ref.omega_sq["forward"]), ("backward", ref.omega_sq["backward"]),
                        ("intact", ref_intact.omega_sq["forward"])):
        k = counts[name]
        got = spectra.omega_sq[name]
        assert got.shape == (400, k)
        np.testing.assert_allclose(got, exact[:, :k], rtol=TOL, atol=0, err_msg=name)
    # tolerances of +-15 % are what the start basis is for: no sample needed the dense route
    assert dense == 0


def test_two_mass_chain_against_its_quadratic():
    """Two nodes (r, phi each) with only translational masses and springs written as a 4 x 4
    block-tridiagonal K: the translations decouple into the chain m1, m2 with springs k1 (ground
    to 1) and k2 (1 to 2), whose omega^2 solve m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0.
    The rotations get their own (stiff) springs and inertias, above the translations."""
    m1, m2, k1, k2 = 3.0, 1.5, 2.0e6, 5.0e5
    j, kr = 1e-3, 1e6                           # rotations: omega^2 = 1e9, far above
    K = np.array([[k1 + k2, 0, -k2, 0], [0, kr, 0, 0], [-k2, 0, k2, 0], [0, 0, 0, kr]], dtype=float)
    M = np.diag([m1, j, m2, j])
    P = np.zeros((4, 4))
    a, b, c = m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2
    roots = sorted([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    # a batch: the nominal chain and the chain with k1 +20 %, m2 -10 % (the basis starts off nominal)
    Ks = np.stack([K, K + np.diag([0.2 * k1, 0, 0, 0])])
    Ms = np.stack([M, M - np.diag([0, 0, 0.1 * m2, 0])])
    Ps = np.stack([P, P])
    start = ritz.RitzStart.from_nominal({"forward": (K, M, P, "forward")}, {"forward": 2})
    spectra, dense = ritz.lowest_synchronous_eigenvalues(Ks, Ms, Ps, start)
    np.testing.assert_allclose(spectra.omega_sq["forward"][0], roots, rtol=1e-12)
    k1b, m2b = 1.2 * k1, 0.9 * m2
    a, b, c = m1 * m2b, -(m1 * k2 + m2b * (k1b + k2)), k1b * k2
    roots_b = sorted([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    np.testing.assert_allclose(spectra.omega_sq["forward"][1], roots_b, rtol=TOL)
    assert dense == 0


def test_a_basis_without_the_lowest_mode_is_not_certified(batches):
    """Drop the lowest forward mode from the start: subspace iteration may not recover it within
    the iterations allowed, and an uncertified answer must not be returned. Either the iteration
    finds it (then it equals the dense value) or the certificate fails and the sample goes dense;
    the answer is the dense one in both cases, and the start without the mode cannot certify
    at the first step (the inertia count at alpha_1 is 2, not 1)."""
    arch, _, rotor, mats, nominal = batches["NSA-2HPT"]
    full = _start(nominal, {"forward": 2})
    crippled = ritz.RitzStart({"forward": full.basis["forward"][:, 1:]}, {"forward": 2})
    K, M, P = mats.K[:50], mats.M[:50], mats.P[:50]
    saved = ritz.MAX_ITERATIONS
    try:
        ritz.MAX_ITERATIONS = 1
        spectra, dense = ritz.lowest_synchronous_eigenvalues(K, M, P, crippled)
    finally:
        ritz.MAX_ITERATIONS = saved
    ref = synchronous_eigenvalues(K, M, P, ("forward",)).omega_sq["forward"][:, :2]
    np.testing.assert_allclose(spectra.omega_sq["forward"], ref, rtol=TOL, atol=0)
    assert dense == 50                           # none certified: every sample solved densely


def test_coupling_beyond_neighbouring_nodes_is_refused_the_banded_route(batches):
    arch, _, rotor, mats, nominal = batches["NSA-1HPT"]
    assert ritz.is_block_tridiagonal(nominal) and ritz.is_block_tridiagonal(mats)
    K = np.array(nominal.K)
    K[0, 6] = K[6, 0] = 1.0                      # node 0 to node 3
    assert not ritz.is_block_tridiagonal(Matrices(K, nominal.M, nominal.P, nominal.C, nominal.fan_dof,
                                                  nominal.bearing_dofs))


def test_ritz_mode_shapes_are_the_dense_ones(batches):
    """The forward-1 shapes the Ritz solve returns (for the damped mode's check) are the dense
    eigenvectors, K-normalised, up to sign."""
    arch, _, rotor, mats, nominal = batches["NSA-2HPT"]
    K, M, P = mats.K[:30], mats.M[:30], mats.P[:30]
    _, _, shapes = ritz.lowest_synchronous_eigenvalues(K, M, P, _start(nominal, {"forward": 2}), vectors=("forward",))
    for i in range(30):
        ref = synchronous_eigenpairs(K[i], M[i], P[i], "forward")[1][:, 0]
        x = shapes["forward"][i, :, 0]
        assert abs(x @ K[i] @ x - 1.0) < 1e-10
        assert abs(abs(x @ ref) / np.sqrt((x @ x) * (ref @ ref)) - 1.0) < 1e-8


def test_evaluator_ritz_equals_dense(batches, repo_root):
    """The Monte-Carlo evaluation with the certified route (the default) gives the dense route's
    quantities to 1e-9 and the same exceedance flags, and says how many samples went dense."""
    arch, ev_dense, *_ = batches["NSA-1HPT"]
    cons = ev_dense.constraints
    ev = BatchEvaluator(arch, cons, ev_dense.bound)
    assert ev.ritz_start is not None and ev_dense.ritz_start is None
    values = monte_carlo(ev.bound, 300, seed=11).values
    a, b = ev(values), ev_dense(values)
    for k in b.quantities:
        np.testing.assert_allclose(a.quantities[k], b.quantities[k], rtol=1e-9, atol=0, err_msg=k)
    for k in b.exceeded:
        assert np.array_equal(a.exceeded[k], b.exceeded[k]), k
    assert a.dense_eigen_solves == 0


@pytest.fixture(scope="module")
def damped_batch(repo_root, nsa_architectures):
    """40 samples of NSA-1HPT with dampers in both supports (a squeeze-film-like front damper)."""
    from sizer.uncertainty.evaluate import design_architecture

    cons = load_constraints(repo_root / "constraints" / "baseline.toml")
    arch = nsa_architectures["NSA-1HPT"]
    design = {"bearing_front_damping_Ns_per_m": 1.5e5, "bearing_rear_damping_Ns_per_m": 3.0e5}
    a = design_architecture(arch, design)
    ev = BatchEvaluator(a, cons, bind(load_uncertainty(repo_root / "uncertainty" / "nsa.toml"), a, cons, layout=arch))
    rotor, _ = ev._inputs(monte_carlo(ev.bound, 40, seed=5).values)
    mats = assemble(rotor)
    spins, dense, shapes = [], [], []
    for i in range(40):
        K, M, P, C = (np.asarray(x)[i] for x in (mats.K, mats.M, mats.P, mats.C))
        w2, modes = synchronous_eigenpairs(K, M, P, "forward")
        spins.append(np.sqrt(w2[0]))
        shapes.append(modes[:, :2])
        dense.append(damped_mode_near(K, M, P, C, float(spins[-1]), modes[:, 0])[0])
    return ev, mats, np.array(spins), np.array(dense), np.array(shapes)


def test_damped_newton_equals_the_state_space_solve(damped_batch):
    """The damped forward-1 eigenvalue of each sample at its own undamped critical speed, by
    Newton from the nominal's, against the dense state-space eigen-solve of the sizing's check."""
    ev, mats, spins, dense, shapes = damped_batch
    lam, went_dense = ritz.damped_modes_near_nominal(mats.K, mats.M, mats.P, mats.C, spins, *ev.nominal_damped,
                                                     shapes)           # forward 1 and 2 shapes
    np.testing.assert_allclose(lam, dense, rtol=1e-9)
    assert went_dense == 0
    assert np.all(-dense.real / np.abs(dense) > 0.002)       # really damped: zeta 0.3-0.6 %


@pytest.mark.parametrize("tracked", [1, 2])
def test_a_damped_start_on_another_mode_goes_dense(damped_batch, tracked):
    """Started from the nominal's damped forward-2 mode, Newton converges to forward 2, whose
    shape is not the sample's undamped forward-1 shape: the MAC check rejects every sample,
    which are solved densely and still give forward 1."""
    from sizer.model.fe.modes import damped_mode_near as near

    ev, mats, spins, dense, shapes = damped_batch
    K, M, P, C = (np.asarray(x)[0] for x in (mats.K, mats.M, mats.P, mats.C))
    w2, modes = synchronous_eigenpairs(K, M, P, "forward")
    wrong = near(K, M, P, C, float(np.sqrt(w2[0])), modes[:, 1])          # forward 2's damped mode
    given = shapes[:8, :, 0] if tracked == 1 else shapes[:8]             # forward 1, or forward 1 and 2
    lam, went_dense = ritz.damped_modes_near_nominal(mats.K[:8], mats.M[:8], mats.P[:8], mats.C[:8], spins[:8],
                                                     *wrong, given)
    assert went_dense == 8
    np.testing.assert_allclose(lam, dense[:8], rtol=1e-12)
