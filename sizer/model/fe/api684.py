"""API 684's amplification factor of a critical speed and API 617's separation margins."""

from __future__ import annotations

import numpy as np


def half_power_amplification(speeds, amplitude):
    """API 684's amplification factor from a sampled response curve: N_c / (N_2 - N_1), with N_1
    and N_2 the speeds either side of the peak N_c where the amplitude is peak / sqrt(2) (linear
    interpolation). Returns (AF, N_c, N_1, N_2), or (None, N_c, None, None) when the curve does not
    fall to half power on both sides within the speeds given."""
    speeds, amplitude = np.asarray(speeds, float), np.asarray(amplitude, float)
    k = int(np.argmax(amplitude))
    peak = amplitude[k]
    level = peak / np.sqrt(2.0)

    def crossing(indices):
        for i, j in zip(indices[:-1], indices[1:]):
            if amplitude[j] <= level <= amplitude[i]:
                f = (amplitude[i] - level) / (amplitude[i] - amplitude[j])
                return speeds[i] + f * (speeds[j] - speeds[i])
        return None

    n1 = crossing(list(range(k, -1, -1)))
    n2 = crossing(list(range(k, len(speeds))))
    if n1 is None or n2 is None or n2 <= n1:
        return None, float(speeds[k]), None, None
    return float(speeds[k] / (n2 - n1)), float(speeds[k]), float(n1), float(n2)


# API 617 8th ed. (2014), 4.8.2.10, as API RP 684 2nd ed. (2005) explains it: a critical speed of
# amplification factor AF >= 2.5 keeps a separation margin SM from the operating speed range of
#   below the range:  SM = 17 (1 - 1 / (AF - 1.5)) %, or 16 %, whichever is less,
#                     as a fraction of the minimum operating speed;
#   above the range:  SM = 10 + 17 (1 - 1 / (AF - 1.5)) %, or 26 %, whichever is less,
#                     as a fraction of the maximum continuous speed;
# below AF 2.5 the critical is critically damped and needs no margin.
API684_MIN_AMPLIFICATION = 2.5
API684_SLOPE = 0.17
API684_OFFSET = {"below": 0.0, "above": 0.10}
API684_CAP = {"below": 0.16, "above": 0.26}
API684_SIDES = tuple(API684_CAP)


def api684_margin_formula(amplification, side):
    """The uncapped margin of API 617 4.8.2.10, offset + 0.17 (1 - 1 / (AF - 1.5)) [-]. Arithmetic
    only: the sizing's row evaluates it on CasADi symbols (with AF = 1 / (2 zeta))."""
    return API684_OFFSET[side] + API684_SLOPE * (1.0 - 1.0 / (amplification - 1.5))


def api684_required_margin(amplification, side) -> float:
    """The separation margin API 617 4.8.2.10 requires of a critical speed with this amplification
    factor on this side of the operating range ("below" or "above"), as a fraction: none below AF
    2.5, otherwise the formula or the cap (16 % below, 26 % above), whichever is less. An undamped
    critical (AF None or inf) takes the cap."""
    if side not in API684_SIDES:
        raise ValueError(f"side must be one of {API684_SIDES}")
    af = float("inf") if amplification is None else float(amplification)
    if af < API684_MIN_AMPLIFICATION:
        return 0.0
    return float(min(api684_margin_formula(af, side), API684_CAP[side]))


def api684_actual_margin(critical_rad_s, low_rad_s, high_rad_s, side) -> float:
    """The critical's separation from the operating range [low, high], as API 617 measures it: a
    fraction of the minimum speed below the range, of the maximum continuous speed above it;
    negative when the critical lies inside the range."""
    if side == "below":
        return (low_rad_s - critical_rad_s) / low_rad_s
    return (critical_rad_s - high_rad_s) / high_rad_s
