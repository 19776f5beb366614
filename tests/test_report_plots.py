"""The matplotlib Campbell and response figures (Agg): the zoom panel's limits and the note
that names criticals beyond a panel's range (issue 10, "Workbook and plots").

Cheap: FE ``analyze`` and the reduced analysis of the shipped NSA-1HPT layout; the figures
are made in memory and closed.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from sizer.analysis import analyze  # noqa: E402
from sizer.architecture import load_architecture  # noqa: E402
from sizer.reports.figures import campbell_figure, response_figure  # noqa: E402

LAYOUT = "architectures/nsa_1hpt.toml"


@pytest.fixture(scope="module")
def arch(repo_root):
    return load_architecture(repo_root / LAYOUT)


def _panels(fig):
    """The figure's main axes (secondary rpm axes are children, not listed)."""
    return [ax for ax in fig.axes if ax.get_title()]


def _notes(ax):
    return [t.get_text() for t in ax.texts if "above the plot" in t.get_text()]


def _listed(note):
    """The speeds [rad/s] a note lists: '... above the plot: 759, 850 rad/s'."""
    return [float(x) for x in note.split(": ", 1)[1].removesuffix(" rad/s").split(", ")]


def test_fe_campbell_zoom_panel_and_off_plot_note(arch):
    a = analyze(arch, model="fe")
    fig = campbell_figure(a.campbell(points=41))
    try:
        full, zoom = _panels(fig)
        redline = a.operating_speed_rad_s
        assert zoom.get_xlim() == pytest.approx((0.0, 1.2 * redline), rel=1e-12)
        assert zoom.get_ylim() == pytest.approx((0.0, 1.2 * redline), rel=1e-12)
        assert full.get_xlim() == pytest.approx((0.0, a.ceiling_rad_s), rel=1e-12)
        off = [c.speed_rad_s for c in a.critical_speeds if c.speed_rad_s > 1.2 * redline]
        on = [c.speed_rad_s for c in a.critical_speeds if c.speed_rad_s <= 1.2 * redline]
        assert off and on, "NSA-1HPT has criticals both inside and beyond 1.2 x redline"
        (note,) = _notes(zoom)
        assert _listed(note) == pytest.approx(off, abs=0.5)
        assert not _notes(full)   # every critical lies below the ceiling, the full panel's top
    finally:
        plt.close(fig)


def test_fe_response_off_plot_note(arch):
    a = analyze(arch, model="fe")
    curve = a.unbalance_response(points=60)
    fig = response_figure(curve)
    try:
        top = curve.speeds_rad_s[-1]
        off = [c for c in curve.critical_speeds_rad_s if c > top]
        notes = [n for ax in fig.axes for n in _notes(ax)]
        assert off and len(notes) == 1
        assert _listed(notes[0]) == pytest.approx(off, abs=0.5)
    finally:
        plt.close(fig)


def test_reduced_campbell_zoom_panel_and_off_plot_note(arch):
    a = analyze(arch, "corrected", model="reduced")
    d = a.campbell(points=61)
    fig = campbell_figure(d)
    try:
        full, zoom = _panels(fig)
        redline = a.operating_speed_rad_s
        assert zoom.get_xlim() == pytest.approx((0.0, 1.2 * redline), rel=1e-12)
        assert zoom.get_ylim() == pytest.approx((0.0, 1.2 * redline), rel=1e-12)
        off = sorted(c for c in [*d.critical_speeds_rad_s, *d.backward_critical_speeds_rad_s] if c > 1.2 * redline)
        assert off, "the reduced NSA-1HPT has a backward critical above 1.2 x redline"
        for ax in (full, zoom):
            (note,) = _notes(ax)
            assert _listed(note) == pytest.approx(off, abs=0.5)
    finally:
        plt.close(fig)


def test_no_note_when_every_critical_is_on_the_plot(arch):
    a = analyze(arch, model="fe")
    fig = campbell_figure(a.campbell(points=41))
    full = _panels(fig)[0]
    plt.close(fig)
    assert not _notes(full)
    fig = response_figure(a.unbalance_response(max_speed_rad_s=1.05 * a.ceiling_rad_s, points=60))
    try:
        assert not [n for ax in fig.axes for n in _notes(ax)]
    finally:
        plt.close(fig)


def test_fe_plots_of_an_analysis_draw_its_windmill_band(arch):
    """`sizer analyze --plots` draws the band the analysis evaluated (the layout's)."""
    a = analyze(arch, model="fe")
    lo, hi = a.windmill.band_rad_s
    label = f"windmill band {lo:.0f}-{hi:.0f} rad/s"
    for fig in (campbell_figure(a.campbell(points=41)), response_figure(a.unbalance_response(points=60))):
        try:
            for ax in _panels(fig) or fig.axes[:1]:
                assert label in ax.get_legend_handles_labels()[1], ax.get_title()
        finally:
            plt.close(fig)


@pytest.mark.parametrize("layout", ["architectures/coupled/nsa_2hpt_on_pylon.toml",
                                    "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml"])
def test_mode_shapes_of_a_rotor_on_its_casing(repo_root, tmp_path, layout):
    """On the coupled engine a mode carries the casing's DOFs after the rotor's (and, with supports per
    direction, the doubled form's second half): the figure draws the rotor's nodes only -- one point a
    node, the mode's own rotor translations (isotropic), or its orbit's semi-axis in the mode's plane.
    For a real mode z = (a, b) of the doubled pencil the orbit is r(t) = a e^{i w t} + b e^{-i w t}:
    x = a + b at t = 0 and y = a - b a quarter period later (each per node)."""
    from sizer.reports.plots import _translations, plot_mode_shapes

    a = analyze(load_architecture(repo_root / layout).on_structure(), model="fe")
    rotor = a.rotor
    n = rotor.rotor_dof_count
    for c in a.critical_speeds:
        shape = _translations(rotor, c.mode)
        assert shape.shape == (rotor.node_count,)
        mode = np.asarray(c.mode)
        if not rotor.forward_backward:
            np.testing.assert_array_equal(shape, mode[:n:2])
        else:
            half = mode.size // 2
            fwd, bwd = mode[:n:2], mode[half:half + n:2]
            x, y = fwd + bwd, fwd - bwd
            expected = x if np.linalg.norm(x) >= np.linalg.norm(y) else y
            np.testing.assert_allclose(shape, expected, rtol=0, atol=0)
    out = plot_mode_shapes(a, tmp_path / "modes.png")
    assert (tmp_path / "modes.png").stat().st_size > 10_000, out
