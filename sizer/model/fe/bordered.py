"""Stacked block-tridiagonal matrices with a border: the FE rotor on its engine casing.

On rigid ground the rotor's matrices are block-tridiagonal with 2 x 2 node blocks (:mod:`.blocktri`).
The coupled engine (:mod:`.casing`) appends m complex DOFs after the rotor's 2 nb (the casing's u and
psi, the pylon's w, one per housing); they couple only to the bearing nodes and to each other, so a
matrix is

    A = [[T, R],      T (2 nb x 2 nb) block-tridiagonal, R (2 nb x m), L (m x 2 nb), E (m x m),
         [L, E]]

and is solved by the Schur complement on the border (Golub & Van Loan, Matrix Computations, 4th ed.,
section 3.2.10, "block elimination"; the bordered systems of Keller's continuation methods):

    T X = R,  S = E - L X,  T y = b_1,  z = S^-1 (b_2 - L y),  x_1 = y - X z,  x_2 = z,

O(nb m) per right-hand side instead of O(n^3). For a symmetric A the inertia is T's plus S's
(Haynsworth's inertia additivity: In(A) = In(T) + In(A / T)), which the certified Ritz criticals
count with Sylvester's law. Without a casing (m = 0) every function here is the block-tridiagonal
one.

The blocks of a matrix are a tuple: (diag, lower, upper) of :func:`~.blocktri._blocks` on rigid
ground, with (right, below, corner) appended on a casing, each part with exactly three axes after
the stack's leading ones -- right (..., nb, 2, m), below (..., m, nb, 2), corner (..., 1, m, m) -- so
that a coefficient of shape (..., 1, 1, 1) scales every part alike (a linear combination of blocks
is the blocks of the combination).
"""

from __future__ import annotations

import numpy as np

from .blocktri import (
    _blocks,
    block_tridiagonal_factor,
    block_tridiagonal_product,
    block_tridiagonal_substitute,
)


def blocks_of(A, nb: int) -> tuple:
    """The blocks of stacked matrices (..., n, n) whose first 2 nb DOFs are the rotor's nodes."""
    A = np.asarray(A)
    n, nr = A.shape[-1], 2 * nb
    rotor = _blocks(A[..., :nr, :nr], nb)
    if n == nr:
        return rotor
    m = n - nr
    lead = A.shape[:-2]
    right = A[..., :nr, nr:].reshape(lead + (nb, 2, m))
    below = A[..., nr:, :nr].reshape(lead + (m, nb, 2))
    corner = A[..., None, nr:, nr:]
    return (*rotor, right, below, corner)


def node_blocks(mats) -> dict:
    """{"K", "M", "P", "C": blocks} of a stack of rotors' matrices (the casing's DOFs, if any, as the
    border), computed once per :class:`~.rotor.Matrices` (the eigen-solves and the responses of a
    batch share them)."""
    cache = mats.__dict__.get("_node_blocks")
    if cache is None:
        n = np.shape(mats.K)[-1]
        nb = (mats.casing_dof if mats.casing_dof is not None else n) // 2
        cache = {name: blocks_of(getattr(mats, name), nb) for name in ("K", "M", "P", "C")}
        object.__setattr__(mats, "_node_blocks", cache)
    return cache


def border_size(blocks) -> int:
    """m: the border's DOFs (0 on rigid ground)."""
    return blocks[5].shape[-1] if len(blocks) == 6 else 0


class BorderedFactor:
    """The factor of stacked bordered block-tridiagonal matrices: T's block elimination (no
    pivoting), X = T^-1 R and the inverse of the Schur complement S = E - L X."""

    def __init__(self, blocks):
        self.blocks = blocks
        diag, lower, upper = blocks[:3]
        self.tri = block_tridiagonal_factor(diag, lower, upper)
        self.m = border_size(blocks)
        if self.m:
            right, below, corner = blocks[3:]
            self.X = block_tridiagonal_substitute(self.tri, upper, right)            # (..., nb, 2, m)
            self.schur = corner[..., 0, :, :] - np.einsum("...mab,...abk->...mk", below, self.X)
            self.schur_inv = np.linalg.inv(self.schur)

    def take(self, idx) -> "BorderedFactor":
        """The factor of the matrices ``idx`` of the stack (no new elimination)."""
        out = object.__new__(BorderedFactor)
        out.blocks = tuple(b[idx] for b in self.blocks)
        out.tri = tuple([f[idx] if f is not None else None for f in part] for part in self.tri)
        out.m = self.m
        if self.m:
            out.X, out.schur, out.schur_inv = self.X[idx], self.schur[idx], self.schur_inv[idx]
        return out

    def solve(self, rhs):
        """A^-1 rhs for rhs (..., n, c) (leading axes broadcast against the factor's)."""
        upper = self.blocks[2]
        nb = upper.shape[-3] + 1
        nr = 2 * nb
        lead, c = rhs.shape[:-2], rhs.shape[-1]
        y = block_tridiagonal_substitute(self.tri, upper, rhs[..., :nr, :].reshape(lead + (nb, 2, c)))
        if not self.m:
            return y.reshape(y.shape[:-3] + (nr, c))
        below = self.blocks[4]
        z = self.schur_inv @ (rhs[..., nr:, :] - np.einsum("...mab,...abc->...mc", below, y))
        x1 = y - np.einsum("...abm,...mc->...abc", self.X, z)
        return np.concatenate([x1.reshape(x1.shape[:-3] + (nr, c)), z], axis=-2)

    def negative_count(self, pivot_tolerance: float):
        """Negative eigenvalues of the factored matrix (symmetric), and whether the count is in
        doubt: T's pivots (near-singular 2 x 2 blocks) plus the Schur complement's eigenvalues
        (one within ``pivot_tolerance`` of its largest in magnitude is doubtful)."""
        inv = np.stack(self.tri[0], axis=-3)                   # (..., nb, 2, 2) = D_k^-1
        det = inv[..., 0, 0] * inv[..., 1, 1] - inv[..., 0, 1] * inv[..., 1, 0]
        trace = inv[..., 0, 0] + inv[..., 1, 1]
        neg = np.where(det < 0, 1, np.where(trace < 0, 2, 0)).sum(axis=-1)
        norm_sq = np.sum(inv**2, axis=(-2, -1))
        with np.errstate(invalid="ignore", divide="ignore"):
            doubt = (~(np.abs(det) >= pivot_tolerance * norm_sq) | ~np.isfinite(det)).any(axis=-1)
        if self.m:
            s = 0.5 * (self.schur + np.swapaxes(self.schur, -1, -2))
            with np.errstate(invalid="ignore"):
                finite = np.all(np.isfinite(s), axis=(-2, -1))
                ev = np.linalg.eigvalsh(np.where(finite[..., None, None], s, 0.0))
                neg = neg + np.sum(ev < 0, axis=-1)
                doubt = doubt | ~finite | (np.min(np.abs(ev), axis=-1)
                                           <= pivot_tolerance * np.max(np.abs(ev), axis=-1))
        return neg, doubt


def bordered_product(blocks, x):
    """A x for stacked bordered blocks and vectors x (..., n)."""
    diag, lower, upper = blocks[:3]
    nb = diag.shape[-3]
    nr = 2 * nb
    lead = x.shape[:-1]
    x1 = x[..., :nr].reshape(lead + (nb, 2))
    y1 = block_tridiagonal_product(diag, lower, upper, x1)
    if len(blocks) == 3:
        return y1.reshape(y1.shape[:-2] + (nr,))
    right, below, corner = blocks[3:]
    x2 = x[..., nr:]
    y1 = y1 + np.einsum("...abm,...m->...ab", right, x2)
    y2 = np.einsum("...mab,...ab->...m", below, x1) + np.einsum("...mk,...k->...m", corner[..., 0, :, :], x2)
    return np.concatenate([y1.reshape(y1.shape[:-2] + (nr,)), y2], axis=-1)


def bordered_solve(blocks, rhs):
    """x of A x = rhs for stacked bordered blocks, rhs (..., n)."""
    return BorderedFactor(blocks).solve(rhs[..., None])[..., 0]
