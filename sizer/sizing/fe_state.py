"""A design of the FE sizing evaluated with numpy: dense eigenpairs, responses and the rows' context.

What the verification, the starts and the reports read at a design, by dense solves (no NLP
variables); the layout's own rotor keeps its last few evaluations.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np

from ..design import apply_design
from ..model.fe import modes as fe_modes
from ..model.fe import response as fe_response
from ..model.fe.casing_fb import forward_criticals
from ..model.fe.rotor import RotorModel, assemble
from .fe_params import CROSSING_LOSS_FACTOR, intact_stiffness, lossy_response, windmill_grid
from .fe_rows import FEContext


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
    damped_modes: int                # 1: the damped eigenpair of the rotor's first forward critical
    rotor_first: int = 0             # its index among the forward criticals (after the engine modes)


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


def criticals(mats):
    """(omega^2, modes) of the synchronous criticals the rows track, ascending: the forward pencil's
    roots; in the forward/backward form the doubled pencil's forward ones
    (:func:`sizer.model.fe.casing_fb.forward_criticals`)."""
    w2, modes = fe_modes.synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
    return forward_criticals(mats, w2, modes)


def _evaluate(base, variables, values, design, params, max_modes, spec) -> DesignState:
    r = apply_design(base, variables, values)
    mats = assemble(r)
    omega = float(r.operating_speed_rad_s)
    w2, modes = criticals(mats)
    fwd = np.sqrt(w2[:max_modes]) / omega
    intact = np.array([])
    intact_modes = np.zeros((mats.K.shape[0], 0))
    stiff = intact_stiffness(r)
    if stiff:
        mats_i = assemble(r, bearing_stiffness=stiff)
        wi2, intact_modes = criticals(mats_i)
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
        j = spec.rotor_first
        lam, psi = fe_modes.damped_mode_near(mats.K, mats.M, mats.P, mats.C, float(fwd[j] * omega), modes[:, j])
        damped_mode, dm = (lam.real, lam.imag), (lam, psi)
    ctx = FEContext(r, mats, omega, q.real, q.imag, list(fwd), list(intact), params, design, wind,
                    [modes[:, j] for j in range(min(max_modes, modes.shape[1]))], cross, damped_mode)
    return DesignState(r, mats, fwd, modes[:, :max_modes], intact, intact_modes, q, ctx, dm)

