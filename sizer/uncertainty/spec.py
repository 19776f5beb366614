"""Uncertainty files (``uncertainty/*.toml``): which inputs are uncertain, how, and how correlated.

The file is read and validated by :mod:`.spec_file` (its format is described there) and its keys
are checked against a layout and a constraint set by :mod:`.binding`; their public names are
importable from here.
"""

from .binding import FIXED_LAYOUT_KEYS, BoundInput, BoundSpec, bind, split_key, tree_get, tree_set
from .spec_file import (
    MIN_CORRELATION_EIGENVALUE,
    Correlation,
    UncertainInput,
    UncertaintySpec,
    load_uncertainty,
    normal_correlation,
    uncertainty_from_dict,
)

__all__ = [
    "FIXED_LAYOUT_KEYS", "MIN_CORRELATION_EIGENVALUE", "BoundInput", "BoundSpec", "Correlation", "UncertainInput",
    "UncertaintySpec", "bind", "load_uncertainty", "normal_correlation", "split_key", "tree_get", "tree_set",
    "uncertainty_from_dict",
]
