"""What both models' sizing NLPs share: the design block of ``x``, its bounds and start, the IPOPT
solvers, one solve, and the elastic (minimum-violation) problem built from the rows' constraint pieces.

A model's NLP (:class:`~sizer.sizing.problem.SizingNLP`, :class:`~sizer.sizing.fe_problem.FESizingNLP`)
declares its variables as named blocks (:mod:`sizer.sizing.blocks`), the design block ``d`` first and,
for a peak objective, the epigraph ``t``; it builds its rows over its own context and parameters.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .. import _interrupt
from .blocks import VariableBlocks

#: nlpsol's options for the derivative functions -> the names of the functions it generated
DERIVATIVE_FUNCTIONS = {"hess_lag": "nlp_hess_l", "jac_g": "nlp_jac_g", "grad_f": "nlp_grad_f"}


@dataclass
class RawSolution:
    """What one IPOPT call returned (scaled variables, raw multipliers)."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    objective_scaled: float
    return_status: str
    success: bool
    iterations: int
    wall_time_s: float


def run_solver(solver, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None) -> RawSolution:
    """One call of a CasADi IPOPT solver from ``x0`` (clipped to the bounds), warm from the multipliers
    when both are given: its answer, status, iterations and wall time, for either model's NLP."""
    args = dict(x0=np.clip(x0, lbx, ubx), lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
    if lam_x0 is not None and lam_g0 is not None:
        args.update(lam_x0=lam_x0, lam_g0=lam_g0)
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


class BlockNLP:
    """The shared part of a sizing NLP. A subclass sets ``names`` (the design variables), ``var_scale``,
    ``peak`` and ``objective_scale``, calls :meth:`_declare_design`, and sets ``_nlp``."""

    #: IPOPT options of the cold solve, added for a warm one, and for a strict one (bounds not relaxed)
    OPTIONS: dict = {}
    WARM_OPTIONS: dict = {}
    STRICT_OPTIONS: dict = {}
    #: the CasADi name of the solvers ("_warm", "_strict" appended)
    SOLVER_NAME = "sizing"

    def _declare_design(self):
        """The blocks of ``x`` every sizing NLP starts with: the scaled design ``d``, and the
        epigraph ``t`` >= 0 of a peak objective. Returns (blocks, d symbol, t symbol or None)."""
        #: seconds spent building this NLP's expressions and its solvers
        self.build_time_s = getattr(self, "build_time_s", 0.0)
        self._solvers: dict = {}
        self._derivatives = None        # the first solver's derivative functions, for the others
        blocks = self.blocks = VariableBlocks()
        d_hat = blocks.add("d", len(self.names))
        t_hat = blocks.add("t", 1, lower=0.0) if self.peak else None
        return blocks, d_hat, t_hat

    # ------------------------------------------------------------------ x
    def design_bounds(self, bounds: dict) -> tuple[np.ndarray, np.ndarray]:
        """(lbx, ubx): the blocks' declared bounds, the design block's from ``bounds`` (name -> Bound)."""
        lbx, ubx = self.blocks.bounds()
        for i, (name, s) in enumerate(zip(self.names, self.var_scale)):
            lbx[i], ubx[i] = bounds[name].lower / s, bounds[name].upper / s
        return lbx, ubx

    def design_start(self, design: dict, peak_value: float | None = None) -> np.ndarray:
        """x0 with the design block from ``design`` and, for a peak objective, the epigraph just above
        ``peak_value`` (the design's peak, SI); every other block zero, for the model to fill."""
        x0 = np.zeros(self.blocks.size)
        for i, (name, s) in enumerate(zip(self.names, self.var_scale)):
            x0[i] = float(design[name]) / s
        if self.peak:
            x0[self.blocks["t"].index] = 1.0001 * peak_value / self.objective_scale
        return x0

    def design_of(self, x) -> dict:
        """The unscaled design variables from scaled x."""
        return {name: float(x[i]) * s for i, (name, s) in enumerate(zip(self.names, self.var_scale))}

    def elastic_design(self, x, lbx, ubx) -> dict:
        """The design of an elastic (or any) answer ``x``, its design block put on its bounds."""
        nd = len(self.names)
        return self.design_of(np.clip(x[:nd], lbx[:nd], ubx[:nd]))

    # ------------------------------------------------------------------ solving
    def solver(self, warm: bool = False, strict: bool = False):
        """The IPOPT solver, created on first use (cold and warm-start variants; ``strict``:
        bounds not relaxed)."""
        key = (warm, strict)
        if key not in self._solvers:
            built = time.perf_counter()
            opts = dict(self.OPTIONS, **(self.WARM_OPTIONS if warm else {}), **(self.STRICT_OPTIONS if strict else {}))
            name = self.SOLVER_NAME + ("_warm" if warm else "") + ("_strict" if strict else "")
            # the variants differ in IPOPT options only: the second and third take the first one's
            # derivative functions (the same functions, so the same numbers) instead of deriving them again
            solver = ca.nlpsol(name, "ipopt", self._nlp, dict(opts, **(self._derivatives or {})))
            if self._derivatives is None:
                self._derivatives = {opt: solver.get_function(fn) for opt, fn in DERIVATIVE_FUNCTIONS.items()}
            self._solvers[key] = solver
            self.build_time_s += time.perf_counter() - built
        return self._solvers[key]

    def solve(self, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None, strict: bool = False) -> RawSolution:
        """One IPOPT call; warm-started when both multiplier vectors are given; ``strict``: bounds not relaxed."""
        warm = lam_x0 is not None and lam_g0 is not None
        return run_solver(self.solver(warm, strict), x0, lbx, ubx, lbg, ubg, p, lam_x0, lam_g0)

    # ------------------------------------------------------------ infeasibility
    def _elastic(self, x, p, pieces, two_sided: bool, extra_g=None, extra_f=0.0):
        """The elastic problem, built once: each physical row's pieces get a slack (``two_sided``:
        g - s+ + s-, with weights w as parameters after ``p``, f = w'(s+ + s-); else g - s, f = sum s);
        geometry rows and ``extra_g`` stay hard. Returns (solver, physical row indices, slack count)."""
        if "elastic" not in self._solvers:
            built = time.perf_counter()
            phys = [k for k, r in enumerate(self.rows) if r.physical]
            n = sum(pieces[k].shape[0] for k in phys)
            up = ca.SX.sym("slack_up" if two_sided else "slack", n)
            down = ca.SX.sym("slack_down", n) if two_sided else None
            g, j = [], 0
            for row, expr in zip(self.rows, pieces):
                if row.physical:
                    m = expr.shape[0]
                    g.append(expr - up[j:j + m] + down[j:j + m] if two_sided else expr - up[j:j + m])
                    j += m
                else:
                    g.append(expr)
            if two_sided:
                w = ca.SX.sym("w", n)
                nlp = {"x": ca.vertcat(x, up, down), "p": ca.vertcat(p, w), "f": ca.dot(w, up + down)}
            else:
                nlp = {"x": ca.vertcat(x, up), "p": p, "f": ca.sum1(up) + extra_f}
            nlp["g"] = ca.vertcat(*g, *([extra_g] if extra_g is not None else []))
            jac = self._elastic_jacobian(x, p, pieces, extra_g, n, two_sided)
            solver = ca.nlpsol(self.SOLVER_NAME.replace("sizing", "elastic"), "ipopt", nlp,
                               dict(self.OPTIONS, **({"jac_g": jac} if jac is not None else {})))
            self._solvers["elastic"] = (solver, phys, n)
            self.build_time_s += time.perf_counter() - built
        return self._solvers["elastic"]

    def _elastic_jacobian(self, x, p, pieces, extra_g, n: int, two_sided: bool):
        """The elastic problem's constraint Jacobian from this NLP's own (:meth:`solver` made it), or
        None (no solver yet, ``x`` or ``p`` not this NLP's, or a piece that is not an element of its
        g): its rows are rows of g, minus (``two_sided``: and plus) the slacks' unit columns. The same
        Jacobian function evaluates them, so the elastic solves give the numbers a Jacobian derived
        again would (tests/test_nlp_shared_derivatives.py; the shipped cases' answers are unchanged)
        in about half the construction time."""
        if self._derivatives is None or not (_same(x, self._nlp["x"]) and _same(p, self._nlp["p"])):
            return None
        nx, n_p = x.shape[0], p.shape[0]
        g = self._nlp["g"]
        where = {}
        for i in range(g.shape[0]):
            where.setdefault(g[i].element_hash(), i)
        rows, slack_rows = [], []
        for row, expr in zip(self.rows, pieces):
            if row.physical:
                slack_rows += range(len(rows), len(rows) + expr.shape[0])
            rows += [where.get(expr[i].element_hash()) for i in range(expr.shape[0])]
        if extra_g is not None:
            rows += [where.get(extra_g[i].element_hash()) for i in range(extra_g.shape[0])]
        if None in rows or len(slack_rows) != n:
            return None
        xe = ca.MX.sym("x", nx + (2 if two_sided else 1) * n)
        pe = ca.MX.sym("p", n_p + (n if two_sided else 0))
        g_x, jac_x = self._derivatives["jac_g"](xe[:nx], pe[:n_p])
        one = ca.DM(ca.Sparsity.triplet(len(rows), n, slack_rows, list(range(n))), 1.0)
        # the residuals in the order the elastic problem writes them: (g - s+) + s-
        g_e = g_x[rows] - ca.mtimes(one, xe[nx:nx + n])
        blocks = [jac_x[rows, :], -one]
        if two_sided:
            g_e = g_e + ca.mtimes(one, xe[nx + n:])
            blocks.append(one)
        return ca.Function("nlp_jac_g", [xe, pe], [g_e, ca.horzcat(*blocks)], ["x", "p"], ["g", "jac_g_x"])


def _same(a, b) -> bool:
    """Whether two CasADi SX vectors hold the same symbols (or expressions), element by element."""
    return a.shape == b.shape and all(a[i].element_hash() == b[i].element_hash() for i in range(a.shape[0]))
