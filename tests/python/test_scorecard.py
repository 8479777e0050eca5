#!/usr/bin/env python3
"""The scorecard's own computations (python/scorecard.py, wetdem_plot.stats), against answers
known in advance, and the scorecard on the model study's kept tables (docs/data/model_study).

- the crossover of two fits whose points are correlated (E_bb and E_l of the same runs):
  a two-point case by hand (var x = σ²(1 − ρ)/4 for lines through (0, 1), (1, 0) and
  (0, 0), (1, 1)), a Monte Carlo of correlated points through six x, and the ratio of two
  fits at an x with its own error by hand;
- the drift over the measured cycles (second half − first half, slope per cycle) and the
  distance from the paper's value in units of the seed spread on small synthetic tables;
- scorecard.py on docs/data/model_study gives a row for every claim × reading, the paper's
  route (claims C, C') among them, with the distances and drifts filled in, and
  model_study.py gives the same table from it.
Run: WETDEM_PYTHON_DIR=python /usr/bin/python3 tests/python/test_scorecard.py
"""
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PYDIR = os.environ.get("WETDEM_PYTHON_DIR", os.path.join(HERE, "..", "..", "python"))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
sys.path.insert(0, PYDIR)
PY = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable

import scorecard as SC  # noqa: E402
from wetdem_plot import stats as S  # noqa: E402


def test_crossover_by_hand():
    """Lines through (0, 1), (1, 0) and (0, 0), (1, 1), every y with σ = 0.1, y1[k] and y2[k]
    correlated with ρ: they cross at x = 1/2, where each line's variance is σ²/2 and their
    covariance ρσ²/2, so var x = (σ²/2 + σ²/2 − ρσ²)/(a1 − a2)² = σ²(1 − ρ)/4."""
    x, s = [0.0, 1.0], [0.1, 0.1]
    f1 = S.weighted_linear_fit(x, [1.0, 0.0], s)
    f2 = S.weighted_linear_fit(x, [0.0, 1.0], s)
    assert S.crossover(f1, f2) == (0.5, 0.05)
    for rho in (-1.0, -0.5, 0.0, 0.5):
        cross = S.fit_cross_covariance(x, [1.0, 0.0], s, f1, [0.0, 1.0], s, f2, [rho * 0.01] * 2)
        xc, se = S.crossover_correlated(f1, f2, cross)
        want = 0.1 * math.sqrt((1 - rho) / 4)
        assert xc == 0.5 and abs(se - want) < 1e-12, (rho, se, want)
    # anticorrelated points (ρ = −1) make the error √2 times the independent one
    c = S.fit_cross_covariance(x, [1.0, 0.0], s, f1, [0.0, 1.0], s, f2, [-0.01, -0.01])
    assert abs(S.crossover_correlated(f1, f2, c)[1] / S.crossover(f1, f2)[1] - math.sqrt(2)) < 1e-12
    # no covariance given (or nan): the independent error
    assert S.crossover_correlated(f1, f2, None) == S.crossover(f1, f2)
    assert S.crossover_correlated(f1, f2, np.full((2, 2), np.nan)) == S.crossover(f1, f2)
    # ratio of the lines at x = 1/2 (both 1/2, R = 1): var R = (v1 − 2R c + R² v2)/L2² = 4(σ²/2)(2 − 2ρ)
    # plus (dR/dx)² σ_x², dR/dx = (a1 − R a2)/L2 = −4
    for rho in (-0.5, 0.0):
        cross = S.fit_cross_covariance(x, [1.0, 0.0], s, f1, [0.0, 1.0], s, f2, [rho * 0.01] * 2)
        r, se = S.ratio_at(f1, f2, 0.5, 0.01, cross)
        want = math.sqrt(4 * 0.005 * (2 - 2 * rho) + 16 * 1e-4)
        assert abs(r - 1.0) < 1e-12 and abs(se - want) < 1e-12, (rho, r, se, want)
    print("  crossover and ratio with correlated points, by hand: ok")


def test_crossover_monte_carlo():
    """Six points, E_bb falling and E_l rising, their y anticorrelated (ρ = −0.8) point by
    point: the spread of the crossover over many draws matches the propagated error (and
    not the one with the fits taken as independent)."""
    rng = np.random.default_rng(7)
    x = np.array([0.04, 0.06, 0.08, 0.18, 0.29, 0.4])
    t1, t2 = 0.004 - 0.006 * x, 0.001 + 0.02 * x
    s1, s2 = np.full(6, 1.5e-4), np.full(6, 2.5e-4)
    rho = -0.8
    n = 20000
    z1 = rng.normal(size=(n, 6))
    z2 = rho * z1 + math.sqrt(1 - rho * rho) * rng.normal(size=(n, 6))
    y1, y2 = t1 + s1 * z1, t2 + s2 * z2
    w1, w2 = 1 / s1 ** 2, 1 / s2 ** 2

    def fit(y, w):  # closed-form weighted line for every draw
        S0, Sx, Sxx = w.sum(), (w * x).sum(), (w * x * x).sum()
        Sy, Sxy = (y * w).sum(axis=1), (y * w * x).sum(axis=1)
        D = S0 * Sxx - Sx * Sx
        return (S0 * Sxy - Sx * Sy) / D, (Sxx * Sy - Sx * Sxy) / D

    a1, b1 = fit(y1, w1)
    a2, b2 = fit(y2, w2)
    mc = np.std((b2 - b1) / (a1 - a2))
    f1 = S.weighted_linear_fit(x, t1, s1, scale_by_chi2=False)
    f2 = S.weighted_linear_fit(x, t2, s2, scale_by_chi2=False)
    cross = S.fit_cross_covariance(x, t1, s1, f1, t2, s2, f2, rho * s1 * s2)
    _, se = S.crossover_correlated(f1, f2, cross)
    _, si = S.crossover(f1, f2)
    assert abs(se / mc - 1) < 0.05, (se, mc)
    assert abs(si / mc - 1) > 0.15, (si, mc)
    print(f"  crossover error with ρ = −0.8: {se:.4g} (Monte Carlo {mc:.4g}, independent {si:.4g}): ok")


def run(reading, p, seed, series, wet="wet"):
    return {"reading": reading, "wet": wet, "p_init": p, "seed": str(seed), "series": series,
            **{q: float(np.mean(v)) for q, v in series.items()}}


def test_drift_and_distance():
    # the halves and the slope of one run's cycles
    assert SC.half_drift([1.0, 2.0, 3.0, 4.0]) == (2.0, 1.0)
    d, sl = SC.half_drift([1.0, 2.0, 10.0])  # the middle cycle in neither half
    assert d == 9.0 and abs(sl - 4.5) < 1e-12
    assert all(math.isnan(v) for v in SC.half_drift([1.0]))
    # three seeds of one point: P_cf drifts by +0.01, +0.02, +0.03 (halves), ruptures by 0
    runs = [run("a", 0.06, s, {"p_cf": np.array([0.05, 0.05, 0.05 + 0.01 * s, 0.05 + 0.01 * s]),
                               "n_ruptured": np.full(4, 0.2), "frac_bb_paper": np.array([0.5, 0.5, 0.6, 0.6])})
            for s in (1, 2, 3)]
    (d,) = SC.drift_table(runs)
    assert d["n_seeds"] == 3 and abs(d["p_cf_half_diff"] - 0.02) < 1e-12
    assert abs(d["p_cf_half_diff_err"] - 0.01 / math.sqrt(3)) < 1e-12, d["p_cf_half_diff_err"]
    assert abs(d["p_cf_mean"] - 0.06) < 1e-12 and abs(d["p_cf_half_diff_rel"] - 0.02 / 0.06) < 1e-12
    assert d["n_ruptured_half_diff"] == 0.0 and abs(d["frac_bb_paper_half_diff"] - 0.1) < 1e-12
    # slope of 0.05, 0.05, 0.05 + δ, 0.05 + δ per cycle: 0.4 δ
    assert abs(d["p_cf_slope"] - 0.4 * 0.02) < 1e-12
    txt = SC.drift_text(d)
    assert "ΔP_cf +33 ± 9.6 %" in txt and "Δruptures +0 ± 0 %" in txt, txt
    # the distance of a number from the paper's in units of the seed spread
    dd = SC.distance("H", 0.6, {"H": [0.5, 0.6, 0.7]})
    assert dd[0].startswith("2/3") and abs(dd[3] - 0.1) < 1e-12 and dd[4] == 3
    assert abs(dd[1] - (0.6 - 2 / 3) / 0.1) < 1e-12 and abs(dd[2] - (0.6 - 2 / 3) / (0.1 / math.sqrt(3))) < 1e-12
    # a crossing: 0 inside the points' P_cf range, from the nearer end outside it
    assert SC.distance("5c", 0.1, {"5c": [0.0, 0.1, 0.2]}, 0.05, 0.4)[1] == 0.0
    dd = SC.distance("5c", -0.1, {"5c": [-0.2, -0.1, 0.0]}, 0.05, 0.4)
    assert abs(dd[1] - (-0.15 / 0.1)) < 1e-12, dd
    # the paper's route: R against 1/3
    assert abs(SC.distance("C", 2.0, {"C": [1.0, 2.0, 3.0]})[1] - (2.0 - 1 / 3)) < 1e-12
    assert SC.distance("4a", 1.0, {}) is None  # no paper number to compare with
    # the numbers of each seed alone: a reading whose seeds have E_l = 0.003 + 0.02 P and
    # E_bb = 0.004 − 0.006 P + (s − 2)·1e-4 (P_cf = P_init): C at P* = 0.1 is
    # 0.005/(0.0034 + (s − 2)·1e-4) per seed
    rs = []
    for s in (1, 2, 3):
        for p in (0.06, 0.1, 0.2):
            ebb = 0.004 - 0.006 * p + (s - 2) * 1e-4
            el = 0.003 + 0.02 * p
            rs.append(run("a", p, s, {"p_cf": np.full(4, p), "e_bb": np.full(4, ebb), "e_l_balance": np.full(4, el),
                                      "e_l_paper": np.full(4, el), "e_diss": np.full(4, ebb + el),
                                      "d2min_mean": np.full(4, 0.01), "frac_bb": np.full(4, ebb / (ebb + el)),
                                      "frac_bb_paper": np.full(4, ebb / (ebb + el))}))
    per = SC.seed_values(rs, "a", None, 0.06, 0.1, None)
    want = [0.005 / (0.0034 + (s - 2) * 1e-4) for s in (1, 2, 3)]
    assert np.allclose(per["C"], want, rtol=1e-9) and np.allclose(per["C'"], want, rtol=1e-9), per["C"]
    assert np.allclose(per["5a"], -0.006) and np.allclose(per["5b"], 0.02)
    assert np.allclose(per["5c"], [(0.004 + (s - 2) * 1e-4 - 0.003) / 0.026 for s in (1, 2, 3)])
    assert all(math.isnan(v) for v in per["4b"])  # no dry reading
    print("  drift over the measured cycles and distance in seed spreads: ok")


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_kept_study(tmp):
    kept = os.path.join(SRC, "docs", "data", "model_study")
    if not os.path.isfile(os.path.join(kept, "sweep.csv")):
        print("  docs/data/model_study not there: skipped")
        return
    out = os.path.join(tmp, "score")
    r = subprocess.run([PY, os.path.join(PYDIR, "scorecard.py"), kept, "--out", out], capture_output=True, text=True)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stdout + r.stderr
    rows = read_csv(os.path.join(out, "scorecard.csv"))
    kept_runs = read_csv(os.path.join(kept, "sweep.csv"))
    wet = sorted({r["variant"] for r in kept_runs if r["capillary.enabled"] == "true"})
    readings = [x for x in ["paper", "distance", "distance_net", "untruncated", "kt005", "kt001"] if x in wet]
    assert sorted(readings) == wet and "distance_net" in readings, wet
    got = {(x["claim"], x["reading"]): x for x in rows}
    for cid, _, _, _ in SC.CLAIMS:
        for rd in readings:
            assert (cid, rd) in got, (cid, rd)
    for rd in readings:
        for cid in ("H", "H'", "5a", "5c'", "C", "C'"):
            row = got[(cid, rd)]
            assert row["verdict"] in ("yes", "weak", "partly", "no", "undetermined"), row
            assert row["n_seeds"] == "3" and math.isfinite(float(row["dist_sd"])), row
            assert row["drift"] != "–", row
        assert got[("C", rd)]["value"].startswith("R = "), got[("C", rd)]
    # every kept run has its tables; 3 seeds per wet point; a drift for every point
    for r in kept_runs:
        assert os.path.isfile(os.path.join(kept, r["dir"], "cycles.csv")), r["dir"]
    table = read_csv(os.path.join(out, "study_table.csv"))
    assert all(x["n_seeds"] == "3" for x in table if x["wet"] == "wet"), table
    assert "P* of claims C, C'" in open(os.path.join(out, "scorecard.md")).read()
    drift = read_csv(os.path.join(out, "drift.csv"))
    assert len(drift) == len(table) and all(math.isfinite(float(d["p_cf_half_diff"])) for d in drift)
    print(f"  scorecard.py on docs/data/model_study: {len(rows)} rows: ok")


def main():
    test_crossover_by_hand()
    test_crossover_monte_carlo()
    test_drift_and_distance()
    tmp = tempfile.mkdtemp(prefix="wetdem_test_scorecard_")
    try:
        test_kept_study(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("test_scorecard: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
