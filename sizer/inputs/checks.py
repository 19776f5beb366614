"""Cross-checks between the keys of a layout file, shared by its two forms and the fan.

Each runs on floats and on a batch of samples (numpy arrays in the leaves, see
:mod:`sizer.uncertainty`): a batch passes when every sample does.
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import InputError

#: a name in a layout (segment, disk, bearing)
IDENT = re.compile(r"^[a-z][a-z0-9_]*$")


def check(condition, source, key, value, allowed):
    if isinstance(condition, np.ndarray):       # a batch of samples (sizer.uncertainty): every one
        condition = bool(condition.all())
    if not condition:
        raise InputError(source, key, value, allowed)


def check_bore(source, prefix, values, overrides=(), inner="inner_radius_m", outer="outer_radius_m"):
    """The bore inside the outer radius. The error names the outer radius when it is the one
    given with --set (or the one outside its class's range of a shaft), else the bore."""
    if values[inner] < values[outer]:
        return
    changed = set(dict(overrides))
    if f"{prefix}{outer}" in changed and f"{prefix}{inner}" not in changed:
        raise InputError(source, f"{prefix}{outer}", values[outer],
                         f"must be greater than {prefix}{inner} = {values[inner]:g} (the bore)")
    raise InputError(source, f"{prefix}{inner}", values[inner],
                     f"must be less than {prefix}{outer} = {values[outer]:g}")


#: the speeds a layout may give besides redline, each below it, and why
_BELOW_REDLINE = (
    ("windmill_speed_rad_s", ("the run-down after the release ends at the windmill speed (above redline it would "
                              "be a run-up)")),
    ("windmill_band_rad_s", "the damaged fan windmills after the shutdown, below redline"),
    ("idle_speed_rad_s", "ground idle is the low end of the operating range that redline tops"),
)


def check_speeds(source, rotor, overrides=()):
    """The windmill speed and band and the idle speed below the FBO speed. The error names redline
    when it is the one given with --set."""
    redline = rotor["operating_speed_rad_s"]
    changed = set(dict(overrides))
    for key, why in _BELOW_REDLINE:
        if key not in rotor:
            continue
        value = rotor[key]
        top = value[1] if key == "windmill_band_rad_s" else value
        if np.all(np.asarray(top) < redline):
            continue
        if "rotor.operating_speed_rad_s" in changed and f"rotor.{key}" not in changed:
            shown = f"[{value[0]:g}, {value[1]:g}]" if key == "windmill_band_rad_s" else f"{float(value):g}"
            raise InputError(source, "rotor.operating_speed_rad_s", redline, f"above rotor.{key} = {shown} rad/s: "
                             f"{why}")
        raise InputError(source, f"rotor.{key}", value, f"below the FBO speed rotor.operating_speed_rad_s = "
                         f"{float(redline):g} rad/s: {why}")

