#!/usr/bin/env python3
"""Each scenario's files have only its own columns and units, its own observables and its
own figures (issue 30, item 1), and a user's run that hits a phase limit warns (item 6).

Short runs of the shear cell, a Lees–Edwards box and the particles scenario (with and
without an area for the stress) through the CLI (WETDEM_BINARY; skipped without it):
  - no column of timeseries.csv, cycles.csv or alpha_bins.csv is NaN in every row;
  - summary.json["units"] names a unit for every column of every file, and
    wetdem.read_run puts them into each DataFrame's attrs["units"];
  - Lees–Edwards: cycles.csv has mu_eff, shear_rate, inertial_number, cohesion_number and
    strain, summary.json's measure.per_cycle their mean ± standard error, the end-of-run
    table prints them and not P_cf;
  - `wetdem plot` draws le_strain for Lees–Edwards (no fig3/fig6), particles_energies for
    particles, each with data;
  - the shear cell run, whose phases stop at their limits, prints WARNING (not NOTE).
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
PYDIR = os.environ.get("WETDEM_PYTHON_DIR", os.path.join(SRC, "python"))
sys.path.insert(0, PYDIR)

SHEAR = ["shear_cell.lx=10", "shear_cell.ly=6", "protocol.period=100", "protocol.compress_max_time=100",
         "protocol.servo_min_cycles=1", "protocol.servo_max_cycles=1", "protocol.fixed_min_cycles=1",
         "protocol.fixed_max_cycles=1", "protocol.measure_cycles=2", "output.every=200"]
LE = ["scenario.type=\"lees_edwards\"", "lees_edwards.n_particles=64", "lees_edwards.shear_rate=0.01",
      "lees_edwards.window=0.1", "lees_edwards.settle_cycles=0", "lees_edwards.measure_cycles=3",
      "lees_edwards.compress_max_time=100", "capillary.enabled=false", "output.every=200"]


def run(exe, out, config=None, sets=()):
    cmd = [exe, "run"] + ([config] if config else []) + ["--out", out]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, f"{cmd}: {r.returncode}\n{r.stderr[-3000:]}"
    return r.stderr


def check_columns_and_units(d):
    import wetdem
    run = wetdem.read_run(d)
    units = run.summary["units"]
    for name in ("timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv"):
        df = getattr(run, name.split(".")[0])
        if df is None:
            assert name in ("cycles.csv", "alpha_bins.csv"), f"{d}: no {name}"
            continue
        assert len(df) > 0, f"{d}/{name} has no rows"
        if name != "final_state.csv":
            for c in df.columns:
                if df[c].dtype.kind == "f":
                    assert df[c].notna().any(), f"{d}/{name}: column {c} is NaN in every row"
        assert set(units[name]) == set(df.columns), (name, sorted(set(units[name]) ^ set(df.columns)))
        assert df.attrs["units"] == units[name], name
    return run


def main():
    exe = os.environ.get("WETDEM_BINARY")
    if not exe:
        print("skip: WETDEM_BINARY not set")
        return 77
    root = tempfile.mkdtemp(prefix="wetdem_test_scen_out_")
    try:
        # shear cell: walls and stress, no box columns; its short phases stop at their limits
        sc = os.path.join(root, "sc")
        err = run(exe, sc, sets=SHEAR)
        assert "WARNING: phase" in err and "NOTE: phase" not in err, err[-2000:]
        r = check_columns_and_units(sc)
        assert "p_cf" in r.timeseries and "mu_eff" not in r.timeseries and "strain" not in r.cycles
        assert r.timeseries.attrs["units"]["p_cf"] == "pressure" and r.timeseries.attrs["units"]["gap"] == "d̄"

        # Lees–Edwards: box columns, no walls; its observables with errors
        le = os.path.join(root, "le")
        err = run(exe, le, sets=LE)
        assert "P_cf" not in err, err[-2000:]
        for label in ("mu_eff", "shear rate", "strain"):
            assert f"  {label} " in err, (label, err[-2000:])
        r = check_columns_and_units(le)
        assert "p_cf" not in r.timeseries and "top_y" not in r.timeseries and "gap" not in r.cycles
        m = r.cycles[r.cycles["phase"] == "measure"]
        assert len(m) == 3, r.cycles
        for c in ("mu_eff", "shear_rate", "inertial_number", "cohesion_number", "strain"):
            assert m[c].notna().all(), (c, m[c])
        assert abs(m["mu_eff"] - (-m["sxy"] / m["syy"])).max() < 1e-12
        assert (m["strain"].diff().dropna() > 0).all()
        pc = r.summary["measure"]["per_cycle"]
        for c in ("mu_eff", "inertial_number", "shear_rate", "cohesion_number", "strain", "syy"):
            assert math.isfinite(pc[c]["mean"]) and math.isfinite(pc[c]["stderr"]), (c, pc[c])
        assert "p_cf" not in pc
        assert abs(pc["mu_eff"]["mean"] - m["mu_eff"].mean()) < 1e-12
        assert r.cycles.attrs["units"]["shear_rate"] == "1/τc"

        # particles: an open box (no stress) and the Couette cell (periodic x with an area)
        two = os.path.join(root, "two")
        run(exe, two, os.path.join(SRC, "examples", "two_disks.toml"))
        r = check_columns_and_units(two)
        assert "sxx" not in r.timeseries and "p_cf" not in r.timeseries and "strain" not in r.timeseries
        cou = os.path.join(root, "cou")
        run(exe, cou, os.path.join(SRC, "examples", "couette.toml"), ["time.t_end=20", "output.every=20"])
        r = check_columns_and_units(cou)
        assert "sxx" in r.timeseries and "p_cf" not in r.timeseries

        # wetdem plot: each scenario's own figures, never another's
        env = dict(os.environ, WETDEM_PYTHON_DIR=PYDIR)
        for d, want, never in ((le, "le_strain", ("fig3_pressure_cycles", "fig6_alpha")),
                               (two, "particles_energies", ("fig3_pressure_cycles", "fig6_alpha", "le_strain"))):
            p = subprocess.run([exe, "plot", d], capture_output=True, text=True, env=env)
            assert p.returncode == 0, p.stderr + p.stdout
            figs = os.listdir(os.path.join(d, "figures"))
            assert f"{want}.png" in figs and os.path.getsize(os.path.join(d, "figures", f"{want}.png")) > 5000, figs
            for n in never:
                assert f"{n}.png" not in figs, figs
        keep = os.environ.get("WETDEM_KEEP_FIGURES")
        if keep:
            os.makedirs(keep, exist_ok=True)
            shutil.copy(os.path.join(le, "figures", "le_strain.png"), keep)
            shutil.copy(os.path.join(two, "figures", "particles_energies.png"), keep)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print("test_scenario_outputs: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
