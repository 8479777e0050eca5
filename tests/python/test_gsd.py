#!/usr/bin/env python3
"""OUT/trajectory.gsd (output.gsd = true) opens in the gsd package and says what the run's
other files say.

Why: the GSD file is written by wetdem's own code from the GSD specification, for OVITO,
freud and the gsd Python package (HOOMD's format); reading it back with Debian's
python3-gsd (gsd.hoomd.open, the reader those tools share the format with) is the check
that they can. A short shear cell with snapshots every 500 steps: the frames are the
snapshots of snapshots/index.csv (same steps); the last frame's positions (+ the logged
box origin), velocities, diameters and types are final_state.csv's; the box is 2D; every
frame's log values (the ledger and stored energies) equal timeseries.csv's row of the
same step. Then a run killed (SIGKILL) and resumed: its file equals, frame by frame, that
of the same run without the kill; an extended run's (--resume --set) is a fresh longer
run's, byte for byte; and a file with a half-written frame at its end (a killed writer)
still opens with its complete frames.

Run by CTest with WETDEM_BINARY set; exits non-zero on the first failed check.
"""
import csv
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

try:
    import gsd.hoomd
except ImportError:
    print("SKIP: python3-gsd is not installed (apt-get install python3-gsd)")
    sys.exit(77)

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
GROUPS = ["system", "fixed", "driven"]
SHORT = ["--set", "protocol.period=200", "--set", "protocol.servo_min_cycles=0", "--set", "protocol.servo_max_cycles=0",
         "--set", "protocol.fixed_min_cycles=0", "--set", "protocol.fixed_max_cycles=0",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=100",
         "--set", "output.snapshot_every=500", "--set", "output.every=500", "--set", "output.gsd=true"]


def run(out, args, check=True):
    r = subprocess.run([BIN, "run", "--out", out, "-q"] + args, capture_output=True, text=True)
    if check:
        assert r.returncode == 0, f"wetdem run failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def check_run(out):
    traj = gsd.hoomd.open(os.path.join(out, "trajectory.gsd"), "rb")
    index = read_csv(os.path.join(out, "snapshots", "index.csv"))
    assert len(traj) == len(index) >= 3, f"{len(traj)} frames, index.csv has {len(index)}"
    ts = {int(r["step"]): r for r in read_csv(os.path.join(out, "timeseries.csv"))}
    final = read_csv(os.path.join(out, "final_state.csv"))
    n = len(final)
    logged = 0
    for k, frame in enumerate(traj):
        assert int(frame.configuration.step) == int(index[k]["step"]), (k, frame.configuration.step, index[k]["step"])
        assert frame.configuration.dimensions == 2, frame.configuration.dimensions
        box = np.asarray(frame.configuration.box)
        assert box[2] == 0 and np.all(box[3:] == 0) and box[0] > 0 and box[1] > 0, box
        assert frame.particles.N == n, (frame.particles.N, n)
        assert list(frame.particles.types) == GROUPS, frame.particles.types
        pos = np.asarray(frame.particles.position)
        assert pos.shape == (n, 3) and np.all(pos[:, 2] == 0)
        # HOOMD's box is centred on 0: every particle inside it
        assert np.all(np.abs(pos[:, 0]) <= box[0] / 2 * (1 + 1e-6)) and np.all(np.abs(pos[:, 1]) <= box[1] / 2 * (1 + 1e-6))
        assert abs(float(frame.log["wetdem/t"][0]) - float(index[k]["t"])) <= 1e-12 * max(1.0, float(index[k]["t"]))
        step = int(frame.configuration.step)
        if step in ts:
            names = [name for name in frame.log if name not in ("wetdem/t", "wetdem/box_origin")]
            assert {"wetdem/e_kin", "wetdem/e_w", "wetdem/e_bb", "wetdem/e_slip", "wetdem/e_cap"} <= set(names), names
            for name in names:
                col = name.split("/", 1)[1]
                want = float(ts[step][col])
                got = float(frame.log[name][0])
                assert got == want or (np.isnan(got) and np.isnan(want)), f"frame {k} step {step}: log {name} = {got}, timeseries.csv {want}"
                logged += 1
    assert logged > 10, f"only {logged} log values compared with timeseries.csv"
    last = traj[len(traj) - 1]
    origin = np.asarray(last.log["wetdem/box_origin"])
    pos = np.asarray(last.particles.position, dtype=float)
    vel = np.asarray(last.particles.velocity, dtype=float)
    scale = max(np.abs(pos).max(), 1.0)
    for r in final:
        i = int(r["id"])
        for c, want in ((pos[i, 0] + origin[0], float(r["x"])), (pos[i, 1] + origin[1], float(r["y"]))):
            assert abs(c - want) <= 2e-6 * scale + 1e-6, f"particle {i}: position {c} vs final_state.csv {want}"
        for c, want in ((vel[i, 0], float(r["vx"])), (vel[i, 1], float(r["vy"]))):
            assert abs(c - want) <= 1e-6 * max(1.0, abs(want)), f"particle {i}: velocity {c} vs {want}"
        assert abs(float(last.particles.diameter[i]) - float(r["d"])) <= 1e-6 * float(r["d"]), (i, last.particles.diameter[i], r["d"])
        assert GROUPS[int(last.particles.typeid[i])] == r["group"], (i, last.particles.typeid[i], r["group"])
    assert set(int(t) for t in last.particles.typeid) >= {0, 1, 2}, "a shear cell has system, fixed and driven particles"
    traj.close()
    return len(index)


def same_frames(a, b):
    ta, tb = gsd.hoomd.open(a, "rb"), gsd.hoomd.open(b, "rb")
    assert len(ta) == len(tb), (len(ta), len(tb))
    for k in range(len(ta)):
        fa, fb = ta[k], tb[k]
        assert fa.configuration.step == fb.configuration.step, k
        assert np.array_equal(fa.particles.position, fb.particles.position), f"frame {k}: positions differ"
        assert np.array_equal(fa.configuration.box, fb.configuration.box), f"frame {k}: boxes differ"
        assert set(fa.log) == set(fb.log) and all(np.array_equal(fa.log[x], fb.log[x]) for x in fa.log), f"frame {k}: log differs"
    ta.close()
    tb.close()


def main():
    with tempfile.TemporaryDirectory() as tmp:
        ref = os.path.join(tmp, "ref")
        run(ref, SHORT)
        frames = check_run(ref)
        print(f"ok: {frames} frames read back by gsd.hoomd {gsd.__version__}")

        # a file cut inside its last frame's data (a killed writer) opens with the frames
        # whose index entries were written: cut the bytes after the last index entry
        cut = os.path.join(tmp, "cut.gsd")
        with open(os.path.join(ref, "trajectory.gsd"), "rb") as f:
            data = f.read()
        with open(cut, "wb") as f:
            f.write(data + b"\x01" * 1000)  # a frame's data that has no index entries yet
        t = gsd.hoomd.open(cut, "rb")
        assert len(t) == frames, (len(t), frames)
        t.close()

        # killed (SIGKILL) and resumed from its last checkpoint, which may be older than the
        # file's last frames (checkpoints every 1000 steps, frames every 500): the resume cuts
        # them and writes them again, and the file equals that of the run without the kill
        res = os.path.join(tmp, "res")
        p = subprocess.Popen([BIN, "run", "--out", res, "-q", "--set", "checkpoint.every=1000"] + SHORT,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        path = os.path.join(res, "trajectory.gsd")
        deadline = time.time() + 120
        while time.time() < deadline and p.poll() is None:
            if os.path.exists(path):
                try:
                    t = gsd.hoomd.open(path, "rb")
                    n = len(t)
                    t.close()
                except Exception:  # the header is being written
                    n = 0
                if n >= 4:
                    break
            time.sleep(0.02)
        if p.poll() is None:
            p.send_signal(signal.SIGKILL)
            p.wait(timeout=120)
            t = gsd.hoomd.open(path, "rb")
            print(f"ok: killed with {len(t)} frames")
            t.close()
            r = subprocess.run([BIN, "run", "--resume", res, "-q"], capture_output=True, text=True)
            assert r.returncode == 0, r.stderr
            same_frames(os.path.join(ref, "trajectory.gsd"), path)
            print("ok: a resumed run's trajectory.gsd equals the uninterrupted one's")
        else:
            print("note: the run ended before it could be killed; resume not checked")
            p.wait()

        # extended (--resume --set protocol.measure_cycles=2, docs/extend.md): the file is cut
        # back to the run's grid and continued, the same bytes as a fresh run with 2 cycles
        ext = os.path.join(tmp, "ext")
        shutil.copytree(ref, ext)
        r = subprocess.run([BIN, "run", "--resume", ext, "-q", "--set", "protocol.measure_cycles=2"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        two = os.path.join(tmp, "two")
        run(two, SHORT + ["--set", "protocol.measure_cycles=2"])
        same_frames(os.path.join(two, "trajectory.gsd"), os.path.join(ext, "trajectory.gsd"))
        with open(os.path.join(two, "trajectory.gsd"), "rb") as a, open(os.path.join(ext, "trajectory.gsd"), "rb") as b:
            assert a.read() == b.read(), "an extended run's trajectory.gsd differs from a fresh run's"
        print("ok: an extended run's trajectory.gsd is the fresh longer run's, byte for byte")
    print("test_gsd: OK")


if __name__ == "__main__":
    main()
