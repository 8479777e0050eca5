"""The paper's figures (Figs. 3-7) and a budget-per-channel figure, from wetdem outputs.

Every figure function takes the data and a Context (output folder, units, the fits
record, a logger) and returns the files it wrote, or [] after saying why it could not be
drawn: a missing run, no dry runs, no measure cycles yet... never an exception for
missing data. Energies are per cycle per system particle unless --totals (then per
cycle, the whole pack); the unit is in every axis label. x is the measured confining
pressure P_cf (mean over the measure cycles, error bars the standard error), as in the
paper.
"""
import os

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import fits as F  # noqa: E402
from .data import DataError, truthy  # noqa: E402

E_UNIT = r"$\bar m\,\bar d^{2}/\tau_c^{2}$"
P_UNIT = r"$\bar m/\tau_c^{2}$"
D2_UNIT = r"$\bar d^{2}$"
WET = dict(color="tab:red", marker="o", label="wet")
DRY = dict(color="black", marker="s", label="dry")
PHASE_STYLE = {
    "shear_servo": ("tab:orange", "phase A: top wall under $P_{\\rm init}$"),
    "shear_fixed": ("tab:blue", "phase B: both walls fixed"),
    "measure": ("tab:green", "measured cycles"),
}
CHANNELS = [
    ("e_bb", r"$E_{\rm bb}$ bridge rupture", "tab:blue"),
    ("e_damp_n", r"normal damping", "tab:orange"),
    ("e_damp_t", r"tangential damping", "tab:green"),
    ("e_slip", r"Coulomb slip", "tab:purple"),
]


def shown(p):
    """A path for messages: relative when below the working directory."""
    r = os.path.relpath(p)
    return p if r.startswith("..") else r


class Context:
    def __init__(self, outdir, totals=False, formats=("png", "pdf"), log=print):
        self.outdir = outdir
        self.totals = totals
        self.formats = formats
        self.log = log
        self.fits = {"units": "per cycle (totals over the pack)" if totals else "per cycle per system particle",
                     "x": "p_cf_mean (measure-cycle mean of P_cf)"}

    def elabel(self, sym):
        return f"{sym} per cycle" + ("" if self.totals else " per particle") + f" ({E_UNIT})"

    def energy(self, t, col):
        """(mean, stderr) of an energy column of sweep.csv in the chosen unit."""
        m, s = t[col + "_mean"].astype(float), t[col + "_stderr"].astype(float)
        if not self.totals:
            n = t["n_system"].astype(float)
            m, s = m / n, s / n
        return m, s

    def save(self, fig, name):
        os.makedirs(self.outdir, exist_ok=True)
        out = []
        for ext in self.formats:
            p = os.path.join(self.outdir, f"{name}.{ext}")
            kw = {"metadata": {"CreationDate": None}} if ext == "pdf" else {"dpi": 150}
            fig.savefig(p, bbox_inches="tight", **kw)
            out.append(p)
        plt.close(fig)
        self.log(f"wrote {', '.join(shown(p) for p in out)}")
        return out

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
                ms=6, capsize=2, label=label or style["label"])


# ---------------------------------------------------------------- Fig. 3

def fig3_pressure_cycles(run, ctx, title=""):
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
    fig, ax = plt.subplots(figsize=(7, 3.6))
    if ts is not None and len(ts) > 0 and "p_cf" in ts:
        x = (ts["step"] - start) / spc
        ok = x >= 0
        ax.plot(x[ok], ts["p_cf"][ok], lw=0.6, color="0.35", label=r"$P_{\rm cf}$ (samples)")
    phases = cyc["phase"]
    for ph, (color, lab) in PHASE_STYLE.items():
        m = phases == ph
        if m.any():
            a = (float(np.min(cyc["start_step"][m])) - start) / spc
            b = (float(np.max(cyc["end_step"][m])) - start) / spc
            ax.axvspan(a, b, color=color, alpha=0.12, lw=0, label=lab)
    xm = ((cyc["start_step"] + cyc["end_step"]) / 2 - start) / spc
    ax.plot(xm, cyc["p_cf"], "o", ms=4, color="tab:red", label=r"cycle mean of $P_{\rm cf}$")
    ax.set_xlabel(r"shear cycles $C_{\rm n}$")
    ax.set_ylabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_xlim(left=0)
    ax.set_title(title or f"{run.name}: confining pressure over the cycles", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 4

def fig4_ediss_vs_pcf(t, ctx):
    name = "fig4_ediss_vs_pcf"
    wet, dry = _split(t)
    if len(wet) == 0 and len(dry) == 0:
        return ctx.skip(name, "no complete runs in sweep.csv")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    rec = {}
    for sub, style in ((dry, DRY), (wet, WET)):
        if len(sub) == 0:
            ctx.log(f"{name}: no {style['label']} runs")
            continue
        x, xe = _xerr(sub)
        y, ye = ctx.energy(sub, "e_diss")
        _points(ax, x, xe, y, ye, style)
        f = F.linear_fit(x, y)
        rec[style["label"]] = f
        _fit_line(ax, f, x, style, F.label(f"{style['label']} fit", f))
    ctx.fits[name] = rec
    ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_ylabel(ctx.elabel(r"$E_{\rm diss}=E_{\rm l}+E_{\rm bb}$"))
    ax.set_xlim(left=0)
    ax.legend(fontsize=7)
    ax.set_title("dissipated energy vs confining pressure (mean ± s.e. over the measured cycles)", fontsize=8)
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 5

def fig5_ebb_el_vs_pcf(t, ctx):
    name = "fig5_ebb_el_vs_pcf"
    wet, _ = _split(t)
    if len(wet) == 0:
        return ctx.skip(name, "no complete wet runs in sweep.csv")
    x, xe = _xerr(wet)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    rec = {}
    for col, sym, style in (("e_bb", r"$E_{\rm bb}$", dict(color="tab:blue", marker="o")),
                            ("e_l_balance", r"$E_{\rm l}$", dict(color="tab:green", marker="^"))):
        y, ye = ctx.energy(wet, col)
        ax.errorbar(x, y, xerr=xe, yerr=ye, ls="none", marker=style["marker"], color=style["color"], ms=6, capsize=2, label=sym)
        f = F.linear_fit(x, y)
        rec["e_bb" if col == "e_bb" else "e_l"] = f
        _fit_line(ax, f, x, style, F.label(f"{sym} fit", f))
    xc = F.crossover(rec.get("e_bb"), rec.get("e_l"))
    rec["crossover_p_cf"] = xc
    if xc is not None and np.isfinite(xc) and 0 <= xc <= 1.5 * float(np.nanmax(x)):
        ax.axvline(xc, color="0.5", ls=":", lw=1, label=f"crossover $P_{{\\rm cf}}$ ≈ {F.fmt(xc)}")
    ctx.fits[name] = rec
    ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_ylabel(ctx.elabel("energy"))
    ax.set_xlim(left=0)
    ax.legend(fontsize=7)
    ax.set_title(r"wet: bridge rupture $E_{\rm bb}$ and friction + inelasticity $E_{\rm l}$ (energy balance)", fontsize=8)
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 6

def alpha_profile(runs, totals=False):
    """Per α bin over the measure cycles of `runs`, branch 'all':
    dict(alpha, e_bb, e_bb_se, d2, d2_se, cycles) or None."""
    per_bin = {}
    alpha = {}
    ncyc = 0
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
        ncyc += len(np.unique(b["cycle"]))
        for k in range(len(b)):
            i = int(b["bin"][k])
            alpha[i] = 0.5 * (b["alpha_lo"][k] + b["alpha_hi"][k])
            per_bin.setdefault(i, ([], []))
            per_bin[i][0].append(b["e_bb"][k] / n)
            per_bin[i][1].append(b["d2min_mean"][k])
    if not per_bin:
        return None

    def ms(v):
        v = np.asarray(v, dtype=float)
        v = v[np.isfinite(v)]
        if len(v) == 0:
            return np.nan, np.nan
        return float(v.mean()), float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else np.nan

    idx = sorted(per_bin)
    out = {"alpha": np.array([alpha[i] for i in idx]), "cycles": ncyc}
    eb = [ms(per_bin[i][0]) for i in idx]
    d2 = [ms(per_bin[i][1]) for i in idx]
    out["e_bb"], out["e_bb_se"] = np.array([a for a, _ in eb]), np.array([b for _, b in eb])
    out["d2"], out["d2_se"] = np.array([a for a, _ in d2]), np.array([b for _, b in d2])
    return out


def _alpha_panel(ax, prof, ctx, title):
    ax.errorbar(prof["alpha"], prof["e_bb"], yerr=prof["e_bb_se"], color="tab:blue", marker="o", ms=5, capsize=2, label=r"$E_{\rm bb}$")
    ax.set_xlabel(r"shear angle $\alpha$ (degrees)")
    ax.set_ylabel(ctx.elabel(r"$E_{\rm bb}$").replace("per cycle", "per α bin per cycle"), color="tab:blue")
    ax.tick_params(axis="y", colors="tab:blue")
    ax2 = ax.twinx()
    ax2.errorbar(prof["alpha"], prof["d2"], yerr=prof["d2_se"], color="tab:red", marker="s", ms=5, capsize=2, label=r"$D^2_{\rm min}$")
    ax2.set_ylabel(rf"$D^2_{{\rm min}}$ ({D2_UNIT}, mean over particles)", color="tab:red")
    ax2.tick_params(axis="y", colors="tab:red")
    ax.set_title(title, fontsize=9)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")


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
        panels.append((key, f"{title}  ({prof['cycles']} cycles)", prof))
    if not panels:
        return ctx.skip(name, "no run with measure cycles in alpha_bins.csv")
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.8), squeeze=False)
    rec = {}
    for ax, (key, title, prof) in zip(axes[0], panels):
        _alpha_panel(ax, prof, ctx, title)
        ok = np.isfinite(prof["e_bb"]) & np.isfinite(prof["d2"])
        corr = float(np.corrcoef(prof["e_bb"][ok], prof["d2"][ok])[0, 1]) if ok.sum() > 2 and np.ptp(prof["e_bb"][ok]) > 0 and np.ptp(prof["d2"][ok]) > 0 else None
        rec[key] = {"corr_e_bb_d2min": corr, "cycles": prof["cycles"], "runs": len(runs_of[key])}
    ctx.fits[name] = rec
    fig.tight_layout()
    return ctx.save(fig, name)


# ---------------------------------------------------------------- Fig. 7

def fig7_d2min_vs_pcf(t, ctx):
    name = "fig7_d2min_vs_pcf"
    wet, dry = _split(t)
    if len(wet) == 0 and len(dry) == 0:
        return ctx.skip(name, "no complete runs in sweep.csv")
    fig, ax = plt.subplots(figsize=(5.5, 4))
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
        f = F.linear_fit(x, y)
        rec[style["label"]] = f
        _fit_line(ax, f, x, style, F.label(f"{style['label']} fit", f))
    if not rec:
        plt.close(fig)
        return ctx.skip(name, "no D²min values in sweep.csv")
    ctx.fits[name] = rec
    ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_ylabel(rf"mean $D^2_{{\rm min}}$ ({D2_UNIT})")
    ax.set_xlim(left=0)
    ax.legend(fontsize=7)
    ax.set_title("non-affine motion (mean over particles, time and the measured cycles)", fontsize=8)
    return ctx.save(fig, name)


# ---------------------------------------------------------------- budget per channel

def _grouped(t, ctx):
    """Means per P_init (over seeds/repeats): x, and each channel's value."""
    p = t["protocol.p_init"].astype(float) if "protocol.p_init" in t else t["p_cf_mean"].astype(float)
    keys = np.unique(p[np.isfinite(p)])
    rows = []
    for k in keys:
        sub = t.where(p == k)
        r = {"x": float(np.nanmean(sub["p_cf_mean"]))}
        for col, _, _ in CHANNELS + [("e_diss", "", "")]:
            m, _s = ctx.energy(sub, col)
            r[col] = float(np.nanmean(m))
        rows.append(r)
    rows.sort(key=lambda r: r["x"])
    return rows


def fig_budget_channels(t, ctx):
    name = "fig_budget_channels"
    wet, dry = _split(t)
    panels = [(lab, sub) for lab, sub in (("wet", wet), ("dry", dry)) if len(sub) > 0]
    if not panels:
        return ctx.skip(name, "no complete runs in sweep.csv")
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4), squeeze=False, sharey=True)
    for ax, (lab, sub) in zip(axes[0], panels):
        rows = _grouped(sub, ctx)
        x = np.array([r["x"] for r in rows])
        width = 0.6 * (float(np.min(np.diff(x))) if len(x) > 1 and np.min(np.diff(x)) > 0 else 0.05)
        bottom = np.zeros(len(rows))
        for col, clab, color in CHANNELS:
            v = np.nan_to_num(np.array([r[col] for r in rows]))
            if lab == "dry" and col == "e_bb" and not np.any(v):
                continue
            ax.bar(x, v, width=width, bottom=bottom, color=color, label=clab, edgecolor="white", lw=0.5)
            bottom += v
        ax.plot(x, [r["e_diss"] for r in rows], "k_", ms=14, mew=2, label=r"$E_{\rm diss}$ from the balance")
        ax.set_title(f"{lab}: dissipation per channel", fontsize=9)
        ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
        ax.legend(fontsize=7, loc="upper left")
    axes[0][0].set_ylabel(ctx.elabel("dissipated energy"))
    fig.tight_layout()
    return ctx.save(fig, name)


# ---------------------------------------------------------------- shear-rate study

def fig_shear_rate(t, ctx):
    """E_diss vs P_cf with one series per shear period T (quasi-static check)."""
    name = "fig_shear_rate"
    periods = np.unique(t["protocol.period"].astype(float))
    wet, dry = _split(t)
    panels = [(lab, sub) for lab, sub in (("wet", wet), ("dry", dry)) if len(sub) > 0]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4), squeeze=False)
    cmap = plt.get_cmap("viridis")
    rec = {}
    for ax, (lab, sub) in zip(axes[0], panels):
        rec[lab] = {}
        for k, T in enumerate(periods):
            s = sub.where(sub["protocol.period"].astype(float) == T)
            if len(s) == 0:
                continue
            style = dict(color=cmap(k / max(1, len(periods) - 1) * 0.85), marker="osD^v<>"[k % 7], label=f"T = {T:g}")
            x, xe = _xerr(s)
            y, ye = ctx.energy(s, "e_diss")
            _points(ax, x, xe, y, ye, style)
            f = F.linear_fit(x, y)
            rec[lab][f"{T:g}"] = f
            _fit_line(ax, f, x, style, F.label("fit", f))
        ax.set_title(f"{lab}: $E_{{\\rm diss}}$ at {len(periods)} shear periods T ($\\tau_c$)", fontsize=9)
        ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
        ax.set_ylabel(ctx.elabel(r"$E_{\rm diss}$"))
        ax.set_xlim(left=0)
        ax.legend(fontsize=6)
    ctx.fits[name] = rec
    fig.tight_layout()
    return ctx.save(fig, name)
