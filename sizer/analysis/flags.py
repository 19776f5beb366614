"""Values that come from a resonance, flagged where they are reported (the text reports, the
JSON ``flags``, the trade Summary).

The model is linear: at a critical speed a response is as large as the damping lets it be, and
with no damping it has no bound (the undamped NSA-1HPT layout's windmilling maxima are unbounded:
its forward 1 lies in the band). Such a value is what the model says, but it is a resonance, and
the reader is told so beside it:

* ``critical_in_windmill_band``: a forward critical inside the windmilling band, where the engine
  may turn for hours at any speed: the band's maxima are that critical's resonant response;
* ``crossing_undamped_critical``: the run-down from redline to the windmill speed crosses an
  undamped forward critical: the blade-off transient rings it with nothing to bound its peaks;
* ``transient_peak_at_crossing``: a peak of the simulated event occurs while the event crosses a
  forward critical (inside the window the simulation reports for it), so it is that critical's
  resonance too, whatever its damping; its ratio to the steady value at redline says how much.

Only forward criticals are flagged: the unbalance of an isotropic rotor drives forward whirl. A
mode is undamped below a damping ratio of ``UNDAMPED`` (a resonant amplification 1 / (2 zeta)
above 500,000). Everything here reads results (an FE analysis, a transient's peaks); nothing of
the model is computed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..units import display

UNDAMPED = 1e-6


@dataclass(frozen=True)
class Flag:
    """One resonance behind reported values.

    applies_to : the values it is behind, as dotted keys: ``windmill.<key>`` (a windmilling
        maximum), ``transient.peaks.<key>`` (a peak of the event), ``transient.peaks`` (all of them)
    mode, speed_rad_s, damping_ratio : the critical (its undamped speed; None: not known, or overdamped)
    """

    kind: str
    message: str
    applies_to: tuple
    mode: str
    speed_rad_s: float
    damping_ratio: float | None

    def applies(self, key: str) -> bool:
        return any(key == a or key.startswith(a + ".") for a in self.applies_to)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "message": self.message, "applies_to": list(self.applies_to), "mode": self.mode,
                "speed_rad_s": self.speed_rad_s, "damping_ratio": self.damping_ratio}


def undamped(zeta) -> bool:
    return zeta is not None and zeta < UNDAMPED


def _zeta_text(zeta, status: str = "overdamped") -> str:
    """zeta, or why there is none: ``status`` of the damped critical ("overdamped", or "lost": its
    continuation from the undamped mode failed, so its damping is not known)."""
    if zeta is not None:
        return f"zeta {zeta:.3f}"
    return "damping not found (its damped continuation was lost)" if status == "lost" else "overdamped"


def analysis_flags(result) -> list[Flag]:
    """The resonances behind an FE analysis's values: a forward critical in its windmill band, an
    undamped forward critical its run-down crosses. Another kind of result has none."""
    damping = {(d.whirl, d.index): d.damping_ratio for d in getattr(result, "damped_criticals", None) or ()}
    status = {(d.whirl, d.index): d.status for d in getattr(result, "damped_criticals", None) or ()}
    flags = []
    windmill = getattr(result, "windmill", None)
    if windmill is not None:
        lo, hi = windmill.band_rad_s
        for c in getattr(result, "critical_speeds", None) or ():
            if c.whirl != "forward" or not lo <= c.speed_rad_s <= hi:
                continue
            zeta = damping.get(("forward", c.index))
            message = (f"critical in the windmill band (forward {c.index} at {c.speed_rad_s:.1f} rad/s, "
                       f"{_zeta_text(zeta, status.get(('forward', c.index), 'overdamped'))}): the windmilling "
                       "maxima are its resonance")
            if undamped(zeta):
                message += ", undamped: they have no bound"
            flags.append(Flag("critical_in_windmill_band", message, tuple(f"windmill.{k}" for k in windmill.maxima),
                              f"forward {c.index}", float(c.speed_rad_s), zeta))
    for x in getattr(result, "crossed_criticals", None) or ():
        if undamped(x.damping_ratio) and "crossed" in x.where:
            flags.append(Flag("crossing_undamped_critical",
                              f"crossing an undamped critical (forward {x.index} at {x.speed_rad_s:.1f} rad/s) in the "
                              "run-down from redline to the windmill speed: the blade-off transient rings it with "
                              "nothing to bound its peaks", ("transient.peaks",), f"forward {x.index}",
                              float(x.speed_rad_s), x.damping_ratio))
    return flags


def _shown(key: str, value: float) -> str:
    unit = "N" if key.endswith("_N") else "rad" if key.endswith("_rad") else "m" if key.endswith("_m") else "-"
    v, u = display(value, unit)
    return f"{v:,.0f} {u}" if abs(v) >= 100 else f"{v:,.3g} {u}"


def transient_flags(transient: dict, analysis=None) -> list[Flag]:
    """The peaks of a simulated event that occur while it crosses a forward critical.

    transient : the event's ``peaks``, ``crossing_peaks`` and ``steady_redline`` (the JSON of
        ``sizer transient`` or a sizing's ``transient``)
    analysis : the FE analysis of the same rotor, for the criticals' damping ratios (else not given)
    """
    peaks = transient.get("peaks") or {}
    steady = transient.get("steady_redline") or {}
    damped = [d for d in getattr(analysis, "damped_criticals", None) or () if d.whirl == "forward"]
    flags = []
    for cross in transient.get("crossing_peaks") or ():
        wc = float(cross["critical_rad_s"])
        at = [k for k, pk in cross["peaks"].items()
              if k in peaks and math.isclose(pk["value"], peaks[k]["value"], rel_tol=1e-9, abs_tol=0.0)]
        if not at:
            continue
        match = [d for d in damped if math.isclose(d.undamped_speed_rad_s, wc, rel_tol=1e-6)]
        index = match[0].index if match else None
        zeta = match[0].damping_ratio if match else None
        mode = f"forward {index}" if index is not None else "forward"
        what = "an undamped critical" if undamped(zeta) else "a critical"
        about = f"{mode} at {wc:.1f} rad/s" + (f", {_zeta_text(zeta, match[0].status)}" if match else "")
        values = ", ".join(f"{k} {_shown(k, peaks[k]['value'])}"
                           + (f" ({peaks[k]['value'] / steady[k]:.1f} x{' steady at redline' if i == 0 else ''})"
                              if steady.get(k) else "") for i, k in enumerate(at))
        flags.append(Flag("transient_peak_at_crossing", f"transient peak while crossing {what} ({about}): {values}",
                          tuple(f"transient.peaks.{k}" for k in at), mode, wc, zeta))
    return flags


def design_flags(analysis, transient=None) -> list[Flag]:
    """The flags of a design: its analysis's, and its event's peaks at a crossing (which then stand
    for the analysis's flag of the same undamped crossing: one flag per resonance)."""
    flags = analysis_flags(analysis)
    if not transient:
        return flags
    at_crossing = transient_flags(transient, analysis)
    return [f for f in flags if not (f.kind == "crossing_undamped_critical" and any(
        math.isclose(f.speed_rad_s, p.speed_rad_s, rel_tol=1e-6) for p in at_crossing))] + at_crossing
