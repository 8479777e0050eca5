#!/usr/bin/env python3
"""The Python API that writes (python/wetdem, docs/python.md "Writing the state"):

- writable x, y, vx, vy, omega views: a velocity written into a free disk moves it by
  v·t exactly; two resting disks given approach speeds collide with the closed-form
  restitution; a position written into contact is seen at once (list rebuilt, F(t) of the
  new positions);
- refused writes (non-finite, overlap beyond health.max_overlap, a wall particle, a speed
  beyond the skin) raise ValueError naming the array and the limit, and are undone;
- threads outside 1 … 1024 are refused as by `wetdem run --threads`;
- save(path) / load(path): save, step N, load, step N again gives the same arrays bit for
  bit; a corrupted file is refused and changes nothing;
- Simulation.from_run(DIR) holds DIR's final state at step 0, and stepped to the end (or
  run()) ends in the state of `wetdem run --from DIR`;
- Simulation.from_arrays gives the state of the same particle file;
- run(out, callback=, every=N): called every N steps; a write from it is applied; False or
  an exception stops the run with a checkpoint ("interrupted"), and --resume completes it
  byte-identical to a run never stopped.

CTest runs it with PYTHONPATH=build/<preset>/python and WETDEM_BINARY; without the
compiled extension it exits 77 (skipped).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
BIN = os.environ.get("WETDEM_BINARY", os.path.join(SRC, "build", "release", "apps", "wetdem", "wetdem"))

SHORT = {"protocol.compress_max_time": 100.0, "protocol.period": 100.0, "protocol.servo_min_cycles": 1,
         "protocol.servo_max_cycles": 1, "protocol.fixed_min_cycles": 1, "protocol.fixed_max_cycles": 1,
         "protocol.measure_cycles": 1, "output.every": 200}


def skip(msg):
    print(f"SKIP: {msg}")
    sys.exit(77)


try:
    import numpy as np
    import wetdem
except ImportError as e:
    skip(f"cannot import wetdem or numpy ({e}); PYTHONPATH must hold build/<preset>/python")
if not wetdem.have_extension:
    skip("the compiled extension wetdem._wetdem is not built (no pybind11-dev/python3-dev at configure time)")


def set_args(overrides):
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={'true' if v is True else 'false' if v is False else v}"]
    return out


def cli(args):
    r = subprocess.run([BIN] + args, capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"wetdem {' '.join(args)} -> {r.returncode}\n{r.stderr}")
    return r


def disks(tmp, xs, name, t_end=3.0, restitution=0.5):
    """Disks of diameter 1 at rest at (x, 0) (the particles scenario, dry)."""
    csv = os.path.join(tmp, name + ".csv")
    with open(csv, "w") as f:
        f.write("x,y,vx,vy,omega,d,group\n")
        for x in xs:
            f.write(f"{x},0,0,0,0,1,system\n")
    return {"scenario.type": "particles", "particles.file": csv, "capillary.enabled": False, "time.dt": 0.002,
            "time.t_end": t_end, "material.restitution": restitution}


def slot(sim, pid):
    return int(np.nonzero(sim.particles["id"] == pid)[0][0])


def by_id(sim, name):
    p = sim.particles
    return p[name][np.argsort(p["id"])].copy()


def expect_refused(fn, *words):
    try:
        fn()
    except ValueError as e:
        msg = str(e)
        for w in words:
            assert w in msg, f"{w!r} not in {msg!r}"
        return msg
    raise AssertionError(f"not refused: {words}")


def test_free_disk(tmp):
    sim = wetdem.Simulation(overrides=disks(tmp, [0.0], "free"))
    p = sim.particles
    assert p["vx"].flags.writeable and not p["d"].flags.writeable
    x0, y0 = p["x"][0], p["y"][0]
    p["vx"][0], p["vy"][0], p["omega"][0] = 0.25, -0.125, 0.5
    n = 400
    sim.step(n)
    q = sim.particles
    t = n * sim.dt
    print(f"free disk: x moved {q['x'][0] - x0:.15g} (v t = {0.25 * t:.15g}), y {q['y'][0] - y0:.15g}, omega {q['omega'][0]}")
    assert abs((q["x"][0] - x0) - 0.25 * t) < 1e-12 and abs((q["y"][0] - y0) + 0.125 * t) < 1e-12
    assert q["vx"][0] == 0.25 and q["vy"][0] == -0.125 and q["omega"][0] == 0.5


def test_collision(tmp):
    sim = wetdem.Simulation(overrides=disks(tmp, [-0.55, 0.55], "pair"))
    p = sim.particles
    p["vx"][slot(sim, 0)] = 0.5
    p["vx"][slot(sim, 1)] = -0.5
    while not sim.finished:
        sim.step(100)
    v = by_id(sim, "vx")
    e = (v[1] - v[0]) / 1.0
    print(f"two resting disks given ±0.5 through the views: e = {e:.5f} (closed form 0.5)")
    assert abs(e / 0.5 - 1.0) < 0.005, e


def test_position_write_rebuilds(tmp):
    # two disks 3 apart (no pair in the list); one moved into contact by a write
    sim = wetdem.Simulation(overrides=disks(tmp, [-1.5, 1.5], "move"))
    assert len(sim.contacts["i"]) == 0
    p = sim.particles
    p["x"][slot(sim, 1)] = -1.5 + 0.99  # overlap 0.01
    c = sim.contacts
    assert len(c["i"]) == 1 and abs(c["S"][0] + 0.01) < 1e-12, c
    fx = by_id(sim, "fx")
    print(f"position written into contact: S = {c['S'][0]:.6g}, F(t) = {fx[0]:.6g}, {fx[1]:.6g} (recomputed)")
    assert fx[0] < 0 < fx[1] and fx[0] == -fx[1], fx
    sim.step(10)
    v = by_id(sim, "vx")
    assert v[0] < 0 < v[1], v  # pushed apart


def test_refused_writes(tmp):
    sim = wetdem.Simulation(overrides=disks(tmp, [-1.5, 1.5], "bad"))
    before = {k: by_id(sim, k) for k in ("x", "y", "vx", "vy", "omega")}
    p = sim.particles
    p["x"][0] = float("nan")
    expect_refused(sim.sync, "particles['x'][0] = nan", "finite", "undone")
    p = sim.particles
    p["x"][slot(sim, 1)] = -1.5 + 0.5  # overlap 0.5 of the diameter
    msg = expect_refused(lambda: sim.step(1), "overlap", "health.max_overlap")
    print(f"refused: {msg}")
    p = sim.particles
    p["vy"][0] = 1e6
    expect_refused(lambda: sim.contacts, "neighbor.skin", "undone")
    for k, a in before.items():
        assert np.array_equal(by_id(sim, k), a), k
    assert sim.step_count == 0
    # a wall particle of the shear cell
    cell = wetdem.Simulation(overrides=dict(SHORT))
    q = cell.particles
    q["y"][cell.n_system] += 0.1
    expect_refused(cell.sync, f"particles['y'][{cell.n_system}]", "system particles", f"[0, {cell.n_system})")
    # threads as --threads
    expect_refused(lambda: setattr(sim, "threads", 0), "threads = 0", "1 to 1024")
    expect_refused(lambda: wetdem.Simulation(overrides=dict(SHORT), threads=-2), "threads = -2", "1 to 1024")
    assert sim.threads == 1
    print("refused writes: non-finite, overlap, speed, wall particle, threads = 0; each undone")


def test_save_load(tmp):
    sim = wetdem.Simulation(overrides=dict(SHORT))
    sim.step(3000)
    ck = os.path.join(tmp, "state.ck")
    sim.save(ck)
    n = 2000
    sim.step(n)
    first = {k: by_id(sim, k) for k in ("x", "y", "vx", "vy", "omega", "fx", "fy", "torque")}
    h1, led1 = sim.state_hash, sim.ledger
    sim.load(ck)
    assert sim.step_count == 3000
    sim.step(n)
    for k, a in first.items():
        assert np.array_equal(by_id(sim, k), a), f"{k} differs after load + step"
    assert sim.state_hash == h1 and sim.ledger == led1
    # the saved state is what a fresh Simulation of the config gets too
    other = wetdem.Simulation(overrides=dict(SHORT))
    other.load(ck)
    other.step(n)
    assert other.state_hash == h1
    print(f"save, step {n}, load, step {n}: bit-identical ({h1:016x})")
    bad = os.path.join(tmp, "bad.ck")
    data = bytearray(open(ck, "rb").read())
    data[len(data) // 2] ^= 0xFF
    open(bad, "wb").write(bytes(data))
    expect_refused(lambda: sim.load(bad), "corrupted")
    assert sim.state_hash == h1
    two = wetdem.Simulation(overrides=disks(tmp, [-1.5, 1.5], "other"))
    expect_refused(lambda: two.load(ck), "checkpoint")


def test_from_run(tmp):
    src = os.path.join(tmp, "src_run")
    cli(["run", "--out", src, "-q"] + set_args(SHORT))
    with open(os.path.join(src, "summary.json")) as f:
        src_hash = json.load(f)["state_hash"]
    sim = wetdem.Simulation.from_run(src)
    assert sim.step_count == 0 and f"{sim.state_hash:016x}" == src_hash, (sim.step_count, sim.state_hash, src_hash)
    new = os.path.join(tmp, "new_cli")
    cli(["run", "--from", src, "--out", new, "-q"])
    with open(os.path.join(new, "summary.json")) as f:
        new_summary = json.load(f)
    while sim.step(1000):
        pass
    assert sim.step_count == new_summary["steps"], (sim.step_count, new_summary["steps"])
    assert f"{sim.state_hash:016x}" == new_summary["state_hash"]
    out = os.path.join(tmp, "new_py")
    wetdem.Simulation.from_run(src).run(out)
    for f in ("final_state.csv", "cycles.csv"):
        assert open(os.path.join(out, f), "rb").read() == open(os.path.join(new, f), "rb").read(), f
    print(f"from_run: step 0 = the source's final state ({src_hash}); to the end = wetdem run --from "
          f"({new_summary['steps']} steps, {new_summary['state_hash']}); run() writes the same files")
    expect_refused(lambda: wetdem.Simulation.from_run(os.path.join(tmp, "nope")), "--from", "no such run directory")


def test_callback(tmp):
    over = disks(tmp, [0.0], "cb", t_end=1.0)  # 500 steps
    ref = os.path.join(tmp, "cb_ref")
    assert wetdem.Simulation(overrides=over).run(ref) == 0
    # called every 100 steps with the running state, not after the last step
    calls = []
    out = os.path.join(tmp, "cb_count")
    assert wetdem.Simulation(overrides=over).run(out, callback=lambda s: calls.append((s.step_count, s.time)),
                                                 every=100) == 0
    assert [c[0] for c in calls] == [100, 200, 300, 400], calls
    for f in ("final_state.csv", "timeseries.csv"):
        assert open(os.path.join(out, f), "rb").read() == open(os.path.join(ref, f), "rb").read(), f
    # a write from the callback: the disk gets vx = 0.5 after step 100
    def push(s):
        if s.step_count == 100:
            s.particles["vx"][0] = 0.5
    sim = wetdem.Simulation(overrides=over)
    x0 = sim.particles["x"][0]
    sim.run(os.path.join(tmp, "cb_push"), callback=push, every=100)
    assert sim.step_count == 500 and abs(sim.particles["x"][0] - x0 - 0.5 * 400 * sim.dt) < 1e-12
    # False stops the run as Ctrl-C does; --resume completes it as if never stopped
    stop = os.path.join(tmp, "cb_stop")
    sim = wetdem.Simulation(overrides=over)
    assert sim.run(stop, callback=lambda s: s.step_count < 200, every=100) == 3
    with open(os.path.join(stop, "summary.json")) as f:
        summary = json.load(f)
    assert summary["status"] == "interrupted" and sim.step_count == 200, (summary["status"], sim.step_count)
    cli(["run", "--resume", stop, "-q"])
    assert open(os.path.join(stop, "final_state.csv"), "rb").read() == open(os.path.join(ref, "final_state.csv"), "rb").read()
    # an exception stops it the same way and is raised again
    def boom(s):
        if s.step_count == 300:
            raise KeyError("boom")
    sim = wetdem.Simulation(overrides=over)
    raised = os.path.join(tmp, "cb_raise")
    try:
        sim.run(raised, callback=boom, every=100)
    except KeyError as e:
        assert "boom" in str(e)
    else:
        raise AssertionError("the callback's exception was not raised again")
    with open(os.path.join(raised, "summary.json")) as f:
        assert json.load(f)["status"] == "interrupted"
    assert sim.step_count == 300
    expect_refused(lambda: wetdem.Simulation(overrides=over).run(os.path.join(tmp, "cb_bad"), callback=print, every=0),
                   "every = 0", "every ≥ 1")
    print("run(callback=, every=100): called at 100..400, outputs identical; a write applied; False and an exception "
          "stop with a checkpoint that --resume completes identically")


def test_from_arrays(tmp):
    over = disks(tmp, [-0.55, 0.55], "arrays_ref")
    ref = wetdem.Simulation(overrides=over)
    p = ref.particles
    p["vx"][slot(ref, 0)], p["vx"][slot(ref, 1)] = 0.5, -0.5
    rest = {k: v for k, v in over.items() if k != "particles.file"}
    sim = wetdem.Simulation.from_arrays(x=np.array([-0.55, 0.55]), y=[0.0, 0.0], d=[1.0, 1.0], vx=[0.5, -0.5],
                                        group=["system", 0], overrides=rest)
    assert sim.phase == "free" and len(sim.particles["x"]) == 2
    while not sim.finished:
        sim.step(100)
    while not ref.finished:
        ref.step(100)
    v = by_id(sim, "vx")
    e = (v[1] - v[0]) / 1.0
    assert abs(e / 0.5 - 1.0) < 0.005, e
    assert sim.state_hash == ref.state_hash
    expect_refused(lambda: wetdem.Simulation.from_arrays([0, 1], [0], [1, 1], overrides=rest), "'y' has 1 values")
    expect_refused(lambda: wetdem.Simulation.from_arrays([float("inf")], [0], [1], overrides=rest), "x[0] = inf",
                   "finite")
    expect_refused(lambda: wetdem.Simulation.from_arrays([0], [0], [1], group=["walls"], overrides=rest), "walls")
    print(f"from_arrays: two disks, e = {e:.5f}, the same state as from the particle file")


def test_stubs():
    """_wetdem.pyi names every public member of the compiled Simulation, and each has a docstring."""
    import ast
    pyi = os.path.join(os.path.dirname(wetdem.__file__), "_wetdem.pyi")
    tree = ast.parse(open(pyi).read())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Simulation")
    stub = {n.name for n in cls.body if isinstance(n, ast.FunctionDef)}
    stub |= {n.target.id for n in cls.body if isinstance(n, ast.AnnAssign)}
    real = {k for k in dir(wetdem.Simulation) if not k.startswith("__")}
    assert stub - {"__init__"} == real, (sorted(real - stub), sorted(stub - real - {"__init__"}))
    undocumented = [k for k in real if not k.startswith("_") and not (getattr(wetdem.Simulation, k).__doc__ or "").strip()]
    assert not undocumented, undocumented
    print(f"_wetdem.pyi: the {len(real)} members of Simulation, each with a docstring")


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_pywrite_")
    try:
        test_free_disk(tmp)
        test_collision(tmp)
        test_position_write_rebuilds(tmp)
        test_refused_writes(tmp)
        test_save_load(tmp)
        test_from_run(tmp)
        test_callback(tmp)
        test_from_arrays(tmp)
        test_stubs()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("python API (writes): all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
