"""What the system disks of a picture are coloured by (`wetdem render --field`).

  fn_norm      Σ|contact normal force| over its mean (the paper's Fig. 2; the default), linear
               colour scale 0 … vmax (3)
  dissipation  each particle's loss rate in one channel (`--channel`): its shares of the
               losses (point data d_damp_n, d_damp_t, d_slip, d_bb of the snapshots, written
               with output.dissipation = true; energies in m̄ d̄²/τc², cumulative from the
               run's start) differenced between the shown snapshot and the previous one of
               the run, over their time difference — a mean rate over that interval, in
               m̄ d̄²/τc³; for the run's first snapshot, the cumulative shares over t. Log
               colour scale: the rates of one picture span decades (a disk in a force chain
               that slips against a wall loses 10³× more than a rattler). Rates ≤ the lower
               limit (a disk that lost nothing, or a negative slip share under the
               `luding`/`untruncated` slip rules) get the light grey of the bar's lower end.
The shares are matched between the two snapshots by particle id (the snapshots list the
particles in the pair loop's order, not by id).
"""
import numpy as np
import matplotlib
from matplotlib.colors import LogNorm, Normalize

from wetdem_plot.style import DISSIPATION_CMAP, DISSIPATION_UNDER, FORCE_CMAP

from .runfiles import RunFileError

FIELDS = ("fn_norm", "dissipation")
CHANNELS = {"damp_n": ["d_damp_n"], "damp_t": ["d_damp_t"], "slip": ["d_slip"], "bb": ["d_bb"],
            "total": ["d_damp_n", "d_damp_t", "d_slip", "d_bb"]}
CHANNEL_WORDS = {"damp_n": "normal damping", "damp_t": "tangential damping", "slip": "Coulomb slip",
                 "bb": "bridge rupture", "total": "all channels"}
# m̄ d̄²/τc³ in matplotlib's mathtext (the colour bar label)
RATE_UNIT = r"$\bar m\,\bar d^{2}/\tau_c^{3}$"
DECADES = 5.0  # the automatic colour range spans at most 10⁵


def _cmap(name):
    return matplotlib.colormaps[name] if hasattr(matplotlib, "colormaps") else matplotlib.cm.get_cmap(name)


class Colour:
    """values (one per point of the particles file), norm, cmap, the bar's label and extension."""

    def __init__(self, values, norm, cmap, label, extend):
        self.values, self.norm, self.cmap, self.label, self.extend = values, norm, cmap, label, extend


def fn_norm(particles, vmax=None):
    vals = np.nan_to_num(particles["point"]["fn_norm"], nan=0.0)
    return Colour(vals, Normalize(vmin=0.0, vmax=3.0 if vmax is None else vmax), _cmap(FORCE_CMAP),
                  "total normal force / mean", "max")


def shares(particles, channel, path=""):
    """{id: cumulative share of `channel`} of one snapshot's particles; a clear error
    (RunFileError, exit 2) when the snapshot has no d_* point data."""
    cols = CHANNELS[channel]
    pt = particles["point"]
    missing = [c for c in cols if c not in pt]
    if missing:
        raise RunFileError(
            f"{path or 'the snapshot'} has no {', '.join(missing)} point data: --field dissipation needs each "
            "particle's share of the losses, written with output.dissipation = true "
            "(e.g. wetdem run --set output.dissipation=true --set output.snapshot_every=N ...)")
    if "id" not in pt:
        raise RunFileError(f"{path or 'the snapshot'} has no particle ids (point data 'id')")
    return pt["id"].astype(np.int64), sum(np.asarray(pt[c], dtype=float) for c in cols)


def _time(particles, snap):
    return float(particles["field"].get("TimeValue", snap["t"]))


def loss_rate(run, snap, particles, channel, previous=None):
    """(rate per point of `particles`, how it was taken: a line for the colour bar).

    previous: the (snapshot entry, particles) of the run's previous snapshot, or None to
    read it (None for the run's first snapshot: then the cumulative shares over t)."""
    ids, cum = shares(particles, channel, snap["particles"])
    t = _time(particles, snap)
    k = snap["index"]
    if k > 0 and previous is None:
        from .movie import load  # the previous snapshot's particles (its contacts are not needed)
        prev = run.snapshots[k - 1]
        previous = (prev, load(prev, contacts=False)[0])
    if previous is None:
        if t <= 0:
            return np.zeros(len(cum)), "first snapshot, t = 0: no loss yet"
        return cum / t, f"share / t (first snapshot), t = {t:.4g} " + r"$\tau_c$"
    psnap, pparts = previous
    pids, pcum = shares(pparts, channel, psnap["particles"])
    dt = t - _time(pparts, psnap)
    if dt <= 0:
        raise RunFileError(f"snapshots {psnap['index']} and {k} have no time between them (t = {t:g})")
    order = np.argsort(pids)
    pos = np.searchsorted(pids[order], ids)
    ok = (pos < len(pids)) & (pids[order][np.minimum(pos, len(pids) - 1)] == ids)
    before = np.where(ok, pcum[order][np.minimum(pos, len(pids) - 1)], 0.0)
    return (cum - before) / dt, f"since the last snapshot, Δt = {dt:.4g} " + r"$\tau_c$"


def auto_limits(rate_arrays):
    """(vmin, vmax): the 1st and 99th percentiles of the positive rates (of all the frames
    of a movie, so that they compare), vmin at most DECADES below vmax."""
    pos = np.concatenate([r[np.isfinite(r) & (r > 0)] for r in rate_arrays] + [np.zeros(0)])
    if len(pos) == 0:
        return 1e-12, 1e-9
    lo, hi = (float(v) for v in np.percentile(pos, [1.0, 99.0]))
    if not lo < hi:
        lo = hi / 10.0
    return max(lo, hi / 10.0 ** DECADES), hi


def dissipation(rate, how, channel, vmin, vmax):
    cmap = _cmap(DISSIPATION_CMAP).copy()
    cmap.set_under(DISSIPATION_UNDER)
    label = f"loss rate, {CHANNEL_WORDS[channel]} ({RATE_UNIT})\n{how}"
    vals = np.where(np.isfinite(rate) & (rate > 0), rate, vmin * 1e-3)  # ≤ 0 shows the under colour
    return Colour(vals, LogNorm(vmin=vmin, vmax=vmax), cmap, label, "both")
