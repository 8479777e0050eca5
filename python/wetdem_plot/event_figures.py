"""`wetdem plot` figures of where and how the energy goes (docs/dissipation.md): from
profiles.csv (output.profiles) and events.csv (output.events) of shear-cell runs.

  fig_loss_profiles        loss per channel per cycle and unit area against the height in the
                           cell, wet and dry, at the lowest and the highest P_init
  fig_bridge_lifetimes     distribution of the bridges' age at rupture
  fig_ruptures_vs_pcf      ruptures per system particle per cycle against P_cf
  fig_wall_share_vs_pcf    the share of E_bb booked on pairs with a wall disk against P_cf
  fig_reformation          how soon a ruptured pair forms a bridge again (cumulative)
  fig_estimator_interval   the paper's estimator (net decreases of N_b between samples) over
                           the true ruptures against the sampling interval, 1 step … T

Each is drawn only when its data is there and skipped with the reason otherwise (a run
without output.profiles or events, no wet run, no measured cycle), like the other figures.
The event quantities are computed in wetdem_plot.events (shared with
python/event_measures.py), over the measured cycles. Points against P_cf are the
seed-pooled points of pooled.pool (x: P_cf, mean ± error like the other figures); the y
value of a point is the mean over its seeds, its error the standard error across the
seeds when there are ≥ 2, else the run's error over its measured cycles corrected for
their autocorrelation (stats.series_stats, stats.pool_seeds). Distributions pool the
ruptures of the seeds of a group.
"""
import os

import numpy as np
import matplotlib.pyplot as plt

from . import events as EV
from . import stats as S
from .data import truthy
from .figures import _legend_below
from .style import CHANNELS, COLUMN_IN, E_UNIT, L_UNIT, P_UNIT, SEQUENCE, T_UNIT, WET

EVENT_FIGS = ["fig_bridge_lifetimes", "fig_ruptures_vs_pcf", "fig_wall_share_vs_pcf", "fig_reformation",
              "fig_estimator_interval"]
ALL = ["fig_loss_profiles"] + EVENT_FIGS
DENSITY_UNIT = E_UNIT + r" per $\bar d^{2}$"
_WINDOWS = {}


def window(path):
    """events.Window of a run directory (cached: several figures read the same events), or None."""
    path = os.path.abspath(path)
    if path not in _WINDOWS:
        try:
            _WINDOWS[path] = EV.window(path)
        except (OSError, ValueError, KeyError) as e:
            _WINDOWS[path] = None
            print(f"  {path}: events not read ({e})")
    return _WINDOWS[path]


def _note_t72(ax, w, ymax_frac=0.97, label=True):
    """Dotted vertical lines at T/72 (the paper's sampling interval) and T."""
    for x, txt in ((w.period / 72.0, "T/72"), (w.period, "T")):
        ax.axvline(x, color="0.45", ls=":", lw=0.8, zorder=0)
        if label:
            ax.text(x, ymax_frac, " " + txt, transform=ax.get_xaxis_transform(), fontsize=7, va="top", ha="left",
                    color="0.35")


def _group_windows(groups, name, ctx):
    """[(key, title, [Window, ...])] of the groups whose runs have events."""
    out = []
    for key, title, runs in groups:
        ws = [w for w in (window(r.path) for r in runs) if w is not None]
        if ws:
            out.append((key, title, ws))
        else:
            ctx.log(f"{name}: {key}: no run with events.csv and measured cycles")
    return out


# ---------------------------------------------------------------- loss profiles

def read_profile(path):
    """profiles.csv rows of the measured cycles of a run (a pandas DataFrame) or None."""
    import wetdem
    p = wetdem.stream_path(os.path.join(path, "profiles.csv"))
    if p is None:
        return None
    df = wetdem.read_csv(p)
    if df is None or len(df) == 0 or "phase" not in df:
        return None
    df = df[df["phase"] == "measure"]
    return df if len(df) else None


def profile_of(runs):
    """Per bin, over the measured cycles of `runs` (seeds of one point): the height above
    the range's bottom (mean over the cycles), and per channel the loss per cycle and unit
    area: mean and error (series_stats per run, pool_seeds over the runs). None without data."""
    per_run, heights, ncyc = [], [], 0
    for run in runs:
        df = read_profile(run.path)
        if df is None:
            continue
        bottom = df[df["bin"] == 0].set_index("cycle")["y_lo"]
        df = df.assign(h=df["y"] - df["cycle"].map(bottom))
        ncyc += df["cycle"].nunique()
        bins = np.sort(df["bin"].unique())
        rec = {"h": np.array([df.loc[df["bin"] == b, "h"].mean() for b in bins])}
        for col, _, _ in CHANNELS:
            dens = df[col] / df["area"]
            rec[col] = [S.series_stats(dens[df["bin"] == b].to_numpy()) for b in bins]
        rec["total"] = [S.series_stats(sum(df.loc[df["bin"] == b, c] / df.loc[df["bin"] == b, "area"]
                                           for c, _, _ in CHANNELS).to_numpy()) for b in bins]
        per_run.append(rec)
        heights.append(rec["h"])
    if not per_run:
        return None
    nb = min(len(h) for h in heights)
    out = {"h": np.mean([h[:nb] for h in heights], axis=0), "runs": len(per_run), "cycles": ncyc}
    for col in [c for c, _, _ in CHANNELS] + ["total"]:
        pooled = [S.pool_seeds([r[col][b]["mean"] for r in per_run], [r[col][b]["se"] for r in per_run])
                  for b in range(nb)]
        out[col] = np.array([p["mean"] for p in pooled])
        out[col + "_se"] = np.array([p["se"] for p in pooled])
    return out


def profile_groups(sweep, t):
    """[(pressure label, p_init, [(kind, runs)])]: the wet and the dry runs at the lowest and
    the highest P_init of the rows t (one sweep subset: a variant, a shear period)."""
    if len(t) == 0 or "protocol.p_init" not in t:
        return []
    p = t["protocol.p_init"].astype(float)
    wet = truthy(t["capillary.enabled"]) if "capillary.enabled" in t else np.ones(len(t), bool)
    if not np.isfinite(p).any():
        return []
    out = []
    for val in sorted({float(np.nanmin(p)), float(np.nanmax(p))}):
        kinds = []
        for kind, m in (("wet", wet), ("dry", ~wet)):
            ks = np.flatnonzero((p == val) & m)
            if len(ks):
                kinds.append((kind, [sweep.run(t["dir"][k]) for k in ks]))
        out.append((val, kinds))
    return out


def fig_loss_profiles(groups, ctx):
    """groups: profile_groups(), or [(p_init, [(kind, [run])])] for one run. One row of
    panels per pressure, one column per wet/dry; loss per cycle per area on a log x axis
    shared by all panels, the height up."""
    name = "fig_loss_profiles"
    cells = []
    for p_init, kinds in groups:
        for kind, runs in kinds:
            prof = profile_of(runs)
            if prof is None:
                ctx.log(f"{name}: {kind} at P_init = {p_init:g}: no profiles.csv with measured cycles")
                continue
            cells.append((p_init, kind, prof))
    if not cells:
        return ctx.skip(name, "no run with profiles.csv (output.profiles = true) and measured cycles")
    rows = sorted({c[0] for c in cells})
    cols = [k for k in ("wet", "dry") if any(c[1] == k for c in cells)]
    fig, axes = plt.subplots(len(rows), len(cols), figsize=(COLUMN_IN, 2.05 * len(rows) + 0.5), squeeze=False,
                             sharex=True, sharey="row")
    colours = dict((c, col) for c, _, col in CHANNELS)
    labels = dict((c, lab) for c, lab, _ in CHANNELS)
    handles = {}
    rec = {}
    positive = []
    for p_init, kind, prof in cells:
        ax = axes[rows.index(p_init)][cols.index(kind)]
        for col in [c for c, _, _ in CHANNELS] + ["total"]:
            m, se = prof[col], prof[col + "_se"]
            if not np.any(m > 0):
                continue  # a dry run's E_bb: nothing on a log axis
            colour = colours.get(col, "black")
            se = np.nan_to_num(se)
            lo = np.where(m - se > 0, m - se, m * 0.5)
            ax.fill_betweenx(prof["h"], lo, m + se, color=colour, alpha=0.25, lw=0)
            (ln,) = ax.plot(m, prof["h"], color=colour, lw=1.6 if col == "total" else 1.0,
                            ls="-" if col != "total" else "--", label=labels.get(col, "sum of the channels"))
            handles.setdefault(ln.get_label(), ln)
            positive.append(m[m > 0])
        ax.set_title(f"{kind}, $P_{{\\rm init}}$ = {p_init:g}: {prof['cycles']} cycles", fontsize=7)
        rec[f"{kind} p_init={p_init:g}"] = {"runs": prof["runs"], "cycles": prof["cycles"],
                                            **{c: [float(v) for v in prof[c]] for c in ["h", "total"]}}
    for ax in axes.ravel():
        ax.set_xscale("log")
        ax.grid(True, which="major", color="0.9", lw=0.5)
    if positive:
        allp = np.concatenate(positive)
        axes[0][0].set_xlim(max(allp.min() * 0.5, allp.max() * 1e-4), allp.max() * 2.0)
    for r in range(len(rows)):
        axes[r][0].set_ylabel(f"height above the bottom\n({L_UNIT})")
    for c in range(len(cols)):
        axes[-1][c].set_xlabel(f"loss per cycle\n({DENSITY_UNIT})")
    fig.subplots_adjust(hspace=0.45, wspace=0.12, bottom=0.11)
    # under the x labels (two lines, ≈ 0.5 in below the axes), whatever the figure's height
    fig.legend(list(handles.values()), list(handles.keys()), loc="upper center",
               bbox_to_anchor=(0.5, 0.11 - 0.6 / fig.get_figheight()), ncol=2, fontsize=7, frameon=False)
    ctx.fits[name] = rec
    ctx.caption(name, "Energy lost per cycle and unit area in each channel (bridge rupture E_bb, normal and "
                      "tangential damping, Coulomb slip; dashed: their sum) against the height above the bottom of "
                      "the profiles' range (bin centres; profiles.csv, 24 bins, Gaussian kernel), wet (left) and dry "
                      "(right) at the lowest and the highest P_init; log axis. Bands: ± the standard error of each "
                      "bin's mean over the measured cycles (corrected for their autocorrelation) or across the seeds "
                      "when ≥ 2.")
    return ctx.save(fig, name)


# ---------------------------------------------------------------- events: distributions

def fig_bridge_lifetimes(groups, ctx):
    """groups: [(key, title, [Run])] (the wet runs at the lowest and highest P_init)."""
    name = "fig_bridge_lifetimes"
    gw = _group_windows(groups, name, ctx)
    ages = [(key, title, ws, np.concatenate([w.ages() for w in ws])) for key, title, ws in gw]
    ages = [a for a in ages if np.any(a[3] > 0)]
    if not ages:
        return ctx.skip(name, "no rupture in the measured cycles of a run with events.csv")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.6))
    lo = min(float(np.min(a[3][a[3] > 0])) for a in ages)
    hi = max(float(np.max(a[3])) for a in ages)
    per_decade = 8
    edges = 10.0 ** np.arange(np.floor(np.log10(lo)), np.log10(hi) + 1.0 / per_decade, 1.0 / per_decade)
    rec = {}
    for k, (key, title, ws, a) in enumerate(ages):
        n, _ = np.histogram(a[a > 0], bins=edges)
        frac = n / len(a) * per_decade  # per decade of age
        ax.stairs(frac, edges, color=SEQUENCE[k % len(SEQUENCE)], lw=1.2,
                  label=f"{title.split(chr(10))[0]}: {len(a)} ruptures, {len(ws)} run(s)")
        rec[key] = {"ruptures": int(len(a)), "median_age": float(np.median(a)), "mean_age": float(np.mean(a))}
    ax.set_xscale("log")
    _note_t72(ax, ages[0][2][0])
    ax.set_xlabel(f"bridge age at rupture ({T_UNIT})")
    ax.set_ylabel("fraction of the ruptures\nper decade of age")
    ax.set_title("bridge lifetimes (measured cycles)")
    _legend_below(ax, offset=-0.25)
    ctx.fits[name] = rec
    ctx.caption(name, "Distribution of the bridges' life at rupture (events.csv `age`, ruptures of the measured "
                      "cycles, the seeds of a group pooled): the fraction of the ruptures per decade of age, "
                      f"{per_decade} logarithmic bins per decade; dotted: T/72 (the paper's sampling interval) and "
                      "the shear period T.")
    return ctx.save(fig, name)


def fig_reformation(groups, ctx):
    name = "fig_reformation"
    gw = _group_windows(groups, name, ctx)
    data = []
    for key, title, ws in gw:
        ref = np.concatenate([w.reformation_times() for w in ws])
        if len(ref):
            data.append((key, title, ws, ref))
    if not data:
        return ctx.skip(name, "no rupture in the measured cycles of a run with events.csv")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.6))
    rec = {}
    for k, (key, title, ws, ref) in enumerate(data):
        fin = np.sort(ref[np.isfinite(ref)])
        never = float(np.mean(~np.isfinite(ref)))
        y = np.arange(1, len(fin) + 1) / len(ref)
        x = np.maximum(fin, ws[0].dt)  # re-formed in the same step: drawn at one step
        ax.step(x, y, where="post", color=SEQUENCE[k % len(SEQUENCE)], lw=1.2,
                label=f"{title.split(chr(10))[0]}: {100 * never:.0f}% never re-form")
        t72 = ws[0].period / 72.0
        rec[key] = {"ruptures": int(len(ref)), "never": never, "within_T72": float(np.mean(ref <= t72)),
                    "median": float(np.median(ref))}
    ax.set_xscale("log")
    ax.set_ylim(0, 1)
    _note_t72(ax, data[0][2][0], ymax_frac=0.2)
    ax.set_xlabel(f"time until the same pair bridges again ({T_UNIT})")
    ax.set_ylabel("fraction of the ruptures")
    ax.set_title("how soon a ruptured pair re-forms")
    _legend_below(ax, offset=-0.25)
    ctx.fits[name] = rec
    ctx.caption(name, "Cumulative fraction of the ruptures of the measured cycles whose pair forms a bridge again "
                      "within the time on the x axis (events.csv; a pair that re-forms in the step of its rupture is "
                      "drawn at one step; the curve ends below 1 by the share that never re-forms in the run, given "
                      "in the legend); seeds pooled; dotted: T/72 and T.")
    return ctx.save(fig, name)


def intervals(w, n=28):
    """Sampling intervals (steps): 1 step … T, geometric, with T/72 and the run's
    analysis.sample_every among them."""
    spc = w.steps_per_cycle
    g = np.unique(np.round(np.geomspace(1, spc, n)).astype(np.int64))
    return np.unique(np.concatenate([g, [max(1, spc // 72), w.sample_every]]))


def fig_estimator_interval(groups, ctx):
    name = "fig_estimator_interval"
    gw = _group_windows(groups, name, ctx)
    gw = [g for g in gw if any(len(w.ruptures) for w in g[2])]
    if not gw:
        return ctx.skip(name, "no rupture in the measured cycles of a run with events.csv")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.7))
    rec = {}
    for k, (key, title, ws) in enumerate(gw):
        colour = SEQUENCE[k % len(SEQUENCE)]
        iv = intervals(ws[0])
        per = np.array([[w.recovered(i) for i in iv] for w in ws])
        m = per.mean(axis=0)
        x = iv * ws[0].dt
        ax.plot(x, m, color=colour, lw=1.2, marker="o", ms=2.5, label=f"{title.split(chr(10))[0]} ({len(ws)} run(s))")
        if len(ws) >= 2:
            se = per.std(axis=0, ddof=1) / np.sqrt(len(ws))
            ax.fill_between(x, m - se, m + se, color=colour, alpha=0.25, lw=0)
        ratio = [w.cycles["e_bb_count"].sum() / w.cycles["e_bb"].sum() for w in ws
                 if "e_bb_count" in w.cycles and w.cycles["e_bb"].sum() > 0]
        if ratio:
            ax.plot([ws[0].sample_every * ws[0].dt], [np.mean(ratio)], ls="none", marker="*", ms=7, color=colour,
                    mec="black", mew=0.4)
        t72 = max(1, ws[0].steps_per_cycle // 72)
        rec[key] = {"interval_steps": [int(i) for i in iv], "recovered": [float(v) for v in m],
                    "recovered_T72": float(m[list(iv).index(t72)]), "recovered_1step": float(m[0]),
                    "e_bb_count_over_e_bb": float(np.mean(ratio)) if ratio else None}
    ax.plot([], [], ls="none", marker="*", ms=7, color="0.5", mec="black", mew=0.4,
            label=r"cycles.csv: $e_{\rm bb,count}/e_{\rm bb}$ at the output interval")
    ax.axhline(1.0, color="black", lw=0.6)
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    _note_t72(ax, gw[0][2][0], ymax_frac=0.2)
    ax.set_xlabel(rf"sampling interval of $N_b$ ({T_UNIT})")
    ax.set_ylabel("net decreases of $N_b$\n/ ruptures")
    ax.set_title("the paper's estimator against the sampling interval")
    _legend_below(ax, offset=-0.25)
    ctx.fits[name] = rec
    ctx.caption(name, "The paper's estimator of E_bb (E_c(S_max) times the net decreases of the number of bridges "
                      "N_b between samples) over the exact E_bb, for the counts: the net decreases of N_b sampled "
                      "every Δt over the measured cycles divided by the true number of ruptures, N_b rebuilt from "
                      "events.csv, for Δt from one step to the shear period T (line: mean over the seeds; band: ± "
                      "their standard error when ≥ 2). Stars: cycles.csv's e_bb_count / e_bb at the run's output "
                      "interval (analysis.sample_every), which also carries the polydisperse pairs' E_c(S_max) "
                      "against that of two mean disks. Dotted: T/72 (the paper's sampling) and T.")
    return ctx.save(fig, name)


# ---------------------------------------------------------------- events: against P_cf

def event_points(pt, root, per_cycle, total):
    """Per wet point of the pooled table pt (its runs' `dirs` in the sweep directory root):
    dict(x, xe: P_cf and its error, y, ye: the value and its error, runs, source).
    per_cycle(w): the run's per-cycle series (its error); total(w): the run's value."""
    wet = truthy(pt["capillary.enabled"]) if "capillary.enabled" in pt else np.ones(len(pt), bool)
    out = []
    for k in np.flatnonzero(wet):
        ws = [window(os.path.join(root, d)) for d in str(pt["dirs"][k]).split(";") if d]
        ws = [w for w in ws if w is not None]
        if not ws:
            continue
        vals = [total(w) for w in ws]
        errs = [S.series_stats(per_cycle(w))["se"] for w in ws]
        p = S.pool_seeds(vals, errs)
        out.append(dict(x=float(pt["p_cf_mean"][k]), xe=float(pt["p_cf_stderr"][k]), y=p["mean"], ye=p["se"],
                        runs=len(ws), source=p["source"]))
    return sorted(out, key=lambda r: r["x"])


def _vs_pcf(pt, root, ctx, name, per_cycle, total, ylabel, title, caption):
    if pt is None or len(pt) == 0:
        return ctx.skip(name, "no complete runs in sweep.csv")
    pts = event_points(pt, root, per_cycle, total)
    pts = [p for p in pts if np.isfinite(p["y"]) and np.isfinite(p["x"])]
    for p in pts:
        p["xe"], p["ye"] = (float(np.nan_to_num(p[c])) for c in ("xe", "ye"))
    if not pts:
        return ctx.skip(name, "no wet run with events.csv (output.events) and measured cycles")
    fig, ax = plt.subplots(figsize=(COLUMN_IN, 2.5))
    x, xe, y, ye = (np.array([p[c] for p in pts]) for c in ("x", "xe", "y", "ye"))
    ax.errorbar(x, y, xerr=xe, yerr=ye, ls="none", marker=WET["marker"], color=WET["color"], ms=4, capsize=2,
                label=f"wet ({', '.join(sorted({str(p['runs']) for p in pts}))} seed(s) per point)")
    ax.set_xlabel(rf"$P_{{\rm cf}}$ ({P_UNIT})")
    ax.set_ylabel(ylabel)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set_title(title)
    _legend_below(ax)
    ctx.fits[name] = {"points": pts}
    ctx.caption(name, caption + " One point per P_init (the seeds pooled). Error bars: the standard error across "
                                "the seeds when ≥ 2, else the run's standard error over its measured cycles corrected "
                                "for their autocorrelation; horizontal: of P_cf (as in Fig. 4).")
    return ctx.save(fig, name)


def fig_ruptures_vs_pcf(pt, root, ctx):
    """pt: the seed-pooled table (pooled.pool), root: the sweep directory."""
    return _vs_pcf(pt, root, ctx, "fig_ruptures_vs_pcf", lambda w: w.ruptures_per_cycle(),
                   lambda w: w.ruptures_per_particle_cycle(), "ruptures per particle\nper cycle",
                   "bridge ruptures against the confining pressure",
                   "Bridge ruptures per system particle per measured cycle (events.csv rows of kind `rupture`, "
                   "walls' pairs included, over the system particles and the measured cycles) against P_cf.")


def fig_wall_share_vs_pcf(pt, root, ctx):
    return _vs_pcf(pt, root, ctx, "fig_wall_share_vs_pcf", lambda w: w.wall_share_per_cycle(),
                   lambda w: w.wall_share_e_bb(), r"walls' share of $E_{\rm bb}$",
                   r"ruptures at the walls: their share of $E_{\rm bb}$",
                   "The share of the bridge rupture energy E_bb of the measured cycles booked on pairs with a wall "
                   "disk (events.csv `wall` = 1: Σ energy of those ruptures over Σ energy of all).")
