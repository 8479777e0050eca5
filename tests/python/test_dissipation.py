#!/usr/bin/env python3
"""output.dissipation (docs/outputs.md, "Each particle's share of the losses"), read back.

- final_state.csv's d_damp_n, d_damp_t, d_slip, d_bb sum (walls included) to the last
  timeseries.csv row's e_damp_n, e_damp_t, e_slip, e_bb to 1e-9 relative;
- the last snapshot has them, equal to final_state.csv: the particles' .vtp (base64, exact
  bits), the LAMMPS dump, trajectory.h5 (h5py) and trajectory.gsd (gsd.hoomd log);
- the contact tables (contacts_*.csv, the .dump) have each contact's d_damp_n, d_damp_t,
  d_slip, none negative in the dashpot channels;
- the Python views: .particles has them (read-only) and .contacts its own losses when on,
  neither when off; a run without the output has none of these columns anywhere.

Run by CTest with WETDEM_BINARY and PYTHONPATH; exits 77 when a part is missing (HDF5 build,
h5py, gsd, the compiled module) after checking what it can.
"""
import base64
import csv
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile

import numpy as np

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
SHORT = ["--set", "protocol.period=100", "--set", "protocol.servo_max_cycles=1", "--set", "protocol.fixed_max_cycles=1",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=60", "--set", "shear_cell.lx=20",
         "--set", "shear_cell.ly=10", "--set", "output.every=500", "--set", "output.snapshot_format=both",
         "--set", "output.vtk_encoding=base64"]
CH = ["d_damp_n", "d_damp_t", "d_slip", "d_bb"]
LEDGER = ["e_damp_n", "e_damp_t", "e_slip", "e_bb"]


def run(out, extra):
    r = subprocess.run([BIN, "run", "-q", "--out", out] + SHORT + extra, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def table(path, sep=","):
    with open(path) as f:
        rows = list(csv.reader(f, delimiter=sep))
    return rows[0], rows[1:]


def final_state(out):
    head, rows = table(os.path.join(out, "final_state.csv"))
    return head, {int(r[0]): {h: r[k] for k, h in enumerate(head)} for r in rows}


def vtp_arrays(path):
    text = open(path).read()
    got = {}
    for m in re.finditer(r'<DataArray type="Float64" Name="(\w+)" NumberOfComponents="1" format="binary">\s*(\S+)\s*',
                         text):
        raw = base64.b64decode(m.group(2))
        n = struct.unpack("<I", raw[:4])[0] // 8
        got[m.group(1)] = np.frombuffer(raw[4:4 + 8 * n], dtype="<f8")
    ids = re.search(r'Name="id" NumberOfComponents="1" format="binary">\s*(\S+)', text)
    raw = base64.b64decode(ids.group(1))
    got["id"] = np.frombuffer(raw[4:], dtype="<i4")
    return got


def check_on(out):
    head, fs = final_state(out)
    assert head[-4:] == CH, head
    ts_head, ts = table(os.path.join(out, "timeseries.csv"))
    last = dict(zip(ts_head, ts[-1]))
    for c, e in zip(CH, LEDGER):
        tot = sum(float(r[c]) for r in fs.values())
        led = float(last[e])
        assert abs(tot - led) <= 1e-9 * abs(led), (c, tot, led)
        assert led != 0 or c == "d_bb", (c, led)
    print("final_state.csv: Σ shares = the ledger's channels (1e-9)")
    snaps = sorted(f for f in os.listdir(os.path.join(out, "snapshots")) if f.startswith("particles_"))
    v = vtp_arrays(os.path.join(out, "snapshots", snaps[-1]))
    for c in CH:
        for k, i in enumerate(v["id"]):
            assert v[c][k] == float(fs[int(i)][c]), (c, i)
    print(f"{snaps[-1]}: the shares, bit for bit those of final_state.csv")
    dump = open(os.path.join(out, "snapshots", "dump.lammpstrj")).read().split("ITEM: TIMESTEP\n")[-1].splitlines()
    atoms = next(k for k, l in enumerate(dump) if l.startswith("ITEM: ATOMS"))
    names = dump[atoms].split()[2:]
    assert names[-4:] == CH, names
    for line in dump[atoms + 1:]:
        f = line.split()
        for c in CH:
            assert float(f[names.index(c)]) == float(fs[int(f[0]) - 1][c]), c
    print("dump.lammpstrj: the shares of final_state.csv")
    cts = sorted(f for f in os.listdir(os.path.join(out, "snapshots")) if f.startswith("contacts_") and f.endswith(".csv"))
    chead, crows = table(os.path.join(out, "snapshots", cts[-1]))
    assert chead[-3:] == CH[:3], chead
    assert crows, "no contacts"
    for r in crows:
        assert float(r[chead.index("d_damp_n")]) >= 0 and float(r[chead.index("d_damp_t")]) >= 0, r
    assert any(float(r[chead.index("d_damp_n")]) > 0 for r in crows)
    dl = open(os.path.join(out, "snapshots", cts[-1].replace(".csv", ".dump"))).read().splitlines()
    bonds = next(l for l in dl if l.startswith("ITEM: BONDS"))
    assert bonds.split()[-3:] == CH[:3], bonds
    print(f"{cts[-1]} and its .dump: each contact's own losses")
    return fs


def check_trajectories(out, fs):
    skipped = []
    try:
        import h5py
        with h5py.File(os.path.join(out, "trajectory.h5"), "r") as f:
            for c in CH:
                g = f["particles/all/" + c]
                assert g["value"].attrs["unit"] == b"m_bar d_bar+2 tau_c-2" or \
                    g["value"].attrs["unit"] == "m_bar d_bar+2 tau_c-2", g["value"].attrs["unit"]
                last = g["value"][-1]
                assert len(g["step"]) == len(f["particles/all/position/step"])
                for i in range(len(last)):
                    assert last[i] == float(fs[i][c]), (c, i)
        print("trajectory.h5: the shares of the last frame are final_state.csv's")
    except ImportError:
        skipped.append("h5py")
    try:
        import gsd.hoomd
        t = gsd.hoomd.open(os.path.join(out, "trajectory.gsd"), "rb")
        fr = t[len(t) - 1]
        for c in CH:
            v = fr.log["particles/" + c]
            for i in range(len(v)):
                assert v[i] == float(fs[i][c]), (c, i)
        print("trajectory.gsd: the shares of the last frame are final_state.csv's")
    except ImportError:
        skipped.append("gsd")
    return skipped


def check_off(out):
    head, _ = final_state(out)
    assert not any(c in head for c in CH), head
    chead, _ = table(os.path.join(out, "snapshots", "contacts_000000.csv"))
    assert not any(c in chead for c in CH), chead
    assert b"own_d_damp_n" not in open(os.path.join(out, "checkpoint.bin"), "rb").read()
    assert "d_damp_n" not in open(os.path.join(out, "snapshots", "dump.lammpstrj")).read()
    print("off: no share column in final_state.csv, the contact table, the dump; no checkpoint section")


def check_python():
    try:
        import wetdem
    except ImportError:
        return ["the wetdem module"]
    if not wetdem.have_extension:
        return ["the compiled module"]
    over = {"protocol.compress_max_time": 60.0, "shear_cell.lx": 20, "shear_cell.ly": 10}
    on = wetdem.Simulation(overrides=dict(over, **{"output.dissipation": True}))
    off = wetdem.Simulation(overrides=dict(over))
    on.step(1500)
    off.step(1500)
    p, q = on.particles, off.particles
    led = on.ledger
    for c, e in zip(CH, LEDGER):
        assert c in p and c not in q, c
        assert not p[c].flags.writeable
        assert abs(p[c].sum() - led[e]) <= 1e-9 * abs(led[e]) + 1e-300, (c, p[c].sum(), led[e])
    ct = on.contacts
    for c in CH[:3]:
        assert c in ct and c not in off.contacts and len(ct[c]) == len(ct["i"]), c
    assert "d_bb" not in ct
    assert on.state_hash == off.state_hash
    print("Python: .particles has the shares (read-only, Σ = ledger), .contacts the own losses; off: neither")
    return []


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_diss_")
    try:
        have_h5 = subprocess.run([BIN, "run", "--out", os.path.join(tmp, "probe"), "-q", "--set", "output.h5md=true",
                                  "--set", "time.t_end=0.02"], capture_output=True).returncode == 0
        on = os.path.join(tmp, "on")
        run(on, ["--set", "output.dissipation=true", "--set", "output.snapshot_every=1500", "--set", "output.gsd=true"] +
            (["--set", "output.h5md=true"] if have_h5 else []))
        fs = check_on(on)
        skipped = check_trajectories(on, fs) + ([] if have_h5 else ["HDF5 in this build"])
        off = os.path.join(tmp, "off")
        run(off, ["--set", "output.snapshot_every=1500"])
        check_off(off)
        skipped += check_python()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if skipped:
        print("SKIP (after the checks above): missing " + ", ".join(skipped))
        return 77
    print("dissipation outputs: all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
