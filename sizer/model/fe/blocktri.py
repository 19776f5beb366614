"""Stacked block-tridiagonal matrices with 2 x 2 node blocks: the FE rotor's matrices without a
casing (each beam element couples two neighbouring nodes; a node's (r, phi) is a 2 x 2 block), and
their elimination without pivoting (block Thomas algorithm / block LDL^T: Golub & Van Loan, Matrix
Computations, block tridiagonal LU), which costs O(n) per system instead of O(n^3).

:func:`sizer.model.fe.response.banded_responses` solves the unbalance responses of a stack of rotors
with it, :mod:`.ritz` and :mod:`.batch_damped` the shifted eigen-problems of a batch, and on the engine
casing :mod:`.bordered` adds the casing's DOFs as a border.
"""

from __future__ import annotations

import numpy as np


def _blocks(A, nb: int):
    """(diagonal, sub-diagonal, super-diagonal) 2 x 2 node blocks of stacked matrices (..., n, n):
    shapes (..., nb, 2, 2), (..., nb - 1, 2, 2) [block (k+1, k)] and (..., nb - 1, 2, 2) [(k, k+1)]."""
    A = np.asarray(A)
    nodes = A.reshape(A.shape[:-2] + (nb, 2, nb, 2))          # [..., row node, i, column node, j]
    k = nodes.ndim

    def band(rows, cols):
        # the diagonal of the (row node, column node) axes, moved in front of the 2 x 2 block
        return np.moveaxis(nodes[..., rows, :, cols, :].diagonal(axis1=k - 4, axis2=k - 2), -1, -3).copy()

    return band(slice(None), slice(None)), band(slice(1, None), slice(None, -1)), band(slice(None, -1), slice(1, None))


def _inv2(a):
    """Inverses of stacked 2 x 2 matrices (closed form)."""
    det = a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]
    out = np.empty_like(a)
    out[..., 0, 0], out[..., 1, 1] = a[..., 1, 1] / det, a[..., 0, 0] / det
    out[..., 0, 1], out[..., 1, 0] = -a[..., 0, 1] / det, -a[..., 1, 0] / det
    return out


def _mm2(a, b):
    """a @ b for stacked 2 x 2 matrices, written out (numpy's matmul loops slowly over tiny ones)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a, b))
    out[..., 0, 0] = a[..., 0, 0] * b[..., 0, 0] + a[..., 0, 1] * b[..., 1, 0]
    out[..., 0, 1] = a[..., 0, 0] * b[..., 0, 1] + a[..., 0, 1] * b[..., 1, 1]
    out[..., 1, 0] = a[..., 1, 0] * b[..., 0, 0] + a[..., 1, 1] * b[..., 1, 0]
    out[..., 1, 1] = a[..., 1, 0] * b[..., 0, 1] + a[..., 1, 1] * b[..., 1, 1]
    return out


def _mv2(a, x):
    """a @ x for stacked 2 x 2 matrices and 2-vectors."""
    out = np.empty(np.broadcast_shapes(a.shape[:-1], x.shape), dtype=np.result_type(a, x))
    out[..., 0] = a[..., 0, 0] * x[..., 0] + a[..., 0, 1] * x[..., 1]
    out[..., 1] = a[..., 1, 0] * x[..., 0] + a[..., 1, 1] * x[..., 1]
    return out


def block_tridiagonal_factor(diag, lower, upper):
    """The block elimination (block LDL^T / Thomas, no pivoting) of stacked block-tridiagonal
    matrices with 2 x 2 blocks: diag (..., nb, 2, 2), lower/upper (..., nb - 1, 2, 2).

    Returns (pivot_inverses, multipliers): D_k^-1 with D_0 = A_00, D_k = A_kk - L_k D_{k-1}^-1
    U_{k-1}, and m_k = L_k D_{k-1}^-1, each a list over the nb nodes. For a symmetric matrix
    (upper = lower^T) the D_k are symmetric and, by Sylvester's law of inertia, the matrix has
    as many negative eigenvalues as the D_k together.
    """
    nb = diag.shape[-3]
    inv, mult = [None] * nb, [None] * nb
    inv[0] = _inv2(diag[..., 0, :, :])
    for k in range(1, nb):
        mult[k] = _mm2(lower[..., k - 1, :, :], inv[k - 1])
        inv[k] = _inv2(diag[..., k, :, :] - _mm2(mult[k], upper[..., k - 1, :, :]))
    return inv, mult


def _mc2(a, X):
    """a @ X for stacked 2 x 2 matrices a (..., 2, 2) and 2-row blocks of columns X (..., 2, m)."""
    return a[..., :, :1] * X[..., :1, :] + a[..., :, 1:2] * X[..., 1:2, :]


def block_tridiagonal_substitute(factor, upper, rhs):
    """X of A X = rhs from :func:`block_tridiagonal_factor`'s factor of A, for a block of m
    right-hand sides rhs (..., nb, 2, m) (leading axes broadcast against the factor's): the
    columns are the last axis so that every step works on contiguous (..., 2, m) slices."""
    inv, mult = factor
    nb = len(inv)
    y = [None] * nb
    y[0] = rhs[..., 0, :, :]
    for k in range(1, nb):
        y[k] = rhs[..., k, :, :] - _mc2(mult[k], y[k - 1])
    x = [None] * nb
    x[-1] = _mc2(inv[-1], y[-1])
    for k in range(nb - 2, -1, -1):
        x[k] = _mc2(inv[k], y[k] - _mc2(upper[..., k, :, :], x[k + 1]))
    return np.stack(x, axis=-3)


def block_tridiagonal_solve(diag, lower, upper, rhs):
    """x of stacked block-tridiagonal systems with 2 x 2 blocks (block Thomas algorithm, no
    pivoting): diag (..., nb, 2, 2), lower/upper (..., nb - 1, 2, 2), rhs (..., nb, 2)."""
    return block_tridiagonal_substitute(block_tridiagonal_factor(diag, lower, upper), upper, rhs[..., None])[..., 0]


def block_tridiagonal_product(diag, lower, upper, x):
    """A x for stacked block-tridiagonal A (blocks as :func:`block_tridiagonal_factor`) and x
    (..., nb, 2)."""
    y = _mv2(diag, x)
    y[..., 1:, :] += _mv2(lower, x[..., :-1, :])
    y[..., :-1, :] += _mv2(upper, x[..., 1:, :])
    return y
