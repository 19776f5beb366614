"""The FE rotor evaluated for a batch of samples at once (numpy on stacked arrays).

Nothing here is new physics. A batch of samples is a layout tree whose uncertain leaves are numpy
arrays (one entry per sample); the layout builder (:func:`sizer.architecture.architecture_from_dict`,
``validated=True``) turns it into one :class:`RotorModel` whose fields are arrays, and the FE functions
of the analysis and the sizing run on it unchanged (stacked matrices (S, n, n), the synchronous pencils
of every sample, the stacked unbalance responses). Every constraint is checked by its own sizing row
(:func:`sizer.sizing.rows.build_rows`) on an :class:`FEContext` that holds arrays, and every limited
quantity is reported by its declaration (:mod:`sizer.quantities`), so the Monte-Carlo exceedance and
the sizing cannot disagree on what a limit means.

The design (the layout's, or a sized one) is written into the layout tree before sampling,
so a relative spread is relative to the design's value.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import numpy as np

from ..architecture import architecture_from_dict
from ..errors import InputError
from ..inputs.coupled import casing_with_samples
from ..model.fe import response as fe_response
from ..model.fe import ritz
from ..model.fe.band import band_maxima
from ..model.fe.casing import engine_modes_first
from ..model.fe.modes import damped_mode_near, synchronous_eigenpairs, synchronous_eigenvalues
from ..model.fe.rotor import assemble
from ..quantities import active as active_quantities
from ..quantities import point_values
from ..sizing.fe_problem import WINDMILL_GRID, intact_stiffness, solve_parameters
from ..sizing.fe_rows import Branch, FEContext, tracked_counts
from ..sizing.rows import build_rows
from .branching import design_branch
from .layout import design_architecture, design_tree
from .margins import MARGIN_STEPS, row_margins
from .samples import sample_architecture, simulate_chunk, transient_rows
from .spec import BoundSpec, tree_set

#: critical speeds reported: those of the nominal design up to this multiple of redline (as analyze)
CEILING_FRACTION = 2.0
#: samples per batch: the stacked matrices of 1000 samples of a 25-node rotor take about 100 MB
DEFAULT_CHUNK = 1000

RESPONSE_METHODS, EIGEN_METHODS = ("banded", "dense"), ("ritz", "dense")
#: rows the batched evaluation does not carry, and why
NOT_EVALUATED = {
    "transient": "needs the blade-off simulation of each sample: --transient-samples K simulates the first K",
}


@dataclass
class BatchResult:
    """One batch: every quantity and every row's exceedance flag, one entry per sample."""

    quantities: dict        # name -> (S,) float
    exceeded: dict          # row name -> (S,) bool
    margins: dict = None    # row name -> (S,) margin [row units]: value - limit (upper), limit - value (lower)
    dense_eigen_solves: int = 0     # (sample, pencil) eigen-solves the certified Ritz route handed to dense
    dense_damped_solves: int = 0    # samples whose damped forward-1 mode the Newton route handed to dense

    @staticmethod
    def concatenate(parts: list) -> "BatchResult":
        q = {k: np.concatenate([p.quantities[k] for p in parts]) for k in parts[0].quantities}
        e = {k: np.concatenate([p.exceeded[k] for p in parts]) for k in parts[0].exceeded}
        m = ({k: np.concatenate([p.margins[k] for p in parts]) for k in parts[0].margins}
             if parts[0].margins is not None else None)
        return BatchResult(q, e, m, sum(p.dense_eigen_solves for p in parts),
                           sum(p.dense_damped_solves for p in parts))


class BatchEvaluator:
    """Evaluates one design of one layout under one constraint set for batches of samples.

    Parameters
    ----------
    architecture : the layout with the design written in (:func:`design_architecture`)
    constraints : the constraint set whose rows are checked
    bound : the uncertain inputs, bound to ``architecture`` (:func:`~.spec.bind`)
    response : "banded" (default: every speed at once with the rotor's block-tridiagonal structure,
        :func:`~sizer.model.fe.response.banded_responses`) or "dense" (a stacked dense solve per
        speed, :func:`~sizer.model.fe.response.solve_response`, as the analysis does)
    windmill_speeds : None (default): the windmill maxima and rows on the sizing's band speeds
        (the NLP's WINDMILL_GRID, moved onto an escaped maximum for a sized design); N: on N
        equally spaced band speeds as well (N = 61 is ``sizer analyze``'s grid)
    eigen : "ritz" (default: the lowest criticals only, by subspace iteration from the nominal
        rotor's modes with a certificate per sample, :mod:`sizer.model.fe.ritz`) or "dense"
        (every eigenvalue of every sample, :func:`~sizer.model.fe.modes.synchronous_eigenvalues`)
    """

    def __init__(self, architecture, constraints, bound: BoundSpec, response: str = "banded",
                 eigen: str = "ritz", windmill_speeds: int | None = None):
        if response not in RESPONSE_METHODS or eigen not in EIGEN_METHODS:
            raise ValueError(f"response must be one of {RESPONSE_METHODS}, eigen one of {EIGEN_METHODS}")
        if architecture.rotor.forward_backward:     # the batch's rows and criticals are the complex form's
            raise ValueError(f"{architecture.source}: supports per direction: the uncertainty batch takes "
                             "isotropic supports (the CLI runs such a layout on rigid ground)")
        self.response = response
        self.eigen = eigen
        self.ritz_start = None
        self.nominal_damped = None
        self.architecture = architecture
        self.constraints = constraints
        self.bound = bound
        self.tree = copy.deepcopy(dict(architecture.data))
        if architecture.form == "explicit":
            for i, s in enumerate(architecture.rotor.segments):
                self.tree["rotor"]["segment"][i]["elements"] = int(s.elements)
        self.params = solve_parameters(architecture, constraints, None)
        self.windmill_speeds = windmill_speeds
        self.grid = self._windmill_grid()
        self.omega = float(architecture.rotor.operating_speed_rad_s)
        self._rows = None
        self.branch = Branch(None, (), None)
        self.tracked = 1
        self._need_intact = True
        # the nominal design (every input at its nominal value): mode counts and the branch
        nominal = np.array([[b.nominal for b in bound.inputs]], dtype=float).reshape(1, len(bound.inputs))
        raw = self._solve(nominal)
        one = [np.asarray(a)[0] for a in (raw["mats"].K, raw["mats"].M, raw["mats"].P, raw["mats"].C)]
        _, modes = synchronous_eigenpairs(*one[:3], "forward")
        # on the coupled engine the engine modes below the rotor's first critical (as the sizing counts them)
        self.engine = engine_modes_first(replace(raw["mats"], K=one[0], M=one[1], P=one[2], C=one[3]), modes)
        fwd = raw["forward"][0] / self.omega
        ceiling = CEILING_FRACTION * self.omega
        self.n_forward = max(1, int(np.sum(raw["forward"][0] <= ceiling)))
        self.n_backward = int(np.sum(raw["backward"][0] <= ceiling))
        intact = raw["intact"][0] / self.omega if raw["intact"] is not None else None
        self.branch = design_branch(constraints, self.params, fwd, intact, architecture, self.engine)
        n_fwd, self.n_intact = tracked_counts(constraints, self.branch)
        self.tracked = max(n_fwd, self.n_forward, 1)
        self._need_intact = self.n_intact > 0
        self.banded = ritz.is_block_tridiagonal(raw["mats"])
        if eigen == "ritz" and self.banded:
            self.ritz_start = self._ritz_start(raw["rotor"], raw["mats"])
        if any(r.needs_damped_mode for r in self.evaluated_rows()):
            e = self.engine
            self.nominal_damped = damped_mode_near(*one, float(raw["forward"][0][e]), modes[:, e])

    def _ritz_start(self, rotor, mats):
        """The nominal rotor's modes: the start of every sample's certified Ritz solve."""
        def one(a):
            return np.asarray(a)[0]

        pencils = {"forward": (one(mats.K), one(mats.M), one(mats.P), "forward"),
                   "backward": (one(mats.K), one(mats.M), one(mats.P), "backward")}
        counts = {"forward": self.tracked, "backward": self.n_backward, "intact": self.n_intact}
        stiff = intact_stiffness(rotor)
        if stiff and self.n_intact:
            mi = assemble(rotor, bearing_stiffness=stiff)
            pencils["intact"] = (one(mi.K), one(mi.M), one(mi.P), "forward")
        return ritz.RitzStart.from_nominal(pencils, counts)

    # ----------------------------------------------------------------- pickling (Dask, processes)
    def __getstate__(self):
        state = dict(self.__dict__)
        state["_rows"] = None       # the rows are closures: rebuilt where they are used
        return state

    @property
    def rows(self) -> list:
        if self._rows is None:
            self._rows = build_rows(self.constraints, "fe", rotor=self.architecture.rotor, branch=self.branch,
                                    layout_name=self.architecture.name)
        return self._rows

    def evaluated_rows(self) -> list:
        """The physical rows the batch carries (the bore-open geometry rows are not limits)."""
        return [r for r in self.rows if r.physical and not skipped(r)]

    def skipped_rows(self) -> list:
        return [{"constraint": r.name, "reason": NOT_EVALUATED[skipped(r)]} for r in self.rows if skipped(r)]

    def _windmill_grid(self):
        band = self.constraints.critical_speed.get("windmill_band_rad_s") or self.architecture.windmill_band_rad_s
        grid = [self.params[f"windmill_grid_{i}"] for i in range(WINDMILL_GRID) if f"windmill_grid_{i}" in self.params]
        if not grid:
            grid = [float(w) for w in np.linspace(band[0], band[1], WINDMILL_GRID)] if band else []
        if self.windmill_speeds and band:
            grid = sorted(set(float(w) for w in grid) | set(float(w) for w in np.linspace(band[0], band[1],
                                                                                      self.windmill_speeds)))
        return grid

    def windmill_description(self) -> str:
        if not self.grid:
            return ""
        how = (f"the sizing's {len(self.grid)} band speeds" if not self.windmill_speeds else
               f"{len(self.grid)} band speeds ({self.windmill_speeds} equally spaced with the sizing's)")
        return f"windmill maxima over {how}, {self.grid[0]:.1f}-{self.grid[-1]:.1f} rad/s"

    # ----------------------------------------------------------------- one batch
    def _inputs(self, values: np.ndarray):
        """The batch's rotor and solve-time parameters from sample values (S, d) [SI]."""
        values = np.asarray(values, dtype=float)
        S = values.shape[0]
        tree = copy.deepcopy(self.tree)
        params = dict(self.params)
        layout_keys = False
        casing = {}
        for j, b in enumerate(self.bound.inputs):
            col = np.array(values[:, j], dtype=float)
            if b.target == "layout" and b.parts[0] == "structure":     # set on the engine casing itself
                casing[tuple(b.parts)] = col
            elif b.target == "layout":
                tree_set(tree, list(b.parts), col)
                layout_keys = True
            else:
                params[b.param] = col
        arch = self.architecture
        if layout_keys:
            try:
                arch = architecture_from_dict(tree, self.bound.spec.source, validated=True)
            except InputError as exc:
                raise InputError(self.bound.spec.source, allowed=f"some samples make an invalid layout: "
                                 f"{exc.key}: {exc.allowed}; narrow or truncate the distributions",
                                 has_value=False) from None
        if layout_keys and self.architecture.coupled:
            arch = arch.on_structure()
        rotor = arch.rotor
        if casing:
            rotor = replace(rotor, casing=casing_with_samples(rotor.casing, casing))
        if rotor.batch_shape() != (S,):      # no layout key varies (or a batch of 1): a stack all the same
            rotor = replace(rotor, eccentricity_m=rotor.eccentricity_m + np.zeros(S))
        return rotor, params

    def _solve(self, values):
        rotor, params = self._inputs(values)
        mats = assemble(rotor)
        stiff = intact_stiffness(rotor)
        mi = assemble(rotor, bearing_stiffness=stiff) if stiff and self._need_intact else None
        dense_solves = 0
        shapes = None           # (S, n, k) forward 1..k mode shapes, for the damped mode's check
        if self.ritz_start is not None:
            solved = ritz.lowest_synchronous_eigenvalues(
                mats.K, mats.M, mats.P, self.ritz_start, {"intact": mi.K} if mi is not None else None,
                vectors=("forward",) if self.nominal_damped is not None else (), blocks=fe_response.node_blocks(mats))
            spectra, dense_solves = solved[:2]
            shapes = solved[2]["forward"] if len(solved) > 2 else None
            w2 = spectra.omega_sq
            S = mats.K.shape[0]
            forward, intact = np.sqrt(w2["forward"]), np.sqrt(w2["intact"]) if "intact" in w2 else None
            backward = np.sqrt(w2["backward"]) if "backward" in w2 else np.zeros((S, 0))
        else:
            spectra = synchronous_eigenvalues(mats.K, mats.M, mats.P)
            forward, backward = np.sqrt(spectra.omega_sq["forward"]), np.sqrt(spectra.omega_sq["backward"])
            intact = (np.sqrt(synchronous_eigenvalues(mi.K, mi.M, mi.P, ("forward",)).omega_sq["forward"])
                      if mi is not None else None)
        speeds = [self.omega] + list(self.grid)
        if self.response == "banded":
            qs = fe_response.banded_responses(rotor, mats, speeds)
        else:
            qs = [fe_response.solve_response(rotor, mats, w) for w in speeds]
        wind = [(w, qw.real, qw.imag) for w, qw in zip(self.grid, qs[1:])]
        return {"rotor": rotor, "params": params, "mats": mats, "forward": forward, "backward": backward,
                "intact": intact, "q": qs[0], "windmill": wind, "dense_eigen_solves": dense_solves,
                "forward_shapes": shapes}

    def _windmill_maxima(self, rotor, mats, forward, grid_points):
        """Each sample's windmilling maxima, by the analysis's search (:func:`~sizer.model.fe.band.
        band_maxima`): the band speeds, every forward critical inside the band and each interior local
        maximum refined; and the responses at each quantity's maximum, as further windmill points
        (so that the rows judge the maxima). A sample with no damper and a forward critical in the
        band has no finite maximum (+inf; its rows are exceeded)."""
        lo, hi = self.grid[0], self.grid[-1]
        S = forward.shape[0]
        inside = np.where((forward > lo) & (forward < hi), forward, np.nan)
        undamped = ~np.any(np.asarray(mats.C) != 0, axis=(-2, -1))
        first = np.min(np.where(np.isfinite(inside), inside, np.inf), axis=1)
        unbounded = np.where(undamped & np.isfinite(first), first, np.nan)
        inside = np.where(undamped[:, None], np.nan, inside)        # no solve at an undamped resonance
        extra = inside[:, np.any(np.isfinite(inside), axis=0)]
        points = [(np.full(S, float(w)), qr, qi) for w, qr, qi in grid_points]
        if extra.shape[1]:
            speeds = np.where(np.isfinite(extra), extra, lo).T        # (W, S); NaN entries solved at the edge
            qs = fe_response.banded_responses(rotor, mats, speeds) if self.banded else \
                [fe_response.solve_responses(rotor, mats, w) for w in speeds]
            points += [(np.where(np.isfinite(e), e, np.nan), q.real, q.imag) for e, q in zip(extra.T, qs)]
        of = point_values("limits.windmill")
        values = [fe_response.response_amplitudes(rotor, mats, w, qr + 1j * qi, values=of) for w, qr, qi in points]
        speeds = np.column_stack([w for w, _, _ in points])
        found = band_maxima(lambda rows, w: fe_response.response_amplitudes(rotor.take(rows), mats.take(rows), w,
                                                                            values=of),
                            speeds, {k: np.column_stack([v[k] for v in values]) for k in values[0]}, unbounded)
        # a maximum at one of the evaluated speeds is already among the points: only the refined
        # (between-speed) ones, and the unbounded samples, need the response at their own speed
        evaluated = np.column_stack([np.broadcast_to(w, (S,)) for w, _, _ in points])
        targets = []
        for name in found.value:
            w = np.where(np.isfinite(unbounded), unbounded * (1.0 + 1e-9), found.speed[name])
            if not np.all(np.any(np.isclose(evaluated, w[:, None], rtol=0.0, atol=0.0), axis=1)):
                targets.append(w)
        if not targets:
            return found, []
        speeds = np.array(targets)                                     # (W, S)
        qs = fe_response.banded_responses(rotor, mats, speeds) if self.banded else \
            [fe_response.solve_responses(rotor, mats, w) for w in speeds]
        return found, [(w, q.real, q.imag) for w, q in zip(speeds, qs)]

    def __call__(self, values, margins: bool = False) -> BatchResult:
        """Every quantity and every evaluated row's exceedance for the samples ``values`` (S, d);
        with ``margins`` also each row's margin in row units (:func:`row_margins`)."""
        raw = self._solve(values)
        S = np.asarray(values).shape[0]
        rotor, mats, q = raw["rotor"], raw["mats"], raw["q"]
        omega = self.omega
        fwd, bwd = raw["forward"], raw["backward"]
        n_track = min(self.tracked, fwd.shape[1])
        intact = raw["intact"]
        damped, dense_damped = None, 0
        e = self.engine         # the rotor's first forward critical (after the engine modes)
        if self.nominal_damped is not None:
            if self.banded:
                lam, dense_damped = ritz.damped_modes_near_nominal(mats.K, mats.M, mats.P, mats.C, fwd[:, e],
                                                                   *self.nominal_damped, raw["forward_shapes"],
                                                                   blocks=fe_response.node_blocks(mats), mode=e)
            else:
                lam = ritz.dense_damped_modes(mats.K, mats.M, mats.P, mats.C, fwd[:, e], mode=e)
                dense_damped = S
            damped = (lam.real, lam.imag)
        wind, maxima = raw["windmill"], None
        if wind:
            maxima, at_maxima = self._windmill_maxima(rotor, mats, fwd, wind)
            wind = wind + at_maxima
        ctx = FEContext(rotor, mats, omega, q.real, q.imag, [fwd[:, j] / omega for j in range(n_track)],
                        [intact[:, j] / omega for j in range(min(self.n_intact, intact.shape[1]))]
                        if intact is not None else [], raw["params"], {}, wind, damped_mode=damped)

        def full(x):
            return np.array(np.broadcast_to(np.asarray(x, dtype=float), (S,)))

        out = {"critical_speed_rad_s": full(fwd[:, 0])}
        for j in range(1, self.n_forward):
            out[f"critical_speeds.forward_{j + 1}.speed_rad_s"] = full(fwd[:, j])
        for j in range(self.n_backward):
            out[f"critical_speeds.backward_{j + 1}.speed_rad_s"] = full(bwd[:, j])
        if damped is not None:
            out["damping_ratio_forward_1"] = full(-damped[0] / np.hypot(*damped)) + 0.0    # no -0.0
        registry, point = active_quantities(), ctx.redline_outputs

        def registered(kind, subject=""):
            """The registered quantities of one subject at the FBO speed, by their JSON names (in their order)."""
            values = {q.json_of(subject): full(q.peak_value(point, subject)) for q in registry
                      if q.point is not None and q.subject == kind}
            return dict(sorted(values.items()))

        out.update({q.json_of(): full(q.design(ctx, "")) for q in registry if q.design is not None})
        out["fan_mass_kg"] = full(rotor.fan.mass_kg)
        out["eccentricity_m"] = full(rotor.eccentricity_m)
        out["unbalance_force_N"] = full(fe_response.unbalance_force_N(rotor, omega))
        out.update(registered(None))
        for name in ctx.bearings:
            out.update(registered("bearing", name))
        for name, m in ctx.mounts.items():
            out[f"mounts.{name}.static_N"] = full(m["static"])
            out[f"mounts.{name}.rotating_N"] = full(np.sqrt(m["rotating_sq"]))
            out.update(registered("mount", name))
        for s in rotor.segments:
            out.update(registered("segment", s.name))
        rows = fe_response.stress_outputs(rotor, mats, omega, q.real, q.imag)
        for i, s in enumerate(rotor.segments):
            sel = [r for r in rows if r[0] == i]
            out[f"stress.{s.name}.max_bending_moment_Nm"] = np.sqrt(np.max([full(r[3]) for r in sel], axis=0))
            out[f"stress.{s.name}.max_shear_N"] = np.sqrt(np.max([full(r[4]) for r in sel], axis=0))
            out[f"stress.{s.name}.max_von_mises_Pa"] = np.sqrt(np.max([full(r[5]) for r in sel], axis=0))
        if maxima is not None:
            for name, value in maxima.value.items():
                out[f"windmill.{name}.value"] = value
        exceeded = {}
        for row in self.evaluated_rows():
            res = [full(r) for r in row.residuals(ctx)]
            exceeded[row.name] = np.max(res, axis=0) > 0.0 if res else np.zeros(S, dtype=bool)
        marg = {row.name: row_margins(row, ctx, S) for row in self.evaluated_rows()} if margins else None
        return BatchResult(out, exceeded, marg, raw["dense_eigen_solves"], dense_damped)



def skipped(row) -> str | None:
    """Why the batched evaluation does not carry ``row`` (a key of NOT_EVALUATED), or None."""
    if row.load_case == "transient":
        return "transient"
    return None


def evaluate_chunk(evaluator: BatchEvaluator, values) -> BatchResult:
    """A module-level function for the executors (pickled by reference)."""
    return evaluator(values)


def evaluate_chunk_margins(evaluator: BatchEvaluator, values) -> BatchResult:
    """As :func:`evaluate_chunk`, with every row's margin per sample."""
    return evaluator(values, margins=True)


__all__ = ["BatchEvaluator", "BatchResult", "CEILING_FRACTION", "DEFAULT_CHUNK", "EIGEN_METHODS", "MARGIN_STEPS",
           "NOT_EVALUATED", "RESPONSE_METHODS", "design_architecture", "design_branch", "design_tree",
           "evaluate_chunk", "evaluate_chunk_margins", "row_margins", "sample_architecture", "simulate_chunk",
           "skipped", "transient_rows"]
