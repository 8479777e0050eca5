#!/usr/bin/env python3
"""model_study.py SWEEP_DIR [SWEEP_DIR ...] --out DIR: tables of a model study.

A study compares "readings" of the model (the [[variant]]s of a sweep, or whole sweeps)
over P_init, wet/dry and seeds. The runs that differ only in scenario.seed are pooled
into one point (wetdem_plot.pooled; errors as in docs/statistics.md: across the seeds
when n_seeds ≥ 2, else the run's autocorrelation-corrected error over its measured
cycles). It writes to DIR:

  study_table.csv / .md   one row per reading × P_init × wet/dry (× any other grid key):
                          n_seeds, E_bb/(E_bb+E_l), E_bb/(E_bb+E_l_paper), E_diss, E_bb,
                          E_l (= e_l_balance), P_cf, D²min, and the ledger channels e_bf,
                          e_l_paper, residual, e_w, residual/e_w — each mean ± error; a
                          channel the runs do not write is nan (CSV) or "–" (Markdown)
  study_fits.csv / .md    per reading × wet/dry (× other keys): weighted linear fits vs
                          P_cf of E_diss, E_bb, E_l, D²min (slope, intercept ± standard
                          errors, χ²/dof) and the P_cf where the E_bb and E_l fits cross ±
                          its propagated error (with the covariance of E_bb and E_l across
                          the seeds of each point: *_err; taken as independent: *_err_indep)
  study.json              all of it

Each point also carries the covariance of its E_bb and E_l (and E_l_paper) means across
the seeds (cov_e_bb_e_l, cov_e_bb_e_l_paper: the sample covariance of the run means over
n_seeds; 0 for one seed). --keep DIR instead copies the study's raw tables into DIR, small
enough for the repository (keep_tables: sweep.csv without its per-run means, each run's
cycles.csv with the columns the tables use, a summary.json of four keys, and the measured
cycles of alpha_bins.csv summed per branch and bin), from which this script and
python/scorecard.py give the same numbers.

The reading of a run is its `variant` (sweep.csv has that column when the sweep file has
[[variant]] tables); a sweep without variants is one reading named after its directory.
With several sweeps a reading name found in more than one of them is prefixed with the
sweep's directory name ("sweepA/wet"), unless --pool-sweeps (then their runs are seeds
of the same points). Energies are per cycle per system particle (--totals: per cycle for
the pack); D²min is the mean per particle per D²min interval, averaged over the cycle.
Exit status 0, 1 when no complete run was found, 2 for bad usage.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from wetdem_plot import fits as F  # noqa: E402
from wetdem_plot import pooled as POOL  # noqa: E402
from wetdem_plot import stats as S  # noqa: E402
from wetdem_plot.data import DataError, Sweep, Table, truthy  # noqa: E402

WET = "capillary.enabled"
PINIT = "protocol.p_init"
# (quantity in the pooled table, column stem in the outputs, Markdown header)
QUANTITIES = [
    ("frac_bb", "frac_bb", "E_bb/(E_bb+E_l)"),
    ("frac_bb_paper", "frac_bb_paper", "E_bb/(E_bb+E_l_paper)"),
    ("e_diss", "e_diss", "E_diss"),
    ("e_bb", "e_bb", "E_bb"),
    ("e_l_balance", "e_l", "E_l"),
    ("p_cf", "p_cf", "P_cf"),
    ("d2min_mean", "d2min", "D²min"),
    ("e_bf", "e_bf", "E_bf"),
    ("e_l_paper", "e_l_paper", "E_l_paper"),
    ("residual", "residual", "residual"),
    ("e_w", "e_w", "E_w"),
    ("residual_over_e_w", "residual_over_e_w", "residual/E_w"),
]
# (pair of quantities, column stem) whose covariance across the seeds each point carries
COVARIED = [(("e_bb", "e_l_balance"), "cov_e_bb_e_l"), (("e_bb", "e_l_paper"), "cov_e_bb_e_l_paper")]
FITTED = [("e_diss", "e_diss", "E_diss"), ("e_bb", "e_bb", "E_bb"), ("e_l_balance", "e_l", "E_l"),
          ("d2min_mean", "d2min", "D²min"), ("e_l_paper", "e_l_paper", "E_l_paper")]


def _str_col(t, name):
    if name not in t:
        return np.array([""] * len(t), dtype=object)
    v = t[name]
    if v.dtype.kind == "f":
        return np.array(["" if not np.isfinite(x) else (f"{x:g}") for x in v], dtype=object)
    return np.array([str(x).strip() for x in v], dtype=object)


def load(dirs, pool_sweeps=False, log=print):
    """The complete runs of the sweeps as one Table with `reading` and `_root` columns, and
    the key columns (reading first)."""
    parts = []
    for d in dirs:
        sw = Sweep(d)
        t = sw.complete()
        if len(t) == 0:
            log(f"{d}: no complete runs")
            continue
        name = os.path.basename(os.path.normpath(d))
        var = _str_col(t, "variant")
        reading = np.array([v if v and v.lower() != "nan" else name for v in var], dtype=object)
        parts.append((d, name, t, reading, POOL.key_columns(t)))
    if not parts:
        return None, []
    if len(parts) > 1 and not pool_sweeps:
        seen = {}
        for d, name, t, reading, _ in parts:
            for r in set(reading):
                seen.setdefault(r, set()).add(d)
        parts = [(d, name, t, np.array([f"{name}/{r}" if len(seen[r]) > 1 else r for r in reading], dtype=object), k)
                 for d, name, t, reading, k in parts]
    names = []
    for _, _, t, _, _ in parts:
        for c in t.names():
            if c not in names:
                names.append(c)
    cols = {"reading": np.concatenate([p[3] for p in parts]).astype(str),
            "_root": np.concatenate([np.array([p[0]] * len(p[2]), dtype=object) for p in parts]).astype(str)}
    for c in names:
        if all(c in p[2] and p[2][c].dtype.kind == "f" for p in parts):
            cols[c] = np.concatenate([p[2][c] for p in parts])
        elif all(c not in p[2] or p[2][c].dtype.kind == "f" for p in parts) and any(c in p[2] for p in parts):
            cols[c] = np.concatenate([p[2][c] if c in p[2] else np.full(len(p[2]), np.nan) for p in parts])
        else:
            cols[c] = np.concatenate([_str_col(p[2], c) for p in parts]).astype(str)
    keys = ["reading"]
    for p in parts:
        for c in p[4]:
            if c not in keys and c != "variant":
                keys.append(c)
    return Table(cols, "+".join(dirs)), keys


def run_means(t, keys, quantities=("p_cf", "e_bb", "e_l_balance", "e_l_paper", "e_diss", "d2min_mean", "frac_bb",
                                    "frac_bb_paper", "n_ruptured"), per_particle=True):
    """One dict per complete run of the loaded table t: its point (`group`, the tuple the
    seed pooling groups by), reading, wet, p_init, seed, n_system, path and, for each
    quantity, the mean over its measured cycles (energies and n_ruptured per system
    particle, unless per_particle is false; frac_bb(_paper) the mean of the per-cycle ratios, as the pooling forms them)
    and the measured cycles' series (`series`: {q: array}). Runs without a readable
    cycles.csv are left out."""
    from wetdem_plot.data import Run
    kc = [c for c in keys if c in t]
    out = []
    for k in range(len(t)):
        p = os.path.join(str(t["_root"][k]), str(t["dir"][k]))
        if not os.path.isdir(p):
            continue
        try:
            c = Run(p).cycles
        except (DataError, OSError, ValueError):
            continue
        if c is None or "phase" not in c:
            continue
        m = c.where(c["phase"] == "measure")
        if len(m) == 0:
            continue
        n = float(t["n_system"][k]) if "n_system" in t else float("nan")
        ser = {}
        for q in ("p_cf", "e_bb", "e_l_balance", "e_l_paper", "e_diss", "d2min_mean", "n_ruptured", "e_w"):
            if q in m and m[q].dtype.kind == "f":
                v = np.asarray(m[q], dtype=float)
                ser[q] = v / n if per_particle and (POOL.is_energy(q) or q == "n_ruptured") else v
        with np.errstate(divide="ignore", invalid="ignore"):
            if "e_bb" in ser and "e_l_balance" in ser:
                ser["frac_bb"] = ser["e_bb"] / (ser["e_bb"] + ser["e_l_balance"])
            if "e_bb" in ser and "e_l_paper" in ser:
                ser["frac_bb_paper"] = ser["e_bb"] / (ser["e_bb"] + ser["e_l_paper"])
        rec = {"group": tuple(POOL._key_value(t[col][k]) for col in kc), "reading": str(t["reading"][k]),
               "wet": ("wet" if truthy(t[WET][k:k + 1])[0] else "dry") if WET in t else "",
               "p_init": float(t[PINIT][k]) if PINIT in t and t[PINIT].dtype.kind == "f" else float("nan"),
               "seed": str(t["scenario.seed"][k]) if "scenario.seed" in t else "1", "n_system": n, "path": p,
               "series": ser}
        for q in quantities:
            rec[q] = float(np.mean(ser[q])) if q in ser and len(ser[q]) else float("nan")
        out.append(rec)
    return out


def seed_covariances(runs):
    """{point group: {stem: covariance of the two quantities' seed means}} (COVARIED): the
    sample covariance (ddof 1) of the run means over n_seeds; 0 for one seed, nan where a
    quantity is missing."""
    groups = {}
    for r in runs:
        groups.setdefault(r["group"], []).append(r)
    out = {}
    for g, rs in groups.items():
        d = {}
        for (qa, qb), stem in COVARIED:
            a = np.array([r.get(qa, np.nan) for r in rs])
            b = np.array([r.get(qb, np.nan) for r in rs])
            ok = np.isfinite(a) & np.isfinite(b)
            n = int(ok.sum())
            if n == 0:
                d[stem] = float("nan")
            elif n == 1:
                d[stem] = 0.0
            else:
                d[stem] = float(np.cov(a[ok], b[ok], ddof=1)[0, 1] / n)
        out[g] = d
    return out


def fmt_pm(m, e):
    if m is None or not np.isfinite(m):
        return "–"
    return F.pm(m, e)


def study_rows(pt, keys, covs=None):
    """One dict per pooled point, sorted by reading, wet/dry, P_init; covs: seed_covariances
    (the cov_* columns; nan without)."""
    rows = []
    kc = [c for c in keys if c in pt]
    for k in range(len(pt)):
        r = {"reading": str(pt["reading"][k])}
        cv = (covs or {}).get(tuple(POOL._key_value(pt[c][k]) for c in kc), {})
        for _, stem in COVARIED:
            r[stem] = cv.get(stem, float("nan"))
        r["wet"] = ("wet" if truthy(pt[WET][k:k + 1])[0] else "dry") if WET in pt else ""
        r["p_init"] = float(pt[PINIT][k]) if PINIT in pt and pt[PINIT].dtype.kind == "f" else float("nan")
        for c in keys:
            if c not in ("reading", WET, PINIT):
                v = pt[c][k]
                r[c] = f"{v:g}" if isinstance(v, (float, np.floating)) else str(v)
        r["n_seeds"] = int(pt["n_seeds"][k])
        r["seeds"] = str(pt["seeds"][k])
        for q, stem, _ in QUANTITIES:
            r[f"{stem}_mean"] = float(POOL.get(pt, q, "mean")[k])
            r[f"{stem}_err"] = float(POOL.get(pt, q, "stderr")[k])
            r[f"{stem}_se_seeds"] = float(POOL.get(pt, q, "se_seeds")[k])
            r[f"{stem}_se_within"] = float(POOL.get(pt, q, "se_within")[k])
            r[f"{stem}_tau_int"] = float(POOL.get(pt, q, "tau_int")[k])
        rows.append(r)
    rows.sort(key=lambda r: (r["reading"], r["wet"] != "wet", r["p_init"] if np.isfinite(r["p_init"]) else 1e300,
                             [str(r.get(c, "")) for c in keys]))
    return rows


def fit_groups(rows, keys):
    """Per reading × wet/dry × other keys (not P_init, not μ: derived from wet/dry)."""
    other = [c for c in keys if c not in ("reading", WET, PINIT, "material.mu")]
    groups = {}
    for r in rows:
        g = (r["reading"], r["wet"]) + tuple(str(r.get(c, "")) for c in other)
        groups.setdefault(g, []).append(r)
    out = []
    for g, rs in groups.items():
        x = np.array([r["p_cf_mean"] for r in rs])
        rec = {"reading": g[0], "wet": g[1]}
        rec.update({c: v for c, v in zip(other, g[2:])})
        rec["n_points"] = len(rs)
        fits = {}
        for q, stem, _ in FITTED:
            y = np.array([r[f"{stem}_mean"] for r in rs])
            e = np.array([r[f"{stem}_err"] for r in rs])
            f = F.fit(x, y, e)
            fits[stem] = f
            for what in ("slope", "intercept"):
                rec[f"{stem}_{what}"] = f[what] if f else float("nan")
                rec[f"{stem}_{what}_err"] = f[f"{what}_stderr"] if f else float("nan")
            rec[f"{stem}_chi2_dof"] = f["chi2_dof"] if f else float("nan")
            rec[f"{stem}_n"] = f["n"] if f else 0
            rec[f"{stem}_weighted"] = bool(f["weighted"]) if f else False
        bb = fits.get("e_bb")
        no_bridges = bb is None or (bb["slope"] == 0 and bb["intercept"] == 0)  # dry: no crossover
        # the crossover with E_l and with the paper's balance (E_l without e_bf; nan where the
        # runs lack it): its error with the covariance of E_bb and E_l across the seeds of each
        # point (the wall work splits between them: anticorrelated), and taken as independent
        for stem, name, cov in (("e_l", "crossover", "cov_e_bb_e_l"), ("e_l_paper", "crossover_paper", "cov_e_bb_e_l_paper")):
            cross = cross_covariance(rs, x, fits, "e_bb", stem, cov)
            rec[f"_cross_{stem}"] = cross
            xc, se = S.crossover_correlated(bb, fits.get(stem), cross) if fits.get(stem) else (None, None)
            _, si = S.crossover(bb, fits.get(stem)) if fits.get(stem) else (None, None)
            if no_bridges:
                xc = se = si = None
            rec[f"{name}_p_cf"] = float("nan") if xc is None else xc
            rec[f"{name}_p_cf_err"] = float("nan") if se is None else se
            rec[f"{name}_p_cf_err_indep"] = float("nan") if si is None else si
        rec["_fits"] = fits
        out.append(rec)
    return out, other


def cross_covariance(rs, x, fits, stem1, stem2, cov):
    """fit_cross_covariance of the fits of stem1 and stem2 through the points rs (their
    `cov` column the covariance of the two point means); None when a fit is missing."""
    f1, f2 = fits.get(stem1), fits.get(stem2)
    if not f1 or not f2:
        return None
    col = lambda st, w: np.array([r[f"{st}_{w}"] for r in rs])  # noqa: E731
    return S.fit_cross_covariance(x, col(stem1, "mean"), col(stem1, "err"), f1, col(stem2, "mean"), col(stem2, "err"), f2,
                                  np.array([r.get(cov, np.nan) for r in rs]))


# what keep_tables keeps of each run's cycles.csv (the columns the study, the scorecard, the
# ledger and the drift read) and of alpha_bins.csv (summed over the measured cycles)
KEEP_CYCLES = ["cycle", "phase", "p_cf", "e_w", "e_bb", "e_bf", "e_l_balance", "e_l_paper", "e_diss", "residual",
               "e_damp_n", "e_damp_t", "e_slip", "de_el_t", "n_formed", "n_ruptured", "mean_bridges", "d2min_mean",
               "e_bb_count"]
KEEP_SUMMARY = ["status", "n_system", "dt", "state_hash"]
KEEP_DIGITS = 10


def _g(v, digits=KEEP_DIGITS):
    try:
        x = float(v)
    except ValueError:
        return str(v)
    if x == int(x) and abs(x) < 1e15 and "." not in str(v) and "e" not in str(v).lower():
        return str(v)
    return f"{x:.{digits}g}"


def keep_tables(src, dst, alpha_p_init=(0.08, 0.2, 0.4)):
    """Copy the raw tables of the sweep src into dst, small enough for the repository:
    sweep.csv without its per-run <col>_mean/_stderr columns (the tables recompute them from
    cycles.csv); per complete run cycles.csv (every row, the KEEP_CYCLES columns, numbers to
    KEEP_DIGITS significant digits), summary.json (KEEP_SUMMARY) and, for the wet runs at
    alpha_p_init (the P_init of the scorecard's Figs. 6 and 3), alpha_bins_measure.csv: the
    measured cycles of alpha_bins.csv summed per branch and bin (e_bb, n_ruptured, n_formed,
    e_w, e_l_direct, d2min_n, n_samples, steps; d2min_mean weighted by d2min_n, p_cf by
    n_samples). Returns (runs kept, bytes written). Never overwrites a file it did not write:
    dst must be new or hold only what an earlier keep_tables wrote (a KEPT marker)."""
    import csv as _csv
    import pandas as pd
    marker = os.path.join(dst, "KEPT")
    if os.path.exists(dst) and os.listdir(dst) and not os.path.isfile(marker):
        raise SystemExit(f"model_study.py --keep: {dst} exists and was not written by --keep")
    os.makedirs(dst, exist_ok=True)
    with open(marker, "w") as f:
        f.write(f"written by python/model_study.py --keep from {os.path.basename(os.path.normpath(src))}\n")
    with open(os.path.join(src, "sweep.csv"), newline="") as f:
        rows = list(_csv.reader(f))
    head = rows[0]
    keep = [i for i, c in enumerate(head) if not (c.endswith("_mean") or c.endswith("_stderr"))]
    with open(os.path.join(dst, "sweep.csv"), "w", newline="") as f:
        w = _csv.writer(f, lineterminator="\n")
        for r in rows:
            w.writerow([r[i] for i in keep])
    idir, ist = head.index("dir"), head.index("status")
    iwet = head.index(WET) if WET in head else None
    ip = head.index(PINIT) if PINIT in head else None
    n = 0
    for r in rows[1:]:
        if r[ist] != "complete":
            continue
        s_run, d_run = os.path.join(src, r[idir]), os.path.join(dst, r[idir])
        os.makedirs(d_run, exist_ok=True)
        c = pd.read_csv(os.path.join(s_run, "cycles.csv"), dtype=str, comment="#")
        cols = [x for x in KEEP_CYCLES if x in c.columns]
        with open(os.path.join(d_run, "cycles.csv"), "w") as f:
            f.write(",".join(cols) + "\n")
            for _, row in c[cols].iterrows():
                f.write(",".join(_g(row[x]) for x in cols) + "\n")
        with open(os.path.join(s_run, "summary.json")) as f:
            sm = json.load(f)
        with open(os.path.join(d_run, "summary.json"), "w") as f:
            json.dump({k: sm[k] for k in KEEP_SUMMARY if k in sm}, f)
            f.write("\n")
        wet = iwet is not None and r[iwet].strip().lower() in ("true", "1", "yes")
        ab = os.path.join(s_run, "alpha_bins.csv")
        if wet and ip is not None and any(abs(float(r[ip]) - p) < 1e-9 for p in alpha_p_init) and os.path.isfile(ab):
            b = pd.read_csv(ab, comment="#")
            m = b[b["phase"] == "measure"].copy()
            m["d2w"] = m["d2min_mean"] * m["d2min_n"]
            m["pw"] = m["p_cf"] * m["n_samples"]
            summed = ["e_bb", "n_ruptured", "n_formed", "e_w", "e_l_direct", "d2min_n", "n_samples", "steps", "d2w", "pw"]
            g = m.groupby(["branch", "bin"], sort=True).agg({**{k: "sum" for k in summed if k in m},
                                                             "alpha_lo": "first", "alpha_hi": "first"}).reset_index()
            g["d2min_mean"] = g["d2w"] / g["d2min_n"]
            g["p_cf"] = g["pw"] / g["n_samples"]
            g.insert(0, "phase", "measure")
            out = ["phase", "branch", "bin", "alpha_lo", "alpha_hi", "e_bb", "n_ruptured", "n_formed", "e_w", "e_l_direct",
                   "d2min_mean", "d2min_n", "p_cf", "n_samples", "steps"]
            with open(os.path.join(d_run, "alpha_bins_measure.csv"), "w") as f:
                f.write(",".join(out) + "\n")
                for _, row in g[out].iterrows():
                    f.write(",".join(_g(repr(row[x]) if isinstance(row[x], float) else row[x]) for x in out) + "\n")
        n += 1
    size = sum(os.path.getsize(os.path.join(dp, fn)) for dp, _, fns in os.walk(dst) for fn in fns)
    return n, size


def _csv_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "nan" if not np.isfinite(v) else repr(float(v))
    s = str(v)
    return '"' + s.replace('"', '""') + '"' if ("," in s or '"' in s) else s


def write_csv(path, rows, cols):
    with open(path, "w") as f:
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(_csv_value(r.get(c, float("nan"))) for c in cols) + "\n")


def write_md(path, title, header, lines, notes=()):
    with open(path, "w") as f:
        f.write(f"# {title}\n\n")
        for n in notes:
            f.write(n + "\n\n")
        f.write("| " + " | ".join(header) + " |\n")
        f.write("|" + "|".join("---" for _ in header) + "|\n")
        for line in lines:
            f.write("| " + " | ".join(line) + " |\n")


def _clean(o):
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items() if not str(k).startswith("_")}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if np.isfinite(o) else None
    if isinstance(o, (np.integer, np.bool_)):
        return o.item()
    return o


def main(argv=None):
    ap = argparse.ArgumentParser(prog="model_study.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweeps", nargs="+", help="sweep directories (sweep.csv)")
    ap.add_argument("--out", help="output folder")
    ap.add_argument("--keep", metavar="DIR", help="copy the one sweep's raw tables into DIR (keep_tables) and stop")
    ap.add_argument("--totals", action="store_true", help="energies per cycle for the whole pack, not per particle")
    ap.add_argument("--pool-sweeps", action="store_true", help="pool equal readings of different sweeps as seeds")
    ap.add_argument("--method", default=S.DEFAULT_METHOD, choices=S.METHODS,
                    help=f"within-run error of the cycle series (default {S.DEFAULT_METHOD})")
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)
    log = (lambda s: None) if a.quiet else (lambda s: print(s, flush=True))
    for d in a.sweeps:
        if not os.path.isfile(os.path.join(d, "sweep.csv")):
            ap.error(f"'{d}' is not a sweep directory (no sweep.csv)")
    if a.keep:
        if len(a.sweeps) != 1:
            ap.error("--keep copies one sweep")
        n, size = keep_tables(a.sweeps[0], a.keep)
        log(f"kept {n} runs' tables in {a.keep} ({size / 1024:.0f} KiB)")
        return 0
    if not a.out:
        ap.error("--out DIR is required (or --keep DIR)")
    try:
        t, keys = load(a.sweeps, a.pool_sweeps, log)
        if t is None:
            print("model_study.py: no complete runs", file=sys.stderr)
            return 1
        pt = POOL.pool(None, t, totals=a.totals, method=a.method, log=log, keys=keys, roots=list(t["_root"]))
    except DataError as e:
        print(f"model_study.py: {e}", file=sys.stderr)
        return 1
    rows = study_rows(pt, keys, seed_covariances(run_means(t, keys, per_particle=not a.totals)))
    other = [c for c in keys if c not in ("reading", WET, PINIT)]
    os.makedirs(a.out, exist_ok=True)
    unit = "per cycle for the pack" if a.totals else "per cycle per system particle"
    # (a) the table
    tcols = ["reading", "wet", "p_init"] + other + ["n_seeds", "seeds"]
    for _, stem, _ in QUANTITIES:
        tcols += [f"{stem}_mean", f"{stem}_err", f"{stem}_se_seeds", f"{stem}_se_within", f"{stem}_tau_int"]
    tcols += [stem for _, stem in COVARIED]
    write_csv(os.path.join(a.out, "study_table.csv"), rows, tcols)
    shown = [(q, stem, h) for q, stem, h in QUANTITIES
             if stem not in ("frac_bb_paper", "e_bf", "e_l_paper") or any(np.isfinite(r[f"{stem}_mean"]) for r in rows)]
    header = ["reading", "wet/dry", "P_init"] + other + ["n_seeds"] + [h for _, _, h in shown]
    lines = [[r["reading"], r["wet"], f"{r['p_init']:g}"] + [str(r.get(c, "")) for c in other] + [str(r["n_seeds"])] +
             [fmt_pm(r[f"{stem}_mean"], r[f"{stem}_err"]) for _, stem, _ in shown] for r in rows]
    notes = [f"Energies {unit}; D²min: mean per particle per D²min interval, averaged over the cycle; E_l = e_l_balance. "
             "Each value is the mean over the seeds ± its error: the standard deviation of the seeds' run means over "
             "sqrt(n_seeds) when n_seeds ≥ 2, else the run's standard error over its measured cycles corrected for "
             f"autocorrelation ({a.method}; docs/statistics.md). Channels the runs do not write are left out "
             "(e_bf, e_l_paper) or shown as –."]
    write_md(os.path.join(a.out, "study_table.md"), "Model study: points", header, lines, notes)
    # (b) the fits
    fits, fother = fit_groups(rows, keys)
    fcols = ["reading", "wet"] + fother + ["n_points"]
    for _, stem, _ in FITTED:
        fcols += [f"{stem}_slope", f"{stem}_slope_err", f"{stem}_intercept", f"{stem}_intercept_err",
                  f"{stem}_chi2_dof", f"{stem}_n", f"{stem}_weighted"]
    fcols += ["crossover_p_cf", "crossover_p_cf_err", "crossover_p_cf_err_indep", "crossover_paper_p_cf",
              "crossover_paper_p_cf_err", "crossover_paper_p_cf_err_indep"]
    write_csv(os.path.join(a.out, "study_fits.csv"), fits, fcols)
    header = ["reading", "wet/dry"] + fother + ["quantity", "slope", "intercept", "χ²/dof", "n", "fit"]
    lines = []
    for rec in fits:
        base = [rec["reading"], rec["wet"]] + [str(rec.get(c, "")) for c in fother]
        for _, stem, h in FITTED:
            c2 = rec[f"{stem}_chi2_dof"]
            lines.append(base + [h + " vs P_cf", fmt_pm(rec[f"{stem}_slope"], rec[f"{stem}_slope_err"]),
                                 fmt_pm(rec[f"{stem}_intercept"], rec[f"{stem}_intercept_err"]),
                                 f"{c2:.3g}" if np.isfinite(c2) else "–", str(rec[f"{stem}_n"]),
                                 "weighted" if rec[f"{stem}_weighted"] else ("OLS" if rec[f"{stem}_n"] else "–")])
        ind = (lambda e: f"independent: ± {e:.2g}" if np.isfinite(e) else "")  # noqa: E731
        lines.append(base + ["P_cf where E_bb = E_l", fmt_pm(rec["crossover_p_cf"], rec["crossover_p_cf_err"]),
                             ind(rec["crossover_p_cf_err_indep"]), "", "", "propagated, with the seed covariance"])
        if np.isfinite(rec["crossover_paper_p_cf"]):
            lines.append(base + ["P_cf where E_bb = E_l_paper", fmt_pm(rec["crossover_paper_p_cf"], rec["crossover_paper_p_cf_err"]),
                                 ind(rec["crossover_paper_p_cf_err_indep"]), "", "", "propagated, with the seed covariance"])
    notes = [f"Straight lines y = intercept + slope·P_cf through the points of study_table.md (energies {unit}), "
             "weighted by 1/σ² (σ the point's error); standard errors from the covariance, scaled by sqrt(χ²/dof) "
             "when it exceeds 1; OLS (errors from the residuals) where a point has no error. The crossover's error "
             "is propagated from both fits' covariances and the covariance between the fits that the points' "
             "E_bb and E_l share across the seeds (each point's cov_e_bb_e_l of study_table.csv; in the "
             "intercept column the error with the fits taken as independent). docs/statistics.md."]
    write_md(os.path.join(a.out, "study_fits.md"), "Model study: fits vs P_cf", header, lines, notes)
    with open(os.path.join(a.out, "study.json"), "w") as f:
        json.dump(_clean({"units": unit, "method": a.method, "sweeps": a.sweeps, "points": rows,
                          "fits": [dict(r, fits=r["_fits"]) for r in fits]}), f, indent=1, sort_keys=True)
        f.write("\n")
    log(f"wrote {len(rows)} points and {len(fits)} fit groups to {a.out} "
        "(study_table.csv/.md, study_fits.csv/.md, study.json)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
