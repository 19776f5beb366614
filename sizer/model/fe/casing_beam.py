"""The casing as non-rotating beam segments: fan case, intermediate case, core casing.

A :class:`BeamCasing` is a chain of uniform :class:`CasingSegment` s along the rotor's axis, from
``start_z_m`` towards the fan, each a tube (inner and outer radius) or a section given by its area
and second moment of area. It is meshed into the rotor's own beam elements
(:func:`.elements.shaft_element`: Nelson's Timoshenko element with Cowper's shear coefficient,
Friswell et al. 2010 section 5.4.3, or Euler-Bernoulli) without their gyroscopic matrix: the casing
does not spin. Each node keeps four real DOFs (x, y, theta_x, theta_y), the x-z plane seeing
(x, theta_y) and the y-z plane (y, -theta_x), split and joined as the rotor's
(:func:`.real.plane_maps`).

Nodes sit at the segment ends and at every station something is attached to (a bearing support, a
mount: the stations are meshed onto, never interpolated), with each piece between two of them cut
into elements no longer than the segment's own element length.

A section given as area A and second moment I is modelled as the tube with the same A and I
(r_o^2 + r_i^2 = 4 I / A, r_o^2 - r_i^2 = A / pi), so that its stiffness, mass and rotary inertia are
exactly those of A and I and its shear coefficient is Cowper's for that tube; that needs
I >= A^2 / (4 pi), a solid circle's. A segment's ``added_mass_kg`` (non-structural mass: the parts
the casing carries, smeared along the segment) raises its density by added / (A L), its rotary
inertia with it (the added mass at the section's own radius of gyration); the stiffness is the
tube's alone.

A rigid motion of the mesh has the kinetic energy of the casing as one rigid body (the cubic
shape functions hold rigid motions exactly): :attr:`BeamCasing.mass_kg`, ``cg_z_m`` and
``transverse_inertia_kg_m2`` are those of the equivalent :class:`~.structure.RigidCasing`
(tested against the assembled mass matrix).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .elements import THEORIES, section_properties, shaft_element

#: a segment without an element count gets one element per this length (at least two)
DEFAULT_ELEMENT_LENGTH_M = 0.1
#: stations closer than this to a node are on it [m]
SNAP_M = 1e-9


@dataclass(frozen=True)
class CasingSegment:
    """A uniform casing segment [SI]: a tube (``inner_radius_m``, ``outer_radius_m``) or a section
    (``area_m2``, ``area_moment_m4``), one of the two."""

    length_m: float
    youngs_modulus_Pa: float
    density_kg_per_m3: float
    inner_radius_m: float | None = None
    outer_radius_m: float | None = None
    area_m2: float | None = None
    area_moment_m4: float | None = None
    poisson_ratio: float = 0.3
    elements: int | None = None
    added_mass_kg: float = 0.0
    name: str = ""

    def __post_init__(self):
        tube = self.inner_radius_m is not None and self.outer_radius_m is not None
        section = self.area_m2 is not None and self.area_moment_m4 is not None
        if tube == section:
            raise ValueError(f"casing segment {self.name!r}: give the radii or the area and its moment, one pair")
        if section and self.area_moment_m4 < self.area_m2**2 / (4.0 * math.pi):
            raise ValueError(f"casing segment {self.name!r}: area_moment_m4 = {self.area_moment_m4:g} is below a "
                             f"solid circle's A^2 / (4 pi) = {self.area_m2**2 / (4 * math.pi):g}")

    @property
    def radii(self) -> tuple:
        """(inner, outer) [m]: the tube's, or the tube with the section's area and moment."""
        if self.area_m2 is None:
            return float(self.inner_radius_m), float(self.outer_radius_m)
        sum_sq = 4.0 * self.area_moment_m4 / self.area_m2
        diff_sq = self.area_m2 / math.pi
        return math.sqrt(max(0.0, 0.5 * (sum_sq - diff_sq))), math.sqrt(0.5 * (sum_sq + diff_sq))

    @property
    def section(self) -> tuple:
        """(area [m^2], second moment of area [m^4])."""
        if self.area_m2 is not None:
            return float(self.area_m2), float(self.area_moment_m4)
        return tuple(float(v) for v in section_properties(*self.radii))

    @property
    def element_count(self) -> int:
        return int(self.elements or max(2, math.ceil(self.length_m / DEFAULT_ELEMENT_LENGTH_M - 1e-9)))

    @property
    def effective_density_kg_per_m3(self) -> float:
        area, _ = self.section
        return float(self.density_kg_per_m3) + float(self.added_mass_kg) / (area * float(self.length_m))

    @property
    def mass_kg(self) -> float:
        return self.effective_density_kg_per_m3 * self.section[0] * float(self.length_m)


@dataclass(frozen=True)
class BeamCasing:
    """The casing as a chain of beam segments from ``start_z_m`` (the rotor's axial coordinate, z = 0
    at its first station, + towards the fan) [SI]; ``theory`` is the elements' (timoshenko, rayleigh
    or euler-bernoulli: without rotary inertia)."""

    name: str
    start_z_m: float
    segments: tuple
    theory: str = "timoshenko"

    def __post_init__(self):
        if self.theory not in THEORIES:
            raise ValueError(f"theory must be one of {THEORIES}, got {self.theory!r}")
        if not self.segments:
            raise ValueError("a beam casing needs at least one segment")
        short = [s.name or str(i) for i, s in enumerate(self.segments) if not float(s.length_m) > 0]
        if short:
            raise ValueError(f"casing {self.name!r}: segments {short} have no positive length")

    @property
    def ends_z_m(self) -> np.ndarray:
        """The segments' ends, aft to fore [m] (one more than segments)."""
        return float(self.start_z_m) + np.concatenate([[0.0], np.cumsum([float(s.length_m) for s in self.segments])])

    @property
    def end_z_m(self) -> float:
        return float(self.ends_z_m[-1])

    def _rigid_parts(self):
        ends = self.ends_z_m
        for s, z0, z1 in zip(self.segments, ends[:-1], ends[1:]):
            rotary = s.effective_density_kg_per_m3 * s.section[1] * float(s.length_m)
            yield s.mass_kg, 0.5 * (z0 + z1), float(s.length_m), 0.0 if self.theory == "euler-bernoulli" else rotary

    @property
    def mass_kg(self) -> float:
        return float(sum(m for m, _, _, _ in self._rigid_parts()))

    @property
    def cg_z_m(self) -> float:
        return float(sum(m * z for m, z, _, _ in self._rigid_parts()) / self.mass_kg)

    @property
    def transverse_inertia_kg_m2(self) -> float:
        """About the centre of gravity: each segment's m L^2 / 12 + m (z - z_cg)^2 and its rotary inertia
        rho I L (a thin tube's m r^2 / 2 per unit length; none for euler-bernoulli elements)."""
        cg = self.cg_z_m
        return float(sum(m * (length**2 / 12.0 + (z - cg) ** 2) + rotary
                         for m, z, length, rotary in self._rigid_parts()))

    def contains(self, z_m: float) -> bool:
        return self.start_z_m - SNAP_M <= z_m <= self.end_z_m + SNAP_M

    def mesh(self, stations=()) -> tuple:
        """(node z [m], element -> segment index): the segment ends and ``stations`` (z values on the
        casing, each a node) joined by elements no longer than their segment's own."""
        stations = [float(z) for z in stations]
        outside = [z for z in stations if not self.contains(z)]
        if outside:
            raise ValueError(f"casing {self.name!r} spans z = {self.start_z_m:g} to {self.end_z_m:g} m; "
                             f"stations outside it: {outside}")
        ends = self.ends_z_m
        nodes, owner = [float(ends[0])], []
        for i, s in enumerate(self.segments):
            z0, z1 = float(ends[i]), float(ends[i + 1])
            inside = sorted(z for z in stations if z0 + SNAP_M < z < z1 - SNAP_M)
            breaks = [z0] + [z for k, z in enumerate(inside) if k == 0 or z - inside[k - 1] > SNAP_M] + [z1]
            step = (z1 - z0) / s.element_count
            for a, b in zip(breaks[:-1], breaks[1:]):
                n = max(1, math.ceil((b - a) / step - 1e-9))
                nodes += list(a + (b - a) * np.arange(1, n + 1) / n)
                owner += [i] * n
            nodes[-1] = z1
        return np.asarray(nodes), tuple(owner)

    def node_of(self, nodes: np.ndarray, z_m: float) -> int:
        """The node at ``z_m`` of a mesh made with that station."""
        k = int(np.argmin(np.abs(nodes - float(z_m))))
        if abs(nodes[k] - float(z_m)) > SNAP_M:
            raise ValueError(f"z = {z_m:g} m is no node of casing {self.name!r}'s mesh")
        return k

    def plane_matrices(self, stations=()) -> tuple:
        """(node z, K_p, M_p): one plane's stiffness and mass matrices on (w, slope) per node (the
        complex form's layout, 2 DOFs a node), with no gyroscopic matrix."""
        nodes, owner = self.mesh(stations)
        n = 2 * nodes.size
        K, M = np.zeros((n, n)), np.zeros((n, n))
        for e, i in enumerate(owner):
            s = self.segments[i]
            inner, outer = s.radii
            k, m, _ = shaft_element(float(nodes[e + 1] - nodes[e]), inner, outer, float(s.youngs_modulus_Pa),
                                    float(s.poisson_ratio), s.effective_density_kg_per_m3, self.theory)
            K[2 * e:2 * e + 4, 2 * e:2 * e + 4] += np.asarray(k, dtype=float)
            M[2 * e:2 * e + 4, 2 * e:2 * e + 4] += np.asarray(m, dtype=float)
        return nodes, K, M
