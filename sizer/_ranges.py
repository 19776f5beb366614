"""The physical and typical ranges of the input quantity classes, and the input warnings.

One table for every input file (layouts, constraint sets, uncertainty files); a schema field names
its class with ``Field(quantity=...)`` (:mod:`sizer._schema`).
"""

from __future__ import annotations

import contextlib
import contextvars

from .errors import InputWarning

#: The physical range of each quantity class [SI, inclusive]: (lowest, highest, unit, what).
#: Wide enough for any turbofan LP rotor, from a business-jet engine to the largest fan, with
#: an order of magnitude to spare; a unit slip (mm for m, GPa for Pa), a typo or an absurd
#: number (1e308, 5e-324) is exit 2 here instead of an overflow or a NaN in the model. One
#: table for every input file; a field names its class with ``Field(quantity=...)``.
QUANTITY_RANGES = {
    "length": (1e-4, 100.0, "m", "a length"),
    "offset": (-100.0, 100.0, "m", "an axial distance or offset"),
    "radius": (1e-3, 10.0, "m", "a shaft or hub radius"),
    "bore": (0.0, 10.0, "m", "a bore radius"),
    "clearance": (1e-7, 10.0, "m", "a deflection, orbit or wall limit"),
    "angle": (1e-7, 3.2, "rad", "a tilt"),
    "mass": (1e-3, 1e5, "kg", "a mass"),
    "inertia": (1e-6, 1e5, "kg m^2", "a mass moment of inertia"),
    "modulus": (1e9, 1e12, "Pa", "a Young's modulus"),
    "density": (100.0, 3e4, "kg/m^3", "a density"),
    "stress": (1e5, 1e11, "Pa", "an allowable stress"),
    "stiffness": (1e3, 1e12, "N/m", "a support stiffness"),
    "damping": (0.0, 1e8, "N s/m", "a damping coefficient"),
    # the engine around the rotor ([structure]): mounts and housings reach 1e16 N/m so that a limit
    # test can make them "infinitely stiff" (1e15, seven decades above a bearing); cross-coupled
    # terms (kxy, cxy) are signed
    "mount_stiffness": (1e3, 1e16, "N/m", "a mount, housing or pylon stiffness"),
    "cross_stiffness": (-1e16, 1e16, "N/m", "a cross-coupled stiffness"),
    "cross_damping": (-1e8, 1e8, "N s/m", "a cross-coupled damping coefficient"),
    "structure_mass": (0.0, 1e6, "kg", "a structural mass"),
    "structure_inertia": (0.0, 1e7, "kg m^2", "a structural moment of inertia"),
    "speed": (1.0, 1e5, "rad/s", "a rotational speed"),
    "torque": (0.0, 1e8, "N m", "a shaft torque"),
    "force": (0.0, 1e10, "N", "a force"),
    "force_limit": (1e-3, 1e10, "N", "a load limit"),
    "gravity": (0.1, 100.0, "m/s^2", "an acceleration of gravity"),
    "time": (1e-4, 1e5, "s", "a time"),
    "ratio": (1e-4, 100.0, "-", "a ratio"),
    "count": (1, 1000, "-", "a count"),
}


#: The typical range of each quantity class [SI, inclusive] beside its hard limits above: what
#: engines use. A value outside it is allowed -- it is used as given -- but is more often a unit
#: slip than a design, so the command line warns (one line on stderr, ``--no-warnings`` hides it).
#: Each entry: (lowest, highest, the likely slip below, the likely slip above); a slip is None where
#: no common unit lands there. Zero is never warned where the class allows it (a solid shaft, no
#: damper, no thrust). Every shipped layout and constraint set lies inside these ranges (tested).
TYPICAL = {
    # hub recesses of a few mm up to the largest fan's 3.4 m diameter and a 5 m engine; a length
    # in mm lands above 10 m (1630 for 1.63 m)
    "length": (1e-3, 10.0, None, "mm"),
    # signed distances along an engine at most a few metres long
    "offset": (-10.0, 10.0, "mm", "mm"),
    # LP shafts and fan cones are 30-250 mm in radius; a radius in mm lands above 1 m
    "radius": (5e-3, 1.0, None, "mm"),
    "bore": (1e-3, 1.0, None, "mm"),
    # bearing room, orbits and gauges from 10 um to a 0.5 m fan orbit (the shipped sets: 3.5-140
    # mm); a deflection limit in mm lands above 0.5 m (4.6 for 4.6 mm)
    "clearance": (1e-5, 0.5, None, "mm"),
    # tilt limits are mrad to a few degrees; half a radian is 29 degrees
    "angle": (1e-4, 0.5, None, "degrees"),
    # a business-jet fan blade of 50 g to the 10 t of the largest engine; grams land above 20 t
    "mass": (0.05, 2e4, "t", "g"),
    # small disks of 1e-3 kg m^2 to the 2000 kg m^2 of a 3.4 m fan
    "inertia": (1e-3, 2e3, None, "g m^2 or kg cm^2"),
    # shaft and hub metals: magnesium (45 GPa) to tungsten (410 GPa); carbon-fibre shafts 100-150 GPa
    "modulus": (4e10, 4.5e11, None, None),
    # carbon fibre (1550 kg/m^3) to tungsten (19300); lb/ft^3 lands at 100-1000
    "density": (1e3, 2e4, "lb/ft^3", None),
    # allowable stresses of shaft alloys: aluminium at 100 MPa to maraging steel at 3 GPa; psi
    # lands below 1e8 (230e3 psi for 1.6 GPa)
    "stress": (1e8, 3e9, "psi", None),
    # squeeze-film supports of small engines (5e6 N/m) to stiff rolling-element housings (5e9); the
    # NSA supports are 1.1e8 after the fuse and 3.3e8 intact; N/mm or kN/m land 1000 x lower
    "stiffness": (5e6, 5e9, "N/mm or kN/m", None),
    # squeeze-film dampers give 1e4-5e5 N s/m (Vance, Rotordynamics of Turbomachinery, ch. 6);
    # N s/mm lands 1000 x lower
    "damping": (1e3, 5e6, "N s/mm", None),
    # engine mounts of wing-mounted turbofans are 1e6-1e8 N/m per direction (engine-on-pylon
    # modes of 3-20 Hz); housings 1e8-1e10; N/mm or kN/m land 1000 x lower, "rigid" stand-ins above
    "mount_stiffness": (1e5, 1e11, "N/mm or kN/m", "a stand-in for rigid"),
    # cross-coupling (fluid-film bearings, seals) is at most about the direct stiffness
    "cross_stiffness": (-5e9, 5e9, None, None),
    "cross_damping": (-5e6, 5e6, None, None),
    # a casing, pylon or housing of 1 kg to 50 t; grams land above
    "structure_mass": (1.0, 5e4, "t", "g"),
    "structure_inertia": (1e-3, 5e4, None, "g m^2 or kg cm^2"),
    # windmilling at 10 rad/s to a small fan's redline at 3000 rad/s (28,600 rpm); a speed in rpm
    # lands above (4287 for 448.9 rad/s)
    "speed": (10.0, 3e3, None, "rpm"),
    # LP-shaft torque: 100 N m (a small engine at idle) to 1 MN m (the largest fan at take-off);
    # kN m lands below (33.4 for 33.4 kN m)
    "torque": (1e2, 1e6, "kN m", None),
    # net thrust of 1 kN to the 1 MN of the largest engines; kN lands below
    "force": (1e3, 1e6, "kN", None),
    # load limits and fuse ratings of 1 kN to 100 MN; a limit in kN lands below (650 for 650 kN)
    "force_limit": (1e3, 1e8, "kN", None),
    # sea-level gravity is 9.78-9.83 m/s^2; 1 is in g and 32.2 in ft/s^2
    "gravity": (9.7, 9.9, "g", "ft/s^2"),
    # run-down time constants of 10 ms to the 600 s an event may last; milliseconds land above
    "time": (1e-2, 600.0, None, "ms"),
    # fractions of redline, damping ratios and knock-downs; a percentage lands above 5 (45 for 0.45)
    "ratio": (1e-3, 5.0, None, "percent"),
    # fans have 16-40 airfoils and lose one or two
    "count": (1, 100, None, None),
}


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _g(x) -> str:
    return f"{x:g}"


_found_warnings: contextvars.ContextVar = contextvars.ContextVar("sizer_input_warnings", default=None)


@contextlib.contextmanager
def collecting_warnings():
    """``with collecting_warnings() as found:`` every :class:`~sizer.errors.InputWarning` that
    validation meets inside the block is appended to ``found`` (nothing is printed here)."""
    found: list = []
    token = _found_warnings.set(found)
    try:
        yield found
    finally:
        _found_warnings.reset(token)


def note_warning(warning) -> None:
    """Record a warning with the innermost :func:`collecting_warnings`, if any."""
    found = _found_warnings.get()
    if found is not None:
        found.append(warning)


def typical_warning(source, key, value, quantity: str):
    """An :class:`~sizer.errors.InputWarning` when ``value`` is outside the typical range of its
    quantity class (:data:`TYPICAL`), else None."""
    if quantity not in TYPICAL or not _is_number(value):
        return None
    lo, hi, slip_low, slip_high = TYPICAL[quantity]
    hard_lo, _, si_unit, what = QUANTITY_RANGES[quantity]
    if value == 0 and hard_lo <= 0:
        return None
    if lo <= value <= hi:
        return None
    slip = slip_low if value < lo else slip_high
    unit_text = "" if si_unit == "-" else f" {si_unit}"
    typical = f"a typical {what.split(' ', 1)[1]} is {lo:g} to {hi:g}{unit_text}"
    said = f"{value:g}{unit_text} looks like {slip}" if slip else f"{value:g}{unit_text} is outside the typical range"
    return InputWarning(source, key, value, f"{said}: {typical}; used as given (--no-warnings hides this)")
