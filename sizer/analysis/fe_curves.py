"""Curves of one FE rotor against spin speed: the damped Campbell diagram and the damped
unbalance response (``sizer analyze --plots``, the workbook's Campbell and Response sheets)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.fe import casing_fb
from ..model.fe import response as fe_response
from ..model.fe.rotor import RotorModel, assemble
from ..model.fe.whirl import modal_basis, whirl_modes
from ..quantities import point_values
from ..units import rpm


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
        # pandas on call (about 0.55 s to import): only this DataFrame view uses it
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
        # pandas on call (about 0.55 s to import): only this DataFrame view uses it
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

def campbell_diagram(rotor: RotorModel, name: str, max_speed_rad_s: float, ceiling_rad_s: float, points: int = 121,
                     critical_speeds=None, windmill_band_rad_s=None, damped_critical_speeds=None) -> FECampbellDiagram:
    """Damped whirl frequencies below ``ceiling_rad_s`` at ``points`` spin speeds from 0, solved
    in the basis of the non-rotating modes up to 4 x the ceiling (:func:`~sizer.model.fe.whirl.modal_basis`)."""
    mats = assemble(rotor)
    speeds = np.linspace(0.0, max_speed_rad_s, points)
    if mats.forward_backward:
        return _doubled_diagram(rotor, name, mats, speeds, ceiling_rad_s, critical_speeds, windmill_band_rad_s,
                                damped_critical_speeds)
    basis = modal_basis(mats.K, mats.M, ceiling_rad_s)
    # the reduced basis is checked against the full problem at the top speed; heavy dampers can
    # make the non-rotating modes a poor basis, and then the full problem is solved throughout
    full = whirl_modes(mats.K, mats.M, mats.P, mats.C, speeds[-1], 1.05 * ceiling_rad_s)
    red = whirl_modes(mats.K, mats.M, mats.P, mats.C, speeds[-1], 1.05 * ceiling_rad_s, basis)
    if (full.frequency_rad_s.size != red.frequency_rad_s.size
            or np.any(np.abs(full.frequency_rad_s - red.frequency_rad_s) > 1e-3 * np.abs(full.frequency_rad_s))
            or np.any(np.abs(full.damping_ratio - red.damping_ratio) > 1e-3)):
        basis = None
    sets = [whirl_modes(mats.K, mats.M, mats.P, mats.C, w, 1.05 * ceiling_rad_s, basis) for w in speeds]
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


def _families(rows: list, count: int) -> tuple:
    """(frequencies, damping ratios) arrays (speeds, count) of per-speed (frequency, zeta) lists, NaN-padded."""
    f, z = np.full((len(rows), count), np.nan), np.full((len(rows), count), np.nan)
    for i, r in enumerate(rows):
        r = sorted(r)
        f[i, :len(r)], z[i, :len(r)] = [a for a, _ in r], [b for _, b in r]
    return f, z


def _doubled_diagram(rotor, name, mats, speeds, ceiling_rad_s, critical_speeds, windmill_band_rad_s,
                     damped_critical_speeds) -> FECampbellDiagram:
    """The Campbell diagram of the forward/backward form: its pencil holds every mode twice (lambda and
    its conjugate), so each is taken once (Im lambda > 0) and put in the forward or the backward family
    by its forward share (:func:`~sizer.model.fe.casing_fb.whirl_of`, the real-coordinate model's orbit
    rule); a planar mode (a non-rotating rotor on anisotropic supports) in both, as an isotropic rotor's
    modes at rest."""
    fwd_rows, bwd_rows = [], []
    for w in speeds:
        freq, zeta, share = casing_fb.damped_modes(mats, w, 1.05 * ceiling_rad_s)
        whirls = [casing_fb.whirl_of(s) for s in share]
        fwd_rows.append([(f, z) for f, z, h in zip(freq, zeta, whirls) if h != "backward"])
        bwd_rows.append([(f, z) for f, z, h in zip(freq, zeta, whirls) if h != "forward"])
    fwd, fz = _families(fwd_rows, max([len(r) for r in fwd_rows], default=0))
    bwd, bz = _families(bwd_rows, max([len(r) for r in bwd_rows], default=0))
    return FECampbellDiagram(name, speeds, fwd, bwd, fz, bz, float(rotor.operating_speed_rad_s), ceiling_rad_s,
                             list(critical_speeds or []), windmill_band_rad_s, list(damped_critical_speeds or []))


def response_curve(rotor: RotorModel, name: str, speeds, critical_speeds=None,
                   windmill_band_rad_s=None) -> FEResponseCurve:
    """Damped synchronous unbalance response at each speed of ``speeds`` [rad/s]."""
    mats = assemble(rotor)
    speeds = np.asarray(speeds, dtype=float)
    amp = fe_response.response_amplitudes(rotor, mats, speeds, values=point_values())
    forces = {b.name: amp[f"bearing_{b.name}_N"] for b in rotor.bearings}
    defl = {b.name: amp[f"bearing_{b.name}_deflection_m"] for b in rotor.bearings}
    mounts = {k: amp[f"mount_{k}_N"] for k in ("front", "rear")}
    crit = [c.speed_rad_s for c in (critical_speeds or []) if c.whirl == "forward"]
    return FEResponseCurve(name, speeds, amp["fan_orbit_m"], amp["fan_tilt_rad"], forces, defl, mounts,
                           float(rotor.operating_speed_rad_s), crit, windmill_band_rad_s)
