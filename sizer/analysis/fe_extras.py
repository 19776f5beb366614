"""What :func:`~sizer.analysis.fe.analyze_fe` adds to the response at the FBO speed (its
``extras``): each critical speed with the dampers, the criticals API 617 judges for the event
(inside the windmill band or crossed in the run-down) and the windmill band's largest loads."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.fe import band as fe_band
from ..model.fe import casing_fb
from ..model.fe import response as fe_response
from ..model.fe.api684 import api684_actual_margin, api684_required_margin
from ..model.fe.damped import damped_synchronous_critical
from ..quantities import point_values


@dataclass(frozen=True)
class DampedCritical:
    """A synchronous critical speed with the bearing dampers: where the damped whirl frequency of
    the mode continued from this undamped critical equals the spin, its damping ratio and log
    decrement (:func:`~sizer.model.fe.damped.damped_synchronous_critical`).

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


#: two damped criticals closer than this (relative) are one eigenvalue claimed twice
DISTINCT_EIGENVALUES = 1e-6


def damped_criticals(mats, criticals) -> list:
    """Each synchronous critical with the dampers (undamped rotor: the same speed, zeta = 0), each
    continued from its own undamped mode; two that end on one eigenvalue are both reported lost.

    In the forward/backward form (``mats.backward_dof`` set) every root, backward-labelled or not, is
    a root lambda = sigma + i Omega of the one doubled pencil with the forward sign: its whirl label is
    only the forward half's energy share (:mod:`~sizer.model.fe.casing_fb`), so each is continued as
    "forward" (the complex form's backward sign would continue it to another mode's root)."""
    doubled = mats.forward_backward
    results = [damped_synchronous_critical(mats.K, mats.M, mats.P, mats.C, c.speed_rad_s, c.mode,
                                           "forward" if doubled else c.whirl)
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
    |r|(N) - |r|(N_c) / sqrt 2 (:func:`~sizer.model.fe.band.bracketed_root`). Returns (AF or None,
    N_c): None when the orbit does not fall to half power within +-60 % of N_c (heavily damped)."""
    def orbit(w):
        return fe_response.response_amplitudes(rotor, mats, np.atleast_1d(np.asarray(w, dtype=float)),
                                               values=point_values())["fan_orbit_m"]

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
        actual = None if band is None else api684_actual_margin(peak_speed, lo, hi, side)
        # undamped: AF infinite (the cap); damped with no half-power points: critically damped (none)
        required = 0.0 if zeta and af is None else api684_required_margin(af if zeta else None, side)
        where = ", ".join(w for w, flag in (("crossed", crossed), ("in band", inside)) if flag)
        out.append(CrossedCritical(c.index, c.speed_rad_s, zeta, af, peak_speed, side, required, actual, where))
    return out


def band_roots(mats, band) -> list:
    """The forward/backward form's undamped synchronous roots inside ``band`` [rad/s], forward and backward
    labelled alike (:func:`~sizer.model.fe.casing_fb.critical_speeds`); [] in the complex form, whose
    backward criticals the forward unbalance does not excite."""
    if not mats.forward_backward:
        return []
    lo, hi = float(band[0]), float(band[1])
    return [c.speed_rad_s for c in casing_fb.critical_speeds(mats, hi) if lo < c.speed_rad_s < hi]


#: speeds of the windmill band's grid in ``sizer analyze`` (each interior local maximum is then refined)
WINDMILL_POINTS = 61


def windmill_loads(rotor, mats, band, criticals=(), points: int = WINDMILL_POINTS) -> WindmillLoads:
    """Maxima of the damped response over the windmill band: a grid of ``points`` speeds and the
    forward critical speeds inside the band (``criticals``: undamped and damped, rad/s), each
    interior local maximum refined (:func:`~sizer.model.fe.band.band_maxima`); of every registered
    quantity that ``[limits.windmill]`` may limit (:func:`sizer.quantities.point_values`), by its key.

    In the forward/backward form every root of its synchronous pencil inside the band is a candidate as
    well, whatever its label: a nearly backward whirl (forward share 0.001) is excited by the forward
    unbalance through the supports' anisotropy, lightly damped, and its narrow peak lies between the grid's
    speeds (:func:`band_roots`)."""
    lo, hi = float(band[0]), float(band[1])
    inside = sorted({float(w) for w in [*criticals, *band_roots(mats, (lo, hi))] if w is not None and lo < w < hi})
    speeds = np.unique(np.concatenate([np.linspace(lo, hi, points), inside]))
    unbounded = None
    if inside and not np.any(np.asarray(mats.C) != 0):
        unbounded = inside[0]           # an undamped resonance in the band: no finite maximum
        speeds = np.setdiff1d(speeds, inside)
    values = point_values("limits.windmill")
    amplitudes = fe_response.response_amplitudes(rotor, mats, speeds, values=values)
    found = fe_band.band_maxima(lambda rows, w: fe_response.response_amplitudes(rotor, mats, w, values=values),
                                speeds[None, :], {k: v[None, :] for k, v in amplitudes.items()},
                                None if unbounded is None else np.array([unbounded]))
    maxima = {k: (float(found.value[k][0]), float(found.speed[k][0])) for k in found.value}
    return WindmillLoads((lo, hi), speeds, maxima, found.refined, unbounded)
