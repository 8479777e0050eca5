"""Straight-line fits for the figures (paper Figs. 4, 5, 7: "consistent with linear").

fit(x, y, sigma): weighted least squares on the seed-pooled points (weights 1/σ², σ the
pooled error of each point, stats.weighted_linear_fit), the standard errors of slope and
intercept from the covariance (AᵀWA)⁻¹, scaled by sqrt(χ²/dof) when χ²/dof > 1 (never
down), and χ²/dof. When some σ is missing, nan or 0 it falls back to unweighted OLS
(linear_fit, errors from the residuals), and the record says weighted = false. The
crossover of two fits (crossover_with_error) carries its error by error propagation.
docs/statistics.md has the formulas. A fit needs at least two distinct x values. x errors
(of P_cf) are not used by the fit.
"""
import math

import numpy as np

from . import stats as S


def linear_fit(x, y):
    """Unweighted OLS: dict(slope, intercept, slope_stderr, intercept_stderr, n, r2) or None
    (kept for the unweighted fallback and for callers without errors)."""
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
    if n > 2:
        s2 = ss_res / (n - 2)
        se_slope = math.sqrt(s2 / sxx)
        se_int = math.sqrt(s2 * (1.0 / n + xm * xm / sxx))
    else:
        se_slope = se_int = float("nan")
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return {"slope": slope, "intercept": intercept, "slope_stderr": se_slope, "intercept_stderr": se_int, "n": n, "r2": r2}


def fit(x, y, sigma=None):
    """Weighted fit (stats.weighted_linear_fit), OLS when σ is unusable; None if no fit."""
    return S.weighted_linear_fit(x, y, sigma)


def crossover_with_error(f1, f2):
    """(x, se) where two fitted lines cross, se by error propagation; (None, None) if none."""
    return S.crossover(f1, f2)


def crossover(f1, f2):
    """x where two fitted lines cross (None if parallel or a fit is missing)."""
    if not f1 or not f2 or f1["slope"] == f2["slope"]:
        return None
    return (f2["intercept"] - f1["intercept"]) / (f1["slope"] - f2["slope"])


def fmt(v):
    """A number for a legend: 3 significant digits."""
    if v is None or not np.isfinite(v):
        return "nan"
    return f"{v:.3g}"


def pm(v, e):
    """'v ± e' with the error to 2 significant digits ('v' alone when e is unknown)."""
    if e is None or not np.isfinite(e):
        return fmt(v)
    return f"{fmt(v)} ± {e:.2g}"


def pm_round(v, e, digits=1):
    """'v ± e' for a figure: e to `digits` significant digits and v to the same decimal
    place (0.2410 ± 0.0004, not 0.241 ± 0.0004; −0.000666 ± 0.000060, not −0.000666 ±
    6e-05), with a typographic minus; pm() when e is unknown or 0."""
    if v is None or e is None or not np.isfinite(v) or not np.isfinite(e) or e <= 0:
        out = pm(v, e)
    else:
        place = digits - 1 - int(math.floor(math.log10(e)))
        if place <= 0:
            out = f"{round(v, place):.0f} ± {round(e, place):.0f}"
        else:
            out = f"{v:.{place}f} ± {e:.{place}f}"
    return out.replace("-", "\u2212")


def chi2_text(c):
    """χ²/dof for a legend: 2 significant digits, no exponent (84, 101, 3.2, 0.41)."""
    return f"{c:.0f}" if c >= 10 else f"{c:.2g}"


def label(name, f):
    """A fit's legend entry: slope and intercept with their standard errors, r², and
    χ²/dof for a weighted fit ("OLS" for the unweighted fallback), on three lines (one
    column wide)."""
    if not f:
        return name
    s = (f"{name}: slope {pm_round(f['slope'], f['slope_stderr'], 2)},\n"
         f"intercept {pm_round(f['intercept'], f['intercept_stderr'], 2)},\nr² = {f['r2']:.3f}")
    if f.get("weighted"):
        c = f.get("chi2_dof")
        s += f", χ²/dof = {chi2_text(c)}" if c is not None and np.isfinite(c) else ""
    else:
        s += " (OLS)"
    return s
