#!/usr/bin/env python3
"""The pictures of where the energy goes (docs/dissipation.md), on a tiny sweep.

  - `wetdem render DIR --field dissipation` draws a PNG (and a movie) of a run written with
    output.dissipation = true; the loss rate it colours by is the difference of the two
    snapshots' shares (matched by particle id) over their time difference, and the
    cumulative share over t for the first snapshot; a run without the shares exits 2 with a
    message naming output.dissipation (no traceback); the default field is unchanged;
  - `wetdem plot SWEEP` draws fig_loss_profiles and the five event figures from a sweep
    with profiles.csv and events.csv (2 pressures × wet/dry × 2 seeds, bridges formed at a
    distance so that the short runs have ruptures), and skips each with its reason when
    the data is missing (the files removed); a run directory draws its own;
  - the numbers behind fig_ruptures_vs_pcf and fig_wall_share_vs_pcf (fits.json) are
    recomputed here from events.csv, cycles.csv and final_state.csv with pandas.
Run by CTest with WETDEM_BINARY (skipped without it).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
PYDIR = os.path.join(SRC, "python")
RENDER = os.path.join(PYDIR, "render.py")
PLOT = os.path.join(PYDIR, "plot_paper.py")
PY = "/usr/bin/python3"
NEW = ["fig_loss_profiles", "fig_bridge_lifetimes", "fig_ruptures_vs_pcf", "fig_wall_share_vs_pcf", "fig_reformation",
       "fig_estimator_interval"]
SWEEP = """[sweep]
seeds = [1, 2]
[set]
"shear_cell.lx" = 12.0
"shear_cell.ly" = 8.0
"protocol.period" = 300.0
"protocol.compress_max_time" = 100.0
"protocol.servo_min_cycles" = 1
"protocol.servo_max_cycles" = 1
"protocol.fixed_min_cycles" = 1
"protocol.fixed_max_cycles" = 1
"protocol.measure_cycles" = 2
"capillary.formation" = "distance"
"output.profiles" = true
"output.dissipation" = true
"output.snapshot_every" = 7500
[grid]
"protocol.p_init" = [0.06, 0.4]
"capillary.enabled" = [true, false]
"""


def env():
    e = dict(os.environ)
    e.pop("DISPLAY", None)
    e["MPLBACKEND"] = "Agg"
    return e


def sh(cmd, expect=0):
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True, env=env())
    assert r.returncode == expect, f"{' '.join(cmd)}: exit {r.returncode}, expected {expect}\n{r.stdout}\n{r.stderr}"
    print(f"  {' '.join(os.path.basename(c) if k < 2 else c for k, c in enumerate(cmd))}: {time.time() - t0:.1f} s")
    return r


def check_png(path, min_bytes=5_000):
    import matplotlib.image as mpimg
    assert os.path.exists(path), f"{path} was not written"
    assert os.path.getsize(path) > min_bytes, f"{path}: only {os.path.getsize(path)} bytes"
    px = np.round(mpimg.imread(path)[:, :, :3] * 255).astype(int)
    assert px.std() > 20, f"{path}: nearly blank"
    return px


def check_render(tmp, sweep):
    sys.path.insert(0, PYDIR)
    from wetdem_render import fields, movie
    from wetdem_render.runfiles import Run
    wet = os.path.join(sweep, "run_0000_p_init=0.06_enabled=true_seed=1")
    run = Run(wet)
    # the rate: this snapshot's shares minus the previous one's, by id, over Δt
    s1, s0 = run.snapshot("last"), run.snapshots[-2]
    p1, p0 = movie.load(s1)[0], movie.load(s0)[0]
    rate, how = fields.loss_rate(run, s1, p1, "total")
    cols = ["d_damp_n", "d_damp_t", "d_slip", "d_bb"]
    before = dict(zip(p0["point"]["id"].astype(int), sum(p0["point"][c] for c in cols)))
    dt = p1["field"]["TimeValue"] - p0["field"]["TimeValue"]
    direct = np.array([(v - before[i]) / dt for i, v in zip(p1["point"]["id"].astype(int),
                                                            sum(p1["point"][c] for c in cols))])
    assert np.allclose(rate, direct, rtol=1e-12, atol=0), "loss rate is not Δshare/Δt"
    assert "last snapshot" in how and (rate > 0).mean() > 0.5, (how, (rate > 0).mean())
    # the first snapshot: the cumulative share over t (at t = 0: none)
    sn = run.snapshots[0]
    pn = movie.load(sn)[0]
    r0, how0 = fields.loss_rate(run, sn, pn, "bb")
    if sn["t"] > 0:
        assert np.allclose(r0, pn["point"]["d_bb"] / sn["t"], rtol=1e-12, atol=0) and "first snapshot" in how0
    else:
        assert not np.any(r0) and "first snapshot" in how0, how0
    # the picture, through the wetdem command; a channel; the default field unchanged
    out = sh([os.environ["WETDEM_BINARY"], "render", wet, "--field", "dissipation"])
    png = os.path.join(wet, "render", f"snapshot_{s1['index']:06d}_dissipation_total.png")
    assert png in out.stdout or os.path.exists(png), out.stdout
    px = check_png(png, 20_000)
    chroma = px.max(axis=2) - px.min(axis=2)
    assert (chroma > 60).mean() > 0.05, "too few coloured disks"
    png_bb = os.path.join(tmp, "bb.png")
    sh([PY, RENDER, wet, "--field", "dissipation", "--channel", "slip", "--vmin", "1e-9", "--vmax", "1e-5",
        "--out", png_bb, "--dpi", "60"])
    check_png(png_bb)
    sh([PY, RENDER, wet, "--out", os.path.join(tmp, "fn.png"), "--dpi", "60"])
    r = sh([PY, RENDER, wet, "--field", "dissipation", "--vmin", "1", "--vmax", "0.1"], expect=2)
    assert "vmin" in r.stderr and "Traceback" not in r.stderr, r.stderr
    r = sh([PY, RENDER, wet, "--help"])
    assert "--field" in r.stdout and "--channel" in r.stdout and "dissipation" in r.stdout
    if shutil.which("ffmpeg"):
        mp4 = os.path.join(tmp, "d.mp4")
        sh([PY, RENDER, wet, "movie", "--field", "dissipation", "--out", mp4, "--dpi", "40"])
        assert os.path.getsize(mp4) > 2_000
    # no shares: exit 2, naming the key
    pcsv = os.path.join(tmp, "p.csv")
    with open(pcsv, "w") as f:
        f.write("x,y,vx,vy,omega,d,group\n0,0,0.1,0,0,1,system\n1.02,0,-0.1,0,0,1.1,system\n")
    nod = os.path.join(tmp, "nodiss")
    sh([os.environ["WETDEM_BINARY"], "run", "--out", nod, "-q", "--set", "scenario.type=particles", "--set",
        f"particles.file={pcsv}", "--set", "time.t_end=2", "--set", "output.snapshot_every=50"])
    r = sh([PY, RENDER, nod, "--field", "dissipation"], expect=2)
    assert "output.dissipation" in r.stderr and "Traceback" not in r.stderr, r.stderr


def direct_event_points(sweep):
    """{p_init: (mean ruptures per particle per cycle, mean walls' share)} of the wet runs,
    from the files with pandas (means over the seeds)."""
    import pandas as pd
    out = {}
    t = pd.read_csv(os.path.join(sweep, "sweep.csv"))
    for p, g in t[t["capillary.enabled"].astype(str).str.lower() == "true"].groupby("protocol.p_init"):
        rates, shares = [], []
        for d in g["dir"]:
            d = os.path.join(sweep, d)
            cyc = pd.read_csv(os.path.join(d, "cycles.csv"))
            m = cyc[cyc["phase"] == "measure"]
            ev = pd.read_csv(os.path.join(d, "events.csv"))
            fs = pd.read_csv(os.path.join(d, "final_state.csv"))
            s0, s1 = m["start_step"].min(), m["end_step"].max()
            rup = ev[(ev["kind"] == "rupture") & (ev["step"] > s0) & (ev["step"] <= s1)]
            assert len(rup) == m["n_ruptured"].sum()
            rates.append(len(rup) / (fs["group"] == "system").sum() / len(m))
            shares.append(rup.loc[rup["wall"] == 1, "energy"].sum() / rup["energy"].sum())
        out[float(p)] = (np.mean(rates), np.mean(shares))
    return out


def check_plots(tmp, sweep):
    figs = os.path.join(tmp, "figs")
    r = sh([PY, PLOT, sweep, "--out", figs, "--formats", "png", "--only", ",".join(NEW)])
    for name in NEW:
        check_png(os.path.join(figs, name + ".png"))
    with open(os.path.join(figs, "fits.json")) as f:
        fits = json.load(f)
    with open(os.path.join(figs, "captions.md")) as f:
        caps = f.read()
    assert all(f"**{n}.**" in caps for n in NEW), "a caption is missing"
    direct = direct_event_points(sweep)
    for name, k in (("fig_ruptures_vs_pcf", 0), ("fig_wall_share_vs_pcf", 1)):
        pts = fits[name]["points"]
        assert len(pts) == len(direct), (name, pts)
        for pt, (p, want) in zip(pts, sorted(direct.items())):
            assert abs(pt["y"] - want[k]) <= 1e-12 * max(1.0, abs(want[k])), (name, p, pt["y"], want[k])
            assert pt["runs"] == 2 and pt["source"] == "seeds" and pt["ye"] >= 0, pt
        print(f"    {name}: " + ", ".join(f"{p['y']:.4g} ± {p['ye']:.2g}" for p in pts) + " (= direct)")
    prof = fits["fig_loss_profiles"]
    assert set(prof) == {"wet p_init=0.06", "dry p_init=0.06", "wet p_init=0.4", "dry p_init=0.4"}, prof.keys()
    est = fits["fig_estimator_interval"]
    for key, rec in est.items():
        assert 0.9 <= rec["recovered_1step"] <= 1.0 and rec["recovered_T72"] <= rec["recovered_1step"] + 1e-12, rec
    # the data missing: each figure skipped with the reason, none drawn
    bare = os.path.join(tmp, "bare")
    shutil.copytree(sweep, bare, ignore=shutil.ignore_patterns("snapshots", "events.csv", "profiles.csv", "render"))
    figs2 = os.path.join(tmp, "figs2")
    r = sh([PY, PLOT, bare, "--out", figs2, "--formats", "png", "--only", ",".join(NEW)], expect=1)
    for name in NEW:
        assert f"skip {name}:" in r.stdout, (name, r.stdout)
        assert not os.path.exists(os.path.join(figs2, name + ".png")), name
    assert "output.profiles" in r.stdout and "events.csv" in r.stdout, r.stdout
    # a run directory: its own profile and event figures
    figs3 = os.path.join(tmp, "figs3")
    run = os.path.join(sweep, "run_0004_p_init=0.4_enabled=true_seed=1")
    sh([PY, PLOT, run, "--out", figs3, "--formats", "png", "--only", ",".join(NEW)])
    for name in ("fig_loss_profiles", "fig_bridge_lifetimes", "fig_reformation", "fig_estimator_interval"):
        check_png(os.path.join(figs3, name + ".png"))
    assert not os.path.exists(os.path.join(figs3, "fig_ruptures_vs_pcf.png"))


def main():
    exe = os.environ.get("WETDEM_BINARY")
    if not exe:
        print("skip: WETDEM_BINARY not set")
        return 77
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="wetdem_dpic_") as tmp:
        sw = os.path.join(tmp, "s.toml")
        with open(sw, "w") as f:
            f.write(SWEEP)
        sweep = os.path.join(tmp, "sweep")
        sh([exe, "sweep", sw, "--jobs", "2", "--out", sweep, "-q"])
        check_render(tmp, sweep)
        check_plots(tmp, sweep)
    print(f"test_dissipation_pictures: ok ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
