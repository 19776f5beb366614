"""Uncertain inputs: Monte-Carlo percentiles, exceedance probabilities, global sensitivities
and robust sizing on the FE rotor (``sizer uncertainty``, ``sizer size --robust``).

See docs/uncertainty.md for the method.
"""

from .spec import UncertaintySpec, bind, load_uncertainty, uncertainty_from_dict

__all__ = ["UncertaintySpec", "bind", "load_uncertainty", "uncertainty_from_dict"]
