"""Matplotlib figures: Campbell diagram and unbalance response (thesis figs. 33-38)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..units import RAD_S_TO_RPM  # noqa: E402
from ._atomic import atomic_path  # noqa: E402

_FORWARD = ("tab:red", "tab:orange")
_BACKWARD = ("tab:blue", "tab:cyan")


def _rpm_axis(ax):
    top = ax.secondary_xaxis("top", functions=(lambda w: w * RAD_S_TO_RPM, lambda n: n / RAD_S_TO_RPM))
    top.set_xlabel("spin speed [rpm]")


def _save(fig, path):
    if path is None:
        return fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    plt.close(fig)
    return path


def _campbell_axes(ax, diagram, ymax, annotate):
    w = diagram.speeds_rad_s
    lam = diagram.whirl_rad_s
    ax.plot(w, lam[:, 0], color=_FORWARD[0], lw=2, label="forward whirl, upper ($\\to \\omega J_p/J_t$)")
    ax.plot(w, lam[:, 1], color=_FORWARD[1], lw=2, label="forward whirl, lower")
    ax.plot(w, -lam[:, 2], color=_BACKWARD[0], lw=2, ls="--", label="backward whirl, lower")
    ax.plot(w, -lam[:, 3], color=_BACKWARD[1], lw=2, ls="--", label="backward whirl, upper")
    ax.plot(w, w, color="k", lw=1, ls=":", label="1x (synchronous) line")
    top = w[-1]
    for i, wc in enumerate(c for c in diagram.critical_speeds_rad_s if c <= top):
        ax.plot([wc], [wc], "o", ms=9, mfc="none", mec="tab:red", mew=2,
                label="forward critical speed" if i == 0 else None)
        if annotate:
            ax.annotate(f"{wc:.1f} rad/s\n({wc * RAD_S_TO_RPM:.0f} rpm)", (wc, wc), textcoords="offset points",
                        xytext=(10, -30), color="tab:red")
    for i, wc in enumerate(c for c in diagram.backward_critical_speeds_rad_s if c <= top):
        ax.plot([wc], [wc], "s", ms=8, mfc="none", mec="tab:blue", mew=2,
                label="backward critical speed" if i == 0 else None)
        if annotate:
            ax.annotate(f"{wc:.1f} rad/s", (wc, wc), textcoords="offset points", xytext=(-60, 10),
                        color="tab:blue")
    ax.axvline(diagram.operating_speed_rad_s, color="tab:green", lw=1.5,
               label=f"operating speed {diagram.operating_speed_rad_s:.1f} rad/s")
    ax.set_ylim(0, ymax)
    ax.set_xlim(0, top)
    ax.set_xlabel("spin speed $\\omega$ [rad/s]")
    ax.set_ylabel("whirl frequency $|\\lambda|$ [rad/s]")
    ax.grid(True, alpha=0.3)
    _rpm_axis(ax)


def plot_campbell(diagram, path=None):
    """Campbell diagram: the four whirl branches of eq. 115 as whirl-frequency magnitudes,
    forward solid and backward dashed, with the 1x line, the forward and backward
    synchronous critical speeds and the operating speed marked. Left: every branch;
    right: the same diagram zoomed on the 1x line."""
    fig, (full, zoom) = plt.subplots(1, 2, figsize=(13, 5.8), constrained_layout=True)
    lam = diagram.whirl_rad_s
    top = diagram.speeds_rad_s[-1]
    _campbell_axes(full, diagram, 1.05 * float(np.max(np.abs(lam))), annotate=False)
    full.set_title("all four whirl branches")
    _campbell_axes(zoom, diagram, 1.25 * top, annotate=True)
    zoom.set_title("zoom on the 1x line")
    handles, labels = full.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=9)
    fig.suptitle(f"Campbell diagram, {diagram.architecture} (post-fuse rotor, eq. 115)")
    return _save(fig, path)


def plot_response(curve, path=None):
    """Unbalance response: |r0|, |phi0| (eqs. 119-120) and |F_dyn| (eq. 122) against
    spin speed on log axes, the critical speed(s) and the operating speed marked."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True, constrained_layout=True)
    w = curve.speeds_rad_s
    series = [
        (np.abs(curve.displacement_m) * 1e3, "fan displacement $|r_0|$ [mm]", "tab:blue"),
        (np.abs(curve.tilt_rad) * 1e3, "fan tilt $|\\varphi_0|$ [mrad]", "tab:purple"),
        (np.abs(curve.dynamic_force_N) / 1e3, "dynamic unbalance force [kN]", "tab:red"),
    ]
    for ax, (values, label, color) in zip(axes, series):
        ax.semilogy(w, values, color=color, lw=1.8, label=label.split(" [")[0])
        for i, wc in enumerate(curve.critical_speeds_rad_s):
            if wc <= w[-1]:
                ax.axvline(wc, color="tab:red", ls="--", lw=1,
                           label=f"critical speed {wc:.1f} rad/s" if i == 0 else None)
        ax.axvline(curve.operating_speed_rad_s, color="tab:green", lw=1.5,
                   label=f"operating speed {curve.operating_speed_rad_s:.1f} rad/s")
        finite = values[np.isfinite(values) & (values > 0)]
        if finite.size:
            ax.set_ylim(max(finite.min(), np.percentile(finite, 1)) / 2, np.percentile(finite, 99) * 5)
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("spin speed $\\omega$ [rad/s]")
    axes[-1].set_xlim(0, w[-1])
    axes[0].set_title(f"Unbalance response, {curve.architecture} ({curve.convention} convention)")
    _rpm_axis(axes[0])
    return _save(fig, path)
