"""Uncertain inputs: Monte-Carlo percentiles, exceedance probabilities, global sensitivities
and robust sizing on the FE rotor (``sizer uncertainty``, ``sizer size --robust``).

See docs/uncertainty.md for the method.
"""

__all__ = ["UncertaintySpec", "bind", "load_uncertainty", "uncertainty_from_dict"]


def __getattr__(name):
    # on first use: importing a module of this package does not load SciPy
    if name in __all__:
        from . import spec
        return getattr(spec, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
