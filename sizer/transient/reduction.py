"""The blade-off event's rotor reduced to a few coordinates (Galerkin projection).

q = Phi eta, with Phi the non-rotating undamped modes of the post-fuse and of the intact rotor up
to a cut-off (at least 2 each), the static shapes K^-1 e of both under a unit force at the fan and
at each bearing with an intact (pre-fuse) stiffness (the response to the fan force and to the
fuse's stiffness change exact in the quasi-static limit) and, when speeds are given, the damped
post-fuse steady unbalance responses at those speeds; the columns are made M-orthonormal and
rotated so the post-fuse stiffness is diagonal. With steady responses in the basis every
coordinate is dynamic (the simulation's case: redline and the windmill speed); without them the
coordinates above 1.5 x the cut-off follow the dynamic ones quasi-statically (:class:`Phase`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.fe import casing
from ..model.fe import response as fe_response
from ..model.fe.rotor import RotorModel, assemble


@dataclass
class Phase:
    """The reduced equations for one support state, condensed onto the dynamic coordinates.

    eta_S = R (g_S f - k_SD eta_D): the quasi-static coordinates follow the dynamic ones and the
    force; the dynamic ones obey eta_D'' + (c - i Omega p) eta_D' - i Omega' p eta_D + k eta_D = g f.
    """

    k: np.ndarray
    g: np.ndarray
    R: np.ndarray
    k_sd: np.ndarray
    g_s: np.ndarray


@dataclass
class ReducedRotor:
    """The rotor in an M-orthonormal basis whose post-fuse stiffness is diagonal: the coordinates
    below the cut-off are dynamic, those above it (the static corrections) quasi-static."""

    basis: np.ndarray          # (n, r), columns: dynamic first, then static
    dynamic: int
    c: np.ndarray              # (d, d)
    p: np.ndarray              # (d, d)
    fused: Phase
    intact: Phase
    fan_row: np.ndarray        # (r,): where the unbalance force acts
    bearing_rows: dict         # name -> (r,): each bearing's deflection (relative to the casing on one)
    cutoff_rad_s: float
    description: str = ""
    fan_orbit_row: np.ndarray | None = None     # the fan relative to the casing (None: fan_row)
    mount_rows: dict | None = None              # on the coupled engine: each mount's stretch
    fan_tilt_row: np.ndarray | None = None      # the fan's rotation

    @property
    def modes(self) -> int:
        return self.dynamic


def _modes_below(K, M, cutoff, minimum=2):
    L = np.linalg.cholesky(M)
    Linv = np.linalg.inv(L)
    w2, v = np.linalg.eigh(Linv @ K @ Linv.T)
    keep = max(minimum, int(np.sum(w2 <= cutoff**2)))
    return Linv.T @ v[:, :min(keep, K.shape[0])]


def _phase(k_full, g, d):
    kdd, kds, ksd, kss = k_full[:d, :d], k_full[:d, d:], k_full[d:, :d], k_full[d:, d:]
    if kss.size == 0:
        return Phase(kdd, g[:d], np.zeros((0, 0)), np.zeros((0, d)), np.zeros(0))
    R = np.linalg.inv(kss)
    return Phase(kdd - kds @ R @ ksd, g[:d] - kds @ R @ g[d:], R, ksd, g[d:])


def reduce_rotor(rotor: RotorModel, cutoff_rad_s: float, response_speeds_rad_s=()) -> ReducedRotor:
    """The reduced rotor (see the module docstring).

    ``response_speeds_rad_s``: the damped post-fuse steady unbalance responses at these speeds
    (real and imaginary parts) join the basis, and then every coordinate is dynamic: the
    Galerkin projection reproduces those steady states exactly, dampers included (the
    quasi-static condensation has no damping, which matters when c Omega is comparable to k)."""
    fused = assemble(rotor)
    stiff = {b.name: b.intact_stiffness_N_per_m for b in rotor.bearings if b.intact_stiffness_N_per_m is not None}
    intact = assemble(rotor, bearing_stiffness=stiff) if stiff else fused
    K_f, K_i, M = (np.asarray(a, float) for a in (fused.K, intact.K, fused.M))
    n = K_f.shape[0]
    cols = [_modes_below(K_f, M, cutoff_rad_s)]
    n_modes = cols[0].shape[1]
    if stiff:
        cols.append(_modes_below(K_i, M, cutoff_rad_s))
    unit = np.zeros((n, 1 + len(stiff)))
    unit[fused.fan_dof, 0] = 1.0
    for j, name in enumerate(stiff):
        unit[fused.bearing_dofs[name], 1 + j] = 1.0
    cols.append(np.linalg.solve(K_f, unit))
    if stiff:
        cols.append(np.linalg.solve(K_i, unit))
    for w in response_speeds_rad_s:
        q = fe_response.solve_response(rotor, fused, float(w))
        cols.append(np.column_stack([q.real, q.imag]))
    B = np.hstack(cols)
    G = B.T @ M @ B
    lam, V = np.linalg.eigh(0.5 * (G + G.T))
    keep = lam > 1e-12 * lam.max()
    Phi = B @ (V[:, keep] / np.sqrt(lam[keep]))
    # rotate so the post-fuse stiffness is diagonal; the cut-off splits dynamic from quasi-static
    kf = Phi.T @ K_f @ Phi
    w2, U = np.linalg.eigh(0.5 * (kf + kf.T))
    Phi = Phi @ U
    d = w2.size if len(response_speeds_rad_s) else max(1, int(np.sum(w2 <= (1.5 * cutoff_rad_s) ** 2)))
    proj = lambda A: Phi.T @ np.asarray(A, float) @ Phi          # noqa: E731
    g = Phi[fused.fan_dof].copy()
    if len(response_speeds_rad_s):
        text = (f"{d} coordinates, all dynamic: {n_modes} modes up to {cutoff_rad_s:,.0f} rad/s, static shapes, "
                "steady responses at " + ", ".join(f"{w:,.1f}" for w in response_speeds_rad_s) + " rad/s")
    else:
        text = f"{d} dynamic modes up to {cutoff_rad_s:,.0f} rad/s + quasi-static correction"
    if rotor.casing is None:
        rows, fan_orbit, mounts = {name: Phi[dof].copy() for name, dof in fused.bearing_dofs.items()}, None, None
    else:       # the casing's coordinates are in the basis: the outputs are combinations of rows
        rows = {b.name: casing.operator_row(casing.bearing_operator(rotor, b), Phi) for b in rotor.bearings}
        fan_orbit = casing.operator_row(casing.fan_operator(rotor, fused.fan_dof), Phi)
        mounts = {m.name: casing.operator_row(casing.mount_operator(rotor, m), Phi) for m in rotor.casing.mounts}
    return ReducedRotor(Phi, d, proj(fused.C)[:d, :d], proj(fused.P)[:d, :d], _phase(proj(K_f), g, d),
                        _phase(proj(K_i), g, d), g, rows, float(cutoff_rad_s), text, fan_orbit, mounts,
                        Phi[fused.fan_dof + 1].copy())

