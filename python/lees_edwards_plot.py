#!/usr/bin/env python3
"""lees_edwards_plot.py MU_I_SWEEP [COHESION_SWEEP] --out DIR: the Lees–Edwards figures.

MU_I_SWEEP: examples/lees_edwards_mu_i_sweep.toml (dry, one p, shear rates × seeds):
  μ_eff = −σ_xy/σ_yy against the inertial number I = |γ̇| d̄ sqrt(ρ/p), ρ = 4/π, with a
  weighted straight-line fit μ_eff = μ_0 + b I (± from the covariance).
COHESION_SWEEP: examples/lees_edwards_cohesion_sweep.toml (p_target × shear rate × wet/dry):
  the shear stress τ = −σ_xy against γ̇, wet and dry, at each p; a yield stress shows as τ
  that stays finite as γ̇ falls, far above μ p.
Each point is the mean over the measured cycles (strain windows) of a run, pooled over
seeds (mean, error across seeds; one seed: the cycles' error corrected for correlation,
docs/statistics.md). Writes DIR/lees_edwards.png, .pdf and lees_edwards.json (what the
figure draws: figure(json.load(...)) redraws it, scripts/make_doc_figures.py does).
"""
import argparse
import json
import os
import sys

os.environ.setdefault("MPLBACKEND", "Agg")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from wetdem_plot import fits as F  # noqa: E402
from wetdem_plot import stats as S  # noqa: E402
from wetdem_plot import style as ST  # noqa: E402

RHO = 4.0 / np.pi


def runs(sweep):
    t = pd.read_csv(os.path.join(sweep, "sweep.csv"))
    t = t[t["status"] == "complete"]
    out = []
    for _, r in t.iterrows():
        c = pd.read_csv(os.path.join(sweep, r["dir"], "cycles.csv"))
        m = c[c["phase"] == "measure"]
        tau = -m["sxy"].to_numpy()
        p = m["syy"].to_numpy()
        rec = {k: r[k] for k in t.columns if k.startswith(("lees_edwards.", "capillary.", "scenario.seed"))}
        rec["tau"] = S.series_stats(tau)
        rec["mu"] = S.series_stats(tau / p)
        rec["p"] = float(p.mean())
        out.append(rec)
    return out


def pool(recs, keys):
    groups = {}
    for r in recs:
        groups.setdefault(tuple(r.get(k) for k in keys), []).append(r)
    pts = []
    for g, rs in groups.items():
        pt = dict(zip(keys, g))
        for q in ("tau", "mu"):
            m = np.array([r[q]["mean"] for r in rs])
            e = np.array([r[q]["se"] for r in rs])
            res = S.pool_seeds(m, e)
            pt[q] = res["mean"]
            pt[q + "_err"] = res["se"]
        pt["p"] = float(np.mean([r["p"] for r in rs]))
        pt["n_seeds"] = len(rs)
        pts.append(pt)
    return pts


def compute(mu_i, cohesion=None):
    """lees_edwards.json's content: the pooled points and the fit (what figure() draws)."""
    result = {}
    pts = sorted(pool(runs(mu_i), ["lees_edwards.shear_rate"]), key=lambda q: q["lees_edwards.shear_rate"])
    I = np.array([abs(q["lees_edwards.shear_rate"]) * np.sqrt(RHO / q["p"]) for q in pts])
    mu = np.array([q["mu"] for q in pts])
    mue = np.array([q["mu_err"] for q in pts])
    ok = np.isfinite(mue) & (mue > 0)
    fit = S.weighted_linear_fit(I, mu, mue) if ok.all() else S.ols_fit(I, mu)
    result["mu_i"] = {"I": I.tolist(), "mu": mu.tolist(), "mu_err": mue.tolist(), "n_seeds": [q["n_seeds"] for q in pts],
                      "p": float(pts[0]["p"]),
                      "fit": {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in fit.items()
                              if k in ("slope", "intercept", "slope_stderr", "intercept_stderr", "chi2_dof", "n")}}
    if cohesion:
        cp = pool(runs(cohesion), ["lees_edwards.p_target", "capillary.enabled", "lees_edwards.shear_rate"])
        result["cohesion"] = []
        for pt, wet in ((0.01, True), (0.01, False), (0.1, True), (0.1, False)):
            sel = sorted([q for q in cp if abs(q["lees_edwards.p_target"] - pt) < 1e-12 and
                          str(q["capillary.enabled"]).lower() == str(wet).lower()], key=lambda q: q["lees_edwards.shear_rate"])
            if not sel:
                continue
            result["cohesion"].append({"p_target": pt, "wet": wet,
                                       "shear_rate": [float(q["lees_edwards.shear_rate"]) for q in sel],
                                       "tau": [float(q["tau"]) for q in sel], "tau_err": [float(q["tau_err"]) for q in sel],
                                       "mu": [float(q["mu"]) for q in sel]})
    return result


def figure(result):
    """The figure from compute()'s result (or lees_edwards.json): (a) μ_eff(I) with its fit
    and (b), when the result has a cohesion sweep, τ(γ̇) wet and dry; stacked, one column."""
    import matplotlib.pyplot as plt
    ST.apply()
    r = result["mu_i"]
    I, mu, mue, fit = np.array(r["I"]), np.array(r["mu"]), np.array(r["mu_err"]), r["fit"]
    coh = result.get("cohesion")
    fig, axes = plt.subplots(2 if coh else 1, 1, figsize=ST.size(5.6 if coh else 2.9), squeeze=False)
    ax = axes[0][0]
    ax.errorbar(I, mu, yerr=mue, ls="none", marker="o", color=ST.DRY_COLOR, ms=4, capsize=2,
                label=r"wetdem, dry, $\mu_p$ = 0.29")
    xs = np.logspace(np.log10(I.min() * 0.8), np.log10(I.max() * 1.2), 50)
    ax.plot(xs, fit["intercept"] + fit["slope"] * xs, ls=ST.FIT_LS, color=ST.DRY_COLOR, lw=1,
            label=(rf"fit $\mu_0 + b\,I$: $\mu_0$ = {F.pm_round(fit['intercept'], fit['intercept_stderr'])}," "\n"
                   rf"$b$ = {F.pm_round(fit['slope'], fit['slope_stderr'])}, $\chi^2$/dof = {fit['chi2_dof']:.2g}"))
    ax.set_xscale("log")
    ax.set_xlabel(r"inertial number $I = |\dot\gamma|\,\bar d\,\sqrt{\rho/p}$ (dimensionless)")
    ax.set_ylabel(r"$\mu_{\rm eff} = -\sigma_{xy}/\sigma_{yy}$ (dimensionless)")
    ax.legend(loc="upper left")
    p = r.get("p", float("nan"))
    ax.set_title(("(a) " if coh else "") + rf"steady dry shear at $p$ = {p:.2g} {ST.P_UNIT}")
    if coh:
        ax = axes[1][0]
        for c in coh:
            pt, wet = c["p_target"], c["wet"]
            ax.errorbar(c["shear_rate"], c["tau"], yerr=c["tau_err"], ls="-" if wet else "--",
                        marker="o" if pt < 0.05 else "s", ms=4, capsize=2,
                        color=ST.WET_COLOR if wet else ST.DRY_COLOR, mfc="none" if pt > 0.05 else None,
                        label=f"{'wet' if wet else 'dry'}, $p$ = {pt:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(ST.label(r"\dot\gamma", ST.RATE_UNIT, "shear rate"))
        ax.set_ylabel(ST.label(r"\tau = -\sigma_{xy}", ST.STRESS_UNIT, "shear stress"))
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.25), ncol=2, borderaxespad=0.0)
        ax.set_title(r"(b) wet vs dry: $\tau(\dot\gamma)$ ($p$ in " + ST.P_UNIT + ")")
        fig.subplots_adjust(hspace=0.55)
    ST.fold_offsets(fig)
    return fig


def main(argv=None):
    ap = argparse.ArgumentParser(prog="lees_edwards_plot.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("mu_i")
    ap.add_argument("cohesion", nargs="?")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    result = compute(a.mu_i, a.cohesion)
    fig = figure(result)
    for ext in ("png", "pdf"):
        ST.save(fig, os.path.join(a.out, f"lees_edwards.{ext}"))
    with open(os.path.join(a.out, "lees_edwards.json"), "w") as f:
        json.dump(result, f, indent=1)
    print(f"wrote {a.out}/lees_edwards.png, .pdf, .json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
