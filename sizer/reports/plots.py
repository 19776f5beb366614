"""Matplotlib figures: Campbell diagram and unbalance response (thesis figs. 33-38), the FE
rotor's figures and the blade-off transient. The rotor drawing is :mod:`.rotor_drawing`."""

from __future__ import annotations

import numpy as np

from ..units import RAD_S_TO_RPM, rpm
from . import palette
from ._mpl import plt, save_figure
from .labels import label as quantity_label
from .rotor_drawing import plot_rotor, rotor_sizes, sizing_rotor_panels

# the rotor drawing lives in rotor_drawing; callers import its names from here as well
__all__ = ["plot_bending_moment", "plot_campbell", "plot_fe_campbell", "plot_fe_response", "plot_mode_shapes",
           "plot_response", "plot_rotor", "plot_transient", "rotor_sizes", "sizing_rotor_panels"]

_C = palette.mpl
CRITICAL, REDLINE, BAND, SYNCHRONOUS = (_C(palette.CRITICAL), _C(palette.REDLINE), _C(palette.WINDMILL_BAND),
                                        _C(palette.SYNCHRONOUS))


def _rpm_axis(ax):
    top = ax.secondary_xaxis("top", functions=(lambda w: w * RAD_S_TO_RPM, lambda n: n / RAD_S_TO_RPM))
    top.set_xlabel("spin speed [rpm]")


def _campbell_axes(ax, diagram, ymax, annotate, top=None):
    w = diagram.speeds_rad_s
    lam = diagram.whirl_rad_s
    top = w[-1] if top is None else top
    ax.plot(w, lam[:, 0], color=_C(palette.mode(2)), lw=2, label="forward whirl, upper ($\\to \\omega J_p/J_t$)")
    ax.plot(w, lam[:, 1], color=_C(palette.mode(1)), lw=2, label="forward whirl, lower")
    ax.plot(w, -lam[:, 2], color=_C(palette.mode(1)), lw=2, ls="--", label="backward whirl, lower")
    ax.plot(w, -lam[:, 3], color=_C(palette.mode(2)), lw=2, ls="--", label="backward whirl, upper")
    ax.plot(w, w, color=SYNCHRONOUS, lw=1, ls=":", label="1x (synchronous) line")
    for i, wc in enumerate(c for c in diagram.critical_speeds_rad_s if c <= top):
        ax.plot([wc], [wc], "o", ms=9, mfc="none", mec=CRITICAL, mew=2,
                label="forward critical speed" if i == 0 else None)
        if annotate:
            ax.annotate(f"{wc:.1f} rad/s\n({wc * RAD_S_TO_RPM:.0f} rpm)", (wc, wc), textcoords="offset points",
                        xytext=(10, -30), color=CRITICAL)
    for i, wc in enumerate(c for c in diagram.backward_critical_speeds_rad_s if c <= top):
        ax.plot([wc], [wc], "s", ms=8, mfc="none", mec=CRITICAL, mew=2,
                label="backward critical speed" if i == 0 else None)
        if annotate:
            ax.annotate(f"{wc:.1f} rad/s", (wc, wc), textcoords="offset points", xytext=(-60, 10),
                        color=CRITICAL)
    ax.axvline(diagram.operating_speed_rad_s, color=REDLINE, lw=1.5,
               label=f"operating speed {diagram.operating_speed_rad_s:.1f} rad/s")
    _off_plot_note(ax, sorted([*diagram.critical_speeds_rad_s, *diagram.backward_critical_speeds_rad_s]), top)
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
    right: the same diagram zoomed on the 1x line, 0 .. 1.2 x the operating speed on both
    axes. Critical speeds beyond a panel's range are listed in a note on it."""
    fig, (full, zoom) = plt.subplots(1, 2, figsize=(13, 5.8), constrained_layout=True)
    lam = diagram.whirl_rad_s
    top = min(1.2 * diagram.operating_speed_rad_s, diagram.speeds_rad_s[-1])
    _campbell_axes(full, diagram, 1.05 * float(np.max(np.abs(lam))), annotate=False)
    full.set_title("all four whirl branches")
    _campbell_axes(zoom, diagram, top, annotate=True, top=top)
    zoom.set_title("zoom on the 1x line: 0 to 1.2 x the operating speed")
    handles, labels = full.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=9)
    fig.suptitle(f"Campbell diagram, {diagram.architecture} (post-fuse rotor, eq. 115)")
    return save_figure(fig, path)


def plot_response(curve, path=None):
    """Unbalance response: |r0|, |phi0| (eqs. 119-120) and |F_dyn| (eq. 122) against
    spin speed on log axes, the critical speed(s) and the operating speed marked."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True, constrained_layout=True)
    w = curve.speeds_rad_s
    series = [
        (np.abs(curve.displacement_m) * 1e3, "fan displacement $|r_0|$ [mm]", _C(palette.FAN)),
        (np.abs(curve.tilt_rad) * 1e3, "fan tilt $|\\varphi_0|$ [mrad]", _C(palette.FAN)),
        (np.abs(curve.dynamic_force_N) / 1e3, "dynamic unbalance force [kN]", _C(palette.UNBALANCE)),
    ]
    for ax, (values, label, color) in zip(axes, series):
        ax.semilogy(w, values, color=color, lw=1.8, label=label.split(" [")[0])
        for i, wc in enumerate(curve.critical_speeds_rad_s):
            if wc <= w[-1]:
                ax.axvline(wc, color=CRITICAL, ls="--", lw=1,
                           label=f"critical speed {wc:.1f} rad/s" if i == 0 else None)
        ax.axvline(curve.operating_speed_rad_s, color=REDLINE, lw=1.5,
                   label=f"operating speed {curve.operating_speed_rad_s:.1f} rad/s")
        finite = values[np.isfinite(values) & (values > 0)]
        if finite.size:
            ax.set_ylim(max(finite.min(), np.percentile(finite, 1)) / 2, np.percentile(finite, 99) * 5)
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    _off_plot_note(axes[-1], curve.critical_speeds_rad_s, w[-1])
    axes[-1].set_xlabel("spin speed $\\omega$ [rad/s]")
    axes[-1].set_xlim(0, w[-1])
    axes[0].set_title(f"Unbalance response, {curve.architecture} ({curve.convention} convention)")
    _rpm_axis(axes[0])
    return save_figure(fig, path)


# ------------------------------------------------------------------------------ FE rotor figures
def _mark_band(ax, band, vertical=True):
    if band is None:
        return
    lo, hi = band
    (ax.axvspan if vertical else ax.axhspan)(lo, hi, color=BAND, alpha=0.15,
                                             label=f"windmill band {lo:.0f}-{hi:.0f} rad/s")


def _off_plot_note(ax, speeds, top, what="critical speed"):
    off = [s for s in speeds if s > top]
    if off:
        ax.text(0.99, 0.01, f"{what}s above the plot: " + ", ".join(f"{s:.0f}" for s in off) + " rad/s",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=8, color="0.3")


def _fe_campbell_axes(ax, diagram, top, annotate):
    w = diagram.speeds_rad_s
    for j in range(diagram.forward.shape[1]):
        ax.plot(w, diagram.forward[:, j], color=_C(palette.mode(j + 1)), lw=1.8, label=f"forward {j + 1}")
    for j in range(diagram.backward.shape[1]):
        ax.plot(w, diagram.backward[:, j], color=_C(palette.mode(j + 1)), lw=1.8, ls="--", label=f"backward {j + 1}")
    ax.plot(w, w, color=SYNCHRONOUS, lw=1, ls=":", label="1x (synchronous) line")
    # the critical speeds on the damped curves (where a damped whirl frequency equals the spin);
    # with dampers the undamped ones are drawn apart, as small grey crosses on the 1x line
    damped = diagram.damped
    if diagram.damped_critical_speeds:
        shown = [(d.whirl, d.index, d.speed_rad_s) for d in diagram.damped_critical_speeds if d.speed_rad_s is not None]
    else:
        shown = [(c.whirl, c.index, c.speed_rad_s) for c in diagram.critical_speeds]
    word = " (damped)" if damped else ""
    style = {"forward": ("o", 9, CRITICAL, (8, -28), "F"), "backward": ("s", 8, CRITICAL, (-95, 8), "B")}
    for whirl, (marker, size, colour, offset, letter) in style.items():
        points = [(i, w) for wh, i, w in shown if wh == whirl and w <= top]
        for k, (index, w) in enumerate(points):
            ax.plot([w], [w], marker, ms=size, mfc="none", mec=colour, mew=2,
                    label=f"{whirl} critical speed{word}" if k == 0 else None)
            if annotate:
                ax.annotate(f"{letter}{index} {w:.1f} rad/s\n({rpm(w):.0f} rpm)", (w, w), textcoords="offset points",
                            xytext=offset, color=colour)
    if damped:
        undamped = [c.speed_rad_s for c in diagram.critical_speeds if c.speed_rad_s <= top]
        ax.plot(undamped, undamped, "x", ms=7, color=_C(palette.UNDAMPED_CRITICAL), mew=1.5,
                label="undamped critical speed")
    if diagram.operating_speed_rad_s <= top:
        ax.axvline(diagram.operating_speed_rad_s, color=REDLINE, lw=1.5,
                   label=f"FBO speed {diagram.operating_speed_rad_s:.1f} rad/s")
    _mark_band(ax, diagram.windmill_band_rad_s)
    _off_plot_note(ax, [c.speed_rad_s for c in diagram.critical_speeds], top)
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("spin speed $\\Omega$ [rad/s]")
    ax.set_ylabel("whirl frequency [rad/s]")
    ax.grid(True, alpha=0.3)
    _rpm_axis(ax)


def plot_fe_campbell(diagram, path=None):
    """FE Campbell diagram: every damped whirl mode below the ceiling (forward solid, backward
    dashed) with the 1x line, the synchronous critical speeds, the FBO speed and, if given,
    the windmill band. Left: up to the ceiling; right: zoomed on 0 .. 1.2 x the FBO speed."""
    fig, (full, zoom) = plt.subplots(1, 2, figsize=(13, 5.8), constrained_layout=True)
    _fe_campbell_axes(full, diagram, diagram.speeds_rad_s[-1], annotate=False)
    full.set_title(f"every mode up to {diagram.ceiling_rad_s:.0f} rad/s")
    _fe_campbell_axes(zoom, diagram, min(1.2 * diagram.operating_speed_rad_s, diagram.speeds_rad_s[-1]),
                      annotate=True)
    zoom.set_title("zoom: 0 to 1.2 x the FBO speed")
    handles, labels = full.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=9)
    fig.suptitle(f"Campbell diagram, {diagram.architecture} (FE rotor, post-fuse)")
    return save_figure(fig, path)


def plot_fe_response(curve, path=None):
    """Damped unbalance response against speed, one axis per unit: fan orbit [mm], fan tilt
    [mrad], bearing forces [kN] and mount peak loads [kN]."""
    fig, axes = plt.subplots(4, 1, figsize=(8.5, 11), sharex=True, constrained_layout=True)
    w = curve.speeds_rad_s
    bearings = list(curve.bearing_force_N)
    panels = [
        ({"fan_orbit_m": curve.orbit_m * 1e3}, "fan orbit [mm]"),
        ({"fan_tilt_rad": curve.tilt_rad * 1e3}, "fan tilt [mrad]"),
        ({f"bearing_{k}_N": v / 1e3 for k, v in curve.bearing_force_N.items()}, "bearing force amplitude [kN]"),
        ({f"mount_{k}_N": v / 1e3 for k, v in curve.mount_peak_N.items()}, "mount peak load [kN]"),
    ]
    for ax, (series, ylabel) in zip(axes, panels):
        for key, values in series.items():
            ax.semilogy(w, values, lw=1.6, label=quantity_label(key), color=_C(palette.quantity(key, bearings)))
        for i, wc in enumerate(c for c in curve.critical_speeds_rad_s if c <= w[-1]):
            ax.axvline(wc, color=CRITICAL, ls="--", lw=1, label="forward critical speed" if i == 0 else None)
        ax.axvline(curve.operating_speed_rad_s, color=REDLINE, lw=1.5, label="FBO speed")
        _mark_band(ax, curve.windmill_band_rad_s)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    _off_plot_note(axes[-1], curve.critical_speeds_rad_s, w[-1], "forward critical speed")
    axes[-1].set_xlabel("spin speed $\\Omega$ [rad/s]")
    axes[-1].set_xlim(0, w[-1])
    axes[0].set_title(f"Damped unbalance response, {curve.architecture} (FE rotor)")
    _rpm_axis(axes[0])
    return save_figure(fig, path)


def _translations(rotor, mode) -> np.ndarray:
    """A mode's translation at each rotor node: the rotor's own DOFs only (the engine casing's follow
    them); in the forward/backward form (twice the DOFs, real halves) the motion in the mode's own
    plane, forward circle + or - backward circle, whichever is the larger."""
    mode = np.asarray(mode)
    n = rotor.rotor_dof_count
    forward = mode[:n:2]
    if not rotor.forward_backward:
        return forward
    half = mode.shape[0] // 2
    backward = mode[half:half + n:2]
    plus, minus = forward + backward, forward - backward
    return plus if np.sum(np.abs(plus) ** 2) >= np.sum(np.abs(minus) ** 2) else minus


def plot_mode_shapes(result, path=None):
    """Mode shapes (translation along the shaft) at each synchronous critical speed."""
    crit = result.critical_speeds
    n = max(1, len(crit))
    fig, axes = plt.subplots(n, 1, figsize=(8.5, 2.2 * n + 1), sharex=True, constrained_layout=True, squeeze=False)
    z = result.node_z_m
    z_st = [float(v) for v in result.rotor.station_z()]
    for ax, c in zip(axes[:, 0], crit):
        shape = _translations(result.rotor, c.mode)
        ax.plot(z, shape, color=_C(palette.mode(c.index)), lw=2, ls="-" if c.whirl == "forward" else "--")
        ax.axhline(0, color="k", lw=0.6)
        for b in result.rotor.bearings:
            ax.plot([z_st[b.station]], [0], "^", color="k", ms=9)
        for d in result.rotor.disks:
            ax.plot([z_st[d.station]], [shape[result.rotor.station_nodes()[d.station]]], "o", color="0.35",
                    ms=8)
        ax.set_ylabel("translation [-]")
        ax.set_title(f"{c.whirl} {c.index}: {c.speed_rad_s:.1f} rad/s ({rpm(c.speed_rad_s):.0f} rpm, "
                     f"{c.fraction_of_operating:.2f} x FBO speed)", fontsize=10)
        ax.grid(True, alpha=0.3)
    if not crit:
        axes[0, 0].text(0.5, 0.5, "no critical speed below the ceiling", ha="center", transform=axes[0, 0].transAxes)
    axes[-1, 0].set_xlabel("z along the shaft [m] (triangles: bearings, dots: disks)")
    fig.suptitle(f"Mode shapes at the synchronous critical speeds, {result.architecture}")
    return save_figure(fig, path)


def plot_bending_moment(result, path=None):
    """Bending-moment amplitude and von Mises stress along the shaft at the FBO speed."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8.5, 7), sharex=True, constrained_layout=True)
    p = result.profile
    ax1.plot(p.z_m, p.bending_moment_Nm / 1e3, color=_C(palette.BLUE), lw=2)
    ax2.plot(p.z_m, p.von_mises_Pa / 1e6, color=_C(palette.PURPLE), lw=2)
    for ax in (ax1, ax2):
        for s in result.stress.values():
            ax.axvline(s.at_m, color="0.6", lw=0.8, ls=":")
        for b in result.rotor.bearings:
            ax.axvline(float(result.rotor.station_z()[b.station]), color="k", lw=0.8, ls="--")
        ax.grid(True, alpha=0.3)
    ax1.set_ylabel("bending moment |M| [kN m]")
    ax2.set_ylabel("von Mises (bending + torque) [MPa]")
    ax2.set_xlabel("z along the shaft [m] (dashed: bearings; dotted: each segment's maximum)")
    ax1.set_title(f"Internal loads at the FBO speed, {result.architecture} (FE rotor)")
    return save_figure(fig, path)


def plot_transient(result, path=None):
    """The blade-off event: loads and speed against time, the fan-centre orbit, and the loads
    against speed with the forward critical speeds marked."""
    h = {k: np.asarray(v) for k, v in result.history.items()}
    fig = plt.figure(figsize=(13, 9), constrained_layout=True)
    grid = fig.add_gridspec(2, 2)
    ax_t = fig.add_subplot(grid[0, :])
    ax_o = fig.add_subplot(grid[1, 0])
    ax_w = fig.add_subplot(grid[1, 1])
    t = h["t_s"]
    loads = sorted(k for k in h if (k.startswith("bearing_") and k.endswith("_N")) or k.startswith("mount_"))
    bearings = [k[len("bearing_"):-len("_N")] for k in loads if k.startswith("bearing_") and "_spring_" not in k]
    for key in loads:
        colour, style = _C(palette.quantity(key, bearings)), "--" if "_spring_" in key else "-"
        ax_t.plot(t, h[key] / 1e3, lw=0.8, ls=style, label=quantity_label(key), color=colour)
        ax_w.plot(h["speed_rad_s"], h[key] / 1e3, lw=0.6, ls=style, label=quantity_label(key), color=colour)
    ax_t.set_xlabel("time after the release [s]")
    ax_t.set_ylabel("load amplitude [kN]")
    ax_t.set_yscale("log")
    ax_t.grid(True, which="both", alpha=0.3)
    if result.fuse_break_time_s is not None:
        ax_t.axvline(result.fuse_break_time_s, color="k", ls=":", lw=1,
                     label=f"fuse breaks ({result.fuse_break_time_s * 1e3:.2f} ms)")
    ax_t.legend(loc="upper right", fontsize=8, ncol=3)
    twin = ax_t.twinx()
    twin.plot(t, h["speed_rad_s"], color=_C(palette.SPEED), lw=1.5, ls="-.")
    twin.set_ylabel("speed [rad/s] (dash-dot)", color=_C(palette.SPEED))
    ax_t.set_title(f"Blade-off transient, {result.architecture}")
    ax_o.plot(h["fan_x_m"] * 1e3, h["fan_y_m"] * 1e3, lw=0.5, color=_C(palette.FAN))
    ax_o.set_aspect("equal")
    ax_o.set_xlabel("fan centre x [mm]")
    ax_o.set_ylabel("fan centre y [mm]")
    ax_o.set_title("fan-centre orbit")
    ax_o.grid(True, alpha=0.3)
    for i, wc in enumerate(result.critical_speeds_rad_s):
        ax_w.axvline(wc, color=CRITICAL, ls="--", lw=1, label="forward critical speed" if i == 0 else None)
    ax_w.set_xlabel("speed [rad/s] (the run-down goes right to left)")
    ax_w.set_ylabel("load amplitude [kN]")
    ax_w.set_yscale("log")
    ax_w.grid(True, which="both", alpha=0.3)
    ax_w.legend(loc="upper left", fontsize=8)
    ax_w.set_title("loads against speed")
    return save_figure(fig, path)
