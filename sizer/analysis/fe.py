"""Analysis of one layout on the finite-element rotor: ``sizer analyze --model fe``.

>>> from sizer import load_architecture
>>> from sizer.analysis import analyze_fe
>>> r = analyze_fe(load_architecture("architectures/nsa_1hpt.toml"))
>>> r.critical_speed_rad_s, r.bearings["front"].force_N, r.stress["shaft_a"].max_von_mises_Pa

The response is the damped synchronous unbalance response at the FBO speed (the
rotor after the fuse has broken; undamped when every damper is 0). There is no
shaft-bending force (eq. 125): the shaft's distributed mass is in the model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.fe import band as fe_band
from ..model.fe import modes as fe_modes
from ..model.fe import response as fe_response
from ..model.fe.rotor import RotorModel, assemble
from ..units import rpm

#: Critical speeds are searched up to this multiple of the FBO speed unless told otherwise.
DEFAULT_CEILING_FRACTION = 2.0


@dataclass(frozen=True)
class BearingResult:
    """One bearing at the FBO speed [SI].

    deflection_m, force_N : amplitudes |x| and |k + i omega c| |x|
    spring_force_N : k Re(x), signed (positive in the direction of the unbalance at t = 0)
    """

    name: str
    z_m: float
    stiffness_N_per_m: float
    damping_Ns_per_m: float
    deflection_m: float
    force_N: float
    spring_force_N: float
    deflection_signed_m: float


@dataclass(frozen=True)
class MountResult:
    """One engine mount: static (weight, thrust) and rotating (bearing forces) parts [N].

    peak_N = |static| + |rotating|: the largest load over one revolution.
    rotating_signed_N : the rotating part at t = 0 (unbalance along +x), as the thesis adds it
    """

    name: str
    z_m: float
    static_N: float
    rotating_N: float
    rotating_signed_N: float
    peak_N: float


@dataclass(frozen=True)
class SegmentStress:
    """Largest bending moment, shear and von Mises stress (bending + LP torque) of a segment."""

    name: str
    max_bending_moment_Nm: float
    max_shear_N: float
    max_von_mises_Pa: float
    at_m: float
    torque_Nm: float


@dataclass(frozen=True)
class CriticalSpeedResult:
    speed_rad_s: float
    whirl: str
    index: int
    fraction_of_operating: float
    mode: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        return {"speed_rad_s": self.speed_rad_s, "speed_rpm": rpm(self.speed_rad_s), "whirl": self.whirl,
                "index": self.index, "fraction_of_operating": self.fraction_of_operating}


@dataclass(frozen=True)
class DampedCritical:
    """A synchronous critical speed with the bearing dampers: where the damped whirl frequency of
    the mode continued from this undamped critical equals the spin, its damping ratio and log
    decrement (:func:`~sizer.model.fe.modes.damped_synchronous_critical`).

    status : "tracked", "overdamped" or "lost" (no continuous path from the undamped mode, or an
        eigenvalue another critical's path also reached); speed and damping are None unless tracked
    mac : complex MAC of the damped shape with the undamped mode
    """

    whirl: str
    index: int
    undamped_speed_rad_s: float
    speed_rad_s: float | None
    damping_ratio: float | None
    mac: float | None = 1.0
    status: str = "tracked"
    note: str = ""

    @property
    def log_decrement(self) -> float | None:
        z = self.damping_ratio
        return None if z is None else float(2 * np.pi * z / np.sqrt(max(1e-12, 1 - z * z)))

    def to_dict(self) -> dict:
        return {"whirl": self.whirl, "index": self.index, "undamped_speed_rad_s": self.undamped_speed_rad_s,
                "speed_rad_s": self.speed_rad_s, "damping_ratio": self.damping_ratio,
                "log_decrement": self.log_decrement, "mac_with_undamped": self.mac, "status": self.status,
                "note": self.note}


@dataclass(frozen=True)
class CrossedCritical:
    """A forward critical that API 617 4.8.2.10 judges here: inside the windmill band (where the
    rotor runs for hours) or crossed in the run-down between redline and the windmill speed.

    amplification_factor : half-power AF of the damped fan-orbit response around the critical
        (None: undamped, or no half-power points: heavily damped)
    peak_speed_rad_s : N_c, the speed of that response's peak (the undamped critical when undamped)
    required_margin, actual_margin : API's separation margin for that AF, and N_c's distance from
        the windmill band (fractions of the band edge on its side; negative inside the band)
    where : "crossed", "in band" or "crossed, in band"
    """

    index: int
    speed_rad_s: float
    damping_ratio: float | None
    amplification_factor: float | None
    peak_speed_rad_s: float
    side: str
    required_margin: float
    actual_margin: float | None
    where: str = "crossed"

    @property
    def meets_api684(self) -> bool | None:
        return None if self.actual_margin is None else self.actual_margin >= self.required_margin

    def to_dict(self) -> dict:
        return {**{k: getattr(self, k) for k in ("index", "speed_rad_s", "damping_ratio", "amplification_factor",
                                                  "peak_speed_rad_s", "side", "required_margin", "actual_margin",
                                                  "where")}, "meets_api684": self.meets_api684}


@dataclass(frozen=True)
class WindmillLoads:
    """The damped response over the windmill band: each maximum and the speed it occurs at, found
    by :func:`~sizer.model.fe.band.band_maxima` (a grid, the forward criticals inside the band, and
    each interior local maximum refined).

    maxima : name -> (value SI, speed rad/s); the value is +inf when an undamped forward critical
        lies in the band (``unbounded_at_rad_s``)
    """

    band_rad_s: tuple
    speeds_rad_s: np.ndarray = field(repr=False)
    maxima: dict = field(default_factory=dict)      # name -> (value SI, speed rad/s)
    refined: int = 0
    unbounded_at_rad_s: float | None = None

    def to_dict(self) -> dict:
        return {"band_rad_s": list(self.band_rad_s), "points": int(self.speeds_rad_s.size),
                "refined_maxima": self.refined, "unbounded_at_rad_s": self.unbounded_at_rad_s,
                **{k: {"value": v if np.isfinite(v) else None, "speed_rad_s": w}
                   for k, v_w in self.maxima.items() for v, w in [v_w]}}


@dataclass(frozen=True)
class StationProfile:
    """Internal loads along the shaft at every element end (z repeats at shared nodes)."""

    z_m: np.ndarray
    bending_moment_Nm: np.ndarray
    shear_N: np.ndarray
    von_mises_Pa: np.ndarray
    segment: list


@dataclass(frozen=True)
class FEAnalysisResult:
    """Every output of the FE model for one layout at its FBO speed (SI)."""

    architecture: str
    rotor: RotorModel = field(repr=False)
    operating_speed_rad_s: float
    ceiling_rad_s: float
    critical_speeds: list
    fan_mass_kg: float
    fan_polar_inertia_kg_m2: float
    fan_transverse_inertia_kg_m2: float
    eccentricity_m: float
    shaft_mass_kg: float
    unbalance_force_N: float
    displacement_m: float
    tilt_rad: float
    orbit_m: float
    tilt_amplitude_rad: float
    bearings: dict
    mounts: dict
    stress: dict
    profile: StationProfile = field(repr=False)
    node_z_m: np.ndarray = field(repr=False)
    response_vector: np.ndarray = field(repr=False)
    damped_criticals: list = field(default_factory=list)
    crossed_criticals: list = field(default_factory=list)
    windmill: WindmillLoads | None = None
    intact_critical_speeds: list = field(default_factory=list)

    model = "fe"

    @property
    def forward_critical_speeds_rad_s(self) -> list:
        return [c.speed_rad_s for c in self.critical_speeds if c.whirl == "forward"]

    @property
    def backward_critical_speeds_rad_s(self) -> list:
        return [c.speed_rad_s for c in self.critical_speeds if c.whirl == "backward"]

    @property
    def critical_speed_rad_s(self) -> float | None:
        """The first forward synchronous critical speed."""
        fwd = self.forward_critical_speeds_rad_s
        return fwd[0] if fwd else None

    @property
    def critical_speed_fraction(self) -> float | None:
        c = self.critical_speed_rad_s
        return None if c is None else c / self.operating_speed_rad_s

    @property
    def mesh(self) -> dict:
        return {"element": self.rotor.theory, "elements": {s.name: s.elements for s in self.rotor.segments},
                "nodes": self.rotor.node_count, "dofs_complex": self.rotor.dof_count}

    @property
    def peak_mount_load_N(self) -> float:
        return max(m.peak_N for m in self.mounts.values())

    def to_dict(self) -> dict:
        """The ``sizer analyze --json`` object for the FE model (SI)."""
        return {
            "architecture": self.architecture,
            "model": "fe",
            "mesh": self.mesh,
            "operating_speed_rad_s": self.operating_speed_rad_s,
            "operating_speed_rpm": rpm(self.operating_speed_rad_s),
            "ceiling_rad_s": self.ceiling_rad_s,
            "critical_speed_rad_s": self.critical_speed_rad_s,
            "critical_speed_fraction_of_operating": self.critical_speed_fraction,
            "critical_speeds": [c.to_dict() for c in self.critical_speeds],
            "fan_mass_kg": self.fan_mass_kg,
            "fan_polar_inertia_kg_m2": self.fan_polar_inertia_kg_m2,
            "fan_transverse_inertia_kg_m2": self.fan_transverse_inertia_kg_m2,
            "eccentricity_m": self.eccentricity_m,
            "unbalance_force_N": self.unbalance_force_N,
            "shaft_mass_kg": self.shaft_mass_kg,
            "response": {"displacement_m": self.displacement_m, "tilt_rad": self.tilt_rad, "orbit_m": self.orbit_m,
                         "tilt_amplitude_rad": self.tilt_amplitude_rad},
            "bearings": {n: {"z_m": b.z_m, "stiffness_N_per_m": b.stiffness_N_per_m,
                             "damping_Ns_per_m": b.damping_Ns_per_m, "deflection_m": b.deflection_m,
                             "force_N": b.force_N, "spring_force_N": b.spring_force_N,
                             "deflection_signed_m": b.deflection_signed_m} for n, b in self.bearings.items()},
            "mounts": {n: {"z_m": m.z_m, "static_N": m.static_N, "rotating_N": m.rotating_N,
                           "rotating_signed_N": m.rotating_signed_N, "peak_N": m.peak_N}
                       for n, m in self.mounts.items()},
            "stress": {n: {"max_bending_moment_Nm": s.max_bending_moment_Nm, "max_shear_N": s.max_shear_N,
                           "max_von_mises_Pa": s.max_von_mises_Pa, "at_m": s.at_m, "torque_Nm": s.torque_Nm}
                       for n, s in self.stress.items()},
            "damped_critical_speeds": [d.to_dict() for d in self.damped_criticals],
            "crossed_critical_speeds": [c.to_dict() for c in self.crossed_criticals],
            "windmill": self.windmill.to_dict() if self.windmill is not None else None,
            "intact_critical_speeds": [c.to_dict() for c in self.intact_critical_speeds],
        }

    def to_series(self):
        import pandas as pd

        flat: dict[str, Any] = {}

        def walk(node, prefix):
            for key, value in node.items():
                if isinstance(value, dict):
                    walk(value, f"{prefix}{key}.")
                elif not isinstance(value, list):
                    flat[f"{prefix}{key}"] = value

        walk(self.to_dict(), "")
        return pd.Series(flat, name=f"{self.architecture} (fe)")

    # ----------------------------------------------------------------- curves
    def campbell(self, max_speed_rad_s: float | None = None, points: int = 121):
        """Damped whirl frequencies of every mode up to the ceiling, spin 0 .. ``max_speed_rad_s``."""
        return campbell_diagram(self.rotor, self.architecture, max_speed_rad_s or self.ceiling_rad_s,
                                self.ceiling_rad_s, points, self.critical_speeds, self._band(), self.damped_criticals)

    def unbalance_response(self, max_speed_rad_s: float | None = None, points: int = 600):
        """Damped synchronous response (fan orbit and tilt, every bearing force) against speed."""
        top = max_speed_rad_s or 1.2 * self.operating_speed_rad_s
        return response_curve(self.rotor, self.architecture, np.linspace(top / points, top, points),
                              self.critical_speeds, self._band())

    def _band(self):
        """The windmill band this analysis evaluated (drawn on its Campbell and response plots)."""
        return tuple(self.windmill.band_rad_s) if self.windmill is not None else None


@dataclass(frozen=True)
class FECampbellDiagram:
    """Whirl frequency (signed: > 0 forward) and damping ratio of each mode against spin speed.

    ``forward`` and ``backward`` are arrays (speeds, modes) of |frequency| in ascending
    order per speed, NaN where fewer modes lie below the ceiling; ``*_damping`` alike.
    """

    architecture: str
    speeds_rad_s: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    forward_damping: np.ndarray
    backward_damping: np.ndarray
    operating_speed_rad_s: float
    ceiling_rad_s: float
    critical_speeds: list
    windmill_band_rad_s: tuple | None = None
    damped_critical_speeds: list = field(default_factory=list)

    @property
    def damped(self) -> bool:
        """Whether any critical moved with the dampers (else the damped and undamped markers coincide)."""
        return any(d.speed_rad_s != d.undamped_speed_rad_s for d in self.damped_critical_speeds)

    @property
    def critical_speeds_rad_s(self) -> list:
        return [c.speed_rad_s for c in self.critical_speeds if c.whirl == "forward"]

    @property
    def backward_critical_speeds_rad_s(self) -> list:
        return [c.speed_rad_s for c in self.critical_speeds if c.whirl == "backward"]

    def frame(self):
        import pandas as pd

        data = {"spin_speed_rad_s": self.speeds_rad_s, "spin_speed_rpm": rpm(self.speeds_rad_s)}
        for j in range(self.forward.shape[1]):
            data[f"forward_{j + 1}_rad_s"] = self.forward[:, j]
            data[f"forward_{j + 1}_damping_ratio"] = self.forward_damping[:, j]
        for j in range(self.backward.shape[1]):
            data[f"backward_{j + 1}_rad_s"] = self.backward[:, j]
            data[f"backward_{j + 1}_damping_ratio"] = self.backward_damping[:, j]
        return pd.DataFrame(data)


@dataclass(frozen=True)
class FEResponseCurve:
    """Damped synchronous response against spin speed: amplitudes [m, rad, N]."""

    architecture: str
    speeds_rad_s: np.ndarray
    orbit_m: np.ndarray
    tilt_rad: np.ndarray
    bearing_force_N: dict
    bearing_deflection_m: dict
    mount_peak_N: dict
    operating_speed_rad_s: float
    critical_speeds_rad_s: list
    windmill_band_rad_s: tuple | None = None

    def frame(self):
        import pandas as pd

        data = {"spin_speed_rad_s": self.speeds_rad_s, "spin_speed_rpm": rpm(self.speeds_rad_s),
                "fan_orbit_m": self.orbit_m, "fan_tilt_rad": self.tilt_rad}
        for name, f in self.bearing_force_N.items():
            data[f"bearing_{name}_force_N"] = f
        for name, d in self.bearing_deflection_m.items():
            data[f"bearing_{name}_deflection_m"] = d
        for name, f in self.mount_peak_N.items():
            data[f"mount_{name}_peak_N"] = f
        return pd.DataFrame(data)


# ------------------------------------------------------------------------------ computations
def steady_outputs(rotor: RotorModel, mats, omega, q):
    """Bearings, mounts and stress profile of a response vector q (numpy)."""
    z_st = rotor.station_z()
    b_out = fe_response.bearing_outputs(rotor, mats, omega, q.real, q.imag)
    bearings = {}
    for b in rotor.bearings:
        o = b_out[b.name]
        bearings[b.name] = BearingResult(
            b.name, float(z_st[b.station]), float(b.stiffness_N_per_m), float(b.damping_Ns_per_m),
            float(np.sqrt(o["deflection_sq"])), float(np.sqrt(o["force_sq"])), float(o["spring_force_re"]),
            float(o["deflection_re"]))
    m_out = fe_response.mount_outputs(rotor, b_out)
    mounts = {}
    for name, point in (("front", rotor.mounts.front), ("rear", rotor.mounts.rear)):
        o = m_out[name]
        rot = float(np.sqrt(o["rotating_sq"]))
        mounts[name] = MountResult(name, float(rotor.point_z(point)), float(o["static"]), rot,
                                   float(o["rotating_re"]), abs(float(o["static"])) + rot)
    rows = fe_response.stress_outputs(rotor, mats, omega, q.real, q.imag)
    node_z = rotor.node_z()
    z = np.array([node_z[e + end] for (_, e, end, _, _, _) in rows])
    moment = np.sqrt(np.array([r[3] for r in rows], dtype=float))
    shear = np.sqrt(np.array([r[4] for r in rows], dtype=float))
    vm = np.sqrt(np.array([r[5] for r in rows], dtype=float))
    seg_idx = [r[0] for r in rows]
    stress = {}
    for i, s in enumerate(rotor.segments):
        sel = [k for k, si in enumerate(seg_idx) if si == i]
        k_vm = max(sel, key=lambda k: vm[k])
        stress[s.name] = SegmentStress(s.name, float(max(moment[k] for k in sel)), float(max(shear[k] for k in sel)),
                                       float(vm[k_vm]), float(z[k_vm]),
                                       float(rotor.lp_shaft_torque_Nm) if s.carries_torque else 0.0)
    profile = StationProfile(z, moment, shear, vm, [rotor.segments[i].name for i in seg_idx])
    return bearings, mounts, stress, profile


def analyze_fe(architecture, rotor: RotorModel | None = None, ceiling_rad_s: float | None = None,
               speed_rad_s: float | None = None, windmill_band_rad_s=None, windmill_speed_rad_s=None,
               extras: bool = True) -> FEAnalysisResult:
    """Analyse a layout (or ``rotor``, e.g. a sized one) on the FE model at its FBO speed.

    Parameters
    ----------
    architecture : validated layout (its name and, unless ``rotor`` is given, its rotor)
    rotor : the FE rotor to analyse [SI]; default ``architecture.rotor``
    ceiling_rad_s : highest critical speed searched (default 2 x the FBO speed) [rad/s]
    speed_rad_s : response speed (default the FBO speed) [rad/s]
    windmill_band_rad_s : (lo, hi) for the windmilling loads [rad/s]; default the layout's
        ``rotor.windmill_band_rad_s``
    windmill_speed_rad_s : where the run-down ends; the forward criticals between it and redline
        are the crossed ones [rad/s]; default the layout's ``rotor.windmill_speed_rad_s`` (else 0)
    extras : the damped criticals, crossings, windmill loads and intact criticals (the sizing's
        inner checks switch them off for speed)
    """
    rotor = rotor or architecture.rotor
    name = architecture.name if hasattr(architecture, "name") else str(architecture)
    omega = float(speed_rad_s if speed_rad_s is not None else rotor.operating_speed_rad_s)
    ceiling = float(ceiling_rad_s if ceiling_rad_s is not None
                    else DEFAULT_CEILING_FRACTION * float(rotor.operating_speed_rad_s))
    mats = assemble(rotor)
    crit = fe_modes.critical_speeds(mats.K, mats.M, mats.P, mats.fan_dof, ceiling)
    criticals = [CriticalSpeedResult(c.speed_rad_s, c.whirl, c.index, c.speed_rad_s / omega, c.mode) for c in crit]
    q = fe_response.solve_response(rotor, mats, omega)
    bearings, mounts, stress, profile = steady_outputs(rotor, mats, omega, q)
    fan = rotor.fan
    f = mats.fan_dof
    damped, crossed, windmill, intact = [], [], None, []
    if extras:
        band = windmill_band_rad_s if windmill_band_rad_s is not None else getattr(architecture,
                                                                                  "windmill_band_rad_s", None)
        w_end = windmill_speed_rad_s if windmill_speed_rad_s is not None else (
            getattr(architecture, "windmill_speed_rad_s", None) or 0.0)
        damped = damped_criticals(mats, criticals)
        crossed = crossed_criticals(rotor, mats, criticals, damped, omega, w_end, band)
        if band is not None:
            windmill = windmill_loads(rotor, mats, band, [c.speed_rad_s for c in criticals if c.whirl == "forward"]
                                      + [d.speed_rad_s for d in damped if d.whirl == "forward"])
        stiff = {b.name: b.intact_stiffness_N_per_m for b in rotor.bearings if b.intact_stiffness_N_per_m is not None}
        if stiff:
            mi = assemble(rotor, bearing_stiffness=stiff)
            intact = [CriticalSpeedResult(c.speed_rad_s, c.whirl, c.index, c.speed_rad_s / omega, c.mode)
                      for c in fe_modes.critical_speeds(mi.K, mi.M, mi.P, mi.fan_dof, ceiling)]
    return FEAnalysisResult(
        architecture=name, rotor=rotor, operating_speed_rad_s=omega, ceiling_rad_s=ceiling, critical_speeds=criticals,
        fan_mass_kg=float(fan.mass_kg), fan_polar_inertia_kg_m2=float(fan.polar_inertia_kg_m2),
        fan_transverse_inertia_kg_m2=float(fan.transverse_inertia_kg_m2), eccentricity_m=float(rotor.eccentricity_m),
        shaft_mass_kg=float(rotor.shaft_mass_kg()), unbalance_force_N=float(fe_response.unbalance_force_N(rotor, omega)),
        displacement_m=float(q[f].real), tilt_rad=float(q[f + 1].real), orbit_m=float(abs(q[f])),
        tilt_amplitude_rad=float(abs(q[f + 1])), bearings=bearings, mounts=mounts, stress=stress, profile=profile,
        node_z_m=rotor.node_z(), response_vector=q, damped_criticals=damped, crossed_criticals=crossed,
        windmill=windmill, intact_critical_speeds=intact,
    )


#: two damped criticals closer than this (relative) are one eigenvalue claimed twice
DISTINCT_EIGENVALUES = 1e-6


def damped_criticals(mats, criticals) -> list:
    """Each synchronous critical with the dampers (undamped rotor: the same speed, zeta = 0), each
    continued from its own undamped mode; two that end on one eigenvalue are both reported lost."""
    results = [fe_modes.damped_synchronous_critical(mats.K, mats.M, mats.P, mats.C, c.speed_rad_s, c.mode, c.whirl)
               for c in criticals]
    out = []
    for i, (c, d) in enumerate(zip(criticals, results)):
        status, note = d.status, d.note
        for j, (other, e) in enumerate(zip(criticals, results)):
            if j != i and d.eigenvalue is not None and e.eigenvalue is not None \
                    and abs(d.eigenvalue - e.eigenvalue) <= DISTINCT_EIGENVALUES * abs(d.eigenvalue):
                status, note = "lost", f"the same eigenvalue as {other.whirl} {other.index}'s continuation"
        tracked = status == "tracked"
        out.append(DampedCritical(c.whirl, c.index, c.speed_rad_s, d.speed_rad_s if tracked else None,
                                  d.damping_ratio if tracked else None, d.mac, status, note))
    return out


def peak_amplification(rotor, mats, centre_rad_s):
    """The damped fan-orbit response's peak near ``centre_rad_s`` and API 684's half-power
    amplification factor AF = N_c / (N_2 - N_1) there: the peak by golden-section search within
    +-40 % of the centre, the half-power speeds N_1 < N_c < N_2 by a bracketing root finder on
    |r|(N) - |r|(N_c) / sqrt 2 (:func:`~sizer.model.fe.band.bracketed_root`). Returns (AF or None, N_c): None when the orbit does not fall to
    half power within +-60 % of N_c (heavily damped)."""
    def orbit(w):
        return fe_response.response_amplitudes(rotor, mats, np.atleast_1d(np.asarray(w, dtype=float)))["fan_orbit_m"]

    grid = np.linspace(0.6 * centre_rad_s, 1.4 * centre_rad_s, 81)
    values = orbit(grid)
    k = int(np.clip(np.argmax(values), 1, grid.size - 2))
    found, at = fe_band.golden_maximum(lambda rows, w: {"fan_orbit_m": orbit(w)}, np.zeros(1, int), ["fan_orbit_m"],
                                       [grid[k - 1]], [grid[k + 1]])
    peak, n_c = float(found[0]), float(at[0])
    level = peak / np.sqrt(2.0)

    def half_power(direction):
        step, w = 0.02 * n_c, n_c
        for _ in range(30):
            nxt = w + direction * step
            if nxt <= 0 or abs(nxt - n_c) > 0.6 * n_c:
                return None
            if orbit(nxt)[0] < level:
                lo, hi = sorted((w, nxt))
                return fe_band.bracketed_root(lambda x: orbit(x)[0] - level, lo, hi, xtol=1e-12 * n_c)
            w = nxt
        return None

    n1, n2 = half_power(-1.0), half_power(1.0)
    if n1 is None or n2 is None:
        return None, n_c
    return n_c / (n2 - n1), n_c


def crossed_criticals(rotor, mats, criticals, damped, redline, windmill_speed, band) -> list:
    """The forward criticals API 617 4.8.2.10 judges for the blade-off event: each one inside the
    windmill band or crossed in the run-down (between the windmill speed and redline), with its
    damping, the half-power AF and peak speed N_c of the damped fan orbit (:func:`peak_amplification`),
    and N_c's separation from the band against the margin the standard requires for that AF."""
    out = []
    by = {(d.whirl, d.index): d for d in damped}
    lo, hi = band if band is not None else (None, None)
    for c in criticals:
        if c.whirl != "forward":
            continue
        crossed = windmill_speed < c.speed_rad_s < redline
        inside = band is not None and lo <= c.speed_rad_s <= hi
        if not (crossed or inside):
            continue
        d = by.get(("forward", c.index))
        zeta = d.damping_ratio if d is not None else None
        peak_speed, af = c.speed_rad_s, None
        if zeta:
            af, peak_speed = peak_amplification(rotor, mats, d.speed_rad_s or c.speed_rad_s)
        side = "below" if band is None or peak_speed < 0.5 * (lo + hi) else "above"
        actual = None if band is None else fe_modes.api684_actual_margin(peak_speed, lo, hi, side)
        # undamped: AF infinite (the cap); damped with no half-power points: critically damped (none)
        required = 0.0 if zeta and af is None else fe_modes.api684_required_margin(af if zeta else None, side)
        where = ", ".join(w for w, flag in (("crossed", crossed), ("in band", inside)) if flag)
        out.append(CrossedCritical(c.index, c.speed_rad_s, zeta, af, peak_speed, side, required, actual, where))
    return out


#: speeds of the windmill band's grid in ``sizer analyze`` (each interior local maximum is then refined)
WINDMILL_POINTS = 61


def windmill_loads(rotor, mats, band, criticals=(), points: int = WINDMILL_POINTS) -> WindmillLoads:
    """Maxima of the damped response over the windmill band: a grid of ``points`` speeds and the
    forward critical speeds inside the band (``criticals``: undamped and damped, rad/s), each
    interior local maximum refined (:func:`~sizer.model.fe.band.band_maxima`)."""
    lo, hi = float(band[0]), float(band[1])
    inside = sorted(float(w) for w in criticals if w is not None and lo < w < hi)
    speeds = np.unique(np.concatenate([np.linspace(lo, hi, points), inside]))
    unbounded = None
    if inside and not np.any(np.asarray(mats.C) != 0):
        unbounded = inside[0]           # an undamped resonance in the band: no finite maximum
        speeds = np.setdiff1d(speeds, inside)
    amplitudes = fe_response.response_amplitudes(rotor, mats, speeds)
    found = fe_band.band_maxima(lambda rows, w: fe_response.response_amplitudes(rotor, mats, w), speeds[None, :],
                                {k: v[None, :] for k, v in amplitudes.items()},
                                None if unbounded is None else np.array([unbounded]))
    maxima = {k: (float(found.value[k][0]), float(found.speed[k][0])) for k in found.value}
    return WindmillLoads((lo, hi), speeds, maxima, found.refined, unbounded)


def campbell_diagram(rotor: RotorModel, name: str, max_speed_rad_s: float, ceiling_rad_s: float, points: int = 121,
                     critical_speeds=None, windmill_band_rad_s=None, damped_critical_speeds=None) -> FECampbellDiagram:
    """Damped whirl frequencies below ``ceiling_rad_s`` at ``points`` spin speeds from 0, solved
    in the basis of the non-rotating modes up to 4 x the ceiling (:func:`~.modes.modal_basis`)."""
    mats = assemble(rotor)
    speeds = np.linspace(0.0, max_speed_rad_s, points)
    basis = fe_modes.modal_basis(mats.K, mats.M, ceiling_rad_s)
    # the reduced basis is checked against the full problem at the top speed; heavy dampers can
    # make the non-rotating modes a poor basis, and then the full problem is solved throughout
    full = fe_modes.whirl_modes(mats.K, mats.M, mats.P, mats.C, speeds[-1], 1.05 * ceiling_rad_s)
    red = fe_modes.whirl_modes(mats.K, mats.M, mats.P, mats.C, speeds[-1], 1.05 * ceiling_rad_s, basis)
    if (full.frequency_rad_s.size != red.frequency_rad_s.size
            or np.any(np.abs(full.frequency_rad_s - red.frequency_rad_s) > 1e-3 * np.abs(full.frequency_rad_s))
            or np.any(np.abs(full.damping_ratio - red.damping_ratio) > 1e-3)):
        basis = None
    sets = [fe_modes.whirl_modes(mats.K, mats.M, mats.P, mats.C, w, 1.05 * ceiling_rad_s, basis) for w in speeds]
    nf = max(int(np.sum(s.frequency_rad_s > 0)) for s in sets)
    nb = max(int(np.sum(s.frequency_rad_s < 0)) for s in sets)
    fwd, bwd = np.full((points, nf), np.nan), np.full((points, nb), np.nan)
    fz, bz = np.full((points, nf), np.nan), np.full((points, nb), np.nan)
    for i, s in enumerate(sets):
        f_sel, b_sel = s.frequency_rad_s > 0, s.frequency_rad_s < 0
        f_val, b_val = s.frequency_rad_s[f_sel], -s.frequency_rad_s[b_sel]
        fo, bo = np.argsort(f_val), np.argsort(b_val)
        fwd[i, :f_val.size], fz[i, :f_val.size] = f_val[fo], s.damping_ratio[f_sel][fo]
        bwd[i, :b_val.size], bz[i, :b_val.size] = b_val[bo], s.damping_ratio[b_sel][bo]
    return FECampbellDiagram(name, speeds, fwd, bwd, fz, bz, float(rotor.operating_speed_rad_s), ceiling_rad_s,
                             list(critical_speeds or []), windmill_band_rad_s, list(damped_critical_speeds or []))


def response_curve(rotor: RotorModel, name: str, speeds, critical_speeds=None,
                   windmill_band_rad_s=None) -> FEResponseCurve:
    """Damped synchronous unbalance response at each speed of ``speeds`` [rad/s]."""
    mats = assemble(rotor)
    speeds = np.asarray(speeds, dtype=float)
    amp = fe_response.response_amplitudes(rotor, mats, speeds)
    forces = {b.name: amp[f"bearing_{b.name}_N"] for b in rotor.bearings}
    defl = {b.name: amp[f"bearing_{b.name}_deflection_m"] for b in rotor.bearings}
    mounts = {k: amp[f"mount_{k}_N"] for k in ("front", "rear")}
    crit = [c.speed_rad_s for c in (critical_speeds or []) if c.whirl == "forward"]
    return FEResponseCurve(name, speeds, amp["fan_orbit_m"], amp["fan_tilt_rad"], forces, defl, mounts,
                           float(rotor.operating_speed_rad_s), crit, windmill_band_rad_s)
