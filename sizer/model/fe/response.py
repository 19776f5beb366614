"""Synchronous unbalance response of the FE rotor and the loads it puts on the structure.

At spin speed Omega the unbalance force m_fan * eps * Omega^2 e^{i Omega t} acts at
the fan node; the forward synchronous response q = (q_re + i q_im) e^{i Omega t} solves

    D(Omega) q = F,   D = K - Omega^2 (M - P) + i Omega C.

:func:`dynamic_stiffness_parts` gives D as real and imaginary parts so that the NLP
(CasADi has no complex numbers) writes the same equations as real ones. Every output
function below takes (q_re, q_im) and runs on numpy arrays and on CasADi symbols; the
sizing rows and the analysis use them alike.

Signs: real parts are the instant the unbalance points along +x (t = 0); positive in
the direction of the unbalance. A bearing's force on the casing is (k + i Omega c) x
at its station (the spring pulls the casing towards the journal).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .._math import sqrt, tan
from . import casing, casing_fb
from .bordered import BorderedFactor, bordered_product, node_blocks
from .elements import section_properties
from .rotor import Matrices, RotorModel


def unbalance_force_N(model: RotorModel, omega_rad_s):
    """m_fan eps Omega^2 [N] (eq. 109 of the thesis: the rotating unbalance force)."""
    return model.fan.mass_kg * model.eccentricity_m * omega_rad_s**2


def dynamic_stiffness_parts(mats: Matrices, omega_rad_s):
    """(Re D, Im D) of D = K - Omega^2 (M - P) + i Omega C."""
    return mats.K - omega_rad_s**2 * (mats.M - mats.P), omega_rad_s * mats.C


def solve_response(model: RotorModel, mats: Matrices, omega_rad_s) -> np.ndarray:
    """Complex response q [m, rad] at one speed (numpy).

    For a batch of rotors (matrices stacked (S, n, n), see :mod:`sizer.uncertainty`) the
    stacked systems are solved at once and q is returned DOF first, shape (n, S), so that
    ``q[i]`` is DOF i of every sample, as the output functions below index it.
    """
    re, im = dynamic_stiffness_parts(mats, omega_rad_s)
    D = np.asarray(re) + 1j * np.asarray(im)       # re complex: a cross-coupled forward/backward form
    force = unbalance_force_N(model, omega_rad_s)
    if D.ndim == 2:
        rhs = np.zeros(model.dof_count, dtype=complex)
        rhs[mats.fan_dof] = force
        return np.linalg.solve(D, rhs)
    rhs = np.zeros(D.shape[:-1] + (1,), dtype=complex)
    rhs[..., mats.fan_dof, 0] = force
    return np.moveaxis(np.linalg.solve(D, rhs)[..., 0], -1, 0)


def solve_responses(model: RotorModel, mats: Matrices, speeds) -> np.ndarray:
    """Complex responses q [m, rad] at each of ``speeds`` (R,), DOF first (n, R): one rotor at every
    speed, or a batch of R rotors (matrices (R, n, n), fields (R,)) each at its own speed."""
    w = np.asarray(speeds, dtype=float)
    wb = w[:, None, None]
    K, M, P, C = (np.asarray(a) for a in (mats.K, mats.M, mats.P, mats.C))
    D = K - wb**2 * (M - P) + 1j * wb * C
    rhs = np.zeros((w.size, K.shape[-1], 1), dtype=complex)
    rhs[:, mats.fan_dof, 0] = unbalance_force_N(model, w)
    return np.linalg.solve(D, rhs)[..., 0].T


def point_outputs(model: RotorModel, mats: Matrices, omega_rad_s, q_re, q_im) -> dict:
    """One speed point's outputs, what a limited quantity's expression reads: ``bearings``
    (:func:`bearing_outputs`), ``mounts`` (:func:`mount_outputs`), ``fan`` (re, im) of the fan's
    displacement (relative to the casing on one) and ``tilt`` (re, im) of its rotation. Arrays of
    speeds (R,) with responses (n, R), or a stack of rotors, give arrays."""
    bearings = bearing_outputs(model, mats, omega_rad_s, q_re, q_im)
    f = mats.fan_dof
    if model.forward_backward:      # the peaks over a revolution as (major, 0)
        fan, tilt = casing_fb.fan_orbit(model, f, q_re, q_im), casing_fb.fan_tilt(model, f, q_re, q_im)
    else:
        fan, tilt = casing.fan_relative(model, f, q_re, q_im), (q_re[f + 1], q_im[f + 1])
    return {"bearings": bearings, "mounts": mount_outputs(model, bearings, omega_rad_s, q_re, q_im),
            "fan": fan, "tilt": tilt}


def response_amplitudes(model: RotorModel, mats: Matrices, speeds, q=None, *, values) -> dict:
    """The steady response's amplitudes at each of ``speeds`` (see :func:`solve_responses`), by
    quantity: ``values(outputs)`` gives {name: value} at the :func:`point_outputs` of every speed at
    once (the analyses pass the registered quantities', :func:`sizer.quantities.point_values`: the
    fan's orbit and tilt, each bearing's force and orbit, each mount's peak load, ...). ``q`` (n, R):
    the responses, when already solved (a stack of R rotors at one common speed may then give
    ``speeds`` as a scalar)."""
    w = np.asarray(speeds, dtype=float)
    if q is None:
        q = solve_responses(model, mats, w)
    out = values(point_outputs(model, mats, w, q.real, q.imag))
    return {k: np.broadcast_to(np.asarray(v, dtype=float), q.shape[1:]).copy() for k, v in out.items()}


#: a banded solution whose residual |D q - F| exceeds this fraction of |D| |q| + |F| is
#: solved again densely (partial pivoting)
BANDED_RESIDUAL_TOLERANCE = 1e-10


def banded_responses(model: RotorModel, mats: Matrices, speeds, blocks: dict | None = None) -> list:
    """The forward synchronous unbalance response of a stack of rotors (matrices (S, n, n)) at
    several speeds at once: the same equations as :func:`solve_response`, solved with the
    rotor's block-tridiagonal structure (each beam element couples two neighbouring nodes; a
    node's (r, phi) is a 2 x 2 block) and, on the engine casing, its DOFs as a border (the Schur
    complement of :mod:`.bordered`), so a solve costs O(n) instead of O(n^3).

    speeds : (W,) the same speeds for every rotor, or (W, S) a speed per rotor at each of W points
    blocks : the stack's :func:`node_blocks`, when already made

    The block elimination does not pivot; each solution's residual is checked and any sample
    above BANDED_RESIDUAL_TOLERANCE is re-solved densely. Returns one q per speed, DOF first,
    shape (n, S), as :func:`solve_response` returns it for a stack.
    """
    if mats.forward_backward:
        # the forward/backward form repeats the rotor's nodes in its second half: no bordered structure
        w = np.asarray(speeds, dtype=float)
        return ([solve_response(model, mats, float(wi)) for wi in w] if w.ndim == 1
                else [solve_responses(model, mats, wi) for wi in w])
    n = mats.K.shape[-1]
    nbk = blocks if blocks is not None else node_blocks(mats)
    S = np.shape(nbk["K"][0])[0]
    w = np.asarray(speeds, dtype=float)
    per_sample = w.ndim == 2
    W = w.shape[0]
    wb = w.reshape((W, S if per_sample else 1, 1, 1, 1))
    # the blocks of D = K - w^2 (M - P) + i w C at every speed (a linear combination of blocks is the
    # blocks of the combination, the border's parts too)
    d_blocks = []
    for parts in zip(*(nbk[name] for name in ("K", "M", "P", "C"))):
        re, im = dynamic_stiffness_parts(Matrices(*parts, mats.fan_dof, mats.bearing_dofs), wb)
        d_blocks.append(re + 1j * im)
    force = np.broadcast_to(unbalance_force_N(model, w if per_sample else w.reshape(-1, 1)), (W, S))
    rhs = np.zeros((W, S, n), dtype=complex)
    rhs[..., mats.fan_dof] = force
    x = BorderedFactor(tuple(d_blocks)).solve(rhs[..., None])[..., 0]
    r = bordered_product(d_blocks, x) - rhs       # the residual check
    # |D| by its diagonal node blocks (and the casing's corner): the largest entries of a stiffness
    scale = np.abs(d_blocks[0]).max(axis=(-3, -2, -1))
    if len(d_blocks) == 6:
        scale = np.maximum(scale, np.abs(d_blocks[5]).max(axis=(-3, -2, -1)))
    scale = scale * np.abs(x).max(axis=-1) + np.abs(force)
    bad = np.abs(r).max(axis=-1) > BANDED_RESIDUAL_TOLERANCE * scale
    for i, k in zip(*np.nonzero(bad | ~np.isfinite(x).all(axis=-1))):
        one = Matrices(*(np.asarray(a)[k] for a in (mats.K, mats.M, mats.P, mats.C)), mats.fan_dof,
                       mats.bearing_dofs, casing_dof=mats.casing_dof)
        sample = _sample_model(model, k)
        x[i, k] = solve_response(sample, one, float(w[i, k] if per_sample else w[i]))
    return [np.moveaxis(x[i], -1, 0) for i in range(W)]


def _sample_model(model: RotorModel, k: int) -> RotorModel:
    """Sample k of a batch of rotors (for the unbalance force of a dense re-solve)."""
    fan = model.fan

    def pick(v):
        return v[k] if np.ndim(v) else v

    disks = tuple(replace(d, mass_kg=pick(d.mass_kg)) if d.name == fan.name else d for d in model.disks)
    return replace(model, disks=disks, eccentricity_m=pick(model.eccentricity_m))


def response_residual(model: RotorModel, mats: Matrices, omega_rad_s, q_re, q_im):
    """D q - F split in real and imaginary parts (the NLP's equality rows)."""
    re, im = dynamic_stiffness_parts(mats, omega_rad_s)
    f = unbalance_force_N(model, omega_rad_s)
    r_re = re @ q_re - im @ q_im
    r_im = re @ q_im + im @ q_re
    r_re[mats.fan_dof] -= f
    return r_re, r_im


def bearing_outputs(model: RotorModel, mats: Matrices, omega_rad_s, q_re, q_im, stiffness=None) -> dict:
    """Per bearing: deflection and force (real part, squared amplitude) [m, N].

    force = (k + i Omega c) x; its amplitude is |k + i Omega c| |x|. On a casing
    (:mod:`.casing`) x is the journal's motion relative to its casing station; with anisotropic
    supports (:mod:`.casing_fb`) the orbit and the force are ellipses, their peaks in the _re slots.
    """
    if model.forward_backward:
        return casing_fb.bearing_outputs(model, omega_rad_s, q_re, q_im, stiffness)
    out = {}
    for b in model.bearings:
        i = mats.bearing_dofs[b.name]
        k = (stiffness or {}).get(b.name, b.stiffness_N_per_m)
        c = b.damping_Ns_per_m
        if model.casing is None:
            x_re, x_im = q_re[i], q_im[i]
        else:       # the journal relative to its casing station
            x_re, x_im = casing.combine(casing.bearing_operator(model, b), q_re, q_im)
        f_re = k * x_re - omega_rad_s * c * x_im
        f_im = k * x_im + omega_rad_s * c * x_re
        out[b.name] = {
            "deflection_re": x_re, "deflection_im": x_im, "deflection_sq": x_re**2 + x_im**2,
            "force_re": f_re, "force_im": f_im, "force_sq": f_re**2 + f_im**2,
            "spring_force_re": k * x_re,
        }
    return out


def static_mount_loads(model: RotorModel) -> dict:
    """The static part of each mount's load [N]: the weight at the centre of gravity and the thrust
    link at the thrust point, balanced about the two mounts (thesis eqs. 134-135 without the rotor
    terms); the same on rigid ground and on the coupled engine (steady loads)."""
    g = model.mounts
    z_f, z_r = model.point_z(g.front), model.point_z(g.rear)
    z_cg, z_t = model.point_z(g.centre_of_gravity), model.point_z(g.thrust_point)
    base = z_f - z_r
    weight = g.engine_mass_kg * g.gravity_m_per_s2
    tan_theta = tan(g.thrust_angle_rad)
    return {"front": (weight * (z_cg - z_r) - g.net_thrust_N * ((z_t - z_r) * tan_theta + g.thrust_offset_m)) / base,
            "rear": (weight * (z_f - z_cg) + g.net_thrust_N * (g.thrust_offset_m - (z_f - z_t) * tan_theta)) / base}


def mount_outputs(model: RotorModel, bearings: dict, omega_rad_s=None, q_re=None, q_im=None) -> dict:
    """Engine-mount loads from the casing's free body (thesis eqs. 130-135 generalised).

    The rotating part: the bearing forces f_b at z_b, balanced about the rear and the
    front mount. The static part: :func:`static_mount_loads`. Returns per mount the
    rotating real and imaginary parts, its squared amplitude and the static load [N].

    On a casing (:mod:`.casing`) the rotating part is each mount's own spring force at the response
    (``omega_rad_s``, ``q_re``, ``q_im`` needed), the static part the free body's (steady loads).
    """
    static = static_mount_loads(model)
    if model.casing is not None:
        if q_re is None:
            raise ValueError("the mount loads on a casing need the response (omega_rad_s, q_re, q_im)")
        springs = (casing_fb if model.forward_backward else casing).mount_spring_outputs(model, omega_rad_s, q_re, q_im)
        return {name: {**f, "static": static.get(name, 0.0)} for name, f in springs.items()}
    g = model.mounts
    z_f, z_r = model.point_z(g.front), model.point_z(g.rear)
    base = z_f - z_r
    z = model.station_z()
    sum_front_re = sum_front_im = sum_rear_re = sum_rear_im = 0.0
    for b in model.bearings:
        zb = z[b.station]
        f = bearings[b.name]
        sum_front_re = sum_front_re + f["force_re"] * (zb - z_r)
        sum_front_im = sum_front_im + f["force_im"] * (zb - z_r)
        sum_rear_re = sum_rear_re + f["force_re"] * (zb - z_f)
        sum_rear_im = sum_rear_im + f["force_im"] * (zb - z_f)
    front_re, front_im = -sum_front_re / base, -sum_front_im / base
    rear_re, rear_im = sum_rear_re / base, sum_rear_im / base
    return {
        "front": {"rotating_re": front_re, "rotating_im": front_im, "rotating_sq": front_re**2 + front_im**2,
                  "static": static["front"]},
        "rear": {"rotating_re": rear_re, "rotating_im": rear_im, "rotating_sq": rear_re**2 + rear_im**2,
                 "static": static["rear"]},
    }


def element_end_forces(model: RotorModel, mats: Matrices, omega_rad_s, q_re, q_im):
    """Shear and bending moment at both ends of every element (real, imaginary parts).

    f_e = (K_e - Omega^2 (M_e - P_e)) q_e are the nodal forces that hold element e in
    its whirling shape (its own inertia included), so the internal shear and moment
    at its ends are f_e[0], f_e[1] (left) and f_e[2], f_e[3] (right), up to sign.

    Returns
    -------
    list per element of (shear_re, shear_im, moment_re, moment_im) pairs at the
    (left, right) ends: ``[((V_re, V_im, M_re, M_im), (V_re, V_im, M_re, M_im)), ...]``; in the
    forward/backward form the peaks over a revolution (:func:`.casing_fb.element_end_forces`)
    """
    if mats.forward_backward:
        return casing_fb.element_end_forces(model, mats, omega_rad_s, q_re, q_im)
    out = []
    dynamic = {}     # the elements of a segment share their matrices: one D_e per segment
    for e, (ke, me, pe) in enumerate(mats.element_blocks):
        de = dynamic.get(id(ke))
        if de is None:
            de = dynamic[id(ke)] = ke - omega_rad_s**2 * (me - pe)
        sl = slice(2 * e, 2 * e + 4)
        if getattr(de, "ndim", 2) == 3:       # a batch of rotors: D_e (S, 4, 4), q (n, S)
            f_re = np.einsum("sij,js->is", de, q_re[sl])
            f_im = np.einsum("sij,js->is", de, q_im[sl])
        else:
            f_re = de @ q_re[sl]
            f_im = de @ q_im[sl]
        out.append(((f_re[0], f_im[0], f_re[1], f_im[1]), (f_re[2], f_im[2], f_re[3], f_im[3])))
    return out


def von_mises_squared(moment_sq, torque_Nm, inner_radius_m, outer_radius_m):
    """sigma_vM^2 = (M R_o / I)^2 + 3 (T R_o / J)^2 at the outer fibre, J = 2 I [Pa^2].

    Under synchronous whirl the bending moment is steady in the rotating shaft, so the
    outer fibre sees the amplitude |M| as a steady stress together with the torque.
    """
    _, inertia = section_properties(inner_radius_m, outer_radius_m)
    c_sq = (outer_radius_m / inertia) ** 2
    return (moment_sq + 0.75 * torque_Nm**2) * c_sq


def stress_outputs(model: RotorModel, mats: Matrices, omega_rad_s, q_re, q_im) -> list:
    """Per element end: (segment index, element index, end, moment_sq, shear_sq, von_mises_sq)."""
    seg_of = model.element_segments()
    rows = []
    for e, ends in enumerate(element_end_forces(model, mats, omega_rad_s, q_re, q_im)):
        s = model.segments[seg_of[e]]
        torque = model.lp_shaft_torque_Nm if s.carries_torque else 0.0
        for end, (v_re, v_im, m_re, m_im) in enumerate(ends):
            m_sq = m_re**2 + m_im**2
            rows.append((seg_of[e], e, end, m_sq, v_re**2 + v_im**2,
                         von_mises_squared(m_sq, torque, s.inner_radius_m, s.outer_radius_m)))
    return rows


def amplitude(sq):
    """sqrt of a squared amplitude (for reports; the NLP compares squares)."""
    return sqrt(sq)
