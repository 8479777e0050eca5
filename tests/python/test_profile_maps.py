#!/usr/bin/env python3
"""The profiles' maps and α-bin profiles read back with python/wetdem (docs/outputs.md,
"maps/ and maps.pvd", "profiles_alpha.csv").

- Run.maps() lists one map per cycle (maps.pvd), arrays shaped (ny, nx) with ny =
  profiles.bins and nx = profiles.map_bins_x; each loss map summed over its cells is the
  cycle's total in cycles.csv (1e-9 relative); phi in [0, 2), vx NaN only where phi = 0;
- Run.profiles_alpha summed over the height bins is alpha_bins.csv per branch and α bin;
- Run.profiles is profiles.csv.

Run by CTest with WETDEM_BINARY and PYTHONPATH.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

import wetdem

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
SHORT = ["--set", "protocol.period=100", "--set", "protocol.servo_max_cycles=1", "--set", "protocol.fixed_max_cycles=1",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=60", "--set", "shear_cell.lx=20",
         "--set", "shear_cell.ly=10", "--set", "output.every=500", "--set", "output.profiles=true",
         "--set", "profiles.alpha=true", "--set", "profiles.map=true", "--set", "profiles.map_bins_x=30"]


def close(a, b):
    return abs(a - b) <= 1e-9 * abs(b)


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_maps_")
    out = os.path.join(tmp, "run")
    r = subprocess.run([BIN, "run", "-q", "--out", out] + SHORT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    run = wetdem.read_run(out)
    cyc, maps = run.cycles, run.maps()
    assert len(maps) == len(cyc) == 3, (len(maps), len(cyc))
    for m, (_, row) in zip(maps, cyc.iterrows()):
        assert m["cycle"] == row["cycle"]
        assert m["e_bb"].shape == (24, 30) and m["x"].shape == (30,) and m["y"].shape == (24,)
        for ch in wetdem._readers.MAP_CHANNELS:
            assert close(m[ch].sum(), row[ch]), (ch, m[ch].sum(), row[ch])
        assert (m["phi"] >= 0).all() and (m["phi"] < 2).all()
        assert (np.isnan(m["vx"]) == (m["phi"] == 0)).all()
        assert m["n_samples"] > 0
    pa, ab = run.profiles_alpha, run.alpha_bins
    g = pa.groupby(["cycle", "branch", "alpha_bin"]).sum(numeric_only=True)
    n = 0
    for _, b in ab[ab.branch != "all"].iterrows():
        s = g.loc[(b["cycle"], b["branch"], b["bin"])]
        assert close(s["e_bb"], b["e_bb"]) and close(s["n_ruptured"], b["n_ruptured"])
        assert close(s["e_damp_n"] + s["e_damp_t"] + s["e_slip"], b["e_l_direct"])
        n += 1
    assert n == 3 * 2 * 9, n
    assert len(run.profiles) == 3 * 24
    shutil.rmtree(tmp)
    print("ok: maps and α-bin profiles sum to cycles.csv and alpha_bins.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
