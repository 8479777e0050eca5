"""The paper's figures (Figs. 3-7) and a budget-per-channel figure, from wetdem outputs.

Every figure function takes the data and a Context (output folder, units, the fits
record, a logger) and returns the files it wrote, or [] after saying why it could not be
drawn: a missing run, no dry runs, no measure cycles yet... never an exception for
missing data. Energies are per cycle per system particle unless --totals (then per
cycle, the whole pack); the unit is in every axis label. x is the measured confining
pressure P_cf (mean over the measure cycles), as in the paper.

The sweep figures (4, 5, 7, budget, shear rate) take the seed-pooled table of
pooled.pool(): one point per P_init × wet/dry × variant (× any other grid key), the mean
over the seeds, error bars the error across seeds (n_seeds ≥ 2) or else the run's
autocorrelation-corrected error over its measured cycles; fits are weighted least squares
(fits.fit, 1/σ²) with an OLS fallback. docs/statistics.md has the formulas.

Sized for a paper: every figure is one journal column wide (3.4 in, 86 mm) with text of
at least 7 pt, so it is readable printed at that width; panels are stacked, not placed
side by side; legends sit below the axes, not on the data; titles name the physics, never
a run directory. Every figure's caption (what the points, lines and error bars are) is
written to captions.md next to the figures (Context.captions).
"""
import os

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import fits as F  # noqa: E402
from . import stats as S  # noqa: E402
from .data import DataError, truthy  # noqa: E402

from . import style as ST  # noqa: E402
from .style import (CHANNELS, COLUMN_IN, D2_UNIT, DRY, E_RATE_UNIT, E_UNIT, MIN_FONT_PT, P_UNIT,  # noqa: E402,F401
                    PHASE_STYLE, STYLE, WET)


def shown(p):
    """A path for messages: relative when below the working directory."""
    r = os.path.relpath(p)
    return p if r.startswith("..") else r


ERRBAR = ("Error bars: the standard error of each point (vertical: of the energy or D²min; horizontal: "
          "of P_cf): the standard deviation of the seeds' run means over sqrt(n_seeds) when a point has "
          "≥ 2 seeds, else the run's standard error over its measured cycles corrected for their "
          "autocorrelation (sqrt(2 τ_int) × the naive one; docs/statistics.md).")
FITS = ("dashed lines: weighted least-squares fits (weights 1/σ², σ the error bar; unweighted where errors "
        "are missing), slope and intercept ± their standard errors (scaled by sqrt(χ²/dof) when it exceeds 1), "
        "r² and χ²/dof in the legend")


class Context:
    def __init__(self, outdir, totals=False, formats=("png", "pdf"), log=print, keep=False):
        self.outdir = outdir
        self.totals = totals
        self.formats = formats
        self.log = log
        self.keep = keep  # keep the figures open in self.figures (tests inspect them)
        self.figures = {}
        self.captions = {}
        ST.apply()
        self.fits = {"units": "per cycle (totals over the pack)" if totals else "per cycle per system particle",
                     "x": "p_cf_mean (measure-cycle mean of P_cf)"}

    def elabel(self, sym):
        # two lines: one fits beside a panel 1.3 in high, one column wide
        return f"{sym} per cycle" + ("" if self.totals else " per particle") + f"\n({E_UNIT})"

    def energy(self, t, col):
        """(mean, stderr) of an energy column of sweep.csv, or of a seed-pooled table
        (pooled.pool, already in the chosen unit), in the chosen unit."""
        if "pooled" in t and col + "_mean" not in t:  # a channel these runs do not write
            return np.full(len(t), np.nan), np.full(len(t), np.nan)
        m, s = t[col + "_mean"].astype(float), t[col + "_stderr"].astype(float)
        if "pooled" in t:
            pp = t["per_particle"] > 0.5 if "per_particle" in t else np.ones(len(t), bool)
            if np.all(pp == (not self.totals)):
                return m, s
            n = t["n_system"].astype(float)
            return (m * n, s * n) if self.totals else (m / n, s / n)
        if not self.totals:
            n = t["n_system"].astype(float)
            m, s = m / n, s / n
        return m, s

    def save(self, fig, name):
        os.makedirs(self.outdir, exist_ok=True)
        ST.fold_offsets(fig)
        out = []
        for ext in self.formats:
            p = os.path.join(self.outdir, f"{name}.{ext}")
            ST.save(fig, p)
            out.append(p)
        if self.keep:
            self.figures[name] = fig
        else:
            plt.close(fig)
        self.log(f"wrote {', '.join(shown(p) for p in out)}")
        return out

    def caption(self, name, text):
        self.captions[name] = text

    def skip(self, name, why):
        self.log(f"skip {name}: {why}")
        return []


def _split(t):
    """(wet, dry) sub-tables by capillary.enabled."""
    if "capillary.enabled" not in t:
        raise DataError("sweep.csv has no capillary.enabled column")
    w = truthy(t["capillary.enabled"])
    return t.where(w), t.where(~w)


def _xerr(t):
    return t["p_cf_mean"].astype(float), t["p_cf_stderr"].astype(float)


def _fit_line(ax, f, x, style, label):
    if not f:
        return
    lo = 0.0 if np.nanmin(x) > 0 else float(np.nanmin(x))
    xx = np.linspace(lo, float(np.nanmax(x)) * 1.05, 50)
    ax.plot(xx, f["intercept"] + f["slope"] * xx, ls="--", color=style["color"], lw=1, label=label)


def _points(ax, x, xe, y, ye, style, label=None):
    ax.errorbar(x, y, xerr=xe, yerr=ye, ls="none", marker=style["marker"], color=style["color"], mfc="none" if style is DRY else style["color"],
                ms=4, capsize=2, label=label or style.get("label"))


def _legend_below(ax, ncol=1, handles=None, labels=None, offset=-0.22):
    """The legend under the axes (below the x label): never on the data."""
    kw = dict(loc="upper center", bbox_to_anchor=(0.5, offset), ncol=ncol, fontsize=7, frameon=False,
              handlelength=1.6, borderaxespad=0.0)
    if handles is not None:
        return ax.legend(handles, labels, **kw)
    return ax.legend(**kw)


# ---------------------------------------------------------------- Fig. 3

def fig3_pressure_cycles(run, ctx, title=""):
    """title: what the run is (wet/dry, P_init), never its directory name."""
    name = "fig3_pressure_cycles"
    cyc = run.cycles
    if cyc is None or len(cyc) == 0:
        return ctx.skip(name, f"{run.path} has no cycles.csv (no shear cycle finished yet)")
    ts = run.timeseries
    start = float(np.nanmin(cyc["start_step"]))
    lengths = cyc["end_step"] - cyc["start_step"]
    spc = float(np.median(lengths))
    if spc <= 0:
        return ctx.skip(name, f"{run.path}: cycles.csv has cycles of no length")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.4))
    if ts is not None and len(ts) > 0 and "p_cf" in ts:
        x = (ts["step"] - start) / spc
        ok = x >= 0
        ax.plot(x[ok], ts["p_cf"][ok], lw=0.5, color="0.35", label=r"$P_{\rm cf}$ (samples)")
    phases = cyc["phase"]
    for ph, (color, lab) in PHASE_STYLE.items():
        m = phases == ph
        if m.any():
            a = (float(np.min(cyc["start_step"][m])) - start) / spc
            b = (float(np.max(cyc["end_step"][m])) - start) / spc
            ax.axvspan(a, b, color=color, alpha=0.12, lw=0, label=lab)
    xm = ((cyc["start_step"] + cyc["end_step"]) / 2 - start) / spc
    ax.plot(xm, cyc["p_cf"], "o", ms=3.5, color="tab:red", label=r"cycle mean of $P_{\rm cf}$")
    p_init = run.p_init()
    if np.isfinite(p_init):
        ax.axhline(p_init, color="black", ls="--", lw=0.8, label=rf"$P_{{\rm init}}$ = {p_init:g}")
    ax.set_xlabel(r"shear cycles $C_{\rm n}$")
    ax.set_ylabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_xlim(left=0)
    ax.set_title(title or "confining pressure over the cycles")
    _legend_below(ax, ncol=2)
    ctx.caption(name, "Confining pressure P_cf on the walls over the shear cycles C_n: samples (grey line), "
                      "cycle means (red dots), the phases of the protocol (shaded) and the imposed P_init "
                      "(dashed line). No error bars: single samples and single-cycle means.")
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 4

def fig4_ediss_vs_pcf(t, ctx):
    name = "fig4_ediss_vs_pcf"
    wet, dry = _split(t)
    if len(wet) == 0 and len(dry) == 0:
        return ctx.skip(name, "no complete runs in sweep.csv")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.6))
    rec = {}
    for sub, style in ((dry, DRY), (wet, WET)):
        if len(sub) == 0:
            ctx.log(f"{name}: no {style['label']} runs")
            continue
        x, xe = _xerr(sub)
        y, ye = ctx.energy(sub, "e_diss")
        _points(ax, x, xe, y, ye, style)
        f = F.fit(x, y, ye)
        rec[style["label"]] = f
        _fit_line(ax, f, x, style, F.label(f"{style['label']} fit", f))
    ctx.fits[name] = rec
    ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_ylabel(ctx.elabel(r"$E_{\rm diss}$"))
    ax.set_xlim(left=0)
    _legend_below(ax)
    ax.set_title("dissipated energy vs confining pressure")
    ctx.caption(name, "Dissipated energy E_diss = E_l + E_bb per cycle" + ("" if ctx.totals else " per particle") +
                " against the confining pressure P_cf, dry (open squares) and wet (filled circles), one point per P_init "
                "(the seeds pooled); " + FITS + ". " + ERRBAR)
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 5

def fig5_ebb_el_vs_pcf(t, ctx):
    """E_l (top) and E_bb (bottom) on their own y axes (E_bb is an order of magnitude
    smaller: on one axis it is squashed near 0), shared P_cf axis; the crossover of the
    two fits marked on both."""
    name = "fig5_ebb_el_vs_pcf"
    wet, _ = _split(t)
    if len(wet) == 0:
        return ctx.skip(name, "no complete wet runs in sweep.csv")
    x, xe = _xerr(wet)
    fig, (ax_l, ax_bb) = plt.subplots(2, 1, figsize=(COLUMN_IN, 4.4), sharex=True)
    rec = {}
    for ax, col, sym, style in ((ax_l, "e_l_balance", r"$E_{\rm l}$", dict(color="tab:green", marker="^")),
                                (ax_bb, "e_bb", r"$E_{\rm bb}$", dict(color="tab:blue", marker="o"))):
        y, ye = ctx.energy(wet, col)
        ax.errorbar(x, y, xerr=xe, yerr=ye, ls="none", marker=style["marker"], color=style["color"], ms=4, capsize=2, label=sym)
        f = F.fit(x, y, ye)
        rec["e_bb" if col == "e_bb" else "e_l"] = f
        _fit_line(ax, f, x, style, F.label("fit", f))  # one series per panel: no name needed
        ax.set_ylabel(ctx.elabel(sym))
    xc, xc_se = F.crossover_with_error(rec.get("e_bb"), rec.get("e_l"))
    rec["crossover_p_cf"] = xc
    rec["crossover_p_cf_stderr"] = xc_se
    if xc is not None and np.isfinite(xc) and 0 <= xc <= 1.5 * float(np.nanmax(x)):
        for ax in (ax_l, ax_bb):
            if xc_se is not None and np.isfinite(xc_se) and ax is ax_bb:
                ax.axvspan(xc - xc_se, xc + xc_se, color="0.85", lw=0, zorder=0)
            ax.axvline(xc, color="0.5", ls=":", lw=1, label=f"fits cross at $P_{{\\rm cf}}$ = {F.pm_round(xc, xc_se, 2)}" if ax is ax_bb else None)
    else:  # say so in the figure: no crossover among the measured pressures
        why = ("the fits do not cross (parallel)" if xc is None or not np.isfinite(xc) else
               f"no crossover (the fits cross at $P_{{\\rm cf}}$ = {F.pm_round(xc, xc_se)})")
        ax_bb.plot([], [], ls="none", label=why)
    ctx.fits[name] = rec
    ax_bb.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax_bb.set_xlim(left=0)
    ax_l.set_title(r"wet: contact losses $E_{\rm l}$ and bridge rupture $E_{\rm bb}$")
    ax_l.legend(loc="upper center", bbox_to_anchor=(0.5, -0.04), fontsize=7, frameon=False, borderaxespad=0.0)
    _legend_below(ax_bb, offset=-0.3)
    fig.subplots_adjust(hspace=0.62)
    ctx.caption(name, "Wet runs: friction and inelasticity losses E_l (from the energy balance, top) and the "
                      "bridge rupture energy E_bb (bottom) per cycle" + ("" if ctx.totals else " per particle") +
                      " against P_cf (one point per P_init, the seeds pooled), each on its own axis; " + FITS + "; "
                      "dotted: where the two fits cross, ± its standard error by error propagation (grey band). " + ERRBAR)
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 6

def alpha_profile(runs, totals=False):
    """Per α bin over the measure cycles of `runs` (seeds of one point), branch 'all':
    dict(alpha, e_bb, e_bb_se, d2, d2_se, cycles, runs, per_time) or None.

    E_bb is a rate: the bin's rupture energy over the time spent in it, e_bb/(steps·dt)
    (per τc; dt from the run's config.toml [time] dt, default 0.02), per system particle
    unless totals — the outer bins last about 3× longer than the central one, so a sum
    per bin would mostly show the time spent there. Without a `steps` column (older
    outputs) it is the sum per bin and per cycle (per_time False). D²min is the mean over
    the D²min intervals centred in the bin (already intensive). Per run: the mean over its
    measured cycles with the autocorrelation-corrected error (stats.series_stats); over
    the runs: pooled like the sweep points (stats.pool_seeds: error across the runs when
    ≥ 2, else the run's error)."""
    per_run = []
    ncyc = 0
    alpha = {}
    per_time = True
    for run in runs:
        b = run.alpha_bins
        if b is None or len(b) == 0:
            continue
        m = (b["phase"] == "measure") & (b["branch"] == "all")
        if not m.any():
            continue
        b = b.where(m)
        n = 1.0 if totals else run.n_system()
        if not np.isfinite(n):
            n = 1.0 if totals else np.nan
        dt = run.dt() if hasattr(run, "dt") else 0.02
        has_steps = "steps" in b and np.isfinite(b["steps"]).all() and (b["steps"] > 0).any()
        per_time = per_time and has_steps
        ncyc += len(np.unique(b["cycle"]))
        bins = {}
        for k in range(len(b)):
            i = int(b["bin"][k])
            alpha[i] = 0.5 * (b["alpha_lo"][k] + b["alpha_hi"][k])
            e = b["e_bb"][k] / n
            if has_steps:
                e = e / (b["steps"][k] * dt) if b["steps"][k] > 0 else np.nan
            bins.setdefault(i, ([], []))
            bins[i][0].append(e)
            bins[i][1].append(b["d2min_mean"][k])
        per_run.append({i: (S.series_stats(v[0]), S.series_stats(v[1])) for i, v in bins.items()})
    if not per_run:
        return None
    idx = sorted(alpha)

    def pooled(i, j):
        rs = [r[i][j] for r in per_run if i in r]
        p = S.pool_seeds([x["mean"] for x in rs], [x["se"] for x in rs])
        return p["mean"], p["se"]

    out = {"alpha": np.array([alpha[i] for i in idx]), "cycles": ncyc, "runs": len(per_run), "per_time": per_time}
    eb = [pooled(i, 0) for i in idx]
    d2 = [pooled(i, 1) for i in idx]
    out["e_bb"], out["e_bb_se"] = np.array([a for a, _ in eb]), np.array([b for _, b in eb])
    out["d2"], out["d2_se"] = np.array([a for a, _ in d2]), np.array([b for _, b in d2])
    return out


def _alpha_panel(ax, prof, ctx, title):
    rate = prof.get("per_time", False)
    ax.errorbar(prof["alpha"], prof["e_bb"], yerr=prof["e_bb_se"], color="tab:blue", marker="o", ms=4, capsize=2,
                label=r"$E_{\rm bb}$ rate" if rate else r"$E_{\rm bb}$")
    ax.set_xlabel(r"shear angle $\alpha$ (degrees)")
    who = "" if ctx.totals else " per particle"
    if rate:
        ax.set_ylabel(r"$E_{\rm bb}$ rate" + who + f" ({E_RATE_UNIT})", color="tab:blue")
    else:
        ax.set_ylabel(r"$E_{\rm bb}$ per cycle" + who + f"\nin the α bin ({E_UNIT})", color="tab:blue")
    ax.tick_params(axis="y", colors="tab:blue")
    ax2 = ax.twinx()
    ax2.errorbar(prof["alpha"], prof["d2"], yerr=prof["d2_se"], color="tab:red", marker="s", ms=4, capsize=2, label=r"$D^2_{\rm min}$")
    ax2.set_ylabel(rf"$D^2_{{\rm min}}$ per interval ({D2_UNIT})", color="tab:red")
    ax2.tick_params(axis="y", colors="tab:red")
    ax.set_title(title)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    _legend_below(ax, ncol=2, handles=h1 + h2, labels=l1 + l2)
    return ax2


def fig6_alpha(groups, ctx):
    """groups: list of (key, title, [Run, ...]) — one panel each (the paper: low and high
    P_init); key names the panel in fits.json."""
    name = "fig6_alpha"
    panels = []
    runs_of = {key: runs for key, _, runs in groups}
    for key, title, runs in groups:
        prof = alpha_profile(runs, ctx.totals)
        if prof is None:
            ctx.log(f"{name}: {key}: no measure cycles in alpha_bins.csv")
            continue
        panels.append((key, f"{title}\n{prof['cycles']} measured cycles", prof))
    if not panels:
        return ctx.skip(name, "no run with measure cycles in alpha_bins.csv")
    fig, axes = plt.subplots(len(panels), 1, figsize=(COLUMN_IN, 2.9 * len(panels)), squeeze=False)
    rec = {}
    for ax, (key, title, prof) in zip(axes[:, 0], panels):
        _alpha_panel(ax, prof, ctx, title)
        ok = np.isfinite(prof["e_bb"]) & np.isfinite(prof["d2"])
        corr = float(np.corrcoef(prof["e_bb"][ok], prof["d2"][ok])[0, 1]) if ok.sum() > 2 and np.ptp(prof["e_bb"][ok]) > 0 and np.ptp(prof["d2"][ok]) > 0 else None
        rec[key] = {"corr_e_bb_d2min": corr, "cycles": prof["cycles"], "runs": len(runs_of[key]),
                    "e_bb_unit": ("per τc (e_bb / (steps·dt))" if prof["per_time"] else "per α bin per cycle") +
                                 ("" if ctx.totals else " per particle"),
                    "d2min_unit": "mean per D²min interval"}
    ctx.fits[name] = rec
    fig.subplots_adjust(hspace=0.75)
    ctx.caption(name, "Rate of bridge rupture energy E_bb (left axis, blue: the energy of the ruptures in the bin "
                      "over the time spent in it, steps × dt, per τc) and the mean non-affine displacement D²min "
                      "per D²min interval (right axis, red) per bin of the shear angle α over the measured cycles "
                      "of the wet runs at the lowest and the highest P_init. Both are per unit time or per interval, "
                      "so the outer bins, where α turns and which last about 3× longer, are not inflated. "
                      "Error bars: the standard error of each bin's mean: across the seeds when ≥ 2, else over "
                      "the measured cycles corrected for their autocorrelation (docs/statistics.md).")
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 7

def fig7_d2min_vs_pcf(t, ctx):
    name = "fig7_d2min_vs_pcf"
    wet, dry = _split(t)
    if len(wet) == 0 and len(dry) == 0:
        return ctx.skip(name, "no complete runs in sweep.csv")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.6))
    rec = {}
    for sub, style in ((wet, WET), (dry, DRY)):
        if len(sub) == 0:
            continue
        x, xe = _xerr(sub)
        y, ye = sub["d2min_mean_mean"].astype(float), sub["d2min_mean_stderr"].astype(float)
        if not np.isfinite(y).any():
            ctx.log(f"{name}: no D²min values for the {style['label']} runs")
            continue
        _points(ax, x, xe, y, ye, style)
        f = F.fit(x, y, ye)
        rec[style["label"]] = f
        _fit_line(ax, f, x, style, F.label(f"{style['label']} fit", f))
    if not rec:
        plt.close(fig)
        return ctx.skip(name, "no D²min values in sweep.csv")
    ctx.fits[name] = rec
    ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_ylabel(rf"mean $D^2_{{\rm min}}$ ({D2_UNIT})")
    ax.set_xlim(left=0)
    _legend_below(ax)
    ax.set_title("non-affine motion vs confining pressure")
    ctx.caption(name, "Mean non-affine displacement D²min (over particles, D²min intervals and the measured cycles) "
                      "against P_cf, wet and dry, one point per P_init (the seeds pooled); " + FITS + ". " + ERRBAR)
    return ctx.save(fig, name)


# ---------------------------------------------------------------- budget per channel

def _grouped(t, ctx):
    """Means per P_init (over the points at that P_init): x, and each channel's value (nan
    for a channel the runs do not write)."""
    p = t["protocol.p_init"].astype(float) if "protocol.p_init" in t else t["p_cf_mean"].astype(float)
    keys = np.unique(p[np.isfinite(p)])
    rows = []
    for k in keys:
        sub = t.where(p == k)
        r = {"x": float(np.nanmean(sub["p_cf_mean"]))}
        for col, _, _ in CHANNELS + [("e_diss", "", "")]:
            m, _s = ctx.energy(sub, col)
            r[col] = float(np.nanmean(m)) if np.isfinite(m).any() else float("nan")
        rows.append(r)
    rows.sort(key=lambda r: r["x"])
    return rows


def fig_budget_channels(t, ctx):
    """Per channel, stacked: the energy (top row) and its fraction of the sum of the
    channels (bottom row), wet and dry side by side at one column width."""
    name = "fig_budget_channels"
    wet, dry = _split(t)
    panels = [(lab, sub) for lab, sub in (("wet", wet), ("dry", dry)) if len(sub) > 0]
    if not panels:
        return ctx.skip(name, "no complete runs in sweep.csv")
    fig, axes = plt.subplots(2, len(panels), figsize=(COLUMN_IN, 4.4), squeeze=False, sharey="row", sharex="col")
    handles = {}
    for c, (lab, sub) in enumerate(panels):
        ax, axf = axes[0][c], axes[1][c]
        rows = _grouped(sub, ctx)
        # one bar per pressure, evenly spaced and labelled with its P_cf: on a P_cf axis
        # the bars of the close low pressures are too thin to read at one column width
        x = np.arange(len(rows), dtype=float)
        width = 0.7
        vals = {col: np.nan_to_num(np.array([r[col] for r in rows])) for col, _, _ in CHANNELS}
        total = sum(vals.values())
        bottom, fbottom = np.zeros(len(rows)), np.zeros(len(rows))
        for col, clab, color in CHANNELS:
            v = vals[col]
            if lab == "dry" and col == "e_bb" and not np.any(v):
                continue
            frac = np.divide(v, total, out=np.zeros_like(v), where=total > 0)
            h = ax.bar(x, v, width=width, bottom=bottom, color=color, label=clab, edgecolor="white", lw=0.4)
            axf.bar(x, frac, width=width, bottom=fbottom, color=color, edgecolor="white", lw=0.4)
            handles.setdefault(clab, h)
            bottom += v
            fbottom += frac
        (m,) = ax.plot(x, [r["e_diss"] for r in rows], "k_", ms=8, mew=1.5, label=r"$E_{\rm diss}$ from the balance")
        handles.setdefault(m.get_label(), m)
        ax.set_title(lab)
        axf.set_ylim(0, 1)
        axf.set_xticks(x, [f"{r['x']:.2g}" for r in rows])
        axf.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
        axf.tick_params(axis="x", labelrotation=90)
    axes[0][0].set_ylabel(ctx.elabel("energy"))
    axes[1][0].set_ylabel("fraction of the losses")
    fig.legend(list(handles.values()), list(handles.keys()), loc="upper center", bbox_to_anchor=(0.5, -0.045), ncol=2,
               fontsize=7, frameon=False)
    fig.suptitle("dissipation per channel", fontsize=8)
    fig.subplots_adjust(hspace=0.3, wspace=0.15)
    ctx.caption(name, "Energy dissipated per cycle" + ("" if ctx.totals else " per particle") + " in each channel "
                      "(bridge rupture E_bb, normal and tangential damping, Coulomb slip), stacked, one bar per P_init "
                      "(labelled with its P_cf, evenly spaced) "
                      "(top; black bars: E_diss from the energy balance), and each channel's fraction of their sum "
                      "(bottom); means over the seed-pooled points at each P_init. No error bars: see Fig. 4 for the spread.")
    return ctx.save(fig, name)


# ---------------------------------------------------------------- shear-rate study

def fig_shear_rate(t, ctx):
    """E_diss vs P_cf with one series per shear period T (quasi-static check)."""
    name = "fig_shear_rate"
    periods = np.unique(t["protocol.period"].astype(float))
    wet, dry = _split(t)
    panels = [(lab, sub) for lab, sub in (("wet", wet), ("dry", dry)) if len(sub) > 0]
    fig, axes = plt.subplots(len(panels), 1, figsize=(COLUMN_IN, 4.4 * len(panels)), squeeze=False)
    cmap = plt.get_cmap("viridis")
    rec = {}
    for ax, (lab, sub) in zip(axes[:, 0], panels):
        rec[lab] = {}
        for k, T in enumerate(periods):
            s = sub.where(sub["protocol.period"].astype(float) == T)
            if len(s) == 0:
                continue
            # one legend entry per period: its marker and its fit (the points carry no label)
            style = dict(color=cmap(k / max(1, len(periods) - 1) * 0.85), marker="osD^v<>"[k % 7])
            x, xe = _xerr(s)
            y, ye = ctx.energy(s, "e_diss")
            _points(ax, x, xe, y, ye, style)
            f = F.fit(x, y, ye)
            rec[lab][f"{T:g}"] = f
            if f:
                lo = 0.0 if np.nanmin(x) > 0 else float(np.nanmin(x))
                xx = np.linspace(lo, float(np.nanmax(x)) * 1.05, 50)
                ax.plot(xx, f["intercept"] + f["slope"] * xx, ls="--", lw=1, color=style["color"],
                        marker=style["marker"], markevery=[], label=F.label(f"T = {T:g}", f))
        ax.set_title(f"{lab}: $E_{{\\rm diss}}$ at {len(periods)} shear periods T ($\\tau_c$)")
        ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
        ax.set_ylabel(ctx.elabel(r"$E_{\rm diss}$"))
        ax.set_xlim(left=0)
        _legend_below(ax)
    ctx.fits[name] = rec
    fig.subplots_adjust(hspace=1.15)
    ctx.caption(name, "E_diss against P_cf for each shear period T (quasi-static check): one point per P_init "
                      "(the seeds pooled); " + FITS + ". " + ERRBAR)
    return ctx.save(fig, name)
