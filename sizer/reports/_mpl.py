"""matplotlib for the figures: the Agg backend (no display; files only) and the atomic save."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (the backend is chosen before pyplot loads)

from ._atomic import atomic_path  # noqa: E402


def save_figure(fig, path, dpi=150):
    if path is None:
        return fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    plt.close(fig)
    return path
