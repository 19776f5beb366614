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

import numpy as np

from ..model.fe import casing_fb
from ..model.fe import modes as fe_modes
from ..model.fe import response as fe_response
from ..model.fe.casing import fan_relative
from ..model.fe.rotor import RotorModel, assemble
from ..units import rpm
from ._series import scalar_series
from .fe_curves import campbell_diagram, response_curve
from .fe_extras import WindmillLoads, crossed_criticals, damped_criticals, peak_amplification, windmill_loads
from .flags import analysis_flags

# peak_amplification and windmill_loads live in fe_extras; callers import them from here as well
__all__ = ["DEFAULT_CEILING_FRACTION", "BearingResult", "CriticalSpeedResult", "FEAnalysisResult", "MountResult",
           "SegmentStress", "StationProfile", "analyze_fe", "peak_amplification", "steady_outputs", "windmill_loads"]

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

    def flags(self) -> list:
        """The values of this analysis that come from a resonance (:func:`.flags.analysis_flags`)."""
        return analysis_flags(self)

    def to_series(self):
        """All scalar outputs as a pandas Series indexed by dotted key (SI)."""
        return scalar_series(self.to_dict(), f"{self.architecture} (fe)")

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
    m_out = fe_response.mount_outputs(rotor, b_out, omega, q.real, q.imag)
    mounts = {}
    points = ({"front": rotor.mounts.front, "rear": rotor.mounts.rear} if rotor.casing is None
              else {m.name: m.at for m in rotor.casing.mounts})
    for name, point in points.items():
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


def _critical_speeds(mats, ceiling: float) -> list:
    """The synchronous criticals up to ``ceiling``, forward and backward (the forward/backward form's
    pencil holds both: each root once)."""
    if mats.forward_backward:
        return casing_fb.critical_speeds(mats, ceiling)
    return fe_modes.critical_speeds(mats.K, mats.M, mats.P, mats.fan_dof, ceiling)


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
    crit = _critical_speeds(mats, ceiling)
    criticals = [CriticalSpeedResult(c.speed_rad_s, c.whirl, c.index, c.speed_rad_s / omega, c.mode) for c in crit]
    q = fe_response.solve_response(rotor, mats, omega)
    bearings, mounts, stress, profile = steady_outputs(rotor, mats, omega, q)
    fan = rotor.fan
    f = mats.fan_dof
    fan_re, fan_im = fan_relative(rotor, f, q.real, q.imag)     # relative to the casing on the coupled engine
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
                      for c in _critical_speeds(mi, ceiling)]
    return FEAnalysisResult(
        architecture=name, rotor=rotor, operating_speed_rad_s=omega, ceiling_rad_s=ceiling, critical_speeds=criticals,
        fan_mass_kg=float(fan.mass_kg), fan_polar_inertia_kg_m2=float(fan.polar_inertia_kg_m2),
        fan_transverse_inertia_kg_m2=float(fan.transverse_inertia_kg_m2), eccentricity_m=float(rotor.eccentricity_m),
        shaft_mass_kg=float(rotor.shaft_mass_kg()),
        unbalance_force_N=float(fe_response.unbalance_force_N(rotor, omega)),
        displacement_m=float(fan_re), tilt_rad=float(q[f + 1].real), orbit_m=float(np.hypot(fan_re, fan_im)),
        tilt_amplitude_rad=float(abs(q[f + 1])), bearings=bearings, mounts=mounts, stress=stress, profile=profile,
        node_z_m=rotor.node_z(), response_vector=q, damped_criticals=damped, crossed_criticals=crossed,
        windmill=windmill, intact_critical_speeds=intact,
    )
