"""A coupled-engine optimum re-evaluated in the real-coordinate model (the independent check).

The sizing on the coupled engine writes the rotor, casing, mounts and pylon in the complex form
(:mod:`sizer.model.fe.casing`, r = x + i y), or with supports given per direction in its
forward/backward form (:mod:`sizer.model.fe.casing_fb`). :func:`real_model_check` rebuilds
the same design with the other code path, :func:`sizer.model.fe.structure.coupled_system` (four real
DOFs a node, the casing's x, y, theta_x, theta_y at its centre of gravity, each connection's force
ellipse), from the layout's own ``[structure]`` with the sized mount stiffnesses, and compares at
redline and on a grid across the windmill band: every bearing's peak force, every mount's peak load
(|static| + its spring force's major semi-axis) and the fan's orbit relative to the casing. On
isotropic and on per-direction input the two agree to round-off; a difference above
:data:`AGREEMENT_TOLERANCE` means one of the two models is wrong, and the check says so.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..inputs.structure import coefficients_for
from ..model.fe import response as fe_response
from ..model.fe.real import Coefficients, Ellipse, unbalance_response
from ..model.fe.rotor import assemble
from ..model.fe.structure import coupled_system
from ..quantities import point_values

#: the largest relative difference between the two models that counts as agreement
AGREEMENT_TOLERANCE = 1e-6
#: speeds of the band's grid (the verification's fine grid is the sizing's; this is a cross-check)
BAND_POINTS = 31


def structure_of_design(architecture, rotor):
    """The layout's validated ``[structure]`` with the mount and housing stiffnesses and dampers of
    ``rotor``'s casing (a sized design): what the real-coordinate model builds."""
    given = {m.name: m for m in rotor.casing.mounts}
    mounts = tuple((name, point, _coefficients(given[name])) for name, point, _ in architecture.structure.mounts)
    bearings = []
    for name, point, housing, mass in architecture.structure.bearings:
        h = rotor.casing.housing(name)
        if h is not None:
            housing = _coefficients(h)
        bearings.append((name, point, housing, mass))
    return replace(architecture.structure, mounts=mounts, bearings=tuple(bearings))


def _coefficients(support) -> Coefficients:
    """The real model's Coefficients of a complex-form mount or housing (isotropic or per direction)."""
    kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx = (float(v) for v in support.coefficients)
    return Coefficients(kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx)


def _real_values(system, structure_input, rotor, speed) -> dict:
    """Peak bearing forces, peak mount loads (spring force only) and the fan's orbit relative to the
    casing at ``speed`` in the real model."""
    rigid = replace(rotor, casing=None)
    r = unbalance_response(system, float(speed), rigid)
    out = {f"bearing_{c.name}_N": r.force(c.name, "bearing").major for c in system.connections_of("bearing")}
    out.update({f"mount_{c.name}_N": r.force(c.name, "mount").major for c in system.connections_of("mount")})
    first = system.bodies["casing"].start
    arm = float(rigid.station_z()[rigid.fan.station]) - float(structure_input.casing(rigid).cg_z_m)
    a = r.amplitude
    fan = r.fan_orbit
    casing_x = a[first] + arm * a[first + 3]
    casing_y = a[first + 1] - arm * a[first + 2]
    out["fan_orbit_m"] = Ellipse(fan.x - casing_x, fan.y - casing_y).major
    return out


def _complex_values(rotor, mats, speed) -> dict:
    amp = fe_response.response_amplitudes(rotor, mats, np.array([float(speed)]), values=point_values())
    out = {k: float(v[0]) for k, v in amp.items() if k.endswith("_N") or k == "fan_orbit_m"}
    static = fe_response.static_mount_loads(rotor)
    for m in rotor.casing.mounts:       # the spring force alone, as the real model's connection gives it
        out[f"mount_{m.name}_N"] -= abs(float(static.get(m.name, 0.0)))
    return out


def real_model_check(architecture, rotor) -> dict:
    """{"speeds_rad_s", "largest_relative_difference", "agrees", "values": {key: {"complex", "real"}}}:
    the largest over redline and the band's grid of each quantity in both models [SI]."""
    structure_input = structure_of_design(architecture, rotor)
    rigid = replace(rotor, casing=None)
    # the rotor bearings given per direction follow the design's mean stiffness and damper
    bearings = coefficients_for(rigid, getattr(architecture, "bearing_coefficients", {}) or {})
    system = coupled_system(rigid, structure_input.build(rigid, bearings))
    mats = assemble(rotor)
    speeds = [float(rotor.operating_speed_rad_s)]
    band = architecture.windmill_band_rad_s
    if band is not None:
        speeds += list(np.linspace(float(band[0]), float(band[1]), BAND_POINTS))
    values: dict = {}
    worst = 0.0
    for w in speeds:
        real = _real_values(system, structure_input, rotor, w)
        cplx = _complex_values(rotor, mats, w)
        for key, v in real.items():
            c = cplx[key]
            entry = values.setdefault(key, {"complex": 0.0, "real": 0.0})
            entry["complex"], entry["real"] = max(entry["complex"], c), max(entry["real"], v)
            worst = max(worst, abs(c - v) / max(abs(v), 1e-300))
    return {"speeds_rad_s": [speeds[0]] + ([float(band[0]), float(band[1])] if band is not None else []),
            "band_points": BAND_POINTS if band is not None else 0, "largest_relative_difference": worst,
            "agrees": bool(worst <= AGREEMENT_TOLERANCE), "values": values}
