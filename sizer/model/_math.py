"""Elementary functions that work on numpy floats/arrays and on CasADi symbols.

The physics in :mod:`sizer.model` is written once with plain arithmetic; the few
non-arithmetic operations it needs go through these helpers so that the same
function body evaluates a float, a numpy array or a CasADi SX/MX expression.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*values) -> bool:
    """True when any argument is a CasADi SX/MX/DM object."""
    return any(isinstance(v, _CASADI_TYPES) for v in values)


def sqrt(x):
    """Square root; callers guarantee a non-negative argument."""
    return ca.sqrt(x) if is_symbolic(x) else np.sqrt(x)


def fabs(x):
    """Absolute value. Used only by the ``thesis`` convention, never inside the NLP."""
    return ca.fabs(x) if is_symbolic(x) else np.abs(x)


def tan(x):
    return ca.tan(x) if is_symbolic(x) else np.tan(x)


PI = float(np.pi)
