"""The coupled engine check of a sizing (``sizer size`` on a layout with a ``[structure]``).

The sizing stands the rotor on rigid ground and limits the free-body mount loads. Once it has
sized and verified its optimum (unchanged), :func:`coupled_check` puts that design, and the layout
design, on the layout's casing, mounts and pylon (:func:`sizer.analysis.structure.analyze_structure`,
the design applied as ``sizer analyze --design`` applies it) and sets, beside the rigid-ground value
the sizing limited, the coupled one against the same limit of the set:

* each mount: the free-body peak |static| + |rotating| against the coupled |static| + spring force
  (its peak over a revolution), at redline and the windmill band's maximum;
* each bearing's force and the fan orbit, likewise;
* the first forward rotor critical, coupled and on rigid ground, and the structural modes (at least
  half of the kinetic energy in the casing, mounts and pylon) inside the windmill band;
* the coupled forward rotor criticals near the band against the set's windmill separation.

It is a check, not a sizing: nothing here changes the optimum or the exit code.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..design import apply_design
from ..model.fe.casing import ENGINE_MODE_FRACTION, structure_energy_fraction
from ..model.fe.modes import synchronous_eigenpairs
from ..model.fe.rotor import assemble
from . import analyze
from .coupled_verify import real_model_check
from .fe import analyze_fe
from .fe_extras import band_roots
from .structure import analyze_structure

#: the heading of the text block and of the JSON note
TITLE = "Coupled engine check (the optimum on its casing, mounts and pylon; the sizing used rigid ground)"


def _limits(constraints) -> dict:
    """{(load case, key): limit} of the set's limits on mounts, bearing forces and the fan orbit, from
    the sizing's rows (``limits.mount_front_N`` -> ("dynamic", "mount_front_N"))."""
    out = {}
    for c in constraints or ():
        key = getattr(c, "limit_key", None) or ""
        name = key.rsplit(".", 1)[-1]
        if name.startswith(("mount_", "bearing_")) and name.endswith("_N") or name == "fan_orbit_m":
            out[(c.load_case, name)] = float(c.limit)
        elif key == "critical_speed.windmill_separation":
            out[(None, "windmill_separation")] = float(c.limit)
    return out


def separation(speed: float, band) -> float:
    """How far a critical lies outside the windmill band, as the sizing's rows measure it: below,
    1 - speed / low; above, speed / high - 1; negative inside."""
    lo, hi = float(band[0]), float(band[1])
    return 1.0 - speed / lo if speed <= 0.5 * (lo + hi) else speed / hi - 1.0


def _entry(rigid, coupled, limit, speed=None, unit="N", ref="rigid") -> dict:
    """One row: the rigid-ground value (``ref`` "free_body" for a mount), the coupled one, their
    ratio, the set's limit and whether the coupled value exceeds it (None: no limit)."""
    out = {f"{ref}_{unit}": rigid, f"coupled_{unit}": coupled,
           "ratio": coupled / rigid if rigid else None,
           f"limit_{unit}": limit, "exceeds_limit": None if limit is None else bool(coupled > limit)}
    if speed is not None:
        out["speed_rad_s"] = speed
    return out


def _finite(v):
    return float(v) if v is not None and math.isfinite(v) else None


def design_check(architecture, rotor, limits: dict) -> dict:
    """The coupled check of one design (``rotor``) of ``architecture`` [SI]."""

    fe = analyze(architecture, model="fe", rotor=rotor)
    st = analyze_structure(architecture, fe)
    wm = st.windmill["maxima"] if st.windmill is not None else {}
    rigid_wm = fe.windmill.maxima if fe.windmill is not None else {}
    mounts, bearings = {}, {}
    for n, m in st.mounts.items():
        key = f"mount_{n}_N"
        static = abs(st.free_body[n][0]) if n in st.free_body else 0.0
        rigid = float(fe.mounts[n].peak_N) if n in fe.mounts else None
        mounts[n] = {"static_N": static,
                     "redline": _entry(rigid, static + m.force.major, limits.get(("dynamic", key)),
                                        ref="free_body")}
        if key in wm:
            value, speed = wm[key]
            r = rigid_wm.get(key)
            mounts[n]["windmill"] = _entry(_finite(r[0]) if r else None, _finite(static + value),
                                           limits.get(("windmill", key)), speed, ref="free_body")
    for n, b in st.bearings.items():
        key = f"bearing_{n}_N"
        bearings[n] = {"redline": _entry(st.rigid_bearing_force_N.get(n), b.force.major,
                                         limits.get(("dynamic", key)))}
        if key in wm:
            value, speed = wm[key]
            r = rigid_wm.get(key)
            bearings[n]["windmill"] = _entry(_finite(r[0]) if r else None, _finite(value),
                                             limits.get(("windmill", key)), speed)
    fan = {"redline": _entry(float(fe.orbit_m), st.fan_orbit.major, limits.get(("dynamic", "fan_orbit_m")),
                             unit="m")}
    if "fan_orbit_m" in wm:
        value, speed = wm["fan_orbit_m"]
        r = rigid_wm.get("fan_orbit_m")
        fan["windmill"] = _entry(_finite(r[0]) if r else None, _finite(value),
                                 limits.get(("windmill", "fan_orbit_m")), speed, unit="m")
    band = st.windmill["band_rad_s"] if st.windmill is not None else None
    in_band = [] if band is None else [
        {"speed_rad_s": md.spin_rad_s, "whirl": md.whirl, "casing_energy_fraction": md.casing_energy_fraction}
        for md in st.modes if md.structural and band[0] <= md.spin_rad_s <= band[1]]
    out = {"mounts": mounts, "bearings": bearings, "fan_orbit": fan,
           "first_forward_critical_rad_s": st.first_forward_rad_s,
           "rigid_first_forward_critical_rad_s": st.rigid_first_forward_rad_s,
           "first_forward_shift": st.first_forward_shift,
           "windmill_band_structural_modes": in_band}
    limit = limits.get((None, "windmill_separation"))
    out["windmill_separation"] = None if band is None or limit is None else [
        {"speed_rad_s": md.spin_rad_s, "separation": separation(md.spin_rad_s, band), "limit": limit,
         "misses_limit": bool(separation(md.spin_rad_s, band) < limit)}
        for md in st.modes if md.whirl == "forward" and not md.structural
        and separation(md.spin_rad_s, band) < 1.0]
    out["misses"] = misses(out)
    return out


def misses(check: dict) -> list:
    """The limits the coupled engine misses in one design's check: ["mount rear (windmill)", ...]."""
    out = []
    groups = [(f"mount {n}", e) for n, e in check["mounts"].items()]
    groups += [(f"bearing {n}", e) for n, e in check["bearings"].items()] + [("fan orbit", check["fan_orbit"])]
    for label, entry in groups:
        for case in ("redline", "windmill"):
            if entry.get(case, {}).get("exceeds_limit"):
                out.append(f"{label} ({case})")
    for m in check.get("windmill_separation") or ():
        if m["misses_limit"]:
            out.append(f"windmill separation (forward rotor critical {m['speed_rad_s']:.2f} rad/s)")
    return out


def coupled_check(architecture, result) -> dict | None:
    """The ``coupled_check`` of a ``sizer size`` result: None for a layout without a [structure] (or a
    sizing on the reduced model); else {"title", "speed_rad_s", "windmill_band_rad_s", "optimum" (None
    when there is no optimum), "layout", "misses" (the optimum's)} [SI]."""

    if getattr(architecture, "structure", None) is None or getattr(result, "model", None) != "fe":
        return None
    if architecture.coupled:
        return coupled_sizing_check(architecture, result)
    out = {"title": TITLE, "engine": "rigid", "speed_rad_s": float(architecture.rotor.operating_speed_rad_s),
           "windmill_band_rad_s": (list(architecture.windmill_band_rad_s)
                                   if architecture.windmill_band_rad_s is not None else None)}
    optimum = None
    if result.optimal and result.design:
        optimum = design_check(architecture, designed_rotor(architecture, result.design), _limits(result.constraints))
    out["optimum"] = optimum
    out["layout"] = design_check(architecture, architecture.rotor, _limits(result.baseline_constraints))
    out["misses"] = optimum["misses"] if optimum is not None else []
    return out


#: the heading when the sizing itself ran on the coupled engine
COUPLED_TITLE = ("Coupled engine check (the sizing ran on the casing, mounts and pylon: its optimum re-evaluated "
                 "in the real-coordinate model, and set beside rigid ground)")


def _rigid_ground(architecture, rotor) -> dict:
    """The same design on rigid ground with the free-body mount loads, beside the coupled values:
    {key: {"coupled", "rigid_ground", "ratio"}} at redline, and the first forward rotor critical."""

    coupled = analyze_fe(architecture, rotor=rotor, extras=False)
    rigid = analyze_fe(architecture.on_rigid_ground(), rotor=replace(rotor, casing=None), extras=False)
    out = {}
    for n, m in coupled.mounts.items():
        r = rigid.mounts.get(n)
        out[f"mount_{n}_N"] = (float(m.peak_N), None if r is None else float(r.peak_N))
    for n, b in coupled.bearings.items():
        out[f"bearing_{n}_N"] = (float(b.force_N), float(rigid.bearings[n].force_N))
    out["fan_orbit_m"] = (float(coupled.orbit_m), float(rigid.orbit_m))
    table = {k: {"coupled": c, "rigid_ground": r, "ratio": c / r if r else None} for k, (c, r) in out.items()}
    return {"redline": table, "rigid_first_forward_critical_rad_s": rigid.critical_speed_rad_s}


def coupled_sizing_check(architecture, result) -> dict:
    """The ``coupled_check`` of a sizing on the coupled engine: for the optimum (when there is one) and
    the layout design, :func:`~.coupled_verify.real_model_check` and :func:`_rigid_ground`; ``misses``
    names a disagreement of the two models (the limits themselves are the sizing's verified rows)."""

    def one(design):
        rotor = designed_rotor(architecture, design)
        real = real_model_check(architecture, rotor)
        out = {"real_model": real, "rigid_ground": _rigid_ground(architecture, rotor)}
        out["misses"] = [] if real["agrees"] else [
            f"the real-coordinate model differs by {100 * real['largest_relative_difference']:.2g} %"]
        return out

    optimum = one(result.design) if result.optimal and result.design else None
    layout = one(architecture.design("fe"))
    return {"title": COUPLED_TITLE, "engine": "coupled", "speed_rad_s": float(architecture.rotor.operating_speed_rad_s),
            "windmill_band_rad_s": (list(architecture.windmill_band_rad_s)
                                    if architecture.windmill_band_rad_s is not None else None),
            "optimum": optimum, "layout": layout, "misses": optimum["misses"] if optimum is not None else []}


def _load_rows(result) -> dict:
    """{row name: (value, SI unit)} of the mount and bearing rows and the fan orbit of a sizing result."""
    return {c.name: (float(c.value), c.unit) for c in result.constraints
            if c.name.startswith(("mount_", "bearing_", "fan_orbit_m")) and c.value is not None}


def designed_rotor(architecture, design: dict):
    """The layout's FE rotor with ``design``'s values of its FE design variables (other keys, e.g. the
    derived inner radii of a result's design, are left out)."""
    variables = architecture.variables("fe")
    names = {v.name for v in variables}
    return apply_design(architecture.rotor, variables, {k: v for k, v in design.items() if k in names})


def engine_modes(architecture, design: dict) -> list:
    """[(speed rad/s, casing energy share)] of the engine modes (forward synchronous, most of their
    kinetic energy in the casing and pylon) of ``design`` on the coupled engine, ascending."""
    mats = assemble(designed_rotor(architecture, design))
    w2, modes = synchronous_eigenpairs(mats.K, mats.M, mats.P, "forward")
    out = []
    for j in range(min(8, modes.shape[1])):
        share = structure_energy_fraction(mats, modes[:, j])
        if share >= ENGINE_MODE_FRACTION:
            out.append((float(np.sqrt(w2[j])), share))
    return out


def rigid_and_coupled(architecture, rigid, coupled) -> dict:
    """A layout's two optima side by side (``sizer trade`` on a layout with a [structure]): the one on
    rigid ground with free-body mounts (``rigid``) and the one on the coupled engine (``coupled``), each
    load row of both, and why the mount loads moved: the coupled optimum's engine modes against
    redline (above them the casing is isolated: a mount passes about 1 / ((Omega / w_e)^2 - 1) of the
    force a rigid one would) and against the windmill band (the engine mode nearest its low edge)."""
    out = {"layout": coupled.architecture, "constraint_set": coupled.constraint_set,
           "status": {"rigid_ground": rigid.status, "coupled": coupled.status},
           "objective": {"name": coupled.objective_name, "unit": coupled.objective_unit,
                         "rigid_ground": rigid.objective_value if rigid.optimal else None,
                         "coupled": coupled.objective_value if coupled.optimal else None}}
    a, b = _load_rows(rigid), _load_rows(coupled)
    out["rows"] = {}
    for k, (value, unit) in b.items():
        r = a[k][0] if k in a else None
        out["rows"][k] = {"rigid_ground": r, "coupled": value, "ratio": value / r if r else None, "unit": unit}
    if not coupled.optimal:
        out["engine_modes"], out["why"] = [], []
        return out
    modes = engine_modes(architecture, coupled.design)
    out["engine_modes"] = [{"speed_rad_s": w, "casing_energy_fraction": s} for w, s in modes]
    why = []
    if modes:
        top = max(w for w, _ in modes)
        omega = float(architecture.rotor.operating_speed_rad_s)
        why.append({"case": "redline", "mode_rad_s": top, "transmissibility": 1.0 / ((omega / top) ** 2 - 1.0),
                    "text": f"redline is {omega / top:.1f} x the highest engine mode ({top:.1f} rad/s): the casing is "
                            f"isolated, a mount passes about {1.0 / ((omega / top) ** 2 - 1.0):.3f} of the force "
                            "a rigid one would"})
        band = architecture.windmill_band_rad_s
        if band is not None:
            near = min(modes, key=lambda m: min(abs(m[0] - band[0]), abs(m[0] - band[1])))[0]
            why.append({"case": "windmill", "mode_rad_s": near, "separation": separation(near, band),
                        "text": f"the engine mode nearest the windmill band is {near:.1f} rad/s, "
                                f"{100 * separation(near, band):.1f} % outside it: how far the band sits from "
                                "this resonance sets the band's mount loads"})
            # supports per direction: a synchronous root inside the band (a nearly backward whirl the
            # anisotropy lets the unbalance excite) is where the band's maxima peak
            for root in band_roots(assemble(designed_rotor(architecture, coupled.design)), band):
                why.append({"case": "windmill root", "mode_rad_s": root,
                            "text": f"a synchronous root inside the band, {root:.1f} rad/s (a nearly backward "
                                    "whirl the supports' anisotropy excites), is where the band's loads peak"})
    out["why"] = why
    return out
