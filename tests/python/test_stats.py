#!/usr/bin/env python3
"""wetdem_plot.stats, the seed pooling, Fig. 6's binning and model_study.py, against
answers known in advance (docs/statistics.md).

- AR(1) series x_t = φ x_{t-1} + ε_t: the estimated τ_int must recover (1+φ)/(2(1−φ)),
  and the corrected error the real scatter of the means of many independent series;
- blocking of white noise gives the naive error; short series give flags, not errors;
- the weighted fit on a hand-computed example (slope, intercept, covariance, χ²), the
  χ² scaling and the unweighted fallback; the crossover error against a Monte Carlo;
- a synthetic sweep with several seeds per point: pooled means, across-seed errors and
  within-run errors; plot_paper.py fits one point per P_init; Fig. 6's E_bb is per unit
  time; model_study.py's tables hold the numbers put in.
Run: WETDEM_PYTHON_DIR=python /usr/bin/python3 tests/python/test_stats.py
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PYDIR = os.environ.get("WETDEM_PYTHON_DIR", os.path.join(HERE, "..", "..", "python"))
sys.path.insert(0, PYDIR)
PY = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable

from wetdem_plot import stats as S  # noqa: E402


def ar1(phi, n, m, rng):
    """m independent stationary AR(1) series of length n (unit innovations), shape (m, n)."""
    x = np.empty((m, n))
    x[:, 0] = rng.normal(size=m) / math.sqrt(1 - phi * phi)
    e = rng.normal(size=(m, n))
    for t in range(1, n):
        x[:, t] = phi * x[:, t - 1] + e[:, t]
    return x


def test_ar1_tau():
    rng = np.random.default_rng(12345)
    for phi in (0.0, 0.5, 0.8):
        truth = (1 + phi) / (1 - phi) / 2
        xs = ar1(phi, 4000, 40, rng)
        for method, tol in (("sokal", 0.08), ("ips", 0.10), ("block", 0.12)):
            taus = np.array([S.series_stats(x, method)["tau_int"] for x in xs])
            assert abs(taus.mean() - truth) < tol * truth + 0.02, (phi, method, taus.mean(), truth)
        # the corrected error is the real scatter of the means (the naive one is not, for φ > 0)
        r = [S.series_stats(x) for x in xs]
        se = np.sqrt(np.mean([v["se"] ** 2 for v in r]))
        naive = np.sqrt(np.mean([v["se_naive"] ** 2 for v in r]))
        real = xs.mean(axis=1).std(ddof=1)
        # 40 samples: the scatter of `real` itself is ≈ 11 %
        assert abs(se / real - 1) < 0.3, (phi, se, real)
        if phi >= 0.5:
            assert naive < 0.7 * real, (phi, naive, real)
        assert all(v["flag"] == "ok" for v in r), [v["flag"] for v in r]
    print("  AR(1): τ_int and the corrected error: ok")


def test_block_white_noise():
    rng = np.random.default_rng(7)
    ratios = []
    for _ in range(30):
        x = rng.normal(size=1 << 13)
        r = S.series_stats(x, "block")
        ratios.append(r["se"] / r["se_naive"])
        lev = S.block_levels(x)
        assert lev[0][0] == 1 and lev[0][1] == len(x) and abs(lev[0][2] - r["se_naive"]) < 1e-15
        assert [l[0] for l in lev[:4]] == [1, 2, 4, 8]
    ratios = np.array(ratios)
    assert abs(ratios.mean() - 1) < 0.05, ratios.mean()
    assert ratios.min() >= 1.0 - 1e-12  # never below the naive error
    # an odd length: the last value is dropped when blocking, not an error
    assert len(S.block_levels(np.arange(7.0))) == 2
    print("  blocking of white noise gives the naive error: ok")


def test_short_series():
    for x, flag in (([], "empty"), ([1.0], "short"), ([1.0, 2.0], "short"), ([1.0, 2.0, 4.0], "short"),
                    ([3.0] * 5, "constant"), ([np.nan, 1.0, np.nan], "short")):
        for m in S.METHODS:
            r = S.series_stats(x, m)
            assert r["flag"] == flag, (x, m, r)
            n = len([v for v in x if np.isfinite(v)])
            if n >= 2 and flag == "short":
                assert r["se"] == r["se_naive"] and math.isnan(r["tau_int"]), r
            if n < 2:
                assert math.isnan(r["se"]), r
    r = S.series_stats([1.0, 2.0, 4.0])
    assert abs(r["se_naive"] - np.std([1, 2, 4], ddof=1) / math.sqrt(3)) < 1e-15
    try:
        S.series_stats([1, 2, 3, 4], "nonsense")
        raise AssertionError("an unknown method must raise")
    except ValueError:
        pass
    print("  short series: nan/naive with a flag: ok")


def test_weighted_fit():
    # by hand: x = 0,1,2; y = 1,3,4; σ = 1,1,2 → w = 1,1,1/4
    # S = 9/4, Sx = 3/2, Sxx = 2, Sy = 5, Sxy = 5, D = S·Sxx − Sx² = 9/4
    f = S.weighted_linear_fit([0, 1, 2], [1, 3, 4], [1, 1, 2])
    assert f["weighted"]
    assert abs(f["slope"] - 5 / 3) < 1e-12 and abs(f["intercept"] - 10 / 9) < 1e-12, f
    assert abs(f["slope_stderr_unscaled"] - 1.0) < 1e-12  # sqrt(S/D)
    assert abs(f["intercept_stderr_unscaled"] - math.sqrt(8 / 9)) < 1e-12  # sqrt(Sxx/D)
    assert abs(f["cov_slope_intercept"] - (-2 / 3)) < 1e-12  # −Sx/D
    assert abs(f["chi2"] - 1 / 9) < 1e-12 and f["dof"] == 1
    assert f["scale"] == 1.0 and f["slope_stderr"] == f["slope_stderr_unscaled"]  # χ²/dof < 1: not scaled down
    # numpy agrees on the unscaled covariance
    p, cov = np.polyfit([0, 1, 2], [1, 3, 4], 1, w=[1, 1, 0.5], cov="unscaled")
    assert np.allclose(p, [f["slope"], f["intercept"]]) and abs(cov[0, 0] - 1.0) < 1e-12 and abs(cov[0, 1] + 2 / 3) < 1e-12
    # scatter larger than the errors: scaled up by sqrt(χ²/dof)
    x = np.arange(6.0)
    y = 2 + 0.5 * x + np.array([0.3, -0.3, 0.3, -0.3, 0.3, -0.3])
    g = S.weighted_linear_fit(x, y, np.full(6, 0.1))
    assert g["chi2_dof"] > 1 and abs(g["scale"] - math.sqrt(g["chi2_dof"])) < 1e-12
    assert abs(g["slope_stderr"] - g["scale"] * g["slope_stderr_unscaled"]) < 1e-15
    # equal errors and scaling: the same standard errors as OLS
    o = S.ols_fit(x, y)
    assert abs(g["slope"] - o["slope"]) < 1e-12 and abs(g["slope_stderr"] - o["slope_stderr"]) < 1e-12
    # known line, noisy points with known σ: recovered within the quoted errors, and the
    # quoted errors are the real scatter of the fitted parameters over many samples
    rng = np.random.default_rng(3)
    xs = np.linspace(0.05, 0.4, 7)
    sig = 0.001 + 0.004 * xs
    a_s, b_s = [], []
    for _ in range(2000):
        y = 0.01 + 0.02 * xs + rng.normal(size=7) * sig
        h = S.weighted_linear_fit(xs, y, sig, scale_by_chi2=False)
        a_s.append(h["slope"])
        b_s.append(h["intercept"])
    assert abs(np.mean(a_s) - 0.02) < 3 * h["slope_stderr"] / math.sqrt(2000)
    assert abs(np.std(a_s) / h["slope_stderr"] - 1) < 0.06 and abs(np.std(b_s) / h["intercept_stderr"] - 1) < 0.06
    # fallback: an error missing → unweighted OLS
    k = S.weighted_linear_fit([0, 1, 2, 3], [1, 2, 3.5, 4], [0.1, np.nan, 0.1, 0.1])
    o = S.ols_fit([0, 1, 2, 3], [1, 2, 3.5, 4])
    assert not k["weighted"] and k["slope"] == o["slope"] and k["slope_stderr"] == o["slope_stderr"] > 0
    assert S.weighted_linear_fit([1, 1], [2, 3], [1, 1]) is None and S.weighted_linear_fit([1], [2], [1]) is None
    # fits.linear_fit (unweighted, the old function) still there
    from wetdem_plot import fits as F
    assert abs(F.linear_fit([0, 1, 2], [1, 3, 5])["slope"] - 2) < 1e-12
    print("  weighted fit: by hand, χ² scaling, Monte Carlo, fallback: ok")


def test_crossover_mc():
    f1 = S.weighted_linear_fit([0.1, 0.2, 0.3, 0.4], [0.012, 0.0145, 0.0175, 0.0195], [4e-4, 4e-4, 5e-4, 6e-4])
    f2 = S.weighted_linear_fit([0.1, 0.2, 0.3, 0.4], [0.021, 0.0185, 0.017, 0.0145], [3e-4, 3e-4, 3e-4, 3e-4])
    xc, se = S.crossover(f1, f2)
    assert abs((f1["intercept"] + f1["slope"] * xc) - (f2["intercept"] + f2["slope"] * xc)) < 1e-12
    rng = np.random.default_rng(11)
    draws = []
    for f in (f1, f2):
        c = f["cov_slope_intercept"]
        cov = [[f["slope_stderr"] ** 2, c], [c, f["intercept_stderr"] ** 2]]
        draws.append(rng.multivariate_normal([f["slope"], f["intercept"]], cov, size=200000))
    (a1, b1), (a2, b2) = draws[0].T, draws[1].T
    x = (b2 - b1) / (a1 - a2)
    assert abs(np.std(x) / se - 1) < 0.05, (np.std(x), se)
    assert abs(np.median(x) - xc) < 0.1 * se
    # without the slope/intercept covariance the error would be clearly wrong here
    g1, g2 = dict(f1, cov_slope_intercept=0.0), dict(f2, cov_slope_intercept=0.0)
    assert abs(S.crossover(g1, g2)[1] / se - 1) > 0.2
    assert S.crossover(f1, dict(f1)) == (None, None) and S.crossover(None, f2) == (None, None)
    print(f"  crossover {xc:.4f} ± {se:.4f} (Monte Carlo {np.std(x):.4f}): ok")


def test_pool_seeds():
    p = S.pool_seeds([1.0, 2.0, 4.0], [0.1, 0.2, 0.2])
    assert p["n_seeds"] == 3 and abs(p["mean"] - 7 / 3) < 1e-15
    assert abs(p["se_seeds"] - np.std([1, 2, 4], ddof=1) / math.sqrt(3)) < 1e-15 and p["se"] == p["se_seeds"]
    assert abs(p["se_within"] - math.sqrt(0.01 + 0.04 + 0.04) / 3) < 1e-15
    q = S.pool_seeds([5.0], [0.3])
    assert q["n_seeds"] == 1 and q["se"] == 0.3 and math.isnan(q["se_seeds"]) and q["source"] == "cycles"
    assert S.pool_seeds([], [])["n_seeds"] == 0 and S.pool_seeds([np.nan, 2.0], [1, 1])["n_seeds"] == 1
    print("  pool_seeds: ok")


# ---------------------------------------------------------------- a synthetic sweep

N = 400
P_INITS = [0.1, 0.2, 0.3]
SEEDS = [1, 2, 3]
NCYC = 6
# per particle per cycle: E_bb = 0.004 − 0.006 P_cf, E_l = 0.003 + 0.02 P_cf (variant "a");
# variant "b": E_bb doubled. Seed s shifts every value by (s − 2)·δ; cycle c adds ±ε.
DELTA = dict(e_bb=2e-5, e_l=5e-5, d2=2e-5, p_cf=1e-3)
EPS = dict(e_bb=1e-5, e_l=2e-5, d2=1e-5, p_cf=5e-4)
COLS = ["cycle", "phase", "start_step", "end_step", "p_cf", "e_w", "e_bb", "e_l_balance", "e_diss", "residual",
        "e_bf", "d2min_mean"]


def truth(variant, p_init, seed, c):
    """Per-particle values of cycle c (0-based measure cycle) of a run."""
    pcf = 0.9 * p_init + 0.01
    k = seed - 2
    sgn = 1 if c % 2 == 0 else -1
    f = 2.0 if variant == "b" else 1.0
    v = dict(p_cf=pcf + k * DELTA["p_cf"] + sgn * EPS["p_cf"] * (c % 3),
             e_bb=f * (0.004 - 0.006 * pcf) + k * DELTA["e_bb"] + sgn * EPS["e_bb"],
             e_l=0.003 + 0.02 * pcf + k * DELTA["e_l"] - sgn * EPS["e_l"] * (c % 2),
             d2=0.01 + 0.004 * pcf + k * DELTA["d2"] + sgn * EPS["d2"])
    v["e_bf"] = 0.1 * v["e_bb"]
    v["e_w"] = v["e_bb"] + v["e_l"]
    v["residual"] = 1e-3 * v["e_w"]
    return v


def make_sweep(root, missing_seed3_dir=False):
    os.makedirs(root, exist_ok=True)
    head = ["run", "dir", "variant", "protocol.p_init", "capillary.enabled", "scenario.seed", "protocol.period",
            "material.mu", "status", "n_system", "measure_cycles", "p_cf_mean", "p_cf_stderr", "e_bb_mean",
            "e_bb_stderr", "e_l_balance_mean", "e_l_balance_stderr", "e_diss_mean", "e_diss_stderr", "e_w_mean",
            "e_w_stderr", "residual_mean", "residual_stderr", "d2min_mean_mean", "d2min_mean_stderr", "state_hash"]
    rows = []
    k = 0
    for var in ("a", "b"):
        for p in P_INITS:
            for s in SEEDS:
                name = f"run_{k:04d}_{var}_p_init={p}_enabled=true_seed={s}"
                d = os.path.join(root, name)
                vals = [truth(var, p, s, c) for c in range(NCYC)]
                if not (missing_seed3_dir and s == 3 and var == "a"):
                    os.makedirs(d)
                    with open(os.path.join(d, "summary.json"), "w") as f:
                        json.dump({"status": "complete", "n_system": N}, f)
                    with open(os.path.join(d, "config.toml"), "w") as f:
                        f.write(f"[capillary]\nenabled = true\n\n[protocol]\np_init = {p}\n\n[time]\ndt = 0.02\n")
                    with open(os.path.join(d, "cycles.csv"), "w") as f:
                        f.write(",".join(COLS) + "\n")
                        # a servo cycle first: never counted
                        f.write(",".join(["1", "shear_servo", "0", "100"] + ["9.0"] * (len(COLS) - 4)) + "\n")
                        for c, v in enumerate(vals):
                            r = [str(c + 2), "measure", str(100 * (c + 1)), str(100 * (c + 2)), repr(v["p_cf"]),
                                 repr(v["e_w"] * N), repr(v["e_bb"] * N), repr(v["e_l"] * N),
                                 repr((v["e_bb"] + v["e_l"]) * N), repr(v["residual"] * N), repr(v["e_bf"] * N),
                                 repr(v["d2"])]
                            f.write(",".join(r) + "\n")
                r = {"run": k, "dir": name, "variant": var, "protocol.p_init": p, "capillary.enabled": "true",
                     "scenario.seed": s, "protocol.period": 1000.0, "material.mu": 0.25, "status": "complete",
                     "n_system": N, "measure_cycles": NCYC, "state_hash": "00"}
                for col, key, scale in (("p_cf", "p_cf", 1), ("e_bb", "e_bb", N), ("e_l_balance", "e_l", N),
                                        ("d2min_mean", "d2", 1)):
                    series = np.array([v[key] for v in vals]) * scale
                    r[col + "_mean"], r[col + "_stderr"] = series.mean(), series.std(ddof=1) / math.sqrt(NCYC)
                ed = np.array([v["e_bb"] + v["e_l"] for v in vals]) * N
                r["e_diss_mean"], r["e_diss_stderr"] = ed.mean(), ed.std(ddof=1) / math.sqrt(NCYC)
                ew = np.array([v["e_w"] for v in vals]) * N
                r["e_w_mean"], r["e_w_stderr"] = ew.mean(), ew.std(ddof=1) / math.sqrt(NCYC)
                rs = np.array([v["residual"] for v in vals]) * N
                r["residual_mean"], r["residual_stderr"] = rs.mean(), rs.std(ddof=1) / math.sqrt(NCYC)
                rows.append(r)
                k += 1
    with open(os.path.join(root, "sweep.csv"), "w") as f:
        f.write(",".join(head) + "\n")
        for r in rows:
            f.write(",".join(repr(r[c]) if isinstance(r[c], float) else str(r[c]) for c in head) + "\n")


def expected(var, p, key, seeds=SEEDS):
    """Pooled mean, across-seed error and within-run error of a quantity (per particle)."""
    means, ses = [], []
    for s in seeds:
        vals = [truth(var, p, s, c) for c in range(NCYC)]
        if key == "frac_bb":
            series = [v["e_bb"] / (v["e_bb"] + v["e_l"]) for v in vals]
        elif key == "e_diss":
            series = [v["e_bb"] + v["e_l"] for v in vals]
        else:
            series = [v[key] for v in vals]
        r = S.series_stats(series)
        means.append(r["mean"])
        ses.append(r["se"])
    means = np.array(means)
    se_seeds = means.std(ddof=1) / math.sqrt(len(means)) if len(means) > 1 else float("nan")
    return means.mean(), se_seeds, math.sqrt(np.sum(np.square(ses))) / len(ses)


def test_pooled_sweep(root):
    from wetdem_plot import pooled as POOL
    from wetdem_plot.data import Sweep
    sw = os.path.join(root, "pool")
    make_sweep(sw)
    sweep = Sweep(sw)
    t = sweep.complete()
    assert POOL.key_columns(t) == ["variant", "protocol.p_init", "capillary.enabled", "protocol.period", "material.mu"]
    pt = POOL.pool(sweep, t)
    assert len(pt) == 2 * len(P_INITS) and set(pt["n_seeds"]) == {3.0}, (len(pt), pt["n_seeds"])
    for k in range(len(pt)):
        var, p = str(pt["variant"][k]), float(pt["protocol.p_init"][k])
        assert pt["seeds"][k] == "1;2;3"
        for q, key in (("e_bb", "e_bb"), ("e_l_balance", "e_l"), ("d2min_mean", "d2"), ("p_cf", "p_cf"),
                       ("frac_bb", "frac_bb"), ("e_bf", "e_bf"), ("e_diss", "e_diss")):
            m, se_s, se_w = expected(var, p, key)
            assert abs(pt[q + "_mean"][k] - m) < 1e-12 * max(1, abs(m)), (q, var, p, pt[q + "_mean"][k], m)
            assert abs(pt[q + "_se_seeds"][k] - se_s) < 1e-9 * se_s, (q, pt[q + "_se_seeds"][k], se_s)
            assert abs(pt[q + "_se_within"][k] - se_w) <= 1e-9 * se_w, (q, pt[q + "_se_within"][k], se_w)
            assert pt[q + "_stderr"][k] == pt[q + "_se_seeds"][k]
        # the across-seed spread is known in closed form for E_bb: δ·std(−1, 0, 1)/sqrt(3)
        assert abs(pt["e_bb_se_seeds"][k] - DELTA["e_bb"] / math.sqrt(3)) < 1e-12
    # one seed per point: the error is the run's corrected cycle error
    one = POOL.pool(sweep, t.where(t["scenario.seed"] == 2))
    m, _, se_w = expected("a", 0.1, "e_bb", seeds=[2])
    k0 = [k for k in range(len(one)) if one["variant"][k] == "a" and one["protocol.p_init"][k] == 0.1][0]
    assert one["n_seeds"][k0] == 1 and abs(one["e_bb_stderr"][k0] - se_w) < 1e-15 and math.isnan(one["e_bb_se_seeds"][k0])
    # totals: energies × n_system, P_cf and D²min unchanged
    tot = POOL.pool(sweep, t, totals=True)
    assert abs(tot["e_bb_mean"][0] - N * pt["e_bb_mean"][0]) < 1e-12 and tot["p_cf_mean"][0] == pt["p_cf_mean"][0]
    # a run directory missing: its sweep.csv row is used (naive errors), flagged
    sw2 = os.path.join(root, "pool_missing")
    make_sweep(sw2, missing_seed3_dir=True)
    s2 = Sweep(sw2)
    p2 = POOL.pool(s2, s2.complete())
    assert "sweep.csv" in p2["e_bb_flag"][0] and abs(p2["e_bb_mean"][0] - pt["e_bb_mean"][0]) < 1e-12, p2["e_bb_flag"][0]
    # e_bf is not in sweep.csv: the seed without its directory has none, the point is the mean of the other two
    m12 = expected("a", 0.1, "e_bf", seeds=[1, 2])[0]
    assert abs(p2["e_bf_mean"][0] - m12) < 1e-15 and p2["n_seeds"][0] == 3, (p2["e_bf_mean"][0], m12)
    print("  seed pooling of a synthetic sweep: ok")
    return sw


def test_plot_paper_pooled(sw, root):
    out = os.path.join(root, "figs")
    r = subprocess.run([PY, os.path.join(PYDIR, "plot_paper.py"), sw, "--out", out, "--formats", "png"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    assert "pooled 9 runs into 3 points" in r.stdout, r.stdout
    # the two variants share their points: drawn apart
    for v in ("a", "b"):
        with open(os.path.join(out, f"variant={v}", "fits.json")) as f:
            fits = json.load(f)
        f5 = fits["fig5_ebb_el_vs_pcf"]
        assert f5["e_bb"]["n"] == len(P_INITS) and f5["e_bb"]["weighted"], f5["e_bb"]
        assert f5["crossover_p_cf_stderr"] is not None and f5["crossover_p_cf_stderr"] > 0, f5
        assert fits["points"]["n_seeds"] == [3], fits["points"]
        # the pooled points are linear in P_cf only up to the seed offsets: slope near the truth
        slope = (2.0 if v == "b" else 1.0) * -0.006
        assert abs(f5["e_bb"]["slope"] - slope) < 5 * f5["e_bb"]["slope_stderr"] + 1e-4, f5["e_bb"]
    print("  plot_paper.py: one pooled point per P_init and variant, weighted fits: ok")


def test_fig6_per_time(root):
    """E_bb proportional to the time spent in a bin: a flat rate; D²min per interval as given."""
    from wetdem_plot import figures as FIG
    from wetdem_plot.data import Run
    d = os.path.join(root, "fig6run")
    os.makedirs(d)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"status": "complete", "n_system": N}, f)
    with open(os.path.join(d, "config.toml"), "w") as f:
        f.write("[time]\ndt = 0.01\n")
    with open(os.path.join(d, "cycles.csv"), "w") as f:
        f.write("cycle,phase,start_step,end_step\n1,measure,0,1000\n2,measure,1000,2000\n")
    cols = ["cycle", "phase", "branch", "bin", "alpha_lo", "alpha_hi", "e_bb", "d2min_mean", "d2min_n", "steps"]
    with open(os.path.join(d, "alpha_bins.csv"), "w") as f:
        f.write(",".join(cols) + "\n")
        for c in (1, 2):
            for b in range(9):
                steps = 100 + 40 * abs(b - 4)  # the outer bins last 2.6× longer
                rate = 3e-3 * (1 + 0.1 * (c - 1.5))  # per τc for the pack
                f.write(f"{c},measure,all,{b},{-4 + b * 8 / 9},{-4 + (b + 1) * 8 / 9},{rate * steps * 0.01!r},"
                        f"{1e-3 * (5 - abs(b - 4))!r},3,{steps}\n")
    prof = FIG.alpha_profile([Run(d)])
    assert prof["per_time"] and prof["cycles"] == 2 and prof["runs"] == 1
    assert np.allclose(prof["e_bb"], 3e-3 / N, rtol=1e-12), prof["e_bb"]  # flat: the binning artefact is gone
    assert np.allclose(prof["d2"], [1e-3 * (5 - abs(b - 4)) for b in range(9)])
    tot = FIG.alpha_profile([Run(d)], totals=True)
    assert np.allclose(tot["e_bb"], 3e-3)
    print("  Fig. 6: E_bb per unit time, D²min per interval: ok")


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_model_study(sw, root):
    out = os.path.join(root, "study")
    r = subprocess.run([PY, os.path.join(PYDIR, "model_study.py"), sw, "--out", out], capture_output=True, text=True)
    assert r.returncode == 0 and "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    rows = read_csv(os.path.join(out, "study_table.csv"))
    assert len(rows) == 2 * len(P_INITS), rows
    for row in rows:
        var, p = row["reading"], float(row["p_init"])
        assert var in ("a", "b") and row["wet"] == "wet" and row["n_seeds"] == "3", row
        for stem, key in (("e_bb", "e_bb"), ("e_l", "e_l"), ("e_diss", "e_diss"), ("p_cf", "p_cf"),
                          ("d2min", "d2"), ("frac_bb", "frac_bb"), ("e_bf", "e_bf")):
            m, se_s, se_w = expected(var, p, key)
            assert abs(float(row[stem + "_mean"]) - m) < 1e-12 * max(1, abs(m)), (stem, row[stem + "_mean"], m)
            assert abs(float(row[stem + "_err"]) - se_s) < 1e-9 * se_s, (stem, row[stem + "_err"], se_s)
            assert abs(float(row[stem + "_se_within"]) - se_w) <= 1e-9 * se_w
        # channels the runs do not write: nan, not a crash
        assert row["e_l_paper_mean"] == "nan" and row["frac_bb_paper_mean"] == "nan"
        # residual/e_w is 1e-3 in every cycle
        assert abs(float(row["residual_over_e_w_mean"]) - 1e-3) < 1e-12
    md = open(os.path.join(out, "study_table.md")).read()
    assert "E_bb/(E_bb+E_l)" in md and "±" in md and "E_l_paper" not in md and "E_bf" in md
    fits = read_csv(os.path.join(out, "study_fits.csv"))
    assert len(fits) == 2 and {f["reading"] for f in fits} == {"a", "b"}
    for f in fits:
        # the pooled points: P_cf and E_bb both shift with the seed, so the truth is the fit of the means
        rows_v = sorted([r for r in rows if r["reading"] == f["reading"]], key=lambda r: float(r["p_init"]))
        x = np.array([float(r["p_cf_mean"]) for r in rows_v])
        for stem in ("e_bb", "e_l", "e_diss", "d2min"):
            y = np.array([float(r[stem + "_mean"]) for r in rows_v])
            e = np.array([float(r[stem + "_err"]) for r in rows_v])
            g = S.weighted_linear_fit(x, y, e)
            assert abs(float(f[stem + "_slope"]) - g["slope"]) < 1e-12 and abs(float(f[stem + "_slope_err"]) - g["slope_stderr"]) < 1e-12
            assert f[stem + "_weighted"] == "true" and f[stem + "_n"] == "3"
        fb = S.weighted_linear_fit(x, [float(r["e_bb_mean"]) for r in rows_v], [float(r["e_bb_err"]) for r in rows_v])
        fl = S.weighted_linear_fit(x, [float(r["e_l_mean"]) for r in rows_v], [float(r["e_l_err"]) for r in rows_v])
        xc, se = S.crossover(fb, fl)
        assert abs(float(f["crossover_p_cf"]) - xc) < 1e-12 and abs(float(f["crossover_p_cf_err_indep"]) - se) < 1e-12
        # with the seeds' covariance of E_bb and E_l: both shift by (s − 2)·δ, so the
        # covariance of the point means is δ_bb δ_l var(s − 2)/n_seeds = δ_bb δ_l/3 at every point
        cov = DELTA["e_bb"] * DELTA["e_l"] / 3.0
        for r in rows_v:
            assert abs(float(r["cov_e_bb_e_l"]) - cov) < 1e-9 * cov, (r["cov_e_bb_e_l"], cov)
        cross = S.fit_cross_covariance(x, [float(r["e_bb_mean"]) for r in rows_v], [float(r["e_bb_err"]) for r in rows_v], fb,
                                       [float(r["e_l_mean"]) for r in rows_v], [float(r["e_l_err"]) for r in rows_v], fl,
                                       [cov] * len(rows_v))
        _, sc = S.crossover_correlated(fb, fl, cross)
        assert abs(float(f["crossover_p_cf_err"]) - sc) < 1e-9 * sc and sc < se, (f["crossover_p_cf_err"], sc, se)
        # near the crossover of the truth: 0.004 f − 0.006 f P = 0.003 + 0.02 P
        fac = 2.0 if f["reading"] == "b" else 1.0
        assert abs(xc - (0.004 * fac - 0.003) / (0.02 + 0.006 * fac)) < 0.01, xc
    assert "P_cf where E_bb = E_l" in open(os.path.join(out, "study_fits.md")).read()
    with open(os.path.join(out, "study.json")) as fh:
        js = json.load(fh)
    assert len(js["points"]) == 6 and js["fits"][0]["fits"]["e_bb"]["weighted"] is True
    # two sweeps with the same readings: prefixed by the sweep, or pooled as seeds
    sw_b = os.path.join(root, "pool_copy")
    shutil.copytree(sw, sw_b)
    r = subprocess.run([PY, os.path.join(PYDIR, "model_study.py"), sw, sw_b, "--out", out + "2", "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    readings = {row["reading"] for row in read_csv(os.path.join(out + "2", "study_table.csv"))}
    assert readings == {"pool/a", "pool/b", "pool_copy/a", "pool_copy/b"}, readings
    r = subprocess.run([PY, os.path.join(PYDIR, "model_study.py"), sw, sw_b, "--out", out + "3", "-q", "--pool-sweeps"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    rows3 = read_csv(os.path.join(out + "3", "study_table.csv"))
    assert len(rows3) == 6 and {row["n_seeds"] for row in rows3} == {"6"}, rows3
    # variant names that look like numbers stay names ("1", not "1.0")
    num = os.path.join(root, "numvariant")
    shutil.copytree(sw, num)
    text = open(os.path.join(num, "sweep.csv")).read().replace(",a,", ",1,").replace(",b,", ",2,")
    open(os.path.join(num, "sweep.csv"), "w").write(text)
    r = subprocess.run([PY, os.path.join(PYDIR, "model_study.py"), num, "--out", out + "6", "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert {row["reading"] for row in read_csv(os.path.join(out + "6", "study_table.csv"))} == {"1", "2"}
    r = subprocess.run([PY, os.path.join(PYDIR, "plot_paper.py"), num, "--formats", "png", "-q", "--only", "fig4_ediss_vs_pcf"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and os.path.isfile(os.path.join(num, "figures", "variant=2", "fig4_ediss_vs_pcf.png")), r.stderr
    # a sweep without variants, and bad usage
    nov = os.path.join(root, "novariant")
    shutil.copytree(sw, nov)
    lines = open(os.path.join(nov, "sweep.csv")).read().splitlines()
    head = lines[0].split(",")
    iv = head.index("variant")
    keep = [l for l in lines[1:] if l.split(",")[iv] == "a"]
    with open(os.path.join(nov, "sweep.csv"), "w") as fh:
        for l in [lines[0]] + keep:
            parts = l.split(",")
            fh.write(",".join(parts[:iv] + parts[iv + 1:]) + "\n")
    r = subprocess.run([PY, os.path.join(PYDIR, "model_study.py"), nov, "--out", out + "4", "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert {row["reading"] for row in read_csv(os.path.join(out + "4", "study_table.csv"))} == {"novariant"}
    r = subprocess.run([PY, os.path.join(PYDIR, "model_study.py"), root, "--out", out + "5"], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    print("  model_study.py: tables and fits hold the numbers put in: ok")


def test_scorecard(sw, root):
    """scorecard.py: the verdicts follow from the numbers put in. Variant a: E_bb = 0.004 −
    0.006 P_cf, E_l = 0.003 + 0.02 P_cf (the lines cross at P_cf = 0.038, below the points
    0.1 … 0.28; E_bb/E_diss = 0.40 at the lowest point: 'partly'); variant b has E_bb doubled
    (crossing at 0.156, inside; 0.58 at the lowest point, within 0.1 of 2/3: 'yes')."""
    out = os.path.join(root, "score")
    r = subprocess.run([PY, os.path.join(PYDIR, "scorecard.py"), sw, "--out", out], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
    got = {(row["claim"], row["reading"]): row for row in read_csv(os.path.join(out, "scorecard.csv"))}
    assert got[("5a", "a")]["verdict"] == "yes" and got[("5a", "b")]["verdict"] == "yes", got[("5a", "a")]
    assert got[("5b", "a")]["verdict"] == "yes" and got[("5b", "b")]["verdict"] == "yes"
    assert got[("5c", "a")]["verdict"] == "no", got[("5c", "a")]
    assert got[("5c", "b")]["verdict"] == "yes", got[("5c", "b")]
    assert got[("H", "a")]["verdict"] == "partly", got[("H", "a")]
    assert got[("H", "b")]["verdict"] == "yes", got[("H", "b")]
    fa = expected("a", 0.1, "frac_bb")[0]
    assert f"{fa:.3g}" in got[("H", "a")]["value"], (fa, got[("H", "a")])
    # no dry reading, no alpha_bins.csv: those claims are not scored, not guessed
    assert got[("4b", "a")]["verdict"] == "–" and got[("6a", "a")]["verdict"] == "–"
    assert os.path.isfile(os.path.join(out, "scorecard.md")) and os.path.isfile(os.path.join(out, "ledger.md"))
    led = read_csv(os.path.join(out, "ledger.csv"))
    ra = [x for x in led if x["reading"] == "a" and float(x["p_init"]) == 0.1][0]
    assert abs(float(ra["e_bf_over_e_bb"]) - 0.1) < 1e-9, ra  # e_bf = 0.1 e_bb in the truth
    print("  scorecard.py: verdicts follow the numbers put in: ok")


def main():
    test_ar1_tau()
    test_block_white_noise()
    test_short_series()
    test_weighted_fit()
    test_crossover_mc()
    test_pool_seeds()
    root = tempfile.mkdtemp(prefix="wetdem_test_stats_")
    try:
        sw = test_pooled_sweep(root)
        test_plot_paper_pooled(sw, root)
        test_fig6_per_time(root)
        test_model_study(sw, root)
        test_scorecard(sw, root)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print("test_stats: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
