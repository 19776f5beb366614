"""The synchronous unbalance response of a real-coordinate system: elliptical orbits and each
connection's peak force over a revolution."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..response import unbalance_force_N
from ..rotor import RotorModel
from .system import Ellipse, RealSystem, node_orbits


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
