"""What a run's bridge events (events.csv) say, over its measured cycles.

Why one module: python/event_measures.py (the table of docs/reproduction.md, "What the
bridge events say") and the event figures of `wetdem plot` (wetdem_plot.event_figures)
compute the same things from the same rows — ruptures per particle per cycle, the walls'
share of E_bb, how soon a ruptured pair forms a bridge again, and the paper's estimator
(net decreases of N_b between samples) rebuilt from the events at any sampling interval.
Each is computed here once.

  w = window(run_dir)                 # None when the run has no events.csv or no measured cycle
  w.ruptures, w.formations            # the event rows in (s0, s1], the measured cycles
  reformation_times(w.events, w.s0, w.s1, w.dt)
  recovered(w.events, w.s0, w.s1, interval, len(w.ruptures))

Times are in τc, energies in m̄ d̄²/τc² (docs/outputs.md, events.csv).
"""
import os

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
    raise RuntimeError("the event measures need Python 3.11 (tomllib)")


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
    if len(steps) == 0:  # no bridge ever (a dry run): no decrease
        return 0.0
    delta = np.where(ev["kind"].to_numpy() == "rupture", -1, 1)
    nb = np.cumsum(delta)  # N_b after each event (events.csv is in step order, from step 0)
    grid = np.arange(s0, s1 + 1, interval)
    if grid[-1] != s1:
        grid = np.append(grid, s1)
    idx = np.searchsorted(steps, grid, side="right") - 1
    nbg = np.where(idx >= 0, nb[np.maximum(idx, 0)], 0)
    dec = np.diff(nbg)
    return -dec[dec < 0].sum() / max(n_ruptures, 1)


class Window:
    """A run's events and cycles over its measured cycles (steps s0 < step ≤ s1)."""

    def __init__(self, d, cfg, ev, cyc, n_sys):
        self.dir = d
        self.dt = float(cfg["time"]["dt"])
        self.period = float(cfg["protocol"]["period"])
        self.steps_per_cycle = int(round(self.period / self.dt))
        self.sample_every = int(cfg.get("analysis", {}).get("sample_every", 10))
        self.events = ev
        self.cycles = cyc[cyc["phase"] == "measure"]
        self.n_system = n_sys
        m = self.cycles
        self.s0, self.s1 = int(m["start_step"].min()), int(m["end_step"].max())
        em = ev[(ev["step"] > self.s0) & (ev["step"] <= self.s1)]
        self.ruptures, self.formations = em[em["kind"] == "rupture"], em[em["kind"] != "rupture"]
        if len(self.ruptures) != int(m["n_ruptured"].sum()) or len(self.formations) != int(m["n_formed"].sum()):
            raise RuntimeError(f"{d}: events.csv does not match cycles.csv's counts")

    @property
    def n_cycles(self):
        return len(self.cycles)

    def ruptures_per_particle_cycle(self):
        return len(self.ruptures) / self.n_system / self.n_cycles

    def ruptures_per_cycle(self):
        """Ruptures per system particle in each measured cycle (events counted per cycle)."""
        st = self.ruptures["step"].to_numpy()
        out = []
        for a, b in zip(self.cycles["start_step"], self.cycles["end_step"]):
            out.append(np.count_nonzero((st > a) & (st <= b)) / self.n_system)
        return np.array(out)

    def wall_share_e_bb(self):
        r = self.ruptures
        tot = r["energy"].sum()
        return r.loc[r["wall"] == 1, "energy"].sum() / tot if tot > 0 else np.nan

    def wall_share_per_cycle(self):
        st, en, wl = (self.ruptures[c].to_numpy() for c in ("step", "energy", "wall"))
        out = []
        for a, b in zip(self.cycles["start_step"], self.cycles["end_step"]):
            m = (st > a) & (st <= b)
            tot = en[m].sum()
            out.append(en[m & (wl == 1)].sum() / tot if tot > 0 else np.nan)
        return np.array(out)

    def ages(self):
        return self.ruptures["age"].to_numpy(dtype=float)

    def reformation_times(self):
        return reformation_times(self.events, self.s0, self.s1, self.dt)

    def recovered(self, interval):
        return recovered(self.events, self.s0, self.s1, int(interval), len(self.ruptures))


def read_window(d):
    """The measured-cycle Window of run directory d (it must have events.csv, cycles.csv
    with measured cycles, final_state.csv and config.toml)."""
    cfg = run_config(d)
    ev = pd.read_csv(os.path.join(d, "events.csv"), comment="#")
    cyc = pd.read_csv(os.path.join(d, "cycles.csv"), comment="#")
    fs = pd.read_csv(os.path.join(d, "final_state.csv"), comment="#", usecols=["group"])
    return Window(d, cfg, ev, cyc, int((fs["group"] == "system").sum()))


def window(d):
    """read_window(d), or None (with no exception) when d lacks the files or measured cycles."""
    for f in ("events.csv", "cycles.csv", "final_state.csv", "config.toml"):
        if not os.path.isfile(os.path.join(d, f)):
            return None
    cyc = pd.read_csv(os.path.join(d, "cycles.csv"), comment="#", usecols=["phase"])
    if not (cyc["phase"] == "measure").any():
        return None
    return read_window(d)


def measures(d):
    """The measures of one run (python/event_measures.py's row)."""
    w = read_window(d)
    m, rup, form, period, spc = w.cycles, w.ruptures, w.formations, w.period, w.steps_per_cycle
    ref = w.reformation_times()
    return dict(P_cf=m["p_cf"].mean(), ruptures_per_particle_cycle=w.ruptures_per_particle_cycle(),
                wall_share_e_bb=w.wall_share_e_bb(),  # nan without ruptures (a dry run)
                reform_within_T72=float(np.mean(ref <= period / 72)), reform_median=float(np.median(ref)),
                never_reformed=float(np.mean(~np.isfinite(ref))),
                form_distance_share=float(np.mean(form["kind"] == "form_distance")),
                gap_form_median=form["gap"].median(), rec_1step=w.recovered(1),
                rec_T720=w.recovered(max(1, spc // 720)),
                rec_T72=w.recovered(max(1, spc // 72)),
                e_bb_count_over_e_bb=m["e_bb_count"].sum() / m["e_bb"].sum(),
                frac_paper=m["e_bb"].sum() / (m["e_bb"].sum() + m["e_l_paper"].sum()))
