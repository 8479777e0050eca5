#!/usr/bin/env python3
"""OUT/trajectory.h5 (output.h5md = true) follows the H5MD 1.1 specification, read with h5py.

Why: H5MD readers find the data by the spec's names and shapes. Checked against the spec
(https://www.nongnu.org/h5md/h5md.html and its units module): h5md/version = [1, 1],
author and creator; particles/all/box with `dimension` a scalar integer attribute (2) and
`boundary` two strings; every time-dependent element (position, velocity, force, spin,
box/edges, observables/*) a group with step, time and value of one length; a `unit`
attribute on every value with a dimension, on time and on diameter; the ledger and stored
energies under observables/, whose values at each step equal timeseries.csv's row of that
step; the last position frame equal to final_state.csv.

Run by CTest with WETDEM_BINARY set; exits 77 (skipped) when this wetdem was built without
HDF5 or h5py is missing.
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np

try:
    import h5py
except ImportError:
    print("SKIP: python3-h5py is not installed")
    sys.exit(77)

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
SHORT = ["--set", "protocol.period=200", "--set", "protocol.servo_min_cycles=0", "--set", "protocol.servo_max_cycles=0",
         "--set", "protocol.fixed_min_cycles=0", "--set", "protocol.fixed_max_cycles=0",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=100",
         "--set", "output.snapshot_every=500", "--set", "output.every=500", "--set", "output.h5md=true"]


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def element(f, path, unit=True):
    g = f[path]
    assert isinstance(g, h5py.Group), f"{path}: a time-dependent element is a group"
    step, time, value = g["step"], g["time"], g["value"]
    assert step.ndim == 1 and time.ndim == 1 and len(step) == len(time) == value.shape[0], \
        f"{path}: step {step.shape}, time {time.shape}, value {value.shape}"
    assert np.issubdtype(step.dtype, np.integer) and np.issubdtype(time.dtype, np.floating), path
    assert "unit" in time.attrs, f"{path}/time has no unit"
    if unit:
        assert "unit" in value.attrs and text(value.attrs["unit"]), f"{path}/value has no unit"
    return g


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        r = subprocess.run([BIN, "run", "--out", out, "-q"] + SHORT, capture_output=True, text=True)
        if r.returncode == 2 and "without HDF5" in r.stderr:
            print("SKIP: this wetdem was built without HDF5")
            sys.exit(77)
        assert r.returncode == 0, r.stderr
        ts = {int(row["step"]): row for row in read_csv(os.path.join(out, "timeseries.csv"))}
        index = read_csv(os.path.join(out, "snapshots", "index.csv"))
        final = read_csv(os.path.join(out, "final_state.csv"))
        with h5py.File(os.path.join(out, "trajectory.h5"), "r") as f:
            h = f["h5md"]
            assert list(h.attrs["version"]) == [1, 1]
            assert "name" in h["author"].attrs and text(h["creator"].attrs["name"]) == "wetdem" and "version" in h["creator"].attrs
            assert "units" in h["modules"] and "system" in h["modules/units"].attrs
            box = f["particles/all/box"]
            dim = box.attrs["dimension"]
            assert np.ndim(dim) == 0 and int(dim) == 2, f"box/dimension must be a scalar: {dim!r}"
            bnd = [text(b) for b in box.attrs["boundary"]]
            assert len(bnd) == 2 and set(bnd) <= {"periodic", "none"}, bnd
            assert text(box["edges/value"].attrs["unit"]) == "d_bar"
            T = len(index)
            for name, shape, unit in (("position", (2,), "d_bar"), ("velocity", (2,), "d_bar tau_c-1"),
                                      ("force", (2,), "m_bar d_bar tau_c-2"), ("spin", (), "tau_c-1"),
                                      ("box/edges", (2,), "d_bar")):
                g = element(f, "particles/all/" + name)
                assert text(g["value"].attrs["unit"]) == unit, (name, g["value"].attrs["unit"])
                assert g["value"].shape[0] == T, (name, g["value"].shape, T)
                if name != "box/edges":
                    assert g["value"].shape[2:] == shape, (name, g["value"].shape)
            assert text(f["particles/all/position/time"].attrs["unit"]) == "tau_c"
            assert text(f["particles/all/diameter"].attrs["unit"]) == "d_bar"
            steps = f["particles/all/position/step"][:]
            assert [int(s) for s in steps] == [int(row["step"]) for row in index]
            obs = f["observables"]
            names = set(obs)
            assert {"e_kin", "e_w", "e_bb", "e_slip", "e_damp_n", "e_el_n", "e_cap", "e_l_balance"} <= names, sorted(names)
            compared = 0
            for name in sorted(names):
                g = element(f, "observables/" + name)
                assert text(g["value"].attrs["unit"]) == "m_bar d_bar+2 tau_c-2", (name, g["value"].attrs["unit"])
                assert g["value"].shape == (T,), (name, g["value"].shape)
                for s, t, v in zip(g["step"][:], g["time"][:], g["value"][:]):
                    if int(s) in ts:
                        row = ts[int(s)]
                        assert float(t) == float(row["t"]), (name, s, t, row["t"])
                        want = float(row[name])
                        assert v == want or (np.isnan(v) and np.isnan(want)), f"{name} at step {s}: {v} vs timeseries.csv {want}"
                        compared += 1
            assert compared > 10, compared
            pos = f["particles/all/position/value"][-1]
            for row in final:
                i = int(row["id"])
                assert pos[i, 0] == float(row["x"]) and pos[i, 1] == float(row["y"]), (i, pos[i], row["x"], row["y"])
    print(f"test_h5md: OK ({compared} observable values against timeseries.csv)")


if __name__ == "__main__":
    main()
