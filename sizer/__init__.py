"""fbo-sizer: optimisation-driven sizing of turbofan LP-rotor architectures at fan blade-off.

Importing :mod:`sizer` loads numpy and CasADi only; matplotlib and openpyxl are
imported by the report functions that need them.

The FE sizing's KKT systems are small (about 1000 unknowns): IPOPT's MUMPS runs them 3x
quicker on one BLAS thread than on several (whose spinning shows as system time), so one
thread is the default unless the environment sets another.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from .analysis import AnalysisResult, analyze, analyze_parameters
from .architecture import Architecture, load_architecture
from .errors import InputError

__version__ = "0.1.0"

__all__ = ["AnalysisResult", "Architecture", "InputError", "analyze", "analyze_parameters",
           "load_architecture", "__version__"]
