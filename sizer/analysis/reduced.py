"""Analysis of one engine layout: the results of ``sizer analyze`` as typed objects.

>>> from sizer import load_architecture, analyze
>>> result = analyze(load_architecture("architectures/nsa_1hpt.toml"))
>>> result.critical_speed_rad_s, result.loads["dynamic"].mount_front_N

Everything here is numpy; the figures are drawn on the reports side
(:mod:`sizer.reports.figures`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..architecture import Architecture
from ..design import with_reduced_design
from ..model import CONVENTIONS, LOAD_CASES, RotorParameters, evaluate
from ..model import campbell as campbell_model
from ..model import loads as loads_model
from ..model import rotor as rotor_model
from ..units import rpm
from ._series import scalar_series


@dataclass(frozen=True)
class CaseLoads:
    """Structure loads for one unbalance case, signed [N] (eqs. 128-129, 134-135)."""

    unbalance_force_N: float
    bearing_front_N: float
    bearing_rear_N: float
    mount_front_N: float
    mount_rear_N: float


@dataclass(frozen=True)
class ShaftStress:
    """Shaft strength at the front-bearing section for one unbalance case."""

    front_bearing_moment_Nm: float
    shaft_a_von_mises_Pa: float
    shaft_b_von_mises_Pa: float


@dataclass(frozen=True)
class AnalysisResult:
    """Every output of the model for one layout and convention (SI, signed)."""

    architecture: str
    convention: str
    operating_speed_rad_s: float
    critical_speed_rad_s: float | None
    critical_speeds_rad_s: list
    backward_critical_speed_rad_s: float | None
    backward_critical_speeds_rad_s: list
    fan_mass_kg: float
    fan_polar_inertia_kg_m2: float
    fan_transverse_inertia_kg_m2: float
    eccentricity_m: float
    shaft_mass_kg: float
    k1_N_per_m: float
    k2_N_per_rad: float
    k3_Nm_per_rad: float
    displacement_m: float
    tilt_rad: float
    gyroscopic_moment_Nm: float
    shaft_bending_force_N: float
    loads: dict
    shaft_stress: dict
    parameters: RotorParameters

    @property
    def critical_speed_fraction(self) -> float | None:
        """Forward critical speed over the operating speed [-]."""
        if self.critical_speed_rad_s is None:
            return None
        return self.critical_speed_rad_s / self.operating_speed_rad_s

    def to_dict(self) -> dict:
        """The ``sizer analyze --json`` object: SI, signed."""
        return {
            "architecture": self.architecture,
            "convention": self.convention,
            "operating_speed_rad_s": self.operating_speed_rad_s,
            "operating_speed_rpm": rpm(self.operating_speed_rad_s),
            "critical_speed_rad_s": self.critical_speed_rad_s,
            "critical_speeds_rad_s": list(self.critical_speeds_rad_s),
            "critical_speed_fraction_of_operating": self.critical_speed_fraction,
            "backward_critical_speed_rad_s": self.backward_critical_speed_rad_s,
            "backward_critical_speeds_rad_s": list(self.backward_critical_speeds_rad_s),
            "fan_mass_kg": self.fan_mass_kg,
            "fan_polar_inertia_kg_m2": self.fan_polar_inertia_kg_m2,
            "fan_transverse_inertia_kg_m2": self.fan_transverse_inertia_kg_m2,
            "eccentricity_m": self.eccentricity_m,
            "shaft_mass_kg": self.shaft_mass_kg,
            "stiffness": {"k1_N_per_m": self.k1_N_per_m, "k2_N_per_rad": self.k2_N_per_rad,
                          "k3_Nm_per_rad": self.k3_Nm_per_rad},
            "response": {"displacement_m": self.displacement_m, "tilt_rad": self.tilt_rad},
            "gyroscopic_moment_Nm": self.gyroscopic_moment_Nm,
            "shaft_bending_force_N": self.shaft_bending_force_N,
            "loads": {case: asdict(self.loads[case]) for case in LOAD_CASES},
            "shaft_stress": {case: asdict(self.shaft_stress[case]) for case in LOAD_CASES},
        }

    def to_series(self):
        """All scalar outputs as a pandas Series indexed by dotted key (SI)."""
        return scalar_series(self.to_dict(), f"{self.architecture} ({self.convention})")

    def campbell(self, max_speed_rad_s: float | None = None, points: int = 241) -> "CampbellDiagram":
        """Whirl speeds of eq. 115 from 0 to ``max_speed_rad_s`` (default 1.2 x operating)."""
        top = 1.2 * self.operating_speed_rad_s if max_speed_rad_s is None else max_speed_rad_s
        speeds = np.linspace(0.0, top, points)
        p = self.parameters
        whirl = campbell_model.whirl_speeds(speeds, p.fan_mass_kg, p.fan_polar_inertia_kg_m2,
                                            p.fan_transverse_inertia_kg_m2, self.k1_N_per_m,
                                            self.k2_N_per_rad, self.k3_Nm_per_rad)
        return CampbellDiagram(self.architecture, speeds, whirl, self.operating_speed_rad_s,
                               list(self.critical_speeds_rad_s), list(self.backward_critical_speeds_rad_s))

    def unbalance_response(self, max_speed_rad_s: float | None = None, points: int = 1200) -> "ResponseCurve":
        """Amplitudes of eqs. 119-120 and the force of eq. 122 against spin speed."""
        top = 1.2 * self.operating_speed_rad_s if max_speed_rad_s is None else max_speed_rad_s
        speeds = np.linspace(top / points, top, points)
        p = self.parameters
        r0, phi0 = rotor_model.unbalance_response(speeds, p.fan_mass_kg, p.fan_polar_inertia_kg_m2,
                                                  p.fan_transverse_inertia_kg_m2, self.k1_N_per_m,
                                                  self.k2_N_per_rad, self.k3_Nm_per_rad, self.eccentricity_m,
                                                  tilt_uses_k3=self.convention == "thesis")
        force = loads_model.dynamic_unbalance_force(p.fan_mass_kg, self.eccentricity_m, r0, speeds)
        return ResponseCurve(self.architecture, self.convention, speeds, r0, phi0, force,
                             self.operating_speed_rad_s, list(self.critical_speeds_rad_s))


@dataclass(frozen=True)
class CampbellDiagram:
    """Whirl speeds lambda (rad/s) per spin speed; columns as :func:`whirl_speeds` orders them."""

    architecture: str
    speeds_rad_s: np.ndarray
    whirl_rad_s: np.ndarray
    operating_speed_rad_s: float
    critical_speeds_rad_s: list
    backward_critical_speeds_rad_s: list

    BRANCHES = ("forward (upper)", "forward (lower)", "backward (lower)", "backward (upper)")

    def frame(self):
        """pandas DataFrame: spin speed and the four branches as whirl-frequency magnitudes."""
        # pandas on call (about 0.55 s to import): only this DataFrame view uses it
        import pandas as pd

        data = {"spin_speed_rad_s": self.speeds_rad_s, "spin_speed_rpm": rpm(self.speeds_rad_s)}
        for i, name in enumerate(self.BRANCHES):
            data[f"{name.replace(' ', '_').replace('(', '').replace(')', '')}_rad_s"] = np.abs(self.whirl_rad_s[:, i])
        return pd.DataFrame(data)

@dataclass(frozen=True)
class ResponseCurve:
    """Synchronous unbalance response against spin speed (signed, SI)."""

    architecture: str
    convention: str
    speeds_rad_s: np.ndarray
    displacement_m: np.ndarray
    tilt_rad: np.ndarray
    dynamic_force_N: np.ndarray
    operating_speed_rad_s: float
    critical_speeds_rad_s: list

    def frame(self):
        # pandas on call (about 0.55 s to import): only this DataFrame view uses it
        import pandas as pd

        return pd.DataFrame({"spin_speed_rad_s": self.speeds_rad_s, "spin_speed_rpm": rpm(self.speeds_rad_s),
                             "displacement_m": self.displacement_m, "tilt_rad": self.tilt_rad,
                             "dynamic_unbalance_force_N": self.dynamic_force_N})

def _float(x) -> float:
    return float(np.asarray(x))


def analyze_parameters(params: RotorParameters, name: str, convention: str = "corrected") -> AnalysisResult:
    """Analyse a parameter set (see :func:`analyze`)."""
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS}")
    out = evaluate(params, convention)
    p = params
    stiffness = (out["k1_N_per_m"], out["k2_N_per_rad"], out["k3_Nm_per_rad"])
    inertia = (p.fan_mass_kg, p.fan_polar_inertia_kg_m2, p.fan_transverse_inertia_kg_m2)
    forward = campbell_model.synchronous_critical_speeds(*inertia, *stiffness, whirl=1)
    backward = campbell_model.synchronous_critical_speeds(*inertia, *stiffness, whirl=-1)
    loads = {case: CaseLoads(**{k: _float(out[f"{case}.{k}"]) for k in CaseLoads.__dataclass_fields__})
             for case in LOAD_CASES}
    stress = {case: ShaftStress(front_bearing_moment_Nm=_float(out[f"{case}.front_bearing_moment_Nm"]),
                                shaft_a_von_mises_Pa=_float(np.sqrt(out[f"{case}.shaft_a_von_mises_sq_Pa2"])),
                                shaft_b_von_mises_Pa=_float(np.sqrt(out[f"{case}.shaft_b_von_mises_sq_Pa2"])))
              for case in LOAD_CASES}
    return AnalysisResult(
        architecture=name, convention=convention,
        operating_speed_rad_s=_float(p.operating_speed_rad_s),
        critical_speed_rad_s=forward[0] if forward else None,
        critical_speeds_rad_s=forward,
        backward_critical_speed_rad_s=backward[0] if backward else None,
        backward_critical_speeds_rad_s=backward,
        fan_mass_kg=_float(p.fan_mass_kg),
        fan_polar_inertia_kg_m2=_float(p.fan_polar_inertia_kg_m2),
        fan_transverse_inertia_kg_m2=_float(p.fan_transverse_inertia_kg_m2),
        eccentricity_m=_float(p.unbalance_eccentricity_m(convention)),
        shaft_mass_kg=_float(out["shaft_mass_kg"]),
        k1_N_per_m=_float(stiffness[0]), k2_N_per_rad=_float(stiffness[1]), k3_Nm_per_rad=_float(stiffness[2]),
        displacement_m=_float(out["displacement_m"]), tilt_rad=_float(out["tilt_rad"]),
        gyroscopic_moment_Nm=_float(out["gyroscopic_moment_Nm"]),
        shaft_bending_force_N=_float(out["shaft_bending_force_N"]),
        loads=loads, shaft_stress=stress, parameters=params,
    )


def analyze(architecture: Architecture, convention: str = "corrected") -> AnalysisResult:
    """Analyse a layout at its operating speed.

    Parameters
    ----------
    architecture : a validated layout (:func:`sizer.load_architecture`)
    convention : "corrected" (default, the physics of section 2) or "thesis" (the listings)
    """
    return analyze_parameters(architecture.parameters, architecture.name, convention)


def with_design(params: RotorParameters, design: dict) -> RotorParameters:
    """Parameters with the design variables of ``sizer size`` substituted [SI]."""
    return with_reduced_design(params, design)
