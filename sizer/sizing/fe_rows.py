"""The constraint rows of the FE sizing problem, written once for the NLP and the checks.

Each row is a physical limit (a bearing deflection, a mount load, a stress, a critical
speed) whose ``residuals`` are normalised smooth expressions that must be <= 0, and
whose ``value`` is the quantity a report shows. Both take an :class:`FEContext`, which
holds CasADi symbols inside the NLP and numbers when a design is checked, so the NLP
and its verification cannot drift apart.

Smooth forms (no abs, no max, no sqrt of a signed quantity):

* amplitude |z| <= U                 ->  (z_re^2 + z_im^2) / U^2 - 1 <= 0
* mount peak |S| + |A| <= U          ->  |A|^2 - (U - S)^2 <= 0, S - U <= 0 and the same with -S
* von Mises, every element end       ->  sigma_vM^2 / U^2 - 1 <= 0
* torsional buckling                 ->  tau^2 / (k_d tau_cr)^2 - 1 <= 0
* critical speed s_j = omega_j / omega_redline against a fraction or a band edge: linear
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..constraints import ConstraintSet, limit_info, strength_info
from ..errors import InputError
from ..model.fe import response as fe_response
from ..model.fe.elements import section_properties

#: Donnell's long-tube torsional buckling coefficient: tau_cr = C E (t/R)^(3/2) / (1 - nu^2)^(3/4)
#: (as quoted in Young & Budynas, Roark's Formulas for Stress and Strain, 7th ed., Table 15.2).
DONNELL_LONG_TUBE = 0.272


@dataclass
class FEContext:
    """What the rows read: the rotor at a design, its matrices, the redline response and the
    tracked forward critical speeds (as fractions of redline), and the solve-time parameters."""

    rotor: Any
    mats: Any
    omega: Any
    q_re: Any
    q_im: Any
    forward: list               # s_j = omega_j / omega_redline, j = 1.. (post-fuse)
    intact: list                # the same for the intact front support
    params: dict                # limit values and other solve-time inputs [SI]
    design: dict
    bearings: dict = field(default_factory=dict)
    mounts: dict = field(default_factory=dict)
    stress: list = field(default_factory=list)

    def __post_init__(self):
        self.bearings = fe_response.bearing_outputs(self.rotor, self.mats, self.omega, self.q_re, self.q_im)
        self.mounts = fe_response.mount_outputs(self.rotor, self.bearings)

    def stress_rows(self, torque_factor):
        """Per element end: (segment index, moment^2, von Mises^2 with the design torque)."""
        cache = self.__dict__.setdefault("_stress_cache", {})
        key = id(torque_factor) if not isinstance(torque_factor, float) else torque_factor
        if key in cache:
            return cache[key]
        out = cache[key] = []
        seg_of = self.rotor.element_segments()
        for e, ends in enumerate(fe_response.element_end_forces(self.rotor, self.mats, self.omega, self.q_re,
                                                                self.q_im)):
            s = self.rotor.segments[seg_of[e]]
            torque = self.rotor.lp_shaft_torque_Nm * torque_factor if s.carries_torque else 0.0
            for (_, _, m_re, m_im) in ends:
                m_sq = m_re**2 + m_im**2
                out.append((seg_of[e], m_sq, fe_response.von_mises_squared(m_sq, torque, s.inner_radius_m,
                                                                             s.outer_radius_m)))
        return out

    @property
    def fan_displacement(self):
        i = self.mats.fan_dof
        return self.q_re[i], self.q_im[i]

    @property
    def fan_tilt(self):
        i = self.mats.fan_dof + 1
        return self.q_re[i], self.q_im[i]


@dataclass(frozen=True)
class FERow:
    """One constraint of the FE sizing problem.

    kind : "upper" (value <= limit) or "lower" (value >= limit), for reports
    limit_key : the constraint-file key of the limit (or "" for geometry rows)
    param : the entry of the NLP parameter vector that holds the limit
    residuals : ctx -> list of expressions that must be <= 0 (normalised, smooth)
    value : ctx -> the reported value (numpy only; may take a sqrt)
    """

    name: str
    kind: str
    unit: str
    limit_key: str
    param: str
    description: str
    residuals: Callable
    value: Callable
    physical: bool = True
    load_case: str | None = "dynamic"


def _sq(re, im):
    return re**2 + im**2


def _amplitude_row(name, unit, key, description, getter):
    def residuals(ctx, key=key, getter=getter):
        re, im = getter(ctx)
        return [_sq(re, im) / ctx.params[key] ** 2 - 1.0]

    def value(ctx, getter=getter):
        re, im = getter(ctx)
        return float(np.sqrt(_sq(re, im)))

    return FERow(name, "upper", unit, f"limits.{key}", key, description, residuals, value)


def _mount_row(name, key, description, mount):
    def residuals(ctx, key=key, mount=mount):
        m = ctx.mounts[mount]
        u, s = ctx.params[key], m["static"]
        a_sq = m["rotating_sq"]
        return [(a_sq - (u - s) ** 2) / u**2, (s - u) / u, (a_sq - (u + s) ** 2) / u**2, (-s - u) / u]

    def value(ctx, mount=mount):
        m = ctx.mounts[mount]
        return abs(float(m["static"])) + float(np.sqrt(m["rotating_sq"]))

    return FERow(name, "upper", "N", f"limits.{key}", key, description, residuals, value)


def _bearing_getter(name, what):
    return lambda ctx: (ctx.bearings[name][f"{what}_re"], ctx.bearings[name][f"{what}_im"])


#: No forward critical within +-20 % of the FBO speed unless a set says otherwise: the rotor
#: runs there for the 15 s after the release (CS-E 810), and the branch taken from the layout
#: keeps the shaft-bending mode above 1.2 x redline. ``exclusion_bands_fraction_of_redline =
#: []`` in a set removes it.
DEFAULT_EXCLUSION_BANDS = ((0.8, 1.2),)


def exclusion_bands(constraints: ConstraintSet) -> list:
    """The set's exclusion bands (fractions of redline), or the default."""
    crit = constraints.critical_speed
    if "exclusion_bands_fraction_of_redline" in crit:
        return [tuple(b) for b in crit["exclusion_bands_fraction_of_redline"]]
    return list(DEFAULT_EXCLUSION_BANDS)


def exclusion_band_key(constraints: ConstraintSet) -> str:
    crit = constraints.critical_speed
    key = "critical_speed.exclusion_bands_fraction_of_redline"
    return key if key.split(".")[1] in crit else key + " (default)"


@dataclass(frozen=True)
class Branch:
    """How many tracked forward criticals lie below each band edge, for one branch of the NLP.

    windmill : modes below the windmill band (None: no band); bands : per exclusion band;
    intact : modes of the intact state below the operating range (None: no intact check)
    """

    windmill: int | None
    bands: tuple
    intact: int | None

    def label(self) -> str:
        parts = []
        if self.windmill is not None:
            parts.append("windmill below" if self.windmill else "windmill above")
        for i, k in enumerate(self.bands):
            parts.append(f"band {i + 1}: {k} below")
        if self.intact is not None:
            parts.append(f"intact: {self.intact} below idle")
        return ", ".join(parts) or "single"

    @property
    def side(self) -> str | None:
        if self.windmill is None:
            return None
        return "below" if self.windmill else "above"


def tracked_counts(constraints: ConstraintSet, branch: Branch) -> tuple[int, int]:
    """(post-fuse forward modes, intact forward modes) the NLP tracks for a branch."""
    n = 1 if "max_fraction_of_redline" in constraints.critical_speed else 0
    if branch.windmill is not None:
        n = max(n, branch.windmill + 1)
    for k in branch.bands:
        n = max(n, k + 1)
    ni = 0 if branch.intact is None else branch.intact + 1
    return n, ni


def critical_rows(constraints: ConstraintSet, branch: Branch) -> list[FERow]:
    """Critical-speed rows of a branch; s_j are fractions of redline (ctx.forward[j-1])."""
    crit = constraints.critical_speed
    rows = []
    if "max_fraction_of_redline" in crit:
        rows.append(FERow("critical_speed_fraction", "upper", "-", "critical_speed.max_fraction_of_redline",
                          "max_fraction_of_redline", "first forward critical speed / FBO speed (supercritical)",
                          lambda c: [c.forward[0] - c.params["max_fraction_of_redline"]],
                          lambda c: float(c.forward[0]), load_case=None))
    if branch.windmill is not None:
        k = branch.windmill
        lo_key, hi_key, sep = "windmill_low_rad_s", "windmill_high_rad_s", "windmill_separation"
        if k >= 1:
            rows.append(FERow(f"windmill_separation_below (forward {k})", "lower", "-",
                              "critical_speed.windmill_separation", sep,
                              f"1 - omega_{k} / band low edge: forward critical {k} below the windmill band",
                              lambda c, k=k: [c.params[sep] - (1.0 - c.forward[k - 1] * c.omega / c.params[lo_key])],
                              lambda c, k=k: float(1.0 - c.forward[k - 1] * c.omega / c.params[lo_key]),
                              load_case=None))
        rows.append(FERow(f"windmill_separation_above (forward {k + 1})", "lower", "-",
                          "critical_speed.windmill_separation", sep,
                          f"omega_{k + 1} / band high edge - 1: forward critical {k + 1} above the windmill band",
                          lambda c, k=k: [c.params[sep] - (c.forward[k] * c.omega / c.params[hi_key] - 1.0)],
                          lambda c, k=k: float(c.forward[k] * c.omega / c.params[hi_key] - 1.0), load_case=None))
    for i, k in enumerate(branch.bands):
        lo, hi = f"band_{i}_low", f"band_{i}_high"
        key = exclusion_band_key(constraints).replace("_redline", f"_redline[{i}]", 1)
        if k >= 1:
            rows.append(FERow(f"exclusion_band_{i + 1}_below (forward {k})", "upper", "-", f"{key}[0]", lo,
                              f"forward critical {k} / FBO speed below exclusion band {i + 1}",
                              lambda c, k=k, lo=lo: [c.forward[k - 1] / c.params[lo] - 1.0],
                              lambda c, k=k: float(c.forward[k - 1]), load_case=None))
        rows.append(FERow(f"exclusion_band_{i + 1}_above (forward {k + 1})", "lower", "-", f"{key}[1]", hi,
                          f"forward critical {k + 1} / FBO speed above exclusion band {i + 1}",
                          lambda c, k=k, hi=hi: [1.0 - c.forward[k] / c.params[hi]],
                          lambda c, k=k: float(c.forward[k]), load_case=None))
    if branch.intact is not None:
        k = branch.intact
        if k >= 1:
            rows.append(FERow(f"intact_below_idle (forward {k})", "upper", "-", "critical_speed.intact_margin",
                              "intact_low", f"intact forward critical {k} / FBO speed below idle x (1 - margin)",
                              lambda c, k=k: [c.intact[k - 1] / c.params["intact_low"] - 1.0],
                              lambda c, k=k: float(c.intact[k - 1]), load_case=None))
        rows.append(FERow(f"intact_above_redline (forward {k + 1})", "lower", "-", "critical_speed.intact_margin",
                          "intact_high", f"intact forward critical {k + 1} / FBO speed above 1 + margin",
                          lambda c, k=k: [1.0 - c.intact[k] / c.params["intact_high"]],
                          lambda c, k=k: float(c.intact[k]), load_case=None))
    return rows


def _check_names(constraints: ConstraintSet, rotor, layout_name: str):
    for key in constraints.limits:
        if key.startswith("bearing_"):
            name = key[len("bearing_"):].removesuffix("_deflection_m").removesuffix("_N")
            if name not in rotor.bearing_names:
                raise InputError(constraints.source, f"limits.{key}", allowed=f"{layout_name} has no bearing "
                                 f"'{name}'; its bearings are {', '.join(rotor.bearing_names)}", has_value=False)
    for key in constraints.strength:
        if key.endswith("_allowable_stress_Pa"):
            seg = key.removesuffix("_allowable_stress_Pa")
            if seg not in rotor.segment_names:
                raise InputError(constraints.source, f"strength.{key}", allowed=f"{layout_name} has no segment "
                                 f"'{seg}'; its segments are {', '.join(rotor.segment_names)}", has_value=False)


def build_rows(constraints: ConstraintSet, rotor, branch: Branch, layout_name: str) -> list[FERow]:
    """Every row of the set for this rotor's topology, in a fixed order."""
    _check_names(constraints, rotor, layout_name)
    rows: list[FERow] = []
    for key in constraints.limits:
        unit, meaning = limit_info(key)
        if key.startswith("bearing_") and key.endswith("_deflection_m"):
            name = key[len("bearing_"):-len("_deflection_m")]
            rows.append(_amplitude_row(f"{key} (dynamic)", unit, key, meaning, _bearing_getter(name, "deflection")))
        elif key.startswith("bearing_"):
            name = key[len("bearing_"):-len("_N")]
            rows.append(_amplitude_row(f"{key} (dynamic)", unit, key, meaning, _bearing_getter(name, "force")))
        elif key.startswith("mount_"):
            rows.append(_mount_row(f"{key} (dynamic)", key, meaning, key[len("mount_"):-len("_N")]))
        elif key == "fan_orbit_m":
            rows.append(_amplitude_row(key, unit, key, "fan orbit |r| at the FBO speed: rub allowance",
                                       lambda c: c.fan_displacement))
        elif key == "fan_tilt_rad":
            rows.append(_amplitude_row(key, unit, key, "fan tilt |phi| at the FBO speed: blade-tip rub",
                                       lambda c: c.fan_tilt))
        elif key == "shaft_mass_kg":
            rows.append(FERow(key, "upper", unit, f"limits.{key}", key, meaning,
                              lambda c: [c.rotor.shaft_mass_kg() / c.params["shaft_mass_kg"] - 1.0],
                              lambda c: float(c.rotor.shaft_mass_kg()), load_case=None))
    rows += strength_rows(constraints, rotor)
    rows += critical_rows(constraints, branch)
    for i, s in enumerate(rotor.segments):
        rows.append(FERow(f"{s.name}_inner_radius_m", "lower", "m", "", f"bore_{i}",
                          f"{s.name} bore radius >= 0 (wall no thicker than the radius)",
                          lambda c, i=i: [-(c.rotor.segments[i].inner_radius_m) / c.params[f"bore_{i}"]],
                          lambda c, i=i: float(c.rotor.segments[i].inner_radius_m), physical=False, load_case=None))
    return rows


def strength_rows(constraints: ConstraintSet, rotor) -> list[FERow]:
    """Von Mises at every element end, torsional buckling, minimum wall and maximum D/t."""
    st = constraints.strength
    rows = []
    for i, s in enumerate(rotor.segments):
        key = f"{s.name}_allowable_stress_Pa"
        if key in st:
            def residuals(c, i=i, key=key):
                return [vm_sq / c.params[key] ** 2 - 1.0
                        for seg, _, vm_sq in c.stress_rows(c.params["over_torque_factor"]) if seg == i]

            def value(c, i=i):
                return float(np.sqrt(max(float(vm) for seg, _, vm in c.stress_rows(c.params["over_torque_factor"])
                                         if seg == i)))

            rows.append(FERow(f"{s.name}_von_mises_Pa (dynamic)", "upper", "Pa", f"strength.{key}", key,
                              strength_info(key)[1] + ", largest over the segment's stations", residuals, value))
    if "buckling_knockdown" in st:
        for i, s in enumerate(rotor.segments):
            if not s.carries_torque:
                continue
            rows.append(FERow(f"{s.name}_torsional_buckling", "upper", "-", "strength.buckling_knockdown",
                              "buckling_knockdown", f"{s.name}: design shear stress / Donnell's long-tube buckling "
                              "stress, against the knock-down factor",
                              lambda c, i=i: [buckling_ratio_sq(c, i) / c.params["buckling_knockdown"] ** 2 - 1.0],
                              lambda c, i=i: float(np.sqrt(buckling_ratio_sq(c, i))), load_case=None))
    if "min_wall_m" in st:
        for i, s in enumerate(rotor.segments):
            rows.append(FERow(f"{s.name}_wall_m", "lower", "m", "strength.min_wall_m", "min_wall_m",
                              f"{s.name} wall thickness >= the minimum gauge",
                              lambda c, i=i: [1.0 - _wall(c, i) / c.params["min_wall_m"]],
                              lambda c, i=i: float(_wall(c, i)), load_case=None))
    if "max_diameter_to_wall" in st:
        for i, s in enumerate(rotor.segments):
            rows.append(FERow(f"{s.name}_diameter_to_wall", "upper", "-", "strength.max_diameter_to_wall",
                              "max_diameter_to_wall", f"{s.name} outer diameter / wall thickness",
                              lambda c, i=i: [(2.0 * c.rotor.segments[i].outer_radius_m - c.params["max_diameter_to_wall"]
                                               * _wall(c, i)) / (c.params["max_diameter_to_wall"]
                                                                 * c.params[f"wall_scale_{i}"])],
                              lambda c, i=i: float(2.0 * c.rotor.segments[i].outer_radius_m / _wall(c, i)),
                              load_case=None))
    return rows


def _wall(c, i):
    s = c.rotor.segments[i]
    return s.outer_radius_m - s.inner_radius_m


def buckling_ratio_sq(c, i):
    """(tau / tau_cr)^2 of segment i: tau = T_design R_o / J, tau_cr = 0.272 E (t/R)^1.5 / (1-nu^2)^0.75
    (R the mean radius); the row keeps it below the knock-down factor squared."""
    s = c.rotor.segments[i]
    _, inertia = section_properties(s.inner_radius_m, s.outer_radius_m)
    torque = c.rotor.lp_shaft_torque_Nm * c.params["over_torque_factor"]
    tau = torque * s.outer_radius_m / (2.0 * inertia)
    t = s.outer_radius_m - s.inner_radius_m
    r_mean = s.outer_radius_m - 0.5 * t
    tau_cr_sq = (DONNELL_LONG_TUBE * s.youngs_modulus_Pa) ** 2 * (t / r_mean) ** 3 / (1.0 - s.poisson_ratio**2) ** 1.5
    return tau**2 / tau_cr_sq


def objective_residuals(objective: str, ctx: FEContext, t_scaled, scale: float) -> list:
    """Epigraph rows of a peak objective: every candidate load <= t * scale (smooth)."""
    T = t_scaled * scale
    out = []
    if objective == "peak_mount_load":
        for m in ("front", "rear"):
            mo = ctx.mounts[m]
            s, a_sq = mo["static"], mo["rotating_sq"]
            out += [(a_sq - (T - s) ** 2) / scale**2, (s - T) / scale, (a_sq - (T + s) ** 2) / scale**2,
                    (-s - T) / scale]
    elif objective == "peak_bearing_load":
        for b in ctx.bearings.values():
            out.append((b["force_sq"] - T**2) / scale**2)
    return out


def objective_value(objective: str, ctx: FEContext) -> float:
    """The objective in SI with numpy: peak mount load, peak bearing force or shaft mass."""
    if objective == "peak_mount_load":
        return max(abs(float(m["static"])) + float(np.sqrt(m["rotating_sq"])) for m in ctx.mounts.values())
    if objective == "peak_bearing_load":
        return max(float(np.sqrt(b["force_sq"])) for b in ctx.bearings.values())
    return float(ctx.rotor.shaft_mass_kg())
