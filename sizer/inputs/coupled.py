"""A layout's ``[structure]`` as the complex-form engine casing the sizing NLP writes.

The sizing on the coupled engine (:mod:`sizer.model.fe.casing`) takes a rigid casing on engine
mounts to the ground or to a pylon spring-mass, the rotor's bearings on the casing directly or
through a housing with mass. Isotropic supports give the complex form; a mount, the pylon, a housing
or a rotor bearing given per direction (kxx != kyy, cxx != cyy) gives the forward/backward form of
:mod:`sizer.model.fe.casing_fb` (twice the DOFs). :func:`engine_casing` builds either from the
validated :class:`~.structure.StructureInput`, or says which part of the file it cannot take: a
cross-coupled support (kxy, kyx, cxy, cyx; its synchronous problem is not symmetric), a massless
housing, a casing of beam segments (the real-coordinate model of ``sizer analyze`` takes every
structure).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from ..model.fe.casing import BearingDirections, CasingHousing, CasingMount, EngineCasing
from ..model.fe.rotor import Point


class NotIsotropic(ValueError):
    """The structure needs the real-coordinate model (the message says which part and why)."""


def _isotropic(c) -> bool:
    return c.kxx == c.kyy and c.kxy == 0.0 and c.kyx == 0.0 and c.cxx == c.cyy and c.cxy == 0.0 and c.cyx == 0.0


def _cross_coupled(c) -> bool:
    return any(getattr(c, k) != 0.0 for k in ("kxy", "kyx", "cxy", "cyx"))


def _direction_fields(c, what: str) -> dict:
    """The per-direction fields of a support's Coefficients (x in the base fields, y apart), or raise
    for cross-coupling."""
    if _cross_coupled(c):
        raise NotIsotropic(f"{what} is cross-coupled (kxy, kyx, cxy or cyx): the coupled sizing takes per-direction "
                           "supports (kxx, kyy, cxx, cyy), whose synchronous problem is symmetric")
    if _isotropic(c):
        return {}
    return {"stiffness_y_N_per_m": c.kyy, "damping_y_Ns_per_m": c.cyy}


def _bearing_directions(name: str, c) -> BearingDirections:
    if _cross_coupled(c):
        raise NotIsotropic(f"rotor bearing {name!r} is cross-coupled (kxy, kyx, cxy or cyx): the coupled sizing takes "
                           "per-direction supports (kxx, kyy, cxx, cyy), whose synchronous problem is symmetric")
    k_mean, c_mean = 0.5 * (c.kxx + c.kyy), 0.5 * (c.cxx + c.cyy)
    damping = None if c_mean == 0 else (c.cxx / c_mean, c.cyy / c_mean, 0.0, 0.0)
    return BearingDirections(name, (c.kxx / k_mean, c.kyy / k_mean, 0.0, 0.0), damping)


def engine_casing(structure, per_direction_bearings=()) -> EngineCasing:
    """The complex-form casing of a layout's validated ``[structure]`` (a StructureInput), with the
    rotor bearings given per direction (``per_direction_bearings``: name -> Coefficients; the rotor's
    Bearing holds their mean, these their ratios to it).

    Raises :class:`NotIsotropic` naming the key that needs the real form: a cross-coupled support,
    a massless housing, a casing of beam segments."""
    if per_direction_bearings and not isinstance(per_direction_bearings, Mapping):
        raise NotIsotropic(f"rotor bearing {tuple(per_direction_bearings)[0]!r} is given per direction "
                           "(its coefficients are needed)")
    directions = tuple(_bearing_directions(name, c) for name, c in dict(per_direction_bearings or {}).items()
                       if not _isotropic(c))
    if getattr(structure, "beam", None) is not None:
        raise NotIsotropic("structure.casing is beam segments, where the coupled sizing takes a rigid casing")
    mounts = []
    for name, point, c in structure.mounts:
        mounts.append(CasingMount(name, point, c.kxx, c.cxx, **_direction_fields(c, f"structure.mount.{name}")))
    placed, housings = [], []
    for name, point, housing, mass in structure.bearings:
        if housing is not None:
            fields = _direction_fields(housing, f"structure.bearing.{name}'s housing")
            if not mass > 0:
                raise NotIsotropic(f"structure.bearing.{name}'s housing is massless (give housing_mass_kg > 0: "
                                   "the coupled sizing gives each housing a node with its mass)")
            housings.append(CasingHousing(name, housing.kxx, mass, housing.cxx, **fields))
        if point is not None:
            placed.append((name, point))
    cg = structure.casing_cg if structure.casing_cg is not None else Point(0, structure.casing_cg_z_m)
    pylon = structure.pylon
    pylon_fields = {}
    if pylon is not None:
        pylon_fields = {f"pylon_{k}": v for k, v in _direction_fields(pylon.coefficients, "structure.pylon").items()}
    return EngineCasing(structure.casing_mass_kg, cg, structure.casing_inertia_kg_m2, tuple(mounts), tuple(placed),
                        None if pylon is None else pylon.mass_kg,
                        None if pylon is None else pylon.coefficients.kxx,
                        0.0 if pylon is None else pylon.coefficients.cxx, tuple(housings),
                        bearing_directions=directions, **pylon_fields)


def engine_casing_any(structure, per_direction_bearings=()) -> EngineCasing:
    """:func:`engine_casing` that takes cross-coupled supports too (numpy analyses and tests: the
    forward/backward form holds them, with complex matrices; the sizing NLP does not)."""
    directions = tuple(BearingDirections(name, tuple(v / (0.5 * (c.kxx + c.kyy)) for v in (c.kxx, c.kyy, c.kxy, c.kyx)),
                                         None if c.cxx + c.cyy == 0 else
                                         tuple(v / (0.5 * (c.cxx + c.cyy)) for v in (c.cxx, c.cyy, c.cxy, c.cyx)))
                       for name, c in dict(per_direction_bearings or {}).items() if not _isotropic(c))

    def fields(c) -> dict:
        if _isotropic(c):
            return {}
        return {"stiffness_y_N_per_m": c.kyy, "damping_y_Ns_per_m": c.cyy, "cross": (c.kxy, c.kyx, c.cxy, c.cyx)}

    plain = replace(structure, mounts=(), bearings=tuple((n, p, None, 0.0) for n, p, _, _ in structure.bearings),
                    pylon=None)
    base = engine_casing(plain)
    mounts = tuple(CasingMount(name, point, c.kxx, c.cxx, **fields(c)) for name, point, c in structure.mounts)
    housings = tuple(CasingHousing(name, h.kxx, mass, h.cxx, **fields(h)) for name, _, h, mass in structure.bearings
                     if h is not None)
    pylon = structure.pylon
    extra = {} if pylon is None else {"pylon_mass_kg": pylon.mass_kg, "pylon_stiffness_N_per_m": pylon.coefficients.kxx,
                                      "pylon_damping_Ns_per_m": pylon.coefficients.cxx,
                                      **{f"pylon_{k}": v for k, v in fields(pylon.coefficients).items()}}
    return replace(base, mounts=mounts, housings=housings, bearing_directions=directions, **extra)


#: the [structure] keys (after "structure.") a batch of samples may set, and the casing's field
CASING_SAMPLE_FIELDS = {
    ("casing", "mass_kg"): "mass_kg",
    ("casing", "transverse_inertia_kg_m2"): "transverse_inertia_kg_m2",
    ("pylon", "mass_kg"): "pylon_mass_kg",
    ("pylon", "stiffness_N_per_m"): "pylon_stiffness_N_per_m",
    ("pylon", "damping_Ns_per_m"): "pylon_damping_Ns_per_m",
}
#: a mount's fields a batch may set (``structure.mount.<name>.<field>``)
MOUNT_SAMPLE_FIELDS = ("stiffness_N_per_m", "damping_Ns_per_m")


def casing_sample_key_allowed(parts) -> bool:
    """Whether ``structure.<parts>`` is a key a batch can vary on the coupled engine."""
    parts = tuple(parts)
    mount = len(parts) == 3 and parts[0] == "mount" and parts[2] in MOUNT_SAMPLE_FIELDS
    return parts in CASING_SAMPLE_FIELDS or mount


def casing_with_samples(casing: EngineCasing, values: dict) -> EngineCasing:
    """``casing`` with sampled values ({("structure", *key parts): (S,) array}) set: the casing's mass and
    inertia, a mount's stiffness or damper, the pylon's; its centre of gravity stays where the file puts it."""
    for parts, v in values.items():
        rest = tuple(parts[1:])
        if rest in CASING_SAMPLE_FIELDS:
            casing = replace(casing, **{CASING_SAMPLE_FIELDS[rest]: v})
        else:
            _, name, field = rest
            casing = replace(casing, mounts=tuple(replace(m, **{field: v}) if m.name == name else m
                                                  for m in casing.mounts))
    return casing
