#!/usr/bin/python3
"""make_doc_figures.py: every figure under docs/images, from the tables in docs/data.

Why: a figure in the docs must show what the current plot code draws from data anyone
can check. Each figure here is drawn by the project's own plotting code (wetdem_plot,
lees_edwards_plot.py, group_forces_plot.py, cohesion.py, render.py) from a small result
table or a kept snapshot in docs/data/
(docs/data/README.md says which run or sweep made each table and the command that
remakes it). tests/python/test_doc_figures.py redraws every figure into a temporary
folder and fails when a committed PNG differs (a stale image), and when a PNG under
docs/images is neither made here nor listed in NOT_MADE with the reason.

  /usr/bin/python3 scripts/make_doc_figures.py              # redraw into docs/images
  /usr/bin/python3 scripts/make_doc_figures.py --out DIR    # redraw into DIR (same layout)
  /usr/bin/python3 scripts/make_doc_figures.py --check      # exit 1 when a committed PNG is stale
  /usr/bin/python3 scripts/make_doc_figures.py --collect quick_sweep=SWEEP_DIR
        couette=RUN_DIR le_mu_i=SWEEP_DIR cohesion=DIR snapshot=RUN_DIR dissipation=SWEEP_DIR
                                                            # refresh docs/data from fresh outputs

Deterministic: Agg backend, fixed fonts (wetdem_plot.style), PNGs without metadata.
"""
import argparse
import csv
import json
import os
import shutil
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PY = os.path.join(ROOT, "python")
DATA = os.path.join(ROOT, "docs", "data")
IMAGES = os.path.join(ROOT, "docs", "images")
os.environ["MPLBACKEND"] = "Agg"
sys.path.insert(0, PY)

# PNGs under docs/images that this script does not draw, and why (the test requires every
# other PNG to be drawn here)
NOT_MADE = {}  # none: every figure's data is kept

QUICK = os.path.join(DATA, "quick_sweep")
SWEEP_FIGS = ["fig3_pressure_cycles", "fig4_ediss_vs_pcf", "fig5_ebb_el_vs_pcf", "fig6_alpha", "fig7_d2min_vs_pcf",
              "fig_budget_channels"]
# drawn here once their data is collected (--collect quick_sweep=DIR after `wetdem sweep
# examples/quick_sweep.toml --jobs 2 --out DIR`, ≈ 6 min on 2 free cores); until then the
# check reports them as pending, not as current
PENDING = {f"reproduction/{n}.png": "docs/data/quick_sweep" for n in SWEEP_FIGS}
COUETTE = os.path.join(DATA, "couette_timeseries.csv")
LE = os.path.join(DATA, "lees_edwards.json")


def _sweep_figures(outdir):
    """The quick sweep's figures (wetdem plot's code) from docs/data/quick_sweep."""
    import plot_paper as PP
    from wetdem_plot import figures as FIG
    from wetdem_plot.data import Sweep
    if not os.path.isfile(os.path.join(QUICK, "sweep.csv")):
        return {}
    tmp = tempfile.mkdtemp(prefix="wetdem_docfig_")
    try:
        ctx = FIG.Context(tmp, formats=("png",), log=lambda s: None)
        sweep = Sweep(QUICK)
        t = sweep.complete()
        PP.plot_sweep_subset(sweep, t, ctx, set(SWEEP_FIGS), None)
        out = {}
        for name in SWEEP_FIGS:
            src = os.path.join(tmp, name + ".png")
            if os.path.exists(src):
                dst = os.path.join(outdir, "reproduction", name + ".png")
                os.makedirs(os.path.dirname(dst), exist_ok=True)
                shutil.move(src, dst)
                out["reproduction/" + name + ".png"] = dst
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


PAPER_WET = os.path.join(DATA, "paper_wet")
SHEAR_RATE = os.path.join(DATA, "shear_rate")
MODEL_STUDY = os.path.join(DATA, "model_study")
# the model study's figures in the docs: (variant, wetdem plot's figure) -> the PNG
MODEL_FIGS = {("distance_net", "fig5_ebb_el_vs_pcf"): "reproduction/model_study_fig5_distance_net.png",
              ("distance_net", "fig6_alpha"): "reproduction/model_study_fig6_distance_net.png",
              ("paper", "fig6_alpha"): "reproduction/model_study_fig6_paper.png"}
PENDING.update({"reproduction/fig3_paper_protocol_wet.png": "docs/data/paper_wet",
                "reproduction/fig_shear_rate.png": "docs/data/shear_rate"})
PENDING.update({rel: "docs/data/model_study" for rel in MODEL_FIGS.values()})


def _draw_into(outdir, draw):
    """draw(ctx) with a Context on a temporary folder; {name: png path} of what it drew,
    moved into outdir under the names the caller gives (draw returns [(name, rel)])."""
    from wetdem_plot import figures as FIG
    tmp = tempfile.mkdtemp(prefix="wetdem_docfig_")
    try:
        ctx = FIG.Context(tmp, formats=("png",), log=lambda s: None)
        out = {}
        for name, rel in draw(ctx):
            src = os.path.join(tmp, name + ".png")
            if os.path.exists(src):
                dst = os.path.join(outdir, rel)
                os.makedirs(os.path.dirname(dst), exist_ok=True)
                shutil.move(src, dst)
                out[rel] = dst
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _paper_wet(outdir):
    """Fig. 3 of the paper's full protocol (wetdem plot of one run)."""
    import plot_paper as PP
    if not os.path.isfile(os.path.join(PAPER_WET, "cycles.csv")):
        return {}

    def draw(ctx):
        from wetdem_plot.data import Run
        run = Run(PAPER_WET)
        from wetdem_plot import figures as FIG
        FIG.fig3_pressure_cycles(run, ctx, PP.run_label(run))
        return [("fig3_pressure_cycles", "reproduction/fig3_paper_protocol_wet.png")]
    return _draw_into(outdir, draw)


def _shear_rate(outdir):
    """The shear-rate study's figure (wetdem plot of examples/shear_rate_sweep.toml)."""
    import plot_paper as PP
    from wetdem_plot import figures as FIG
    from wetdem_plot.data import Sweep
    if not os.path.isfile(os.path.join(SHEAR_RATE, "sweep.csv")):
        return {}

    def draw(ctx):
        sweep = Sweep(SHEAR_RATE)
        FIG.fig_shear_rate(PP.pooled_table(sweep, sweep.complete(), ctx), ctx)
        return [("fig_shear_rate", "reproduction/fig_shear_rate.png")]
    return _draw_into(outdir, draw)


def _model_study(outdir):
    """Fig. 5 and 6 of two readings of the model study (wetdem plot draws them per variant)."""
    import numpy as np
    import plot_paper as PP
    from wetdem_plot.data import Sweep
    if not os.path.isfile(os.path.join(MODEL_STUDY, "sweep.csv")):
        return {}

    def draw(ctx):
        from wetdem_plot import figures as FIG
        sweep = Sweep(MODEL_STUDY)
        t = sweep.complete()
        out = []
        for (variant, fig), rel in MODEL_FIGS.items():
            sub = FIG.Context(os.path.join(ctx.outdir, f"{variant}"), ctx.totals, ctx.formats, ctx.log)
            st = t.where(np.array([str(v) == variant for v in t["variant"]]))
            PP.plot_sweep_subset(sweep, st, sub, {fig}, None)
            out.append((f"{variant}/{fig}", rel))
        return out
    return _draw_into(outdir, draw)


def _couette(outdir):
    import group_forces_plot as GF
    from wetdem_plot import style as ST
    if not os.path.isfile(COUETTE):
        return {}
    with open(COUETTE) as f:
        rows = list(csv.DictReader(f))
    t = {k: [float(r[k]) for r in rows] for k in GF.COLUMNS}
    dst = os.path.join(outdir, "experiments", "couette_forces.png")
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    ST.save(GF.figure(t), dst)
    return {"experiments/couette_forces.png": dst}


def _json_figure(outdir, src, rel, figure):
    """The figure `figure(result)` of a kept JSON result `src`, saved as outdir/rel."""
    from wetdem_plot import style as ST
    if not os.path.isfile(src):
        return {}
    with open(src) as f:
        res = json.load(f)
    dst = os.path.join(outdir, rel)
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    ST.save(figure(res), dst)
    return {rel: dst}


def _lees_edwards(outdir):
    import lees_edwards_plot as LEP
    return _json_figure(outdir, LE, "experiments/lees_edwards.png", LEP.figure)


COHESION = os.path.join(DATA, "cohesion.json")


def _cohesion(outdir):
    """python/cohesion.py's figure from its cohesion.json (the rest states of 24 short
    compression runs and the quick sweep's E_l and E_bb)."""
    import cohesion as CO
    return _json_figure(outdir, COHESION, "reproduction/cohesion.png", CO.figure)


# pictures of one snapshot (wetdem render): docs/data/snapshots/NAME/ holds the run's
# config.toml, summary.json, cycles.csv, step and phase of timeseries.csv,
# snapshots/index.csv (that snapshot's row) and its two .vtp files gzipped; unpacked into a temporary NAME/ (the picture names the run by its folder)
# NAME: (the picture, render's options, which snapshot of the run --collect keeps)
PICTURES = {
    "couette": ("experiments/couette_picture.png", [], "last"),  # wetdem render couette --out ...
    "default_run": ("default_run.png", ["--dpi", "130", "--palette"], "last"),  # docs/visualization.md
    # a finished run's pack placed in a fresh cell (shear_cell.packing), at step 0: docs/extend.md
    "packing_cell": ("experiments/packing_cell.png", ["--dpi", "130", "--palette"], "first"),
}
SNAPSHOTS = os.path.join(DATA, "snapshots")
PENDING.update({rel: f"docs/data/snapshots/{name}" for name, (rel, _, _) in PICTURES.items()})


def _pictures(outdir):
    import gzip
    import render
    out = {}
    for name, (rel, args, _) in PICTURES.items():
        src = os.path.join(SNAPSHOTS, name)
        if not os.path.isdir(src):
            continue
        with tempfile.TemporaryDirectory(prefix="wetdem_docfig_") as tmp:
            run = os.path.join(tmp, name)
            for d, _, files in os.walk(src):
                for f in files:
                    rin = os.path.relpath(os.path.join(d, f), src)
                    dst = os.path.join(run, rin[:-3] if rin.endswith(".gz") else rin)
                    os.makedirs(os.path.dirname(dst), exist_ok=True)
                    opener = gzip.open if rin.endswith(".gz") else open
                    with opener(os.path.join(d, f), "rb") as fi, open(dst, "wb") as fo:
                        fo.write(fi.read())
            dst = os.path.join(outdir, rel)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            import contextlib
            import io
            import matplotlib
            # what `wetdem render` draws: matplotlib's defaults, not the rcParams the plots set
            with contextlib.redirect_stdout(io.StringIO()), matplotlib.rc_context():
                matplotlib.rcdefaults()
                matplotlib.use("Agg")
                rc = render.main([run, "--out", dst] + args)
            if rc != 0:
                raise RuntimeError(f"render of {name} failed ({rc})")
        out[rel] = dst
    return out


# docs/dissipation.md: examples/dissipation_sweep.toml (wet/dry × P_init 0.06, 0.4, seed 1):
# the measured cycles' rows of each run's profiles.csv (fig_loss_profiles, wetdem plot's
# code) and the last two snapshots of the wet run at 0.06 (the loss-rate map, wetdem render)
DISS = os.path.join(DATA, "dissipation_sweep")
DISS_PROFILES = "dissipation/loss_profiles.png"
DISS_RUN = "run_0000_p_init=0.06_enabled=true_seed=1"
PICTURES["dissipation_wet_p0.06"] = ("dissipation/loss_rate_map.png", ["--field", "dissipation", "--dpi", "130", "--palette"],
                               "last2")
PENDING.update({DISS_PROFILES: "docs/data/dissipation_sweep",
                "dissipation/loss_rate_map.png": "docs/data/snapshots/dissipation_wet_p0.06"})
PROFILE_COLUMNS = ["cycle", "phase", "bin", "y_lo", "y", "area", "e_damp_n", "e_damp_t", "e_slip", "e_bb"]


def _dissipation_profiles(outdir):
    """Loss per channel across the cell (wetdem_plot.event_figures.fig_loss_profiles)."""
    from wetdem_plot import event_figures as EF
    from wetdem_plot import figures as FIG
    from wetdem_plot.data import Sweep
    if not os.path.isfile(os.path.join(DISS, "sweep.csv")):
        return {}
    with tempfile.TemporaryDirectory(prefix="wetdem_docfig_") as tmp:
        ctx = FIG.Context(tmp, formats=("png",), log=lambda s: None)
        sweep = Sweep(DISS)
        if not EF.fig_loss_profiles(EF.profile_groups(sweep, sweep.complete()), ctx):
            raise RuntimeError(f"fig_loss_profiles from {DISS} was not drawn")
        dst = os.path.join(outdir, DISS_PROFILES)
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.move(os.path.join(tmp, "fig_loss_profiles.png"), dst)
    return {DISS_PROFILES: dst}


MAKERS = [_sweep_figures, _couette, _lees_edwards, _cohesion, _pictures, _dissipation_profiles, _paper_wet,
          _shear_rate, _model_study]


def make_all(outdir):
    """{relative png path: written file} for every figure whose data is in docs/data."""
    import matplotlib.pyplot as plt
    out = {}
    for mk in MAKERS:
        out.update(mk(outdir))
        plt.close("all")
    return out


def pixels(path):
    """The PNG's pixels (compression and metadata do not count)."""
    import matplotlib.image as mpimg
    return mpimg.imread(path)


def same_image(a, b):
    import numpy as np
    pa, pb = pixels(a), pixels(b)
    return pa.shape == pb.shape and np.array_equal(pa, pb)


def committed_pngs():
    out = []
    for d, _, files in os.walk(IMAGES):
        for f in files:
            if f.endswith(".png"):
                out.append(os.path.relpath(os.path.join(d, f), IMAGES).replace(os.sep, "/"))
    return sorted(out)


def check():
    """Problems: stale, missing or unaccounted-for PNGs ([] when all is well)."""
    problems = []
    with tempfile.TemporaryDirectory(prefix="wetdem_docfig_check_") as tmp:
        made = make_all(tmp)
        for rel, p in sorted(made.items()):
            ref = os.path.join(IMAGES, rel)
            if not os.path.exists(ref):
                problems.append(f"{rel}: drawn from docs/data but not committed under docs/images")
            elif not same_image(ref, p):
                problems.append(f"{rel}: stale (the committed PNG differs from what the code draws from docs/data; "
                                f"run /usr/bin/python3 scripts/make_doc_figures.py)")
        for rel in committed_pngs():
            if rel in PENDING and rel not in made and not os.path.exists(os.path.join(ROOT, PENDING[rel])):
                continue  # pending(): its data is not collected yet
            if rel not in made and rel not in NOT_MADE:
                problems.append(f"{rel}: not drawn by scripts/make_doc_figures.py and not listed in its NOT_MADE")
        for rel in NOT_MADE:
            if rel in made:
                problems.append(f"{rel}: listed in NOT_MADE but drawn")
    return problems


def pending():
    """The PNGs whose data is not collected yet: {png: the docs/data path it needs}."""
    return {rel: d for rel, d in PENDING.items() if not os.path.exists(os.path.join(ROOT, d))}


# ------------------------------------------------------------------ collecting docs/data

def _short(v, digits):
    try:
        x = float(v)
    except ValueError:
        return v
    return v if digits is None or not x == x or x in (float("inf"), float("-inf")) else f"{x:.{digits}g}"


def _copy_csv(src, dst, columns=None, every=1, digits=None, where=None):
    """src CSV into dst, keeping `columns` (all when None), every `every`-th row (and the
    last), numbers to `digits` significant digits (all when None) and, with where =
    (column, value), only the rows whose column is value."""
    with open(src) as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    if where is not None:
        body = [r for r in body if r[head.index(where[0])] == where[1]]
    idx = list(range(len(head))) if columns is None else [head.index(c) for c in columns]
    keep = [r for k, r in enumerate(body) if k % every == 0 or k == len(body) - 1]
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    with open(dst, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow([head[i] for i in idx])
        for r in keep:
            w.writerow([_short(r[i], digits) for i in idx])


def _copy_config(src, dst):
    """A resolved config.toml without its comment lines (the first line, which wetdem
    and git version wrote it, kept): the values alone, a fifth of the size."""
    with open(src) as f:
        lines = f.read().splitlines()
    keep = lines[:1] + [x for x in lines[1:] if x.strip() and not x.lstrip().startswith("#")]
    with open(dst, "w") as f:
        f.write("\n".join(keep) + "\n")


def _copy_rows(src, dst, column, value):
    """src CSV into dst, only the rows whose `column` is `value`."""
    with open(src) as f:
        rows = list(csv.reader(f))
    k = rows[0].index(column)
    with open(dst, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(rows[0])
        w.writerows(r for r in rows[1:] if r[k] == value)


def collect_quick_sweep(src):
    """sweep.csv and what each figure reads from the runs: summary.json and cycles.csv of
    every run (the seed pooling), config.toml (without its comments), the measured
    cycles' rows of alpha_bins.csv of the wet runs at the lowest and highest P_init
    (Fig. 6), and step + p_cf of the timeseries of the run Fig. 3 shows."""
    import plot_paper as PP
    from wetdem_plot.data import Sweep
    if os.path.isdir(QUICK):
        shutil.rmtree(QUICK)
    os.makedirs(QUICK)
    shutil.copy(os.path.join(src, "sweep.csv"), QUICK)
    sweep = Sweep(src)
    t = sweep.complete()
    fig3 = PP.choose_fig3_run(sweep, None)
    fig3_dir = fig3[0].name if isinstance(fig3, tuple) else None
    fig6 = {r.name for _, _, runs in PP.fig6_groups(sweep, t) for r in runs}
    for d in t["dir"]:
        s, o = os.path.join(src, d), os.path.join(QUICK, d)
        os.makedirs(o)
        for f in ("summary.json", "cycles.csv"):
            shutil.copy(os.path.join(s, f), o)
        _copy_config(os.path.join(s, "config.toml"), os.path.join(o, "config.toml"))
        if d in fig6:
            _copy_rows(os.path.join(s, "alpha_bins.csv"), os.path.join(o, "alpha_bins.csv"), "phase", "measure")
        if d == fig3_dir:
            _copy_csv(os.path.join(s, "timeseries.csv"), os.path.join(o, "timeseries.csv"), ["step", "p_cf"],
                      digits=6)


def _copy_runs(src, dst, files=("cycles.csv",), extra=None):
    """sweep.csv and `files` of every complete run of sweep `src` into `dst` (emptied
    first; a folder this script made: it holds a sweep.csv or does not exist), and for the
    runs in `extra` (dir -> True) also summary.json, config.toml without its comments and
    the measured cycles' rows of alpha_bins.csv."""
    from wetdem_plot.data import Sweep
    if os.path.isdir(dst):
        if not os.path.isfile(os.path.join(dst, "sweep.csv")):
            raise SystemExit(f"{dst}: not a folder this script made (no sweep.csv); not emptied")
        shutil.rmtree(dst)
    os.makedirs(dst)
    shutil.copy(os.path.join(src, "sweep.csv"), dst)
    for d in Sweep(src).complete()["dir"]:
        s, o = os.path.join(src, d), os.path.join(dst, d)
        os.makedirs(o)
        for f in files:
            shutil.copy(os.path.join(s, f), o)
        if extra and d in extra:
            shutil.copy(os.path.join(s, "summary.json"), o)
            _copy_config(os.path.join(s, "config.toml"), os.path.join(o, "config.toml"))
            _copy_rows(os.path.join(s, "alpha_bins.csv"), os.path.join(o, "alpha_bins.csv"), "phase", "measure")


def collect_shear_rate(src):
    """sweep.csv and cycles.csv of every run (what the pooled points read)."""
    _copy_runs(src, SHEAR_RATE)


def collect_model_study(src):
    """Into the study's kept tables (docs/data/model_study, written by python/model_study.py
    --keep: sweep.csv, cycles.csv and summary.json of every run), the measured cycles' rows of
    alpha_bins.csv of the runs Fig. 6 of MODEL_FIGS' readings shows (wetdem plot's Fig. 6 reads
    every cycle)."""
    import numpy as np
    import plot_paper as PP
    from wetdem_plot.data import Sweep
    if not os.path.isfile(os.path.join(MODEL_STUDY, "KEPT")):
        raise SystemExit(f"{MODEL_STUDY}: keep the study's tables first: /usr/bin/python3 python/model_study.py "
                         f"{src} --keep {MODEL_STUDY}")
    sweep = Sweep(src)
    t = sweep.complete()
    for variant in {v for (v, fig) in MODEL_FIGS if fig == "fig6_alpha"}:
        st = t.where(np.array([str(v) == variant for v in t["variant"]]))
        for _, _, runs in PP.fig6_groups(sweep, st):
            for r in runs:
                _copy_rows(os.path.join(src, r.name, "alpha_bins.csv"),
                           os.path.join(MODEL_STUDY, r.name, "alpha_bins.csv"), "phase", "measure")


def collect_paper_wet(src):
    """cycles.csv, summary.json, config.toml (no comments) and step + p_cf of every 4th
    timeseries row (Δt = 400 τc) of the full-protocol run."""
    if os.path.isdir(PAPER_WET):
        shutil.rmtree(PAPER_WET)
    os.makedirs(PAPER_WET)
    for f in ("cycles.csv", "summary.json"):
        shutil.copy(os.path.join(src, f), PAPER_WET)
    _copy_config(os.path.join(src, "config.toml"), os.path.join(PAPER_WET, "config.toml"))
    _copy_csv(os.path.join(src, "timeseries.csv"), os.path.join(PAPER_WET, "timeseries.csv"), ["step", "p_cf"],
              every=4, digits=6)


def collect_couette(src):
    import group_forces_plot as GF
    _copy_csv(os.path.join(src, "timeseries.csv"), COUETTE, GF.COLUMNS, every=2, digits=6)


def collect_le(src):
    import lees_edwards_plot as LEP
    res = LEP.compute(src)
    os.makedirs(DATA, exist_ok=True)
    with open(LE, "w") as f:
        json.dump(res, f, indent=1)
        f.write("\n")


def collect_snapshot(src, name=None):
    """The last snapshot of a run (the first for PICTURES' "first"; the last two for
    "last2", the earlier one's particles only: what a loss rate needs) and what render reads
    besides into docs/data/snapshots/NAME, NAME the run folder's name (one of PICTURES)."""
    import gzip
    name = name or os.path.basename(os.path.normpath(src))
    if name not in PICTURES:
        raise SystemExit(f"--collect snapshot={src}: the folder's name must be one of {', '.join(PICTURES)}")
    o = os.path.join(SNAPSHOTS, name)
    if os.path.isdir(o):
        shutil.rmtree(o)
    os.makedirs(os.path.join(o, "snapshots"))
    for f in ("config.toml", "summary.json", "cycles.csv"):
        if os.path.exists(os.path.join(src, f)):
            shutil.copy(os.path.join(src, f), o)
    if os.path.exists(os.path.join(src, "timeseries.csv")):  # the phase of a step (the picture's heading)
        _copy_csv(os.path.join(src, "timeseries.csv"), os.path.join(o, "timeseries.csv"), ["step", "phase"])
    with open(os.path.join(src, "snapshots", "index.csv")) as f:
        rows = f.read().splitlines()
    which = PICTURES[name][2]
    keep = [rows[1]] if which == "first" else (_last_regular_pair(rows[1:]) if which == "last2" else [rows[-1]])
    with open(os.path.join(o, "snapshots", "index.csv"), "w") as f:
        f.write("\n".join([rows[0]] + keep) + "\n")
    for k, row in enumerate(keep):
        last = k == len(keep) - 1
        for j, rel in enumerate(row.split(",")[2:4] if last else row.split(",")[2:3]):
            with open(os.path.join(src, rel), "rb") as fi:
                data = fi.read()
            if which == "last2":  # the loss-rate map: what render reads, the earlier one's shares only
                data = _strip_vtp(data, RENDER_POINT if last else SHARES_POINT, RENDER_CELL if j else ())
            with gzip.GzipFile(os.path.join(o, rel + ".gz"), "wb", mtime=0) as fo:
                fo.write(data)
    if which == "last2":  # gzipped too (unpacked by _pictures like the .vtp files)
        for f in ("timeseries.csv", "cycles.csv", "config.toml", "summary.json"):
            with open(os.path.join(o, f), "rb") as fi, gzip.GzipFile(os.path.join(o, f + ".gz"), "wb", mtime=0) as fo:
                fo.write(fi.read())
            os.remove(os.path.join(o, f))


def _last_regular_pair(rows):
    """The last two index.csv rows output.snapshot_every apart (the commonest step
    difference): not the run's final snapshot, which follows the last regular one after
    whatever steps were left, so that the rate is over the usual interval."""
    steps = [int(r.split(",")[0]) for r in rows]
    diffs = [b - a for a, b in zip(steps, steps[1:])]
    regular = max(set(diffs), key=diffs.count)
    k = max(i for i, d in enumerate(diffs) if d == regular)
    return rows[k:k + 2]


# what `wetdem render --field dissipation` reads of the kept snapshots (the map's data is
# stripped to these arrays: less than half the size)
RENDER_POINT = ("id", "group", "wall", "radius", "fn_norm", "d_damp_n", "d_damp_t", "d_slip", "d_bb")
RENDER_CELL = ("contact", "bridge", "fn")
SHARES_POINT = ("id", "group", "d_damp_n", "d_damp_t", "d_slip", "d_bb")


def _strip_vtp(vtp, point, cell=()):
    """A .vtp with only the named point and cell data arrays (points, lines and field
    data kept)."""
    import xml.etree.ElementTree as ET
    root = ET.fromstring(vtp)
    for tag, keep in (("PointData", point), ("CellData", cell)):
        for pd in root.iter(tag):
            for el in list(pd):
                if el.get("Name") not in keep:
                    pd.remove(el)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def collect_cohesion(src):
    """cohesion.json of `python/cohesion.py --out DIR` (what its figure draws)."""
    os.makedirs(DATA, exist_ok=True)
    shutil.copy(os.path.join(src, "cohesion.json"), COHESION)


def collect_dissipation(src):
    """examples/dissipation_sweep.toml's outputs: sweep.csv; per run summary.json, config.toml
    (no comments) and the measured cycles' rows of profiles.csv (the columns the figure
    reads, 6 significant digits); the last two snapshots of the wet run at P_init = 0.06."""
    if os.path.isdir(DISS):
        shutil.rmtree(DISS)
    os.makedirs(DISS)
    shutil.copy(os.path.join(src, "sweep.csv"), DISS)
    from wetdem_plot.data import Sweep
    for d in Sweep(src).complete()["dir"]:
        s, o = os.path.join(src, d), os.path.join(DISS, d)
        os.makedirs(o)
        shutil.copy(os.path.join(s, "summary.json"), o)
        _copy_config(os.path.join(s, "config.toml"), os.path.join(o, "config.toml"))
        _copy_csv(os.path.join(s, "profiles.csv"), os.path.join(o, "profiles.csv"), PROFILE_COLUMNS, digits=4,
                  where=("phase", "measure"))
    collect_snapshot(os.path.join(src, DISS_RUN), "dissipation_wet_p0.06")


COLLECT = {"quick_sweep": collect_quick_sweep, "couette": collect_couette, "le_mu_i": collect_le,
           "cohesion": collect_cohesion, "snapshot": collect_snapshot, "dissipation": collect_dissipation,
           "paper_wet": collect_paper_wet, "shear_rate": collect_shear_rate, "model_study": collect_model_study}


def main(argv=None):
    ap = argparse.ArgumentParser(prog="make_doc_figures.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", help="write the figures here (default docs/images)")
    ap.add_argument("--check", action="store_true", help="compare with the committed PNGs; exit 1 when stale")
    ap.add_argument("--collect", nargs="+", metavar="KIND=DIR", help=f"refresh docs/data ({', '.join(COLLECT)})")
    a = ap.parse_args(argv)
    if a.collect:
        for item in a.collect:
            kind, _, d = item.partition("=")
            if kind not in COLLECT or not os.path.isdir(d):
                ap.error(f"--collect {item}: KIND one of {', '.join(COLLECT)}, DIR an output directory")
            COLLECT[kind](d)
            print(f"collected {kind} from {d}")
    if a.check:
        problems = check()
        for p in problems:
            print(p, file=sys.stderr)
        for rel, d in sorted(pending().items()):
            print(f"pending: {rel} (its data, {d}, is not collected yet)")
        print("make_doc_figures: " + ("stale or unaccounted figures" if problems else "every drawn figure is current"))
        return 1 if problems else 0
    for rel, p in sorted(make_all(a.out or IMAGES).items()):
        print(f"wrote {os.path.relpath(p)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
