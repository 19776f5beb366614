"""The rotor as the finite-element model sees it: named shaft segments, disks and bearings.

A rotor is a chain of stations along its axis, z = 0 at the aft end of the first
segment and increasing towards the fan. Segment i runs from station i to station i+1
and is meshed into ``elements`` equal beam elements; disks and bearings sit at
stations. The casing's free body (two engine mounts, weight, thrust) is tied to
stations too, so that a longer segment moves every mount or bearing beyond it.

Every numeric field may be a float or a CasADi symbol: the sizing NLP replaces the
design variables with symbols (:func:`dataclasses.replace`) and assembles the same
matrices. Only the topology (segments, element counts, which station holds what) must
be plain Python.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from .._math import is_symbolic
from . import casing, casing_fb
from .elements import THEORIES, Element, ElementMatrices, disk_element, section_properties, shaft_element
from .stations import MountLayout, Point  # noqa: F401 (defined there; imported from here across the package)


@dataclass(frozen=True)
class Segment(Element):
    """A uniform hollow shaft segment [SI]; ``elements`` beam elements of equal length.

    As an :class:`~.elements.Element` it gives the matrices of each of those beam elements.
    """

    DOFS = 4

    name: str
    length_m: Any
    inner_radius_m: Any
    outer_radius_m: Any
    youngs_modulus_Pa: Any
    poisson_ratio: Any
    density_kg_per_m3: Any
    elements: int
    carries_torque: bool = True

    def matrices(self, theory: str = "timoshenko") -> ElementMatrices:
        """K, M and G of one of the segment's ``elements`` equal beam elements (no damping)."""
        k, m, g = shaft_element(self.length_m / self.elements, self.inner_radius_m, self.outer_radius_m,
                                self.youngs_modulus_Pa, self.poisson_ratio, self.density_kg_per_m3, theory)
        return ElementMatrices(M=m, K=k, G=g)


@dataclass(frozen=True)
class Disk(Element):
    """A rigid disk at a station: mass [kg], polar and transverse inertia [kg m^2]."""

    DOFS = 2

    name: str
    station: int
    mass_kg: Any
    polar_inertia_kg_m2: Any
    transverse_inertia_kg_m2: Any

    def matrices(self, theory: str = "timoshenko") -> ElementMatrices:
        """M and G on (r, phi): the rigid disk has no stiffness or damping of its own."""
        m, g = disk_element(self.mass_kg, self.polar_inertia_kg_m2, self.transverse_inertia_kg_m2)
        return ElementMatrices(M=m, G=g)


@dataclass(frozen=True)
class Bearing(Element):
    """A linear isotropic bearing support at a station.

    stiffness_N_per_m : k [N/m] in the analysed (for the front bearing: post-fuse) state
    damping_Ns_per_m : viscous c [N s/m] (a squeeze-film damper; 0 = undamped)
    intact_stiffness_N_per_m : k before the fuse breaks [N/m], or None (no fuse)
    fuse_load_N : the load at which the fuse breaks [N], or None
    """

    DOFS = 1

    name: str
    station: int
    stiffness_N_per_m: Any
    damping_Ns_per_m: Any = 0.0
    intact_stiffness_N_per_m: Any = None
    fuse_load_N: Any = None

    def matrices(self, theory: str = "timoshenko", stiffness=None) -> ElementMatrices:
        """K and C on r (scalars); ``stiffness`` in place of the analysed one (e.g. intact)."""
        return ElementMatrices(K=self.stiffness_N_per_m if stiffness is None else stiffness, C=self.damping_Ns_per_m)


@dataclass(frozen=True)
class RotorModel:
    """Everything the FE analyses need [SI].

    The unbalance m_fan * eccentricity acts at the disk named ``fan_disk``.
    ``theory`` is the element formulation (see :mod:`sizer.model.fe.elements`).
    """

    segments: tuple
    disks: tuple
    bearings: tuple
    mounts: MountLayout
    station_names: tuple
    eccentricity_m: Any
    operating_speed_rad_s: Any
    lp_shaft_torque_Nm: Any
    fan_disk: str = "fan"
    theory: str = "timoshenko"
    #: the engine around the rotor in the complex form (a :class:`~.casing.EngineCasing`), or None:
    #: the bearings on rigid ground and the mount loads from the casing's free body
    casing: Any = None

    def __post_init__(self):
        if self.theory not in THEORIES:
            raise ValueError(f"theory must be one of {THEORIES}")
        if len(self.station_names) != len(self.segments) + 1:
            raise ValueError("one station name per segment end is needed")

    # ----------------------------------------------------------------- lookup
    def disk(self, name: str) -> Disk:
        return next(d for d in self.disks if d.name == name)

    def bearing(self, name: str) -> Bearing:
        return next(b for b in self.bearings if b.name == name)

    def segment(self, name: str) -> Segment:
        return next(s for s in self.segments if s.name == name)

    @property
    def fan(self) -> Disk:
        return self.disk(self.fan_disk)

    @property
    def bearing_names(self) -> tuple:
        return tuple(b.name for b in self.bearings)

    @property
    def segment_names(self) -> tuple:
        return tuple(s.name for s in self.segments)

    # ----------------------------------------------------------------- geometry
    def station_z(self) -> list:
        """z of every station [m] (floats or symbols)."""
        z = [0.0]
        for s in self.segments:
            z.append(z[-1] + s.length_m)
        return z

    def point_z(self, point: Point):
        return self.station_z()[point.station] + point.offset_m

    def station_nodes(self) -> list[int]:
        """Mesh node index of every station."""
        nodes = [0]
        for s in self.segments:
            nodes.append(nodes[-1] + s.elements)
        return nodes

    @property
    def node_count(self) -> int:
        return self.station_nodes()[-1] + 1

    @property
    def rotor_dof_count(self) -> int:
        """The rotor's own complex DOFs (r, phi per node); the casing's follow them."""
        return 2 * self.node_count

    @property
    def forward_backward(self) -> bool:
        """Whether the casing has an anisotropic or cross-coupled support: the system is then the
        forward/backward form of :mod:`.casing_fb`, twice the complex DOFs."""
        return self.casing is not None and not self.casing.isotropic

    @property
    def dof_count(self) -> int:
        """The system's DOFs: the rotor's, the casing's (and in the forward/backward form both halves)."""
        half = self.rotor_dof_count + (0 if self.casing is None else self.casing.dof_count)
        return 2 * half if self.forward_backward else half

    def node_z(self) -> np.ndarray:
        """z of every mesh node [m] (floats only)."""
        z = [0.0]
        for s in self.segments:
            step, base = float(s.length_m) / s.elements, z[-1]
            z.extend([base + step * (k + 1) for k in range(s.elements)])
        return np.array(z)

    def element_segments(self) -> list[int]:
        """Segment index of every element, in mesh order."""
        return [i for i, s in enumerate(self.segments) for _ in range(s.elements)]

    def refined(self, factor: int = 2) -> "RotorModel":
        """The same rotor on a mesh ``factor`` times finer."""
        return replace(self, segments=tuple(replace(s, elements=s.elements * factor) for s in self.segments))

    def on_coarse_nodes(self, fine_vector) -> np.ndarray:
        """A DOF vector of :meth:`refined` (2) at this rotor's nodes: the fine mesh's even nodes, then the
        casing's DOFs (which refining leaves as they are)."""
        fine = np.asarray(fine_vector)
        rotor_dofs = 2 * (2 * self.node_count - 1)
        if self.forward_backward:       # each half coarsened alike
            h = fine.shape[0] // 2
            return np.concatenate([self.on_coarse_nodes_half(fine[:h], rotor_dofs),
                                   self.on_coarse_nodes_half(fine[h:], rotor_dofs)])
        return self.on_coarse_nodes_half(fine, rotor_dofs)

    @staticmethod
    def on_coarse_nodes_half(fine, rotor_dofs: int) -> np.ndarray:
        return np.concatenate([fine[:rotor_dofs].reshape(-1, 2)[::2].ravel(), fine[rotor_dofs:]])

    def with_mesh(self, elements: dict) -> "RotorModel":
        """The same rotor with ``elements`` per segment (name -> count)."""
        return replace(self, segments=tuple(replace(s, elements=int(elements.get(s.name, s.elements)))
                                            for s in self.segments))

    def with_density_scale(self, factor: float) -> "RotorModel":
        """Shaft densities times ``factor`` (a massless shaft at factor -> 0)."""
        return replace(self, segments=tuple(replace(s, density_kg_per_m3=s.density_kg_per_m3 * factor)
                                            for s in self.segments))

    def shaft_mass_kg(self):
        """Mass of every segment, rho A L summed [kg]."""
        total = 0.0
        for s in self.segments:
            area, _ = section_properties(s.inner_radius_m, s.outer_radius_m)
            total = total + s.density_kg_per_m3 * area * s.length_m
        return total

    def segment_mass_kg(self, segment: Segment):
        area, _ = section_properties(segment.inner_radius_m, segment.outer_radius_m)
        return segment.density_kg_per_m3 * area * segment.length_m

    def numeric_fields(self) -> list:
        """Every numeric field of the rotor (floats, numpy arrays or CasADi symbols)."""
        g = self.mounts
        values = [self.eccentricity_m, self.operating_speed_rad_s, self.lp_shaft_torque_Nm,
                  g.thrust_offset_m, g.thrust_angle_rad, g.net_thrust_N, g.engine_mass_kg, g.gravity_m_per_s2]
        values += [getattr(g, n).offset_m for n in ("front", "rear", "centre_of_gravity", "thrust_point")]
        for s in self.segments:
            values += [s.length_m, s.inner_radius_m, s.outer_radius_m, s.youngs_modulus_Pa, s.poisson_ratio,
                       s.density_kg_per_m3]
        for b in self.bearings:
            values += [b.stiffness_N_per_m, b.damping_Ns_per_m, b.intact_stiffness_N_per_m, b.fuse_load_N]
        for d in self.disks:
            values += [d.mass_kg, d.polar_inertia_kg_m2, d.transverse_inertia_kg_m2]
        if self.casing is not None:
            values += self.casing.numeric_fields()
        return [v for v in values if v is not None]

    def batch_shape(self) -> tuple:
        """The shape of a batch of rotors whose fields hold numpy arrays (one per sample, see
        :mod:`sizer.uncertainty`); () for a single rotor."""
        values = self.numeric_fields()
        if is_symbolic(*values):
            return ()
        return np.broadcast_shapes(*(np.shape(v) for v in values))

    def take(self, rows) -> "RotorModel":
        """Samples ``rows`` of a batch of rotors (fields holding (S,) arrays): every array field
        indexed by ``rows``, scalars kept; the same topology."""
        rows = np.asarray(rows)

        def pick(obj):
            if hasattr(obj, "__dataclass_fields__"):
                return replace(obj, **{f: pick(getattr(obj, f)) for f in obj.__dataclass_fields__})
            if isinstance(obj, tuple):
                return tuple(pick(v) for v in obj)
            return obj[rows] if np.ndim(obj) else obj

        return replace(self, segments=pick(self.segments), disks=pick(self.disks), bearings=pick(self.bearings),
                       mounts=pick(self.mounts), eccentricity_m=pick(self.eccentricity_m), casing=pick(self.casing),
                       operating_speed_rad_s=pick(self.operating_speed_rad_s),
                       lp_shaft_torque_Nm=pick(self.lp_shaft_torque_Nm))

    def is_symbolic(self) -> bool:
        values = [self.eccentricity_m, self.operating_speed_rad_s]
        for s in self.segments:
            values += [s.length_m, s.inner_radius_m, s.outer_radius_m, s.youngs_modulus_Pa, s.density_kg_per_m3]
        for b in self.bearings:
            values += [b.stiffness_N_per_m, b.damping_Ns_per_m]
        for d in self.disks:
            values += [d.mass_kg, d.polar_inertia_kg_m2, d.transverse_inertia_kg_m2]
        if self.casing is not None:
            values += self.casing.numeric_fields()
        return is_symbolic(*values)


@dataclass(frozen=True)
class Matrices:
    """Assembled rotor matrices in complex coordinates (see :mod:`.elements`).

    K includes the bearing springs in the analysed state; C the bearing dampers.
    ``element_blocks`` keeps each element's (K_e, M_e, P_e) for force recovery.
    """

    K: Any
    M: Any
    P: Any
    C: Any
    fan_dof: int
    bearing_dofs: dict
    element_blocks: list = field(repr=False, default_factory=list)
    #: the casing's first DOF (u; psi follows), None on rigid ground
    casing_dof: int | None = None
    #: the forward/backward form (:mod:`.casing_fb`): the first DOF of the second (conjugate backward)
    #: half; None in the complex form
    backward_dof: int | None = None

    @property
    def forward_backward(self) -> bool:
        """Whether these are the forward/backward form's doubled matrices."""
        return self.backward_dof is not None

    def take(self, rows) -> "Matrices":
        """Rotors ``rows`` of a stack of matrices (*batch, n, n); a single rotor's are kept."""
        def pick(a):
            return np.asarray(a)[rows] if np.ndim(a) == 3 else a

        return replace(self, K=pick(self.K), M=pick(self.M), P=pick(self.P), C=pick(self.C), element_blocks=[])


def _zeros(n, symbolic, batch=()):
    return ca.SX(n, n) if symbolic else np.zeros(tuple(batch) + (n, n))


def assemble(model: RotorModel, bearing_stiffness: dict | None = None) -> Matrices:
    """Global K, M, P, C of the rotor [SI].

    Parameters
    ----------
    model : the rotor (floats or CasADi symbols)
    bearing_stiffness : optional name -> stiffness [N/m] replacing a bearing's (e.g. the
        intact front-bearing stiffness)
    """
    symbolic = model.is_symbolic()
    n = casing_fb.half_dofs(model) if model.forward_backward else model.dof_count
    # a batch of rotors (numpy arrays in the fields) assembles a stack of matrices (*batch, n, n)
    batch = () if symbolic else model.batch_shape()
    K, M, P, C = (_zeros(n, symbolic, batch) for _ in range(4))

    def at(a, b):
        return (a, b) if symbolic else (Ellipsis, a, b)

    nodes = model.station_nodes()
    blocks = []
    targets = {"K": K, "M": M, "C": C}

    def add_entry(target, i, j, value):
        targets[target][at(i, j)] += value

    def add(first_dof, element: Element, em: ElementMatrices):
        if element.DOFS == 1:
            idx = at(first_dof, first_dof)
        else:
            sl = slice(first_dof, first_dof + element.DOFS)
            idx = at(sl, sl)
        for target, block in ((K, em.K), (M, em.M), (P, em.G), (C, em.C)):
            if block is not None:
                target[idx] += block

    node = 0
    for s in model.segments:
        em = s.matrices(model.theory)
        for _ in range(s.elements):
            add(2 * node, s, em)
            blocks.append((em.K, em.M, em.G))
            node += 1
    for d in model.disks:
        add(2 * nodes[d.station], d, d.matrices(model.theory))
    bearing_dofs = {}
    for b in model.bearings:
        i = 2 * nodes[b.station]
        em = b.matrices(model.theory, (bearing_stiffness or {}).get(b.name))
        if model.casing is None:
            add(i, b, em)
        else:       # a spring from the journal to its casing station
            casing.add_spring(add_entry, casing.bearing_operator(model, b), em.K, em.C)
        bearing_dofs[b.name] = i
    if model.casing is not None:
        casing.add_structure(model, add_entry)
    fan_dof = 2 * nodes[model.fan.station]
    mats = Matrices(K, M, P, C, fan_dof, bearing_dofs, blocks,
                    None if model.casing is None else casing.casing_first_dof(model))
    return casing_fb.doubled(model, mats, bearing_stiffness) if model.forward_backward else mats
