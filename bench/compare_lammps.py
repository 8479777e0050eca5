#!/usr/bin/env python3
"""Side-by-side speed of wetdem and LAMMPS on the same work, in one invocation.

Both codes start from the same state (a jammed periodic 2D pack built by LAMMPS, plus a
small random velocity kick written into both input files), use the same contact law
(Hooke spring-dashpot, e = 0.5, Cundall-Strack history spring with kt = 2/7 kn, ηt = ηn/2,
μ = 0.29, LAMMPS' spring rescaling when sliding), the same dt = 0.02, skin 0.3, and run the
same number of steps on one core. Runs alternate (LAMMPS, wetdem, LAMMPS, ...) so slow
phases of the machine hit both. Reported: ns per particle-step = loop wall time /
(N × steps) (LAMMPS' own "Loop time"; for wetdem the sum of its step stages in
summary.json `timers_seconds`, everything but `output`: the same steps without the start,
snapshots and final files that neither loop time counts), their ratio with min / median /
max over the repetitions, and wetdem's whole-run figure (`ns_per_particle_step`: wall time
of the process, output included) beside it.

  bench/compare_lammps.py [--n 843] [--steps 100000] [--reps 5] [--threads 1] [--wet]
                          [--wetdem build/release/apps/wetdem/wetdem] [--work DIR] [--out RESULTS.md]

Needs LAMMPS (Debian package `lammps`; installed with apt-get if missing and run as root).
"""
import argparse
import json
import math
import os
import platform
import random
import re
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw)


def ensure_lammps():
    if shutil.which("lmp"):
        return
    if os.geteuid() == 0:
        subprocess.run(["apt-get", "update", "-qq"], check=True)
        subprocess.run(["apt-get", "install", "-y", "-qq", "lammps"], check=True)
    if not shutil.which("lmp"):
        sys.exit("compare_lammps: LAMMPS (lmp) is not installed: apt-get install lammps")


def lammps_inputs(work):
    for f in ("params.in", "in.pack", "in.time"):
        shutil.copy(os.path.join(HERE, "lammps", f), os.path.join(work, f))


def make_pack(work, n, seed):
    data = os.path.join(work, f"pack_{n}.data")
    if not os.path.exists(data):
        nrelax = 25000 if n < 20000 else 5000
        sh(["lmp", "-in", "in.pack", "-var", "N", str(n), "-var", "seed", str(seed), "-var", "nrelax", str(nrelax),
            "-var", "out", data, "-log", "none", "-screen", "none"], cwd=work)
    return data


def read_data(path):
    """LAMMPS data file (atom_style sphere): box and atoms (id, diameter, x, y)."""
    lines = open(path).read().splitlines()
    box = {}
    atoms = []
    k = 0
    while k < len(lines):
        l = lines[k].strip()
        m = re.match(r"([-\d.eE+]+)\s+([-\d.eE+]+)\s+(x|y)lo (x|y)hi", l)
        if m:
            box[m.group(3)] = (float(m.group(1)), float(m.group(2)))
        if l.startswith("Atoms"):
            k += 2
            while k < len(lines) and lines[k].strip():
                f = lines[k].split()
                atoms.append((int(f[0]), float(f[2]), float(f[4]), float(f[5])))
                k += 1
            break
        k += 1
    atoms.sort()
    return box, atoms


def write_inputs(work, n, box, atoms, seed, kick_ke=1e-4):
    """The same initial state for both codes: positions from the pack, velocities drawn
    with mean kinetic energy kick_ke per particle (zero total momentum), no spin."""
    rnd = random.Random(seed)
    v = []
    for (_, d, _, _) in atoms:
        m = d * d
        s = math.sqrt(kick_ke / m)
        v.append([rnd.gauss(0, s), rnd.gauss(0, s)])
    M = sum(a[1] ** 2 for a in atoms)
    px = sum(a[1] ** 2 * vv[0] for a, vv in zip(atoms, v)) / M
    py = sum(a[1] ** 2 * vv[1] for a, vv in zip(atoms, v)) / M
    v = [[vv[0] - px, vv[1] - py] for vv in v]
    (xlo, xhi), (ylo, yhi) = box["x"], box["y"]
    data = os.path.join(work, f"start_{n}.data")
    with open(data, "w") as f:
        f.write("wetdem/LAMMPS comparison start state\n\n")
        f.write(f"{len(atoms)} atoms\n1 atom types\n\n{xlo!r} {xhi!r} xlo xhi\n{ylo!r} {yhi!r} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        f.write("Atoms # sphere\n\n")
        for k, (i, d, x, y) in enumerate(atoms):
            rho = d * d / (4.0 / 3.0 * math.pi * (d / 2) ** 3)  # mass d² (LAMMPS writes a 3D density)
            f.write(f"{k + 1} 1 {d!r} {rho!r} {x!r} {y!r} 0\n")
        f.write("\nVelocities\n\n")
        for k, vv in enumerate(v):
            f.write(f"{k + 1} {vv[0]!r} {vv[1]!r} 0 0 0 0\n")
    csv = os.path.join(work, f"start_{n}.csv")
    with open(csv, "w") as f:
        f.write("x,y,vx,vy,omega,d,group\n")
        for (i, d, x, y), vv in zip(atoms, v):
            f.write(f"{x!r},{y!r},{vv[0]!r},{vv[1]!r},0,{d!r},system\n")
    return data, csv, (xlo, xhi, ylo, yhi)


def wetdem_config(work, n, csv, box, steps, wet):
    xlo, xhi, ylo, yhi = box
    cfg = os.path.join(work, f"wetdem_{n}{'_wet' if wet else ''}.toml")
    with open(cfg, "w") as f:
        f.write(f"""# same work as in.time (bench/compare_lammps.py)
[scenario]
type = "particles"
[particles]
file = "{os.path.basename(csv)}"
[domain]
periodic_x = true
periodic_y = true
xlo = {xlo!r}
xhi = {xhi!r}
ylo = {ylo!r}
yhi = {yhi!r}
[material]
restitution = 0.5
mu = 0.29
kt_over_kn = {2.0 / 7.0!r}
eta_t_over_eta_n = 0.5
slip_rule = "luding"
[capillary]
enabled = {"true" if wet else "false"}
[time]
dt = 0.02
t_end = {steps * 0.02!r}
[neighbor]
skin = 0.3
[output]
every = {steps}
progress = false
[checkpoint]
every = 0
[health]
check_every = {max(1, steps // 10)}
""")
    return cfg


def run_lammps(work, data, steps, newton):
    log = os.path.join(work, "lammps_time.log")
    sh(["lmp", "-in", "in.time", "-var", "data", data, "-var", "nsteps", str(steps), "-var", "newt", newton,
        "-var", "final", os.path.join(work, "lammps_final.data"), "-log", log, "-screen", "none"], cwd=work,
       env=dict(os.environ, OMP_NUM_THREADS="1"))
    txt = open(log).read()
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", txt)
    t, _, s, n = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    return t * 1e9 / (s * n)


def run_wetdem(work, exe, cfg, threads):
    out = os.path.join(work, "wetdem_out")
    shutil.rmtree(out, ignore_errors=True)
    sh([exe, "run", cfg, "--out", out, "--threads", str(threads), "-q"], cwd=work,
       env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    s = json.load(open(os.path.join(out, "summary.json")))
    return stepping_ns(s), s["state_hash"], s


def stepping_ns(s):
    """ns per particle-step of the step pipeline (summary.json `timers_seconds`, all stages
    but `output`): what LAMMPS' "Loop time" measures. summary.json's `ns_per_particle_step`
    also counts the start, the snapshots and the final files, which at 10⁶ particles and a
    few hundred steps are a quarter of the run."""
    t = sum(v for k, v in s["timers_seconds"].items() if k != "output")
    return t * 1e9 / (s["n_particles"] * s["steps"])


def machine():
    cpu = ""
    try:
        for l in open("/proc/cpuinfo"):
            if l.startswith("model name"):
                cpu = l.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    lmpv = sh(["lmp", "-h"]).stdout.splitlines()
    lmpv = next((l for l in lmpv if "Large-scale" in l), "").strip()
    return f"{platform.node()}; {cpu}; {os.cpu_count()} cores; {lmpv}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=843)
    ap.add_argument("--steps", type=int, default=100000)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--newton", default="on")
    ap.add_argument("--wet", action="store_true", help="wetdem with capillary bridges (LAMMPS stays dry): not the same work")
    ap.add_argument("--wetdem", default=os.path.join(ROOT, "build", "release", "apps", "wetdem", "wetdem"))
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "bench_lammps"))
    ap.add_argument("--out", default="", help="append a Markdown report here")
    a = ap.parse_args()
    ensure_lammps()
    exe = os.path.abspath(a.wetdem)
    if not os.path.exists(exe):
        sys.exit(f"compare_lammps: no wetdem binary at {exe} (build it: cmake --preset release && cmake --build --preset release)")
    os.makedirs(a.work, exist_ok=True)
    lammps_inputs(a.work)
    pack = make_pack(a.work, a.n, 4928)
    box, atoms = read_data(pack)
    data, csv, b = write_inputs(a.work, a.n, box, atoms, 77)
    cfg = wetdem_config(a.work, a.n, csv, b, a.steps, a.wet)
    rows = []
    print(f"# N = {len(atoms)}, {a.steps} steps, wetdem threads = {a.threads}, LAMMPS 1 rank newton {a.newton}"
          f"{', wetdem WET (not the same work)' if a.wet else ''}")
    print(f"{'rep':>3} {'LAMMPS ns/p-step':>17} {'wetdem ns/p-step':>17} {'ratio':>7} {'wetdem whole run':>17}  wetdem state hash")
    for r in range(a.reps):
        tl = run_lammps(a.work, data, a.steps, a.newton)
        tw, h, summ = run_wetdem(a.work, exe, cfg, a.threads)
        rows.append((tl, tw, tl / tw, h, summ["ns_per_particle_step"]))
        print(f"{r + 1:>3} {tl:17.2f} {tw:17.2f} {tl / tw:7.2f} {summ['ns_per_particle_step']:17.2f}  {h}", flush=True)
    lam = [x[0] for x in rows]
    wet = [x[1] for x in rows]
    rat = [x[2] for x in rows]
    whole = [x[4] for x in rows]
    f = lambda v: f"{statistics.median(v):.2f} (min {min(v):.2f}, max {max(v):.2f})"
    print(f"LAMMPS  ns/particle-step: {f(lam)}")
    print(f"wetdem  ns/particle-step: {f(wet)}")
    print(f"speed-up LAMMPS/wetdem  : {f(rat)}")
    print(f"wetdem whole run        : {f(whole)} (summary.json ns_per_particle_step, output included)")
    if a.out:
        with open(a.out, "a") as o:
            o.write(f"\n### N = {len(atoms)}, {a.steps} steps, wetdem threads {a.threads}{' (wet)' if a.wet else ''}, "
                    f"{time.strftime('%Y-%m-%d %H:%M')}\n\nmachine: {machine()}\n\n")
            o.write("| rep | LAMMPS ns/particle-step | wetdem ns/particle-step (step stages) | ratio | wetdem whole run |\n"
                    "|---|---|---|---|---|\n")
            for k, (tl, tw, rr, h, wh) in enumerate(rows):
                o.write(f"| {k + 1} | {tl:.2f} | {tw:.2f} | {rr:.2f} | {wh:.2f} |\n")
            o.write(f"| median (min–max) | {f(lam)} | {f(wet)} | {f(rat)} | {f(whole)} |\n")


if __name__ == "__main__":
    main()
