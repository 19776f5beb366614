"""A layout's ``[structure]`` as the complex-form engine casing the sizing NLP writes.

The sizing on the coupled engine (:mod:`sizer.model.fe.casing`) needs an isotropic structure: a
rigid casing, isotropic mounts to the ground or to a pylon spring-mass, isotropic bearings on the
casing, directly or through an isotropic housing with mass. :func:`engine_casing` builds that form from the validated
:class:`~.structure.StructureInput`, or says which part of the file it cannot take (the real
-coordinate model of ``sizer analyze`` takes every structure).
"""

from __future__ import annotations

from dataclasses import replace

from ..model.fe.casing import CasingHousing, CasingMount, EngineCasing
from ..model.fe.rotor import Point


class NotIsotropic(ValueError):
    """The structure needs the real-coordinate model (the message says which part and why)."""


def _isotropic(c) -> bool:
    return c.kxx == c.kyy and c.kxy == 0.0 and c.kyx == 0.0 and c.cxx == c.cyy and c.cxy == 0.0 and c.cyx == 0.0


def engine_casing(structure, per_direction_bearings=()) -> EngineCasing:
    """The complex-form casing of a layout's validated ``[structure]`` (a StructureInput).

    Raises :class:`NotIsotropic` naming the key that needs the real form: a mount, the pylon, a
    housing or a bearing given per direction with different or cross-coupled coefficients, a
    massless housing, or a casing of beam segments."""
    if per_direction_bearings:
        raise NotIsotropic(f"rotor bearing {per_direction_bearings[0]!r} is given per direction")
    if getattr(structure, "beam", None) is not None:
        raise NotIsotropic("structure.casing is beam segments, where the coupled sizing takes a rigid casing")
    mounts = []
    for name, point, c in structure.mounts:
        if not _isotropic(c):
            raise NotIsotropic(f"structure.mount.{name} is anisotropic or cross-coupled")
        mounts.append(CasingMount(name, point, c.kxx, c.cxx))
    placed, housings = [], []
    for name, point, housing, mass in structure.bearings:
        if housing is not None:
            if not _isotropic(housing):
                raise NotIsotropic(f"structure.bearing.{name}'s housing is anisotropic or cross-coupled")
            if not mass > 0:
                raise NotIsotropic(f"structure.bearing.{name}'s housing is massless (give housing_mass_kg > 0: "
                                   "the coupled sizing gives each housing a node with its mass)")
            housings.append(CasingHousing(name, housing.kxx, mass, housing.cxx))
        if point is not None:
            placed.append((name, point))
    cg = structure.casing_cg if structure.casing_cg is not None else Point(0, structure.casing_cg_z_m)
    pylon = structure.pylon
    if pylon is not None and not _isotropic(pylon.coefficients):
        raise NotIsotropic("structure.pylon is anisotropic or cross-coupled")
    return EngineCasing(structure.casing_mass_kg, cg, structure.casing_inertia_kg_m2, tuple(mounts), tuple(placed),
                        None if pylon is None else pylon.mass_kg,
                        None if pylon is None else pylon.coefficients.kxx,
                        0.0 if pylon is None else pylon.coefficients.cxx, tuple(housings))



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
