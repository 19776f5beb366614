"""Matplotlib figures: Campbell diagram and unbalance response (thesis figs. 33-38)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..units import RAD_S_TO_RPM, rpm  # noqa: E402
from . import palette
from ._atomic import atomic_path  # noqa: E402
from .labels import label as quantity_label

_C = palette.mpl
CRITICAL, REDLINE, BAND, SYNCHRONOUS = (_C(palette.CRITICAL), _C(palette.REDLINE), _C(palette.WINDMILL_BAND),
                                        _C(palette.SYNCHRONOUS))


def _rpm_axis(ax):
    top = ax.secondary_xaxis("top", functions=(lambda w: w * RAD_S_TO_RPM, lambda n: n / RAD_S_TO_RPM))
    top.set_xlabel("spin speed [rpm]")


def _save(fig, path, dpi=150):
    if path is None:
        return fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    plt.close(fig)
    return path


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
    return _save(fig, path)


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
    return _save(fig, path)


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
    shown = ([(d.whirl, d.index, d.speed_rad_s) for d in diagram.damped_critical_speeds if d.speed_rad_s is not None]
             if diagram.damped_critical_speeds else [(c.whirl, c.index, c.speed_rad_s) for c in diagram.critical_speeds])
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
    return _save(fig, path)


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
    return _save(fig, path)


def plot_mode_shapes(result, path=None):
    """Mode shapes (translation along the shaft) at each synchronous critical speed."""
    crit = result.critical_speeds
    n = max(1, len(crit))
    fig, axes = plt.subplots(n, 1, figsize=(8.5, 2.2 * n + 1), sharex=True, constrained_layout=True, squeeze=False)
    z = result.node_z_m
    z_st = [float(v) for v in result.rotor.station_z()]
    for ax, c in zip(axes[:, 0], crit):
        ax.plot(z, c.mode[0::2], color=_C(palette.mode(c.index)), lw=2, ls="-" if c.whirl == "forward" else "--")
        ax.axhline(0, color="k", lw=0.6)
        for b in result.rotor.bearings:
            ax.plot([z_st[b.station]], [0], "^", color="k", ms=9)
        for d in result.rotor.disks:
            ax.plot([z_st[d.station]], [c.mode[2 * result.rotor.station_nodes()[d.station]]], "o", color="0.35",
                    ms=8)
        ax.set_ylabel("translation [-]")
        ax.set_title(f"{c.whirl} {c.index}: {c.speed_rad_s:.1f} rad/s ({rpm(c.speed_rad_s):.0f} rpm, "
                     f"{c.fraction_of_operating:.2f} x FBO speed)", fontsize=10)
        ax.grid(True, alpha=0.3)
    if not crit:
        axes[0, 0].text(0.5, 0.5, "no critical speed below the ceiling", ha="center", transform=axes[0, 0].transAxes)
    axes[-1, 0].set_xlabel("z along the shaft [m] (triangles: bearings, dots: disks)")
    fig.suptitle(f"Mode shapes at the synchronous critical speeds, {result.architecture}")
    return _save(fig, path)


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
    return _save(fig, path)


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
    return _save(fig, path)


# ------------------------------------------------------------------------------ the rotor drawn
def _station_radius(rotor, station: int) -> float:
    """The largest outer radius of the segments meeting at a station [m]: where a support or a
    disk sits on the shaft."""
    segs = rotor.segments
    around = [segs[i] for i in (station - 1, station) if 0 <= i < len(segs)]
    return max(float(s.outer_radius_m) for s in around)


def _spring(ax, z, y0, y1, half_width, colour, gid):
    """A vertical zigzag spring from y0 to y1 at z."""
    turns = 6
    ys = np.linspace(y0, y1, 2 * turns + 3)
    zs = np.full(ys.size, z)
    zs[1:-1][1::2] = z + half_width
    zs[1:-1][0::2] = z - half_width
    zs[1], zs[-2] = z, z
    ax.plot(zs, ys, color=colour, lw=1.3, solid_joinstyle="miter", gid=gid)


def _damper(ax, z, y0, y1, half_width, colour, gid):
    """A dashpot from y0 to y1 at z: a cylinder open at the top, a piston into it."""
    mid = 0.5 * (y0 + y1)
    h = 0.18 * (y1 - y0)
    ax.plot([z, z], [y0, mid - h], color=colour, lw=1.3, gid=gid)
    ax.plot([z - half_width, z - half_width, z + half_width, z + half_width],
            [mid + h, mid - h, mid - h, mid + h], color=colour, lw=1.3)
    ax.plot([z - 0.7 * half_width, z + 0.7 * half_width], [mid + 0.2 * h, mid + 0.2 * h], color=colour, lw=2)
    ax.plot([z, z], [mid + 0.2 * h, y1], color=colour, lw=1.3)


def _ground(ax, z0, z1, y, depth):
    """A hatched ground line (the casing) from z0 to z1 at height y."""
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((z0, y), z1 - z0, depth, facecolor="none", edgecolor="0.35", hatch="////", lw=0,
                           gid="ground"))
    ax.plot([z0, z1], [y, y], color="0.25", lw=1.2)


def _free_side(z, obstacles) -> str:
    """"left" or "right": the side of z with more room before the nearest obstacle (a z)."""
    left = min((z - o for o in obstacles if o < z - 1e-9), default=np.inf)
    right = min((o - z for o in obstacles if o > z + 1e-9), default=np.inf)
    return "left" if left >= right else "right"


def _label_levels(centres, widths) -> list:
    """A text row per label (0, 1, ...) so that labels in one row do not overlap, left to right."""
    ends, levels = [], []
    for c, w in zip(centres, widths):
        level = next((k for k, e in enumerate(ends) if c - 0.5 * w > e), len(ends))
        if level == len(ends):
            ends.append(-np.inf)
        ends[level] = c + 0.5 * w
        levels.append(level)
    return levels


def _draw_rotor(ax, rotor, sizes):
    """One rotor on ``ax``: each segment a tube to scale (half-section: outer and inner radius, z
    in m and r in mm), each disk, support and mount a symbol, the supports labelled with their
    stiffness (and damper, and fuse)."""
    from matplotlib.patches import Polygon, Rectangle

    z_st = [float(z) for z in rotor.station_z()]
    span, r_top, symbol = sizes["span_m"], sizes["radius_mm"], sizes["symbol_mm"]
    w = 0.012 * span                                  # half-width of the symbols, in z
    ground = r_top + 0.55 * symbol                    # the static structure the supports stand on
    casing = ground + 0.1 * symbol
    ax.axhline(0.0, color="0.3", lw=0.8, ls=(0, (8, 3, 1, 3)))        # the axis of rotation
    centres = [z_st[i] + 0.5 * float(s.length_m) for i, s in enumerate(rotor.segments)]
    levels = _label_levels(centres, [0.17 * span] * len(centres))
    for i, s in enumerate(rotor.segments):
        z0, length = z_st[i], float(s.length_m)
        r_in, r_out = float(s.inner_radius_m) * 1e3, float(s.outer_radius_m) * 1e3
        ax.add_patch(Rectangle((z0, r_in), length, r_out - r_in, facecolor="#C9D6E3", edgecolor="0.15", lw=1.0,
                               hatch="///", gid=f"segment:{s.name}"))
        ax.text(centres[i], -0.05 * r_top - levels[i] * 0.3 * r_top,
                f"{s.name}: L {length * 1e3:,.0f} mm\nr {r_out:.1f} / {r_in:.1f} mm", ha="center", va="top",
                fontsize=7, color="0.15", gid=f"dimensions:{s.name}")
    disk_z = [z_st[d.station] for d in rotor.disks]
    bearing_z = [z_st[b.station] for b in rotor.bearings]
    for d, z in zip(rotor.disks, disk_z):
        r0 = _station_radius(rotor, d.station) * 1e3
        fan = d.name == rotor.fan_disk
        height = 1.35 * symbol if fan else 0.75 * (ground - r0)      # the fan stands out beyond the casing
        ax.add_patch(Polygon([(z - 1.4 * w, r0), (z + 1.4 * w, r0), (z + 0.7 * w, r0 + height),
                              (z - 0.7 * w, r0 + height)], closed=True,
                             facecolor=palette.mpl(palette.FAN) if fan else "0.6", edgecolor="0.1", alpha=0.85,
                             gid=f"disk:{d.name}"))
        side = _free_side(z, bearing_z + [o for o in disk_z if o != z])
        ax.text(z + (1.8 * w if side == "right" else -1.8 * w), r0 + height,
                f"{d.name}\n{float(d.mass_kg):,.1f} kg\nJp {float(d.polar_inertia_kg_m2):.2f} kg m$^2$",
                ha="left" if side == "right" else "right", va="top", fontsize=7)
    for order, (b, z) in enumerate(zip(rotor.bearings, bearing_z)):
        r0 = _station_radius(rotor, b.station) * 1e3
        colour = palette.mpl(palette.bearing(b.name, order))
        damped = float(b.damping_Ns_per_m) > 0
        fused = b.fuse_load_N is not None
        top = ground - (0.3 * (ground - r0) if fused else 0.0)
        _spring(ax, z - (w if damped else 0.0), r0, top, 0.6 * w, colour, f"spring:{b.name}")
        if damped:
            _damper(ax, z + w, r0, top, 0.5 * w, colour, f"damper:{b.name}")
            ax.plot([z - w, z + w], [top, top], color=colour, lw=1.3)
        ax.plot([z - 1.6 * w, z + 1.6 * w], [r0, r0], color=colour, lw=2.5)            # the bearing on the shaft
        text = f"{b.name} bearing\nk {float(b.stiffness_N_per_m) / 1e6:,.1f} MN/m"
        if damped:
            text += f"\nc {float(b.damping_Ns_per_m) / 1e3:,.1f} kN s/m"
        if fused:
            # the fuse: a link in series with the support, broken at its load
            ax.add_patch(Rectangle((z - 0.8 * w, top), 1.6 * w, ground - top, facecolor="white", edgecolor=colour,
                                   lw=1.3, gid=f"fuse:{b.name}"))
            ax.plot([z - 0.8 * w, z + 0.8 * w], [top, ground], color=colour, lw=1.0)
            text += f"\nfuse {float(b.fuse_load_N) / 1e3:,.0f} kN"
            if b.intact_stiffness_N_per_m is not None:
                text += f"\n(intact k {float(b.intact_stiffness_N_per_m) / 1e6:,.0f} MN/m)"
        side = _free_side(z, disk_z + [o for o in bearing_z if o != z])
        ax.text(z + (2.2 * w if side == "right" else -2.2 * w), ground - 0.08 * symbol, text,
                ha="left" if side == "right" else "right", va="top", fontsize=7, color=colour,
                gid=f"label:{b.name}")
    mounts = {name: float(rotor.point_z(p)) for name, p in (("front", rotor.mounts.front),
                                                            ("rear", rotor.mounts.rear))}
    cg = float(rotor.point_z(rotor.mounts.centre_of_gravity))
    held = bearing_z + list(mounts.values()) + [cg]
    _ground(ax, min(held) - 4 * w, max(held) + 4 * w, ground, casing - ground)
    for name, z in mounts.items():
        ax.add_patch(Polygon([(z - w, casing), (z + w, casing), (z, casing + 0.3 * symbol)], closed=True,
                             facecolor=palette.mpl(palette.mount(name)), edgecolor="0.1", gid=f"mount:{name}"))
        ax.text(z, casing + 0.33 * symbol, f"{name} mount", ha="center", va="bottom", fontsize=7,
                color=palette.mpl(palette.mount(name)))
    ax.plot([cg], [casing + 0.15 * symbol], marker="$\\oplus$", ms=11, color="0.2", gid="centre_of_gravity")
    ax.text(cg - 1.5 * w, casing + 0.15 * symbol, "engine CG", ha="right", va="center", fontsize=7, color="0.2")


def rotor_sizes(rotors) -> dict:
    """The common scale of a set of rotor drawings: z limits [m], the largest radius and the
    symbol height [mm], so that the panels compare at one scale."""
    z_lo, z_hi, r_max = 0.0, 0.0, 0.0
    for rotor in rotors:
        z = [float(v) for v in rotor.station_z()]
        points = [float(rotor.point_z(p)) for p in (rotor.mounts.front, rotor.mounts.rear,
                                                    rotor.mounts.centre_of_gravity)]
        z_lo, z_hi = min(z_lo, *z, *points), max(z_hi, *z, *points)
        r_max = max(r_max, *(float(s.outer_radius_m) * 1e3 for s in rotor.segments))
    span = z_hi - z_lo
    return {"z_lim": (z_lo - 0.16 * span, z_hi + 0.16 * span), "span_m": span, "radius_mm": r_max,
            "symbol_mm": 0.9 * r_max}


def plot_rotor(panels, title, path=None):
    """The rotor drawn as ROSS's ``Rotor.plot_rotor()`` draws it: shaft segments to scale as
    tubes (half-section above the axis: outer and inner radius in mm against z in m), disks,
    supports (spring, damper, fuse; labelled with their stiffness), engine mounts and the engine's
    centre of gravity. ``panels``: [(caption, RotorModel)], drawn one above the other on one
    scale (the layout and the optimum, say)."""
    rotors = [r for _, r in panels]
    sizes = rotor_sizes(rotors)
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.3 * len(panels) + 0.5), sharex=True, sharey=True,
                             squeeze=False, constrained_layout=True)
    for ax, (caption, rotor) in zip(axes[:, 0], panels):
        _draw_rotor(ax, rotor, sizes)
        mass = float(rotor.shaft_mass_kg())
        ax.set_title(f"{caption}: shaft mass {mass:,.1f} kg", fontsize=10, loc="left")
        ax.set_ylabel("radius [mm]")
        ax.grid(True, alpha=0.2)
    ax = axes[-1, 0]
    ax.set_xlim(*sizes["z_lim"])
    ax.set_ylim(-0.85 * sizes["radius_mm"], sizes["radius_mm"] + 1.45 * sizes["symbol_mm"])
    ax.set_xlabel("z along the shaft [m] (0 at the aft end; the fan forward, to the right)")
    fig.suptitle(f"{title}: shaft to scale (half-section, hatched: the wall); disks, supports and mounts are "
                 "symbols", fontsize=10)
    return _save(fig, path, dpi=120)


def sizing_rotor_panels(architecture, result) -> list:
    """The panels of a sizing's rotor drawing: the layout design, and the optimum when there is one
    (its design applied to the layout's rotor, so the reduced model's optimum is drawn too)."""
    from ..design import apply_design

    if not result.optimal or not result.design:
        return [(f"layout design (no optimum: {result.status})", architecture.rotor)]
    optimum = apply_design(architecture.rotor, architecture.variables("fe"), result.design)
    return [("layout design", architecture.rotor), (f"optimum under '{result.constraint_set}'", optimum)]
