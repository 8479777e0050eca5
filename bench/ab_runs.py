#!/usr/bin/env python3
"""Interleaved A/B of two wetdem binaries on one config (the previous build against this one).

Runs `OLD run CONFIG` and `NEW run CONFIG` alternately, ROUNDS times each, on one thread,
each into a fresh temporary folder, and reports the medians of their summary.json
`ns_per_particle_step`, the median (min–max) of the per-round ratios NEW/OLD, in how many
rounds NEW was faster, the same ratio for the step stages alone (compare_lammps.stepping_ns:
without the start, snapshots and final files, which matter at 10⁵–10⁶ particles), and the
state hashes (equal when a change must not alter the trajectory). The usual config is the LAMMPS-comparison pack that bench/compare_lammps.py
writes (build/bench_lammps/wetdem_843.toml); with no config, the built-in default run.

  bench/ab_runs.py OLD/wetdem NEW/wetdem [--config build/bench_lammps/wetdem_843.toml] [--rounds 10]
                   [--set key=value ...]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_lammps import stepping_ns  # noqa: E402


def run(binary, config, sets):
    with tempfile.TemporaryDirectory(prefix="wetdem_ab_") as tmp:
        out = os.path.join(tmp, "run")
        cmd = [binary, "run"] + ([config] if config else []) + ["--out", out, "--threads", "1", "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        subprocess.run(cmd, check=True, capture_output=True, env=dict(os.environ, OMP_NUM_THREADS="1"),
                       cwd=os.path.dirname(os.path.abspath(config)) if config else None)
        with open(os.path.join(out, "summary.json")) as f:
            d = json.load(f)
    return d["ns_per_particle_step"], d["state_hash"], stepping_ns(d)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--config", default="")
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    old, new = os.path.abspath(a.old), os.path.abspath(a.new)
    config = os.path.abspath(a.config) if a.config else ""
    ta, tb, sa, sb, hashes = [], [], [], [], set()
    for k in range(a.rounds):
        na, ha, xa = run(old, config, a.set)
        nb, hb, xb = run(new, config, a.set)
        ta.append(na)
        tb.append(nb)
        sa.append(xa)
        sb.append(xb)
        hashes.add((ha, hb))
        print(f"{k + 1:3d}  old {na:8.2f}  new {nb:8.2f}  ratio {nb / na:.3f}   step stages: old {xa:8.2f}  new {xb:8.2f}  "
              f"ratio {xb / xa:.3f}", flush=True)
    for name, x, y in (("", ta, tb), ("step stages: ", sa, sb)):
        r = [b / o for o, b in zip(x, y)]
        print(f"{name}old median {statistics.median(x):.2f}, new median {statistics.median(y):.2f} ns per particle-step; "
              f"new/old median {statistics.median(r):.3f} (min {min(r):.3f}, max {max(r):.3f}), "
              f"new faster in {sum(v < 1 for v in r)}/{len(r)}")
    same = all(ha == hb for ha, hb in hashes)
    print(f"state hash old == new: {same} {sorted(hashes)}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
