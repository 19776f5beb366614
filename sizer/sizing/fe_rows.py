"""The constraint rows of the FE sizing problem, written once for the NLP and the checks.

Each row is a physical limit (a bearing deflection, a mount load, a stress, a critical
speed) whose ``residuals`` are normalised smooth expressions that must be <= 0, and
whose ``value`` is the quantity a report shows. Both take an :class:`~.fe_context.FEContext`, which
holds CasADi symbols inside the NLP and numbers when a design is checked, so the NLP
and its verification cannot drift apart.

Smooth forms (no abs, no max, no sqrt of a signed quantity):

* amplitude |z| <= U                 ->  (z_re^2 + z_im^2) / U^2 - 1 <= 0
* mount peak |S| + |A| <= U          ->  |A|^2 - (U - S)^2 <= 0, S - U <= 0 and the same with -S
* von Mises, every element end       ->  sigma_vM^2 / U^2 - 1 <= 0
* torsional buckling                 ->  tau^2 / (k_d tau_cr)^2 - 1 <= 0
* critical speed s_j = omega_j / omega_redline against a fraction or a band edge: linear

The limits on the registry's quantities (bearings, mounts, the fan, the shaft mass) are made in
:mod:`.row`; this module holds the FE model's own rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constraints import ConstraintSet, strength_info
from ..model.fe.elements import section_properties
from ..model.fe.modes import API684_CAP, API684_OFFSET, API684_SLOPE, api684_required_margin
from .fe_context import FEContext
from .row import Row

#: Donnell's long-tube torsional buckling coefficient: tau_cr = C E (t/R)^(3/2) / (1 - nu^2)^(3/4)
#: (as quoted in Young & Budynas, Roark's Formulas for Stress and Strain, 7th ed., Table 15.2).
DONNELL_LONG_TUBE = 0.272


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
    engine : on the coupled engine, the engine modes (most of their kinetic energy in the casing,
        mounts and pylon) below the rotor's first forward critical: the rotor's rows (its first
        critical's fraction of redline, its damping, the one the run-down crosses) read forward
        ``engine + 1``, and the windmill count includes them
    """

    windmill: int | None
    bands: tuple
    intact: int | None
    api684: str | None = None       # "formula" or "cap": which term of API 617's min() the row holds
    engine: int = 0

    def label(self) -> str:
        parts = []
        if self.engine:
            parts.append(f"{self.engine} engine mode{'s' if self.engine > 1 else ''} below")
        if self.windmill is not None:
            parts.append("windmill below" if self.windmill > self.engine else "windmill above")
        for i, k in enumerate(self.bands):
            parts.append(f"band {i + 1}: {k} below")
        if self.intact is not None:
            parts.append(f"intact: {self.intact} below idle")
        if self.api684 is not None:
            parts.append("API 684: " + ("its formula" if self.api684 == "formula" else "its cap"))
        return ", ".join(parts) or "single"

    @property
    def side(self) -> str | None:
        if self.windmill is None:
            return None
        return "below" if self.windmill > self.engine else "above"


def tracked_counts(constraints: ConstraintSet, branch: Branch) -> tuple[int, int]:
    """(post-fuse forward modes, intact forward modes) the NLP tracks for a branch."""
    n = branch.engine + 1 if "max_fraction_of_redline" in constraints.critical_speed else 0
    if constraints.transient_limits:
        n = max([n] + crossed_criticals(branch))
    if branch.windmill is not None:
        n = max(n, branch.windmill + 1)
    for k in branch.bands:
        n = max(n, k + 1)
    ni = 0 if branch.intact is None else branch.intact + 1
    return n, ni


def critical_rows(constraints: ConstraintSet, branch: Branch, engine_any_order: bool = False) -> list[Row]:
    """Critical-speed rows of a branch; s_j are fractions of redline (ctx.forward[j-1]).

    engine_any_order : the engine modes may come in any order among themselves (supports per
        direction: the lateral and the vertical engine-on-mount modes cross as their stiffnesses move
        apart, and the NLP tracks each by its shape): a "below" row on forward k <= engine holds every
        tracked mode up to k below the edge, and an "above" row on forward k + 1 <= engine every tracked
        engine mode from k + 1 on above it: k engine modes below and the rest above, the same limits
        whatever their order. Above the engine modes (the rotor's) the order is the dense solve's, which
        the verification checks mode by mode; the intact state's rows need none of this: its tracked
        modes are checked in their order (:func:`sizer.sizing.fe_verify.verify` matches only the
        post-fuse engine modes by shape)"""
    crit = constraints.critical_speed
    rows = []

    def below(k):
        return range(k) if engine_any_order and k <= branch.engine else (k - 1,)

    def above(k):
        return range(k, branch.engine) if engine_any_order and k < branch.engine else (k,)
    if "max_fraction_of_redline" in crit:
        e = branch.engine
        rows.append(Row("critical_speed_fraction", "upper", "-", "critical_speed.max_fraction_of_redline",
                        "max_fraction_of_redline", "first forward rotor critical speed / FBO speed (supercritical)",
                        lambda c: [c.forward[e] - c.params["max_fraction_of_redline"]],
                        lambda c: float(c.forward[e]), load_case=None, quantity="critical_speed_fraction",
                        mode=e + 1))
    if branch.windmill is not None:
        k = branch.windmill
        lo_key, hi_key, sep = "windmill_low_rad_s", "windmill_high_rad_s", "windmill_separation"
        if k >= 1:
            rows.append(Row(f"windmill_separation_below (forward {k})", "lower", "-",
                            "critical_speed.windmill_separation", sep,
                            f"1 - omega_{k} / band low edge: forward critical {k} below the windmill band",
                            lambda c, k=k: [c.params[sep] - (1.0 - c.forward[j] * c.omega / c.params[lo_key])
                                            for j in below(k)],
                            lambda c, k=k: min(float(1.0 - c.forward[j] * c.omega / c.params[lo_key])
                                               for j in below(k)),
                            load_case=None, quantity="windmill_separation_below", mode=k))
        rows.append(Row(f"windmill_separation_above (forward {k + 1})", "lower", "-",
                        "critical_speed.windmill_separation", sep,
                        f"omega_{k + 1} / band high edge - 1: forward critical {k + 1} above the windmill band",
                        lambda c, k=k: [c.params[sep] - (c.forward[j] * c.omega / c.params[hi_key] - 1.0)
                                        for j in above(k)],
                        lambda c, k=k: min(float(c.forward[j] * c.omega / c.params[hi_key] - 1.0)
                                           for j in above(k)), load_case=None,
                        quantity="windmill_separation_above", mode=k + 1))
    for i, k in enumerate(branch.bands):
        lo, hi = f"band_{i}_low", f"band_{i}_high"
        key = exclusion_band_key(constraints).replace("_redline", f"_redline[{i}]", 1)
        if k >= 1:
            rows.append(Row(f"exclusion_band_{i + 1}_below (forward {k})", "upper", "-", f"{key}[0]", lo,
                            f"forward critical {k} / FBO speed below exclusion band {i + 1}",
                            lambda c, k=k, lo=lo: [c.forward[j] / c.params[lo] - 1.0 for j in below(k)],
                            lambda c, k=k: max(float(c.forward[j]) for j in below(k)), load_case=None,
                            quantity=f"exclusion_band_{i + 1}_below", mode=k))
        rows.append(Row(f"exclusion_band_{i + 1}_above (forward {k + 1})", "lower", "-", f"{key}[1]", hi,
                        f"forward critical {k + 1} / FBO speed above exclusion band {i + 1}",
                        lambda c, k=k, hi=hi: [1.0 - c.forward[j] / c.params[hi] for j in above(k)],
                        lambda c, k=k: min(float(c.forward[j]) for j in above(k)), load_case=None,
                        quantity=f"exclusion_band_{i + 1}_above", mode=k + 1))
    if branch.intact is not None:
        k = branch.intact
        if k >= 1:
            rows.append(Row(f"intact_below_idle (forward {k})", "upper", "-", "critical_speed.intact_margin",
                            "intact_low", f"intact forward critical {k} / FBO speed below idle x (1 - margin)",
                            lambda c, k=k: [c.intact[k - 1] / c.params["intact_low"] - 1.0],
                            lambda c, k=k: float(c.intact[k - 1]), load_case=None,
                            quantity="intact_below_idle", mode=k))
        rows.append(Row(f"intact_above_redline (forward {k + 1})", "lower", "-", "critical_speed.intact_margin",
                        "intact_high", f"intact forward critical {k + 1} / FBO speed above 1 + margin",
                        lambda c, k=k: [1.0 - c.intact[k] / c.params["intact_high"]],
                        lambda c, k=k: float(c.intact[k]), load_case=None,
                        quantity="intact_above_redline", mode=k + 1))
    return rows


def fe_model_rows(constraints: ConstraintSet, rotor, branch: Branch) -> list[Row]:
    """The FE model's own rows after those of the registry's quantities: strength, critical speeds,
    damping and the bores, in a fixed order."""
    rows = strength_rows(constraints, rotor)
    rows += critical_rows(constraints, branch, engine_any_order=bool(getattr(rotor, "forward_backward", False)))
    rows += damping_rows(constraints, branch)
    for i, s in enumerate(rotor.segments):
        rows.append(Row(f"{s.name}_inner_radius_m", "lower", "m", "", f"bore_{i}",
                      f"{s.name} bore radius >= 0 (wall no thicker than the radius)",
                      lambda c, i=i: [-(c.rotor.segments[i].inner_radius_m) / c.params[f"bore_{i}"]],
                      lambda c, i=i: float(c.rotor.segments[i].inner_radius_m), physical=False, load_case=None,
                      quantity="bore", subject=s.name))
    return rows


def damping_rows(constraints: ConstraintSet, branch: "Branch") -> list[Row]:
    """The damping of the forward critical the event drives: at least ``min_damping_ratio`` for
    forward 1 (below redline by max_fraction_of_redline): crossed in the run-down when it is
    above the windmill band, and rung by the release in either case (an undamped mode rung at
    the release keeps its free vibration for the whole run-down and the windmilling). With
    ``api684_margin``, a crossed critical's windmill separation is at least the margin API 617
    4.8.2.10 requires for its amplification factor AF = 1 / (2 zeta).

    zeta = -sigma / |lambda| of the damped eigenpair (lambda^2 M + lambda (C - i Omega P) + K)
    psi = 0 at the spin of the undamped critical, carried by the NLP as variables (a first-order
    modal estimate is no good here: a squeeze-film damper of c omega ~ k changes the mode)."""
    crit = constraints.critical_speed
    rows = []
    if "max_fraction_of_redline" not in crit:
        return rows
    j = branch.engine + 1         # the rotor's first forward critical
    crossed = j in crossed_criticals(branch)
    if "min_damping_ratio" in crit:
        def residuals(c):
            sigma, w = c.damped_mode
            z = c.params["min_damping_ratio"]
            # zeta = -sigma / |lambda| >= z  <=>  sigma + z |lambda| <= 0, relative to z w (|lambda|
            # is smooth: w > 0). Not its square, sigma^2 >= z^2 |lambda|^2 with sigma <= 0: that
            # row's gradient in sigma vanishes at sigma = 0, where every undamped start sits, and
            # IPOPT then regularises its way through a degenerate Jacobian (200 iterations)
            return [(sigma + z * (sigma**2 + w**2) ** 0.5) / (z * w)]

        rows.append(Row(f"damping_ratio (forward {j})", "lower", "-", "critical_speed.min_damping_ratio",
                        "min_damping_ratio", f"damping ratio of forward critical {j}, "
                        + ("crossed in the run-down" if crossed else "rung by the release"),
                        residuals, lambda c: float(damping_ratio(c)), load_case=None, needs_damped_mode=True,
                      quantity="damping_ratio", mode=j))
    if crit.get("api684_margin") and crossed:
        hi_key = "windmill_high_rad_s"

        def separation(c):
            # the damped critical's frequency (the response peaks there), as the analysis measures it
            return c.damped_mode[1] / c.params[hi_key] - 1.0

        def api(c):
            # API 617 4.8.2.10 above the range: sep >= min(0.10 + 0.17 (1 - 1 / (AF - 1.5)), 0.26), AF =
            # 1 / (2 zeta). The min is a choice the branch makes: its formula (multiplied out by 1 - 3 zeta
            # > 0: 1 / (AF - 1.5) = 2 zeta / (1 - 3 zeta)) or its cap; the union of the two branches is
            # the standard. Below AF 2.5 (zeta > 0.2) the standard asks nothing; the formula branch still
            # asks 0.10 there (stricter).
            z = damping_ratio(c)
            if branch.api684 == "cap":
                return [API684_CAP["above"] - separation(c)]
            formula = (API684_OFFSET["above"] * (1 - 3 * z) + API684_SLOPE * (1 - 5 * z))
            return [formula - separation(c) * (1 - 3 * z)]

        def api_value(c):
            z = float(damping_ratio(c))
            return float(separation(c)) - api684_required_margin(1.0 / (2.0 * z) if z > 0 else None, "above")

        rows.append(Row(f"api684_excess (forward {j})", "lower", "-", "critical_speed.api684_margin",
                        "api684_margin", f"windmill separation of damped forward critical {j} minus the margin "
                        "API 617 4.8.2.10 requires for its AF = 1/(2 zeta) (>= 0)", api, api_value, load_case=None,
                      needs_damped_mode=True, quantity="api684_excess", mode=j))
    return rows


def crossed_criticals(branch: "Branch") -> list[int]:
    """The forward criticals (1-based) crossed in the run-down: the run-down ends in the windmill
    band, so a forward critical above it (and below redline, where max_fraction_of_redline keeps
    the rotor's first) is crossed; with the rotor's first below the band none is (the engine modes
    below it are not crossed either)."""
    return [branch.engine + 1] if branch.windmill == branch.engine else []


def damping_ratio(c):
    """zeta = -sigma / |lambda| of the damped eigenpair of the rotor's first forward critical."""
    sigma, w = c.damped_mode
    return -sigma / (sigma**2 + w**2) ** 0.5


def strength_rows(constraints: ConstraintSet, rotor) -> list[Row]:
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

            rows.append(Row(f"{s.name}_von_mises_Pa (dynamic)", "upper", "Pa", f"strength.{key}", key,
                            strength_info(key)[1] + ", largest over the segment's stations", residuals, value,
                            quantity="von_mises", subject=s.name, key=key))
    if "buckling_knockdown" in st:
        for i, s in enumerate(rotor.segments):
            if not s.carries_torque:
                continue
            rows.append(Row(f"{s.name}_torsional_buckling", "upper", "-", "strength.buckling_knockdown",
                            "buckling_knockdown", f"{s.name}: design shear stress / Donnell's long-tube buckling "
                            "stress, against the knock-down factor",
                            lambda c, i=i: [buckling_ratio_sq(c, i) / c.params["buckling_knockdown"] ** 2 - 1.0],
                            lambda c, i=i: float(np.sqrt(buckling_ratio_sq(c, i))), load_case=None,
                            quantity="torsional_buckling", subject=s.name))
    if "min_wall_m" in st:
        for i, s in enumerate(rotor.segments):
            rows.append(Row(f"{s.name}_wall_m", "lower", "m", "strength.min_wall_m", "min_wall_m",
                            f"{s.name} wall thickness >= the minimum gauge",
                            lambda c, i=i: [1.0 - _wall(c, i) / c.params["min_wall_m"]],
                            lambda c, i=i: float(_wall(c, i)), load_case=None, quantity="wall", subject=s.name))
    if "max_diameter_to_wall" in st:
        for i, s in enumerate(rotor.segments):
            rows.append(Row(f"{s.name}_diameter_to_wall", "upper", "-", "strength.max_diameter_to_wall",
                            "max_diameter_to_wall", f"{s.name} outer diameter / wall thickness",
                            lambda c, i=i: [(2.0 * c.rotor.segments[i].outer_radius_m - c.params["max_diameter_to_wall"]
                                             * _wall(c, i)) / (c.params["max_diameter_to_wall"]
                                                               * c.params[f"wall_scale_{i}"])],
                            lambda c, i=i: float(2.0 * c.rotor.segments[i].outer_radius_m / _wall(c, i)),
                            load_case=None, quantity="diameter_to_wall", subject=s.name))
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


__all__ = ["Branch", "DONNELL_LONG_TUBE", "FEContext", "buckling_ratio_sq", "critical_rows", "crossed_criticals",
           "damping_ratio", "damping_rows", "exclusion_band_key", "exclusion_bands", "fe_model_rows",
           "objective_residuals", "strength_rows", "tracked_counts"]
