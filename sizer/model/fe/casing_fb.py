"""The engine casing with anisotropic or cross-coupled supports: the forward/backward complex form.

A support [[kxx, kxy], [kyx, kyy]] acting on (x, y) gives, in r = x + i y, the force
f = A r + B conj(r) with A = (kxx + kyy)/2 + i (kyx - kxy)/2, B = (kxx - kyy)/2 + i (kyx + kxy)/2 (a
damper the same with r'). B couples r to its conjugate, so the complex form of :mod:`.casing` (one
whirl direction) no longer holds. With z = (q, conj(q)) the equation of motion
M q'' + (C - i Omega P) q' + K q = F of :mod:`.elements` and its conjugate become one system of twice
the size, linear in z and without conjugates:

    M2 z'' + (C2 - i Omega P2) z' + K2 z = (F, conj F),
    K2 = [[K_A, K_B], [conj K_B, conj K_A]],  C2 likewise,  M2 = diag(M, M),  P2 = diag(P, -P),

K_A the springs' A parts with the rotor's own K, K_B their B parts (each spring k a a^T with its
stretch operator a). Under the synchronous unbalance q = r_f e^{i Omega t} + r_b e^{-i Omega t}, and
z's e^{i Omega t} part is (r_f, conj r_b): the first half of the response is the forward whirl, the
second the conjugate of the backward one, and D2(Omega) = K2 - Omega^2 (M2 - P2) + i Omega C2 is the
forward dynamic stiffness in both halves (the second half, conj D_b, has the gyroscopic term of
whirl at -Omega and the damper's i Omega conj C_A). So the matrices of this form are what every
analysis of the complex form already takes: the synchronous criticals solve
K2 phi = w^2 (M2 - P2) phi (real symmetric without cross-coupling; their roots are the real
model's forward and backward criticals at once), the response D2 z = (F, 0), the damped modes
(lambda^2 M2 + lambda (C2 - i Omega P2) + K2) psi = 0. With every B = 0 the halves decouple and the
second is zero: the complex form exactly. Derivation and checks: docs/structure_model.md, "The
forward/backward form"; tests/test_casing_anisotropic.py against the real-coordinate model.

Outputs: a point's orbit r(t) = r_f e^{i Omega t} + r_b e^{-i Omega t} is an ellipse with major
semi-axis |r_f| + |r_b| (the peak over a revolution), minor ||r_f| - |r_b||, forward when
|r_f| > |r_b|; a spring's force likewise (:func:`spring_halves`). The outputs here give the major
semi-axis where the complex form gives (re, im), as (major, 0), so every row and report that reads
|.|^2 reads the peak over a revolution.

Every function runs on numpy arrays and on CasADi symbols, except :func:`synchronous_criticals`
(numpy; the cross-coupled pencil is not symmetric).
"""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np

from .._math import is_symbolic, sqrt
from . import casing
from .modes import CriticalSpeed, normalise_mode, real_synchronous_roots, synchronous_eigenpairs
from .whirl import OVERDAMPED, state_matrix

#: the NLP's major semi-axis sqrt(a + e S) + sqrt(b + e S), S = a + b = |f_f|^2 + |f_b|^2, e this: the
#: exact |f_f| + |f_b| has an infinite derivative where a half vanishes (a circular orbit, f_b = 0, is
#: a kink of the peak), which IPOPT's Newton steps cannot cross; the floor makes it smooth and
#: overstates the peak by at most 2 sqrt(e) = 2e-4 of it (conservative); numpy evaluates it exactly
PEAK_FLOOR = 1e-8


def half_dofs(model) -> int:
    """The complex DOFs of one half (rotor, casing, pylon, housings): the second half starts here."""
    return model.rotor_dof_count + model.casing.dof_count


def support_parts(coefficients) -> tuple:
    """(A_K re, A_K im, B_K re, B_K im, A_C re, A_C im, B_C re, B_C im) of (kxx, kyy, kxy, kyx, cxx, cyy,
    cxy, cyx): f = A r + B conj(r) for r = x + i y."""
    kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx = coefficients
    return (0.5 * (kxx + kyy), 0.5 * (kyx - kxy), 0.5 * (kxx - kyy), 0.5 * (kyx + kxy),
            0.5 * (cxx + cyy), 0.5 * (cyx - cxy), 0.5 * (cxx - cyy), 0.5 * (cyx + cxy))


def bearing_coefficients(model, bearing, stiffness=None) -> tuple:
    """A rotor bearing's (kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx) on the casing: its per-direction
    ratios times its (design) stiffness and damper, or isotropic."""
    k = bearing.stiffness_N_per_m if stiffness is None else stiffness
    d = model.casing.directions_of(bearing.name)
    if d is None:
        return casing.direction_coefficients(k, bearing.damping_Ns_per_m)
    return d.coefficients(k, bearing.damping_Ns_per_m)


def springs(model, bearing_stiffness: dict | None = None) -> list:
    """(kind, name, operator, coefficients) of every spring of the engine: the bearings, the mounts,
    the pylon, the housings."""
    out = [("bearing", b.name, casing.bearing_operator(model, b),
            bearing_coefficients(model, b, (bearing_stiffness or {}).get(b.name))) for b in model.bearings]
    c = model.casing
    out += [("mount", m.name, casing.mount_operator(model, m), m.coefficients) for m in c.mounts]
    if c.pylon_mass_kg is not None:
        out.append(("pylon", "pylon", casing.pylon_operator(model), c.pylon_coefficients))
    out += [("housing", h.bearing, casing.housing_operator(model, h), h.coefficients) for h in c.housings]
    return out


def _nonzero(v) -> bool:
    if is_symbolic(v):
        return not ca.SX(v).is_zero()
    return bool(np.any(np.asarray(v) != 0.0))


def doubled(model, base, bearing_stiffness: dict | None = None):
    """The forward/backward system's matrices (a :class:`~.rotor.Matrices` of 2n) from the complex
    form's ``base`` (which holds the rotor and every spring's mean direct part, the real part of A):
    the springs' B parts and the imaginary parts of A (cross-coupling) added (module docstring)."""
    symbolic = is_symbolic(base.K)
    n = half_dofs(model)
    parts = [(op, support_parts(coeffs)) for _, _, op, coeffs in springs(model, bearing_stiffness)]
    imaginary = any(_nonzero(p[i]) for _, p in parts for i in (1, 3, 5, 7))
    if imaginary and symbolic:
        raise ValueError("the NLP's forward/backward form takes no cross-coupling (kxy, kyx, cxy, cyx): its "
                         "synchronous problem is then not symmetric; the real-coordinate model takes it")
    batch = () if symbolic else np.shape(base.K)[:-2]

    def zeros():
        return ca.SX(n, n) if symbolic else np.zeros(batch + (n, n), dtype=complex if imaginary else float)

    KA_im, KB, CA_im, CB = zeros(), zeros(), zeros(), zeros()
    for op, (_, aki, bkr, bki, _, aci, bcr, bci) in parts:
        for i, ai in op:
            for j, aj in op:
                at = (i, j) if symbolic else (Ellipsis, i, j)
                w = ai * aj
                KB[at] += w * (bkr + 1j * bki if imaginary else bkr)
                CB[at] += w * (bcr + 1j * bci if imaginary else bcr)
                if imaginary:
                    KA_im[at] += w * aki
                    CA_im[at] += w * aci

    def block(a, b, c, d):
        if symbolic:
            return ca.blockcat([[a, b], [c, d]])
        return np.concatenate([np.concatenate([a, b], axis=-1), np.concatenate([c, d], axis=-1)], axis=-2)

    K, C = base.K, base.C
    z = ca.SX(n, n) if symbolic else np.zeros(batch + (n, n))
    if imaginary:
        K2 = block(K + 1j * KA_im, KB, np.conj(KB), K - 1j * KA_im)
        C2 = block(C + 1j * CA_im, CB, np.conj(CB), C - 1j * CA_im)
    else:
        K2, C2 = block(K, KB, KB, K), block(C, CB, CB, C)
    return replace(base, K=K2, C=C2, M=block(base.M, z, z, base.M), P=block(base.P, z, z, -base.P),
                   backward_dof=n)


# ------------------------------------------------------------------------------------- outputs
def halves(operator: list, n: int, q_re, q_im) -> tuple:
    """((re, im) forward, (re, im) of the conjugate backward) amplitude of sum a_k q_k."""
    return casing.combine(operator, q_re, q_im), casing.combine([(k + n, a) for k, a in operator], q_re, q_im)


def major_minor(a_sq, b_sq) -> tuple:
    """(major, minor) semi-axes of the ellipse of forward and backward radii sqrt(a_sq), sqrt(b_sq)
    (smoothed in the NLP: :data:`PEAK_FLOOR`)."""
    if is_symbolic(a_sq, b_sq):
        floor = PEAK_FLOOR * (a_sq + b_sq)
        ra, rb = sqrt(a_sq + floor), sqrt(b_sq + floor)
    else:
        ra, rb = np.sqrt(a_sq), np.sqrt(b_sq)
    return ra + rb, abs(ra - rb)


def ellipse(prefix: str, forward, backward) -> dict:
    """``prefix``_re = the major semi-axis, _im = 0 (so that re^2 + im^2 is the peak squared), _sq, _minor,
    _forward_sq and _backward_sq (the circles' radii squared; forward whirl when the first is larger)."""
    a_sq = forward[0] ** 2 + forward[1] ** 2
    b_sq = backward[0] ** 2 + backward[1] ** 2
    major, minor = major_minor(a_sq, b_sq)
    return {f"{prefix}_re": major, f"{prefix}_im": 0.0 * major, f"{prefix}_sq": major**2, f"{prefix}_minor": minor,
            f"{prefix}_forward_sq": a_sq, f"{prefix}_backward_sq": b_sq}


def _mul(a, b) -> tuple:
    return a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]


def _add(a, b) -> tuple:
    return a[0] + b[0], a[1] + b[1]


def spring_halves(coefficients, omega_rad_s, forward, backward) -> tuple:
    """(forward, conjugate backward) (re, im) of a spring's force (K_c + i Omega C_c) d for the stretch
    halves (forward, conj backward): f_f = (A_K + i W A_C) s_f + (B_K + i W B_C) conj(s_b),
    conj f_b = (conj B_K + i W conj B_C) s_f + (conj A_K + i W conj A_C) conj(s_b)."""
    akr, aki, bkr, bki, acr, aci, bcr, bci = support_parts(coefficients)
    w = omega_rad_s
    c11, c12 = (akr - w * aci, aki + w * acr), (bkr - w * bci, bki + w * bcr)
    c21, c22 = (bkr + w * bci, -bki + w * bcr), (akr + w * aci, -aki + w * acr)
    return (_add(_mul(c11, forward), _mul(c12, backward)), _add(_mul(c21, forward), _mul(c22, backward)))


def bearing_outputs(model, omega_rad_s, q_re, q_im, stiffness=None) -> dict:
    """Per bearing, as :func:`.response.bearing_outputs`: the journal's orbit relative to what it sits
    on (``deflection_*``) and the force on it (``force_*``) as ellipses (:func:`ellipse`), and
    ``spring_force_re`` the spring's x force at t = 0."""
    n = half_dofs(model)
    out = {}
    for b in model.bearings:
        coeffs = bearing_coefficients(model, b, (stiffness or {}).get(b.name))
        s_f, s_b = halves(casing.bearing_operator(model, b), n, q_re, q_im)
        f_f, f_b = spring_halves(coeffs, omega_rad_s, s_f, s_b)
        k_f, k_b = spring_halves(coeffs, 0.0, s_f, s_b)
        out[b.name] = {**ellipse("deflection", s_f, s_b), **ellipse("force", f_f, f_b),
                       "spring_force_re": k_f[0] + k_b[0]}
    return out


def mount_spring_outputs(model, omega_rad_s, q_re, q_im) -> dict:
    """Per mount its spring force as an ellipse, ``rotating_*`` (:func:`ellipse`): the peak over a
    revolution where the complex form gives the rotating amplitude."""
    n = half_dofs(model)
    out = {}
    for m in model.casing.mounts:
        s_f, s_b = halves(casing.mount_operator(model, m), n, q_re, q_im)
        out[m.name] = ellipse("rotating", *spring_halves(m.coefficients, omega_rad_s, s_f, s_b))
    return out


def fan_orbit(model, fan_dof: int, q_re, q_im) -> tuple:
    """(major, 0) of the fan's orbit relative to the casing (the rub allowance's measure)."""
    e = ellipse("o", *halves(casing.fan_operator(model, fan_dof), half_dofs(model), q_re, q_im))
    return e["o_re"], e["o_im"]


def fan_tilt(model, fan_dof: int, q_re, q_im) -> tuple:
    """(major, 0) of the fan's slope over a revolution."""
    e = ellipse("o", *halves([(fan_dof + 1, 1.0)], half_dofs(model), q_re, q_im))
    return e["o_re"], e["o_im"]


def element_end_forces(model, mats, omega_rad_s, q_re, q_im) -> list:
    """As :func:`.response.element_end_forces` with the major semi-axes of shear and moment over a
    revolution in the real slots (imaginary 0): the forward half sees K_e - W^2 (M_e - P_e), the
    backward half K_e - W^2 (M_e + P_e)."""
    n = mats.backward_dof
    out = []
    w2 = omega_rad_s**2
    for e, (ke, me, pe) in enumerate(mats.element_blocks):
        ends = []
        halves_ = []
        for d, off in ((ke - w2 * (me - pe), 0), (ke - w2 * (me + pe), n)):
            sl = slice(off + 2 * e, off + 2 * e + 4)
            if getattr(d, "ndim", 2) == 3:
                halves_.append((np.einsum("sij,js->is", d, q_re[sl]), np.einsum("sij,js->is", d, q_im[sl])))
            else:
                halves_.append((d @ q_re[sl], d @ q_im[sl]))
        (fr, fi), (br, bi) = halves_
        for k in (0, 2):
            v = ellipse("v", (fr[k], fi[k]), (br[k], bi[k]))
            m = ellipse("m", (fr[k + 1], fi[k + 1]), (br[k + 1], bi[k + 1]))
            ends.append((v["v_re"], v["v_im"], m["m_re"], m["m_im"]))
        out.append(tuple(ends))
    return out


# ------------------------------------------------------------------------------------- modes (numpy)
def whirl_share(mats, mode) -> float:
    """The forward half's share of a doubled mode's kinetic energy (> 1/2: a forward whirl)."""
    n = mats.backward_dof
    M = np.asarray(mats.M[:n, :n], dtype=float)
    phi = np.asarray(mode)
    f = float(np.real(np.vdot(phi[:n], M @ phi[:n])))
    b = float(np.real(np.vdot(phi[n:], M @ phi[n:])))
    return f / (f + b) if f + b > 0 else 0.5


#: the least share of a doubled root's kinetic energy in its forward circles for it to count as a forward
#: critical speed, one the rows track and the reports call forward: a planar engine-on-mount mode has
#: about 1/2, a rotor mode on near-isotropic bearings 1 (forward) or 0 (backward); a nearly pure
#: backward whirl is excited by the forward unbalance only through the supports' anisotropy, and its
#: response is in every response row all the same
CRITICAL_FORWARD_SHARE = 0.1


def counts_forward(mats, mode) -> bool:
    """Whether a doubled root counts as a forward critical (:data:`CRITICAL_FORWARD_SHARE`)."""
    return whirl_share(mats, mode) >= CRITICAL_FORWARD_SHARE


def forward_criticals(mats, w2, modes) -> tuple:
    """(omega^2, modes) of the pencil's roots (ascending, columns) that count as forward criticals
    (:data:`CRITICAL_FORWARD_SHARE`); all of them in the complex form."""
    if not mats.forward_backward:
        return w2, modes
    keep = [j for j in range(np.size(w2)) if counts_forward(mats, modes[:, j])]
    return np.asarray(w2)[keep], modes[:, keep]


def critical_speeds(mats, ceiling_rad_s: float) -> list:
    """The :class:`~.modes.CriticalSpeed` s of the forward/backward form up to ``ceiling_rad_s``: every
    root of its (real symmetric) synchronous pencil once, forward or backward by
    :data:`CRITICAL_FORWARD_SHARE`, numbered within each."""
    w2, vecs = synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
    out, count = [], {"forward": 0, "backward": 0}
    for j in range(w2.size):
        w = float(np.sqrt(w2[j]))
        if w > ceiling_rad_s:
            break
        whirl = "forward" if counts_forward(mats, vecs[:, j]) else "backward"
        count[whirl] += 1
        out.append(CriticalSpeed(w, whirl, normalise_mode(vecs[:, j], mats.fan_dof), count[whirl]))
    return out


def synchronous_criticals(mats, ceiling_rad_s: float = np.inf) -> list:
    """[(speed [rad/s], mode, forward share)] of the synchronous pencil K2 phi = w^2 (M2 - P2) phi up
    to ``ceiling_rad_s``, ascending: every undamped synchronous critical, forward and backward (the
    real model's :func:`sizer.analysis.structure.synchronous_criticals`). Cross-coupled K2 is not
    symmetric: its near-real roots are kept."""
    B = np.asarray(mats.M, dtype=float) - np.asarray(mats.P, dtype=float)
    return [(w, v, whirl_share(mats, v)) for w, v in real_synchronous_roots(np.asarray(mats.K), B, ceiling_rad_s)]


#: a doubled mode whose forward share is within this of 1/2 whirls in a line (planar): the real-coordinate
#: model's rule (:data:`sizer.model.fe.real.system.PLANAR_TOLERANCE`, the same value; not imported: the
#: real model imports this package's rotor)
PLANAR_SHARE = 1e-6


def whirl_of(share: float) -> str:
    """The whirl of a doubled mode by its forward share (:func:`whirl_share`), the real-coordinate
    model's orbit rule (:func:`sizer.model.fe.real.describe_mode`): "forward" above 1/2, "backward"
    below, "planar" within :data:`PLANAR_SHARE` of it (a non-rotating rotor on anisotropic supports)."""
    if abs(share - 0.5) <= PLANAR_SHARE:
        return "planar"
    return "forward" if share > 0.5 else "backward"


def damped_modes(mats, spin_rad_s: float, max_frequency_rad_s: float | None = None) -> tuple:
    """(frequency, damping ratio, forward share) of the doubled system's damped modes at one spin
    (numpy), ascending in frequency: each mode once, as its root lambda with Im lambda > 0 (the pencil
    (lambda^2 M2 + lambda (C2 - i Omega P2) + K2) psi = 0 holds lambda's conjugate for the same mode,
    its z = (q, conj q) swapped), non-oscillating and overdamped roots dropped (as
    :func:`~.whirl.whirl_modes`), the full state-space problem solved (no reduced basis)."""
    K, M = np.asarray(mats.K), np.asarray(mats.M, dtype=float)
    P, C = np.asarray(mats.P, dtype=float), np.asarray(mats.C)
    n = K.shape[0]
    s, vecs = np.linalg.eig(state_matrix(K, M, P, C, float(spin_rad_s)))
    scale = max(1.0, float(np.max(np.abs(s.imag)))) if s.size else 1.0
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -s.real / np.abs(s)
    keep = (s.imag > 1e-9 * scale) & (zeta < OVERDAMPED)
    if max_frequency_rad_s is not None:
        keep &= s.imag <= max_frequency_rad_s
    idx = np.nonzero(keep)[0]
    idx = idx[np.argsort(s.imag[idx])]
    share = np.array([whirl_share(mats, vecs[:n, k]) for k in idx])
    return s.imag[idx], zeta[idx], share
