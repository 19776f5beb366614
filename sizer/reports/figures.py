"""The figures of an analysis, drawn here on the reports side: the analysis results carry their
numbers and no plotting, and this module reads them without importing the analysis.

>>> from sizer import analyze, load_architecture
>>> from sizer.reports.figures import campbell_figure
>>> campbell_figure(analyze(load_architecture("architectures/nsa_1hpt.toml")).campbell(), "campbell.png")
"""

from __future__ import annotations

from . import plots


def campbell_figure(diagram, path=None):
    """The Campbell diagram of an FE (:class:`~sizer.analysis.fe.FECampbellDiagram`) or a reduced
    (:class:`~sizer.analysis.reduced.CampbellDiagram`, whose four whirl branches are
    ``whirl_rad_s``) analysis; saved to ``path`` if given."""
    draw = plots.plot_campbell if hasattr(diagram, "whirl_rad_s") else plots.plot_fe_campbell
    return draw(diagram, path)


def response_figure(curve, path=None):
    """The unbalance response of an FE (:class:`~sizer.analysis.fe.FEResponseCurve`) or a reduced
    (:class:`~sizer.analysis.reduced.ResponseCurve`, whose fan response is ``displacement_m``)
    analysis; saved to ``path`` if given."""
    draw = plots.plot_response if hasattr(curve, "displacement_m") else plots.plot_fe_response
    return draw(curve, path)


def analysis_figures(analysis, paths: dict) -> None:
    """``paths["campbell"]`` and ``paths["response"]`` of an analysis and, when ``paths`` has them
    (the FE rotor), ``paths["modes"]`` (the mode shapes) and ``paths["bending_moment"]``."""
    campbell_figure(analysis.campbell(), paths["campbell"])
    response_figure(analysis.unbalance_response(), paths["response"])
    if "modes" in paths:
        plots.plot_mode_shapes(analysis, paths["modes"])
        plots.plot_bending_moment(analysis, paths["bending_moment"])
