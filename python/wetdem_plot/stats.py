"""Error bars a referee accepts: correlated cycle series, seeds, weighted fits (pure numpy).

docs/statistics.md has the formulas, the defaults and the references. In short:

series_stats(x)
    One run's measured cycles (cycles.csv rows with phase == "measure") are a short time
    series whose successive values are correlated (the pack remembers the previous
    cycle). The naive standard error s/sqrt(n) is then too small; the corrected one is
    sqrt(naive² · 2 τ_int), τ_int the integrated autocorrelation time (in cycles, = 1/2
    for uncorrelated values). Default estimator: Sokal's automatic window (c = 5, the
    window capped at n/2). Also available: the initial positive sequence ("ips") and
    Flyvbjerg-Petersen block averaging ("block"). A series of fewer than MIN_N = 4 values
    gets the naive error (nan for n < 2) and flag "short", never an exception.

pool_seeds(values, errors)
    Runs that differ only in scenario.seed are one point: the mean of the run means, the
    error across seeds std/sqrt(n_seeds) and the within-run error sqrt(Σ σ_i²)/n_seeds;
    the error shown is the across-seed one when n_seeds ≥ 2, else the within-run one.

weighted_linear_fit(x, y, sigma)
    Weighted least squares (weights 1/σ²): slope, intercept, their covariance, χ²/dof.
    The quoted standard errors are the unscaled ones (σ taken as absolute) multiplied by
    sqrt(max(1, χ²/dof)) (the PDG scale factor: scaled up when the points scatter more than
    their errors say, never down). Without usable σ it falls back to unweighted OLS with
    residual-based errors (fits.linear_fit).

crossover(f1, f2)
    The x where two fitted lines cross, and its standard error by linear error
    propagation (the two fits taken as independent).

fit_cross_covariance(x, y1, s1, f1, y2, s2, f2, cov_points), crossover_correlated,
line_value, ratio_at
    Two fits through the same points whose y values are correlated point by point (E_bb
    and E_l of the same runs: cov_points[k] = the covariance of the two point means, e.g.
    across the seeds): the 2×2 covariance between the fits' (slope, intercept), the
    crossover's error with it, and a fit's value (or the ratio of two fits' values) at an x
    that carries its own error.
"""
import math

import numpy as np

MIN_N = 4          # fewer measured values than this: no autocorrelation estimate
SOKAL_C = 5.0      # Sokal's window constant: the smallest M with M ≥ c·τ_int(M)
DEFAULT_METHOD = "sokal"
METHODS = ("sokal", "ips", "block", "naive")


def _clean(x):
    x = np.asarray(x, dtype=float).ravel()
    return x[np.isfinite(x)]


def autocorrelation(x):
    """Normalised autocorrelation ρ(t), t = 0..n-1, of a series (mean removed, the biased
    estimator Σ/n of Sokal's notes, by FFT). A constant series gives ρ = [1, 0, 0...]."""
    x = _clean(x)
    n = len(x)
    if n == 0:
        return np.array([])
    d = x - x.mean()
    size = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(d, size)
    acov = np.fft.irfft(f * np.conj(f), size)[:n] / n
    if acov[0] <= 0:
        out = np.zeros(n)
        out[0] = 1.0
        return out
    return acov / acov[0]


def tau_int_sokal(x, c=SOKAL_C, max_window=None):
    """(τ_int, window M, capped) with Sokal's automatic window: τ(M) = 1/2 + Σ_{t=1..M} ρ(t),
    M the smallest with M ≥ c·τ(M); M at most max_window (default n//2). `capped` is True
    when the criterion was not met before the cap (τ_int then likely underestimated)."""
    rho = autocorrelation(x)
    n = len(rho)
    if n < 2:
        return float("nan"), 0, True
    cap = max(1, min(n - 1, n // 2 if max_window is None else int(max_window)))
    tau = 0.5
    for m in range(1, cap + 1):
        tau += rho[m]
        if m >= c * tau:
            return float(tau), m, False
    return float(tau), cap, True


def tau_int_ips(x):
    """(τ_int, M, capped) by Geyer's initial positive sequence: sum the pair sums
    Γ_k = ρ(2k) + ρ(2k+1) while they are positive; τ = -1/2 + Σ Γ_k."""
    rho = autocorrelation(x)
    n = len(rho)
    if n < 2:
        return float("nan"), 0, True
    tau = -0.5
    k = 0
    while 2 * k + 1 < n:
        g = rho[2 * k] + rho[2 * k + 1]
        if g <= 0:
            return float(tau), max(0, 2 * k - 1), False
        tau += g
        k += 1
    return float(tau), 2 * k - 1, True


def block_levels(x):
    """Flyvbjerg-Petersen: for each blocking level k (block size 2^k, pairs of blocks
    averaged, a trailing odd value dropped) while ≥ 2 blocks: (block size, n_blocks,
    standard error of the mean, its own error se/sqrt(2(n_blocks - 1)))."""
    x = _clean(x)
    out = []
    size = 1
    while len(x) >= 2:
        nb = len(x)
        se = math.sqrt(float(np.var(x, ddof=1)) / nb)
        out.append((size, nb, se, se / math.sqrt(2.0 * (nb - 1))))
        m = (nb // 2) * 2
        x = 0.5 * (x[0:m:2] + x[1:m:2])
        size *= 2
    return out


def block_error(x):
    """(se, block size, plateau found) by blocking. The level chosen is the first k with
    (2^k)³ > 2 n (se_k/se_0)⁴ (the automatic plateau criterion of pyblock, Lee et al.
    2011); without one the largest se over the levels with ≥ 4 blocks, plateau False."""
    x = _clean(x)
    n = len(x)
    lev = block_levels(x)
    if not lev:
        return float("nan"), 1, False
    se0 = lev[0][2]
    if se0 == 0:
        return 0.0, 1, True
    for size, nb, se, _ in lev:
        if size ** 3 > 2.0 * n * (se / se0) ** 4:
            return se, size, True
    usable = [l for l in lev if l[1] >= 4] or lev[:1]
    best = max(usable, key=lambda l: l[2])
    return best[2], best[0], False


def series_stats(x, method=DEFAULT_METHOD):
    """Mean and errors of one run's per-cycle series.

    dict(n, mean, std, se_naive, tau_int, se, method, flag, window):
      se_naive  s/sqrt(n) (s with ddof = 1)
      tau_int   integrated autocorrelation time in cycles (raw estimate; nan when n < MIN_N)
      se        the corrected error sqrt(se_naive² · 2 max(τ_int, 1/2)) — never below the
                naive one (a short series cannot prove anticorrelation); for "block" the
                blocking error (τ_int = ½ (se/se_naive)²)
      flag      "ok"; "short" (n < MIN_N: se = se_naive, τ_int nan); "capped" (the window
                or the blocking found no plateau: se likely too small); "constant" (no
                spread: se = 0); "empty" (no finite value: everything nan)
    """
    if method not in METHODS:
        raise ValueError(f"unknown method '{method}' (one of {', '.join(METHODS)})")
    x = _clean(x)
    n = len(x)
    nan = float("nan")
    r = dict(n=n, mean=nan, std=nan, se_naive=nan, tau_int=nan, se=nan, method=method, flag="empty", window=0)
    if n == 0:
        return r
    r["mean"] = float(x.mean())
    if n < 2:
        r["flag"] = "short"
        return r
    r["std"] = float(x.std(ddof=1))
    r["se_naive"] = r["std"] / math.sqrt(n)
    if r["std"] == 0 or r["std"] <= 1e-14 * abs(r["mean"]):
        r.update(se=0.0, se_naive=0.0, tau_int=0.5, flag="constant")
        return r
    if n < MIN_N or method == "naive":
        r.update(se=r["se_naive"], flag="short" if n < MIN_N else "ok")
        return r
    if method == "block":
        se, size, ok = block_error(x)
        r.update(se=max(se, r["se_naive"]), tau_int=0.5 * (se / r["se_naive"]) ** 2, window=size,
                 flag="ok" if ok else "capped")
        return r
    tau, m, capped = tau_int_sokal(x) if method == "sokal" else tau_int_ips(x)
    r.update(tau_int=tau, window=m, flag="capped" if capped else "ok",
             se=r["se_naive"] * math.sqrt(2.0 * max(tau, 0.5)))
    return r


def pool_seeds(values, errors=None):
    """One point from the runs that differ only in their seed.

    values: the per-run means; errors: their corrected within-run errors (may be nan).
    dict(n_seeds, mean, se_seeds, se_within, se, source): mean of the run means;
    se_seeds = std(ddof=1)/sqrt(n_seeds) (nan for one seed); se_within = sqrt(Σ σ_i²)/n_seeds;
    se = se_seeds when n_seeds ≥ 2, else se_within; source says which ("seeds"/"cycles").
    Runs whose value is nan are left out."""
    v = np.asarray(values, dtype=float).ravel()
    e = np.full(len(v), np.nan) if errors is None else np.asarray(errors, dtype=float).ravel()
    ok = np.isfinite(v)
    v, e = v[ok], e[ok]
    n = len(v)
    nan = float("nan")
    if n == 0:
        return dict(n_seeds=0, mean=nan, se_seeds=nan, se_within=nan, se=nan, source="none")
    mean = float(v.mean())
    se_seeds = float(v.std(ddof=1) / math.sqrt(n)) if n >= 2 else nan
    se_within = float(math.sqrt(float(np.sum(e ** 2))) / n) if np.all(np.isfinite(e)) else nan
    if n >= 2:
        return dict(n_seeds=n, mean=mean, se_seeds=se_seeds, se_within=se_within, se=se_seeds, source="seeds")
    return dict(n_seeds=n, mean=mean, se_seeds=se_seeds, se_within=se_within, se=se_within, source="cycles")


# ---------------------------------------------------------------- fits

def ols_fit(x, y):
    """Unweighted least squares: dict like weighted_linear_fit (weighted False), errors from
    the residuals (s² = SS_res/(n-2)); None with fewer than 2 distinct x."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = len(x)
    if n < 2 or np.ptp(x) == 0:
        return None
    xm, ym = x.mean(), y.mean()
    sxx = float(((x - xm) ** 2).sum())
    slope = float(((x - xm) * (y - ym)).sum() / sxx)
    intercept = float(ym - slope * xm)
    res = y - (intercept + slope * x)
    ss_res = float((res ** 2).sum())
    ss_tot = float(((y - ym) ** 2).sum())
    nan = float("nan")
    if n > 2:
        s2 = ss_res / (n - 2)
        var_a, var_b, cov = s2 / sxx, s2 * (1.0 / n + xm * xm / sxx), -s2 * xm / sxx
    else:
        var_a = var_b = cov = nan
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return dict(slope=slope, intercept=intercept, slope_stderr=math.sqrt(var_a) if n > 2 else nan,
                intercept_stderr=math.sqrt(var_b) if n > 2 else nan, cov_slope_intercept=cov,
                n=n, dof=n - 2, r2=r2, chi2=nan, chi2_dof=nan, scale=1.0, weighted=False,
                errors="residuals (s² = SS_res/(n-2))")


def weighted_linear_fit(x, y, sigma, scale_by_chi2=True):
    """Weighted least squares y = intercept + slope·x with weights 1/σ².

    dict(slope, intercept, slope_stderr, intercept_stderr, cov_slope_intercept,
    slope_stderr_unscaled, intercept_stderr_unscaled, chi2, dof, chi2_dof, scale, n, r2,
    weighted, errors). The unscaled covariance is (AᵀWA)⁻¹ (σ absolute); the quoted one is
    multiplied by scale² = max(1, χ²/dof) when scale_by_chi2 (and dof ≥ 1). Points with a
    non-finite x or y are dropped; if any remaining σ is not finite and > 0 the whole fit
    falls back to ols_fit (weighted False). None with fewer than 2 distinct x."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    s = np.asarray(sigma, dtype=float) if sigma is not None else np.full(len(x), np.nan)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y, s = x[ok], y[ok], s[ok]
    n = len(x)
    if n < 2 or np.ptp(x) == 0:
        return None
    if not (np.all(np.isfinite(s)) and np.all(s > 0)):
        return ols_fit(x, y)
    w = 1.0 / s ** 2
    S, Sx, Sy = w.sum(), (w * x).sum(), (w * y).sum()
    Sxx, Sxy = (w * x * x).sum(), (w * x * y).sum()
    D = S * Sxx - Sx * Sx
    if D <= 0:
        return ols_fit(x, y)
    slope = float((S * Sxy - Sx * Sy) / D)
    intercept = float((Sxx * Sy - Sx * Sxy) / D)
    var_a, var_b, cov = S / D, Sxx / D, -Sx / D  # (AᵀWA)⁻¹
    res = y - (intercept + slope * x)
    chi2 = float((w * res ** 2).sum())
    dof = n - 2
    chi2_dof = chi2 / dof if dof > 0 else float("nan")
    scale = math.sqrt(max(1.0, chi2_dof)) if (scale_by_chi2 and dof > 0) else 1.0
    ym = float((w * y).sum() / S)
    ss_tot = float((w * (y - ym) ** 2).sum())
    r2 = 1.0 - chi2 / ss_tot if ss_tot > 0 else 1.0
    return dict(slope=slope, intercept=intercept,
                slope_stderr=scale * math.sqrt(var_a), intercept_stderr=scale * math.sqrt(var_b),
                cov_slope_intercept=float(scale * scale * cov),
                slope_stderr_unscaled=math.sqrt(var_a), intercept_stderr_unscaled=math.sqrt(var_b),
                chi2=chi2, dof=dof, chi2_dof=chi2_dof, scale=scale, n=n, r2=r2, weighted=True,
                errors="1/σ² weights, covariance scaled by sqrt(max(1, χ²/dof))" if scale_by_chi2
                else "1/σ² weights, covariance unscaled")


def crossover(f1, f2):
    """(x, se) where the lines of fits f1 and f2 cross; se by linear propagation of each
    fit's (slope, intercept) covariance, the fits independent:
      x = (b2 - b1)/(a1 - a2),
      var x = [var b1 + x² var a1 + 2x cov(a1,b1) + var b2 + x² var a2 + 2x cov(a2,b2)] / (a1 - a2)².
    (None, None) when a fit is missing or the lines are parallel."""
    if not f1 or not f2:
        return None, None
    a1, b1, a2, b2 = f1["slope"], f1["intercept"], f2["slope"], f2["intercept"]
    d = a1 - a2
    if d == 0 or not np.isfinite(d):
        return None, None
    x = (b2 - b1) / d

    def var(f):
        sa, sb = f.get("slope_stderr", np.nan), f.get("intercept_stderr", np.nan)
        c = f.get("cov_slope_intercept", np.nan)
        if not np.isfinite(c):
            c = 0.0
        return sb * sb + x * x * sa * sa + 2.0 * x * c

    v = (var(f1) + var(f2)) / (d * d)
    se = math.sqrt(v) if np.isfinite(v) and v >= 0 else float("nan")
    return float(x), se


def _fit_matrix(x, y, sigma, f):
    """M (2 × n) with (slope, intercept) = M y for the fit f of the points (x, y, σ): the
    weighted one's (AᵀWA)⁻¹AᵀW, OLS's (AᵀA)⁻¹Aᵀ; the columns of dropped points (x or y
    not finite) are 0."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    w = np.ones(len(x))
    if f.get("weighted"):
        s = np.asarray(sigma, dtype=float)
        w = np.where(ok, 1.0 / np.where(ok, s, 1.0) ** 2, 0.0)
    w = np.where(ok, w, 0.0)
    xa = np.where(ok, x, 0.0)
    A = np.column_stack([xa, np.ones(len(x))])
    N = A.T @ (A * w[:, None])
    return np.linalg.solve(N, (A * w[:, None]).T)


def fit_cross_covariance(x, y1, s1, f1, y2, s2, f2, cov_points):
    """cov[(slope1, intercept1), (slope2, intercept2)] (2×2) of two fits (weighted_linear_fit
    records) of the same x whose y values are correlated point by point: cov_points[k] =
    cov(y1[k], y2[k]) (0 where not finite: points taken as independent). Linear
    propagation, M1 diag(cov_points) M2ᵀ, times the two fits' χ² scale factors (each fit's
    own covariance carries its own: their product keeps the correlation coefficient). A
    2×2 of nan when a fit is missing."""
    if not f1 or not f2:
        return np.full((2, 2), np.nan)
    c = np.asarray(cov_points, dtype=float)
    c = np.where(np.isfinite(c), c, 0.0)
    M1 = _fit_matrix(x, y1, s1, f1)
    M2 = _fit_matrix(x, y2, s2, f2)
    k = f1.get("scale", 1.0) * f2.get("scale", 1.0)
    return k * (M1 * c[None, :]) @ M2.T


def line_value(f, x):
    """(y, var y) of the fitted line f at x (its slope-intercept covariance included)."""
    a, b = f["slope"], f["intercept"]
    sa, sb = f.get("slope_stderr", np.nan), f.get("intercept_stderr", np.nan)
    c = f.get("cov_slope_intercept", np.nan)
    c = 0.0 if not np.isfinite(c) else c
    return float(b + a * x), float(sb * sb + x * x * sa * sa + 2.0 * x * c)


def crossover_correlated(f1, f2, cross=None):
    """(x, se) where the lines of f1 and f2 cross, se by linear propagation with the
    covariance between the fits (cross = fit_cross_covariance(...), rows f1's (slope,
    intercept), columns f2's): with g = (x, 1),
      var x = [var L1(x) + var L2(x) − 2 gᵀ cross g] / (a1 − a2)²,
    L the lines' values at x. cross None (or nan): crossover(f1, f2), the fits independent.
    Anticorrelated y values (cross < 0) make the error larger."""
    x, se = crossover(f1, f2)
    if x is None or cross is None or not np.all(np.isfinite(cross)):
        return x, se
    d = f1["slope"] - f2["slope"]
    g = np.array([x, 1.0])
    v = (line_value(f1, x)[1] + line_value(f2, x)[1] - 2.0 * float(g @ cross @ g)) / (d * d)
    return x, (math.sqrt(v) if np.isfinite(v) and v >= 0 else float("nan"))


def ratio_at(f1, f2, x, x_se=0.0, cross=None):
    """(R, se) of R = L1(x)/L2(x), the values of fits f1 and f2 at x: first-order
    propagation of both fits' covariances, the covariance between them (cross, as in
    crossover_correlated; None: independent) and x's own error x_se (independent of the
    fits): var R = (var L1 − 2R cov(L1, L2) + R² var L2)/L2² + (dR/dx)² x_se²,
    dR/dx = (a1 − R a2)/L2."""
    if not f1 or not f2:
        return float("nan"), float("nan")
    l1, v1 = line_value(f1, x)
    l2, v2 = line_value(f2, x)
    if l2 == 0 or not np.isfinite(l2):
        return float("nan"), float("nan")
    r = l1 / l2
    g = np.array([x, 1.0])
    c12 = float(g @ cross @ g) if cross is not None and np.all(np.isfinite(cross)) else 0.0
    drdx = (f1["slope"] - r * f2["slope"]) / l2
    xs = x_se if x_se is not None and np.isfinite(x_se) else 0.0
    v = (v1 - 2.0 * r * c12 + r * r * v2) / (l2 * l2) + drdx * drdx * xs * xs
    return float(r), (math.sqrt(v) if np.isfinite(v) and v >= 0 else float("nan"))
