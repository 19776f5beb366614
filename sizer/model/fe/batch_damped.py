"""The damped forward-1 mode of a stack of rotors close to a nominal rotor: Newton's method from
the nominal's eigenpair, each sample checked, and the dense state-space solve for any sample the
check rejects (``sizer uncertainty``'s damping rows)."""

from __future__ import annotations

import numpy as np

from .bordered import BorderedFactor, blocks_of, bordered_product
from .damped import damped_mode_near
from .modes import synchronous_eigenpairs

#: Newton steps from the nominal rotor's damped mode before a sample goes to the dense route
DAMPED_MAX_ITERATIONS = 12
#: converged when the eigenvalue's step is below this fraction of |lambda| (the steps of a
#: converged sample stall at about 1e-12, rounding in the near-singular solve) ...
DAMPED_STEP_TOLERANCE = 1e-10
#: ... and the residual |Q(lambda) psi| below this fraction of |lambda^2 M psi| + |lambda G psi| + |K psi|
DAMPED_RESIDUAL_TOLERANCE = 1e-9
#: the mode must stay the nominal one: MAC of its displacement shape with the nominal's
DAMPED_MIN_MAC = 0.9


def _bmv(blocks, x):
    """A @ x for a stack given by its blocks (:mod:`.bordered`) and vectors x (S, n), O(n) each."""
    return bordered_product(blocks, x)


def dense_damped_modes(K, M, P, C, spin_rad_s, undamped_shapes=None, samples=None, mode: int = 0) -> np.ndarray:
    """The damped eigenvalue of forward critical ``mode`` + 1 (0: forward 1; on the coupled engine the
    rotor's first, after the engine modes) of the chosen samples of a stack by the state-space
    eigen-solve of the sizing's check (:func:`~.damped.damped_mode_near`): the mode most like each
    sample's undamped shape of that critical (``undamped_shapes`` (S, n), else solved here)."""
    spin = np.broadcast_to(np.asarray(spin_rad_s, dtype=float), (np.shape(K)[0],))
    idx = np.arange(np.shape(K)[0]) if samples is None else np.asarray(samples)
    out = np.empty(idx.size, dtype=complex)
    for j, i in enumerate(idx):
        shape = (synchronous_eigenpairs(K[i], M[i], P[i], "forward")[1][:, mode] if undamped_shapes is None
                 else np.asarray(undamped_shapes[i], dtype=float))
        out[j] = damped_mode_near(K[i], M[i], P[i], C[i], float(spin[i]), shape)[0]
    return out


def damped_modes_near_nominal(K, M, P, C, spin_rad_s, nominal_lambda, nominal_psi, undamped_shapes=None,
                              blocks: dict | None = None, mode: int = 0):
    """The damped forward-1 eigenpair of every rotor of a stack at its own spin, continued from
    the nominal rotor's: (lambda^2 M + lambda (C - i Omega P) + K) psi = 0 by Newton's method on
    the normalised problem (u^H psi = 1 with u the nominal psi), which is one block-tridiagonal
    complex solve per step: y = Q(lambda)^-1 Q'(lambda) psi, lambda <- lambda - 1 / (u^H y),
    psi <- y / (u^H y) (Ruhe's nonlinear inverse iteration).

    A sample is accepted when the step and the residual are at their tolerances and its shape
    is its undamped forward-1 mode's (``undamped_shapes``, the sizing's criterion; without them
    the nominal damped shape's), MAC >= DAMPED_MIN_MAC; any other is solved by the dense route
    (:func:`~.damped.damped_mode_near`: the state-space eigen-solve, the mode most like the
    sample's own undamped forward-1 shape), as the sizing's verification does.

    Parameters
    ----------
    K, M, P, C : stacked matrices (S, n, n)
    spin_rad_s : (S,) spin of each sample [rad/s] (the sizing's: its undamped forward-1 critical)
    nominal_lambda : the nominal rotor's damped eigenvalue sigma + i omega_d [1/s]
    nominal_psi : its displacement shape (n,)
    undamped_shapes : (S, n) each sample's undamped forward-1 mode shape, or (S, n, k) its
        forward 1..k shapes (then the mode must also be more like forward 1 than like the others),
        or None
    mode : the index of the continued mode among (S, n, k) ``undamped_shapes`` (on the coupled engine
        the rotor's first critical, after the engine modes; those count among the other shapes)
    blocks : the blocks of K, M, P, C when already at hand (:func:`~.bordered.node_blocks`; on the engine
        casing they must be given, its DOFs the border)

    Returns
    -------
    (lambda (S,) complex [1/s], dense_samples)
    """
    K, M, P, C = (np.asarray(a, dtype=float) for a in (K, M, P, C))
    S, n, _ = K.shape
    spin = np.broadcast_to(np.asarray(spin_rad_s, dtype=float), (S,))
    u = np.asarray(nominal_psi, dtype=complex) / np.vdot(nominal_psi, nominal_psi) ** 0.5
    if blocks is None:
        blocks = {name: blocks_of(A, n // 2) for name, A in (("K", K), ("M", M), ("C", C), ("P", P))}
    lam = np.full(S, complex(nominal_lambda))
    psi = np.broadcast_to(u, (S, n)).copy()
    others = None
    if undamped_shapes is not None and np.ndim(undamped_shapes) == 3:
        # forward 1 and the other tracked forward shapes: the mode must be most like forward 1
        shapes3 = np.asarray(undamped_shapes, dtype=float)
        order = [mode, *range(mode), *range(mode + 1, shapes3.shape[2])]
        others, undamped_shapes = shapes3[:, :, order[1:]], shapes3[:, :, mode]
    if undamped_shapes is not None:
        # a closer start: the sample's own undamped shape, and the nominal eigenvalue scaled to the
        # sample's critical speed (at the synchronous spin the undamped eigenvalue is i Omega)
        shapes = np.asarray(undamped_shapes, dtype=complex)
        proj = shapes @ np.conj(u)
        good = np.abs(proj) > 0.5 * np.sqrt(np.sum(np.abs(shapes) ** 2, axis=1))
        psi[good] = shapes[good] / proj[good, None]
        lam = lam * spin / abs(complex(nominal_lambda))
    done = np.zeros(S, dtype=bool)

    def pick(a, idx):
        return a if idx.size == S else a[idx]

    with np.errstate(all="ignore"):
        active = np.arange(S)
        for _ in range(DAMPED_MAX_ITERATIONS):
            la, w = lam[active], spin[active]
            l2, l1, wi = (la**2)[:, None, None, None], la[:, None, None, None], w[:, None, None, None]
            Q = tuple(l2 * pick(m, active) + l1 * (pick(c, active) - 1j * wi * pick(p, active)) + pick(k, active)
                      for k, m, c, p in zip(blocks["K"], blocks["M"], blocks["C"], blocks["P"]))
            x = psi[active]
            # Q'(lambda) psi = (2 lambda M + C - i Omega P) psi
            sub = {name: tuple(pick(b, active) for b in blocks[name]) for name in ("M", "C", "P")}
            rhs = (2.0 * la[:, None] * _bmv(sub["M"], x) + _bmv(sub["C"], x) - 1j * w[:, None] * _bmv(sub["P"], x))
            y = BorderedFactor(Q).solve(rhs[..., None])[..., 0]
            uy = y @ np.conj(u)
            step = 1.0 / uy
            lam[active] = la - step
            psi[active] = y / uy[:, None]
            converged = np.abs(step) <= DAMPED_STEP_TOLERANCE * np.abs(lam[active])
            done[active[converged]] = True
            active = active[~converged & np.isfinite(step)]
            if active.size == 0:
                break
        Mpsi, Kpsi = _bmv(blocks["M"], psi), _bmv(blocks["K"], psi)
        Gpsi = _bmv(blocks["C"], psi) - 1j * spin[:, None] * _bmv(blocks["P"], psi)
        residual = np.linalg.norm((lam**2)[:, None] * Mpsi + lam[:, None] * Gpsi + Kpsi, axis=1)
        scale = (np.abs(lam) ** 2 * np.linalg.norm(Mpsi, axis=1) + np.abs(lam) * np.linalg.norm(Gpsi, axis=1)
                 + np.linalg.norm(Kpsi, axis=1))
        ref = (np.broadcast_to(u, (S, n)) if undamped_shapes is None
               else np.asarray(undamped_shapes, dtype=float))
        psi_sq = np.sum(np.abs(psi) ** 2, axis=1)
        mac = np.abs(np.sum(np.conj(ref) * psi, axis=1)) ** 2 / (np.sum(np.abs(ref) ** 2, axis=1) * psi_sq)
        if others is not None and others.shape[2]:
            # as the dense rule picks it: no other tracked forward shape may be more like the mode
            mac_others = (np.abs(np.einsum("snj,sn->sj", others, psi)) ** 2
                          / (np.sum(others**2, axis=1) * psi_sq[:, None]))
            mac = np.where(np.all(np.nan_to_num(mac_others, nan=0.0) < mac[:, None], axis=1), mac, 0.0)
        ok = (done & np.isfinite(lam) & (residual <= DAMPED_RESIDUAL_TOLERANCE * scale) & (mac >= DAMPED_MIN_MAC)
              & (lam.imag > 0))
    bad = np.nonzero(~ok)[0]
    if bad.size:
        lam[bad] = dense_damped_modes(K, M, P, C, spin, undamped_shapes, bad)
    # without dampers the problem is -w^2 M + Omega w P + K (real symmetric) at lambda = i w:
    # the eigenvalue is imaginary, and its real part is rounding (1e-23 and less)
    undamped = ~np.any(C != 0, axis=(1, 2))
    lam[undamped] = 1j * lam[undamped].imag
    return lam, int(bad.size)
