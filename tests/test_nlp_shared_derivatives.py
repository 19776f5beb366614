"""The derivative functions an NLP's solvers share (sizer/sizing/nlp.py).

A warm (or strict) solver takes the first solver's Hessian, Jacobian and gradient functions, and
the elastic problem's constraint Jacobian is built from the NLP's own; both only save nlpsol's
construction time. The reference is CasADi deriving them itself on the same NLP: the functions'
values and every solve must agree to the last bit (a tolerance would hide a different
derivative); when the elastic problem is not over the NLP's own variables the Jacobian is not
shared at all.
"""

from __future__ import annotations

from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from sizer.sizing.nlp import BlockNLP

OPTIONS = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "error_on_fail": False}


class SmallNLP(BlockNLP):
    """min (a - 2)^2 + b^3 + p0 a b  s.t.  a^2 + b^2 <= p1 (physical), a b >= 0.1 (physical),
    a - 2 b <= 1 (geometry), a e^b = 1.5 (an equation, kept hard by the elastic problem)."""

    OPTIONS = OPTIONS
    WARM_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6}

    def __init__(self):
        self.names, self.var_scale, self.peak = ["a", "b"], np.ones(2), False
        blocks, d, _ = self._declare_design()
        x = blocks.vector()
        p = ca.SX.sym("p", 2)
        a, b = x[0], x[1]
        self.rows = [SimpleNamespace(physical=True), SimpleNamespace(physical=True),
                     SimpleNamespace(physical=False)]
        g = ca.vertcat(a**2 + b**2 - p[1], 0.1 - a * b, a - 2 * b - 1, a * ca.exp(b) - 1.5)
        self._x, self._p, self._g = x, p, g
        self._nlp = {"x": x, "p": p, "f": (a - 2) ** 2 + b**3 + p[0] * a * b, "g": g}

    def pieces(self):
        return [self._g[0], self._g[1], self._g[2]], self._g[3]


P = np.array([0.3, 0.8])
LBG, UBG = [-np.inf, -np.inf, -np.inf, 0.0], [0.0, 0.0, 0.0, 0.0]


def _solve(solver, **args):
    sol = solver(**args)
    return {k: np.array(sol[k]).ravel() for k in ("x", "f", "lam_g", "lam_x")}, solver.stats()["iter_count"]


def test_the_warm_solver_takes_the_cold_solvers_functions_and_gives_the_same_solves():
    nlp = SmallNLP()
    cold = nlp.solver()
    warm = nlp.solver(warm=True)
    for name in ("nlp_hess_l", "nlp_jac_g", "nlp_grad_f"):        # the very same functions
        assert warm.get_function(name).__hash__() == cold.get_function(name).__hash__(), name
    # the reference: a warm solver that derived its functions itself
    own = ca.nlpsol("own", "ipopt", nlp._nlp, dict(OPTIONS, **SmallNLP.WARM_OPTIONS))
    start, _ = _solve(cold, x0=[1.0, 0.5], lbg=LBG, ubg=UBG, p=P)
    args = dict(x0=start["x"] + 0.01, lam_x0=start["lam_x"], lam_g0=start["lam_g"], lbg=LBG, ubg=UBG, p=P * 1.1)
    got, iters = _solve(warm, **args)
    ref, ref_iters = _solve(own, **args)
    assert iters == ref_iters
    for k in got:
        np.testing.assert_array_equal(got[k], ref[k])


@pytest.mark.parametrize("two_sided", [False, True])
def test_the_elastic_problem_with_the_nlps_jacobian_solves_as_with_its_own(two_sided):
    shared, alone = SmallNLP(), SmallNLP()
    shared.solver()                   # the NLP's solver first: the elastic problem takes its Jacobian
    pieces, eq = shared.pieces()
    solver, phys, n = shared._elastic(shared._x, shared._p, pieces, two_sided, extra_g=eq)
    assert (phys, n) == ([0, 1], 2)
    pieces_a, eq_a = alone.pieces()
    reference, _, _ = alone._elastic(alone._x, alone._p, pieces_a, two_sided, extra_g=eq_a)
    mine, theirs = solver.get_function("nlp_jac_g"), reference.get_function("nlp_jac_g")
    assert mine.sparsity_out(1) == theirs.sparsity_out(1)
    rng = np.random.default_rng(7)
    n_x = 2 + (2 if two_sided else 1) * n
    p = np.concatenate([P, [1.0, 2.0]]) if two_sided else P
    for _ in range(5):
        x = rng.standard_normal(n_x)
        for u, v in zip(mine(x, p), theirs(x, p)):
            np.testing.assert_array_equal(np.array(u), np.array(v))
    args = dict(x0=np.concatenate([[2.0, -0.5], np.zeros(n_x - 2)]), lbx=[-5, -5] + [0.0] * (n_x - 2),
                ubx=[5, 5] + [np.inf] * (n_x - 2), lbg=LBG, ubg=UBG, p=p)
    got, iters = _solve(solver, **args)
    ref, ref_iters = _solve(reference, **args)
    assert iters == ref_iters
    for k in got:
        np.testing.assert_array_equal(got[k], ref[k])
    assert got["f"][0] > 1e-3              # the limits conflict at p1 = 0.8: a real diagnosis


def test_no_shared_jacobian_for_an_elastic_problem_over_other_variables():
    nlp = SmallNLP()
    nlp.solver()
    pieces, eq = nlp.pieces()
    other_x = ca.SX.sym("y", 2)
    assert nlp._elastic_jacobian(other_x, nlp._p, pieces, eq, 2, False) is None
    assert nlp._elastic_jacobian(nlp._x, nlp._p, pieces, eq, 2, False) is not None
    fresh = SmallNLP()                    # no solver yet: nothing to share
    assert fresh._elastic_jacobian(fresh._x, fresh._p, *fresh.pieces(), 2, False) is None
