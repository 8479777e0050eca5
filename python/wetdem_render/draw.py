"""One picture of the pack, in the manner of the paper's Fig. 2.

Why it is drawn this way:
  - disks are true circles in data units (an EllipseCollection in 'xy' units on axes of
    equal aspect), so sizes and overlaps read correctly; the figure's height follows the
    cell's extent, so nothing is stretched;
  - system disks are coloured by fn_norm (Σ|contact normal force| over its mean over the
    system particles: the paper's colour), with fixed colour limits so that the frames
    of a movie compare, or by another field (fields.py: the loss rate); wall particles
    are grey (moving walls darker than fixed ones);
  - force chains are lines between the centres of touching pairs, their width ∝ the
    contact's normal force over the mean of the picture; capillary bridges between pairs
    that do not touch are thin blue lines (touching pairs of a wet pack are bridged too,
    which the chain line already shows);
  - arrows on the top and bottom wall centres show where the walls move (dα/dt), like
    the paper's Fig. 2; the corner text gives t, step, α, cycle and phase.
The layout is fixed in inches (not a tight bounding box), so every frame of a movie has
the same pixel size, an even one, as H.264 with yuv420p requires.
"""
import numpy as np
import matplotlib
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.lines import Line2D

# colours of the house palette (wetdem_plot.style), also used by the tests to find the
# walls in a picture: WALL_DRIVEN top/bottom walls (moving) and driven particles,
# WALL_FIXED side walls and fixed particles
from wetdem_plot.style import ARROW, BRIDGE, CHAIN, WALL_DRIVEN, WALL_FIXED  # noqa: E402,F401
from wetdem_plot.style import FORCE_CMAP as CMAP  # noqa: E402

GROUP_SYSTEM, GROUP_FIXED, GROUP_DRIVEN = 0, 1, 2


def extent(particles_list, pad=0.6, wall_margin=2.4, periodic=None):
    """(xlo, xhi, ylo, yhi) holding every disk of every given snapshot, plus a margin.
    In a shear cell the side columns reach far above and below the pack (they cover every
    wall position); there y is cut at the top and bottom walls plus `wall_margin` (room for
    the wall motion arrows)."""
    xlo = ylo = np.inf
    xhi = yhi = -np.inf
    wlo = np.inf
    whi = -np.inf
    for p in particles_list:
        xy, r = p["points"], p["point"]["radius"]
        ok = np.isfinite(xy[:, 0]) & np.isfinite(xy[:, 1])
        if not ok.any():
            continue
        xlo = min(xlo, float(np.min(xy[ok, 0] - r[ok])))
        xhi = max(xhi, float(np.max(xy[ok, 0] + r[ok])))
        ylo = min(ylo, float(np.min(xy[ok, 1] - r[ok])))
        yhi = max(yhi, float(np.max(xy[ok, 1] + r[ok])))
        wall = p["point"].get("wall")
        if wall is not None:
            bot, top = ok & (wall == 0), ok & (wall == 1)
            if bot.any() and top.any():
                wlo = min(wlo, float(np.min(xy[bot, 1] - r[bot])))
                whi = max(whi, float(np.max(xy[top, 1] + r[top])))
    if not np.isfinite([xlo, xhi, ylo, yhi]).all():
        return (-1.0, 1.0, -1.0, 1.0)
    for key, (lo, hi) in (periodic or {}).items():  # show the whole periodic box
        if key == "x":
            xlo, xhi = min(xlo, lo), max(xhi, hi)
        else:
            ylo, yhi = min(ylo, lo), max(yhi, hi)
    if np.isfinite(wlo) and np.isfinite(whi):
        ylo, yhi = max(ylo - pad, wlo - wall_margin), min(yhi + pad, whi + wall_margin)
        return (xlo - pad, xhi + pad, ylo, yhi)
    return (xlo - pad, xhi + pad, ylo - pad, yhi + pad)


def _even_pixels(inches, dpi):
    px = int(round(inches * dpi))
    px += px % 2
    return px / dpi


def make_figure(limits, width_in=10.0, dpi=150):
    """A figure whose main axes have the aspect of `limits`, with room for a colour bar on
    the right and two lines of text above. Returns (fig, ax, cax)."""
    import matplotlib.pyplot as plt

    xlo, xhi, ylo, yhi = limits
    ex, ey = xhi - xlo, yhi - ylo
    left, right, bottom, top = 0.62, 1.05, 0.5, 0.62
    cgap, cw = 0.12, 0.16
    ax_w = width_in - left - right
    ax_h = ax_w * ey / ex
    W = _even_pixels(width_in, dpi)
    H = _even_pixels(ax_h + bottom + top, dpi)
    fig = plt.figure(figsize=(W, H), dpi=dpi, facecolor="white")
    ax = fig.add_axes([left / W, bottom / H, ax_w / W, ax_h / H])
    cax = fig.add_axes([(left + ax_w + cgap) / W, bottom / H, cw / W, ax_h / H])
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo, yhi)
    ax.set_aspect("equal", adjustable="box")
    return fig, ax, cax


def _disks(ax, xy, radius, **kw):
    kw.setdefault("zorder", 2)
    args = dict(widths=2 * radius, heights=2 * radius, angles=np.zeros(len(radius)), units="xy", offsets=xy)
    try:
        c = EllipseCollection(offset_transform=ax.transData, **args, **kw)
    except TypeError:  # matplotlib < 3.6
        c = EllipseCollection(transOffset=ax.transData, **args, **kw)
    ax.add_collection(c)
    return c


def _fmt_int(n):
    return f"{int(n):,}".replace(",", "\u2009")


def draw(fig, ax, cax, particles, contacts, info, vmax=3.0, chain_width=0.7, arrows=True, colour=None):
    """Draw one snapshot into (ax, cax). `info` holds the corner text's values:
    t, step, alpha_deg (or None), cycle (or None), cycle_fraction, phase, wall_rate, title.
    `colour`: what the system disks show (fields.Colour; default fields.fn_norm with vmax)."""
    from . import fields
    if colour is None:
        colour = fields.fn_norm(particles, vmax)
    pt = particles["point"]
    xy = particles["points"][:, :2]
    r = pt["radius"]
    group = pt["group"]
    sysm = group == GROUP_SYSTEM
    fixed = group == GROUP_FIXED
    driven = ~sysm & ~fixed

    # bridges without contact (under the disks' edges? no: on top, thin, so they show)
    cxy = contacts["points"][:, :2] if contacts is not None else xy
    lines = contacts["lines"] if contacts is not None else np.zeros((0, 2), np.int64)
    cell = contacts["cell"] if contacts is not None else {}
    n_contact = n_bridge_only = 0
    if len(lines):
        seg = np.stack([cxy[lines[:, 0]], cxy[lines[:, 1]]], axis=1)
        is_contact = cell["contact"].astype(bool)
        is_bridge = cell["bridge"].astype(bool)
        fn = np.clip(np.nan_to_num(cell["fn"], nan=0.0), 0.0, None)
        n_contact = int(is_contact.sum())
        b = is_bridge & ~is_contact
        n_bridge_only = int(b.sum())
        if b.any():
            ax.add_collection(LineCollection(seg[b], colors=BRIDGE, linewidths=0.7, zorder=3, capstyle="round"))
        if is_contact.any():
            mean = fn[is_contact].mean()
            w = chain_width * fn[is_contact] / mean if mean > 0 else np.zeros(n_contact)
            w = np.clip(w, 0.0, 5.0 * chain_width)
            ax.add_collection(LineCollection(seg[is_contact], colors=CHAIN, linewidths=w, zorder=4, capstyle="round"))

    norm, cmap = colour.norm, colour.cmap
    edge = dict(edgecolors="#3a3a3a", linewidths=0.25)
    if sysm.any():
        sc = _disks(ax, xy[sysm], r[sysm], cmap=cmap, norm=norm, **edge)
        sc.set_array(colour.values[sysm])
    if fixed.any():
        _disks(ax, xy[fixed], r[fixed], facecolors=WALL_FIXED, **edge)
    if driven.any():
        _disks(ax, xy[driven], r[driven], facecolors=WALL_DRIVEN, **edge)

    # the periodic box (particles scenario with domain.periodic_x/y)
    for key, (lo, hi) in (info.get("periodic") or {}).items():
        for v in (lo, hi):
            (ax.axvline if key == "x" else ax.axhline)(v, color="#555555", lw=0.8, ls="--", zorder=5)

    # colour bar (drawn from the norm, so it exists even without system disks)
    sm = matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap)
    cb = fig.colorbar(sm, cax=cax, extend=colour.extend)
    cb.set_label(colour.label, fontsize=10 if "\n" not in colour.label else 8)
    cb.ax.tick_params(labelsize=8)

    # wall motion arrows at the wall centres (top: wall 1, bottom: wall 0)
    rate = info.get("wall_rate")
    if arrows and rate is not None and abs(rate) > 0.05 and "wall" in pt:
        wall = pt["wall"]
        for w_id, side in ((1, +1), (0, -1)):
            sel = wall == w_id
            if not sel.any():
                continue
            k = np.flatnonzero(sel)[np.argmin(np.abs(xy[sel, 0]))]
            L = 1.6 * abs(rate)
            if side > 0:
                lo, hi = xy[k, 1] + r[k] + 0.35, xy[k, 1] + r[k] + 0.35 + L
            else:
                lo, hi = xy[k, 1] - r[k] - 0.35 - L, xy[k, 1] - r[k] - 0.35
            start, end = (lo, hi) if rate > 0 else (hi, lo)
            ax.annotate("", xy=(xy[k, 0], end), xytext=(xy[k, 0], start), zorder=6,
                        arrowprops=dict(arrowstyle="-|>", color=ARROW, lw=1.6, mutation_scale=12,
                                        shrinkA=0, shrinkB=0))

    # axes
    ax.set_xlabel(r"$x\ /\ \bar d$", fontsize=9, labelpad=1)
    ax.set_ylabel(r"$y\ /\ \bar d$", fontsize=9, labelpad=1)
    ax.tick_params(labelsize=8, length=3)
    for s in ax.spines.values():
        s.set_linewidth(0.6)

    # corner text
    parts = [rf"$t$ = {info['t']:.6g} $\tau_c$", f"step {_fmt_int(info['step'])}"]
    if info.get("alpha_deg") is not None:
        parts.append(rf"$\alpha$ = {info['alpha_deg']:+.2f}°")
    if info.get("cycle") is not None:
        frac = info.get("cycle_fraction")
        parts.append(f"cycle {info['cycle']}" + (f" ({100 * frac:.0f}%)" if frac is not None else ""))
    if info.get("phase"):
        parts.append(f"phase: {info['phase']}")
    fig.text(0.62 / fig.get_figwidth(), 1 - 0.1 / fig.get_figheight(), "    ".join(parts),
             ha="left", va="top", fontsize=10.5)
    others = "wall" if info.get("alpha_deg") is not None else "fixed/driven"
    sub = [f"{int(sysm.sum())} system + {int((~sysm).sum())} {others} particles",
           f"{n_contact} contacts", f"{n_bridge_only} bridges without contact"]
    if info.get("title"):
        sub.insert(0, info["title"])
    fig.text(0.62 / fig.get_figwidth(), 1 - 0.34 / fig.get_figheight(), "  ·  ".join(sub),
             ha="left", va="top", fontsize=8, color="#555555")

    handles = [Line2D([], [], color=CHAIN, lw=2.0, label=r"contact: width $\propto f_n$"),
               Line2D([], [], color=BRIDGE, lw=0.9, label="bridge, not touching")]
    if arrows and rate is not None and abs(rate) > 0.05:
        handles.append(Line2D([], [], color=ARROW, lw=1.6, marker=">", markersize=5, label="wall motion"))
    fig.legend(handles=handles, loc="upper right", bbox_to_anchor=(1 - 0.1 / fig.get_figwidth(), 1 - 0.06 / fig.get_figheight()),
               fontsize=8, frameon=False, ncol=1, handlelength=1.8, borderaxespad=0.0, labelspacing=0.25)
    return fig
