"""The FE sizing NLP's solve-time side: the rotor as a parameter vector, the limits and other
solve-time inputs by name, the windmill grid, the robust backoffs and IPOPT's options.

Every layout parameter that is not a design variable, and every limit, is an entry of the NLP's
parameter vector p (:mod:`.fe_problem`), so one NLP serves a whole what-if sweep.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .._counts import WINDMILL_GRID
from ..constraints import ConstraintSet
from ..model.fe import response as fe_response
from ..model.fe.rotor import MountLayout, Point, RotorModel, assemble
from .fe_rows import Branch, exclusion_bands
from .problem import IPOPT_OPTIONS, WARM_START_OPTIONS

#: speeds of the verification's fine grid over the windmill band (the NLP's WINDMILL_GRID speeds,
#: sizer._counts, are moved onto a maximum that escapes between them)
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
    c = rotor.casing
    if c is not None:
        out += [(f"casing.{f}", getattr(c, f)) for f in CASING_LEAVES if getattr(c, f) is not None]
        out.append(("casing.cg.offset_m", c.cg.offset_m))
        for i, m in enumerate(c.mounts):
            out += [(f"casing.mounts.{i}.{f}", getattr(m, f)) for f in MOUNT_LEAVES if getattr(m, f) is not None]
            out.append((f"casing.mounts.{i}.at.offset_m", m.at.offset_m))
        out += [(f"casing.bearing_points.{i}.offset_m", p.offset_m) for i, (_, p) in enumerate(c.bearing_points)]
        for i, h in enumerate(c.housings):
            out += [(f"casing.housings.{i}.{f}", getattr(h, f)) for f in HOUSING_LEAVES if getattr(h, f) is not None]
    return [(k, v) for k, v in out]


#: the casing's scalar fields that are solve-time parameters (the pylon's only with a pylon)
CASING_LEAVES = ("mass_kg", "transverse_inertia_kg_m2", "pylon_mass_kg", "pylon_stiffness_N_per_m",
                 "pylon_damping_Ns_per_m", "pylon_stiffness_y_N_per_m", "pylon_damping_y_Ns_per_m")
#: a support's y stiffness and damper are leaves where given (per direction; None: isotropic)
HOUSING_LEAVES = ("stiffness_N_per_m", "mass_kg", "damping_Ns_per_m", "stiffness_y_N_per_m", "damping_y_Ns_per_m")
MOUNT_LEAVES = ("stiffness_N_per_m", "damping_Ns_per_m", "stiffness_y_N_per_m", "damping_y_Ns_per_m")


def _casing_with_leaves(c, values: dict):
    if c is None:
        return None
    mounts = tuple(replace(m, at=Point(m.at.station, values.get(f"casing.mounts.{i}.at.offset_m", m.at.offset_m)),
                           **{f: values.get(f"casing.mounts.{i}.{f}", getattr(m, f))
                              for f in MOUNT_LEAVES if getattr(m, f) is not None})
                   for i, m in enumerate(c.mounts))
    points = tuple((n, Point(p.station, values.get(f"casing.bearing_points.{i}.offset_m", p.offset_m)))
                   for i, (n, p) in enumerate(c.bearing_points))
    housings = tuple(replace(h, **{f: values.get(f"casing.housings.{i}.{f}", getattr(h, f)) for f in HOUSING_LEAVES
                                   if getattr(h, f) is not None})
                     for i, h in enumerate(c.housings))
    return replace(c, mounts=mounts, bearing_points=points, housings=housings,
                   cg=Point(c.cg.station, values.get("casing.cg.offset_m", c.cg.offset_m)),
                   **{f: values.get(f"casing.{f}", getattr(c, f)) for f in CASING_LEAVES if getattr(c, f) is not None})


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
                   casing=_casing_with_leaves(rotor.casing, values),
                   **{f: values.get(f, getattr(rotor, f)) for f in ("eccentricity_m", "operating_speed_rad_s",
                                                                    "lp_shaft_torque_Nm")})


def topology_key(rotor: RotorModel) -> tuple:
    """What fixes the NLP's shape on the rotor side."""
    return (rotor.theory, tuple((s.name, s.elements, s.carries_torque) for s in rotor.segments),
            tuple((d.name, d.station) for d in rotor.disks),
            tuple((b.name, b.station, b.intact_stiffness_N_per_m is not None) for b in rotor.bearings),
            tuple(getattr(rotor.mounts, n).station for n in ("front", "rear", "centre_of_gravity", "thrust_point")),
            None if rotor.casing is None else (
                rotor.casing.cg.station, rotor.casing.pylon_mass_kg is not None,
                tuple((m.name, m.at.station) for m in rotor.casing.mounts),
                tuple((n, p.station) for n, p in rotor.casing.bearing_points),
                tuple(h.bearing for h in rotor.casing.housings),
                # the forward/backward form's shape: which supports are given per direction, and the
                # rotor bearings' per-direction ratios (layout constants, not parameters)
                tuple(m.isotropic for m in rotor.casing.mounts), tuple(h.isotropic for h in rotor.casing.housings),
                rotor.casing.pylon_stiffness_y_N_per_m is None, rotor.casing.pylon_damping_y_Ns_per_m is None,
                tuple((d.bearing, tuple(d.stiffness_ratios), d.damping_ratios)
                      for d in rotor.casing.bearing_directions)))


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


# ------------------------------------------------------------------------------ scales and structure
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
    # (r, phi) per node; the casing's (u, psi) with psi a slope over about a metre, the pylon's w
    extra = [] if ref.casing is None else [1.0] * ref.casing.dof_count
    dof_scale = np.concatenate([np.tile([1.0, 1.0 / ell], ref.node_count), extra])
    if ref.forward_backward:        # both halves of the forward/backward form alike
        dof_scale = np.tile(dof_scale, 2)
    q_ref = float(_pow2([float(ref.eccentricity_m)])[0])
    return {"var": var_scale, "k_diag": k_diag, "dof": dof_scale, "q": q_ref * dof_scale}


def structure_key(architecture, constraints: ConstraintSet, branch: Branch, damped: bool) -> tuple:
    scales = nlp_scales(architecture)
    return ("fe", topology_key(architecture.rotor), tuple(v.name for v in architecture.variables("fe")),
            constraints.objective, tuple(sorted(constraints.limits)), tuple(sorted(constraints.strength)),
            tuple(sorted(constraints.critical_speed)), tuple(sorted(constraints.windmill_limits)),
            tuple(sorted(constraints.transient_limits)), branch, damped,
            tuple(tuple(np.round(np.log2(v)).astype(int)) for v in scales.values()))
