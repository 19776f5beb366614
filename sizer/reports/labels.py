"""Names and units a reader sees for the keys of the JSON: every report (the text tables, the
workbooks, the figures) labels a response quantity or a design variable through this module,
so that one quantity has one name everywhere and its unit sits in a unit column, never in the
name (``bearing_rear_stiffness_N_per_m`` reads "rear bearing stiffness", in MN/m). A limited
quantity's name and unit are its declaration's in :mod:`sizer.quantities`.
"""

from __future__ import annotations

import re

from ..quantities import TABLES
from ..quantities import active as active_quantities
from ..units import display

#: names of the keys that are not limited quantities (those come from :mod:`sizer.quantities`); the
#: spring force comes before the registry, whose bearing force grammar would read its name as a bearing's
_BEFORE_REGISTRY = ((re.compile(r"bearing_(.+)_spring_N"), "{} bearing spring force", "N"),)
_PATTERNS = (
    (re.compile(r"bearing_(.+)_stiffness_N_per_m"), "{} bearing stiffness", "N/m"),
    (re.compile(r"bearing_(.+)_damping_Ns_per_m"), "{} bearing damping", "N s/m"),
    (re.compile(r"(.+)_outer_radius_m"), "{} outer radius", "m"),
    (re.compile(r"(.+)_inner_radius_m"), "{} inner radius", "m"),
    (re.compile(r"(.+)_wall_m"), "{} wall", "m"),
    (re.compile(r"(.+)_length_m"), "{} length", "m"),
)
_FIXED = {"bearing_span_m": ("bearing span", "m")}
_SUFFIX_UNITS = (("_N_per_m", "N/m"), ("_Ns_per_m", "N s/m"), ("_Pa", "Pa"), ("_rad_s", "rad/s"), ("_rad", "rad"),
                 ("_kg", "kg"), ("_N", "N"), ("_m", "m"))


def _match(patterns, key):
    for pattern, words, unit in patterns:
        m = pattern.fullmatch(key)
        if m:
            return words.format(m.group(1)), unit
    return None


def _parse(key: str) -> tuple[str, str]:
    if key in _FIXED:
        return _FIXED[key]
    found = _match(_BEFORE_REGISTRY, key)
    if found:
        return found
    for table in TABLES:
        q, subject = active_quantities().find(key, table)
        if q is not None:
            return q.label_of(subject), q.unit
    found = _match(_PATTERNS, key)
    if found:
        return found
    for suffix, unit in _SUFFIX_UNITS:
        if key.endswith(suffix):
            return key[:-len(suffix)].replace("_", " "), unit
    return key.replace("_", " "), "-"


def label(key: str) -> str:
    """The reader's name of a key (``bearing_front_N`` -> "front bearing force"); no unit in it."""
    return _parse(key)[0]


def si_unit(key: str) -> str:
    """The SI unit a key's name ends in (``_N_per_m`` -> "N/m")."""
    return _parse(key)[1]


def unit(key: str) -> tuple[str, float]:
    """The display unit of a key and the factor from SI to it (``bearing_front_N`` -> ("kN", 1e-3))."""
    factor, shown = display(1.0, si_unit(key))
    return shown, factor
