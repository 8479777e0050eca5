#!/usr/bin/env python3
"""The snapshots open in ParaView's reader and say what final_state.csv says.

Why: the .vtp files are meant for ParaView; reading them back with VTK's own
vtkXMLPolyDataReader (Debian's python3-vtk9) is the check that ParaView can, and
comparing the last snapshot (written at the final step) with final_state.csv by id
checks every field and that the text carries full precision. Two runs: a short shear
cell (walls, bridges, D²min, LAMMPS dump too) and a tiny periodic particles scenario
(a pair across the periodic boundary, two d = 4 disks whose centres are 3.9 apart).

Run by CTest with WETDEM_BINARY set; exits non-zero on the first failed check.
"""
import csv
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:  # the check is about VTK's reader: without it there is nothing to test
    print("SKIP: python3-vtk9 is not installed")
    sys.exit(0)

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
GROUPS = {"system": 0, "fixed": 1, "driven": 2}
SHEAR = ["--set", "protocol.period=200", "--set", "protocol.servo_min_cycles=0", "--set", "protocol.servo_max_cycles=0",
         "--set", "protocol.fixed_min_cycles=0", "--set", "protocol.fixed_max_cycles=0",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=100",
         "--set", "output.snapshot_every=2000", "--set", "output.snapshot_format=both"]
PARTICLES_CSV = """x,y,vx,vy,omega,d,group
-4.52,0,0,0,0,1.0,system
4.5,0,0,0.01,0,1.0,system
-0.5,0.1,0.02,0,0,1.0,system
0.45,0,-0.02,0,0.01,0.9,system
1.5,-1.5,0,0,0,1.0,fixed
-1.9,4,0,0,0,4.0,system
2.0,4,0,0,0,4.0,system
"""
PERIODIC = ["--set", "scenario.type=particles", "--set", "time.t_end=2", "--set", "output.snapshot_every=50",
            "--set", "domain.periodic_x=true", "--set", "domain.xlo=-5", "--set", "domain.xhi=5"]


def run(out, args):
    t0 = time.time()
    r = subprocess.run([BIN, "run", "--out", out, "-q"] + args, capture_output=True, text=True)
    assert r.returncode == 0, f"wetdem run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    print(f"  run {os.path.basename(out)}: {time.time() - t0:.1f} s")


def close(a, b, what, rel=1e-12):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shapes {a.shape} vs {b.shape}"
    err = np.abs(a - b) / np.maximum(1.0, np.abs(b))
    assert np.all(err <= rel), f"{what}: largest relative difference {err.max():.3g} (at {int(np.argmax(err))})"


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    assert r.GetErrorCode() == 0, f"{path}: vtkXMLPolyDataReader error {r.GetErrorCode()}"
    pd = r.GetOutput()
    assert pd is not None and pd.GetNumberOfPoints() > 0, f"{path}: no points read"
    return pd


def arrays(data):
    return {data.GetArrayName(k): vtk_to_numpy(data.GetArray(k)) for k in range(data.GetNumberOfArrays())}


def field(pd):
    fd = pd.GetFieldData()
    return {fd.GetArrayName(k): vtk_to_numpy(fd.GetArray(k)).item() for k in range(fd.GetNumberOfArrays())}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check_run(out, shear, snapshot_every):
    index = read_csv(os.path.join(out, "snapshots", "index.csv"))
    final = read_csv(os.path.join(out, "final_state.csv"))
    summary = json.load(open(os.path.join(out, "summary.json")))
    ts = read_csv(os.path.join(out, "timeseries.csv"))
    n = len(final)
    last_step = int(summary["steps"])

    # ---- index.csv: every snapshot_every steps, from 0, plus the final step
    steps = [int(r["step"]) for r in index]
    assert steps[0] == 0 and steps[-1] == last_step, f"index steps {steps[0]} … {steps[-1]}, run ended at {last_step}"
    assert all(b > a for a, b in zip(steps, steps[1:])), "index.csv steps do not increase"
    assert all(s % snapshot_every == 0 for s in steps[:-1]), "a snapshot off the snapshot_every grid"
    files = sorted(f for f in os.listdir(os.path.join(out, "snapshots")) if re.fullmatch(r"particles_\d{6}\.vtp", f))
    assert len(files) == len(index), f"{len(files)} particles_*.vtp files, {len(index)} index rows"

    # ---- the .pvd collections list every snapshot, in increasing time, with the file's time
    for kind in ("particles", "contacts"):
        ds = list(ET.parse(os.path.join(out, f"{kind}.pvd")).getroot().iter("DataSet"))
        assert len(ds) == len(index), f"{kind}.pvd lists {len(ds)} datasets for {len(index)} snapshots"
        times = [float(d.get("timestep")) for d in ds]
        assert all(b > a for a, b in zip(times, times[1:])), f"{kind}.pvd timesteps do not increase"
        for d, row in zip(ds, index):
            assert d.get("file") == row[kind], f"{kind}.pvd: {d.get('file')} vs index {row[kind]}"
            path = os.path.join(out, d.get("file"))
            assert os.path.exists(path), f"{path} listed but missing"
            f = field(read_vtp(path))
            close(f["TimeValue"], float(d.get("timestep")), f"{path}: TimeValue vs the .pvd timestep")
            if kind == "particles":
                assert int(f["step"]) == int(row["step"]), f"{path}: step {f['step']} vs index {row['step']}"

    # ---- the last particles snapshot against final_state.csv, by id
    pd = read_vtp(os.path.join(out, index[-1]["particles"]))
    assert pd.GetNumberOfPoints() == n, f"{pd.GetNumberOfPoints()} points, {n} particles in final_state.csv"
    assert pd.GetNumberOfVerts() == n, "one vertex per particle expected (ParaView draws points from verts)"
    pa = arrays(pd.GetPointData())
    for name in ("id", "radius", "velocity", "omega", "group", "wall", "fn_total", "fn_norm", "n_contacts",
                 "n_bridges", "d2min"):
        assert name in pa, f"point array '{name}' missing (have {sorted(pa)})"
    pts = vtk_to_numpy(pd.GetPoints().GetData()).astype(float)
    ids = pa["id"].astype(int)
    assert sorted(ids.tolist()) == list(range(n)), "ids are not 0 … n-1"
    order = np.argsort(ids)
    col = {k: np.array([float(r[k]) for r in final]) for k in ("x", "y", "vx", "vy", "omega", "d")}
    assert [int(r["id"]) for r in final] == list(range(n)), "final_state.csv not sorted by id"
    close(pts[order, 0], col["x"], "x")
    close(pts[order, 1], col["y"], "y")
    assert np.all(pts[:, 2] == 0), "z is not 0"
    close(pa["radius"][order], 0.5 * col["d"], "radius = d/2")
    close(pa["velocity"][order, 0], col["vx"], "vx")
    close(pa["velocity"][order, 1], col["vy"], "vy")
    assert np.all(pa["velocity"][:, 2] == 0), "vz is not 0"
    close(pa["omega"][order], col["omega"], "omega")
    group = pa["group"].astype(int)
    assert np.array_equal(group[order], [GROUPS[r["group"]] for r in final]), "group differs from final_state.csv"
    sysm = group == 0

    f = field(pd)
    assert int(f["step"]) == last_step, f"last snapshot at step {f['step']}, run ended at {last_step}"
    close(f["TimeValue"], float(summary["t"]), "TimeValue vs summary t")
    assert ts and int(ts[-1]["step"]) == last_step
    close(f["alpha_deg"], float(ts[-1]["alpha"]), "alpha_deg vs timeseries alpha", rel=1e-9)
    close(f["cycle"], float(ts[-1]["cycle"]), "cycle vs timeseries cycle")

    fn_total, fn_norm = pa["fn_total"], pa["fn_norm"]
    assert np.all(fn_total >= 0) and np.all(np.isfinite(fn_total)), "fn_total negative or not finite"
    mean = fn_total[sysm].mean()
    assert mean > 0, "no contact force on the system particles"
    close(fn_norm[sysm].mean(), 1.0, "mean of fn_norm over system particles", rel=1e-9)
    close(fn_norm, fn_total / mean, "fn_norm = fn_total / mean", rel=1e-9)

    d2 = pa["d2min"]
    assert np.all(np.isnan(d2[~sysm])), "d2min of wall particles should be NaN"
    if shear:
        assert np.all(np.isfinite(d2[sysm])) and np.all(d2[sysm] >= 0), "d2min of system particles not finite ≥ 0"
        assert d2[sysm].max() > 0, "d2min is zero everywhere"

    # ---- the contact network
    cd = read_vtp(os.path.join(out, index[-1]["contacts"]))
    assert cd.GetNumberOfPoints() == n, "contacts file: one point per particle expected"
    close(vtk_to_numpy(cd.GetPoints().GetData()), pts, "contacts file points = particle positions")
    m = cd.GetNumberOfCells()
    assert m == cd.GetNumberOfLines() and m > 0, f"{m} cells, {cd.GetNumberOfLines()} lines"
    conn = vtk_to_numpy(cd.GetLines().GetConnectivityArray()).astype(int)
    offs = vtk_to_numpy(cd.GetLines().GetOffsetsArray()).astype(int)
    assert np.array_equal(np.diff(offs), np.full(m, 2)), "a line with other than 2 points"
    ends = conn.reshape(-1, 2)
    assert ends.min() >= 0 and ends.max() < n, "a line endpoint is not a valid point id"
    assert np.all(ends[:, 0] != ends[:, 1]), "a line from a particle to itself"
    ca = arrays(cd.GetCellData())
    for name in ("fn", "ft", "fcap", "contact", "bridge", "id_i", "id_j"):
        assert name in ca and len(ca[name]) == m, f"cell array '{name}' missing or of wrong length"
    contact, bridge = ca["contact"].astype(int), ca["bridge"].astype(int)
    assert set(np.unique(contact)) <= {0, 1} and set(np.unique(bridge)) <= {0, 1}, "flags not 0/1"
    assert np.all(contact | bridge), "a line that is neither contact nor bridge"
    assert np.array_equal(ca["id_i"], ids[ends[:, 0]]) and np.array_equal(ca["id_j"], ids[ends[:, 1]]), \
        "id_i/id_j do not match the line endpoints"
    r = pa["radius"]
    dist = np.hypot(*(pts[ends[:, 0], :2] - pts[ends[:, 1], :2]).T)
    rsum = r[ends[:, 0]] + r[ends[:, 1]]
    c, b = contact == 1, bridge == 1
    assert np.all(dist[c] <= rsum[c] * (1 + 1e-12)), "a 'contact' line between disks that do not touch"
    assert np.all(dist[b & ~c] > rsum[b & ~c] * (1 - 1e-12)), "a bridge-only line between touching disks"
    assert np.all(ca["fcap"][b] > 0) and np.all(ca["fcap"][~b] == 0), "fcap must be > 0 exactly on bridges"
    assert np.all(ca["fn"][~c] == 0) and np.all(ca["ft"][~c] == 0), "contact force on a non-contact line"
    # per-particle sums against the lines (a pair across a periodic boundary has no line)
    nc = np.bincount(ends[c].ravel(), minlength=n)
    nb = np.bincount(ends[b].ravel(), minlength=n)
    ft_sum = np.bincount(ends[c].ravel(), weights=np.repeat(np.abs(ca["fn"][c]), 2), minlength=n)
    if shear:
        assert b.any() and (b & ~c).any(), "a wet shear run should have bridges, some without contact"
        assert np.array_equal(nc, pa["n_contacts"]), "n_contacts differs from the contact lines"
        assert np.array_equal(nb, pa["n_bridges"]), "n_bridges differs from the bridge lines"
        close(ft_sum, fn_total, "fn_total = Σ|fn| of the contact lines", rel=1e-9)
        assert np.all(pa["wall"][sysm] == -1) and np.all(pa["wall"][~sysm] >= 0), "wall index"
    else:
        assert np.all(nc <= pa["n_contacts"]) and np.all(nb <= pa["n_bridges"])
        assert np.all(np.abs(pts[ends[:, 0], 0] - pts[ends[:, 1], 0]) < 5.0), "a line across the periodic box"
        missing = pa["n_contacts"] - nc
        assert missing.sum() == 2, f"expected exactly one contact across the periodic boundary, found {missing.sum() / 2}"
        assert set(ids[missing > 0]) == {0, 1}, "the periodic pair should be particles 0 and 1"
        big = (np.minimum(ca["id_i"], ca["id_j"]) == 5) & (np.maximum(ca["id_i"], ca["id_j"]) == 6)
        assert big.sum() == 1 and contact[big][0] == 1, "the contact of the two d = 4 disks (3.9 apart) is missing"

    # ---- the LAMMPS dump (shear run: format 'both')
    dump = os.path.join(out, "snapshots", "dump.lammpstrj")
    if shear:
        check_dump(dump, steps, n, final, pa, ids)
    return pd


def check_dump(path, steps, n, final, pa, ids):
    cols = "id type x y z vx vy vz radius omegaz fn_total fn_norm n_contacts n_bridges d2min".split()
    lines = open(path).read().splitlines()
    frames, k = [], 0
    while k < len(lines):
        assert lines[k] == "ITEM: TIMESTEP", f"dump line {k + 1}: '{lines[k]}'"
        step = int(lines[k + 1])
        assert lines[k + 2] == "ITEM: NUMBER OF ATOMS"
        natoms = int(lines[k + 3])
        assert lines[k + 4].startswith("ITEM: BOX BOUNDS") and len(lines[k + 4].split()) == 6, lines[k + 4]
        for j in range(3):
            lo, hi = map(float, lines[k + 5 + j].split())
            assert hi > lo, f"dump box bounds {lo} {hi}"
        assert lines[k + 8].split()[2:] == cols, f"dump ATOMS columns: {lines[k + 8]}"
        rows = [l.split() for l in lines[k + 9:k + 9 + natoms]]
        assert all(len(r) == len(cols) for r in rows), "a dump row with a wrong number of columns"
        frames.append((step, natoms, rows))
        k += 9 + natoms
    assert [f[0] for f in frames] == steps, "dump TIMESTEPs differ from the snapshot steps"
    assert all(f[1] == n for f in frames), "dump atom count differs from the particle count"
    rows = frames[-1][2]
    a = np.array([[float(v) for v in r] for r in rows])
    o = np.argsort(a[:, 0])
    a = a[o]
    assert np.array_equal(a[:, 0], np.arange(1, n + 1)), "dump ids are not 1 … n"
    col = {key: np.array([float(r[key]) for r in final]) for key in ("x", "y", "vx", "vy", "omega", "d")}
    close(a[:, 2], col["x"], "dump x")
    close(a[:, 3], col["y"], "dump y")
    close(a[:, 5], col["vx"], "dump vx")
    close(a[:, 6], col["vy"], "dump vy")
    close(a[:, 8], 0.5 * col["d"], "dump radius")
    close(a[:, 9], col["omega"], "dump omegaz")
    assert np.array_equal(a[:, 1].astype(int), [GROUPS[r["group"]] + 1 for r in final]), "dump type = group + 1"
    order = np.argsort(ids)
    close(a[:, 10], pa["fn_total"][order], "dump fn_total = vtp fn_total")
    assert np.array_equal(a[:, 12], pa["n_contacts"][order]) and np.array_equal(a[:, 13], pa["n_bridges"][order])
    d2v, d2d = pa["d2min"][order], a[:, 14]
    assert np.array_equal(np.isnan(d2v), np.isnan(d2d)), "dump d2min NaNs differ from the vtp"
    close(d2d[~np.isnan(d2d)], d2v[~np.isnan(d2v)], "dump d2min")


def main():
    t0 = time.time()
    with tempfile.TemporaryDirectory(prefix="wetdem_vtk_") as tmp:
        out = os.path.join(tmp, "shear")
        run(out, SHEAR)
        check_run(out, shear=True, snapshot_every=2000)
        print("  shear cell snapshots: ok")

        pcsv = os.path.join(tmp, "p.csv")
        with open(pcsv, "w") as f:
            f.write(PARTICLES_CSV)
        out = os.path.join(tmp, "periodic")
        run(out, PERIODIC + ["--set", f"particles.file={pcsv}"])
        check_run(out, shear=False, snapshot_every=50)
        print("  periodic particles snapshots: ok")
    print(f"test_vtk_snapshot: ok ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
