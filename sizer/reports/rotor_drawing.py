"""The rotor drawn to scale, as ROSS's ``Rotor.plot_rotor()`` draws it: shaft segments as tubes,
disks, supports (spring, damper, fuse), engine mounts and the engine's centre of gravity."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon, Rectangle

from ..design import apply_design
from . import palette
from ._mpl import plt, save_figure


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


#: the drawing's margins [in]: left (the y tick labels and label), right (the last x tick label's
#: overhang), bottom (the x tick labels and label), top (the title and the first panel's caption), and
#: the gap between panels (the next panel's caption), and the title's top: what constrained_layout
#: gave, fixed, since its layout pass cost a third of the drawing's time
MARGINS_IN = {"left": 0.72, "right": 0.12, "bottom": 0.47, "top": 0.45, "gap": 0.32, "title": 0.04}


def _fixed_margins(fig, n: int) -> None:
    """The panels placed with the fixed :data:`MARGINS_IN`."""
    width, height = fig.get_size_inches()
    m = MARGINS_IN
    panel = (height - m["top"] - m["bottom"] - (n - 1) * m["gap"]) / n
    fig.subplots_adjust(left=m["left"] / width, right=1 - m["right"] / width, bottom=m["bottom"] / height,
                        top=1 - m["top"] / height, hspace=m["gap"] / panel)


def plot_rotor(panels, title, path=None):
    """The rotor drawn as ROSS's ``Rotor.plot_rotor()`` draws it: shaft segments to scale as
    tubes (half-section above the axis: outer and inner radius in mm against z in m), disks,
    supports (spring, damper, fuse; labelled with their stiffness), engine mounts and the engine's
    centre of gravity. ``panels``: [(caption, RotorModel)], drawn one above the other on one
    scale (the layout and the optimum, say)."""
    rotors = [r for _, r in panels]
    sizes = rotor_sizes(rotors)
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.3 * len(panels) + 0.5), sharex=True, sharey=True,
                             squeeze=False)
    _fixed_margins(fig, len(panels))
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
                 "symbols", fontsize=10, y=1 - MARGINS_IN["title"] / fig.get_size_inches()[1], va="top")
    return save_figure(fig, path, dpi=120)


def sizing_rotor_panels(architecture, result) -> list:
    """The panels of a sizing's rotor drawing: the layout design, and the optimum when there is one
    (its design applied to the layout's rotor, so the reduced model's optimum is drawn too)."""
    if not result.optimal or not result.design:
        return [(f"layout design (no optimum: {result.status})", architecture.rotor)]
    optimum = apply_design(architecture.rotor, architecture.variables("fe"), result.design)
    return [("layout design", architecture.rotor), (f"optimum under '{result.constraint_set}'", optimum)]
