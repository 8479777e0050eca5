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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# the measures are computed in wetdem_plot.events, which the event figures of
# `wetdem plot` share
from wetdem_plot.events import measures, recovered, reformation_times, run_config  # noqa: E402,F401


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
