"""Eigen-solves of a stack of rotors close to a nominal rotor: the lowest synchronous critical
speeds (certified Ritz); the damped forward-1 mode (Newton from the nominal's, checked) is
:mod:`.batch_damped`, importable from here too.

A Monte-Carlo study solves the synchronous pencils K phi = omega^2 B phi (B = M - P forward,
M + P backward, :mod:`.modes`) of many rotors that differ from a nominal one by tolerances,
and needs only the lowest few omega of each. The dense route
(:func:`~.modes.synchronous_eigenvalues`: Cholesky factor, standard form, all n eigenvalues)
costs O(n^3) per rotor. Here, per rotor and whirl, in the form B v = mu K v, mu = 1/omega^2
(K is positive definite, B may be indefinite):

1. subspace iteration started from the nominal rotor's lowest ``m`` modes: Y = K^-1 B X,
   solved with K's block-tridiagonal factor (a beam element couples two neighbouring nodes,
   a node's (r, phi) is a 2 x 2 block), O(n) per vector;
2. Rayleigh-Ritz on span(Y): the m x m pencil (Y^T B Y, Y^T K Y); its largest Ritz values are
   lower bounds of the rotor's largest mu (Courant-Fischer), so each Ritz omega^2 is an upper
   bound of the true one of the same index;
3. a certificate per rotor, in the symmetric problem A = K^-1/2 B K^-1/2 that the pencil is.
   A K-normalised Ritz pair (mu_i, x_i) has the residual norm delta_i = sqrt(r^T K^-1 r),
   r = B x_i - mu_i K x_i. Separators alpha_i halfway between neighbouring Ritz values
   (alpha_i below mu_i, beta_i = alpha_{i-1} above it) are checked with Sylvester's law of
   inertia: sigma K - B has as many negative eigenvalues as there are mu above sigma (counted
   on its block LDL^T), and exactly i must lie above alpha_i for i = 1..k. Then (alpha_i,
   beta_i) holds exactly one eigenvalue, the i-th largest, and by the Kato-Temple inequality
   it lies in [mu_i - delta_i^2 / (beta_i - mu_i), mu_i + delta_i^2 / (mu_i - alpha_i)]
   (delta_i must be below both distances); that error must be at most RELATIVE_TOLERANCE x
   mu_i. No mode can be skipped: a missed one would change a count.

A rotor whose certificate fails after MAX_ITERATIONS (clustered modes, a sample far from the
nominal rotor, a near-singular pivot in the count) is solved by the dense route. A certified
omega^2 is within RELATIVE_TOLERANCE of the exact eigenvalue of its matrices, up to rounding
(the dense route's own error is about eps cond(K): 1e-15 to 1e-12 here); tests/test_ritz.py
compares the two at 1e-10.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .batch_damped import (
    DAMPED_MAX_ITERATIONS,
    DAMPED_MIN_MAC,
    DAMPED_RESIDUAL_TOLERANCE,
    DAMPED_STEP_TOLERANCE,
    damped_modes_near_nominal,
    dense_damped_modes,
)
from .bordered import BorderedFactor, blocks_of
from .modes import StackedSpectra, synchronous_eigenpairs, synchronous_eigenvalues

# the damped forward-1 mode lives in batch_damped; callers import its names from here as well
__all__ = [
    "DAMPED_MAX_ITERATIONS", "DAMPED_MIN_MAC", "DAMPED_RESIDUAL_TOLERANCE", "DAMPED_STEP_TOLERANCE", "GUARD",
    "MAX_ITERATIONS", "PIVOT_TOLERANCE", "RELATIVE_TOLERANCE", "RitzStart", "damped_modes_near_nominal",
    "dense_damped_modes", "is_block_tridiagonal", "lowest_synchronous_eigenvalues",
]

#: a certified omega^2 is within this fraction of the exact one
RELATIVE_TOLERANCE = 1e-10
#: subspace iterations before a rotor is handed to the dense route
MAX_ITERATIONS = 4
#: basis vectors beyond the wanted modes: the error of mode i shrinks per iteration by about
#: (omega_i / omega_{k + GUARD + 1})^2
GUARD = 8
#: a block pivot D with |det D| below this fraction of |D|_F^2 makes the inertia count doubtful
PIVOT_TOLERANCE = 1e-12


@dataclass(frozen=True)
class RitzStart:
    """The nominal rotor's lowest modes per pencil: the starting subspaces.

    basis : {pencil: (n, m) array}, pencil one of "forward", "backward" (the analysed K) and
        "intact" (the forward pencil of the intact-bearing K)
    counts : {pencil: k} the eigenvalues wanted (the lowest k)
    """

    basis: dict
    counts: dict

    @staticmethod
    def from_nominal(pencils: dict, counts: dict) -> "RitzStart":
        """``pencils``: {name: (K, M, P, whirl)} of the nominal rotor (n x n); ``counts``: {name: k}."""
        basis, wanted = {}, {}
        for name, (K, M, P, whirl) in pencils.items():
            k = min(int(counts.get(name, 0)), np.shape(K)[-1])
            if k <= 0:
                continue
            wanted[name] = k
            # every eigenpair of B v = mu K v, by |mu|: subspace iteration amplifies the
            # components of the largest |mu| first, and the forward pencil's B = M - P is
            # indefinite (a disk-like fan), so its large negative mu must be in the basis too
            Linv = np.linalg.inv(np.linalg.cholesky(np.asarray(K, dtype=float)))
            B = np.asarray(M, dtype=float) + (-1.0 if whirl == "forward" else 1.0) * np.asarray(P, dtype=float)
            A = Linv @ B @ Linv.T
            mu, v = np.linalg.eigh(0.5 * (A + A.T))
            order = np.argsort(-np.abs(mu))
            m = min(len(mu), k + GUARD)
            basis[name] = np.array(Linv.T @ v[:, order[:m]], dtype=float)
        return RitzStart(basis, wanted)


def is_block_tridiagonal(mats) -> bool:
    """Whether every matrix of ``mats`` (K, M, P; one rotor or a stack) couples only neighbouring
    nodes of the rotor, the engine casing's DOFs (if any) a border: the structure the block factor
    and the inertia count rely on (:mod:`.bordered`)."""
    if mats.forward_backward:      # the forward/backward form: not this structure
        return False
    for A in (mats.K, mats.M, mats.P):
        A = np.asarray(A)
        n = mats.casing_dof if mats.casing_dof is not None else A.shape[-1]
        node = np.arange(n) // 2
        outside = np.abs(node[:, None] - node[None, :]) > 1
        if n % 2 or np.any(A[..., :n, :n][..., outside] != 0):
            return False
    return True


class _BlockFactor:
    """A stack of symmetric (bordered) block-tridiagonal matrices (S, n, n) as blocks, factored."""

    def __init__(self, A, nb, blocks=None):
        self.blocks = blocks if blocks is not None else blocks_of(A, nb)
        self.factor = BorderedFactor(self.blocks)

    def take(self, idx) -> "_BlockFactor":
        out = object.__new__(_BlockFactor)
        out.blocks = tuple(b[idx] for b in self.blocks)
        out.factor = self.factor.take(idx)
        return out

    def solve(self, R):
        """A^-1 R for R (S, n, m)."""
        return self.factor.solve(R)


def _ritz_step(K, Kf: _BlockFactor, B, X):
    """One subspace iteration and Rayleigh-Ritz for a stack (X (S, n, m)): returns (mu
    descending (S, m), K-normalised Ritz vectors (S, n, m) in that order, B x, K x).

    The projections use the products K Y and B Y, not K Y = B X: the banded solve is exact only
    to rounding, and Rayleigh-Ritz on span(Y) is exact (its bounds hold) whatever Y is."""
    Y = Kf.solve(B @ X)                                   # Y = K^-1 B X
    # columns of one size: Y's scale as the mu of their modes (a range of 1e4 and more)
    Y = Y / np.sqrt(np.sum(Y * Y, axis=1, keepdims=True))
    KY, BY = K @ Y, B @ Y
    Yt = np.swapaxes(Y, 1, 2)
    Kr, Br = Yt @ KY, Yt @ BY
    Kr = 0.5 * (Kr + np.swapaxes(Kr, 1, 2))
    Br = 0.5 * (Br + np.swapaxes(Br, 1, 2))
    Rinv = np.linalg.inv(np.linalg.cholesky(Kr))
    A = Rinv @ Br @ np.swapaxes(Rinv, 1, 2)
    mu, w = np.linalg.eigh(0.5 * (A + np.swapaxes(A, 1, 2)))
    mu, w = mu[:, ::-1], w[:, :, ::-1]                   # largest mu (lowest omega) first
    z = np.swapaxes(Rinv, 1, 2) @ w                      # x = Y z with x^T K x = 1
    return mu, Y @ z, BY @ z, KY @ z


def _certify(Kf: _BlockFactor, Bblocks, mu, X, Bx, Kx, k):
    """Which rotors' lowest k eigenvalues are certified (a boolean per rotor, see the module
    docstring) and their Rayleigh quotients mu_i (S, k), the values certified.

    The bound is computed from each vector's own Rayleigh quotient and K-norm, not from the
    projected pencil's eigenvalue and an assumed x^T K x = 1 (both off by rounding)."""
    x, bx, kx = X[:, :, :k], Bx[:, :, :k], Kx[:, :, :k]
    xkx = np.sum(x * kx, axis=1)
    top = np.sum(x * bx, axis=1) / xkx                           # rho = x^T B x / x^T K x
    r = bx - top[:, None, :] * kx                                # B x - rho K x
    delta_sq = np.maximum(np.sum(r * Kf.solve(r), axis=1), 0.0) / xkx   # r^T K^-1 r / x^T K x
    following = mu[:, k] if mu.shape[1] > k else np.zeros(mu.shape[0])
    following = np.where(following > 0, following, 0.0)
    # separators between neighbouring Ritz values: alpha_i below mu_i, beta_i = alpha_{i-1} above
    nxt = np.concatenate([top[:, 1:], following[:, None]], axis=1)
    alpha = 0.5 * (top + nxt)
    beta = np.concatenate([np.full((top.shape[0], 1), np.inf), alpha[:, :-1]], axis=1)
    ok = np.all(top > 0, axis=1) & np.all(np.sqrt(delta_sq) < np.minimum(top - alpha, beta - top), axis=1)
    # Kato-Temple: with one eigenvalue in (alpha, beta), it lies in
    # [mu - delta^2 / (beta - mu), mu + delta^2 / (mu - alpha)]
    with np.errstate(divide="ignore", invalid="ignore"):
        error = np.maximum(delta_sq / (top - alpha), delta_sq / (beta - top))
    ok &= np.all(error <= RELATIVE_TOLERANCE * top, axis=1)
    # Sylvester's law of inertia: sigma K - B has as many negative eigenvalues as there are mu
    # above sigma; exactly i above alpha_i for every i puts one eigenvalue in each (alpha, beta).
    # Counted only where the bound already holds (the counts cost a factorisation each).
    idx = np.nonzero(ok)[0]
    if idx.size:
        blocks = tuple(b[idx] for b in Kf.blocks)
        bblocks = tuple(b[idx] for b in Bblocks)
        counted = np.ones(idx.size, dtype=bool)
        for i in range(k):
            sig = alpha[idx, i][:, None, None, None]
            neg, doubt = BorderedFactor(tuple(sig * kb - bb for kb, bb in zip(blocks, bblocks))).negative_count(
                PIVOT_TOLERANCE)
            counted &= ~doubt & (neg == i + 1)
        ok[idx] = counted
    return ok, top


def lowest_synchronous_eigenvalues(K, M, P, start: RitzStart, pencil_K: dict | None = None, vectors: tuple = (),
                                   blocks: dict | None = None):
    """The lowest k omega^2 of each pencil of a stack of rotors (S, n, n), certified.

    Parameters
    ----------
    K, M, P : stacked matrices (S, n, n) [N/m, kg, kg m^2 in complex coordinates]
    start : the nominal rotor's modes and the wanted counts (:meth:`RitzStart.from_nominal`)
    pencil_K : {pencil: K} for a pencil whose stiffness is not ``K`` (e.g. "intact")

    vectors : pencils whose mode shapes are wanted too
    blocks : the node blocks of K, M, P when already at hand ({"K", "M", "P": (d, lo, up)},
        :func:`~.response.node_blocks`)

    Returns
    -------
    (StackedSpectra with {pencil: (S, k) omega^2 [rad^2/s^2] ascending}, dense_samples) where
    dense_samples is the number of (rotor, pencil) solves handed to the dense route; with
    ``vectors`` also {pencil: (S, n, k) K-normalised mode shapes}.
    """
    K, M, P = (np.asarray(a, dtype=float) for a in (K, M, P))
    S, n, _ = K.shape
    # the rotor's nodes (the engine casing's DOFs, if any, are the blocks' border)
    nb = blocks["K"][0].shape[-3] if blocks is not None else n // 2
    out, dense, factors, shape_out = {}, 0, {}, {}
    for name, basis in start.basis.items():
        k = start.counts[name]
        whirl = "backward" if name == "backward" else "forward"
        if name == "intact" and "intact" not in (pencil_K or {}):
            raise ValueError("the intact pencil needs its stiffness: pencil_K={'intact': K_intact}")
        Kp = np.asarray((pencil_K or {}).get(name, K), dtype=float)
        if id(Kp) not in factors:
            factors[id(Kp)] = _BlockFactor(Kp, nb, blocks["K"] if blocks is not None and Kp is K else None)
        Kf = factors[id(Kp)]
        sign = -1.0 if whirl == "forward" else 1.0
        Bmat = M + sign * P
        Bblocks = (tuple(m + sign * p for m, p in zip(blocks["M"], blocks["P"])) if blocks is not None
                   else blocks_of(Bmat, nb))
        result = np.full((S, k), np.nan)
        shapes = np.full((S, n, k), np.nan) if name in vectors else None
        todo = np.arange(S)
        X = np.broadcast_to(basis, (S,) + basis.shape)
        for _ in range(MAX_ITERATIONS):
            if todo.size == 0:
                break
            sub = Kf.take(todo) if todo.size < S else Kf
            Ks = Kp[todo] if todo.size < S else Kp
            B = Bmat[todo] if todo.size < S else Bmat
            Bb = tuple(b[todo] for b in Bblocks) if todo.size < S else Bblocks
            with np.errstate(all="ignore"):
                try:
                    mu, X, Bx, Kx = _ritz_step(Ks, sub, B, X)
                    good, rho = _certify(sub, Bb, mu, X, Bx, Kx, k)
                except np.linalg.LinAlgError:         # a rank-deficient Ritz basis: the dense route
                    break
            result[todo[good]] = 1.0 / rho[good]
            if shapes is not None:
                shapes[todo[good]] = X[good][:, :, :k]
            todo, X = todo[~good], X[~good]
        if todo.size:
            dense += int(todo.size)
            spectra = synchronous_eigenvalues(Kp[todo], M[todo], P[todo], (whirl,))
            result[todo] = spectra.omega_sq[whirl][:, :k]
            if shapes is not None:
                for i in todo:
                    v = synchronous_eigenpairs(Kp[i], M[i], P[i], whirl)[1][:, :k]
                    shapes[i, :, :v.shape[1]] = v          # fewer positive eigenvalues: NaN columns stay
        out[name] = result
        if shapes is not None:
            shape_out[name] = shapes
    if vectors:
        return StackedSpectra(out), dense, shape_out
    return StackedSpectra(out), dense
