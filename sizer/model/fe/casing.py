"""The engine around the rotor in the complex form: a rigid casing on engine mounts.

The rotor's bearings stand on a rigid, non-rotating casing instead of the ground; the casing hangs
on the engine mounts, which go to the pylon (the ground, or a point mass on its own spring). With
every spring isotropic the complex coordinate r = x + i y of :mod:`.elements` holds (see
docs/structure_model.md, "The complex form"): the casing adds two complex DOFs, its translation u at
its centre of gravity and its slope psi (a station at z moves by u + (z - z_cg) psi), and a pylon
one more, w. The real-coordinate model of the same structure is :mod:`.structure`; on isotropic
input the two agree to round-off (tests/test_casing_complex.py).

A spring given per direction (a mount, the pylon, a housing, a rotor bearing: :class:`_PerDirection`,
:class:`BearingDirections`) adds here its mean direct part, the real part of A in f = A r + B conj(r);
:mod:`.casing_fb` adds the rest and doubles the system (the forward/backward form).

This is the form the sizing NLP writes: every field may be a float, a numpy batch or a CasADi
symbol, and every station is a rotor :class:`~.rotor.Point`, so a longer segment moves the mounts
and bearings beyond it. The equations, with e_k the unit vector of DOF k:

* bearing b (rotor DOF i, casing station z_b): k_b a a^T in K and c_b a a^T in C,
  a = e_i - e_u - (z_b - z_cg) e_psi (the bearing acts on the journal's motion relative to the
  casing station);
* mount m (casing station z_m): k_m b b^T, c_m b b^T, b = e_u + (z_m - z_cg) e_psi - e_w (e_w = 0
  without a pylon);
* the casing's mass m_c on u and its transverse inertia J_c on psi; it does not rotate (no
  gyroscopic term); the pylon's mass on w, its spring k_p e_w e_w^T;
* a housing in series under bearing b: one DOF h with the housing's mass; the bearing's a becomes
  e_i - e_h and the housing's spring k_h acts on e_h - e_u - (z_b - z_cg) e_psi.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def direction_coefficients(k, c, k_y=None, c_y=None, cross=None) -> tuple:
    """(kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx) of a support given as its x (or isotropic) stiffness and
    damper, optionally its y ones (None: the same) and its cross terms (kxy, kyx, cxy, cyx) (None: 0)."""
    kxy, kyx, cxy, cyx = (0.0, 0.0, 0.0, 0.0) if cross is None else cross
    return (k, k if k_y is None else k_y, kxy, kyx, c, c if c_y is None else c_y, cxy, cyx)


class _PerDirection:
    """A support whose y stiffness and damper and cross terms may differ from its x ones (the
    forward/backward form, :mod:`.casing_fb`); None = isotropic."""

    @property
    def coefficients(self) -> tuple:
        return direction_coefficients(self.stiffness_N_per_m, self.damping_Ns_per_m, self.stiffness_y_N_per_m,
                                      self.damping_y_Ns_per_m, self.cross)

    @property
    def isotropic(self) -> bool:
        """Isotropic by structure (no y value or cross term given), which fixes the NLP's shape."""
        return self.stiffness_y_N_per_m is None and self.damping_y_Ns_per_m is None and self.cross is None

    @property
    def mean_stiffness_N_per_m(self):
        """(kxx + kyy)/2: the real part of A (the isotropic stiffness itself, the same expression)."""
        if self.stiffness_y_N_per_m is None:
            return self.stiffness_N_per_m
        return 0.5 * (self.stiffness_N_per_m + self.stiffness_y_N_per_m)

    @property
    def mean_damping_Ns_per_m(self):
        if self.damping_y_Ns_per_m is None:
            return self.damping_Ns_per_m
        return 0.5 * (self.damping_Ns_per_m + self.damping_y_Ns_per_m)

    def direction_fields(self) -> list:
        return [v for v in (self.stiffness_y_N_per_m, self.damping_y_Ns_per_m, *(self.cross or ())) if v is not None]


@dataclass(frozen=True)
class CasingMount(_PerDirection):
    """An engine mount [N/m, N s/m] from the casing station ``at`` (a rotor Point) to the pylon:
    isotropic, or with its y (vertical) stiffness and damper and cross terms given apart."""

    name: str
    at: Any
    stiffness_N_per_m: Any              # kxx (lateral), or both directions' when isotropic
    damping_Ns_per_m: Any = 0.0
    stiffness_y_N_per_m: Any = None     # kyy (vertical); None: isotropic
    damping_y_Ns_per_m: Any = None
    cross: tuple | None = None          # (kxy, kyx, cxy, cyx)


@dataclass(frozen=True)
class CasingHousing(_PerDirection):
    """A bearing housing in series [N/m, kg, N s/m]: the bearing acts between the journal and the
    housing's node (one complex DOF, mass > 0), the housing's spring between that node and the casing."""

    bearing: str
    stiffness_N_per_m: Any
    mass_kg: Any
    damping_Ns_per_m: Any = 0.0
    stiffness_y_N_per_m: Any = None
    damping_y_Ns_per_m: Any = None
    cross: tuple | None = None


@dataclass(frozen=True)
class BearingDirections:
    """A rotor bearing given per direction, as ratios to its mean direct stiffness and damper (so that
    the bearing's stiffness and damper, design variables, scale it: the anisotropy and the
    cross-coupling keep their ratios, as :func:`sizer.inputs.structure.with_mean`).

    stiffness_ratios : (kxx, kyy, kxy, kyx) / k_mean
    damping_ratios : (cxx, cyy, cxy, cyx) / c_mean, or None: an isotropic damper (c_mean = 0 in the file)
    """

    bearing: str
    stiffness_ratios: tuple
    damping_ratios: tuple | None = None

    def coefficients(self, stiffness, damping) -> tuple:
        k = tuple(stiffness * r for r in self.stiffness_ratios)
        c = (damping, damping, 0.0, 0.0) if self.damping_ratios is None else tuple(damping * r for r in
                                                                                    self.damping_ratios)
        return k + c


@dataclass(frozen=True)
class EngineCasing:
    """A rigid casing on isotropic mounts, the rotor's bearings on it [SI].

    cg : its centre of gravity, a rotor Point
    bearing_points : per rotor bearing name, the casing station it sits on (a Point); a bearing not
        named sits at its own station
    pylon_* : the pylon as a point mass on an isotropic spring to the ground; mass None = the ground
    """

    mass_kg: Any
    cg: Any
    transverse_inertia_kg_m2: Any
    mounts: tuple
    bearing_points: tuple = ()          # ((bearing name, Point), ...)
    pylon_mass_kg: Any = None
    pylon_stiffness_N_per_m: Any = None
    pylon_damping_Ns_per_m: Any = 0.0
    housings: tuple = ()                # CasingHousing, each one DOF after the pylon's
    #: the pylon's y stiffness and damper and cross terms (kxy, kyx, cxy, cyx); None: isotropic
    pylon_stiffness_y_N_per_m: Any = None
    pylon_damping_y_Ns_per_m: Any = None
    pylon_cross: tuple | None = None
    bearing_directions: tuple = ()      # BearingDirections of the rotor bearings given per direction

    @property
    def pylon_coefficients(self) -> tuple:
        return direction_coefficients(self.pylon_stiffness_N_per_m, self.pylon_damping_Ns_per_m,
                                      self.pylon_stiffness_y_N_per_m, self.pylon_damping_y_Ns_per_m, self.pylon_cross)

    @property
    def isotropic(self) -> bool:
        """Every support isotropic by structure: the complex form (one whirl direction) holds; otherwise
        the forward/backward form of :mod:`.casing_fb` doubles the system."""
        pylon = (self.pylon_stiffness_y_N_per_m is None and self.pylon_damping_y_Ns_per_m is None
                 and self.pylon_cross is None)
        return (pylon and not self.bearing_directions and all(m.isotropic for m in self.mounts)
                and all(h.isotropic for h in self.housings))

    def directions_of(self, bearing: str) -> BearingDirections | None:
        return next((d for d in self.bearing_directions if d.bearing == bearing), None)

    @property
    def dof_count(self) -> int:
        """Complex DOFs the structure adds: u, psi (w with a pylon, one per housing)."""
        return 2 + (self.pylon_mass_kg is not None) + len(self.housings)

    def housing(self, bearing: str) -> CasingHousing | None:
        return next((h for h in self.housings if h.bearing == bearing), None)

    def mount(self, name: str) -> CasingMount:
        return next(m for m in self.mounts if m.name == name)

    @property
    def mount_names(self) -> tuple:
        return tuple(m.name for m in self.mounts)

    def numeric_fields(self) -> list:
        values = [self.mass_kg, self.cg.offset_m, self.transverse_inertia_kg_m2, self.pylon_mass_kg,
                  self.pylon_stiffness_N_per_m, self.pylon_damping_Ns_per_m]
        for m in self.mounts:
            values += [m.at.offset_m, m.stiffness_N_per_m, m.damping_Ns_per_m]
        values += [p.offset_m for _, p in self.bearing_points]
        for h in self.housings:
            values += [h.stiffness_N_per_m, h.mass_kg, h.damping_Ns_per_m]
        for part in (*self.mounts, *self.housings):
            values += part.direction_fields()
        values += [self.pylon_stiffness_y_N_per_m, self.pylon_damping_y_Ns_per_m, *(self.pylon_cross or ())]
        return [v for v in values if v is not None]


def casing_first_dof(model) -> int:
    """Index of the casing's u (its psi follows, then the pylon's w)."""
    return 2 * model.node_count


def station_operator(model, z) -> list:
    """[(dof, coefficient)] of the casing's displacement at axial position z: u + (z - z_cg) psi."""
    u = casing_first_dof(model)
    return [(u, 1.0), (u + 1, z - model.point_z(model.casing.cg))]


def bearing_station_z(model, bearing):
    """z of the casing station under ``bearing`` [m]."""
    points = dict(model.casing.bearing_points)
    if bearing.name in points:
        return model.point_z(points[bearing.name])
    return model.station_z()[bearing.station]


def housing_dof(model, bearing_name: str) -> int | None:
    """The DOF of a bearing's housing node, None without a housing."""
    c = model.casing
    for i, h in enumerate(c.housings):
        if h.bearing == bearing_name:
            return casing_first_dof(model) + 2 + (c.pylon_mass_kg is not None) + i
    return None


def bearing_operator(model, bearing) -> list:
    """[(dof, coefficient)] of the journal's motion relative to what it sits on: its housing's node,
    or its casing station."""
    i = 2 * model.station_nodes()[bearing.station]
    h = housing_dof(model, bearing.name)
    if h is not None:
        return [(i, 1.0), (h, -1.0)]
    return [(i, 1.0)] + [(d, -c) for d, c in station_operator(model, bearing_station_z(model, bearing))]


def housing_operator(model, housing: CasingHousing) -> list:
    """[(dof, coefficient)] of a housing spring's stretch: its node less the casing station."""
    bearing = model.bearing(housing.bearing)
    return ([(housing_dof(model, housing.bearing), 1.0)]
            + [(d, -c) for d, c in station_operator(model, bearing_station_z(model, bearing))])


def mount_operator(model, mount: CasingMount) -> list:
    """[(dof, coefficient)] of a mount's stretch: the casing station less the pylon."""
    out = station_operator(model, model.point_z(mount.at))
    if model.casing.pylon_mass_kg is not None:
        out.append((casing_first_dof(model) + 2, -1.0))
    return out


def pylon_operator(model) -> list:
    """[(dof, coefficient)] of the pylon spring's stretch: the pylon's w."""
    return [(casing_first_dof(model) + 2, 1.0)]


def add_spring(add_entry, operator: list, stiffness, damping=None):
    """k a a^T (and c a a^T) of a spring whose stretch is sum a_k q_k; ``add_entry(target, i, j, v)``."""
    for i, ai in operator:
        for j, aj in operator:
            add_entry("K", i, j, stiffness * ai * aj)
            if damping is not None:
                add_entry("C", i, j, damping * ai * aj)


def add_structure(model, add_entry):
    """The casing's, the mounts' and the pylon's entries of K, M and C (the bearings are added by
    the rotor's assembly through :func:`bearing_operator`)."""
    c = model.casing
    u = casing_first_dof(model)
    add_entry("M", u, u, c.mass_kg)
    add_entry("M", u + 1, u + 1, c.transverse_inertia_kg_m2)
    for m in c.mounts:      # the mean direct coefficients: the forward operator's part (.casing_fb adds the rest)
        add_spring(add_entry, mount_operator(model, m), m.mean_stiffness_N_per_m, m.mean_damping_Ns_per_m)
    if c.pylon_mass_kg is not None:
        add_entry("M", u + 2, u + 2, c.pylon_mass_kg)
        k_y, c_y = c.pylon_stiffness_y_N_per_m, c.pylon_damping_y_Ns_per_m
        add_spring(add_entry, pylon_operator(model),
                   c.pylon_stiffness_N_per_m if k_y is None else 0.5 * (c.pylon_stiffness_N_per_m + k_y),
                   c.pylon_damping_Ns_per_m if c_y is None else 0.5 * (c.pylon_damping_Ns_per_m + c_y))
    for h in c.housings:
        i = housing_dof(model, h.bearing)
        add_entry("M", i, i, h.mass_kg)
        add_spring(add_entry, housing_operator(model, h), h.mean_stiffness_N_per_m, h.mean_damping_Ns_per_m)


def combine(operator: list, q_re, q_im):
    """(re, im) of sum a_k q_k."""
    re = im = 0.0
    for k, a in operator:
        re = re + a * q_re[k]
        im = im + a * q_im[k]
    return re, im


def mount_spring_outputs(model, omega_rad_s, q_re, q_im) -> dict:
    """Per mount the rotating spring force (k + i Omega c) * stretch: real, imaginary parts and the
    squared amplitude [N] (the force the casing puts on the mount, positive along the stretch)."""
    out = {}
    for m in model.casing.mounts:
        s_re, s_im = combine(mount_operator(model, m), q_re, q_im)
        k, c = m.stiffness_N_per_m, m.damping_Ns_per_m
        f_re = k * s_re - omega_rad_s * c * s_im
        f_im = k * s_im + omega_rad_s * c * s_re
        out[m.name] = {"rotating_re": f_re, "rotating_im": f_im, "rotating_sq": f_re**2 + f_im**2}
    return out


def fan_operator(model, fan_dof: int) -> list:
    """[(dof, coefficient)] of the fan's displacement relative to the casing at the fan's station: the
    rub allowance's measure (on rigid ground, the fan's own)."""
    if model.casing is None:
        return [(fan_dof, 1.0)]
    z_fan = model.station_z()[model.fan.station]
    return [(fan_dof, 1.0)] + [(d, -a) for d, a in station_operator(model, z_fan)]


def fan_relative(model, fan_dof: int, q_re, q_im):
    """(re, im) of the fan's displacement relative to the casing (:func:`fan_operator`); with anisotropic
    supports its orbit's major semi-axis as (major, 0) (:func:`.casing_fb.fan_orbit`)."""
    if model.casing is None:
        return q_re[fan_dof], q_im[fan_dof]
    if not model.casing.isotropic:
        # here, not at the top: the forward/backward form builds on this module
        from .casing_fb import fan_orbit
        return fan_orbit(model, fan_dof, q_re, q_im)
    return combine(fan_operator(model, fan_dof), q_re, q_im)


def operator_row(operator: list, basis) -> np.ndarray:
    """sum a_k basis[k]: the row that gives the combination from a reduced basis's coordinates."""
    return sum(float(a) * np.asarray(basis)[k] for k, a in operator)


#: an engine mode has at least this share of its kinetic energy in the casing, mounts and pylon
#: (the real form's STRUCTURAL_FRACTION, :mod:`.real.modes`)
ENGINE_MODE_FRACTION = 0.5


def structure_energy_fraction(mats, mode) -> float:
    """The share of a synchronous mode's kinetic energy (phi^T M phi) in the casing's and the pylon's
    DOFs; 0 on rigid ground."""
    if mats.casing_dof is None:
        return 0.0
    M = np.asarray(mats.M, dtype=float)
    phi = np.asarray(mode)
    total = float(np.real(np.vdot(phi, M @ phi)))
    n = mats.backward_dof     # the forward/backward form: the casing's DOFs in both halves
    parts = ([slice(mats.casing_dof, None)] if n is None
             else [slice(mats.casing_dof, n), slice(n + mats.casing_dof, None)])
    casing = sum(float(np.real(np.vdot(phi[s], M[s, s] @ phi[s]))) for s in parts)
    return casing / total if total > 0 else 0.0


def engine_modes_first(mats, modes) -> int:
    """How many of the forward synchronous modes (columns, ascending) are engine modes before the
    first rotor mode."""
    count = 0
    for j in range(np.shape(modes)[1]):
        if structure_energy_fraction(mats, modes[:, j]) < ENGINE_MODE_FRACTION:
            break
        count += 1
    return count
