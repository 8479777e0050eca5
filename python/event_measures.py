#!/usr/bin/python3
"""event_measures.py: what the bridge events of each run of a sweep say (docs/reproduction.md,
"What the bridge events say").

For every run of SWEEP_DIR (runs with events.csv, a shear cell with measured cycles), over
its measured cycles:
  ruptures_per_particle_cycle   rupture rows / (system particles × measured cycles)
  wall_share_e_bb               share of the rupture energy booked on pairs with a wall disk
  reform_within_T72             ruptures whose pair forms a bridge again within T/72
  reform_median                 median time (τc) until the pair forms a bridge again (inf: never)
  never_reformed                ruptures whose pair never forms a bridge again in the run
  form_distance_share           formations with the disks apart (capillary.formation = "distance")
  gap_form_median               median surface gap at formation (d̄)
  rec_1step, rec_T720, rec_T72  the paper's estimator (net decreases of N_b between samples)
                                over the true number of ruptures, N_b sampled every step,
                                every T/720 and every T/72 (N_b rebuilt from the events)
  e_bb_count_over_e_bb          cycles.csv's e_bb_count (the estimator at the sample
                                interval, E_c(S_max) of mean disks) over the exact e_bb
  frac_paper                    Σ e_bb / (Σ e_bb + Σ e_l_paper)
Writes SWEEP_DIR/events_measures.csv (one row per run) and prints each reading's mean ±
standard error across its seeds.

  /usr/bin/python3 python/event_measures.py SWEEP_DIR
"""
import glob
import os
import sys

import numpy as np
import pandas as pd

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None


def run_config(d):
    path = os.path.join(d, "config.toml")
    if tomllib:
        with open(path, "rb") as f:
            return tomllib.load(f)
    raise RuntimeError("event_measures.py needs Python 3.11 (tomllib)")


def reformation_times(ev, s0, s1, dt):
    """For each rupture in (s0, s1]: the time until its pair forms a bridge again (inf: never)."""
    nxt, out = {}, []
    steps, kinds = ev["step"].to_numpy(), ev["kind"].to_numpy()
    ii, jj = ev["id_i"].to_numpy(), ev["id_j"].to_numpy()
    for k in range(len(ev) - 1, -1, -1):  # backwards: the next formation of each pair is known
        key = (int(ii[k]), int(jj[k]))
        if kinds[k] == "rupture":
            if s0 < steps[k] <= s1:
                out.append((nxt[key] - steps[k]) * dt if key in nxt else np.inf)
        else:
            nxt[key] = steps[k]
    return np.array(out)


def recovered(ev, s0, s1, interval, n_ruptures):
    """Net decreases of N_b sampled every `interval` steps over (s0, s1], over the ruptures."""
    steps = ev["step"].to_numpy()
    delta = np.where(ev["kind"].to_numpy() == "rupture", -1, 1)
    nb = np.cumsum(delta)  # N_b after each event (events.csv is in step order, from step 0)
    grid = np.arange(s0, s1 + 1, interval)
    if grid[-1] != s1:
        grid = np.append(grid, s1)
    idx = np.searchsorted(steps, grid, side="right") - 1
    nbg = np.where(idx >= 0, nb[np.maximum(idx, 0)], 0)
    dec = np.diff(nbg)
    return -dec[dec < 0].sum() / max(n_ruptures, 1)


def measures(d):
    cfg = run_config(d)
    dt, period = cfg["time"]["dt"], cfg["protocol"]["period"]
    spc = int(round(period / dt))
    ev = pd.read_csv(os.path.join(d, "events.csv"), comment="#")
    cyc = pd.read_csv(os.path.join(d, "cycles.csv"), comment="#")
    m = cyc[cyc["phase"] == "measure"]
    fs = pd.read_csv(os.path.join(d, "final_state.csv"), comment="#")
    n_sys = int((fs["group"] == "system").sum())
    s0, s1 = int(m["start_step"].min()), int(m["end_step"].max())
    em = ev[(ev["step"] > s0) & (ev["step"] <= s1)]
    rup, form = em[em["kind"] == "rupture"], em[em["kind"] != "rupture"]
    if len(rup) != int(m["n_ruptured"].sum()) or len(form) != int(m["n_formed"].sum()):
        raise RuntimeError(f"{d}: events.csv does not match cycles.csv's counts")
    ref = reformation_times(ev, s0, s1, dt)
    return dict(P_cf=m["p_cf"].mean(), ruptures_per_particle_cycle=len(rup) / n_sys / len(m),
                wall_share_e_bb=rup.loc[rup["wall"] == 1, "energy"].sum() / rup["energy"].sum(),
                reform_within_T72=float(np.mean(ref <= period / 72)), reform_median=float(np.median(ref)),
                never_reformed=float(np.mean(~np.isfinite(ref))),
                form_distance_share=float(np.mean(form["kind"] == "form_distance")),
                gap_form_median=form["gap"].median(), rec_1step=recovered(ev, s0, s1, 1, len(rup)),
                rec_T720=recovered(ev, s0, s1, max(1, spc // 720), len(rup)),
                rec_T72=recovered(ev, s0, s1, max(1, spc // 72), len(rup)),
                e_bb_count_over_e_bb=m["e_bb_count"].sum() / m["e_bb"].sum(),
                frac_paper=m["e_bb"].sum() / (m["e_bb"].sum() + m["e_l_paper"].sum()))


def main(argv):
    if len(argv) != 1:
        print(__doc__)
        return 2
    root = argv[0]
    rows = []
    for d in sorted(glob.glob(os.path.join(root, "run_*"))):
        if not os.path.isfile(os.path.join(d, "events.csv")):
            continue
        name = os.path.basename(d)
        variant = name.split("_", 2)[2].rsplit("_seed", 1)[0] if "_seed" in name else name.split("_", 2)[-1]
        seed = int(name.rsplit("=", 1)[1]) if "seed=" in name else 0
        rows.append(dict(run=name, reading=variant, seed=seed, **measures(d)))
    if not rows:
        print(f"event_measures.py: no run with events.csv under {root}", file=sys.stderr)
        return 1
    t = pd.DataFrame(rows)
    t.to_csv(os.path.join(root, "events_measures.csv"), index=False)
    g = t.groupby("reading", sort=False)
    for col in t.columns[3:]:
        mu, n = g[col].mean(), g[col].count()
        se = g[col].std(ddof=1) / np.sqrt(n)
        print(f"{col:28s} " + "   ".join(f"{r}: {mu[r]:.4g} ± {se[r]:.2g}" for r in mu.index))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
