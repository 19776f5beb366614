"""Finite-element matrices of a rotor in complex coordinates: shaft elements, rigid disks.

An isotropic rotor on isotropic bearings is written in the complex coordinates of
the thesis (eq. 80): at each node the displacement r = x + i y and the slope
phi = dr/dz (= phi_y - i phi_x). The four real degrees of freedom per node
(x, y, theta_x, theta_y) of Nelson (1980) then collapse to two complex ones, and the
equation of motion of the whole rotor reads

    M q'' + (C - i Omega P) q' + K q = F(t)

with real symmetric K (shaft bending and shear, bearing springs), M (translational and
transverse rotary inertia), P (polar inertia: the gyroscopic matrix, Nelson's G = 2 M_R
pattern) and C (bearing dampers). Forward synchronous whirl q = q0 e^{i Omega t} sees
K - Omega^2 (M - P) + i Omega C; backward synchronous whirl (q ~ e^{-i Omega t}) sees
K - Omega^2 (M + P). See docs/fe_model.md.

Element formulations (per element, DOFs (r1, phi1, r2, phi2), length L):

* ``timoshenko``: shear deformation, rotary inertia and gyroscopics. The uniform-element
  matrices of Nelson, "A finite rotating shaft element using Timoshenko beam theory",
  J. Mech. Design 102 (1980) 793-803, as printed in Friswell, Penny, Garvey & Lees,
  *Dynamics of Rotating Machines* (CUP 2010), section 5.4.3, with the shear parameter
  Phi = 12 E I / (kappa G A L^2) and Cowper's (1966) shear coefficient of a hollow
  circular section.
* ``rayleigh``: Phi = 0 with rotary inertia and gyroscopics.
* ``euler-bernoulli``: Phi = 0, consistent translational mass only (no rotary inertia and
  no gyroscopics of the shaft; disks keep theirs).

Every function here runs on floats and on CasADi symbols (see :mod:`sizer.model._math`).

:class:`Element` is the common face of the rotor's parts, as ROSS's ``ShaftElement``,
``DiskElement`` and ``BearingElement``: each gives its M, C, K and G (G = P above, the
gyroscopic matrix) on its own degrees of freedom, and :func:`sizer.model.fe.rotor.assemble`
adds them up. The segments, disks and bearings of :mod:`sizer.model.fe.rotor` implement it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from .._math import PI, is_symbolic

THEORIES = ("timoshenko", "rayleigh", "euler-bernoulli")


def matrix(rows):
    """A matrix from nested lists of floats, numpy arrays or CasADi expressions.

    Entries that are numpy arrays of one shape (a batch of samples, see
    :mod:`sizer.uncertainty`) give a stack of matrices, shape (*batch, rows, columns);
    floats broadcast against them.
    """
    flat = [v for row in rows for v in row]
    if is_symbolic(*flat):
        return ca.vertcat(*[ca.horzcat(*row) for row in rows])
    if any(np.ndim(v) for v in flat):
        entries = np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in flat])
        stacked = np.stack(entries, axis=-1)
        return stacked.reshape(stacked.shape[:-1] + (len(rows), len(rows[0])))
    return np.array(rows, dtype=float)


def section_properties(inner_radius_m, outer_radius_m):
    """Area [m^2] and second moment of area [m^4] of a hollow circular section."""
    area = PI * (outer_radius_m**2 - inner_radius_m**2)
    inertia = PI / 4.0 * (outer_radius_m**4 - inner_radius_m**4)
    return area, inertia


def cowper_shear_coefficient(inner_radius_m, outer_radius_m, poisson_ratio):
    """Shear coefficient kappa of a hollow circular section (Cowper 1966).

    kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2),
    m = inner / outer radius. kappa -> 6(1+nu)/(7+6nu) for a solid shaft.
    """
    m2 = (inner_radius_m / outer_radius_m) ** 2
    r12 = (1.0 + m2) ** 2
    nu = poisson_ratio
    return 6.0 * r12 * (1.0 + nu) / (r12 * (7.0 + 6.0 * nu) + m2 * (20.0 + 12.0 * nu))


def shear_parameter(length_m, inner_radius_m, outer_radius_m, youngs_modulus_Pa, poisson_ratio):
    """Phi = 12 E I / (kappa G A L^2) of a Timoshenko element [-] (Friswell et al. eq. 5.60)."""
    area, inertia = section_properties(inner_radius_m, outer_radius_m)
    shear_modulus = youngs_modulus_Pa / (2.0 * (1.0 + poisson_ratio))
    kappa = cowper_shear_coefficient(inner_radius_m, outer_radius_m, poisson_ratio)
    return 12.0 * youngs_modulus_Pa * inertia / (kappa * shear_modulus * area * length_m**2)


def shaft_element(length_m, inner_radius_m, outer_radius_m, youngs_modulus_Pa, poisson_ratio,
                  density_kg_per_m3, theory="timoshenko"):
    """Stiffness, mass and polar-inertia matrices of one uniform shaft element.

    Parameters
    ----------
    length_m : element length L [m]
    inner_radius_m, outer_radius_m : bore and outer radius [m]
    youngs_modulus_Pa : E [Pa]
    poisson_ratio : nu [-] (shear modulus G = E / (2 (1 + nu)))
    density_kg_per_m3 : rho [kg/m^3]
    theory : "timoshenko" | "rayleigh" | "euler-bernoulli"

    Returns
    -------
    (K [N/m, N, N m], M [kg, kg m, kg m^2], P [kg m^2-type]) as 4x4 matrices on the DOFs
    (r1, phi1, r2, phi2). P is the polar-inertia (gyroscopic) matrix, 2 x the rotary mass
    (Nelson 1980, eq. for G^e; Friswell et al. eq. 5.66).
    """
    if theory not in THEORIES:
        raise ValueError(f"theory must be one of {THEORIES}, got {theory!r}")
    L = length_m
    area, inertia = section_properties(inner_radius_m, outer_radius_m)
    ei = youngs_modulus_Pa * inertia
    phi = (shear_parameter(L, inner_radius_m, outer_radius_m, youngs_modulus_Pa, poisson_ratio)
           if theory == "timoshenko" else 0.0)
    kf = ei / (L**3 * (1.0 + phi))
    K = matrix([
        [12.0 * kf, 6.0 * L * kf, -12.0 * kf, 6.0 * L * kf],
        [6.0 * L * kf, (4.0 + phi) * L**2 * kf, -6.0 * L * kf, (2.0 - phi) * L**2 * kf],
        [-12.0 * kf, -6.0 * L * kf, 12.0 * kf, -6.0 * L * kf],
        [6.0 * L * kf, (2.0 - phi) * L**2 * kf, -6.0 * L * kf, (4.0 + phi) * L**2 * kf],
    ])
    # translational (consistent) mass, Friswell et al. eq. 5.63 (denominator 1260 form)
    mt = density_kg_per_m3 * area * L / (1260.0 * (1.0 + phi) ** 2)
    m1 = (468.0 + 882.0 * phi + 420.0 * phi**2) * mt
    m2 = (66.0 + 115.5 * phi + 52.5 * phi**2) * L * mt
    m3 = (162.0 + 378.0 * phi + 210.0 * phi**2) * mt
    m4 = (39.0 + 94.5 * phi + 52.5 * phi**2) * L * mt
    m5 = (12.0 + 21.0 * phi + 10.5 * phi**2) * L**2 * mt
    m7 = (9.0 + 21.0 * phi + 10.5 * phi**2) * L**2 * mt
    M = matrix([
        [m1, m2, m3, -m4],
        [m2, m5, m4, -m7],
        [m3, m4, m1, -m2],
        [-m4, -m7, -m2, m5],
    ])
    if theory == "euler-bernoulli":
        zero = matrix([[0.0] * 4] * 4)
        return K, M, zero
    # transverse rotary inertia, Friswell et al. eq. 5.64 (denominator 210 form)
    mr = density_kg_per_m3 * inertia / (210.0 * L * (1.0 + phi) ** 2)
    r11 = 252.0 * mr
    r12 = (21.0 - 105.0 * phi) * L * mr
    r14 = (28.0 + 35.0 * phi + 70.0 * phi**2) * L**2 * mr
    r15 = (7.0 + 35.0 * phi - 35.0 * phi**2) * L**2 * mr
    rotary = [
        [r11, r12, -r11, r12],
        [r12, r14, -r12, -r15],
        [-r11, -r12, r11, -r12],
        [r12, -r15, -r12, r14],
    ]
    M = M + matrix(rotary)
    P = matrix([[2.0 * v for v in row] for row in rotary])
    return K, M, P


def disk_element(mass_kg, polar_inertia_kg_m2, transverse_inertia_kg_m2):
    """Rigid disk on one node: (M, P) as 2x2 matrices on (r, phi)."""
    M = matrix([[mass_kg, 0.0], [0.0, transverse_inertia_kg_m2]])
    P = matrix([[0.0, 0.0], [0.0, polar_inertia_kg_m2]])
    return M, P


@dataclass(frozen=True)
class ElementMatrices:
    """One element's matrices on its degrees of freedom (None: the element adds nothing there).

    M mass, C damping, K stiffness, G gyroscopic (the polar-inertia matrix P of
    ``M q'' + (C - i Omega G) q' + K q = F``). 1-DOF elements (a bearing on r) give scalars.
    """

    M: Any = None
    C: Any = None
    K: Any = None
    G: Any = None


class Element:
    """A part of the rotor that contributes M, C, K, G.

    ``DOFS`` consecutive complex degrees of freedom from the first DOF of the element's first
    node: 4 for a shaft element (r1, phi1, r2, phi2), 2 for a disk (r, phi), 1 for a bearing (r).
    """

    DOFS: ClassVar[int] = 0

    def matrices(self, theory: str = "timoshenko") -> ElementMatrices:
        raise NotImplementedError
