"""fbo-sizer: optimisation-driven sizing of turbofan LP-rotor architectures at fan blade-off.

Importing :mod:`sizer` loads numpy and CasADi only; matplotlib and openpyxl are
imported by the report functions that need them.
"""

from .analysis import AnalysisResult, analyze, analyze_parameters
from .architecture import Architecture, load_architecture
from .errors import InputError

__version__ = "0.1.0"

__all__ = ["AnalysisResult", "Architecture", "InputError", "analyze", "analyze_parameters",
           "load_architecture", "__version__"]
