"""The FE sizing NLP: the rotor's eigenpairs and its response are NLP variables.

Decision variables (all scaled to order one):

* the design variables d (divided by the layout's values);
* t, the epigraph of a peak-load objective (peak / the layout design's peak);
* for each tracked forward critical speed j: s_j = omega_j / omega_redline and the mode
  shape phi_j, with (K - (s_j omega_redline)^2 (M - P)) phi_j = 0 and phi_j' phi_j / n = 1;
  the same on the intact front support where the set checks the intact state;
* the redline response q = q_re + i q_im, with (K - Omega^2 (M - P) + i Omega C) q = F.

So every equation is sparse and polynomial in the variables: no eigen-solve and no
linear solve inside the NLP, and exact derivatives from CasADi. Every layout parameter
that is not a design variable, and every limit, is an entry of the parameter vector p,
so one NLP serves a whole what-if sweep (warm starts) and d objective / d limit is the
gradient of the Lagrangian with respect to p.

Which eigenpair a tracked variable converges to is not enforced by the equations: the
optimum is verified by a dense eigen-solve (:mod:`sizer.sizing.fe_verify`).
"""

from __future__ import annotations

import copy
import itertools
import time
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ..constraints import ConstraintSet
from ..design import apply_design
from ..model.fe import modes as fe_modes
from ..model.fe import response as fe_response
from ..model.fe.rotor import MountLayout, Point, RotorModel, assemble
from .fe_rows import (Branch, FEContext, build_rows, crossed_criticals, exclusion_bands, objective_residuals, objective_value,
                      tracked_counts)
from .problem import IPOPT_OPTIONS, WARM_START_OPTIONS, RawSolution
from .. import _interrupt
from .._counts import WINDMILL_GRID

#: a converging FE solve takes 20-110 iterations; one that runs past 200 is a start that failed
WINDMILL_CHECK_POINTS = 61

FE_IPOPT_OPTIONS = dict(IPOPT_OPTIONS, **{"ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-9,
                                          # the monotone barrier: on the eight shipped cases it finds
                                          # every optimum the adaptive one does and two more (one
                                          # the adaptive strategy called infeasible), in 20 % less
                                          # time; from a stale optimum after the transient factors
                                          # move it converges in 76 iterations where the adaptive
                                          # one regularised through 200 (11 s against 0.4 s)
                                          "ipopt.mu_strategy": "monotone", "ipopt.max_iter": 200,
                                          # AMD ordering: METIS (the default choice) fills in badly when
                                          # IPOPT regularises a hard start (36 s against 2 s for 200
                                          # iterations on NSA-1HPT with windmill blocks)
                                          "ipopt.mumps_pivot_order": 0})
#: warm starts begin near the solution: a monotone barrier from a small mu
FE_WARM_OPTIONS = dict(WARM_START_OPTIONS, **{"ipopt.mu_strategy": "monotone"})
PEAK_OBJECTIVES = ("peak_mount_load", "peak_bearing_load")


# ------------------------------------------------------------------------------ the rotor as parameters
def rotor_leaves(rotor: RotorModel) -> list[tuple[str, float]]:
    """Every numeric field of the rotor as (path, value): what p holds besides the limits."""
    out = [("eccentricity_m", rotor.eccentricity_m), ("operating_speed_rad_s", rotor.operating_speed_rad_s),
           ("lp_shaft_torque_Nm", rotor.lp_shaft_torque_Nm)]
    for i, s in enumerate(rotor.segments):
        out += [(f"segments.{i}.{f}", getattr(s, f)) for f in ("length_m", "inner_radius_m", "outer_radius_m",
                                                             "youngs_modulus_Pa", "poisson_ratio",
                                                             "density_kg_per_m3")]
    for i, d in enumerate(rotor.disks):
        out += [(f"disks.{i}.{f}", getattr(d, f)) for f in ("mass_kg", "polar_inertia_kg_m2",
                                                          "transverse_inertia_kg_m2")]
    for i, b in enumerate(rotor.bearings):
        out += [(f"bearings.{i}.stiffness_N_per_m", b.stiffness_N_per_m),
                (f"bearings.{i}.damping_Ns_per_m", b.damping_Ns_per_m)]
        if b.intact_stiffness_N_per_m is not None:
            out.append((f"bearings.{i}.intact_stiffness_N_per_m", b.intact_stiffness_N_per_m))
    g = rotor.mounts
    for name in ("front", "rear", "centre_of_gravity", "thrust_point"):
        out.append((f"mounts.{name}.offset_m", getattr(g, name).offset_m))
    out += [(f"mounts.{f}", getattr(g, f)) for f in ("thrust_offset_m", "thrust_angle_rad", "net_thrust_N",
                                                     "engine_mass_kg", "gravity_m_per_s2")]
    return [(k, v) for k, v in out]


def rotor_with_leaves(rotor: RotorModel, values: dict) -> RotorModel:
    """``rotor`` with the fields named in ``values`` (paths of :func:`rotor_leaves`) replaced."""
    segs = [replace(s, **{f: values.get(f"segments.{i}.{f}", getattr(s, f))
                          for f in ("length_m", "inner_radius_m", "outer_radius_m", "youngs_modulus_Pa",
                                    "poisson_ratio", "density_kg_per_m3")}) for i, s in enumerate(rotor.segments)]
    disks = [replace(d, **{f: values.get(f"disks.{i}.{f}", getattr(d, f))
                           for f in ("mass_kg", "polar_inertia_kg_m2", "transverse_inertia_kg_m2")})
             for i, d in enumerate(rotor.disks)]
    bearings = []
    for i, b in enumerate(rotor.bearings):
        intact = b.intact_stiffness_N_per_m
        if intact is not None:
            intact = values.get(f"bearings.{i}.intact_stiffness_N_per_m", intact)
        bearings.append(replace(b, stiffness_N_per_m=values.get(f"bearings.{i}.stiffness_N_per_m", b.stiffness_N_per_m),
                                damping_Ns_per_m=values.get(f"bearings.{i}.damping_Ns_per_m", b.damping_Ns_per_m),
                                intact_stiffness_N_per_m=intact))
    g = rotor.mounts
    points = {n: Point(getattr(g, n).station, values.get(f"mounts.{n}.offset_m", getattr(g, n).offset_m))
              for n in ("front", "rear", "centre_of_gravity", "thrust_point")}
    mounts = MountLayout(**points, **{f: values.get(f"mounts.{f}", getattr(g, f))
                                      for f in ("thrust_offset_m", "thrust_angle_rad", "net_thrust_N",
                                                "engine_mass_kg", "gravity_m_per_s2")})
    return replace(rotor, segments=tuple(segs), disks=tuple(disks), bearings=tuple(bearings), mounts=mounts,
                   **{f: values.get(f, getattr(rotor, f)) for f in ("eccentricity_m", "operating_speed_rad_s",
                                                                    "lp_shaft_torque_Nm")})


def topology_key(rotor: RotorModel) -> tuple:
    """What fixes the NLP's shape on the rotor side."""
    return (rotor.theory, tuple((s.name, s.elements, s.carries_torque) for s in rotor.segments),
            tuple((d.name, d.station) for d in rotor.disks),
            tuple((b.name, b.station, b.intact_stiffness_N_per_m is not None) for b in rotor.bearings),
            tuple(getattr(rotor.mounts, n).station for n in ("front", "rear", "centre_of_gravity", "thrust_point")))


def intact_stiffness(rotor: RotorModel) -> dict:
    return {b.name: b.intact_stiffness_N_per_m for b in rotor.bearings if b.intact_stiffness_N_per_m is not None}


# ------------------------------------------------------------------------------ solve-time parameters
def solve_parameters(architecture, constraints: ConstraintSet, rows) -> dict:
    """Limits and other solve-time inputs by parameter name [SI]."""
    rotor = architecture.rotor
    out = {}
    lim = constraints.limits
    st = constraints.strength
    crit = constraints.critical_speed
    out.update({k: float(v) for k, v in lim.items()})
    out.update({k: float(v) for k, v in st.items()})
    out.setdefault("over_torque_factor", 1.0)
    if "max_fraction_of_redline" in crit:
        out["max_fraction_of_redline"] = float(crit["max_fraction_of_redline"])
    if "min_damping_ratio" in crit:
        out["min_damping_ratio"] = float(crit["min_damping_ratio"])
    if crit.get("api684_margin"):
        out["api684_margin"] = 0.0          # the row compares separation minus API 684's margin with 0
    band = crit.get("windmill_band_rad_s", [1.0, 1.0])
    out["windmill_low_rad_s"], out["windmill_high_rad_s"] = float(band[0]), float(band[1])
    out["windmill_separation"] = float(crit.get("windmill_separation", 0.0))
    for i, (lo, hi) in enumerate(exclusion_bands(constraints)):
        out[f"band_{i}_low"], out[f"band_{i}_high"] = float(lo), float(hi)
    margin = float(crit.get("intact_margin", 0.0))
    redline = float(rotor.operating_speed_rad_s)
    idle = architecture.idle_speed_rad_s
    if idle is not None:
        out["intact_low"] = float(idle) * (1.0 - margin) / redline
    out["intact_high"] = 1.0 + margin
    for i, s in enumerate(rotor.segments):
        out[f"bore_{i}"] = float(s.outer_radius_m)
        out[f"wall_scale_{i}"] = float(s.outer_radius_m - s.inner_radius_m)
    if constraints.windmill_limits:
        out.update({f"windmill.{k}": float(v) for k, v in constraints.windmill_limits.items()})
        for i, w in enumerate(np.linspace(float(band[0]), float(band[1]), WINDMILL_GRID)):
            out[f"windmill_grid_{i}"] = float(w)
    for k, v in constraints.transient_limits.items():
        out[f"transient.{k}"] = float(v)
        out[f"transient_beta.{k}"] = 1.0
    return out


#: structural loss factor of the response at a crossed critical in the transient surrogate: the
#: response stays finite on an undamped rotor (the surrogate's factor absorbs the difference)
CROSSING_LOSS_FACTOR = 1e-2


def lossy_response(model, mats, omega, loss_factor) -> np.ndarray:
    """The synchronous response with structural damping: (K (1 + i eta) - omega^2 (M - P) +
    i omega C) q = F (numpy)."""
    re, im = fe_response.dynamic_stiffness_parts(mats, omega)
    rhs = np.zeros(model.dof_count, dtype=complex)
    rhs[mats.fan_dof] = fe_response.unbalance_force_N(model, omega)
    return np.linalg.solve(np.asarray(re, float) + 1j * (np.asarray(im, float) + loss_factor * np.asarray(mats.K,
                                                                                                      float)), rhs)


def lossy_residual(model, mats, omega, q_re, q_im, loss_factor):
    """D q - F with D = K (1 + i eta) - omega^2 (M - P) + i omega C, in real and imaginary parts."""
    r_re, r_im = fe_response.response_residual(model, mats, omega, q_re, q_im)
    return r_re - loss_factor * (mats.K @ q_im), r_im + loss_factor * (mats.K @ q_re)


def windmill_grid(params) -> list:
    """The windmill speeds of the NLP, from the parameters."""
    return [params[f"windmill_grid_{i}"] for i in range(WINDMILL_GRID) if f"windmill_grid_{i}" in params]


# ------------------------------------------------------------------------------ numbers at a design
@dataclass
class DesignState:
    """A design evaluated with numpy: rotor, matrices, ordered forward criticals and modes, response."""

    rotor: RotorModel
    mats: object
    forward: np.ndarray          # s_j ascending
    forward_modes: np.ndarray    # (n, k)
    intact: np.ndarray
    intact_modes: np.ndarray
    q: np.ndarray
    ctx: FEContext
    damped_mode: tuple = None        # (lambda, psi) of the damped forward-1 mode, when the spec asks


@dataclass(frozen=True)
class EvalSpec:
    """What an NLP's rows need from a dense evaluation beyond the common set."""

    crossed: tuple                   # crossed criticals (1-based) of the transient surrogate
    damped_modes: int                # 1: the damped forward-1 eigenpair


#: the last few dense evaluations on a layout's own rotor (a sweep over limits evaluates the same
#: layout design at every point, a sizing at each branch)
_EVALUATIONS: dict = {}
_EVALUATIONS_KEPT = 16


def evaluate_design(architecture, variables, design: dict, params: dict, rotor: RotorModel | None = None,
                    max_modes: int = 8, spec: "EvalSpec | None" = None) -> DesignState:
    """Everything the rows need at ``design``, by dense numpy solves (no NLP variables).

    spec : what an NLP's rows need beyond the common set (:attr:`FESizingNLP.eval_spec`): the
        responses at the crossed criticals (with structural damping) and the damped forward-1
        eigenpair

    On the layout's own rotor the numbers are kept for a repeated (rotor, design, windmill grid,
    spec): the state comes back with this call's ``params`` (the rows read their limits there)."""
    base = rotor if rotor is not None else architecture.rotor
    values = {k: design[k] for k in (v.name for v in variables) if k in design}
    key = None
    if rotor is None:
        key = (id(base), tuple(v.name for v in variables), tuple(values.items()), tuple(windmill_grid(params)),
               max_modes, spec)
        kept = _EVALUATIONS.get(key)
        if kept is not None and kept[0] is base:
            return _with_params(kept[1], params)
    state = _evaluate(base, variables, values, design, params, max_modes, spec)
    if key is not None:
        if len(_EVALUATIONS) >= _EVALUATIONS_KEPT:
            _EVALUATIONS.pop(next(iter(_EVALUATIONS)))
        _EVALUATIONS[key] = (base, state)
    return state


def _with_params(state: DesignState, params: dict) -> DesignState:
    ctx = copy.copy(state.ctx)          # the outputs stay; only the limits read from params change
    ctx.params = params
    return replace(state, ctx=ctx)


def _evaluate(base, variables, values, design, params, max_modes, spec) -> DesignState:
    r = apply_design(base, variables, values)
    mats = assemble(r)
    omega = float(r.operating_speed_rad_s)
    w2, modes = fe_modes.synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
    fwd = np.sqrt(w2[:max_modes]) / omega
    intact = np.array([])
    intact_modes = np.zeros((mats.K.shape[0], 0))
    stiff = intact_stiffness(r)
    if stiff:
        mats_i = assemble(r, bearing_stiffness=stiff)
        wi2, intact_modes = fe_modes.synchronous_eigenpairs(mats_i.K, mats_i.M, mats_i.P, "forward")
        intact = np.sqrt(wi2[:max_modes]) / omega
        intact_modes = intact_modes[:, :max_modes]
    q = fe_response.solve_response(r, mats, omega)
    wind = []
    for w in windmill_grid(params):
        qw = fe_response.solve_response(r, mats, w)
        wind.append((w, qw.real, qw.imag))
    cross, damped_mode, dm = [], None, None
    if spec and spec.crossed:
        for j in spec.crossed:
            w = float(fwd[j - 1] * omega)
            qc = lossy_response(r, mats, w, CROSSING_LOSS_FACTOR)
            cross.append((w, qc.real, qc.imag))
    if spec and spec.damped_modes:
        lam, psi = fe_modes.damped_mode_near(mats.K, mats.M, mats.P, mats.C, float(fwd[0] * omega), modes[:, 0])
        damped_mode, dm = (lam.real, lam.imag), (lam, psi)
    ctx = FEContext(r, mats, omega, q.real, q.imag, list(fwd), list(intact), params, design, wind,
                    [modes[:, j] for j in range(min(max_modes, modes.shape[1]))], cross, damped_mode)
    return DesignState(r, mats, fwd, modes[:, :max_modes], intact, intact_modes, q, ctx, dm)


# ------------------------------------------------------------------------------ robust backoffs
BACKOFF_PREFIX = "backoff."


def backoff_name(row) -> str:
    """The solve-time parameter that moves ``row``'s limit (robust sizing; 0 otherwise)."""
    return BACKOFF_PREFIX + row.name


def backed_off(params: dict, row) -> dict:
    """``params`` with ``row``'s limit moved by its backoff b: U - b (upper), L + b (lower)."""
    name = backoff_name(row)
    if not row.limit_key or name not in params:
        return params
    out = dict(params)
    b = params[name]
    out[row.param] = params[row.param] - b if row.kind == "upper" else params[row.param] + b
    return out


# ------------------------------------------------------------------------------ the NLP
def _pow2(values) -> np.ndarray:
    """Scales rounded to powers of two: layouts of one topology and similar size share an NLP."""
    v = np.abs(np.asarray(values, dtype=float))
    return np.where(v > 0, 2.0 ** np.round(np.log2(np.where(v > 0, v, 1.0))), 1.0)


def nlp_scales(architecture) -> dict:
    """Variable, row and DOF scales of the NLP, from the layout design (rounded to powers of two)."""
    ref = architecture.rotor
    variables = architecture.variables("fe")
    baseline = architecture.design("fe")
    var_scale = _pow2([abs(float(baseline[v.name])) or v.scale for v in variables])
    mats0 = assemble(ref)
    k_diag = _pow2(np.abs(np.diag(mats0.K)))
    ell = float(_pow2([sum(float(s.length_m) for s in ref.segments) / sum(s.elements for s in ref.segments)])[0])
    n = ref.dof_count
    dof_scale = np.tile([1.0, 1.0 / ell], n // 2)
    q_ref = float(_pow2([float(ref.eccentricity_m)])[0])
    return {"var": var_scale, "k_diag": k_diag, "dof": dof_scale, "q": q_ref * dof_scale}


def structure_key(architecture, constraints: ConstraintSet, branch: Branch, damped: bool) -> tuple:
    scales = nlp_scales(architecture)
    return ("fe", topology_key(architecture.rotor), tuple(v.name for v in architecture.variables("fe")),
            constraints.objective, tuple(sorted(constraints.limits)), tuple(sorted(constraints.strength)),
            tuple(sorted(constraints.critical_speed)), tuple(sorted(constraints.windmill_limits)),
            tuple(sorted(constraints.transient_limits)), branch, damped,
            tuple(tuple(np.round(np.log2(v)).astype(int)) for v in scales.values()))


class FESizingNLP:
    """The FE sizing NLP for one layout topology, constraint structure and branch.

    Parameters
    ----------
    architecture : the layout whose design scales the variables and whose topology is fixed
    constraints : the set whose rows (not limits) fix the structure
    branch : how many criticals lie below each band edge (see :class:`~.fe_rows.Branch`)
    damped : whether the response has an imaginary part (some damper non-zero or free)
    """

    model = "fe"

    def __init__(self, architecture, constraints: ConstraintSet, branch: Branch, damped: bool):
        built = time.perf_counter()
        #: seconds spent building this NLP's expressions and its solvers (``solver.timings``)
        self.build_time_s = 0.0
        self.key = structure_key(architecture, constraints, branch, damped)
        self.branch = branch
        self.damped = damped
        self.objective = constraints.objective
        self.constraints = constraints
        self.variables = architecture.variables("fe")
        self.names = [v.name for v in self.variables]
        ref = architecture.rotor
        self.reference_rotor = ref
        self.rows = build_rows(constraints, ref, branch, architecture.name)
        self.n_fwd, self.n_intact = tracked_counts(constraints, branch)
        n = ref.dof_count
        self.n = n
        self.leaf_names = [k for k, _ in rotor_leaves(ref)]
        params0 = solve_parameters(architecture, constraints, self.rows)
        # a per-row backoff (0 unless a robust sizing sets it, see sizer.uncertainty.robust): the
        # row's limit moves by it, U - b for an upper limit, L + b for a lower one (row units)
        self.backoff_names = [backoff_name(row) for row in self.rows if row.limit_key]
        self.param_names = sorted(params0) + ["objective_scale"] + self.backoff_names
        self.p_names = self.leaf_names + self.param_names
        self.peak = self.objective in PEAK_OBJECTIVES
        scales = nlp_scales(architecture)
        self.var_scale, self.k_diag, self.dof_scale, self.q_scale = (scales[k] for k in ("var", "k_diag", "dof", "q"))

        # ---- symbols
        nd = self.nd = len(self.variables)
        x_parts = [ca.SX.sym("d", nd)]
        if self.peak:
            x_parts.append(ca.SX.sym("t", 1))
        s_f = [ca.SX.sym(f"s{j}") for j in range(self.n_fwd)]
        phi_f = [ca.SX.sym(f"phi{j}", n) for j in range(self.n_fwd)]
        s_i = [ca.SX.sym(f"si{j}") for j in range(self.n_intact)]
        phi_i = [ca.SX.sym(f"phii{j}", n) for j in range(self.n_intact)]
        for s, ph in zip(s_f + s_i, phi_f + phi_i):
            x_parts += [s, ph]
        q_re = ca.SX.sym("q_re", n)
        x_parts.append(q_re)
        q_im = ca.SX.sym("q_im", n) if damped else None
        if damped:
            x_parts.append(q_im)
        self.n_windmill = WINDMILL_GRID if constraints.windmill_limits else 0
        self.crossed = crossed_criticals(branch) if constraints.transient_limits else []
        # the response at each windmill grid speed and at each crossed critical, as variables
        # (complex: the crossing response carries structural damping)
        extra = [(f"wm{j}", damped) for j in range(self.n_windmill)] + [(f"cr{j}", True) for j in self.crossed]
        extra_q = []
        for tag, cplx in extra:
            qr_j = ca.SX.sym(f"q_{tag}_re", n)
            qi_j = ca.SX.sym(f"q_{tag}_im", n) if cplx else None
            x_parts += [qr_j] + ([qi_j] if cplx else [])
            extra_q.append((qr_j, qi_j))
        self.extra_blocks = [cplx for _, cplx in extra]
        # the damped forward-1 eigenpair at its undamped critical speed, when a row reads its damping
        self.n_damped = 1 if any(r.needs_damped_mode for r in self.rows) else 0
        if self.n_damped:
            dmode = [ca.SX.sym("sigma"), ca.SX.sym("omega_d"), ca.SX.sym("psi_re", n), ca.SX.sym("psi_im", n)]
            x_parts += dmode
        x = ca.vertcat(*x_parts)
        p = ca.SX.sym("p", len(self.p_names))
        pv = {name: p[i] for i, name in enumerate(self.p_names)}
        d_hat = x_parts[0]
        design = {v.name: d_hat[i] * self.var_scale[i] for i, v in enumerate(self.variables)}
        rotor = apply_design(rotor_with_leaves(ref, {k: pv[k] for k in self.leaf_names}), self.variables, design)
        mats = assemble(rotor)
        omega = rotor.operating_speed_rad_s
        B = mats.M - mats.P
        eq = []
        row_scale = 1.0 / self.k_diag
        for s, ph in zip(s_f, phi_f):
            phys = ph * self.dof_scale
            eq.append(((mats.K - (s * omega) ** 2 * B) @ phys) * row_scale)
            eq.append(ca.dot(ph, ph) / n - 1.0)
        if self.n_intact:
            mats_i = assemble(rotor, bearing_stiffness=intact_stiffness(rotor))
            Bi = mats_i.M - mats_i.P
            for s, ph in zip(s_i, phi_i):
                phys = ph * self.dof_scale
                eq.append(((mats_i.K - (s * omega) ** 2 * Bi) @ phys) * row_scale)
                eq.append(ca.dot(ph, ph) / n - 1.0)
        qr = q_re * self.q_scale
        qi = q_im * self.q_scale if damped else ca.DM.zeros(n)
        r_re, r_im = fe_response.response_residual(rotor, mats, omega, qr, qi)
        resp_scale = 1.0 / (self.k_diag * self.q_scale)
        eq.append(r_re * resp_scale)
        if damped:
            eq.append(r_im * resp_scale)
        points = []
        speeds = [(pv[f"windmill_grid_{j}"], 0.0) for j in range(self.n_windmill)]
        speeds += [(s_f[j - 1] * omega, CROSSING_LOSS_FACTOR) for j in self.crossed]
        for (w_j, eta), (qr_j, qi_j) in zip(speeds, extra_q):
            qr_j = qr_j * self.q_scale
            qi_j = qi_j * self.q_scale if qi_j is not None else ca.DM.zeros(n)
            r_re, r_im = lossy_residual(rotor, mats, w_j, qr_j, qi_j, eta)
            eq.append(r_re * resp_scale)
            if eta or damped:
                eq.append(r_im * resp_scale)
            points.append((w_j, qr_j, qi_j))
        wind, cross = points[:self.n_windmill], points[self.n_windmill:]
        damped_mode = None
        if self.n_damped:
            sig, wd, pr, pim = dmode
            sigma, w_d = sig * omega, wd * omega
            spin = s_f[0] * omega
            Mx, Cx, Px, Kx = mats.M, mats.C, mats.P, mats.K
            # (lambda^2 M + lambda (C - i Omega P) + K) psi = 0, lambda = sigma + i w_d, in real parts
            a_re = Kx + (sigma**2 - w_d**2) * Mx + sigma * Cx + w_d * spin * Px
            a_im = 2 * sigma * w_d * Mx + w_d * Cx - sigma * spin * Px
            yr, yi = pr * self.dof_scale, pim * self.dof_scale
            eq.append((a_re @ yr - a_im @ yi) * row_scale)
            eq.append((a_im @ yr + a_re @ yi) * row_scale)
            eq.append((ca.dot(pr, pr) + ca.dot(pim, pim)) / n - 1.0)
            eq.append(ca.dot(pim, phi_f[0]) / n)          # the phase: imaginary part orthogonal to phi_1
            damped_mode = (sigma, w_d)
        base_params = {k: pv[k] for k in self.param_names}
        ctx = FEContext(rotor, mats, omega, qr, qi, s_f, s_i, base_params, design, wind,
                        [ph * self.dof_scale for ph in phi_f], cross, damped_mode)
        row_g, self.row_slices = [], []
        for row in self.rows:
            ctx.params = backed_off(base_params, row)
            res = row.residuals(ctx)
            self.row_slices.append(slice(len(row_g), len(row_g) + len(res)))
            row_g += res
        ctx.params = base_params
        self.n_row_g = len(row_g)
        obj_g = []
        obj_scale = pv["objective_scale"]
        if self.peak:
            obj_g = objective_residuals(self.objective, ctx, x_parts[1], obj_scale)
            f = x_parts[1]
        else:
            f = rotor.shaft_mass_kg() / obj_scale
        eq_g = ca.vertcat(*eq)
        self.n_eq = eq_g.shape[0]
        g = ca.vertcat(ca.vertcat(*row_g), ca.vertcat(*obj_g) if obj_g else ca.SX(0, 1), eq_g)
        self.n_obj_g = len(obj_g)
        # common subexpressions once (the element matrices recur in every row): a smaller graph
        # makes CasADi's derivative functions, and so IPOPT's set-up, about twice as quick
        f, g = ca.cse(f), ca.cse(g)
        self._x, self._p, self._f, self._g = x, p, f, g
        self._row_g = g[:len(row_g)]
        self.nx = x.shape[0]
        self.nd = nd
        self._nlp = {"x": x, "p": p, "f": f, "g": g}
        self._solvers: dict = {}
        self._sens = None
        self.build_time_s += time.perf_counter() - built

    # ----------------------------------------------------------------- layout of x
    def _offsets(self):
        i = self.nd + (1 if self.peak else 0)
        modes = []
        for _ in range(self.n_fwd + self.n_intact):
            modes.append((i, slice(i + 1, i + 1 + self.n)))
            i += 1 + self.n
        q_re = slice(i, i + self.n)
        q_im = slice(i + self.n, i + 2 * self.n) if self.damped else None
        return modes, q_re, q_im

    def _extra_offsets(self):
        """Per extra response block (windmill grid speeds, then crossed criticals): (re, im or None)."""
        i = self.nd + (1 if self.peak else 0) + (self.n_fwd + self.n_intact) * (1 + self.n) \
            + (2 if self.damped else 1) * self.n
        out = []
        for cplx in self.extra_blocks:
            re = slice(i, i + self.n)
            im = slice(i + self.n, i + 2 * self.n) if cplx else None
            i += (2 if cplx else 1) * self.n
            out.append((re, im))
        return out, i

    def _damped_offset(self):
        """(sigma index, omega_d index, psi_re slice, psi_im slice) or None."""
        if not self.n_damped:
            return None
        _, i = self._extra_offsets()
        return i, i + 1, slice(i + 2, i + 2 + self.n), slice(i + 2 + self.n, i + 2 + 2 * self.n)

    @property
    def eval_spec(self):
        """What :func:`evaluate_design` adds for this NLP's rows (or None)."""
        if not (self.crossed or self.n_damped):
            return None
        return EvalSpec(tuple(self.crossed), self.n_damped)

    def solver(self, warm: bool = False):
        """The IPOPT solver of this NLP, cold or warm (from given multipliers and a small mu);
        each is built once, on first use."""
        if warm not in self._solvers:
            built = time.perf_counter()
            opts = dict(FE_IPOPT_OPTIONS, **(FE_WARM_OPTIONS if warm else {}))
            self._solvers[warm] = ca.nlpsol("fe_sizing_warm" if warm else "fe_sizing", "ipopt", self._nlp, opts)
            self.build_time_s += time.perf_counter() - built
        return self._solvers[warm]

    def set_objective_scale(self, architecture, params):
        """The objective's scale: its value at the layout design (a solve-time parameter)."""
        state0 = evaluate_design(architecture, self.variables, architecture.design("fe"), params)
        self.objective_scale = max(objective_value(self.objective, state0.ctx), 1e-12)
        return self.objective_scale

    def parameter_vector(self, architecture, constraints: ConstraintSet) -> np.ndarray:
        leaves = dict(rotor_leaves(architecture.rotor))
        params = solve_parameters(architecture, constraints, self.rows)
        params["objective_scale"] = self.set_objective_scale(architecture, params)
        return np.array([float(leaves[n]) for n in self.leaf_names]
                        + [float(params.get(n, 0.0) if n.startswith(BACKOFF_PREFIX) else params[n])
                           for n in self.param_names])

    def numeric_bounds(self, bounds: dict):
        lbx = np.full(self.nx, -np.inf)
        ubx = np.full(self.nx, np.inf)
        for i, v in enumerate(self.variables):
            lbx[i], ubx[i] = bounds[v.name].lower / self.var_scale[i], bounds[v.name].upper / self.var_scale[i]
        if self.peak:
            lbx[self.nd], ubx[self.nd] = 0.0, np.inf
        modes, _, _ = self._offsets()
        for i_s, _ in modes:
            lbx[i_s], ubx[i_s] = 1e-3, 20.0
        ng = self._g.shape[0]
        lbg = np.concatenate([np.full(self.n_row_g + self.n_obj_g, -np.inf), np.zeros(self.n_eq)])
        ubg = np.zeros(ng)
        return lbx, ubx, lbg, ubg

    def start_point(self, state: DesignState) -> np.ndarray:
        """x0 from a design evaluated with numpy: its dense eigenpairs and its response."""
        x0 = np.zeros(self.nx)
        for i, v in enumerate(self.variables):
            x0[i] = float(state.ctx.design[v.name]) / self.var_scale[i]
        if self.peak:
            x0[self.nd] = 1.0001 * objective_value(self.objective, state.ctx) / self.objective_scale
        modes, q_re, q_im = self._offsets()
        tracked = [(state.forward, state.forward_modes, j) for j in range(self.n_fwd)]
        tracked += [(state.intact, state.intact_modes, j) for j in range(self.n_intact)]
        for (i_s, sl), (speeds, vecs, j) in zip(modes, tracked):
            if j >= len(speeds):
                x0[i_s] = 10.0
                x0[sl] = 1.0
                continue
            ph = vecs[:, j] / self.dof_scale
            ph = ph * np.sqrt(self.n / np.dot(ph, ph))
            trans = ph[0::2]
            if trans[np.argmax(np.abs(trans))] < 0:
                ph = -ph
            x0[i_s], x0[sl] = speeds[j], ph
        x0[q_re] = state.q.real / self.q_scale
        if self.damped:
            x0[q_im] = state.q.imag / self.q_scale
        points = list(state.ctx.windmill) + list(state.ctx.crossing)
        for (re, im), (_, qr_j, qi_j) in zip(self._extra_offsets()[0], points):
            x0[re] = qr_j / self.q_scale
            if im is not None:
                x0[im] = qi_j / self.q_scale
        dm = self._damped_offset()
        if dm is not None:
            i_sig, i_w, s_re, s_im = dm
            lam, psi = state.damped_mode
            omega = float(state.rotor.operating_speed_rad_s)
            x0[i_sig], x0[i_w] = lam.real / omega, lam.imag / omega
            y = psi / self.dof_scale
            phi1 = x0[modes[0][1]]
            # the NLP's phase and norm: Im(y) orthogonal to phi_1, |y|^2 = n
            y = y * np.exp(-1j * np.angle(np.dot(phi1, y)))
            y = y * np.sqrt(self.n / np.real(np.vdot(y, y)))
            x0[s_re], x0[s_im] = y.real, y.imag
        return x0

    def solve(self, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None) -> RawSolution:
        """One IPOPT solve: warm when both multiplier vectors are given, else cold."""
        warm = lam_x0 is not None and lam_g0 is not None
        args = dict(x0=np.clip(x0, lbx, ubx), lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
        if warm:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        solver = self.solver(warm)
        start = time.perf_counter()
        sol = solver(**args)
        _interrupt.check()          # CasADi swallows a Ctrl-C inside IPOPT
        elapsed = time.perf_counter() - start
        stats = solver.stats()
        return RawSolution(
            x=np.array(sol["x"]).ravel(), lam_x=np.array(sol["lam_x"]).ravel(), lam_g=np.array(sol["lam_g"]).ravel(),
            objective_scaled=float(sol["f"]), return_status=str(stats.get("return_status", "unknown")),
            success=bool(stats.get("success", False)) and stats.get("return_status") == "Solve_Succeeded",
            iterations=int(stats.get("iter_count", -1)), wall_time_s=elapsed)

    def design_of(self, x) -> dict:
        return {v.name: float(x[i]) * self.var_scale[i] for i, v in enumerate(self.variables)}

    def tracked_of(self, x):
        """(post-fuse s_j, their modes in physical DOFs, intact s_j, their modes) from x."""
        modes, _, _ = self._offsets()
        out = [(float(x[i_s]), x[sl] * self.dof_scale) for i_s, sl in modes]
        return out[:self.n_fwd], out[self.n_fwd:]

    def parameter_sensitivity(self, raw: RawSolution, p) -> np.ndarray:
        """d f*/d p in objective units (SI) per parameter unit (SI): the gradient of the
        Lagrangian f + lam_g' g with respect to p at the optimum."""
        if self._sens is None:
            lam = ca.SX.sym("lam", self._g.shape[0])
            self._sens = ca.Function("sens", [self._x, self._p, lam],
                                     [ca.gradient(self._f + ca.dot(lam, self._g), self._p)])
        scale = float(p[self.p_names.index("objective_scale")])
        return scale * np.array(self._sens(raw.x, p, raw.lam_g)).ravel()

    # ----------------------------------------------------------------- infeasibility
    def elastic_solver(self):
        """min sum(slack) s.t. physical row residuals <= slack, slack >= 0; equalities hard.

        The residuals are normalised (relative to their limit), so the objective is the sum
        of relative violations. The objective's epigraph rows are dropped."""
        if "elastic" not in self._solvers:
            built = time.perf_counter()
            phys = [k for k, r in enumerate(self.rows) if r.physical]
            n_sl = sum(self.row_slices[k].stop - self.row_slices[k].start for k in phys)
            slack = ca.SX.sym("slack", n_sl)
            x = self._x
            g_rows = []
            j = 0
            for k, row in enumerate(self.rows):
                expr = self._row_g[self.row_slices[k]]
                if row.physical:
                    m = expr.shape[0]
                    g_rows.append(expr - slack[j:j + m])
                    j += m
                else:
                    g_rows.append(expr)
            eq = self._g[self.n_row_g + self.n_obj_g:]
            # the epigraph variable stays in x but no longer matters: pin it with a tiny weight
            f = ca.sum1(slack) + (1e-12 * x[self.nd] if self.peak else 0.0)
            nlp = {"x": ca.vertcat(x, slack), "p": self._p, "f": f, "g": ca.vertcat(*g_rows, eq)}
            self._solvers["elastic"] = (ca.nlpsol("fe_elastic", "ipopt", nlp, FE_IPOPT_OPTIONS), n_sl)
            self.build_time_s += time.perf_counter() - built
        return self._solvers["elastic"]


def branches_for(architecture, constraints: ConstraintSet, params: dict) -> list[Branch]:
    """The branches to solve, from the layout design's criticals (dense, on the NLP mesh).

    Windmill side "below" keeps forward 1 below the band (forward 2 above), "above" all
    above, "either" both. For an exclusion band, the number of criticals below its low edge
    at the layout, or, if some lie inside it, both ways out. The intact state likewise
    against the idle-to-redline range.
    """
    crit = constraints.critical_speed
    baseline = architecture.design("fe")
    state = evaluate_design(architecture, architecture.variables("fe"), baseline, params)
    sides = constraints.windmill_sides()
    windmill = [None] if not sides else [1 if s == "below" else 0 for s in sides]
    band_choices = []
    for lo, hi in exclusion_bands(constraints):
        below = int(np.sum(state.forward < lo))
        inside = int(np.sum((state.forward >= lo) & (state.forward <= hi)))
        band_choices.append(sorted({below, below + inside}))
    intact_choices = [None]
    if "intact_margin" in crit and intact_stiffness(architecture.rotor) and architecture.idle_speed_rad_s:
        lo, hi = params["intact_low"], params["intact_high"]
        below = int(np.sum(state.intact < lo))
        inside = int(np.sum((state.intact >= lo) & (state.intact <= hi)))
        intact_choices = sorted({below, below + inside})
    out = []
    frac = crit.get("max_fraction_of_redline")
    for w in windmill:
        # forward 1 above the band is crossed in the run-down: API 617's margin is a min() of its
        # formula and a cap, and each branch holds one of them
        api = ("formula", "cap") if crit.get("api684_margin") and w == 0 and frac is not None else (None,)
        for bands in itertools.product(*band_choices) if band_choices else [()]:
            for it in intact_choices:
                for a in api:
                    b = Branch(w, tuple(bands), it, a)
                    # prune what contradicts the first-critical limit: forward 1 above a band edge beyond it
                    if frac is not None and any(k == 0 and lo_hi[0] > frac for k, lo_hi in
                                                zip(bands, exclusion_bands(constraints))):
                        continue
                    out.append(b)
    return out or [Branch(None, (), None)]


def damped_structure(architecture, bounds: dict) -> bool:
    """The response needs an imaginary part when some damper is non-zero or free."""
    rotor = architecture.rotor
    if any(float(b.damping_Ns_per_m) != 0.0 for b in rotor.bearings):
        return True
    return any(v.kind == "damping" and not bounds[v.name].frozen for v in architecture.variables("fe"))

