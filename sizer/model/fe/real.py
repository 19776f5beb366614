"""The rotor in real coordinates: four DOF per node, anisotropic and cross-coupled supports.

The complex coordinates of :mod:`.elements` (r = x + i y, phi = dr/dz) hold only while the
supports are isotropic: a bearing with kxx != kyy or a cross-coupling kxy couples r to its
conjugate, and forward and backward whirl then mix in every response. Here every node keeps its
four real DOFs (x, y, theta_x, theta_y), theta_x and theta_y the rotations about the x and y
axes (right hand, z along the rotor towards the fan), so that dx/dz = theta_y and
dy/dz = -theta_x. The equation of motion is

    M u'' + (C + Omega G) u' + K u = F(t)

with the shaft and disks built from the same element matrices as the complex form (this module
assembles them with :func:`.rotor.assemble` and splits each into its two planes): the x-z plane
sees (x, theta_y), the y-z plane (y, -theta_x), each with the element's K and M, and the
complex form's -i Omega P becomes the skew-symmetric Omega G with G = Tx^T P Ty - Ty^T P Tx.
On isotropic supports the two forms are one equation (tested to 1e-10).

Supports, housings, engine mounts and the pylon are :class:`Connection` s: a 2 x 2 stiffness
[kxx kxy; kyx kyy] and damping between two points (a rotor node, a casing station, a point mass,
or the ground). The force of a connection on its first point is -(K_c + i Omega C_c) (u_a - u_b)
for a relative displacement u_a - u_b, so its K_c enters the global matrix as D^T K_c D with D
the 2 x N operator of that relative displacement (right for an unsymmetric K_c as well).

Analyses (numpy and SciPy; this module is not used inside the NLP):

* :func:`complex_modes`: the quadratic eigenproblem (s^2 M + s (C + Omega G) + K) psi = 0 by the
  state-space form (generalised when some DOFs have no mass, such as a massless casing: they give
  infinite roots, dropped), each root refined by Newton's method on the quadratic problem. A mode's whirl comes
  from its orbits: every node pair (x, y) [or (theta_y, -theta_x)] is split into a forward and a
  backward circle, r = a_f e^{i w t} + a_b e^{-i w t}; the mode is forward when the forward
  circles carry more of its kinetic energy.
* :func:`unbalance_response`: the synchronous response, each node's orbit an :class:`Ellipse`
  (major and minor semi-axes, whirl), each connection's force an ellipse whose major semi-axis is
  the largest force over a revolution.

See docs/structure_model.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .modes import OVERDAMPED
from .response import unbalance_force_N
from .rotor import RotorModel, assemble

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


# ------------------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class ComplexMode:
    """A damped mode at one spin speed: u(t) = Re(shape e^{s t}), s = eigenvalue, Im s > 0.

    whirl : "forward" or "backward" by the larger share of kinetic energy in forward or backward
        circles (:func:`forward_backward_energy`); "planar" when they are equal within
        PLANAR_TOLERANCE (a non-rotating rotor on anisotropic supports)
    forward_fraction : the forward circles' share of the kinetic energy
    mixed : the rotor nodes with a visible orbit (major >= 1e-3 of the largest) do not all turn
        the same way
    casing_energy_fraction : the share of the kinetic energy in the non-rotating DOFs
    """

    spin_rad_s: float
    eigenvalue: complex
    shape: np.ndarray = field(repr=False)
    whirl: str = ""
    forward_fraction: float = 0.0
    mixed: bool = False
    casing_energy_fraction: float = 0.0
    node_kappa: tuple = field(repr=False, default=())

    @property
    def frequency_rad_s(self) -> float:
        return float(self.eigenvalue.imag)

    @property
    def natural_frequency_rad_s(self) -> float:
        return float(abs(self.eigenvalue))

    @property
    def damping_ratio(self) -> float:
        return float(-self.eigenvalue.real / abs(self.eigenvalue))

    @property
    def log_decrement(self) -> float:
        z = min(max(self.damping_ratio, -0.999999), 0.999999)
        return float(2.0 * np.pi * z / np.sqrt(1.0 - z * z))

    @property
    def structural(self) -> bool:
        """A mode of the non-rotating structure (casing, mounts): most of its energy is there."""
        return self.casing_energy_fraction >= STRUCTURAL_FRACTION

    def to_dict(self) -> dict:
        return {"speed_rad_s": self.spin_rad_s, "frequency_rad_s": self.frequency_rad_s,
                "damping_ratio": self.damping_ratio, "whirl": self.whirl, "mixed": self.mixed,
                "casing_energy_fraction": self.casing_energy_fraction, "structural": self.structural}


def _state_pencil(system: RealSystem, spin_rad_s):
    """(A, B) of B z' = A z, z = (u, u'): B = diag(I, M), A = [0 I; -K -(C + Omega G)]."""
    n = system.dof_count
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -system.K
    A[n:, n:] = -(system.C + spin_rad_s * system.G)
    B[:n, :n] = np.eye(n)
    B[n:, n:] = system.M
    return A, B


def refine_mode(system: RealSystem, spin_rad_s, s, psi, max_iter=12):
    """(s, psi) of (s^2 M + s (C + Omega G) + K) psi = 0 by Newton's method from (s, psi),
    normalised by v^H psi = 1 with v the starting shape.

    The state-space eigenvalue of a low mode carries the error of the largest ones (eps |A|, about
    1e-8 relative on the NSA rotors); two or three Newton steps on the N x N problem bring it to
    the precision of that mode alone. Stops when a step moves s by at most 1e-13 |s|; the start is
    kept when Newton fails, wanders off (by more than 1e-6 |s|: a double root, where the bordered
    Jacobian is singular) or does not lower the residual."""
    n = system.dof_count
    M, K = system.M, system.K
    Gc = system.C + spin_rad_s * system.G
    start = np.asarray(psi, dtype=complex)
    v = start / np.vdot(start, start)
    x, lam = start / np.vdot(v, start), complex(s)

    def residual(lam_, x_):
        return np.linalg.norm((lam_ * lam_ * M + lam_ * Gc + K) @ x_) / np.linalg.norm(x_)

    r0 = residual(lam, x)
    J = np.zeros((n + 1, n + 1), dtype=complex)
    J[n, :n] = np.conj(v)
    with np.errstate(all="ignore"):
        for _ in range(max_iter):
            T = lam * lam * M + lam * Gc + K
            J[:n, :n], J[:n, n] = T, (2.0 * lam * M + Gc) @ x
            try:
                step = np.linalg.solve(J, -np.concatenate([T @ x, [np.vdot(v, x) - 1.0]]))
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(step)):
                break
            x, lam = x + step[:n], lam + step[n]
            if abs(step[n]) <= 1e-13 * abs(lam):
                break
    if not (np.isfinite(lam) and abs(lam - s) <= 1e-6 * abs(s) and residual(lam, x) <= r0):
        return complex(s), start
    return lam, x


def describe_mode(system: RealSystem, spin_rad_s, s, psi) -> ComplexMode:
    """The whirl, its mixing along the rotor and the casing's energy share of an eigenpair."""
    e_f, e_b = forward_backward_energy(system, psi)
    total = e_f + e_b
    fraction = e_f / total if total > 0 else 0.5
    if abs(fraction - 0.5) <= PLANAR_TOLERANCE:
        whirl = "planar"
    else:
        whirl = "forward" if fraction > 0.5 else "backward"
    orbits = node_orbits(system, psi)
    biggest = max(o.major for o in orbits)
    kappas = tuple(o.kappa for o in orbits)
    visible = [o.kappa for o in orbits if biggest > 0 and o.major >= 1e-3 * biggest
               and abs(o.kappa) > PLANAR_TOLERANCE]
    mixed = bool(visible) and min(visible) < 0 < max(visible)
    r = system.rotor_dofs
    u = np.asarray(psi, dtype=complex)
    kinetic = float(np.real(np.vdot(u, system.M @ u)))
    casing = float(np.real(np.vdot(u[r:], system.M[r:, r:] @ u[r:])))
    return ComplexMode(float(spin_rad_s), complex(s), u, whirl, float(fraction), mixed,
                       casing / kinetic if kinetic > 0 else 0.0, kappas)


def complex_modes(system: RealSystem, spin_rad_s, max_frequency_rad_s=None, refine=True) -> list:
    """The damped modes at one spin speed, ascending in whirl frequency Im s > 0 [rad/s].

    Non-oscillating roots, overdamped ones (damping ratio >= modes.OVERDAMPED) and the infinite
    roots of massless DOFs are dropped, as are modes above ``max_frequency_rad_s``."""
    n = system.dof_count
    A, B = _state_pencil(system, float(spin_rad_s))
    if np.all(np.diag(system.M) > 0) and np.linalg.cond(system.M) < 1e12:
        # every DOF has mass: the standard form M^-1 is 3-4 times quicker than the QZ pencil
        A[n:] = np.linalg.solve(system.M, A[n:])
        s, vecs = np.linalg.eig(A)
    else:
        from scipy.linalg import eig

        s, vecs = eig(A, B)
    finite = np.isfinite(s)
    s, vecs = s[finite], vecs[:, finite]
    scale = max(1.0, float(np.max(np.abs(s)))) if s.size else 1.0
    keep = s.imag > 1e-9 * scale
    with np.errstate(invalid="ignore", divide="ignore"):
        keep &= (-s.real / np.abs(s)) < OVERDAMPED
    if max_frequency_rad_s is not None:
        keep &= s.imag <= 1.05 * max_frequency_rad_s
    out = []
    for k in np.nonzero(keep)[0]:
        lam, psi = complex(s[k]), vecs[:n, k]
        if refine:
            lam, psi = refine_mode(system, spin_rad_s, lam, psi)
        if max_frequency_rad_s is not None and lam.imag > max_frequency_rad_s:
            continue
        psi = psi / psi[np.argmax(np.abs(psi[:system.rotor_dofs] if system.rotor_dofs else psi))]
        out.append(describe_mode(system, spin_rad_s, lam, psi))
    return sorted(out, key=lambda m: m.frequency_rad_s)


def campbell(system: RealSystem, speeds, max_frequency_rad_s=None) -> list:
    """[complex_modes(system, w) for w in speeds]: the Campbell diagram's modes."""
    return [complex_modes(system, float(w), max_frequency_rad_s) for w in np.asarray(speeds, dtype=float)]


# ------------------------------------------------------------------------------------- response
@dataclass(frozen=True)
class RealResponse:
    """The synchronous response u(t) = Re(amplitude e^{i Omega t}) [m, rad]."""

    system: RealSystem = field(repr=False)
    spin_rad_s: float
    amplitude: np.ndarray = field(repr=False)

    def orbit(self, node: int) -> Ellipse:
        ix, iy = self.system.translation(node)
        return Ellipse(complex(self.amplitude[ix]), complex(self.amplitude[iy]))

    @property
    def orbits(self) -> list:
        return node_orbits(self.system, self.amplitude)

    @property
    def fan_orbit(self) -> Ellipse:
        return self.orbit(self.system.fan_node)

    def deflection(self, name: str, kind: str | None = None) -> Ellipse:
        """The relative displacement across connection ``name`` (first point minus second)."""
        d = self.system.connection(name, kind).operator @ self.amplitude
        return Ellipse(complex(d[0]), complex(d[1]))

    def force(self, name: str, kind: str | None = None) -> Ellipse:
        """The force connection ``name`` transmits from its first point to its second:
        (K_c + i Omega C_c) d, d its deflection. Its major semi-axis is the peak over a revolution.
        For a bearing that is the force on the casing (or the ground), for a mount the force on
        the pylon."""
        conn = self.system.connection(name, kind)
        f = conn.coefficients.dynamic(self.spin_rad_s) @ (conn.operator @ self.amplitude)
        return Ellipse(complex(f[0]), complex(f[1]))

    def forces(self, kind: str | None = None) -> dict:
        """{name: force ellipse} of the connections of ``kind`` (every one when None, which needs
        the names to differ across kinds)."""
        chosen = [c for c in self.system.connections if kind in (None, c.kind)]
        if len({c.name for c in chosen}) != len(chosen):
            raise ValueError("connections of different kinds share a name: give the kind")
        return {c.name: self.force(c.name, c.kind) for c in chosen}


def unbalance_force_vector(system: RealSystem, spin_rad_s, unbalance_kg_m: dict) -> np.ndarray:
    """F of rotating unbalances {node: m e [kg m], complex for a phase}: at each node
    f_x + i f_y = m e Omega^2 e^{i Omega t}, i.e. amplitudes F_x = m e Omega^2, F_y = -i m e Omega^2."""
    F = np.zeros(system.dof_count, dtype=complex)
    w2 = float(spin_rad_s) ** 2
    for node, me in unbalance_kg_m.items():
        ix, iy = system.translation(int(node))
        F[ix] += me * w2
        F[iy] += -1j * me * w2
    return F


def unbalance_response(system: RealSystem, spin_rad_s, model: RotorModel | None = None,
                       unbalance_kg_m: dict | None = None) -> RealResponse:
    """The synchronous response to the fan's unbalance m_fan eps of ``model`` (as
    :func:`.response.unbalance_force_N`), or to ``unbalance_kg_m`` {node: m e}."""
    w = float(spin_rad_s)
    if unbalance_kg_m is None:
        if model is None:
            raise ValueError("give the rotor model (its fan's unbalance) or unbalance_kg_m")
        unbalance_kg_m = {system.fan_node: float(unbalance_force_N(model, 1.0))}
    F = unbalance_force_vector(system, w, unbalance_kg_m)
    return RealResponse(system, w, np.linalg.solve(system.dynamic_stiffness(w), F))
