#!/usr/bin/env python3
"""scorecard.py SWEEP_DIR [SWEEP_DIR ...] --out DIR: the paper's claims × the readings.

For a model study (examples/model_study_sweep.toml: [[variant]]s = readings of the model,
P_init, 3 seeds) this scores every claim of the paper (docs/model.md §11) in every reading,
with the number behind each verdict and its error, and writes

  scorecard.md / scorecard.csv   claim × reading: value ± error and verdict; the paper's value,
                                 the distance from it in units of the seed spread (the
                                 claim's number computed for each seed alone: sd across
                                 the seeds, se = sd/sqrt(n_seeds)) and the drift of P_cf
                                 and of the ruptures per particle over the measured cycles
  drift.md / drift.csv           per point: P_cf, ruptures per particle per cycle and
                                 E_bb/(E_bb+E_l_paper), each with its drift over the measured
                                 cycles (second half − first half, slope per cycle; mean ±
                                 error across the seeds)
  ledger.md / ledger.csv         what the energy ledger says about each reading
  study_table.*, study_fits.*    the points and fits (python/model_study.py, the same data)

Points pool the seeds (mean over seeds, error across seeds; docs/statistics.md); fits are
weighted straight lines vs P_cf. The criteria are fixed in CLAIMS below and printed with
the table, so a verdict can be checked by hand. A wet reading is compared with the dry
reading named `<reading>_dry` if the study has one, else with `paper_dry` (the switches
that act only through bridges leave dry runs unchanged). Claims C and C' score the
paper's own route to its headline (l.576–583): E_l of the wet runs (Fig. 5) at the
cohesion pressure P* against E_bb, both from the reading's fits at P_cf = P*; P* is the
paper reading's (docs/data/cohesion.json, python/cohesion.py) unless --p-star gives one.
A SWEEP_DIR may be the kept copy of a study (python/model_study.py --keep; e.g.
docs/data/model_study): the same numbers. Requires numpy and pandas.
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import model_study as MS  # noqa: E402
from wetdem_plot import pooled as POOL  # noqa: E402
from wetdem_plot import stats as S  # noqa: E402

TWO_THIRDS = 2.0 / 3.0
THREE_QUARTERS = 3.0 / 4.0  # the paper's l.583: E_l < E_bb/3 means E_bb/(E_bb+E_l) > 3/4
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COHESION_JSON = os.path.join(ROOT, "docs", "data", "cohesion.json")

CLAIMS = [
    ("H", "headline (abstract, conclusion)", "at the lowest pressure about two thirds of E_diss is bridge rupture",
     "E_bb/(E_bb+E_l) at the lowest P_init: yes if within max(0.1, 2σ) of 2/3; partly if ≥ 1/3; else no; undetermined if σ > 0.1"),
    ("H'", "headline, the paper's balance", "the same with E_l from the paper's balance (no e_bf)",
     "E_bb/(E_bb+E_l_paper) at the lowest P_init, same criterion"),
    ("5a", "Fig. 5", "E_bb falls with P_cf", "slope of the weighted fit < 0: yes if beyond 2σ, weak if within"),
    ("5b", "Fig. 5", "E_l rises with P_cf", "slope > 0: yes if beyond 2σ, weak if within"),
    ("5c", "Fig. 5", "E_bb and E_l cross over", "the fits cross inside the P_cf range of the points: yes; else no"),
    ("5c'", "Fig. 5, the paper's balance", "the same with E_l_paper (no e_bf)",
     "the fits of E_bb and E_l_paper cross inside the P_cf range: yes; else no"),
    ("4a", "Fig. 4", "wet E_diss is linear in P_cf", "χ²/dof of the weighted line ≤ 2: yes; else no"),
    ("4b", "Fig. 4", "dry E_diss is steeper than wet", "slope_dry − slope_wet > 2σ: yes; > 0: weak; else no"),
    ("4c", "Fig. 4", "wet intercept > 0, dry ≈ 0",
     "wet intercept > 2σ and |dry intercept| < max(2σ, 10 % of dry E_diss at the middle P_cf): yes; one of them: partly"),
    ("C", "§III Internal cohesion (l.576–583)",
     "the paper's route: E_l at the cohesion pressure P* is less than a third of E_bb (E_l of the wet runs, Fig. 5)",
     "R = E_l(P*)/E_bb(P*), both from the reading's weighted fits vs P_cf, error with their seed covariance and "
     "P*'s error: yes if 1/3 − R > 2σ; weak if R < 1/3; else no"),
    ("C'", "§III Internal cohesion, the paper's balance", "the same with E_l_paper (no e_bf)",
     "R = E_l_paper(P*)/E_bb(P*), same criterion"),
    ("7", "Fig. 7", "D²min falls with P_cf (wet)", "slope < 0 beyond 2σ: yes; < 0: weak; else no"),
    ("6a", "Fig. 6", "E_bb and D²min over α are correlated",
     "Pearson r over the α bins (rates per τc, measure cycles, seeds pooled) at P_init = 0.08: yes if r > 0.5"),
    ("6b", "Fig. 6", "E_bb is largest near α = 0",
     "the largest E_bb per τc of the α bins is in their central third (|α| ≲ α_m/3) at P_init = 0.08: yes; else no"),
    ("6c", "Fig. 6", "E_bb is larger at low pressure", "E_bb per τc (all bins) at P_init = 0.08 > at 0.4: yes"),
    ("3", "Fig. 3", "the P_cf peak shearing towards +α_m exceeds the one towards −α_m",
     "P_cf in the outer bin at +α_m (rising) − at −α_m (falling), P_init = 0.2, beyond 2σ across seeds: yes"),
]


def verdict_sign(v, e, want):
    """'yes' when v has the wanted sign beyond 2σ, 'weak' when only the sign, else 'no'."""
    if v is None or not np.isfinite(v):
        return "–"
    s = v if want > 0 else -v
    if s > 2 * (e if np.isfinite(e) else 0.0):
        return "yes"
    return "weak" if s > 0 else "no"


def frac_verdict(f, e):
    if f is None or not np.isfinite(f):
        return "–"
    if np.isfinite(e) and e > 0.1:
        return "undetermined"  # an error this large decides nothing
    tol = max(0.1, 2 * (e if np.isfinite(e) else 0.0))
    if abs(f - TWO_THIRDS) <= tol:
        return "yes"
    return "partly" if f >= 1.0 / 3.0 else "no"


def run_dirs(t):
    """(reading, p_init, seed, path) of each complete run of the loaded table."""
    out = []
    for k in range(len(t)):
        root = str(t["_root"][k])
        d = str(t["dir"][k])
        seed = t["scenario.seed"][k] if "scenario.seed" in t else 1
        out.append((str(t["reading"][k]), float(t[MS.PINIT][k]), seed, os.path.join(root, d)))
    return out


def alpha_profile(paths, dt_default=0.02):
    """Per α bin (measure cycles, branch all): E_bb per τc per particle and D²min, mean over
    the seeds and their error; also P_cf in the outer bins by branch. Reads alpha_bins.csv,
    else alpha_bins_measure.csv (its measured cycles summed per branch and bin, as
    model_study.py --keep writes it: the same sums)."""
    ebb, d2, pc_hi, pc_lo = [], [], [], []
    for p in paths:
        f = os.path.join(p, "alpha_bins.csv")
        if not os.path.isfile(f):
            f = os.path.join(p, "alpha_bins_measure.csv")
        if not os.path.isfile(f):
            continue
        b = pd.read_csv(f)
        m = b[b["phase"] == "measure"]
        if m.empty:
            continue
        n_sys = _n_system(p)
        dt = _dt(p, dt_default)
        a = m[m["branch"] == "all"].groupby("bin")
        rate = a["e_bb"].sum() / (a["steps"].sum() * dt) / n_sys
        w = (m[m["branch"] == "all"].assign(d2w=lambda x: x["d2min_mean"] * x["d2min_n"]).groupby("bin"))
        d2m = w["d2w"].sum() / w["d2min_n"].sum()
        ebb.append(rate.to_numpy())
        d2.append(d2m.to_numpy())
        nb = int(m["bin"].max())
        up = m[(m["branch"] == "up") & (m["bin"] == nb)]
        dn = m[(m["branch"] == "down") & (m["bin"] == 0)]
        pc_hi.append(float((up["p_cf"] * up["n_samples"]).sum() / up["n_samples"].sum()))
        pc_lo.append(float((dn["p_cf"] * dn["n_samples"]).sum() / dn["n_samples"].sum()))
    if not ebb:
        return None
    ebb, d2 = np.array(ebb), np.array(d2)
    n = len(ebb)
    se = (lambda x: x.std(axis=0, ddof=1) / np.sqrt(n)) if n > 1 else (lambda x: np.full(x.shape[1], np.nan))
    diff = np.array(pc_hi) - np.array(pc_lo)
    return {"n": n, "ebb": ebb.mean(axis=0), "ebb_err": se(ebb), "d2": np.nanmean(d2, axis=0), "d2_err": se(d2),
            "peak_diff": float(diff.mean()), "peak_diff_err": float(diff.std(ddof=1) / np.sqrt(n)) if n > 1 else np.nan,
            "peak_diffs": diff}


_cache = {}


def _config(p):
    if p not in _cache:
        import tomllib
        try:
            with open(os.path.join(p, "config.toml"), "rb") as f:
                _cache[p] = tomllib.load(f)
        except (OSError, ValueError):
            _cache[p] = {}
    return _cache[p]


def _dt(p, default):
    """The run's dt: config.toml [time] dt, else summary.json's dt (a kept copy), else default."""
    v = _config(p).get("time", {}).get("dt")
    if v is None:
        import json
        try:
            with open(os.path.join(p, "summary.json")) as f:
                v = json.load(f).get("dt")
        except (OSError, ValueError):
            v = None
    return float(v if v is not None else default)


def _n_system(p):
    import json
    try:
        with open(os.path.join(p, "summary.json")) as f:
            return float(json.load(f).get("n_system", 1))
    except (OSError, ValueError):
        return 1.0


def run_channels(paths):
    """Measure-cycle sums of the ledger channels over the runs (for ledger.md)."""
    acc = {}
    for p in paths:
        f = os.path.join(p, "cycles.csv")
        if not os.path.isfile(f):
            continue
        c = pd.read_csv(f)
        m = c[c["phase"] == "measure"]
        for col in ("e_w", "e_bb", "e_bf", "e_l_balance", "e_l_paper", "e_damp_n", "e_damp_t", "e_slip", "residual",
                    "de_el_t"):
            if col in m:
                acc.setdefault(col, []).append(m[col].to_numpy())
    return {k: np.concatenate(v) for k, v in acc.items()}


# ------------------------------------------------------------------ the paper's values, seeds, drift

# claim id -> (reference, how the paper states it): a number the value is compared with,
# "range" (a crossing inside the P_cf range of the points) or None (no number to compare)
PAPER = {"H": (TWO_THIRDS, "2/3 (l.613)"), "H'": (TWO_THIRDS, "2/3 (l.613)"),
         "5a": (0.0, "slope < 0"), "5b": (0.0, "slope > 0"), "5c": ("range", "inside the points' P_cf"),
         "5c'": ("range", "inside the points' P_cf"), "4b": (0.0, "difference > 0"),
         "C": (1.0 / 3.0, "R < 1/3 (l.583)"), "C'": (1.0 / 3.0, "R < 1/3 (l.583)"), "7": (0.0, "slope < 0"),
         "3": (0.0, "difference > 0")}


COHESION_READINGS_JSON = os.path.join(ROOT, "docs", "data", "cohesion_readings.json")


def p_star(arg_value, arg_err, path=COHESION_JSON):
    """(P*, its error, where it came from): --p-star if given, else cohesion.json's."""
    if arg_value is not None:
        return float(arg_value), float(arg_err if arg_err is not None else 0.0), "--p-star"
    import json
    try:
        with open(path) as f:
            c = json.load(f)
        return float(c["p_star"]), float(c.get("p_star_stderr", 0.0)), os.path.relpath(path, ROOT)
    except (OSError, ValueError, KeyError):
        return float("nan"), float("nan"), "none"


def p_star_readings(path):
    """{reading: (P*, its error, note)} from a cohesion.py --readings-json table: a reading's
    own P* where its rest states were reached (the wet packs at rest and at least half of
    the dry ones: the paper reading's P* has 4 of 21 dry packs stopped at the time limit),
    else (nan, nan, why not). {} without the file."""
    import json
    try:
        with open(path) as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return {}
    out = {}
    for name, r in (doc.get("readings") or {}).items():
        ps, pe = r.get("p_star"), r.get("p_star_stderr")
        bad = []
        if r.get("dry_not_at_rest", 0) > 0.5 * r.get("n_dry_runs", 0):
            bad.append(f"{r['dry_not_at_rest']} of {r.get('n_dry_runs', '?')} dry packs not at rest")
        if any(x != "at rest" for x in r.get("wet_rest_reasons", [])):
            bad.append("the wet pack not at rest")
        if ps is None or not np.isfinite(ps):
            bad.append("no crossing")
        out[name] = (float("nan"), float("nan"), "; ".join(bad)) if bad else (float(ps), float(pe or 0.0), "own")
    return out


def half_drift(v):
    """(mean of the second half − mean of the first half, least-squares slope per cycle) of
    one run's measured cycles v; with an odd count the middle cycle is in neither half; nan
    for fewer than 2."""
    v = np.asarray(v, dtype=float)
    n = len(v)
    if n < 2 or not np.all(np.isfinite(v)):
        return float("nan"), float("nan")
    h = n // 2
    c = np.arange(n, dtype=float)
    slope = float(((c - c.mean()) * (v - v.mean())).sum() / ((c - c.mean()) ** 2).sum())
    d = float(v[n - h:].mean() - v[:h].mean())
    tiny = 1e-12 * float(np.max(np.abs(v)))  # rounding, not drift (a constant series)
    return (0.0 if abs(d) <= tiny else d), (0.0 if abs(slope) <= tiny else slope)


def mean_sd_se(v):
    """(mean, sd (ddof 1), se = sd/sqrt(n), n) of the finite values."""
    v = np.asarray([x for x in v if x is not None and np.isfinite(x)], dtype=float)
    n = len(v)
    if n == 0:
        return float("nan"), float("nan"), float("nan"), 0
    sd = float(v.std(ddof=1)) if n > 1 else float("nan")
    return float(v.mean()), sd, sd / np.sqrt(n) if n > 1 else float("nan"), n


DRIFTED = [("p_cf", "P_cf"), ("n_ruptured", "ruptures per particle per cycle"), ("frac_bb_paper", "E_bb/(E_bb+E_l_paper)")]


def drift_table(runs):
    """One dict per point (reading, wet, p_init): for each DRIFTED quantity its mean, and its
    drift over the measured cycles, the second half − the first half and the slope per
    cycle, each the mean over the seeds ± sd/sqrt(n) across them, and relative to the mean."""
    groups = {}
    for r in runs:
        groups.setdefault((r["reading"], r["wet"], r["p_init"]), []).append(r)
    out = []
    for (rd, wet, pi), rs in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] != "wet", kv[0][2])):
        rec = {"reading": rd, "wet": wet, "p_init": pi, "n_seeds": len(rs)}
        for q, _ in DRIFTED:
            m = mean_sd_se([r.get(q, np.nan) for r in rs])[0]
            hd = [half_drift(r["series"][q]) if q in r["series"] else (np.nan, np.nan) for r in rs]
            dm, _, dse, _ = mean_sd_se([h[0] for h in hd])
            sm, _, sse, _ = mean_sd_se([h[1] for h in hd])
            rec.update({f"{q}_mean": m, f"{q}_half_diff": dm, f"{q}_half_diff_err": dse, f"{q}_slope": sm,
                        f"{q}_slope_err": sse, f"{q}_half_diff_rel": dm / m if m else float("nan")})
        out.append(rec)
    return out


def drift_text(d, rel=True):
    """'ΔP_cf +1.2 ± 0.8 %, Δruptures −3 ± 2 %' (second half − first half over the mean)."""
    if d is None:
        return "–"
    parts = []
    for q, name in (("p_cf", "ΔP_cf"), ("n_ruptured", "Δruptures")):
        m, v, e = d[f"{q}_mean"], d[f"{q}_half_diff"], d[f"{q}_half_diff_err"]
        if not np.isfinite(v) or not m:
            continue
        err = f" ± {100 * e / abs(m):.2g}" if np.isfinite(e) else ""
        parts.append(f"{name} {100 * v / m:+.2g}{err} %" if rel else f"{name} {fmt(v, e)}")
    return ", ".join(parts) if parts else "–"


def drift_range_text(ds):
    """The range over a reading's points of the relative half drift of P_cf and ruptures."""
    parts = []
    for q, name in (("p_cf", "ΔP_cf"), ("n_ruptured", "Δruptures")):
        v = [100 * d[f"{q}_half_diff_rel"] for d in ds if np.isfinite(d.get(f"{q}_half_diff_rel", np.nan))]
        if v:
            parts.append(f"{name} {min(v):+.2g} … {max(v):+.2g} %")
    return ("points: " + ", ".join(parts)) if parts else "–"


def seed_values(runs, x, xd, low_p, pstar, fig3):
    """{claim id: [its number for each seed alone]}: the scorecard's numbers computed from
    one seed's runs of the reading x (and its dry reading xd): the ratios at the lowest
    P_init, unweighted fits of that seed's points vs their P_cf (slopes, crossovers, E_l/E_bb
    at P*), the dry − wet slope of E_diss, Fig. 3's peak difference."""
    out = {}
    seeds = sorted({r["seed"] for r in runs if r["reading"] == x and r["wet"] == "wet"})
    for sd in seeds:
        pts = sorted([r for r in runs if r["reading"] == x and r["wet"] == "wet" and r["seed"] == sd],
                     key=lambda r: r["p_init"])
        lo = [r for r in pts if abs(r["p_init"] - low_p) < 1e-9]
        out.setdefault("H", []).append(lo[0]["frac_bb"] if lo else np.nan)
        out.setdefault("H'", []).append(lo[0]["frac_bb_paper"] if lo else np.nan)
        px = np.array([r["p_cf"] for r in pts])
        f = {q: S.ols_fit(px, [r[q] for r in pts]) for q in ("e_bb", "e_l_balance", "e_l_paper", "d2min_mean", "e_diss")}
        sl = lambda q: f[q]["slope"] if f[q] else np.nan  # noqa: E731
        out.setdefault("5a", []).append(sl("e_bb"))
        out.setdefault("5b", []).append(sl("e_l_balance"))
        out.setdefault("7", []).append(sl("d2min_mean"))
        for cid, q in (("5c", "e_l_balance"), ("5c'", "e_l_paper")):
            xc, _ = S.crossover(f["e_bb"], f[q])
            out.setdefault(cid, []).append(np.nan if xc is None else xc)
        for cid, q in (("C", "e_l_balance"), ("C'", "e_l_paper")):
            out.setdefault(cid, []).append(S.ratio_at(f[q], f["e_bb"], pstar)[0] if np.isfinite(pstar) else np.nan)
        dpts = [r for r in runs if xd and r["reading"] == xd and r["seed"] == sd]
        fd = S.ols_fit([r["p_cf"] for r in dpts], [r["e_diss"] for r in dpts]) if dpts else None
        out.setdefault("4b", []).append(fd["slope"] - sl("e_diss") if fd else np.nan)
    if fig3 is not None and "peak_diffs" in fig3:
        out["3"] = list(fig3["peak_diffs"])
    return out


def distance(cid, value, per_seed, lo=None, hi=None):
    """(reference text, (value − ref)/sd, (value − ref)/se, sd, n) for the claims with a paper
    value; ref for a crossing is the nearer end of the points' P_cf range (0 inside)."""
    if cid not in PAPER or value is None or not np.isfinite(value):
        return None
    ref, text = PAPER[cid]
    _, sd, se, n = mean_sd_se(per_seed.get(cid, []))
    if ref == "range":
        ref = value if lo is None or lo <= value <= hi else (lo if value < lo else hi)
    d = value - ref
    return text, d / sd if sd else np.nan, d / se if se else np.nan, sd, n


def dist_text(dd, extra=None):
    if dd is None or not np.isfinite(dd[1]):
        return "–"
    t = f"{dd[1]:+.2g} sd, {dd[2]:+.2g} se (n = {dd[4]})"
    return t + (f"; {extra}" if extra else "")


def fmt(v, e=None, digits=3):
    if v is None or not np.isfinite(v):
        return "–"
    if e is None or not np.isfinite(e):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {e:.2g}"


def score_reading(x, rows, fit_of, dry_of, runs, a, pstar):
    """{claim id: (value text, verdict, number)} for the wet reading x; also the α profiles."""
    pts = sorted([r for r in rows if r["reading"] == x and r["wet"] == "wet"], key=lambda r: r["p_init"])
    low = pts[0] if a.low is None else min(pts, key=lambda r: abs(r["p_init"] - a.low))
    fw = fit_of.get((x, "wet"))
    xd = dry_of(x)
    fd = fit_of.get((xd, "dry")) if xd else None
    res = {}
    res["H"] = (f"{fmt(low['frac_bb_mean'], low['frac_bb_err'])} (P_init {low['p_init']:g})",
                frac_verdict(low["frac_bb_mean"], low["frac_bb_err"]), low["frac_bb_mean"])
    fp = low.get("frac_bb_paper_mean", np.nan)
    res["H'"] = (fmt(fp, low.get("frac_bb_paper_err")), frac_verdict(fp, low.get("frac_bb_paper_err", np.nan)), fp)
    pcs = [r["p_cf_mean"] for r in pts]
    if fw:
        res["5a"] = (fmt(fw["e_bb_slope"], fw["e_bb_slope_err"]), verdict_sign(fw["e_bb_slope"], fw["e_bb_slope_err"], -1),
                     fw["e_bb_slope"])
        res["5b"] = (fmt(fw["e_l_slope"], fw["e_l_slope_err"]), verdict_sign(fw["e_l_slope"], fw["e_l_slope_err"], +1),
                     fw["e_l_slope"])
        for cid, name, stem in (("5c", "crossover", "e_l"), ("5c'", "crossover_paper", "e_l_paper")):
            xc, xe, xi = fw.get(f"{name}_p_cf", np.nan), fw.get(f"{name}_p_cf_err", np.nan), fw.get(f"{name}_p_cf_err_indep", np.nan)
            if cid == "5c'" and not np.isfinite(fw.get("e_l_paper_slope", np.nan)):
                continue
            inside = np.isfinite(xc) and min(pcs) <= xc <= max(pcs)
            ind = f"; ± {xi:.2g} taken as independent" if np.isfinite(xi) else ""
            res[cid] = (f"P_cf = {fmt(xc, xe)} (points {min(pcs):.3g}–{max(pcs):.3g}{ind})", "yes" if inside else "no", xc)
        c2 = fw["e_diss_chi2_dof"]
        res["4a"] = (f"χ²/dof = {fmt(c2)}", "–" if not np.isfinite(c2) else ("yes" if c2 <= 2 else "no"), c2)
        res["7"] = (fmt(fw["d2min_slope"], fw["d2min_slope_err"]), verdict_sign(fw["d2min_slope"], fw["d2min_slope_err"], -1),
                    fw["d2min_slope"])
        route = paper_route(fw, pstar, pts)
        res.update(route)
    if fw and fd:
        ds = fd["e_diss_slope"] - fw["e_diss_slope"]
        de = float(np.hypot(fd["e_diss_slope_err"], fw["e_diss_slope_err"]))
        res["4b"] = (f"{fmt(fd['e_diss_slope'], fd['e_diss_slope_err'])} vs {fmt(fw['e_diss_slope'], fw['e_diss_slope_err'])} ({xd})",
                     verdict_sign(ds, de, +1), ds)
        wi, wie = fw["e_diss_intercept"], fw["e_diss_intercept_err"]
        di, die = fd["e_diss_intercept"], fd["e_diss_intercept_err"]
        dpts = sorted([r for r in rows if r["reading"] == xd], key=lambda r: r["p_init"])
        mid = dpts[len(dpts) // 2]["e_diss_mean"] if dpts else np.nan
        ok_w = np.isfinite(wi) and wi > 2 * wie
        ok_d = np.isfinite(di) and abs(di) < max(2 * die, 0.1 * abs(mid))
        res["4c"] = (f"wet {fmt(wi, wie)}, dry {fmt(di, die)}", "yes" if ok_w and ok_d else ("partly" if ok_w or ok_d else "no"),
                     np.nan)
    prof = {}
    for pv in (a.fig6_low, a.fig6_high, a.fig3):
        paths = [p for (rd, pi, _, p) in runs if rd == x and abs(pi - pv) < 1e-9]
        prof[pv] = alpha_profile(paths) if paths else None
    res.update(score_alpha(prof[a.fig6_low], prof[a.fig6_high], prof[a.fig3], a))
    return res, low, pcs, xd, prof[a.fig3]


def paper_route(fw, pstar, pts):
    """Claims C, C': R = E_l(P*)/E_bb(P*) from the reading's fits, with the covariance between
    the fits (the points' seed covariance of E_bb and E_l) and P*'s error."""
    ps, pse, src = pstar[:3]
    out = {}
    fb = fw["_fits"].get("e_bb")
    low = pts[0]
    for cid, stem in (("C", "e_l"), ("C'", "e_l_paper")):
        fl = fw["_fits"].get(stem)
        if not fl or not fb or not np.isfinite(ps) or (cid == "C'" and not np.isfinite(fw.get("e_l_paper_slope", np.nan))):
            continue
        cross = fw.get(f"_cross_{stem}")
        r, e = S.ratio_at(fl, fb, ps, pse, None if cross is None else np.asarray(cross).T)
        lv, bv = S.line_value(fl, ps)[0], S.line_value(fb, ps)[0]
        bl, ble = low["e_bb_mean"], low["e_bb_err"]
        rl = lv / bl if bl else np.nan
        rle = abs(rl) * np.hypot(np.sqrt(max(S.line_value(fl, ps)[1], 0.0)) / lv, ble / bl) if bl and lv else np.nan
        alt = ""
        if len(pstar) > 3 and np.isfinite(pstar[3]) and abs(pstar[3] - ps) > 1e-12:
            r2, e2 = S.ratio_at(fl, fb, pstar[3], pstar[4], None if cross is None else np.asarray(cross).T)
            alt = f"; at the paper reading's P* {pstar[3]:.3g}: R = {fmt(r2, e2)}"
        text = (f"R = {fmt(r, e)} (P* = {fmt(ps, pse)}, {src}: E_l {fmt(lv)}, E_bb {fmt(bv)}{alt}; "
                f"E_l(P*) over E_bb at the lowest P_init {low['p_init']:g}: {fmt(rl, rle)})")
        out[cid] = (text, verdict_sign(1.0 / 3.0 - r, e, +1), r)
    return out


def score_alpha(lo, hi, f3, a):
    res = {}
    if lo is not None:
        ok = np.isfinite(lo["d2"]).all() and lo["ebb"].std() > 0 and lo["d2"].std() > 0
        r6 = float(np.corrcoef(lo["ebb"], lo["d2"])[0, 1]) if ok else np.nan
        rh = np.nan
        if hi is not None and np.isfinite(hi["d2"]).all() and hi["ebb"].std() > 0 and hi["d2"].std() > 0:
            rh = float(np.corrcoef(hi["ebb"], hi["d2"])[0, 1])
        res["6a"] = (f"r = {fmt(r6, digits=2)} (P_init {a.fig6_low:g}); {fmt(rh, digits=2)} ({a.fig6_high:g})",
                     "–" if not np.isfinite(r6) else ("yes" if r6 > 0.5 else "no"), r6)
        nb = len(lo["ebb"])
        k = int(np.argmax(lo["ebb"]))
        central = nb // 3 <= k < nb - nb // 3
        res["6b"] = (f"largest in bin {k} of 0–{nb - 1} ({fmt(lo['ebb'][k])} per τc; centre {fmt(lo['ebb'][nb // 2])})",
                     "yes" if central else "no", np.nan)
        if hi is not None:
            sl, sh = lo["ebb"].mean(), hi["ebb"].mean()
            res["6c"] = (f"{fmt(sl)} vs {fmt(sh)} per τc", "yes" if sl > sh else "no", np.nan)
    if f3 is not None:
        res["3"] = (fmt(f3["peak_diff"], f3["peak_diff_err"]), verdict_sign(f3["peak_diff"], f3["peak_diff_err"], +1),
                    f3["peak_diff"])
    return res


def ledger_rows(readings, rows, runs):
    """What the direct channels say, per reading and P_init (measure cycles of all seeds)."""
    ledger = []
    for x in readings:
        for pv in sorted({r["p_init"] for r in rows if r["reading"] == x}):
            paths = [p for (rd, pi, _, p) in runs if rd == x and abs(pi - pv) < 1e-9]
            ch = run_channels(paths)
            if "e_w" not in ch:
                continue
            ew = ch["e_w"].sum()
            g = lambda k: ch[k].sum() if k in ch else np.nan  # noqa: E731
            ledger.append({"reading": x, "p_init": pv, "cycles": len(ch["e_w"]),
                           "e_bf_over_e_bb": g("e_bf") / g("e_bb") if g("e_bb") > 0 else np.nan,
                           "frac_bb": g("e_bb") / (g("e_bb") + g("e_l_balance")),
                           "frac_bb_paper": g("e_bb") / (g("e_bb") + g("e_l_paper")),
                           "e_damp_n_over_e_w": g("e_damp_n") / ew, "e_damp_t_over_e_w": g("e_damp_t") / ew,
                           "e_slip_over_e_w": g("e_slip") / ew,
                           "max_residual_over_e_w": float(np.max(np.abs(ch["residual"] / ch["e_w"])))})
    return ledger


POINT_CLAIMS = ("H", "H'")  # the claims of one point (the lowest P_init); Fig. 3 and 6 name theirs


def main(argv=None):
    ap = argparse.ArgumentParser(prog="scorecard.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("sweeps", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--low", type=float, default=None, help="P_init of the headline (default: the lowest)")
    ap.add_argument("--fig6-low", type=float, default=0.08)
    ap.add_argument("--fig6-high", type=float, default=0.4)
    ap.add_argument("--fig3", type=float, default=0.2)
    ap.add_argument("--p-star", type=float, default=None,
                    help="the cohesion pressure P* of claims C, C' (default: docs/data/cohesion.json's, the paper reading's)")
    ap.add_argument("--p-star-err", type=float, default=None, help="its standard error (default 0 with --p-star)")
    ap.add_argument("--p-star-readings", default=COHESION_READINGS_JSON,
                    help="each reading's own P* (python/cohesion.py --readings-json; default "
                         "docs/data/cohesion_readings.json; 'none': the one P* for every reading)")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    rc = MS.main(list(a.sweeps) + ["--out", a.out, "-q"])
    if rc != 0:
        return rc
    t, keys = MS.load(a.sweeps, False, lambda s: None)
    pt = POOL.pool(None, t, keys=keys, roots=list(t["_root"]), log=lambda s: None)
    means = MS.run_means(t, keys)
    rows = MS.study_rows(pt, keys, MS.seed_covariances(means))
    fits, _ = MS.fit_groups(rows, keys)
    fit_of = {(f["reading"], f["wet"]): f for f in fits}
    readings = []
    for r in rows:
        if r["reading"] not in readings:
            readings.append(r["reading"])
    runs = run_dirs(t)
    wet_readings = [x for x in readings if any(r["reading"] == x and r["wet"] == "wet" for r in rows)]
    dry_readings = [x for x in readings if x not in wet_readings]
    ps, pse, ps_src = p_star(a.p_star, a.p_star_err)
    own_ps = {} if (a.p_star is not None or a.p_star_readings == "none") else p_star_readings(a.p_star_readings)
    drifts = drift_table(means)
    drift_of = {(d["reading"], d["wet"], d["p_init"]): d for d in drifts}

    def dry_of(x):
        return f"{x}_dry" if f"{x}_dry" in dry_readings else ("paper_dry" if "paper_dry" in dry_readings else None)

    table = []  # one dict per claim × reading
    for x in wet_readings:
        pr = own_ps.get(x)
        if pr is not None and np.isfinite(pr[0]):
            pstar_x = (pr[0], pr[1], f"{x}'s own", ps, pse)
        else:
            why = f"; its own not determined: {pr[2]}" if pr is not None else ""
            pstar_x = (ps, pse, f"from {ps_src}{why}", ps, pse)
        res, low, pcs, xd, f3 = score_reading(x, rows, fit_of, dry_of, runs, a, pstar_x)
        per_seed = seed_values(means, x, xd, low["p_init"], pstar_x[0], f3)
        own = [d for d in drifts if d["reading"] == x and d["wet"] == "wet"]
        for cid, _, _, _ in CLAIMS:
            v, vd, num = res.get(cid, ("–", "–", np.nan))
            dd = distance(cid, num, per_seed, min(pcs), max(pcs)) if cid in res else None
            if cid in ("5c", "5c'") and dd is not None and np.isfinite(dd[3]):
                # the check on the propagated error: the crossings of each seed's own lines
                v += f"; each seed's own lines: sd {dd[3]:.2g}, se {dd[3] / np.sqrt(dd[4]):.2g}"
            extra = None
            if cid in ("H", "H'") and dd is not None and np.isfinite(num):
                _, sd, se, _ = mean_sd_se(per_seed.get(cid, []))
                extra = f"from 3/4 (l.583): {(num - THREE_QUARTERS) / sd:+.2g} sd, {(num - THREE_QUARTERS) / se:+.2g} se" if sd else None
            pv = {"6a": a.fig6_low, "6b": a.fig6_low, "6c": a.fig6_low, "3": a.fig3}.get(cid, low["p_init"] if cid in POINT_CLAIMS else None)
            dr = drift_text(drift_of.get((x, "wet", pv))) if pv is not None else drift_range_text(own)
            table.append({"claim": cid, "reading": x, "value": v, "verdict": vd,
                          "number": num, "paper": PAPER.get(cid, (None, ""))[1],
                          "sd_seeds": dd[3] if dd else np.nan, "n_seeds": dd[4] if dd else 0,
                          "dist_sd": dd[1] if dd else np.nan, "dist_se": dd[2] if dd else np.nan,
                          "distance": dist_text(dd, extra), "drift": dr if cid in res else "–"})
    ledger = ledger_rows(readings, rows, runs)
    write_outputs(a.out, table, ledger, drifts, wet_readings, (ps, pse, ps_src))
    print(f"wrote {a.out}/scorecard.md, ledger.md, drift.md ({len(wet_readings)} wet readings, {len(ledger)} ledger rows)")
    return 0


def write_outputs(out, table, ledger, drifts, wet_readings, pstar):
    cols = ["claim", "reading", "value", "verdict", "number", "paper", "sd_seeds", "n_seeds", "dist_sd", "dist_se",
            "distance", "drift"]
    with open(os.path.join(out, "scorecard.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in table:
            w.writerow([MS._csv_value(row[c]).strip('"') if isinstance(row[c], float) else row[c] for c in cols])
    with open(os.path.join(out, "ledger.csv"), "w", newline="") as f:
        lc = list(ledger[0].keys()) if ledger else []
        w = csv.writer(f)
        w.writerow(lc)
        for r in ledger:
            w.writerow([r[c] for c in lc])
    dcols = ["reading", "wet", "p_init", "n_seeds"] + [f"{q}_{s}" for q, _ in DRIFTED for s in
                                                       ("mean", "half_diff", "half_diff_err", "half_diff_rel", "slope", "slope_err")]
    MS.write_csv(os.path.join(out, "drift.csv"), drifts, dcols)
    with open(os.path.join(out, "scorecard.md"), "w") as f:
        f.write("# Scorecard: the paper's claims in each reading\n\n")
        f.write("| claim | where | criterion | " + " | ".join(wet_readings) + " |\n")
        f.write("|---|---|---|" + "---|" * len(wet_readings) + "\n")
        for cid, where, text, crit in CLAIMS:
            cells = []
            for x in wet_readings:
                r = next((r for r in table if r["claim"] == cid and r["reading"] == x), None)
                if r is None:
                    cells.append("–")
                    continue
                c = f"**{r['verdict']}**: {r['value']}"
                if r["distance"] != "–":
                    c += f"; from the paper's {r['paper']}: {r['distance']}"
                if r["drift"] != "–":
                    c += f"; drift: {r['drift']}"
                cells.append(c)
            f.write(f"| {cid} | {where} | {text} — *{crit}* | " + " | ".join(cells) + " |\n")
        f.write("\nEnergies per cycle per system particle; slopes of E vs P_cf in those units per unit pressure. "
                f"P* of claims C, C': each reading's own where python/cohesion.py determined it (docs/data/"
                f"cohesion_readings.json), else {pstar[0]:.4g} ± {pstar[1]:.2g} (from {pstar[2]}, the paper reading's); "
                "named in each cell. "
                "*From the paper's value*: (number − the paper's) / sd and / se, sd the standard deviation across the "
                "seeds of the claim's number computed from each seed's runs alone (unweighted fits of that seed's "
                "points), se = sd/sqrt(n); for a crossing the paper's value is the nearer end of the points' P_cf "
                "range. *Drift*: the second half of the measured cycles − the first half, over the mean, mean ± se "
                "across the seeds (for a point claim its point's, for a fit the range over the points; drift.md).\n")
    with open(os.path.join(out, "drift.md"), "w") as f:
        f.write("# Drift over the measured cycles\n\nPer point: the mean over the seeds of the run means; Δ = the mean "
                "of the second half of the measured cycles − the first half's (the middle cycle in neither when their "
                "number is odd); slope: least squares per cycle; each ± the standard error across the seeds. Ruptures "
                "per system particle per cycle.\n\n")
        f.write("| reading | wet | P_init | n | " + " | ".join(f"{n} | Δ{n.split(' ')[0]} (half) | slope per cycle"
                                                           for _, n in DRIFTED) + " |\n")
        f.write("|---|---|---|---|" + "---|---|---|" * len(DRIFTED) + "\n")
        for d in drifts:
            cells = []
            for q, _ in DRIFTED:
                cells += [fmt(d[f"{q}_mean"]), fmt(d[f"{q}_half_diff"], d[f"{q}_half_diff_err"]),
                          fmt(d[f"{q}_slope"], d[f"{q}_slope_err"])]
            f.write(f"| {d['reading']} | {d['wet']} | {d['p_init']:g} | {d['n_seeds']} | " + " | ".join(cells) + " |\n")
    with open(os.path.join(out, "ledger.md"), "w") as f:
        f.write("# What the ledger says (measure cycles, all seeds summed)\n\n")
        f.write("| reading | P_init | cycles | e_bf/e_bb | E_bb/(E_bb+E_l) | E_bb/(E_bb+E_l_paper) | e_damp_n/e_w | "
                "e_damp_t/e_w | e_slip/e_w | max \\|residual\\|/e_w |\n|---|---|---|---|---|---|---|---|---|---|\n")
        for r in ledger:
            f.write(f"| {r['reading']} | {r['p_init']:g} | {r['cycles']} | {fmt(r['e_bf_over_e_bb'])} | {fmt(r['frac_bb'])} | "
                    f"{fmt(r['frac_bb_paper'])} | {fmt(r['e_damp_n_over_e_w'])} | {fmt(r['e_damp_t_over_e_w'])} | "
                    f"{fmt(r['e_slip_over_e_w'])} | {fmt(r['max_residual_over_e_w'], digits=2)} |\n")


if __name__ == "__main__":
    sys.exit(main())
