"""What a simulated blade-off event returns, and the views of it that reports and JSON read."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .event import TransientEvent


@dataclass
class TransientResult:
    """Time histories and peaks of one simulated event (SI).

    history : dict of arrays on the output grid: t_s, speed_rad_s and every registered quantity that
        ``[transient.limits]`` may limit (:func:`sizer.quantities.point_values`; the shipped ones
        fan_orbit_m, bearing_<name>_N (|k x + c x'|, the bearing's force on the casing),
        bearing_<name>_deflection_m, mount_<name>_N (|static| + |rotating(t)|)), with fan_x_m and fan_y_m
        after the fan's orbit and bearing_<name>_spring_N (k |x|, its spring's) after each bearing's force
    peaks : name -> {value, time_s, speed_rad_s}
    crossing_peaks : per forward critical below redline: {critical_rad_s, window_rad_s, peaks}
    """

    architecture: str
    event: TransientEvent
    history: dict
    peaks: dict
    crossing_peaks: list
    steady_redline: dict
    fuse_break_time_s: float | None
    fuse_state: str
    modes: int
    cutoff_rad_s: float
    wall_time_s: float
    rtol: float
    critical_speeds_rad_s: list
    basis: str = ""
    energy: np.ndarray | None = field(default=None, repr=False)
    convergence: dict | None = None
    integrator: str = "exponential"
    step_s: float | None = None              # the exponential scheme's step at redline
    step_max_s: float | None = None          # and its longest, late in the run-down

    def to_dict(self, history_points: int = 400) -> dict:
        return {
            "architecture": self.architecture,
            "event": {"profile": self.event.profile.kind, "initial_speed_rad_s": self.event.profile.initial_rad_s,
                      "final_speed_rad_s": self.event.profile.final_rad_s,
                      "time_constant_s": self.event.profile.time_constant_s if self.event.profile.kind == "exponential"
                      else None, "duration_s": self.event.duration_s, "release_time_s": self.event.release_time_s},
            "fuse": {"state": self.fuse_state, "break_time_s": self.fuse_break_time_s},
            "peaks": self.peaks,
            "crossing_peaks": self.crossing_peaks,
            "steady_redline": self.steady_redline,
            "model": {"modes": self.modes, "cutoff_rad_s": self.cutoff_rad_s, "rtol": self.rtol,
                      "integrator": ("CVODES (Adams)" if self.integrator == "cvodes" else
                                     "exponential integrator, exact at constant speed")
                      + ", Galerkin reduction", "basis": self.basis, "step_s": self.step_s,
                      "step_max_s": self.step_max_s},
            "convergence": self.convergence,
            "limits": [{"key": f"transient.limits.{k}", "peak": self.peaks[k]["value"], "limit": float(v),
                        "margin_percent": 100.0 * (v - self.peaks[k]["value"]) / v,
                        "holds": bool(self.peaks[k]["value"] <= v * (1 + 1e-9))}
                       for k, v in self.event.limits.items() if k in self.peaks],
            "wall_time_s": self.wall_time_s,
            "history": self.decimated(history_points),
        }

    def frame(self):
        import pandas as pd  # only frame() needs pandas, which is slow to load

        return pd.DataFrame(self.history)

    def decimated(self, points: int) -> dict:
        """The history in about ``points`` samples (lists of floats): in each time bin the sample
        with the largest fan orbit (so the envelope survives), the first and last samples always."""
        history = self.history
        t = history["t_s"]
        if t.size <= points:
            return {k: [float(x) for x in v] for k, v in history.items()}
        bins = np.array_split(np.arange(t.size), points)
        idx = [int(b[np.argmax(history["fan_orbit_m"][b])]) for b in bins if b.size]
        idx = sorted(set([0] + idx + [t.size - 1]))
        return {k: [float(v[i]) for i in idx] for k, v in history.items()}

