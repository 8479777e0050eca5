"""The figures of `wetdem plot` for the scenarios other than the shear cell.

lees_edwards: a run's stress ratio μ_eff = −σ_xy/σ_yy, pressure p = σ_yy and inertial
number I against the strain γ (le_strain); a sweep's μ(I) (lees_edwards_plot.py, reused).
particles: a run's stored energies and its energy ledger over time (particles_energies).
Which scenario a run is comes from its summary.json ("scenario") or config.toml.
"""
import os

import numpy as np
import matplotlib.pyplot as plt

from .figures import COLUMN_IN, E_UNIT, P_UNIT, _legend_below

T_UNIT = r"$\tau_c$"


def is_any_run_dir(d):
    """A run directory of any scenario (a particles run has no cycles.csv)."""
    import wetdem
    return wetdem.is_run_dir(d)


def scenario_type(run):
    """scenario.type of a run directory ("shear_cell" when nothing says otherwise)."""
    s = (run.summary or {}).get("scenario")
    if isinstance(s, str):
        return s
    t = ((run.config or {}).get("scenario") or {}).get("type")
    if t:
        return t
    if isinstance(s, dict) and "shear_rate_nominal" in s:
        return "lees_edwards"
    return "shear_cell"


def fig_le_strain(run, ctx):
    """μ_eff, p and I against the strain: samples (line) and cycle means ± their errors."""
    name = "le_strain"
    ts = run.timeseries
    if ts is None or len(ts) == 0 or "strain" not in ts:
        return ctx.skip(name, f"{run.path}: timeseries.csv has no strain column (not a Lees–Edwards run)")
    cyc = run.cycles
    fig, axes = plt.subplots(3, 1, figsize=(COLUMN_IN, 4.6), sharex=True)
    panels = (("mu_eff", r"$\mu_{\rm eff} = -\sigma_{xy}/\sigma_{yy}$ (–)"),
              ("syy", rf"$p = \sigma_{{yy}}$ ({P_UNIT})"),
              ("inertial_number", r"inertial number $I$ (–)"))
    strain = np.asarray(ts["strain"], dtype=float)
    sheared = strain > 0
    for ax, (col, label) in zip(axes, panels):
        ax.plot(strain[sheared], np.asarray(ts[col], dtype=float)[sheared], lw=0.5, color="0.45", label="samples")
        if cyc is not None and len(cyc) > 0 and col in cyc and "strain" in cyc:
            m = cyc.where(np.asarray(cyc["phase"]) == "measure") if "phase" in cyc else cyc
            if len(m):
                ax.plot(np.asarray(m["strain"], dtype=float), np.asarray(m[col], dtype=float), "o", ms=3, color="tab:red",
                        label="cycle means (measure)")
                v = np.asarray(m[col], dtype=float)
                mean = float(np.nanmean(v))
                se = float(np.nanstd(v, ddof=1) / np.sqrt(np.isfinite(v).sum())) if np.isfinite(v).sum() > 1 else float("nan")
                ax.axhline(mean, color="tab:red", ls="--", lw=0.8, label=f"mean {mean:.3g} ± {se:.1g}")
        ax.set_ylabel(label)
        ax.legend(fontsize=6, frameon=False, loc="best")
    axes[-1].set_xlabel(r"shear strain $\gamma$ (–)")
    axes[0].set_title("Lees–Edwards shear: stress ratio, pressure and I against strain")
    ctx.caption(name, "Lees–Edwards box: μ_eff = −σ_xy/σ_yy, p = σ_yy and the inertial number I against the imposed "
                      "strain γ; grey: samples; red dots: the means of the measured cycles; dashed: their mean ± the "
                      "standard error over the cycles.")
    return ctx.save(fig, name)


def fig_particles_energies(run, ctx):
    """Stored energies (top) and the cumulative ledger (bottom) against time."""
    name = "particles_energies"
    ts = run.timeseries
    if ts is None or len(ts) == 0:
        return ctx.skip(name, f"{run.path} has no timeseries.csv rows")
    fig, (a, b) = plt.subplots(2, 1, figsize=(COLUMN_IN, 4.2), sharex=True)
    for col, lab in (("e_kin", "kinetic"), ("e_el_n", "elastic, normal"), ("e_el_t", "elastic, tangential"),
                     ("e_cap", "capillary"), ("e_grav", "gravitational")):
        if col in ts and np.any(np.asarray(ts[col], dtype=float) != 0):
            a.plot(ts["t"], ts[col], lw=0.9, label=lab)
    a.set_ylabel(f"stored energy ({E_UNIT})")
    a.legend(fontsize=6, frameon=False)
    for col, lab in (("e_w", "boundary work $E_w$"), ("e_bb", "rupture loss $E_{bb}$"), ("e_damp_n", "normal dashpot"),
                     ("e_damp_t", "tangential dashpot"), ("e_slip", "Coulomb slip"), ("e_l_balance", "losses from the balance")):
        if col in ts:
            b.plot(ts["t"], ts[col], lw=0.9, ls="--" if col == "e_l_balance" else "-", label=lab)
    b.set_ylabel(f"cumulative energy ({E_UNIT})")
    b.set_xlabel(f"time t ({T_UNIT})")
    _legend_below(b, ncol=2)
    a.set_title("particles: energies and ledger over time")
    ctx.caption(name, "Particles scenario: the stored energies (top) and the cumulative ledger (bottom: the work of the "
                      "boundaries, the rupture loss and the contact losses per channel; dashed: the losses from the "
                      "energy balance) against time.")
    return ctx.save(fig, name)


def fig_le_mu_i(sweep_dir, ctx):
    """μ(I) of a Lees–Edwards sweep (python/lees_edwards_plot.py)."""
    import lees_edwards_plot
    os.makedirs(ctx.outdir, exist_ok=True)
    lees_edwards_plot.main([sweep_dir, "--out", ctx.outdir])
    return [os.path.join(ctx.outdir, "lees_edwards.png")]
