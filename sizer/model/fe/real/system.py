"""The real-coordinate system: support coefficients, connections, assembly and orbits (see the package)."""


from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..rotor import RotorModel, assemble

#: the real DOFs of a rotor node, in order
NODE_DOFS = ("x", "y", "theta_x", "theta_y")
#: a mode whose forward share of kinetic energy is within this of 1/2 is a planar (linear) orbit
PLANAR_TOLERANCE = 1e-6
#: a mode with at least this share of its kinetic energy in the non-rotating structure is structural
STRUCTURAL_FRACTION = 0.5


@dataclass(frozen=True)
class Coefficients:
    """Linear stiffness [N/m] and damping [N s/m] of a support between two points, per direction.

    The force on the first point is -[kxx kxy; kyx kyy] d - [cxx cxy; cyx cyy] d', d the first
    point's displacement relative to the second (the sign convention of bearing coefficients:
    kxy is the x force per unit y displacement).
    """

    kxx: float
    kyy: float
    kxy: float = 0.0
    kyx: float = 0.0
    cxx: float = 0.0
    cyy: float = 0.0
    cxy: float = 0.0
    cyx: float = 0.0

    @classmethod
    def isotropic(cls, stiffness_N_per_m, damping_Ns_per_m=0.0) -> "Coefficients":
        return cls(float(stiffness_N_per_m), float(stiffness_N_per_m),
                   cxx=float(damping_Ns_per_m), cyy=float(damping_Ns_per_m))

    @property
    def stiffness(self) -> np.ndarray:
        return np.array([[self.kxx, self.kxy], [self.kyx, self.kyy]], dtype=float)

    @property
    def damping(self) -> np.ndarray:
        return np.array([[self.cxx, self.cxy], [self.cyx, self.cyy]], dtype=float)

    def dynamic(self, omega_rad_s) -> np.ndarray:
        """K + i Omega C, the complex stiffness under synchronous motion at Omega."""
        return self.stiffness + 1j * omega_rad_s * self.damping

    @property
    def is_isotropic(self) -> bool:
        return (self.kxx == self.kyy and self.cxx == self.cyy and self.kxy == self.kyx == 0.0
                and self.cxy == self.cyx == 0.0)


@dataclass(frozen=True)
class Ellipse:
    """A synchronous orbit x(t) = Re(x e^{i w t}), y(t) = Re(y e^{i w t}).

    Written as r = x + i y = a_f e^{i w t} + a_b e^{-i w t}: a forward circle of radius
    |a_f| = |x + i y| / 2 and a backward one of radius |a_b| = |x - i y| / 2. The ellipse's major
    semi-axis is |a_f| + |a_b| (the largest |r| over a revolution), its minor |(|a_f| - |a_b|)|;
    the orbit turns forward (with the spin, x towards y) when |a_f| > |a_b|.
    """

    x: complex
    y: complex

    @property
    def forward_radius(self) -> float:
        return float(abs(self.x + 1j * self.y) / 2.0)

    @property
    def backward_radius(self) -> float:
        return float(abs(self.x - 1j * self.y) / 2.0)

    @property
    def major(self) -> float:
        return self.forward_radius + self.backward_radius

    @property
    def minor(self) -> float:
        return abs(self.forward_radius - self.backward_radius)

    @property
    def kappa(self) -> float:
        """Signed minor / major: +1 a forward circle, -1 a backward one, 0 a line."""
        major = self.major
        return (self.forward_radius - self.backward_radius) / major if major > 0 else 0.0

    @property
    def whirl(self) -> str:
        if abs(self.kappa) <= PLANAR_TOLERANCE:
            return "planar"
        return "forward" if self.kappa > 0 else "backward"

    @property
    def major_angle_rad(self) -> float:
        """Direction of the major semi-axis from +x [rad], in (-pi/2, pi/2]."""
        a_f = (self.x + 1j * self.y) / 2.0
        a_b = (np.conj(self.x) + 1j * np.conj(self.y)) / 2.0
        if abs(a_b) == 0.0 or abs(a_f) == 0.0:
            return 0.0
        angle = 0.5 * (np.angle(a_f) + np.angle(a_b))
        return float((angle + np.pi / 2) % np.pi - np.pi / 2)

    def at(self, phase_rad):
        """(x, y) at the instants omega t = phase_rad."""
        e = np.exp(1j * np.asarray(phase_rad, dtype=float))
        return (self.x * e).real, (self.y * e).real

    def to_dict(self) -> dict:
        return {"major": self.major, "minor": self.minor, "whirl": self.whirl, "kappa": self.kappa,
                "major_angle_rad": self.major_angle_rad}


@dataclass(frozen=True)
class Connection:
    """A spring-damper between two points of the system.

    operator : 2 x N, the first point's (x, y) displacement minus the second's in terms of the
        system's DOFs (the second point may be the ground)
    kind : "bearing", "housing", "mount" or "pylon"
    """

    name: str
    kind: str
    coefficients: Coefficients
    operator: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class RealSystem:
    """M u'' + (C + Omega G) u' + K u = F in real coordinates [SI].

    The first ``rotor_dofs`` DOFs are the rotor's nodes, four each (:data:`NODE_DOFS`); the rest
    are non-rotating: housing nodes, casing bodies, point masses, the pylon. ``plane_x`` and
    ``plane_y`` (N/2 x N) map u to the two planes' vectors (x-z: x and theta_y, y-z: y and
    -theta_x, and a body's x and y), in which every mass matrix here is the same (``plane_mass``):
    the orbits' forward/backward split uses them.
    """

    K: np.ndarray
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    dof_labels: tuple
    node_count: int
    fan_node: int
    connections: tuple
    plane_x: np.ndarray = field(repr=False)
    plane_y: np.ndarray = field(repr=False)
    plane_mass: np.ndarray = field(repr=False)
    bodies: dict = field(default_factory=dict)

    @property
    def dof_count(self) -> int:
        return self.K.shape[0]

    @property
    def rotor_dofs(self) -> int:
        return 4 * self.node_count

    def connection(self, name: str, kind: str | None = None) -> Connection:
        """The connection ``name`` (a bearing and a mount may share a name: ``kind`` tells them
        apart)."""
        found = [c for c in self.connections if c.name == name and kind in (None, c.kind)]
        if len(found) != 1:
            known = [f"{c.kind} {c.name}" for c in self.connections]
            raise KeyError(f"{'no' if not found else 'more than one'} connection {name!r}"
                           f"{'' if kind is None else ' of kind ' + repr(kind)}; the system has {known}")
        return found[0]

    def connections_of(self, kind: str) -> tuple:
        return tuple(c for c in self.connections if c.kind == kind)

    def translation(self, node: int) -> tuple:
        """(x, y) DOF indices of rotor node ``node``."""
        return 4 * node, 4 * node + 1

    def dynamic_stiffness(self, omega_rad_s) -> np.ndarray:
        """K - Omega^2 M + i Omega (C + Omega G): synchronous motion at the spin Omega."""
        w = float(omega_rad_s)
        return self.K - w * w * self.M + 1j * w * (self.C + w * self.G)


# ------------------------------------------------------------------------------------- assembly
def plane_maps(node_count: int) -> tuple:
    """(Tx, Ty), 2n x 4n: the rotor's real DOFs -> the complex form's (r, phi) per node in the x-z
    plane (x, theta_y) and the y-z plane (y, -theta_x)."""
    n = node_count
    Tx, Ty = np.zeros((2 * n, 4 * n)), np.zeros((2 * n, 4 * n))
    for i in range(n):
        Tx[2 * i, 4 * i], Tx[2 * i + 1, 4 * i + 3] = 1.0, 1.0
        Ty[2 * i, 4 * i + 1], Ty[2 * i + 1, 4 * i + 2] = 1.0, -1.0
    return Tx, Ty


def free_rotor_matrices(model: RotorModel) -> tuple:
    """(K, M, G, M_c, Tx, Ty): the rotor without supports in real coordinates (4 DOF per node),
    from the complex form's element assembly (:func:`.rotor.assemble` without the bearings); M_c is
    the complex form's mass matrix (each plane's) and Tx, Ty the plane maps (:func:`plane_maps`)."""
    if model.is_symbolic() or model.batch_shape():
        raise ValueError("the real-coordinate model takes one numeric rotor")
    mats = assemble(replace(model, bearings=()))
    K, M, P = (np.asarray(a, dtype=float) for a in (mats.K, mats.M, mats.P))
    Tx, Ty = plane_maps(model.node_count)
    K4 = Tx.T @ K @ Tx + Ty.T @ K @ Ty
    M4 = Tx.T @ M @ Tx + Ty.T @ M @ Ty
    G4 = Tx.T @ P @ Ty - Ty.T @ P @ Tx
    return K4, M4, G4, M, Tx, Ty


def node_point(system_dofs: int, node: int) -> np.ndarray:
    """The 2 x N operator of rotor node ``node``'s (x, y)."""
    L = np.zeros((2, system_dofs))
    L[0, 4 * node], L[1, 4 * node + 1] = 1.0, 1.0
    return L


def add_connection(K, C, connection: Connection):
    """K += D^T K_c D, C += D^T C_c D (in place)."""
    D = connection.operator
    K += D.T @ connection.coefficients.stiffness @ D
    C += D.T @ connection.coefficients.damping @ D


def bearing_coefficients(model: RotorModel, coefficients: dict | None = None) -> dict:
    """name -> :class:`Coefficients` of every bearing: ``coefficients`` where given, else the
    rotor's isotropic stiffness and damping (the analysed, post-fuse state)."""
    given = coefficients or {}
    unknown = set(given) - set(model.bearing_names)
    if unknown:
        raise ValueError(f"no bearing named {sorted(unknown)}; the rotor has {list(model.bearing_names)}")
    return {b.name: given.get(b.name) or Coefficients.isotropic(b.stiffness_N_per_m, b.damping_Ns_per_m)
            for b in model.bearings}


def grounded_system(model: RotorModel, coefficients: dict | None = None) -> RealSystem:
    """The rotor on rigid ground: each bearing a :class:`Coefficients` from its node to the ground
    (``coefficients``: name -> Coefficients; default the rotor's isotropic bearings)."""
    K, M, G, Mc, Tx, Ty = free_rotor_matrices(model)
    n = K.shape[0]
    C = np.zeros((n, n))
    nodes = model.station_nodes()
    connections = []
    given = bearing_coefficients(model, coefficients)
    for b in model.bearings:
        conn = Connection(b.name, "bearing", given[b.name],
                          node_point(n, nodes[b.station]))
        add_connection(K, C, conn)
        connections.append(conn)
    labels = tuple(f"{d}_{i}" for i in range(model.node_count) for d in NODE_DOFS)
    return RealSystem(K, M, C, G, labels, model.node_count, nodes[model.fan.station], tuple(connections),
                      Tx, Ty, Mc)


# ------------------------------------------------------------------------------------- orbits
def forward_backward_energy(system: RealSystem, shape) -> tuple:
    """(E_f, E_b): the kinetic energy (per omega^2, averaged over a cycle) of the forward and the
    backward circles of a synchronous or modal amplitude vector ``shape`` (N complex).

    In the two planes the amplitude is (X, Y) = (Tx u, Ty u); the forward complex amplitude is
    w_f = (X + i Y) / 2 and the backward one w_b = (conj X + i conj Y) / 2, and with the planes'
    common mass matrix M_p the cycle-averaged kinetic energy splits exactly into
    w_f^H M_p w_f + w_b^H M_p w_b (the cross terms vanish over a cycle)."""
    u = np.asarray(shape, dtype=complex)
    X, Y = system.plane_x @ u, system.plane_y @ u
    w_f = (X + 1j * Y) / 2.0
    w_b = (np.conj(X) + 1j * np.conj(Y)) / 2.0
    Mp = system.plane_mass
    return float(np.real(np.vdot(w_f, Mp @ w_f))), float(np.real(np.vdot(w_b, Mp @ w_b)))


def node_orbits(system: RealSystem, shape) -> list:
    """The :class:`Ellipse` of every rotor node's translation."""
    u = np.asarray(shape, dtype=complex)
    return [Ellipse(complex(u[4 * i]), complex(u[4 * i + 1])) for i in range(system.node_count)]
