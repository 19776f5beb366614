"""The engine around the rotor in ``sizer analyze``: coupled modes, mount spring loads, orbits.

For a layout with a ``[structure]`` (:mod:`sizer.inputs.structure`) the rotor is coupled to its
casing (a rigid body or non-rotating beam segments), mounts and pylon
(:func:`sizer.model.fe.structure.coupled_system`, real coordinates); for a layout without one but
with bearings given per direction, the rotor stands on rigid ground in real coordinates
(:func:`sizer.model.fe.real.grounded_system`). :func:`analyze_structure` gives

* the synchronous critical speeds of the coupled system below the ceiling, each with its whirl
  (from its orbits) and the share of its kinetic energy in the non-rotating structure (a mode with
  at least half of it there is ``structural``: an engine-on-pylon or casing mode);
* at redline: every bearing's force (its peak over a revolution) and orbit (the ellipse of the
  journal's displacement relative to its support: what the bearing sees), every mount's spring force
  (peak over a revolution) and orbit (the casing station's displacement relative to the pylon);
* across the windmill band: each of those forces' maximum, refined as today's
  (:func:`sizer.model.fe.band.band_maxima` on a grid of the band plus the coupled criticals inside it).

Today's outputs (rigid ground, free-body mount loads) are untouched; this result sits beside them
(:meth:`StructureAnalysis.add_to`). The sizing's own coupled form is :mod:`sizer.model.fe.casing`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..inputs.coupled import NotIsotropic
from ..inputs.structure import coefficients_for
from ..model.fe import band as fe_band
from ..model.fe.modes import real_synchronous_roots
from ..model.fe.real import (
    ComplexMode,
    Ellipse,
    RealSystem,
    describe_mode,
    grounded_system,
    unbalance_response,
)
from ..model.fe.structure import RigidCasing, coupled_system

#: speeds of the windmill band's grid (as today's ``sizer analyze``: each interior maximum refined)
WINDMILL_POINTS = 61
def synchronous_criticals(system: RealSystem, ceiling_rad_s: float) -> list:
    """The undamped synchronous critical speeds up to ``ceiling_rad_s``, ascending, as
    :class:`~sizer.model.fe.real.ComplexMode` s (eigenvalue i Omega, spin Omega).

    A free whirl at the spin frequency, u = Re(psi e^{i Omega t}), solves (K - Omega^2 M + i Omega^2 G)
    psi = 0 (damping left out, as for today's critical speeds): the generalised eigenproblem
    K psi = Omega^2 (M - i G) psi, whose roots are the forward and the backward criticals at once (on
    isotropic rigid ground exactly today's, tested). Massless DOFs give infinite roots, dropped."""
    out = []
    for w, psi in real_synchronous_roots(system.K, system.M - 1j * system.G, ceiling_rad_s):
        r = system.rotor_dofs
        psi = psi / psi[np.argmax(np.abs(psi[:r]))]
        out.append(describe_mode(system, w, 1j * w, psi))
    return sorted(out, key=lambda m: m.spin_rad_s)


def real_system(architecture, rotor=None) -> RealSystem:
    """The layout's rotor (or ``rotor``, a sized one) on its structure, or on rigid ground in real
    coordinates when it has none."""
    rotor = rotor or architecture.rotor
    coefficients = coefficients_for(rotor, getattr(architecture, "bearing_coefficients", {}) or {})
    if architecture.structure is None:
        return grounded_system(rotor, coefficients)
    return coupled_system(rotor, architecture.structure.build(rotor, coefficients))


def has_structure_outputs(architecture) -> bool:
    """The layout has a [structure] or bearings given per direction: ``analyze`` reports this module."""
    return architecture.structure is not None or bool(getattr(architecture, "bearing_coefficients", None))


@dataclass(frozen=True)
class ConnectionLoad:
    """A bearing's or a mount's spring-damper at one speed [SI]: its force over a revolution (an
    ellipse; ``force.major`` is the peak) and its deflection (first point relative to second)."""

    name: str
    kind: str
    z_m: float | None
    coefficients: object
    force: Ellipse
    deflection: Ellipse


@dataclass(frozen=True)
class StructureAnalysis:
    """The coupled engine's outputs of one layout (see the module docstring) [SI].

    modes : the synchronous criticals (:func:`synchronous_criticals`)
    rigid_first_forward_rad_s : today's (rigid-ground, complex-form) first forward critical
    bearings, mounts : name -> :class:`ConnectionLoad` at the FBO speed
    free_body : mount name -> (static N, rotating N) of today's free body, where it has that mount
    windmill : None, or {"band_rad_s", "maxima": {key: (value, speed)}, "unbounded_at_rad_s",
        "free_body_rotating": {mount: (value, speed)}}
    """

    architecture: str
    on_structure: bool
    speed_rad_s: float
    ceiling_rad_s: float
    modes: list
    rigid_first_forward_rad_s: float | None
    bearings: dict
    mounts: dict
    fan_orbit: Ellipse
    rigid_bearing_force_N: dict = field(default_factory=dict)
    free_body: dict = field(default_factory=dict)
    windmill: dict | None = None
    casing: object = None
    pylon: object = None
    #: how the sizing takes this structure (:func:`sizing_note`)
    sizing: str = ""

    @property
    def first_forward_rad_s(self) -> float | None:
        """The first forward critical that is a rotor mode (not a structural one)."""
        found = [m.spin_rad_s for m in self.modes if m.whirl == "forward" and not m.structural]
        return found[0] if found else None

    @property
    def first_forward_shift(self) -> float | None:
        """(coupled / rigid ground) - 1 of the first forward rotor critical."""
        a, b = self.first_forward_rad_s, self.rigid_first_forward_rad_s
        return None if a is None or not b else a / b - 1.0

    def mode_dicts(self) -> list:
        return [_mode_dict(m) for m in self.modes]

    def mount_dict(self, name: str) -> dict:
        m = self.mounts[name]
        c = m.coefficients
        out = {"z_m": m.z_m,
               "stiffness_N_per_m": {"xx": c.kxx, "yy": c.kyy, "xy": c.kxy, "yx": c.kyx},
               "damping_Ns_per_m": {"xx": c.cxx, "yy": c.cyy, "xy": c.cxy, "yx": c.cyx},
               "force_N": m.force.major, "force_minor_N": m.force.minor,
               "orbit_m": m.deflection.major, "orbit_minor_m": m.deflection.minor}
        if name in self.free_body:
            static, rotating = self.free_body[name]
            out.update({"free_body_rotating_N": rotating, "coupled_peak_N": abs(static) + m.force.major})
        if self.windmill is not None:
            value, speed = self.windmill["maxima"][f"mount_{name}_N"]
            out["windmill_force_N"] = {"value": _finite(value), "speed_rad_s": speed}
        return out

    def bearing_dict(self, name: str) -> dict:
        b = self.bearings[name]
        c = b.coefficients
        out = {"orbit": {"major_m": b.deflection.major, "minor_m": b.deflection.minor, "whirl": b.deflection.whirl},
               "coupled_force_N": b.force.major,
               "coefficients": {"kxx": c.kxx, "kyy": c.kyy, "kxy": c.kxy, "kyx": c.kyx,
                                "cxx": c.cxx, "cyy": c.cyy, "cxy": c.cxy, "cyx": c.cyx}}
        if self.windmill is not None:
            value, speed = self.windmill["maxima"][f"bearing_{name}_N"]
            out["windmill_coupled_force_N"] = {"value": _finite(value), "speed_rad_s": speed}
        return out

    def to_dict(self) -> dict:
        """The keys ``sizer analyze --json`` gains (README "The engine around the rotor")."""
        casing = None if self.casing is None else _casing_dict(self.casing)
        windmill = None
        if self.windmill is not None:
            w = self.windmill
            windmill = {"band_rad_s": list(w["band_rad_s"]), "points": w["points"], "refined_maxima": w["refined"],
                        "unbounded_at_rad_s": w["unbounded_at_rad_s"],
                        **{k: {"value": _finite(v), "speed_rad_s": s} for k, (v, s) in w["maxima"].items()}}
        return {
            "structure_modes": self.mode_dicts(),
            "structure": {
                "model": "coupled" if self.on_structure else "rigid ground, real coordinates",
                "casing": casing,
                "pylon": None if self.pylon is None else {"mass_kg": self.pylon.mass_kg},
                "speed_rad_s": self.speed_rad_s,
                "ceiling_rad_s": self.ceiling_rad_s,
                "first_forward_critical_rad_s": self.first_forward_rad_s,
                "rigid_ground_first_forward_critical_rad_s": self.rigid_first_forward_rad_s,
                "first_forward_shift": self.first_forward_shift,
                "fan_orbit": {"major_m": self.fan_orbit.major, "minor_m": self.fan_orbit.minor,
                              "whirl": self.fan_orbit.whirl},
                "bearings": {n: self.bearing_dict(n) for n in self.bearings},
                "mounts": {n: self.mount_dict(n) for n in self.mounts},
                "windmill": windmill,
            },
        }

    def add_to(self, data: dict) -> dict:
        """``data`` (today's ``analyze --json`` object) with this result's keys added: the top-level
        ``structure_modes`` and ``structure``, ``bearings.<name>.orbit`` (and ``coupled_force_N``),
        ``mounts.<name>`` {``stiffness_N_per_m``, ``force_N``, ``orbit_m``, ...}; today's keys keep
        their values."""
        extra = self.to_dict()
        data["structure_modes"] = extra["structure_modes"]
        data["structure"] = extra["structure"]
        for name in self.bearings:
            entry = extra["structure"]["bearings"][name]
            data.setdefault("bearings", {}).setdefault(name, {}).update(
                {"orbit": entry["orbit"], "coupled_force_N": entry["coupled_force_N"]})
        for name in self.mounts:
            entry = extra["structure"]["mounts"][name]
            data.setdefault("mounts", {}).setdefault(name, {}).update(
                {k: entry[k] for k in ("stiffness_N_per_m", "force_N", "orbit_m")})
        return data

    def report(self) -> str:
        """The text report's section, after today's tables."""
        lines = []
        if self.on_structure:
            c = self.casing
            where = "a spring-mass pylon" if self.pylon is not None else "the ground (the pylon)"
            what = "a rigid casing of" if isinstance(c, RigidCasing) else (
                f"a beam casing of {len(c.segments)} segments ({', '.join(s.name for s in c.segments)}; z = "
                f"{c.start_z_m:.4f} to {c.end_z_m:.4f} m),")
            lines.append(f"The engine around the rotor ([structure]): {what} {c.mass_kg:.1f} kg (pitch "
                         f"inertia {c.transverse_inertia_kg_m2:.1f} kg m^2, CG at z = {c.cg_z_m:.4f} m), "
                         f"{len(self.mounts)} mounts to {where}")
        else:
            lines.append("Bearings given per direction: the rotor on rigid ground in real coordinates")
        lines += ["", f"Coupled synchronous critical speeds (up to {self.ceiling_rad_s:.1f} rad/s); structural: at "
                  "least half of the mode's kinetic energy in the casing, mounts and pylon",
                  f"  {'speed rad/s':>12}  {'rpm':>8}  {'whirl':<9}  {'casing energy':>13}  mode"]
        for m in self.modes:
            kind = "structural" if m.structural else "rotor"
            lines.append(f"  {m.spin_rad_s:12.2f}  {m.spin_rad_s * 30 / np.pi:8.0f}  {m.whirl:<9}  "
                         f"{m.casing_energy_fraction:13.3f}  {kind}{' (mixed whirl)' if m.mixed else ''}")
        if self.first_forward_rad_s is not None and self.rigid_first_forward_rad_s:
            lines.append(f"  first forward rotor critical {self.first_forward_rad_s:.2f} rad/s; on rigid ground "
                         f"{self.rigid_first_forward_rad_s:.2f} ({100 * self.first_forward_shift:+.1f} %)")
        w = self.speed_rad_s
        lines += ["", f"Bearings at {w:.2f} rad/s (peak over a revolution; orbit: journal relative to its support)",
                  f"  {'bearing':<10} {'coupled kN':>11} {'rigid kN':>10} {'orbit major mm':>15} "
                  f"{'minor mm':>9}  whirl"]
        for n, b in self.bearings.items():
            rigid = self.rigid_bearing_force_N.get(n)
            lines.append(f"  {n:<10} {b.force.major / 1e3:11.2f} {rigid / 1e3 if rigid else float('nan'):10.2f} "
                         f"{b.deflection.major * 1e3:15.4f} {b.deflection.minor * 1e3:9.4f}  {b.deflection.whirl}")
        if self.mounts:
            lines += ["", f"Mount spring loads at {w:.2f} rad/s beside today's free body (rotating parts; the "
                      "static weight and thrust come on top as today)",
                      f"  {'mount':<8} {'k_xx N/m':>10} {'k_yy N/m':>10} {'spring kN':>10} {'free body kN':>13} "
                      f"{'orbit mm':>9}"]
            for n, m in self.mounts.items():
                fb = self.free_body.get(n, (None, None))[1]
                fb_text = f"{fb / 1e3:13.2f}" if fb is not None else f"{'-':>13}"
                lines.append(f"  {n:<8} {m.coefficients.kxx:10.3g} {m.coefficients.kyy:10.3g} "
                             f"{m.force.major / 1e3:10.2f} {fb_text} {m.deflection.major * 1e3:9.4f}")
        if self.windmill is not None:
            wm = self.windmill
            lo, hi = wm["band_rad_s"]
            lines += ["", f"Windmill band {lo:g}-{hi:g} rad/s: the largest loads (refined maxima)",
                      f"  {'':<16} {'coupled kN':>11} {'at rad/s':>9} {'rigid / free body kN':>21} {'at rad/s':>9}"]
            rows = [(f"bearing {n}", f"bearing_{n}_N", wm["rigid"].get(f"bearing_{n}_N")) for n in self.bearings]
            rows += [(f"mount {n}", f"mount_{n}_N", wm["free_body_rotating"].get(n)) for n in self.mounts]
            for label, key, ref in rows:
                v, s = wm["maxima"][key]
                ref_text = (f"{ref[0] / 1e3:21.2f} {ref[1]:9.2f}" if ref is not None else f"{'-':>21} {'':>9}")
                lines.append(f"  {label:<16} {v / 1e3:11.2f} {s:9.2f} {ref_text}")
        lines += ["", self.sizing] if self.sizing else []
        return "\n".join(lines)


def _casing_dict(casing) -> dict:
    """The casing's JSON: its rigid-body properties (a beam casing's as one rigid body) and, for a beam
    casing, its span and segments."""
    out = {"model": "rigid" if isinstance(casing, RigidCasing) else "beam", "mass_kg": casing.mass_kg,
           "cg_z_m": casing.cg_z_m, "transverse_inertia_kg_m2": casing.transverse_inertia_kg_m2}
    if not isinstance(casing, RigidCasing):
        out.update({"start_z_m": casing.start_z_m, "end_z_m": casing.end_z_m, "element": casing.theory,
                    "segments": [{"name": s.name, "length_m": float(s.length_m), "mass_kg": s.mass_kg}
                                 for s in casing.segments]})
    return out


def _finite(v):
    return float(v) if np.isfinite(v) else None


def _mode_dict(m: ComplexMode) -> dict:
    return {"speed_rad_s": m.spin_rad_s, "whirl": m.whirl, "casing_energy_fraction": m.casing_energy_fraction,
            "structural": m.structural, "mixed": m.mixed}


def connection_loads(system: RealSystem, response, kind: str, z: dict) -> dict:
    out = {}
    for c in system.connections_of(kind):
        out[c.name] = ConnectionLoad(c.name, kind, z.get(c.name), c.coefficients, response.force(c.name, kind),
                                     response.deflection(c.name, kind))
    return out


def _band_amplitudes(system: RealSystem, rotor, speeds) -> dict:
    """{key: (n,)} the peak force of every bearing and mount and the fan orbit's major at ``speeds``."""
    out = {}
    for i, w in enumerate(np.asarray(speeds, dtype=float)):
        r = unbalance_response(system, float(w), rotor)
        values = {f"{c.kind}_{c.name}_N": r.force(c.name, c.kind).major for c in system.connections
                  if c.kind in ("bearing", "mount")}
        values["fan_orbit_m"] = r.fan_orbit.major
        for k, v in values.items():
            out.setdefault(k, np.zeros(len(speeds)))[i] = v
    return out


def windmill_band(system: RealSystem, rotor, band, criticals=(), points: int = WINDMILL_POINTS) -> dict:
    """The coupled loads' maxima over the windmill band, as today's
    (:func:`sizer.analysis.fe.windmill_loads`): a grid of ``points`` speeds and the coupled criticals
    inside the band, each interior local maximum refined by golden section; +inf at an undamped
    critical inside the band when nothing is damped."""
    lo, hi = float(band[0]), float(band[1])
    inside = sorted(float(w) for w in criticals if lo < w < hi)
    speeds = np.unique(np.concatenate([np.linspace(lo, hi, points), inside]))
    unbounded = None
    if inside and not np.any(system.C != 0):
        unbounded = inside[0]
        speeds = np.setdiff1d(speeds, inside)
    values = _band_amplitudes(system, rotor, speeds)
    found = fe_band.band_maxima(lambda rows, w: _band_amplitudes(system, rotor, w), speeds[None, :],
                                {k: v[None, :] for k, v in values.items()},
                                None if unbounded is None else np.array([unbounded]))
    maxima = {k: (float(found.value[k][0]), float(found.speed[k][0])) for k in found.value}
    return {"band_rad_s": (lo, hi), "points": int(speeds.size), "refined": found.refined,
            "unbounded_at_rad_s": unbounded, "maxima": maxima}


def analyze_structure(architecture, fe_result, rotor=None) -> StructureAnalysis:
    """The coupled engine's analysis of ``architecture`` beside today's ``fe_result``
    (:func:`sizer.analysis.fe.analyze_fe` of the same rotor: its speed, ceiling, rigid-ground
    criticals, bearing forces, free-body mounts and windmill band)."""
    rotor = rotor or fe_result.rotor
    system = real_system(architecture, rotor)
    speed = float(fe_result.operating_speed_rad_s)
    ceiling = float(fe_result.ceiling_rad_s)
    modes = synchronous_criticals(system, ceiling)
    response = unbalance_response(system, speed, rotor)
    z_st = rotor.station_z()
    z_bearing = {b.name: float(z_st[b.station]) for b in rotor.bearings}
    bearings = connection_loads(system, response, "bearing", z_bearing)
    structure = architecture.structure.build(rotor) if architecture.structure is not None else None
    z_mount = {m.name: float(m.z_m) for m in structure.mounts} if structure is not None else {}
    mounts = connection_loads(system, response, "mount", z_mount)
    free_body = {n: (float(m.static_N), float(m.rotating_N)) for n, m in fe_result.mounts.items() if n in mounts}
    windmill = None
    band = getattr(architecture, "windmill_band_rad_s", None)
    if band is not None:
        windmill = windmill_band(system, rotor, band, [m.spin_rad_s for m in modes])
        rigid = fe_result.windmill.maxima if fe_result.windmill is not None else {}
        windmill["rigid"] = {k: v for k, v in rigid.items() if k.startswith("bearing_") and k.endswith("_N")
                             and not k.endswith("deflection_m")}
        windmill["free_body_rotating"] = {}
        for n in mounts:
            if n in fe_result.mounts and f"mount_{n}_N" in rigid:
                v, s = rigid[f"mount_{n}_N"]
                windmill["free_body_rotating"][n] = (v - abs(float(fe_result.mounts[n].static_N)), s)
    return StructureAnalysis(
        architecture=fe_result.architecture, on_structure=structure is not None, speed_rad_s=speed,
        ceiling_rad_s=ceiling, modes=modes, rigid_first_forward_rad_s=fe_result.critical_speed_rad_s,
        bearings=bearings, mounts=mounts, fan_orbit=response.fan_orbit,
        rigid_bearing_force_N={n: float(b.force_N) for n, b in fe_result.bearings.items()},
        free_body=free_body, windmill=windmill,
        casing=structure.body("casing") if structure is not None else None,
        pylon=structure.pylon if structure is not None else None, sizing=sizing_note(architecture))


def sizing_note(architecture) -> str:
    """Whether ``sizer size`` sizes the rotor on this structure (the complex form takes a rigid casing
    with springs without cross-coupling) or, and why, on rigid ground only."""
    if architecture.structure is None:
        return ""
    try:
        coupled = architecture.on_structure()
    except NotIsotropic as exc:
        return (f"sizer size sizes this layout on rigid ground only ({exc}) and checks its optimum on the "
                "real-coordinate model; the other commands use rigid ground too.")
    if coupled.rotor.forward_backward:
        return ("sizer size, trade and whatif run this layout on the coupled engine, its supports per direction in "
                "the forward/backward form (each mount's lateral and vertical stiffness sized with the rotor; "
                "--engine rigid: rigid ground); sizer transient and uncertainty use rigid ground.")
    return ("sizer size, trade, whatif, transient and uncertainty run this layout on the coupled engine (the mounts "
            "sized with the rotor; --engine rigid: rigid ground).")
