"""The FE sizing NLP: the rotor's eigenpairs and its response are NLP variables.

Decision variables (all scaled to order one):

* the design variables d (divided by the layout's values);
* t, the epigraph of a peak-load objective (peak / the layout design's peak);
* for each tracked forward critical speed j: s_j = omega_j / omega_redline and the mode
  shape phi_j, with (K - (s_j omega_redline)^2 (M - P)) phi_j = 0 and phi_j' phi_j / n = 1;
  the same on the intact front support where the set checks the intact state;
* the redline response q = q_re + i q_im, with (K - Omega^2 (M - P) + i Omega C) q = F.

On the coupled engine with supports given per direction the matrices are the forward/backward
form's (:mod:`sizer.model.fe.casing_fb`: the DOFs of q and conj q, twice as many), the same
equations on twice the blocks, and the rows read peaks over a revolution.

So every equation is sparse and polynomial in the variables: no eigen-solve and no
linear solve inside the NLP, and exact derivatives from CasADi. Every layout parameter
that is not a design variable, and every limit, is an entry of the parameter vector p,
so one NLP serves a whole what-if sweep (warm starts) and d objective / d limit is the
gradient of the Lagrangian with respect to p.

Which eigenpair a tracked variable converges to is not enforced by the equations: the
optimum is verified by a dense eigen-solve (:mod:`sizer.sizing.fe_verify`).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ..constraints import ConstraintSet
from ..design import apply_design
from ..model.fe import response as fe_response
from ..model.fe.rotor import assemble
from .fe_branches import branches_for, damped_structure
from .fe_params import (
    BACKOFF_PREFIX,
    CROSSING_LOSS_FACTOR,
    FE_IPOPT_OPTIONS,
    FE_WARM_OPTIONS,
    WINDMILL_CHECK_POINTS,
    WINDMILL_GRID,
    backed_off,
    backoff_name,
    intact_stiffness,
    lossy_residual,
    lossy_response,
    nlp_scales,
    rotor_leaves,
    rotor_with_leaves,
    solve_parameters,
    structure_key,
    topology_key,
    windmill_grid,
)
from .fe_rows import Branch, FEContext, crossed_criticals, objective_residuals, tracked_counts
from .fe_state import DesignState, EvalSpec, evaluate_design
from .nlp import BlockNLP, RawSolution
from .objective import PEAK_OBJECTIVES, objective_value
from .rows import build_rows


# ------------------------------------------------------------------------------ the NLP
class FESizingNLP(BlockNLP):
    """The FE sizing NLP for one layout topology, constraint structure and branch.

    Parameters
    ----------
    architecture : the layout whose design scales the variables and whose topology is fixed
    constraints : the set whose rows (not limits) fix the structure
    branch : how many criticals lie below each band edge (see :class:`~.fe_rows.Branch`)
    damped : whether the response has an imaginary part (some damper non-zero or free)
    """

    model = "fe"
    SOLVER_NAME = "fe_sizing"
    OPTIONS, WARM_OPTIONS = FE_IPOPT_OPTIONS, FE_WARM_OPTIONS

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
        self.rows = build_rows(constraints, "fe", rotor=ref, branch=branch, layout_name=architecture.name)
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

        # ---- the variables, one declaration per block (scaled to order one); their offsets follow
        nd = self.nd = len(self.variables)
        blocks, d_hat, t_hat = self._declare_design()
        # each tracked forward critical: s_j = omega_j / omega_redline and its mode shape (post-fuse, then intact)
        s_f, phi_f, s_i, phi_i = [], [], [], []
        for tag, speeds, shapes, count in (("", s_f, phi_f, self.n_fwd), ("i", s_i, phi_i, self.n_intact)):
            for j in range(count):
                speeds.append(blocks.add(f"s{tag}{j}", 1, lower=1e-3, upper=20.0))
                shapes.append(blocks.add(f"phi{tag}{j}", n))
        q_re = blocks.add("q_re", n)
        q_im = blocks.add("q_im", n) if damped else None
        self.n_windmill = WINDMILL_GRID if constraints.windmill_limits else 0
        self.crossed = crossed_criticals(branch) if constraints.transient_limits else []
        # the response at each windmill grid speed and at each crossed critical, as variables
        # (complex: the crossing response carries structural damping)
        extra = [(f"wm{j}", damped) for j in range(self.n_windmill)] + [(f"cr{j}", True) for j in self.crossed]
        extra_q = []
        for tag, cplx in extra:
            extra_q.append((blocks.add(f"q_{tag}_re", n), blocks.add(f"q_{tag}_im", n) if cplx else None))
        self.extra_tags = [tag for tag, _ in extra]
        # the damped forward-1 eigenpair at its undamped critical speed, when a row reads its damping
        self.n_damped = 1 if any(r.needs_damped_mode for r in self.rows) else 0
        if self.n_damped:
            dmode = [blocks.add("sigma"), blocks.add("omega_d"), blocks.add("psi_re", n), blocks.add("psi_im", n)]
        x = blocks.vector()
        p = ca.SX.sym("p", len(self.p_names))
        pv = {name: p[i] for i, name in enumerate(self.p_names)}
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
            spin = s_f[branch.engine] * omega
            Mx, Cx, Px, Kx = mats.M, mats.C, mats.P, mats.K
            # (lambda^2 M + lambda (C - i Omega P) + K) psi = 0, lambda = sigma + i w_d, in real parts
            a_re = Kx + (sigma**2 - w_d**2) * Mx + sigma * Cx + w_d * spin * Px
            a_im = 2 * sigma * w_d * Mx + w_d * Cx - sigma * spin * Px
            yr, yi = pr * self.dof_scale, pim * self.dof_scale
            eq.append((a_re @ yr - a_im @ yi) * row_scale)
            eq.append((a_im @ yr + a_re @ yi) * row_scale)
            eq.append((ca.dot(pr, pr) + ca.dot(pim, pim)) / n - 1.0)
            eq.append(ca.dot(pim, phi_f[branch.engine]) / n)     # the phase: imaginary part orthogonal to phi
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
            obj_g = objective_residuals(self.objective, ctx, t_hat, obj_scale)
            f = t_hat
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
        self._sens = None
        self.build_time_s += time.perf_counter() - built

    # ----------------------------------------------------------------- layout of x
    def _offsets(self):
        """((index of s_j, slice of phi_j) per tracked mode, post-fuse then intact; q_re; q_im or None)."""
        names = [f"{tag}{j}" for tag, count in (("", self.n_fwd), ("i", self.n_intact)) for j in range(count)]
        b = self.blocks
        modes = [(b[f"s{name}"].index, b[f"phi{name}"].slice) for name in names]
        return modes, b["q_re"].slice, b["q_im"].slice if "q_im" in b else None

    def _extra_offsets(self):
        """Per extra response block (windmill grid speeds, then crossed criticals): (re, im or None)."""
        b = self.blocks
        return [(b[f"q_{tag}_re"].slice, b[f"q_{tag}_im"].slice if f"q_{tag}_im" in b else None)
                for tag in self.extra_tags]

    def _damped_offset(self):
        """(sigma index, omega_d index, psi_re slice, psi_im slice) or None."""
        if not self.n_damped:
            return None
        b = self.blocks
        return b["sigma"].index, b["omega_d"].index, b["psi_re"].slice, b["psi_im"].slice

    @property
    def eval_spec(self):
        """What :func:`evaluate_design` adds for this NLP's rows (or None)."""
        if not (self.crossed or self.n_damped):
            return None
        return EvalSpec(tuple(self.crossed), self.n_damped, self.branch.engine)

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
        """(lbx, ubx, lbg, ubg): the blocks' declared bounds, the design block's from ``bounds``."""
        lbx, ubx = self.design_bounds(bounds)
        ng = self._g.shape[0]
        lbg = np.concatenate([np.full(self.n_row_g + self.n_obj_g, -np.inf), np.zeros(self.n_eq)])
        ubg = np.zeros(ng)
        return lbx, ubx, lbg, ubg

    def start_point(self, state: DesignState) -> np.ndarray:
        """x0 from a design evaluated with numpy: its dense eigenpairs and its response."""
        x0 = self.design_start(state.ctx.design, objective_value(self.objective, state.ctx) if self.peak else None)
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
        for (re, im), (_, qr_j, qi_j) in zip(self._extra_offsets(), points):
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
            phi1 = x0[modes[self.branch.engine][1]]
            # the NLP's phase and norm: Im(y) orthogonal to phi_1, |y|^2 = n
            y = y * np.exp(-1j * np.angle(np.dot(phi1, y)))
            y = y * np.sqrt(self.n / np.real(np.vdot(y, y)))
            x0[s_re], x0[s_im] = y.real, y.imag
        return x0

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
        """min sum(slack) s.t. physical row residuals <= slack, slack >= 0; equalities hard:
        (solver, physical row indices, slack count).

        The residuals are normalised (relative to their limit), so the objective is the sum
        of relative violations. The objective's epigraph rows are dropped; the epigraph variable
        stays in x but no longer matters: it is pinned with a tiny weight."""
        pieces = [self._row_g[sl] for sl in self.row_slices]
        eq = self._g[self.n_row_g + self.n_obj_g:]
        pin = 1e-12 * self._x[self.blocks["t"].index] if self.peak else 0.0
        return self._elastic(self._x, self._p, pieces, two_sided=False, extra_g=eq, extra_f=pin)


#: what other modules import from here (the NLP's parameters, states and branches live in their own modules)
__all__ = ["BACKOFF_PREFIX", "Branch", "CROSSING_LOSS_FACTOR", "DesignState", "EvalSpec", "FEContext", "FESizingNLP",
           "FE_IPOPT_OPTIONS", "FE_WARM_OPTIONS", "PEAK_OBJECTIVES", "WINDMILL_CHECK_POINTS", "WINDMILL_GRID",
           "backed_off", "backoff_name", "branches_for", "damped_structure", "evaluate_design", "intact_stiffness",
           "lossy_residual", "lossy_response", "nlp_scales", "rotor_leaves", "rotor_with_leaves", "solve_parameters",
           "structure_key", "topology_key", "windmill_grid"]
