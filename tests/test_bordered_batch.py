"""The batch (Monte-Carlo) solves on the coupled engine: the rotor's block-tridiagonal matrices with
the casing's DOFs as a border (sizer.model.fe.bordered, the Schur complement on the border).

References: every bordered result is the dense linear algebra of the same matrices -- solves and
products to round-off (1e-12 relative), the inertia count of sigma K - B to the dense eigenvalues'
count exactly (Haynsworth's additivity), the certified Ritz criticals to the dense eigen-solve
(1e-10, the certificate's tolerance), the banded responses to the dense solve (1e-10), the damped
rotor mode by Newton to the state-space eigen-solve (1e-9, the Newton residual tolerance) -- on the
NSA-2HPT on its pylon (casing u, psi and the pylon's w: an odd border of 3) and with a housing in
series (a border of 4), with 1.3 x spreads on the mounts, casing mass and bearings.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sizer import load_architecture
from sizer.model.fe import response as fe_response
from sizer.model.fe import ritz
from sizer.model.fe.bordered import BorderedFactor, blocks_of, border_size, bordered_product, node_blocks
from sizer.model.fe.casing import CasingHousing, engine_modes_first
from sizer.model.fe.damped import damped_mode_near
from sizer.model.fe.modes import synchronous_eigenpairs, synchronous_eigenvalues
from sizer.model.fe.rotor import assemble

ON_PYLON = "architectures/coupled/nsa_2hpt_on_pylon.toml"
#: samples per stack: the nominal rotor and spreads of the casing's, the mounts' and the bearings' data
SAMPLES = 6


def _stack(rotor):
    """The coupled rotor with SAMPLES values of the casing mass, each mount's stiffness and each
    bearing's stiffness (factors 0.7 to 1.3, the first sample nominal)."""
    f = np.linspace(1.0, 1.3, SAMPLES)
    g = np.linspace(1.0, 0.7, SAMPLES)
    casing = rotor.casing
    mounts = tuple(replace(m, stiffness_N_per_m=m.stiffness_N_per_m * (f if i == 0 else g))
                   for i, m in enumerate(casing.mounts))
    casing = replace(casing, mass_kg=casing.mass_kg * g, mounts=mounts)
    bearings = tuple(replace(b, stiffness_N_per_m=b.stiffness_N_per_m * f) for b in rotor.bearings)
    return replace(rotor, casing=casing, bearings=bearings)


@pytest.fixture(scope="module", params=["pylon", "housing"])
def coupled(request, repo_root):
    rotor = load_architecture(repo_root / ON_PYLON).on_structure().rotor
    if request.param == "housing":
        name = rotor.bearings[0].name
        rotor = replace(rotor, casing=replace(rotor.casing, housings=(CasingHousing(name, 4.0e8, 40.0, 2.0e3),)))
    rotor = _stack(rotor)
    return rotor, assemble(rotor)


def test_the_border_is_the_casing(coupled):
    rotor, mats = coupled
    blocks = node_blocks(mats)
    assert border_size(blocks["K"]) == rotor.casing.dof_count
    assert blocks["K"][0].shape[-3] * 2 == mats.casing_dof
    assert ritz.is_block_tridiagonal(mats)


def test_solve_and_product_are_the_dense_ones(coupled):
    _, mats = coupled
    w = 300.0
    D = mats.K - w**2 * (mats.M - mats.P) + 1j * w * mats.C
    blocks = blocks_of(D, mats.casing_dof // 2)
    rng = np.random.default_rng(0)
    x = rng.standard_normal(D.shape[:2]) + 1j * rng.standard_normal(D.shape[:2])
    np.testing.assert_allclose(bordered_product(blocks, x), np.einsum("sij,sj->si", D, x), rtol=1e-13,
                               atol=1e-13 * np.abs(D).max() * np.abs(x).max())
    rhs = rng.standard_normal(D.shape[:2] + (3,))
    dense = np.linalg.solve(D, rhs)
    np.testing.assert_allclose(BorderedFactor(blocks).solve(rhs), dense, rtol=1e-10,
                               atol=1e-12 * np.abs(dense).max())


def test_the_inertia_count_is_the_dense_eigenvalues(coupled):
    """sigma K - B at sigma between the pencil's eigenvalues: the bordered count (T's pivots plus
    the Schur complement's eigenvalues) equals the dense count, at every separator."""
    _, mats = coupled
    K, B = mats.K, mats.M - mats.P
    mu_dense = 1.0 / synchronous_eigenvalues(K, mats.M, mats.P, ("forward",)).omega_sq["forward"][:, :6]
    nb = mats.casing_dof // 2
    for i in range(5):
        sigma = 0.5 * (mu_dense[:, i] + mu_dense[:, i + 1])
        A = sigma[:, None, None] * K - B
        neg, doubt = BorderedFactor(blocks_of(A, nb)).negative_count(ritz.PIVOT_TOLERANCE)
        dense = np.sum(np.linalg.eigvalsh(A) < 0, axis=1)
        assert not doubt.any()
        np.testing.assert_array_equal(neg, dense)
        np.testing.assert_array_equal(neg, i + 1)


def test_certified_ritz_criticals_are_the_dense_ones(coupled):
    _, mats = coupled
    one = [np.asarray(a)[0] for a in (mats.K, mats.M, mats.P)]
    start = ritz.RitzStart.from_nominal({"forward": (*one, "forward"), "backward": (*one, "backward")},
                                        {"forward": 5, "backward": 3})
    spectra, dense_solves = ritz.lowest_synchronous_eigenvalues(mats.K, mats.M, mats.P, start,
                                                                blocks=node_blocks(mats))
    exact = synchronous_eigenvalues(mats.K, mats.M, mats.P)
    assert dense_solves == 0
    np.testing.assert_allclose(spectra.omega_sq["forward"], exact.omega_sq["forward"][:, :5], rtol=1e-10)
    np.testing.assert_allclose(spectra.omega_sq["backward"], exact.omega_sq["backward"][:, :3], rtol=1e-10)


def test_banded_responses_are_the_dense_ones(coupled):
    rotor, mats = coupled
    speeds = [449.0, 90.0, 150.0]
    banded = fe_response.banded_responses(rotor, mats, speeds)
    for w, q in zip(speeds, banded):
        dense = fe_response.solve_response(rotor, mats, w)
        np.testing.assert_allclose(q, dense, rtol=1e-10, atol=1e-10 * np.abs(dense).max())


def test_the_damped_rotor_mode_by_newton_is_the_state_space_one(coupled):
    """The rotor's first forward mode (after the engine modes) continued from the nominal's by
    Newton on the bordered matrices: every sample converges (no dense fallback) to the state-space
    eigenvalue of the mode most like its undamped shape."""
    _, mats = coupled
    S = mats.K.shape[0]
    pairs = [synchronous_eigenpairs(mats.K[s], mats.M[s], mats.P[s], "forward") for s in range(S)]
    one = replace(mats, K=mats.K[0], M=mats.M[0], P=mats.P[0], C=mats.C[0])
    e = engine_modes_first(one, pairs[0][1])
    assert e == 2          # the two engine-on-pylon modes come first
    spin = np.array([np.sqrt(w2[e]) for w2, _ in pairs])
    shapes = np.stack([v[:, :e + 2] for _, v in pairs])
    nominal = damped_mode_near(mats.K[0], mats.M[0], mats.P[0], mats.C[0], float(spin[0]), shapes[0, :, e])
    lam, dense = ritz.damped_modes_near_nominal(mats.K, mats.M, mats.P, mats.C, spin, *nominal, shapes,
                                                blocks=node_blocks(mats), mode=e)
    assert dense == 0
    for s in range(S):
        exact = damped_mode_near(mats.K[s], mats.M[s], mats.P[s], mats.C[s], float(spin[s]), shapes[s, :, e])[0]
        assert lam[s] == pytest.approx(exact, rel=1e-9)
