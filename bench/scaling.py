#!/usr/bin/env python3
"""Scaling of wetdem's cost with N (about 1e3 ... 1e6 particles) and threads (1, 2).

Dense periodic 2D packs (area fraction 0.84, d in [0.8, 1.2]) are built with LAMMPS
(bench/lammps/in.pack; the largest by replicating and relaxing, in.grow), then wetdem runs
the dry contact law of compare_lammps.py (and, with --wet, capillary bridges on) for a
number of steps chosen so each run takes a few seconds. Prints ns per particle-step of the
step stages (compare_lammps.stepping_ns: what LAMMPS' loop time counts), the speed-up of
2 threads, and the whole run on one thread (summary.json `ns_per_particle_step`, with the
start, snapshots and final files, which grow with N while the steps of a fixed budget
shrink); the state hash shows that 1 and 2 threads give the same run.

  bench/scaling.py [--sizes 843,3372,13488,53952,215808,1079040] [--wet] [--reps 2] [--out RESULTS.md]
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare_lammps as C  # noqa: E402


def pack_for(work, n):
    """LAMMPS pack of about n particles: compressed directly up to 53952, replicated above."""
    if n <= 53952:
        return C.make_pack(work, n, 4928 + n)
    base = C.make_pack(work, 53952, 4928 + 53952)
    reps = {215808: (2, 2), 485568: (3, 3), 1079040: (4, 5)}
    rx, ry = reps.get(n, (2, 2))
    out = os.path.join(work, f"pack_{53952 * rx * ry}.data")
    if not os.path.exists(out):
        C.sh(["lmp", "-in", "in.grow", "-var", "data", base, "-var", "rx", str(rx), "-var", "ry", str(ry), "-var", "nrelax",
              "2000", "-var", "out", out, "-log", "none", "-screen", "none"], cwd=work)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="843,3372,13488,53952,215808,1079040")
    ap.add_argument("--wet", action="store_true")
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--budget", type=float, default=4e9, help="particle-steps per timed run")
    ap.add_argument("--wetdem", default=os.path.join(C.ROOT, "build", "release", "apps", "wetdem", "wetdem"))
    # its own folder: the 843-disk inputs it writes (another velocity kick) must not replace
    # those of compare_lammps.py, which bench/ab_runs.py reads
    ap.add_argument("--work", default=os.path.join(C.ROOT, "build", "bench_scaling"))
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    C.ensure_lammps()
    os.makedirs(a.work, exist_ok=True)
    C.lammps_inputs(a.work)
    shutil.copy(os.path.join(HERE, "lammps", "in.grow"), os.path.join(a.work, "in.grow"))
    exe = os.path.abspath(a.wetdem)
    rows = []
    print(f"{'N':>9} {'steps':>7} {'1 thread ns/p-step':>19} {'2 threads ns/p-step':>20} {'speed-up':>8} {'whole run, 1 thr':>17}"
          "  hash(1) == hash(2)")
    for n in [int(s) for s in a.sizes.split(",")]:
        pack = pack_for(a.work, n)
        box, atoms = C.read_data(pack)
        _, csv, b = C.write_inputs(a.work, len(atoms), box, atoms, 77)
        steps = max(200, int(a.budget / len(atoms) / 100) * 100)
        steps = min(steps, 200000)
        cfg = C.wetdem_config(a.work, len(atoms), csv, b, steps, a.wet)
        t = {1: [], 2: []}
        whole = []
        h = {}
        for _ in range(a.reps):
            for th in (1, 2):
                ns, hh, s = C.run_wetdem(a.work, exe, cfg, th)
                t[th].append(ns)
                h[th] = hh
                if th == 1:
                    whole.append(s["ns_per_particle_step"])
        m1, m2, w1 = statistics.median(t[1]), statistics.median(t[2]), statistics.median(whole)
        rows.append((len(atoms), steps, m1, m2, m1 / m2, h[1] == h[2], w1))
        print(f"{len(atoms):>9} {steps:>7} {m1:19.2f} {m2:20.2f} {m1 / m2:8.2f} {w1:17.2f}  {h[1] == h[2]}", flush=True)
    if a.out:
        with open(a.out, "a") as o:
            o.write(f"\n### Scaling{' (wet)' if a.wet else ' (dry)'}, {time.strftime('%Y-%m-%d %H:%M')}\n\nmachine: {C.machine()}\n\n")
            o.write("| N | steps | ns/particle-step (step stages), 1 thread | 2 threads | speed-up | same state hash "
                    "| whole run, 1 thread |\n|---|---|---|---|---|---|---|\n")
            for r in rows:
                o.write(f"| {r[0]} | {r[1]} | {r[2]:.2f} | {r[3]:.2f} | {r[4]:.2f} | {'yes' if r[5] else 'NO'} | {r[6]:.2f} |\n")


if __name__ == "__main__":
    main()
