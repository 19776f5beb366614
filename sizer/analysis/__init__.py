"""Analyses of one layout: the reduced (thesis) model and the finite-element rotor."""

from .fe import FEAnalysisResult, analyze_fe
from .reduced import (
    AnalysisResult,
    CampbellDiagram,
    CaseLoads,
    ResponseCurve,
    ShaftStress,
    analyze_parameters,
    with_design,
)
from .reduced import analyze as analyze_reduced

MODELS = ("fe", "reduced")


def analyze(architecture, convention: str | None = None, model: str | None = None, **fe_options):
    """Analyse a layout at its FBO speed.

    Parameters
    ----------
    architecture : a validated layout (:func:`sizer.load_architecture`)
    convention : "corrected" or "thesis" selects the reduced (thesis) model
    model : "fe" (default unless a convention is given) or "reduced"

    Returns
    -------
    FEAnalysisResult (fe) or AnalysisResult (reduced)
    """
    if model is None:
        model = "reduced" if convention is not None else "fe"
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}")
    if model == "reduced":
        return analyze_reduced(architecture, convention or "corrected")
    if convention is not None:
        raise ValueError("a convention belongs to the reduced model; the FE model has none")
    return analyze_fe(architecture, **fe_options)


__all__ = ["AnalysisResult", "CampbellDiagram", "CaseLoads", "FEAnalysisResult", "MODELS", "ResponseCurve",
           "ShaftStress", "analyze", "analyze_fe", "analyze_parameters", "analyze_reduced", "with_design"]
