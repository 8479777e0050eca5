#!/usr/bin/env python3
"""Interleaved A/B of two builds of wetdem_bench (the previous build against this one).

This machine's speed drifts by tens of per cent over minutes, so the two binaries are
run alternately, ROUNDS times each, on the same scenarios; the report is the median of
the per-round ratios B/A for the whole step (ns per particle-step) and for each stage,
and the state hashes of A and B (equal when a change must not alter the trajectory).

  bench/ab_builds.py OLD/wetdem_bench NEW/wetdem_bench [--rounds 7] [--steps 3000]
                     [--scenario cell --scenario cell_dry] [--scale 1] [--threads 1]
                     [--b-set key=value ...] [--a-set key=value ...]

--a-set / --b-set give A or B config overrides (wetdem_bench's key=value arguments): the same
binary twice with `--b-set output.dissipation=true` measures what an output costs.
"""
import argparse
import re
import statistics
import subprocess
import sys


def run(binary, scenario, scale, steps, threads, sets=()):
    out = subprocess.run([binary, scenario, str(scale), str(steps), str(threads)] + list(sets), check=True,
                         capture_output=True, text=True).stdout
    vals = {"step": float(re.search(r"ns/particle-step=([0-9.]+)", out).group(1))}
    for name, ms in re.findall(r" ([a-z_]+)=([0-9.]+)ms", out):
        vals[name] = float(ms)
    return vals, re.search(r"hash=([0-9a-f]+)", out).group(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--scenario", action="append")
    ap.add_argument("--a-set", action="append", default=[])
    ap.add_argument("--b-set", action="append", default=[])
    args = ap.parse_args()
    scenarios = args.scenario or ["cell", "cell_dry"]
    ok = True
    for sc in scenarios:
        ratios, hashes = {}, set()
        a_abs, b_abs = [], []
        for _ in range(args.rounds):
            va, ha = run(args.a, sc, args.scale, args.steps, args.threads, args.a_set)
            vb, hb = run(args.b, sc, args.scale, args.steps, args.threads, args.b_set)
            hashes.add((ha, hb))
            a_abs.append(va["step"])
            b_abs.append(vb["step"])
            for k in va:
                if k in vb and va[k] > 0:
                    ratios.setdefault(k, []).append(vb[k] / va[k])
        print(f"{sc}: A {statistics.median(a_abs):.2f} ns, B {statistics.median(b_abs):.2f} ns per particle-step "
              f"(medians of {args.rounds}); B/A medians (min–max):")
        for k, r in ratios.items():
            print(f"  {k:12s} {statistics.median(r):.3f}  ({min(r):.3f}–{max(r):.3f})")
        same = all(ha == hb for ha, hb in hashes)
        print(f"  state hash A == B: {same} {sorted(hashes)}")
        ok &= same
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
