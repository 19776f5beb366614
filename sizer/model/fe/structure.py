"""The engine around the rotor: a two-level model of rotor, casing, mounts and pylon.

The rotor (:mod:`.real`, four DOFs per node) sits on bearings that no longer go to the ground:
each is a spring-damper from a rotor node to a station of a non-rotating support, optionally in
series with a housing stiffness (through a housing node, massless unless given a mass). The
supports are

* a :class:`RigidCasing`: a rigid body with mass, centre of gravity and transverse inertia, four
  DOFs at its centre of gravity (x, y, theta_x, theta_y); a station at z moves by
  x = x_cg + theta_y (z - z_cg), y = y_cg - theta_x (z - z_cg);
* a :class:`~.casing_beam.BeamCasing`: non-rotating beam segments (fan case, intermediate case,
  core casing), four DOFs a node, meshed onto every station attached to it;
* :class:`PointMass` es: two DOFs (x, y) each (a support pedestal, a bearing housing, ROSS's
  ``PointMass`` on a linked node).

Engine mounts (:class:`Mount`) are spring-dampers, per direction, from a support's station to the
pylon, which is the ground unless a :class:`Pylon` (a point mass on its own spring to the ground)
is given. A support may also stand on the ground through a :class:`Mount` with ``to="ground"``
(:func:`GroundSupport`; ROSS's support bearing on a linked node).

Everything is plain data (floats); :func:`coupled_system` turns it into a :class:`.real.RealSystem`
whose analyses (:func:`.real.complex_modes`, :func:`.real.unbalance_response`) are the rotor's.
See docs/structure_model.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .casing_beam import BeamCasing
from .real import (
    NODE_DOFS,
    Coefficients,
    Connection,
    RealSystem,
    add_connection,
    bearing_coefficients,
    free_rotor_matrices,
    node_point,
    plane_maps,
)
from .rotor import RotorModel


@dataclass(frozen=True)
class RigidCasing:
    """A rigid non-rotating body [kg, m, kg m^2]: the casing as one piece.

    cg_z_m : its centre of gravity on the rotor's axial coordinate (z = 0 at the rotor's first
        station, towards the fan)
    transverse_inertia_kg_m2 : about an axis through the centre of gravity normal to the rotor
        axis (pitch = yaw); a massless casing (0, 0) is a rigid massless link between its stations
    """

    name: str
    mass_kg: float
    cg_z_m: float
    transverse_inertia_kg_m2: float


@dataclass(frozen=True)
class PointMass:
    """A non-rotating point mass [kg] with two DOFs (x, y); ``z_m`` is where it is (for plots)."""

    name: str
    mass_kg: float
    z_m: float = 0.0


@dataclass(frozen=True)
class BearingSupport:
    """A rotor bearing on a support.

    bearing : the rotor bearing's name (its station is the rotor node)
    coefficients : the bearing's, or None for the rotor's own isotropic k and c
    support : the name of a casing or point mass, or None for the ground
    z_m : the support station (a casing's); default the bearing's own z
    housing : a housing stiffness in series (bearing node -> housing node -> support), or None
    housing_mass_kg : the housing node's mass (two DOFs); 0 makes it a massless series link
    """

    bearing: str
    coefficients: Coefficients | None = None
    support: str | None = None
    z_m: float | None = None
    housing: Coefficients | None = None
    housing_mass_kg: float = 0.0


@dataclass(frozen=True)
class Mount:
    """A spring-damper per direction from a support station to its far end: the pylon (``to =
    "pylon"``, an engine mount; the ground when the structure has no pylon) or the ground (``to =
    "ground"``: a support pedestal on its foundation, ROSS's support bearing on a linked node)."""

    name: str
    support: str
    coefficients: Coefficients
    z_m: float = 0.0
    to: str = "pylon"

    def __post_init__(self):
        if self.to not in FAR_ENDS:
            raise ValueError(f"mount {self.name!r}: to must be one of {FAR_ENDS}, got {self.to!r}")

    @property
    def kind(self) -> str:
        """The connection kind: "mount" to the pylon, "ground" to the ground."""
        return "mount" if self.to == "pylon" else "ground"


#: what a :class:`Mount`'s far end may be
FAR_ENDS = ("pylon", "ground")


def GroundSupport(name: str, support: str, coefficients: Coefficients, z_m: float = 0.0) -> Mount:
    """A :class:`Mount` straight to the ground (``to="ground"``)."""
    return Mount(name, support, coefficients, z_m, to="ground")


@dataclass(frozen=True)
class Pylon:
    """The pylon as a spring-mass: a point mass on a spring-damper to the ground."""

    mass_kg: float
    coefficients: Coefficients


@dataclass(frozen=True)
class Structure:
    """The static structure: supports (:class:`RigidCasing`, :class:`~.casing_beam.BeamCasing`,
    :class:`PointMass`), how the bearings sit on them, mounts to the pylon (or the ground), supports
    to the ground and the pylon. ``mounts`` and ``ground_supports`` are both :class:`Mount` s; each
    goes where its ``to`` says."""

    bodies: tuple
    bearings: tuple
    mounts: tuple = ()
    ground_supports: tuple = ()
    pylon: Pylon | None = None

    def body(self, name: str):
        return next(b for b in self.bodies if b.name == name)


class _Layout:
    """DOF bookkeeping of a two-level system: rotor nodes first, then housings, bodies, pylon.

    ``blocks``: name -> (first DOF, kind, DOF count); ``parts``: per block (first DOF, M, K or None,
    x-plane map, y-plane map, plane mass), the plane maps taking the block's DOFs to its rows of
    the two planes (a rigid body's x-z plane is (x, theta_y), its y-z plane (y, -theta_x))."""

    def __init__(self, rotor_dofs: int):
        self.n = rotor_dofs
        self.labels = []
        self.blocks = {}
        self.parts = []
        self.nodes = {}           # a beam casing's name -> its mesh's node z

    def _add(self, name, kind, labels, M, K, Tx, Ty, Mp):
        first = self.n
        self.n += M.shape[0]
        self.labels += labels
        self.blocks[name] = (first, kind, M.shape[0])
        self.parts.append((first, M, K, Tx, Ty, Mp))
        return first

    def add_point(self, name: str, mass_kg: float, kind: str):
        m = float(mass_kg)
        return self._add(name, kind, [f"x_{name}", f"y_{name}"], np.diag([m, m]), None,
                         np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]]), np.array([[m]]))

    def add_rigid(self, body: RigidCasing):
        m, j = float(body.mass_kg), float(body.transverse_inertia_kg_m2)
        Tx = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
        Ty = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0]])
        return self._add(body.name, "casing", [f"{d}_{body.name}" for d in NODE_DOFS], np.diag([m, m, j, j]), None,
                         Tx, Ty, np.diag([m, j]))

    def add_beam(self, body: BeamCasing, stations):
        nodes, Kp, Mp = body.plane_matrices(stations)
        Tx, Ty = plane_maps(nodes.size)
        self.nodes[body.name] = nodes
        labels = [f"{d}_{body.name}_{i}" for i in range(nodes.size) for d in NODE_DOFS]
        return self._add(body.name, "beam", labels, Tx.T @ Mp @ Tx + Ty.T @ Mp @ Ty,
                         Tx.T @ Kp @ Tx + Ty.T @ Kp @ Ty, Tx, Ty, Mp)


def _point_operator(n: int, layout: _Layout, structure: Structure, name: str | None, z_m: float | None):
    """The 2 x n operator of a support's station (x, y); zeros for the ground."""
    L = np.zeros((2, n))
    if name is None:
        return L
    if name not in layout.blocks:
        raise ValueError(f"no support named {name!r}; the structure has {sorted(layout.blocks)}")
    first, kind, _ = layout.blocks[name]
    if kind == "casing":
        body = structure.body(name)
        arm = float(z_m) - float(body.cg_z_m)
        L[0, first], L[0, first + 3] = 1.0, arm
        L[1, first + 1], L[1, first + 2] = 1.0, -arm
    elif kind == "beam":
        node = structure.body(name).node_of(layout.nodes[name], z_m)
        L[0, first + 4 * node], L[1, first + 4 * node + 1] = 1.0, 1.0
    else:
        L[0, first], L[1, first + 1] = 1.0, 1.0
    return L


def _stations_on(structure: Structure, model: RotorModel, name: str) -> list:
    """The z of every station attached to support ``name``: its bearings', mounts' and ground
    supports' (a beam casing is meshed onto them)."""
    z_station = model.station_z()
    out = [float(z_station[model.bearing(s.bearing).station]) if s.z_m is None else float(s.z_m)
           for s in structure.bearings if s.support == name]
    out += [float(m.z_m) for m in structure.mounts + structure.ground_supports if m.support == name]
    return out


def coupled_system(model: RotorModel, structure: Structure) -> RealSystem:
    """The rotor on its structure, in real coordinates [SI].

    Every rotor bearing must be placed (a :class:`BearingSupport`; ``support=None`` is the ground).
    Connections are named after their bearing (kind "bearing"), its housing (``"<bearing>.housing"``,
    kind "housing"), the mounts ("mount"), ground supports ("ground") and ``"pylon"`` ("pylon");
    a name is unique within its kind.
    """
    K_r, M_r, G_r, Mc_r, Tx_r, Ty_r = free_rotor_matrices(model)
    placed = [s.bearing for s in structure.bearings]
    missing = set(model.bearing_names) - set(placed)
    if missing or len(placed) != len(set(placed)):
        raise ValueError(f"every bearing is placed once: {list(model.bearing_names)}, got {placed}")
    names = [b.name for b in structure.bodies]
    if len(names) != len(set(names)):
        raise ValueError(f"support names repeat: {names}")
    layout = _Layout(K_r.shape[0])
    housing_first = {}
    for s in structure.bearings:
        if s.housing is not None:
            housing_first[s.bearing] = layout.add_point(f"{s.bearing}.housing", s.housing_mass_kg, "housing")
    for body in structure.bodies:
        if isinstance(body, RigidCasing):
            layout.add_rigid(body)
        elif isinstance(body, BeamCasing):
            layout.add_beam(body, _stations_on(structure, model, body.name))
        elif isinstance(body, PointMass):
            layout.add_point(body.name, body.mass_kg, "point")
        else:
            raise TypeError(f"a support is a RigidCasing, a BeamCasing or a PointMass, got {type(body).__name__}")
    if structure.pylon is not None:
        layout.add_point("pylon", structure.pylon.mass_kg, "pylon")
    n = layout.n
    r = K_r.shape[0]
    K, M, C, G = (np.zeros((n, n)) for _ in range(4))
    K[:r, :r], M[:r, :r], G[:r, :r] = K_r, M_r, G_r
    # the two planes: the rotor's (from the complex form) and each body's own
    nc = n // 2
    Tx, Ty = np.zeros((nc, n)), np.zeros((nc, n))
    Mp = np.zeros((nc, nc))
    rc = Tx_r.shape[0]
    Tx[:rc, :r], Ty[:rc, :r], Mp[:rc, :rc] = Tx_r, Ty_r, Mc_r
    row = rc
    for first, Mb, Kb, px, py, mp in layout.parts:
        block, rows = slice(first, first + Mb.shape[0]), slice(row, row + mp.shape[0])
        M[block, block] = Mb
        if Kb is not None:
            K[block, block] = Kb
        Tx[rows, block], Ty[rows, block], Mp[rows, rows] = px, py, mp
        row += mp.shape[0]

    nodes = model.station_nodes()
    z_station = model.station_z()
    coefficients = bearing_coefficients(model, {s.bearing: s.coefficients for s in structure.bearings
                                                if s.coefficients is not None})
    connections = []
    for s in structure.bearings:
        b = model.bearing(s.bearing)
        z = float(z_station[b.station]) if s.z_m is None else float(s.z_m)
        support = _point_operator(n, layout, structure, s.support, z)
        journal = node_point(n, nodes[b.station])
        if s.housing is None:
            connections.append(Connection(s.bearing, "bearing", coefficients[s.bearing], journal - support))
        else:
            housing = np.zeros((2, n))
            first = housing_first[s.bearing]
            housing[0, first], housing[1, first + 1] = 1.0, 1.0
            connections.append(Connection(s.bearing, "bearing", coefficients[s.bearing], journal - housing))
            connections.append(Connection(f"{s.bearing}.housing", "housing", s.housing, housing - support))
    pylon = np.zeros((2, n))
    if structure.pylon is not None:
        first = layout.blocks["pylon"][0]
        pylon[0, first], pylon[1, first + 1] = 1.0, 1.0
    if any(g.to != "ground" for g in structure.ground_supports):
        raise ValueError("ground_supports are Mounts to the ground (GroundSupport, to='ground')")
    for m in structure.mounts + structure.ground_supports:
        far = pylon if m.to == "pylon" else 0.0
        connections.append(Connection(m.name, m.kind, m.coefficients,
                                      _point_operator(n, layout, structure, m.support, m.z_m) - far))
    if structure.pylon is not None:
        connections.append(Connection("pylon", "pylon", structure.pylon.coefficients, pylon))
    seen = [(c.kind, c.name) for c in connections]
    if len(seen) != len(set(seen)):
        raise ValueError(f"connection names repeat within a kind: {seen}")
    for c in connections:
        add_connection(K, C, c)
    labels = tuple(f"{d}_{i}" for i in range(model.node_count) for d in NODE_DOFS) + tuple(layout.labels)
    bodies = {name: slice(first, first + size) for name, (first, _, size) in layout.blocks.items()}
    return RealSystem(K, M, C, G, labels, model.node_count, nodes[model.fan.station], tuple(connections),
                      Tx, Ty, Mp, bodies)


def casing_on_mounts(model: RotorModel, casing: RigidCasing, front: Coefficients, rear: Coefficients,
                     bearings: dict | None = None, pylon: Pylon | None = None) -> Structure:
    """Every rotor bearing on ``casing`` at its own station, and two engine mounts from the casing
    to the pylon at the rotor's mount stations (``model.mounts.front`` and ``.rear``): the
    structure of today's free body, with the casing's mass and the mounts' flexibility added.

    bearings : name -> Coefficients replacing a bearing's own isotropic ones
    """
    given = bearings or {}
    supports = tuple(BearingSupport(b.name, given.get(b.name), casing.name) for b in model.bearings)
    mounts = (Mount("front", casing.name, front, float(model.point_z(model.mounts.front))),
              Mount("rear", casing.name, rear, float(model.point_z(model.mounts.rear))))
    return Structure(bodies=(casing,), bearings=supports, mounts=mounts, pylon=pylon)
