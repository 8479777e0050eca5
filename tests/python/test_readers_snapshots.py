#!/usr/bin/env python3
"""wetdem.read_run's snapshot, contact-table and trajectory readers (python/wetdem/_readers.py)
against the files of one `wetdem run` of examples/two_disks.toml with snapshots, H5MD and GSD:

- the last snapshot (ASCII and base64 .vtp) equals final_state.csv exactly, in id order;
- run.contacts(k) is snapshots/contacts_NNNNNN.csv with its header;
- the H5MD trajectory's last frame equals final_state.csv exactly; the GSD one within its
  32-bit floats; both have the steps of snapshots/index.csv.

Needs WETDEM_BINARY (or the build tree's wetdem), numpy and pandas; h5py and gsd parts are
skipped when those are not installed (exit 77 when nothing can run).
"""
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
BIN = os.environ.get("WETDEM_BINARY", os.path.join(SRC, "build", "release", "apps", "wetdem", "wetdem"))
sys.path.insert(0, os.path.join(SRC, "python"))

try:
    import numpy as np
    import wetdem
except ImportError as e:
    print(f"SKIP: {e}")
    sys.exit(77)
if not os.access(BIN, os.X_OK):
    print(f"SKIP: no wetdem binary at {BIN}")
    sys.exit(77)


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_snapread_")
    try:
        cfg = os.path.join(SRC, "examples", "two_disks.toml")
        runs = {}
        for enc in ("ascii", "base64"):
            out = os.path.join(tmp, enc)
            subprocess.run([BIN, "run", cfg, "--out", out, "-q", "--set", "output.snapshot_every=500", "--set",
                            f'output.vtk_encoding="{enc}"', "--set", "output.h5md=true", "--set", "output.gsd=true"],
                           check=True)
            runs[enc] = wetdem.read_run(out)
        for enc, r in runs.items():
            fs, snap = r.final_state, r.snapshot()
            assert len(r.snapshots) == 4 and snap.attrs["step"] == r.snapshots["step"].iloc[-1]
            assert snap["id"].tolist() == fs["id"].tolist()
            for c in ("x", "y", "vx", "vy", "omega", "d"):
                assert np.array_equal(snap[c].to_numpy(), fs[c].to_numpy()), (enc, c)
            c1 = r.contacts(1)
            assert c1.columns.tolist()[:2] == ["id_i", "id_j"] and len(c1) == 1, c1
            assert len(r.contacts(0)) == 0
            try:
                r.snapshot(9)
            except wetdem.ReadError as e:
                assert "allowed -4 … 3" in str(e), e
            else:
                raise AssertionError("snapshot(9) not refused")
        r = runs["ascii"]
        fs = r.final_state
        steps = r.snapshots["step"].to_numpy()
        done = []
        try:
            import h5py  # noqa: F401
            t = r.trajectory("h5md")
            assert np.array_equal(t["step"], steps), t["step"]
            assert np.array_equal(t["position"][-1][:, 0], fs["x"].to_numpy())
            assert np.array_equal(t["velocity"][-1][:, 1], fs["vy"].to_numpy())
            assert np.array_equal(t["spin"][-1], fs["omega"].to_numpy())
            done.append("H5MD (exact)")
        except ImportError:
            print("h5py not installed: H5MD part skipped")
        try:
            import gsd  # noqa: F401
            t = r.trajectory("gsd")
            assert np.array_equal(t["step"], steps), t["step"]
            assert np.allclose(t["position"][-1][:, 0], fs["x"].to_numpy(), rtol=0, atol=1e-6)
            assert np.allclose(t["position"][-1][:, 1], fs["y"].to_numpy(), rtol=0, atol=1e-6)
            done.append("GSD (32-bit)")
        except ImportError:
            print("gsd not installed: GSD part skipped")
        print(f"snapshots (ascii, base64) = final_state.csv exactly; contact tables; trajectories: {', '.join(done)}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
