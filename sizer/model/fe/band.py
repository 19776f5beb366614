"""The largest steady response over a band of speeds (windmilling), found rather than sampled.

A maximum taken on a grid of speeds misses a lightly damped resonance that peaks between two
grid points (measured on NSA-1HPT with c = 3e5 N s/m, zeta ~ 0.009: a grid of 61 speeds across
the band reports a fan orbit 4.4 % below the true maximum; with c = 5e4 N s/m, 7 times below
it). The search here:

1. evaluates the response on the given speeds: a grid over the band plus the speeds where a
   resonance can peak (the forward critical speeds that lie inside the band);
2. takes every interior local maximum of each quantity on those speeds as a bracket
   [w_(k-1), w_(k+1)] and refines it by golden-section search, to SPEED_TOLERANCE in speed (the
   value is then within about (SPEED_TOLERANCE / zeta)^2 of the peak: 1e-6 relative for any
   damping ratio above 1e-5);
3. keeps, per quantity, the largest of the band edges and the refined maxima.

One routine serves a single rotor (``sizer analyze``, the sizing's verification) and a stack of
sampled rotors (``sizer uncertainty``): ``evaluate(rows, speeds)`` returns every quantity's
amplitude for sample ``rows[i]`` at ``speeds[i]``, and the searches of every (sample, quantity)
pair advance together, one evaluation of all pairs per step.

An undamped forward critical inside the band makes the maximum unbounded (linear theory): the
caller marks those samples (``unbounded``) and their maxima are +inf at that speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: golden ratio conjugate: the bracket shrinks by this factor per step
GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0
#: a refined maximum's speed is known to this fraction of itself
SPEED_TOLERANCE = 1e-8
#: steps of one search at most (from a bracket of the whole band to SPEED_TOLERANCE takes ~40)
MAX_STEPS = 80


@dataclass(frozen=True)
class BandMaxima:
    """Per quantity, the largest value over the band and the speed it occurs at.

    value, speed : {name: (S,)} [SI, rad/s]; value is +inf where the maximum is unbounded
    refined : number of (sample, quantity) local maxima refined by the search
    """

    value: dict
    speed: dict
    refined: int


def golden_maximum(evaluate, rows, names, lo, hi):
    """Golden-section search for the maximum of quantity ``names[i]`` of sample ``rows[i]`` in
    [lo[i], hi[i]], all searches a step at a time together. Returns (value, speed) arrays."""
    rows, names = np.asarray(rows), list(names)
    a, b = np.array(lo, dtype=float), np.array(hi, dtype=float)
    c, d = b - GOLDEN * (b - a), a + GOLDEN * (b - a)

    def pick(sel, speeds):
        idx = np.nonzero(sel)[0]
        out = evaluate(rows[idx], speeds[idx])
        values = np.full(rows.size, np.nan)
        values[idx] = [out[names[i]][j] for j, i in enumerate(idx)]
        return values

    everyone = np.ones(rows.size, dtype=bool)
    fc, fd = pick(everyone, c), pick(everyone, d)
    for _ in range(MAX_STEPS):
        active = (b - a) > SPEED_TOLERANCE * np.abs(b)
        if not np.any(active):
            break
        left = active & (fc >= fd)          # the maximum lies in [a, d]
        right = active & ~(fc >= fd)        # ... in [c, b]
        b, a = np.where(left, d, b), np.where(right, c, a)
        c, d, fc, fd = (np.where(right, d, c), np.where(left, c, d), np.where(right, fd, fc),
                        np.where(left, fc, fd))
        c = np.where(left, b - GOLDEN * (b - a), c)
        d = np.where(right, a + GOLDEN * (b - a), d)
        f_new = pick(active, np.where(left, c, d))
        fc, fd = np.where(left, f_new, fc), np.where(right, f_new, fd)
    best_c = fc >= fd
    return np.where(best_c, fc, fd), np.where(best_c, c, d)


def bracketed_root(f, lo, hi, xtol):
    """A root of the scalar f in [lo, hi], where f changes sign, by the Illinois variant of regula
    falsi (superlinear, and it never leaves the bracket), to ``xtol`` in x. (scipy.optimize.brentq
    would do, at the price of importing scipy.optimize: most of a second.)"""
    a, b = float(lo), float(hi)
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if fa * fb > 0.0:
        raise ValueError("f has the same sign at both ends of the bracket")
    side = 0
    for _ in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if fc == 0.0 or abs(b - a) <= xtol:
            return c
        if fc * fb > 0.0:
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
        if abs(b - a) <= xtol:
            break
    return 0.5 * (a + b) if abs(b - a) > xtol else (a * fb - b * fa) / (fb - fa)


def band_maxima(evaluate, speeds, values, unbounded=None) -> BandMaxima:
    """The maximum of every quantity over the band (see the module docstring).

    Parameters
    ----------
    evaluate : (rows (R,) int, speeds (R,) rad/s) -> {name: (R,) amplitude}, for the refinement
    speeds : (S, G) evaluation speeds per sample, the band's edges among them; NaN entries are
        ignored (samples with fewer resonance speeds inside the band)
    values : {name: (S, G)} every quantity's amplitude at ``speeds``
    unbounded : optional (S,) speed of an undamped forward critical inside the band (NaN: none);
        those samples' maxima are +inf there
    """
    speeds = np.asarray(speeds, dtype=float)
    S, G = speeds.shape
    hit = np.zeros(S, dtype=bool) if unbounded is None else np.isfinite(np.asarray(unbounded, dtype=float))
    order = np.argsort(np.where(np.isfinite(speeds), speeds, np.inf), axis=1)
    grid = np.take_along_axis(speeds, order, axis=1)
    valid = np.isfinite(grid)
    value, speed = {}, {}
    pairs = []          # (sample, name, lo, hi)
    for name, v in values.items():
        v = np.take_along_axis(np.asarray(v, dtype=float).reshape(S, G), order, axis=1)
        v = np.where(valid, v, -np.inf)
        k = np.argmax(v, axis=1)
        value[name] = v[np.arange(S), k]
        speed[name] = grid[np.arange(S), k]
        interior = ((v[:, 1:-1] >= v[:, :-2]) & (v[:, 1:-1] >= v[:, 2:]) & valid[:, 2:] & valid[:, :-2]
                    & (grid[:, 2:] > grid[:, :-2]))
        for s, j in zip(*np.nonzero(interior & ~hit[:, None])):
            pairs.append((s, name, grid[s, j], grid[s, j + 2]))
    if pairs:
        found, at = golden_maximum(evaluate, np.array([p[0] for p in pairs]), [p[1] for p in pairs],
                                   [p[2] for p in pairs], [p[3] for p in pairs])
        for (s, name, _, _), f, w in zip(pairs, found, at):
            if f > value[name][s]:
                value[name][s], speed[name][s] = f, w
    if np.any(hit):
        for name in value:
            value[name] = np.where(hit, np.inf, value[name])
            speed[name] = np.where(hit, unbounded, speed[name])
    return BandMaxima(value, speed, len(pairs))
