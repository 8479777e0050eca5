#!/usr/bin/env python3
"""wetdem plot DIR [options]: the paper's figures (PNG and PDF) from a sweep or a run.

Why a script: the simulator writes CSV/JSON only; this turns a sweep directory (sweep.csv
from `wetdem sweep`, with its run directories) or a single run directory into the
figures of Kovalcinova, Kondic et al. with Debian's numpy + matplotlib, headless.

  DIR is a sweep (has sweep.csv):
    fig3_pressure_cycles   P_cf over the cycles of one run (wet, P_init nearest 0.2; --fig3-run)
    fig4_ediss_vs_pcf      E_diss vs P_cf, dry and wet, mean ± error, weighted linear fits in the legend
    fig5_ebb_el_vs_pcf     E_bb and E_l vs P_cf (wet), fits and their crossover ± its error
    fig6_alpha             E_bb rate (per τc) and D²min per interval vs α, lowest and highest
                           P_init (wet; one panel per variant too), twin axes
    fig7_d2min_vs_pcf      D²min vs P_cf
    fig_budget_channels    dissipation per channel (stacked) vs P_cf, wet and dry
    fig_shear_rate         E_diss vs P_cf per shear period (only when T varies; the other
                           figures then go to figures/T=<T>/ per period)
  and, from profiles.csv (output.profiles) and events.csv (output.events) when the runs have
  them (docs/dissipation.md):
    fig_loss_profiles      loss per channel per cycle and area against the height, wet and
                           dry, lowest and highest P_init (mean ± error over cycles/seeds)
    fig_bridge_lifetimes   distribution of the bridges' age at rupture (wet, lowest and
                           highest P_init, seeds pooled)
    fig_ruptures_vs_pcf    ruptures per particle per cycle vs P_cf (seeds pooled, ± across seeds)
    fig_wall_share_vs_pcf  the walls' share of E_bb vs P_cf
    fig_reformation        how soon a ruptured pair bridges again (cumulative fraction)
    fig_estimator_interval the paper's estimator (net decreases of N_b) over the true
                           ruptures against the sampling interval, 1 step … T
  DIR is a shear cell run (has cycles.csv): fig3_pressure_cycles, fig6_alpha,
  fig_loss_profiles, fig_bridge_lifetimes, fig_reformation and fig_estimator_interval of
  that run.

Other scenarios (summary.json "scenario", or config.toml scenario.type) get their own
figures, never the shear cell's:
  lees_edwards run    le_strain: μ_eff, p and I against the strain (samples, cycle means,
                      their mean ± standard error)
  lees_edwards sweep  lees_edwards: μ_eff against I with a fit (python/lees_edwards_plot.py)
  particles run       particles_energies: the stored energies and the ledger against time

Points: the runs that differ only in scenario.seed are pooled into one point (mean over
the seeds; error across the seeds when there are ≥ 2, else the run's error over its
measured cycles corrected for autocorrelation), fits are weighted least squares
(docs/statistics.md). Output: DIR/figures/ (or --out), NAME.png and NAME.pdf, fits.json
with every fit (slope, intercept, their standard errors and covariance, χ²/dof, r², the
crossover ± its error) and captions.md (each figure's caption, with
what its error bars are). Figures are one journal column (3.4 in) wide, text ≥ 7 pt. Energies are per cycle per system particle;
--totals gives per-cycle totals. A figure whose data is missing is skipped with a message.
Exit status: 0 when at least one figure was drawn, 1 when none could be, 2 for bad usage.
"""
import argparse
import json
import os
import sys

os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from wetdem_plot import event_figures as EF  # noqa: E402
from wetdem_plot import figures as FIG  # noqa: E402
from wetdem_plot import fits as F  # noqa: E402
from wetdem_plot import pooled as POOL  # noqa: E402
from wetdem_plot import scenario_figures as SCEN  # noqa: E402
from wetdem_plot import stats as STATS  # noqa: E402
from wetdem_plot.data import DataError, Run, Sweep, is_run_dir, is_sweep_dir, truthy  # noqa: E402

ALL = ["fig3_pressure_cycles", "fig4_ediss_vs_pcf", "fig5_ebb_el_vs_pcf", "fig6_alpha", "fig7_d2min_vs_pcf",
       "fig_budget_channels", "fig_shear_rate"] + EF.ALL


def _num(t, col, default=np.nan):
    return t[col].astype(float) if col in t else np.full(len(t), default)


def pressures(kind, p_init, pcf, pcf_se):
    """A panel title: 'wet: P_init = 0.2, P_cf = 0.1910 ± 0.0016 (m̄/τc²)', P_cf the
    mean over the measured cycles ± its standard error."""
    s = f"{kind}: $P_{{\\rm init}}$ = {p_init:g}"
    if np.isfinite(pcf):
        s += f", $P_{{\\rm cf}}$ = {F.pm_round(pcf, pcf_se)}"
    return s + f" ({FIG.P_UNIT})"


def _label(t, k):
    wet = truthy(t["capillary.enabled"][k:k + 1])[0] if "capillary.enabled" in t else True
    return pressures("wet" if wet else "dry", _num(t, "protocol.p_init")[k], _num(t, "p_cf_mean")[k],
                     _num(t, "p_cf_stderr")[k])


def choose_fig3_run(sweep, name):
    t = sweep.table
    if name:
        return sweep.run(name)
    cands = [k for k in range(len(t)) if is_run_dir(os.path.join(sweep.path, t["dir"][k]))]
    if not cands:
        return None
    wet = truthy(t["capillary.enabled"]) if "capillary.enabled" in t else np.ones(len(t), bool)
    done = t["status"] == "complete" if "status" in t else np.ones(len(t), bool)
    p = _num(t, "protocol.p_init", 0.2)
    # the paper's Fig. 3: wet, P_init ≈ 0.2; prefer complete runs
    best = min(cands, key=lambda k: (not wet[k], not done[k], abs(p[k] - 0.2) if np.isfinite(p[k]) else 1e9, k))
    return sweep.run(t["dir"][best]), best


def run_label(run):
    """'wet, P_init = 0.2' from a run's config.toml (a title without the directory name)."""
    wet = None
    p = os.path.join(run.path, "config.toml")
    if os.path.exists(p):
        section = ""
        with open(p) as f:
            for line in f:
                line = line.strip()
                if line.startswith("["):
                    section = line.strip("[]")
                elif section == "capillary" and line.split("=")[0].strip() == "enabled":
                    wet = line.split("=", 1)[1].split("#")[0].strip() == "true"
    pi = run.p_init()
    s = "" if wet is None else ("wet" if wet else "dry")
    if np.isfinite(pi):
        s += (", " if s else "") + f"$P_{{\\rm init}}$ = {pi:g}"
    return s or "one run"


def fig6_groups(sweep, t):
    """(title, runs) for the lowest and the highest P_init among the complete wet runs."""
    if len(t) == 0:
        return []
    wet = truthy(t["capillary.enabled"]) if "capillary.enabled" in t else np.ones(len(t), bool)
    sub = t.where(wet) if wet.any() else t
    p = _num(sub, "protocol.p_init")
    if not np.isfinite(p).any():
        return [("all", "all runs", [sweep.run(d) for d in sub["dir"]])]
    # one panel per variant (a variant is another model: its runs are not seeds of one point)
    variants = [""]
    if "variant" in sub:
        vs = [str(v) for v in sub["variant"]]
        variants = list(dict.fromkeys(vs))
    groups = []
    for var in variants:
        vm = np.array([str(v) == var for v in sub["variant"]]) if var and "variant" in sub else np.ones(len(sub), bool)
        pv = np.where(vm, p, np.nan)
        if not np.isfinite(pv).any():
            continue
        for val in sorted({float(np.nanmin(pv)), float(np.nanmax(pv))}):
            m = (p == val) & vm
            ks = np.flatnonzero(m)
            # P_cf of the panel: pooled over its runs like a sweep point (error across the
            # runs when ≥ 2, else the run's own)
            pp = STATS.pool_seeds(_num(sub, "p_cf_mean")[m], _num(sub, "p_cf_stderr")[m])
            kind = "wet" if wet.any() else "dry"
            vtag = f" {var}" if len(variants) > 1 else ""
            title = pressures(f"{kind}{(', ' + var) if vtag else ''}", val, pp["mean"], pp["se"])
            groups.append((f"{kind}{vtag} p_init={val:g}", title, [sweep.run(sub["dir"][k]) for k in ks]))
    return groups


def draw_fig3(sweep, ctx, fig3_run):
    pick = choose_fig3_run(sweep, fig3_run)
    if pick is None:
        return ctx.skip("fig3_pressure_cycles", "no run directory with cycles.csv yet")
    run, k = pick if isinstance(pick, tuple) else (pick, None)
    # the title says what the run is; its directory name goes to the log only
    title = _label(sweep.table, k) if k is not None else run_label(run)
    ctx.log(f"fig3_pressure_cycles: run {run.name}")
    return FIG.fig3_pressure_cycles(run, ctx, title)


def plot_sweep_subset(sweep, t, ctx, only, fig3_run):
    out = []
    want = lambda n: n in only  # noqa: E731
    if len(t) == 0:
        ctx.log("no complete runs in sweep.csv: only Fig. 3 (one run) can be drawn")
    if want("fig3_pressure_cycles"):
        out += draw_fig3(sweep, ctx, fig3_run)
    if len(t) > 0:
        pt = pooled_table(sweep, t, ctx)
        if want("fig4_ediss_vs_pcf"):
            out += FIG.fig4_ediss_vs_pcf(pt, ctx)
        if want("fig5_ebb_el_vs_pcf"):
            out += FIG.fig5_ebb_el_vs_pcf(pt, ctx)
        if want("fig6_alpha"):
            out += FIG.fig6_alpha(fig6_groups(sweep, t), ctx)
        if want("fig7_d2min_vs_pcf"):
            out += FIG.fig7_d2min_vs_pcf(pt, ctx)
        if want("fig_budget_channels"):
            out += FIG.fig_budget_channels(pt, ctx)
        out += event_figures(sweep, t, pt, ctx, only)
    return out


def event_figures(sweep, t, pt, ctx, only):
    """The figures of profiles.csv and events.csv (wetdem_plot.event_figures) of the rows t."""
    out = []
    if "fig_loss_profiles" in only:
        out += EF.fig_loss_profiles(EF.profile_groups(sweep, t), ctx)
    groups = fig6_groups(sweep, t) if only & set(EF.EVENT_FIGS) else []
    for name in ("fig_bridge_lifetimes", "fig_reformation", "fig_estimator_interval"):
        if name in only:
            out += getattr(EF, name)(groups, ctx)
    for name in ("fig_ruptures_vs_pcf", "fig_wall_share_vs_pcf"):
        if name in only:
            out += getattr(EF, name)(pt, sweep.path, ctx)
    return out


def variant_split(t):
    """[(variant, rows)] when variants must be drawn apart — some point (wet/dry, P_init and
    every other key) exists in more than one variant, so pooling them in one series would
    mix two models — else [] (no variant column, one variant, or variants that differ in
    wet/dry only, like examples/paper_sweep.toml's wet and dry)."""
    if "variant" not in t or len(t) == 0:
        return []
    keys = [c for c in POOL.key_columns(t) if c != "variant"]
    seen = {}
    for k in range(len(t)):
        seen.setdefault(tuple(str(t[c][k]) for c in keys), set()).add(str(t["variant"][k]))
    if all(len(v) == 1 for v in seen.values()):
        return []
    names = list(dict.fromkeys(str(v) for v in t["variant"]))
    return [(v, t.where(np.array([str(x) == v for x in t["variant"]]))) for v in names]


def safe_name(s):
    return "".join(c if c.isalnum() or c in "_-.+" else "_" for c in str(s)) or "_"


def plot_variants(sweep, t, ctx, only, fig3_run):
    """plot_sweep_subset, once per variant (in OUT/variant=<name>/) when variant_split says so."""
    split = variant_split(t)
    if not split:
        return plot_sweep_subset(sweep, t, ctx, only, fig3_run)
    out = []
    if "fig3_pressure_cycles" in only:
        out += draw_fig3(sweep, ctx, fig3_run)
    ctx.fits["by_variant"] = {}
    for v, st in split:
        sub = FIG.Context(os.path.join(ctx.outdir, f"variant={safe_name(v)}"), ctx.totals, ctx.formats, ctx.log)
        ctx.log(f"-- variant {v}: {len(st)} complete runs")
        out += plot_sweep_subset(sweep, st, sub, only - {"fig3_pressure_cycles"}, None)
        write_fits(sub)
        ctx.fits["by_variant"][v] = {k: val for k, val in sub.fits.items() if k not in ("units", "x")}
        log_fits(sub, f"variant {v}: ")
    return out


def pooled_table(sweep, t, ctx):
    """The seed-pooled points of rows t (pooled.pool), recorded in ctx.fits['points']."""
    pt = POOL.pool(sweep, t, totals=ctx.totals, log=ctx.log)
    ctx.fits["points"] = {"runs": len(t), "points": len(pt),
                          "n_seeds": sorted({int(v) for v in pt["n_seeds"]}) if len(pt) else [],
                          "error": "across seeds (std/sqrt(n_seeds)) when n_seeds >= 2, else the run's "
                                   f"autocorrelation-corrected cycle error ({STATS.DEFAULT_METHOD})",
                          "fit": "weighted least squares, 1/sigma^2; stderr scaled by sqrt(max(1, chi2/dof)); "
                                 "OLS (weighted false) where errors are missing"}
    return pt


def write_fits(ctx):
    os.makedirs(ctx.outdir, exist_ok=True)
    p = os.path.join(ctx.outdir, "fits.json")

    def clean(o):
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, (float, np.floating)):
            return float(o) if np.isfinite(o) else None
        if isinstance(o, (np.integer, np.bool_)):
            return o.item()
        return o

    with open(p, "w") as f:
        json.dump(clean(ctx.fits), f, indent=2, sort_keys=True)
        f.write("\n")
    write_captions(ctx)
    return p


def write_captions(ctx):
    """captions.md: each figure's caption (points, lines, what the error bars are)."""
    if not ctx.captions:
        return None
    p = os.path.join(ctx.outdir, "captions.md")
    with open(p, "w") as f:
        f.write("# Figure captions (wetdem plot)\n\n")
        for name in sorted(ctx.captions):
            f.write(f"**{name}.** {ctx.captions[name]}\n\n")
    return p


def log_fits(ctx, prefix=""):
    for fig, rec in ctx.fits.items():
        if not isinstance(rec, dict):
            continue
        for series, f in rec.items():
            if isinstance(f, dict) and "slope" in f:
                how = f"weighted, χ²/dof = {f.get('chi2_dof', float('nan')):.3g}" if f.get("weighted") else "OLS"
                ctx.log(f"{prefix}{fig} {series}: slope {f['slope']:.6g} ± {f['slope_stderr']:.3g}, "
                        f"intercept {f['intercept']:.6g} ± {f['intercept_stderr']:.3g} (n = {f['n']}, {how})")
        if "crossover_p_cf" in rec and rec["crossover_p_cf"] is not None:
            se = rec.get("crossover_p_cf_stderr")
            ctx.log(f"{prefix}{fig} crossover: P_cf = {rec['crossover_p_cf']:.6g}"
                    + (f" ± {se:.3g}" if se is not None and np.isfinite(se) else ""))


def _lees_edwards_sweep(d):
    """The sweep's runs are Lees–Edwards boxes (sweep.csv has their keys or type)."""
    p = os.path.join(d, "sweep.csv")
    if not os.path.isfile(p):
        return False
    with open(p, encoding="utf-8") as f:
        head = f.readline()
    return "lees_edwards." in head


def main(argv=None):
    ap = argparse.ArgumentParser(prog="wetdem plot", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="sweep directory (sweep.csv) or run directory (cycles.csv)")
    ap.add_argument("--out", help="output folder (default DIR/figures)")
    ap.add_argument("--totals", action="store_true", help="energies as totals per cycle, not per system particle")
    ap.add_argument("--only", help="comma-separated figure names (default: all): " + ", ".join(ALL))
    ap.add_argument("--fig3-run", help="run directory name (in the sweep) for Fig. 3")
    ap.add_argument("--formats", default="png,pdf", help="comma-separated file types (default png,pdf)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no messages")
    # `wetdem plot DIR -- --totals` (docs/sweeps.md): a "--" only separates wetdem's
    # options from the script's, as for render.py
    a = ap.parse_args([x for x in (sys.argv[1:] if argv is None else argv) if x != "--"])
    only = set(ALL if not a.only else [s.strip() for s in a.only.split(",") if s.strip()])
    bad = only - set(ALL)
    if bad:
        ap.error(f"unknown figure(s) {', '.join(sorted(bad))}; allowed: {', '.join(ALL)}")
    if not os.path.isdir(a.dir):
        ap.error(f"'{a.dir}' is not a directory")
    outdir = a.out or os.path.join(a.dir, "figures")
    formats = tuple(s.strip() for s in a.formats.split(",") if s.strip())
    log = (lambda s: None) if a.quiet else (lambda s: print(s, flush=True))
    ctx = FIG.Context(outdir, totals=a.totals, formats=formats, log=log)
    written = []
    try:
        if is_sweep_dir(a.dir) and _lees_edwards_sweep(a.dir):
            written += SCEN.fig_le_mu_i(a.dir, ctx)
        elif not is_sweep_dir(a.dir) and SCEN.is_any_run_dir(a.dir) and SCEN.scenario_type(Run(a.dir)) != "shear_cell":
            run = Run(a.dir)
            kind = SCEN.scenario_type(run)
            if kind == "lees_edwards":
                written += SCEN.fig_le_strain(run, ctx)
            else:
                written += SCEN.fig_particles_energies(run, ctx)
        elif is_sweep_dir(a.dir):
            sweep = Sweep(a.dir)
            t = sweep.complete()
            periods = np.unique(_num(t, "protocol.period")[np.isfinite(_num(t, "protocol.period"))]) if len(t) else []
            if len(periods) > 1:
                ctx.fits["by_period"] = {}
                for T in periods:
                    sub = FIG.Context(os.path.join(outdir, f"T={T:g}"), a.totals, formats, log)
                    st = t.where(_num(t, "protocol.period") == T)
                    log(f"-- shear period T = {T:g}: {len(st)} complete runs")
                    written += plot_variants(sweep, st, sub, only - {"fig3_pressure_cycles"}, None)
                    write_fits(sub)
                    ctx.fits["by_period"][f"{T:g}"] = {k: v for k, v in sub.fits.items() if k not in ("units", "x")}
                    log_fits(sub, f"T={T:g} ")
                if "fig3_pressure_cycles" in only:
                    written += draw_fig3(sweep, ctx, a.fig3_run)
                if "fig_shear_rate" in only:
                    written += FIG.fig_shear_rate(pooled_table(sweep, t, ctx), ctx)
            else:
                written += plot_variants(sweep, t, ctx, only, a.fig3_run)
                if a.only and "fig_shear_rate" in only:
                    ctx.skip("fig_shear_rate", "the sweep has one shear period (protocol.period) only")
                log_fits(ctx)
        elif is_run_dir(a.dir):
            run = Run(a.dir)
            if "fig3_pressure_cycles" in only:
                written += FIG.fig3_pressure_cycles(run, ctx, run_label(run))
            if "fig6_alpha" in only:
                written += FIG.fig6_alpha([(run.name, run_label(run), [run])], ctx)
            if "fig_loss_profiles" in only:
                kind = "dry" if run_label(run).startswith("dry") else "wet"
                written += EF.fig_loss_profiles([(run.p_init(), [(kind, [run])])], ctx)
            for name in ("fig_bridge_lifetimes", "fig_reformation", "fig_estimator_interval"):
                if name in only:
                    written += getattr(EF, name)([(run.name, run_label(run), [run])], ctx)
            one_run = {"fig3_pressure_cycles", "fig6_alpha", "fig_loss_profiles", "fig_bridge_lifetimes",
                       "fig_reformation", "fig_estimator_interval"}
            rest = sorted(only - one_run)
            if rest:
                log(f"a run directory: {', '.join(rest)} need a sweep directory (sweep.csv)")
        else:
            print(f"wetdem plot: '{a.dir}' holds neither sweep.csv (a sweep) nor cycles.csv (a run)", file=sys.stderr)
            return 2
    except DataError as e:
        print(f"wetdem plot: {e}", file=sys.stderr)
        return 1
    fits = write_fits(ctx)
    log(f"wrote {FIG.shown(fits)}")
    if not written:
        print("wetdem plot: no figure could be drawn (see the messages above)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
