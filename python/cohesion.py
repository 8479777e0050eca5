#!/usr/bin/env python3
"""The paper's internal-cohesion estimate (§III "Internal Cohesion"), with wetdem.

  1. A wet pack at rest without confinement (P_init -> 0: the walls barely push, the
     bridges pull the pack together): its elastic energy E_el,wet.
  2. Dry packs at rest under confining pressures P: E_el,dry(P); the pressure P* at
     which the dry pack stores as much elastic energy as the unconfined wet one is the
     "internal cohesion" expressed as a confining pressure (paper: P_cf ~ 0.07).
  3. E_l of the dry pack at P*, from the linear fit of E_l against P_cf of a sweep's dry
     runs, set against E_bb of the sweep's wet runs at the lowest pressure (paper: E_l at
     P* is less than a third of E_bb).

  /usr/bin/python3 python/cohesion.py --sweep SWEEP_DIR [--out DIR] [--wetdem PATH]
                   [--p-dry 0.005,0.01,...] [--p-free 0.001] [--seeds 1,2,3]
                   [--set KEY=VALUE ...] [--wet-set KEY=VALUE ...]

--set passes a config value to every rest run (a reading of the model: e.g.
material.kt_over_kn=0.05), --wet-set to the wet one only (a switch that acts only through
bridges, e.g. capillary.formation=distance); the model study's P* per reading
(docs/reproduction.md, "The paper's route per reading") is made that way: with --reading
NAME --readings-json FILE the result's P*, its error, the rest energies and the sets are
also stored in FILE under readings.NAME (python/scorecard.py reads it for claims C, C').

Writes OUT/cohesion.json and OUT/cohesion.png. Energies per system particle (the sweep's
per-cycle values are per particle and cycle, as in sweep.csv's *_mean columns divided by
n_system). Each rest state is the end of the compression phase of a shear-cell run.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

os.environ.setdefault("MPLBACKEND", "Agg")
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from wetdem_plot import style as ST  # noqa: E402


def rest_state(exe, out, wet, p, seed, extra=()):
    """Run compression only and return (e_el_n + e_el_t, n_system, P1, P2) at rest; extra:
    more --set KEY=VALUE for the run."""
    summ = os.path.join(out, "summary.json")
    if not os.path.exists(summ) or json.load(open(summ)).get("status") != "complete":
        args = [exe, "run", "--out", out, "-q", "--set", f"capillary.enabled={'true' if wet else 'false'}",
                "--set", f"protocol.p_init={p}", "--set", f"scenario.seed={seed}",
                "--set", "protocol.servo_max_cycles=0", "--set", "protocol.servo_min_cycles=0",
                "--set", "protocol.fixed_max_cycles=0", "--set", "protocol.fixed_min_cycles=0",
                "--set", "protocol.measure_cycles=1", "--set", "protocol.period=100",
                "--set", "protocol.compress_max_time=20000", "--set", "output.every=50"]
        for kv in extra:
            args += ["--set", kv]
        subprocess.run(args, check=True)
    rows = list(csv.DictReader(open(os.path.join(out, "timeseries.csv"))))
    last = [r for r in rows if r["phase"] == "compress"][-1]
    s = json.load(open(summ))
    reason = s["phases"][0]["reason"]
    return (float(last["e_el_n"]) + float(last["e_el_t"]), s["n_system"], float(last["p1"]), float(last["p2"]), reason)


def store_reading(path, name, res, n_dry):
    """Merge one reading's P* into the JSON file path (readings.NAME); a file that is not
    such a table is refused, never overwritten."""
    doc = {"what": "P* (python/cohesion.py) per reading of the model study", "readings": {}}
    if os.path.exists(path):
        with open(path) as f:
            doc = json.load(f)
        if not isinstance(doc.get("readings"), dict):
            raise SystemExit(f"cohesion.py: {path} is not a readings table (no 'readings' object)")
    reasons = res["rest_reasons"]
    doc["readings"][name] = {
        "set": res["set"], "wet_set": res["wet_set"], "p_star": res["p_star"], "p_star_stderr": res["p_star_stderr"],
        "e_el_wet_unconfined_mean": res["e_el_wet_unconfined_mean"],
        "e_el_wet_unconfined_stderr": res["e_el_wet_unconfined_stderr"], "p_dry": res["p_dry"],
        "e_el_dry_per_particle": res["e_el_dry_per_particle"], "wet_rest_reasons": reasons, "n_dry_runs": n_dry,
        "dry_not_at_rest": res["dry_not_at_rest"]}
    with open(path, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=True)
        f.write("\n")


def figure(res):
    """The figure from cohesion.json's content: E_el of the dry packs at rest against P,
    the unconfined wet pack's level and the crossing P*."""
    import matplotlib.pyplot as plt
    ST.apply()
    from wetdem_plot import fits as F
    fig, ax = plt.subplots(figsize=ST.size(2.8))
    n = len(res.get("seeds", [])) or None
    mean_of = f"mean of {n} seeds ± standard error" if n and n > 1 else "one seed"
    ax.errorbar(res["p_dry"], res["e_el_dry_per_particle"], yerr=res.get("e_el_dry_per_particle_stderr"),
                marker="s", ms=4, capsize=2, color=ST.DRY_COLOR, label=f"dry pack at rest ({mean_of})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ew, ew_se = res["e_el_wet_unconfined_mean"], res.get("e_el_wet_unconfined_stderr")
    ax.axhline(ew, color=ST.WET_COLOR,
               label=f"wet pack at $P_{{\\rm init}}$ = {res['p_init_unconfined_wet']:g} (unconfined): "
                     f"({F.pm_round(ew * 1e3, ew_se * 1e3 if ew_se is not None else None)})" + r"$\times 10^{-3}$")
    if ew_se is not None and np.isfinite(ew_se) and ew_se > 0:
        ax.axhspan(ew - ew_se, ew + ew_se, color=ST.WET_COLOR, alpha=0.2, lw=0)
    pstar = res["p_star"]
    if pstar is not None and np.isfinite(pstar):
        ax.axvline(pstar, color=ST.CROSS_COLOR, ls=":",
                   label=f"they cross at $P^*$ = {F.pm_round(pstar, res.get('p_star_stderr'))} {ST.P_UNIT}")
    ax.set_xlabel(ST.label(r"P_{\rm init}", ST.P_UNIT, "confining pressure"))
    ax.set_ylabel(ST.label(r"E_{\rm el}/N", ST.E_UNIT, "elastic energy per particle"))
    ax.set_title("internal cohesion as a confining pressure")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.25), borderaxespad=0.0)
    return fig


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", required=True, help="a sweep directory with wet and dry runs (sweep.csv)")
    ap.add_argument("--out", default="", help="output directory (default SWEEP/cohesion)")
    ap.add_argument("--wetdem", default=os.path.join(ROOT, "build", "release", "apps", "wetdem", "wetdem"))
    ap.add_argument("--p-dry", default="0.002,0.005,0.01,0.02,0.04,0.07,0.1")
    ap.add_argument("--p-free", type=float, default=0.001, help="the 'unconfined' wet pack's P_init")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="for every rest run")
    ap.add_argument("--wet-set", action="append", default=[], metavar="KEY=VALUE", help="for the wet rest run only")
    ap.add_argument("--reading", default="", help="the reading's name in --readings-json")
    ap.add_argument("--readings-json", default="", help="also store P* under readings.NAME of this JSON file")
    a = ap.parse_args()
    if bool(a.reading) != bool(a.readings_json):
        ap.error("--reading and --readings-json go together")
    out = a.out or os.path.join(a.sweep, "cohesion")
    os.makedirs(out, exist_ok=True)
    seeds = [int(s) for s in a.seeds.split(",")]
    pdry = [float(p) for p in a.p_dry.split(",")]

    # 1. unconfined wet pack
    wet = [rest_state(a.wetdem, os.path.join(out, f"wet_free_s{s}"), True, a.p_free, s, a.set + a.wet_set) for s in seeds]
    ns = wet[0][1]
    e_wet = np.array([w[0] for w in wet]) / ns
    # 2. dry packs at rest
    e_dry, e_dry_se, dry_reasons = [], [], []
    for p in pdry:
        rs = [rest_state(a.wetdem, os.path.join(out, f"dry_p{p}_s{s}"), False, p, s, a.set) for s in seeds]
        dry_reasons += [r[4] for r in rs]
        v = np.array([r[0] for r in rs]) / ns
        e_dry.append(float(v.mean()))
        e_dry_se.append(float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else float("nan"))
    e_dry = np.array(e_dry)
    ew = float(np.mean(e_wet))
    ew_se = float(np.std(e_wet, ddof=1) / np.sqrt(len(e_wet))) if len(e_wet) > 1 else float("nan")
    # E_el grows with P (faster than linearly): interpolate log E against log P
    order = np.argsort(pdry)
    lp, le = np.log(np.array(pdry)[order]), np.log(e_dry[order])

    def crossing(e):
        return float(np.exp(np.interp(np.log(e), le, lp))) if e > 0 and le[0] <= np.log(e) <= le[-1] else float("nan")

    pstar = crossing(ew)
    # its error: the relative errors of the wet level and of the dry curve at P* (between
    # the seeds), through the local slope of log E_el against log P (≈ 2)
    pstar_se = float("nan")
    if np.isfinite(pstar) and np.isfinite(ew_se):
        rel_dry = np.array(e_dry_se)[order] / e_dry[order]
        k = float(np.interp(np.log(pstar), lp, np.gradient(le, lp)))
        r = float(np.interp(np.log(pstar), lp, rel_dry))
        pstar_se = pstar * float(np.hypot(ew_se / ew, r)) / k if k > 0 and np.isfinite(r) else float("nan")

    # 3. the sweep: E_l(P_cf) of the dry runs (linear fit) and E_bb of the wet runs
    rows = list(csv.DictReader(open(os.path.join(a.sweep, "sweep.csv"))))
    def f(r, k):
        try:
            return float(r[k])
        except (KeyError, ValueError):
            return float("nan")
    dry = [r for r in rows if r.get("capillary.enabled", "").lower() in ("false", "0") and r.get("status") == "complete"]
    wetr = [r for r in rows if r.get("capillary.enabled", "").lower() in ("true", "1") and r.get("status") == "complete"]
    x = np.array([f(r, "p_cf_mean") for r in dry])
    y = np.array([f(r, "e_l_balance_mean") / f(r, "n_system") for r in dry])
    ok = np.isfinite(x) & np.isfinite(y)
    slope, icpt = (np.polyfit(x[ok], y[ok], 1) if ok.sum() >= 2 else (float("nan"), float("nan")))
    el_at_pstar = float(slope * pstar + icpt) if np.isfinite(pstar) else float("nan")
    wetr.sort(key=lambda r: f(r, "protocol.p_init"))
    low = wetr[0] if wetr else None
    ebb_low = f(low, "e_bb_mean") / f(low, "n_system") if low else float("nan")
    el_low = f(low, "e_l_balance_mean") / f(low, "n_system") if low else float("nan")

    res = {
        "p_init_unconfined_wet": a.p_free,
        "e_el_wet_unconfined_per_particle": e_wet.tolist(),
        "e_el_wet_unconfined_mean": ew,
        "e_el_wet_unconfined_stderr": ew_se,
        "seeds": seeds,
        "p_dry": pdry,
        "e_el_dry_per_particle": e_dry.tolist(),
        "e_el_dry_per_particle_stderr": e_dry_se,
        "p_star": pstar,
        "p_star_stderr": pstar_se,
        "dry_fit_e_l_vs_p_cf": {"slope": float(slope), "intercept": float(icpt), "n": int(ok.sum())},
        "e_l_dry_at_p_star_per_particle_cycle": el_at_pstar,
        "wet_lowest_p_init": f(low, "protocol.p_init") if low else float("nan"),
        "wet_lowest_p_cf": f(low, "p_cf_mean") if low else float("nan"),
        "e_bb_wet_low_per_particle_cycle": ebb_low,
        "e_l_wet_low_per_particle_cycle": el_low,
        "ratio_e_l_dry_at_p_star_over_e_bb_wet_low": el_at_pstar / ebb_low if ebb_low else float("nan"),
        "rest_reasons": sorted({w[4] for w in wet}),
        "dry_not_at_rest": sum(1 for r in dry_reasons if r != "at rest"),
        "set": a.set,
        "wet_set": a.wet_set,
    }
    json.dump(res, open(os.path.join(out, "cohesion.json"), "w"), indent=1)
    if a.readings_json:
        store_reading(a.readings_json, a.reading, res, len(seeds) * len(pdry))

    fig = figure(res)
    ST.save(fig, os.path.join(out, "cohesion.png"))
    ST.save(fig, os.path.join(out, "cohesion.pdf"))
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
