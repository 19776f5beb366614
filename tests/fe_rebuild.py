"""An independent rebuild of a two-part NSA layout in a Timoshenko FE rotor, for the tests.

Written apart from ``sizer.model.fe`` on purpose: real coordinates (x and y planes, each with
its own slope DOF) instead of complex ones, the element matrices typed in from their
textbook form (Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*, 2010,
eqs. 5.62-5.66: the 840/30 denominators), a real harmonic solve for the response to a
rotating unbalance, forward critical speeds found as the poles of that response (a scan and
bisection, not an eigen-solve), and the casing free body written out from the thesis's
lever arms L1..L7 (fig. 25, eqs. 130-135, without the rotor terms).

Input: the layout TOML as parsed (two-part [shaft.a]/[shaft.b] form) and a design dict of
``sizer size --json``. Real shaft densities; Poisson 0.3 unless the file gives one.
"""

from __future__ import annotations

import math

import numpy as np


def _kappa(ri, ro, nu):
    m2 = (ri / ro) ** 2
    r12 = (1 + m2) ** 2
    return 6 * r12 * (1 + nu) / (r12 * (7 + 6 * nu) + m2 * (20 + 12 * nu))


def _element(L, ri, ro, E, nu, rho):
    """(K, M, P) of a uniform Timoshenko element on (w1, w1', w2, w2')."""
    A = math.pi * (ro**2 - ri**2)
    Ia = math.pi / 4 * (ro**4 - ri**4)          # second moment of area
    G = E / (2 * (1 + nu))
    phi = 12 * E * Ia / (_kappa(ri, ro, nu) * G * A * L**2)
    k = E * Ia / (L**3 * (1 + phi))
    K = k * np.array([[12, 6 * L, -12, 6 * L],
                      [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
                      [-12, -6 * L, 12, -6 * L],
                      [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2]])
    a = 312 + 588 * phi + 280 * phi**2
    b = (44 + 77 * phi + 35 * phi**2) * L
    c = 108 + 252 * phi + 140 * phi**2
    d = (26 + 63 * phi + 35 * phi**2) * L
    e = (8 + 14 * phi + 7 * phi**2) * L**2
    f = (6 + 14 * phi + 7 * phi**2) * L**2
    MT = rho * A * L / (840 * (1 + phi) ** 2) * np.array([[a, b, c, -d], [b, e, d, -f], [c, d, a, -b],
                                                          [-d, -f, -b, e]])
    g = (3 - 15 * phi) * L
    h = (4 + 5 * phi + 10 * phi**2) * L**2
    j = (-1 - 5 * phi + 5 * phi**2) * L**2
    MR = rho * Ia / (30 * L * (1 + phi) ** 2) * np.array([[36, g, -36, g], [g, h, -g, j], [-36, -g, 36, -g],
                                                         [g, j, -g, h]])
    return K, MT + MR, 2 * MR


class Rebuild:
    """The layout with ``design`` applied, on ``n_a`` + ``n_b`` elements (real coordinates)."""

    def __init__(self, tree: dict, design: dict, n_a: int = 32, n_b: int = 16):
        sa, sb, fan, rotor = tree["shaft"]["a"], tree["shaft"]["b"], tree["fan"], tree["rotor"]
        self.span = design["bearing_span_m"]
        self.overhang = rotor["overhang_m"]
        self.omega = rotor["operating_speed_rad_s"]
        self.torque = rotor["lp_shaft_torque_Nm"]
        self.k_rear = design["bearing_rear_stiffness_N_per_m"]
        self.k_front = design["bearing_front_stiffness_N_per_m"]
        self.c_rear = design.get("bearing_rear_damping_Ns_per_m", 0.0)
        self.c_front = design.get("bearing_front_damping_Ns_per_m", 0.0)
        self.parts = []
        for part, length, n, mat in (("a", self.span, n_a, sa), ("b", self.overhang, n_b, sb)):
            ro = design[f"shaft_{part}_outer_radius_m"]
            ri = ro - design[f"shaft_{part}_wall_m"]
            self.parts.append((length / n, n, ri, ro, mat["youngs_modulus_Pa"], mat.get("poisson_ratio", 0.3),
                               mat["density_kg_per_m3"]))
        remaining = fan["airfoil_count"] - fan["airfoils_lost"]
        self.m_fan = fan["hub_mass_kg"] + remaining * fan["airfoil_mass_kg"]
        lost = fan["airfoils_lost"] * fan["airfoil_mass_kg"]
        r_cm = fan["diameter_m"] / 2 + (fan["airfoil_cm_fraction"] - 1) * fan["airfoil_length_m"]
        # the intact fan is balanced, so the remaining fan's first moment is minus the lost
        # airfoils': its unbalance m_fan eps is lost * r_cm (the thesis's listing divides by m + lost)
        self.eps = r_cm * lost / self.m_fan
        self.jp, self.jt = fan["polar_inertia_kg_m2"], fan["transverse_inertia_kg_m2"]
        self.mounts = tree["mounts"]
        self.n_nodes = n_a + n_b + 1
        self.front_node, self.fan_node = n_a, n_a + n_b
        n = 2 * self.n_nodes
        K, M, P = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        self.blocks = []
        node = 0
        for (le, ne, ri, ro, E, nu, rho) in self.parts:
            ke, me, pe = _element(le, ri, ro, E, nu, rho)
            for _ in range(ne):
                s = slice(2 * node, 2 * node + 4)
                K[s, s] += ke
                M[s, s] += me
                P[s, s] += pe
                self.blocks.append((node, ke, me, pe, ri, ro))
                node += 1
        i = 2 * self.fan_node
        M[i, i] += self.m_fan
        M[i + 1, i + 1] += self.jt
        P[i + 1, i + 1] += self.jp
        C = np.zeros((n, n))
        for node_, k, c in ((0, self.k_rear, self.c_rear), (self.front_node, self.k_front, self.c_front)):
            K[2 * node_, 2 * node_] += k
            C[2 * node_, 2 * node_] += c
        self.n = n
        # real coordinates [x-plane; y-plane], each (w, w') per node; the gyroscopic terms couple the planes:
        # M x'' + C x' + W P y' + K x = f_x,   M y'' + C y' - W P x' + K y = f_y
        Z = np.zeros((n, n))
        self.M2 = np.block([[M, Z], [Z, M]])
        self.K2 = np.block([[K, Z], [Z, K]])
        self.C2 = np.block([[C, Z], [Z, C]])
        self.G2 = np.block([[Z, P], [-P, Z]])
        self.P = P

    # ----------------------------------------------------------------------------- response
    def response(self, w):
        """(a, b): q = a cos wt + b sin wt for the unbalance force F (cos wt, sin wt) at the fan."""
        D = self.C2 + w * self.G2
        A = self.K2 - w**2 * self.M2
        n2 = 2 * self.n
        big = np.block([[A, w * D], [-w * D, A]])
        rhs = np.zeros(2 * n2)
        F = self.m_fan * self.eps * w**2
        rhs[2 * self.fan_node] = F                          # cos part, x
        rhs[n2 + self.n + 2 * self.fan_node] = F            # sin part, y
        sol = np.linalg.solve(big, rhs)
        return sol[:n2], sol[n2:]

    def outputs(self, w=None):
        w = self.omega if w is None else w
        a, b = self.response(w)
        amp = lambda i: math.hypot(a[i], b[i])                                     # noqa: E731
        out = {"fan_orbit_m": amp(2 * self.fan_node), "fan_tilt_rad": amp(2 * self.fan_node + 1)}
        forces = {}
        for name, node, k, c in (("rear", 0, self.k_rear, self.c_rear),
                                 ("front", self.front_node, self.k_front, self.c_front)):
            i = 2 * node
            out[f"bearing_{name}_deflection_m"] = amp(i)
            fc, fs = k * a[i] + c * w * b[i], k * b[i] - c * w * a[i]      # x-force on the casing: cos, sin parts
            out[f"bearing_{name}_N"] = math.hypot(fc, fs)
            forces[name] = (fc, fs)
        # casing free body (fig. 25): the thrust point T is L2 aft of the front bearing, the front mount
        # L2 - L3 and the centre of gravity L2 + L4 aft of it, the rear mount L6 - L5 aft of the rear bearing
        m = self.mounts
        z_t = self.span - m["L2_m"]
        z_fm, z_cg, z_rm = z_t + m["L3_m"], z_t - m["L4_m"], -(m["L6_m"] - m["L5_m"])
        base = z_fm - z_rm
        z_b = {"rear": 0.0, "front": self.span}
        front_c = -sum(forces[n][0] * (z_b[n] - z_rm) for n in forces) / base
        front_s = -sum(forces[n][1] * (z_b[n] - z_rm) for n in forces) / base
        rear_c = sum(forces[n][0] * (z_b[n] - z_fm) for n in forces) / base
        rear_s = sum(forces[n][1] * (z_b[n] - z_fm) for n in forces) / base
        W = m["engine_mass_kg"] * m["gravity_m_per_s2"]
        tt = math.tan(m["thrust_angle_rad"])
        s_front = (W * (z_cg - z_rm) - m["net_thrust_N"] * ((z_t - z_rm) * tt + m["L7_m"])) / base
        s_rear = (W * (z_fm - z_cg) + m["net_thrust_N"] * (m["L7_m"] - (z_fm - z_t) * tt)) / base
        out["mount_front_N"] = abs(s_front) + math.hypot(front_c, front_s)
        out["mount_rear_N"] = abs(s_rear) + math.hypot(rear_c, rear_s)
        # bending moment at every element end from the x-plane end forces (circular whirl: the x-plane
        # amplitude is the bending-moment amplitude); von Mises with the torque at the outer fibre
        n = self.n
        stress = {"a": 0.0, "b": 0.0}
        moment = {"a": 0.0, "b": 0.0}
        for e, (node, ke, me, pe, ri, ro) in enumerate(self.blocks):
            part = "a" if e < self.parts[0][1] else "b"
            s = slice(2 * node, 2 * node + 4)
            sy = slice(n + 2 * node, n + 2 * node + 4)
            # f_x = K u + M u'' + W P v'  with u = a cos + b sin, v' = W (-b_y... ) written per harmonic
            f_cos = ke @ a[s] - w**2 * (me @ a[s]) + w * (pe @ (w * b[sy]))
            f_sin = ke @ b[s] - w**2 * (me @ b[s]) + w * (pe @ (-w * a[sy]))
            inertia = math.pi / 4 * (ro**4 - ri**4)
            for j in (1, 3):
                mm = math.hypot(f_cos[j], f_sin[j])
                moment[part] = max(moment[part], mm)
                sig = mm * ro / inertia
                tau = self.torque * ro / (2 * inertia)
                stress[part] = max(stress[part], math.sqrt(sig**2 + 3 * tau**2))
        out["shaft_a_max_moment_Nm"], out["shaft_b_max_moment_Nm"] = moment["a"], moment["b"]
        out["shaft_a_von_mises_Pa"], out["shaft_b_von_mises_Pa"] = stress["a"], stress["b"]
        out["shaft_mass_kg"] = sum(rho * math.pi * (ro**2 - ri**2) * le * ne for (le, ne, ri, ro, E, nu, rho)
                                   in self.parts)
        return out

    # ----------------------------------------------------------------------------- criticals
    def forward_criticals(self, top, points=400):
        """Forward synchronous critical speeds below ``top``: the poles of the undamped unbalance
        response, found by a scan of the in-phase displacement at the fan and at both bearings
        and bisection on its sign (three places, so a zero of one next to a pole hides nothing)."""
        saved = self.C2
        self.C2 = np.zeros_like(self.C2)
        dofs = [2 * self.fan_node, 0, 2 * self.front_node]
        ws = np.linspace(top / points, top, points)
        vals = np.array([self.response(w)[0][dofs] for w in ws])
        found = []
        for k, dof in enumerate(dofs):
            def a_at(w, dof=dof):
                try:
                    return self.response(w)[0][dof]
                except np.linalg.LinAlgError:     # the bisection landed on the pole itself
                    return np.inf

            for i in range(points - 1):
                if np.sign(vals[i, k]) == np.sign(vals[i + 1, k]):
                    continue
                lo, hi, f_lo = ws[i], ws[i + 1], vals[i, k]
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    fm = a_at(mid)
                    if np.sign(fm) == np.sign(f_lo):
                        lo, f_lo = mid, fm
                    else:
                        hi = mid
                w = 0.5 * (lo + hi)
                # a pole, not a zero crossing: the response there dwarfs the response at the scan points
                if abs(a_at(w)) > 1e3 * max(abs(vals[i, k]), abs(vals[i + 1, k])):
                    if not any(abs(w - f) <= 1e-6 * f for f in found):
                        found.append(w)
        self.C2 = saved
        return sorted(found)

    # ----------------------------------------------------------------------------- damped modes
    def damped_forward_mode(self, speed_guess, iterations=60):
        """The damped forward synchronous mode near ``speed_guess``: the spin at which a forward
        whirl frequency of the damped rotor equals the spin (fixed point), and its damping ratio.

        Real-coordinate state space x' = A x at spin W; an eigenvalue lambda = sigma + i w_d
        (w_d > 0) whirls forward when its fan displacement has y = -i x (x -> y, the spin's
        sense: the unbalance force is F (cos Wt, sin Wt)). zeta = -sigma / |lambda|."""
        n2 = 2 * self.n
        Minv = np.linalg.inv(self.M2)
        fx, fy = 2 * self.fan_node, self.n + 2 * self.fan_node
        spin = float(speed_guess)
        for _ in range(iterations):
            A = np.block([[np.zeros((n2, n2)), np.eye(n2)],
                          [-Minv @ self.K2, -Minv @ (self.C2 + spin * self.G2)]])
            lam, vec = np.linalg.eig(A)
            best = None
            for j in np.where(lam.imag > 0)[0]:
                vx, vy = vec[fx, j], vec[fy, j]
                if abs(vx) < 1e-12 * np.max(np.abs(vec[:n2, j])) or (vy / vx).imag >= 0:
                    continue                        # not whirling forward at the fan
                if best is None or abs(lam[j].imag - spin) < abs(lam[best].imag - spin):
                    best = j
            new = float(lam[best].imag)
            zeta = float(-lam[best].real / abs(lam[best]))
            if abs(new - spin) <= 1e-10 * spin:
                break
            spin = new
        return spin, zeta
