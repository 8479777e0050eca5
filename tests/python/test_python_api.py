#!/usr/bin/env python3
"""The Python API (python/wetdem, docs/python.md) against the CLI and closed forms.

- the head-on two-disk collision driven from Python gives e = 0.5 within 0.5 %;
- .particles are views over the simulator's own arrays (same addresses, no
  copies), they keep the Simulation alive and fresh views track the state after a step;
- a bad override raises wetdem.InputError with exactly the message `wetdem run --set` prints;
- a Python loop of .step() ends in the same state hash as `wetdem run` for the same steps;
- .run(out) writes what `wetdem run` writes: final_state.csv byte-identical, same summary
  hash, and this object then holds the final state;
- read_run's DataFrames have exactly the CSV headers as columns, summary and config are dicts.

CTest runs it with PYTHONPATH=build/<preset>/python and WETDEM_BINARY; without the compiled
extension (no pybind11) it exits 77 (skipped) saying so.
"""
import gc
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(HERE, "..", ".."))
BIN = os.environ.get("WETDEM_BINARY", os.path.join(SRC, "build", "release", "apps", "wetdem", "wetdem"))

# a shear cell short enough for a test: 100 τc of compression, one cycle of each phase
# (T = 100 τc): 20000 steps, about half a second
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
    skip("the compiled extension wetdem._wetdem is not built (no pybind11-dev/python3-dev at configure time); "
         "apt install pybind11-dev python3-dev and re-run cmake")


def set_args(overrides):
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={'true' if v is True else 'false' if v is False else v}"]
    return out


def cli(args, check=True):
    r = subprocess.run([BIN] + args, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"wetdem {' '.join(args)} -> {r.returncode}\n{r.stderr}")
    return r


def two_disk_overrides(tmp, dt=0.002):
    csv = os.path.join(tmp, "head_on.csv")
    with open(csv, "w") as f:
        f.write("x,y,vx,vy,omega,d,group\n-0.55,0,0.5,0,0,1,system\n0.55,0,-0.5,0,0,1,system\n")
    return {"scenario.type": "particles", "particles.file": csv, "capillary.enabled": False, "time.dt": dt,
            "time.t_end": 3.0, "material.restitution": 0.5}


def test_restitution(tmp):
    sim = wetdem.Simulation(overrides=two_disk_overrides(tmp))
    assert sim.phase == "free", sim.phase
    dt = sim.dt
    def separation():
        p = sim.particles  # fresh views every step: particles may be re-sorted at rebuilds
        x = dict(zip(p["id"].tolist(), p["x"].tolist()))
        return abs(x[1] - x[0])
    prev = 1.0 - separation()
    t_in = t_out = None
    while not sim.finished:
        sim.step()
        ov = 1.0 - separation()
        if prev <= 0 < ov and t_in is None:
            t_in = sim.time - dt * ov / (ov - prev)
        if prev > 0 >= ov and t_out is None:
            t_out = sim.time - dt * ov / (ov - prev)
        prev = ov
    p = sim.particles
    v = dict(zip(p["id"].tolist(), p["vx"].tolist()))
    e = (v[1] - v[0]) / 1.0  # separation speed after / approach speed before (1)
    duration = t_out - t_in
    print(f"two disks from Python: e = {e:.5f} (closed form 0.5, error {abs(e / 0.5 - 1) * 100:.3f} %), "
          f"contact {duration:.5f} τc (closed form 1.0241), {sim.step_count} steps")
    assert abs(e / 0.5 - 1.0) < 0.005, e
    assert abs(duration / 1.0241 - 1.0) < 0.01, duration


def test_views_are_not_copies(tmp):
    sim = wetdem.Simulation(overrides=dict(SHORT))
    p = sim.particles
    names = ["x", "y", "vx", "vy", "omega", "d", "m", "id", "group", "fx", "fy", "torque"]
    for n in names:
        assert n in p, n
    addr = sim._buffer_addresses()
    n_all = len(p["x"])
    for n in names:
        a = p[n]
        assert a.__array_interface__["data"][0] == addr[n], f"{n}: the view is not over the simulator's array"
        assert not a.flags.owndata, n
        assert a.shape == (n_all,), (n, a.shape)
        # x, y, vx, vy, omega write into the state (test_python_write.py); the rest are read-only
        assert a.flags.writeable == (n in ("x", "y", "vx", "vy", "omega")), n
        if not a.flags.writeable:
            try:
                a[0] = a[0]
            except ValueError:
                pass
            else:
                raise AssertionError(f"{n}: view is writeable")
    assert p["x"].dtype == np.float64 and p["id"].dtype == np.int32 and p["group"].dtype == np.uint8
    # two accesses give views of the same memory, not copies
    assert np.shares_memory(sim.particles["x"], sim.particles["x"])
    assert sorted(p["id"].tolist()) == list(range(n_all))
    ns = sim.n_system
    assert set(p["group"][:ns].tolist()) == {0} and 0 not in set(p["group"][ns:].tolist())
    # a view keeps the Simulation alive: its base is the Simulation itself
    other = wetdem.Simulation(overrides=dict(SHORT))
    held = other.particles["x"]
    expected = held.copy()
    assert isinstance(held.base, wetdem.Simulation) and held.base is other
    del other
    gc.collect()
    assert np.array_equal(held, expected) and isinstance(held.base, wetdem.Simulation)
    del held
    # after a step the fresh views are over the (possibly moved) arrays and show the new state
    vy_before = sim.particles["vy"].copy()
    sim.step(50)
    q = sim.particles
    addr = sim._buffer_addresses()
    for n in names:
        assert q[n].__array_interface__["data"][0] == addr[n], n
    assert not np.array_equal(q["vy"], vy_before), "the state did not change after 50 steps"
    # between steps a held view is the live array: it equals a fresh one
    xv = sim.particles["x"]
    assert np.array_equal(xv, sim.particles["x"])
    print(f"views: {len(names)} arrays of {n_all} particles at the simulator's addresses, 5 writeable, the rest read-only; "
          f"they follow the state after step()")


def test_bad_overrides():
    cases = [({"material.muu": 0.3}, "material.muu=0.3"),
             ({"material.restitution": 2.0}, "material.restitution=2.0"),
             ({"time.dt": "abc"}, "time.dt=abc"),
             ({"material.slip_rule": "foo"}, "material.slip_rule=foo"),
             ({"protocol.measure_cycles": 0}, "protocol.measure_cycles=0")]
    for overrides, assignment in cases:
        r = cli(["config", "--set", assignment], check=False)
        assert r.returncode == 2, (assignment, r.returncode)
        expected = r.stderr.strip()
        assert expected.startswith("wetdem: error: "), expected
        expected = expected[len("wetdem: error: "):]
        try:
            wetdem.Simulation(overrides=overrides)
        except wetdem.InputError as e:
            assert isinstance(e, ValueError)
            assert str(e) == expected, f"\n python: {e}\n    cli: {expected}"
        else:
            raise AssertionError(f"{overrides}: no exception")
    # a contradiction found when the scenario is built (a periodic box too small): the
    # message of `wetdem run`
    small = {"scenario.type": "particles", "particles.file": os.path.join(SRC, "examples", "two_disks.csv"),
             "time.t_end": 1.0, "domain.periodic_x": True, "domain.xlo": -1.0, "domain.xhi": 1.0}
    with tempfile.TemporaryDirectory() as tmp:
        r = cli(["run", "--out", os.path.join(tmp, "o"), "-q"] + set_args(small), check=False)
    assert r.returncode == 2, r.returncode
    try:
        wetdem.Simulation(overrides=small)
    except wetdem.InputError as e:
        assert "wetdem: error: " + str(e) == r.stderr.strip(), f"\n python: {e}\n    cli: {r.stderr}"
    else:
        raise AssertionError("a periodic box too small was accepted")
    try:
        wetdem.Simulation(overrides={"material.mu": [0.3]})
    except TypeError:
        pass
    else:
        raise AssertionError("a list value was accepted")
    try:
        wetdem.Simulation(config=os.path.join(SRC, "examples", "no_such_file.toml"))
    except wetdem.InputError:
        pass
    else:
        raise AssertionError("a missing config file was accepted")
    # threads as the CLI takes them (--threads 1 to 1024), at construction and as a property
    two = {"scenario.type": "particles", "particles.file": os.path.join(SRC, "examples", "two_disks.csv"), "time.t_end": 1.0}
    for n in (0, -3, 1025):
        try:
            wetdem.Simulation(overrides=two, threads=n)
        except wetdem.InputError as e:
            assert "allowed 1 to 1024" in str(e), str(e)
        else:
            raise AssertionError(f"threads={n} accepted at construction")
        sim = wetdem.Simulation(overrides=two)
        try:
            sim.threads = n
        except wetdem.InputError as e:
            assert "allowed 1 to 1024" in str(e), str(e)
        else:
            raise AssertionError(f"sim.threads = {n} accepted")
        assert sim.threads == 1, sim.threads
    print(f"bad overrides: {len(cases)} cases raise wetdem.InputError with the CLI's message")


def test_state_hash_matches_cli(tmp):
    steps = 1500  # compression of the default cell
    over = dict(SHORT)
    over["time.t_end"] = steps * 0.02
    out = os.path.join(tmp, "cli_hash")
    cli(["run", "--out", out, "-q"] + set_args(over))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    sim = wetdem.Simulation(overrides=over)
    for _ in range(steps):
        sim.step()
    assert sim.finished and sim.step_count == summary["steps"] == steps, (sim.step_count, summary["steps"])
    h = f"{sim.state_hash:016x}"
    print(f"state hash after {steps} steps: Python loop {h}, CLI {summary['state_hash']}")
    assert h == summary["state_hash"]


def test_config_file_matches_cli(tmp):
    # a TOML file (as an os.PathLike) whose particles.file is relative to the file
    cfg = pathlib.Path(SRC) / "examples" / "two_disks.toml"
    out = os.path.join(tmp, "cli_two")
    cli(["run", str(cfg), "--out", out, "-q"])
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    sim = wetdem.Simulation(config=cfg)
    assert sim.phase == "free" and len(sim.particles["x"]) == 2
    while sim.step(100):
        pass
    assert sim.finished and sim.step_count == summary["steps"]
    assert f"{sim.state_hash:016x}" == summary["state_hash"]
    print(f"examples/two_disks.toml: step(100) loop to the end = wetdem run ({summary['steps']} steps, same hash)")


def test_run_matches_cli_and_readers(tmp):
    cli_out, py_out = os.path.join(tmp, "cli_run"), os.path.join(tmp, "py_run")
    cli(["run", "--out", cli_out, "-q"] + set_args(SHORT))
    sim = wetdem.Simulation(overrides=dict(SHORT))
    assert sim.run(pathlib.Path(py_out)) == 0
    for name in ("final_state.csv", "cycles.csv", "alpha_bins.csv", "timeseries.csv", "config.toml"):
        with open(os.path.join(cli_out, name), "rb") as a, open(os.path.join(py_out, name), "rb") as b:
            assert a.read() == b.read(), f"{name} differs between wetdem run and Simulation.run"
    assert os.path.exists(os.path.join(py_out, "checkpoint.bin"))
    run = wetdem.read_run(py_out)
    assert run.summary["status"] == "complete"
    assert run.summary["state_hash"] == f"{sim.state_hash:016x}", "run() did not leave the final state"
    assert sim.step_count == run.summary["steps"] and sim.phase == "done" and sim.finished
    # read_run: the DataFrames' columns are the CSV headers
    for attr, name in (("timeseries", "timeseries.csv"), ("cycles", "cycles.csv"), ("alpha_bins", "alpha_bins.csv"),
                       ("final_state", "final_state.csv")):
        with open(os.path.join(py_out, name)) as f:
            header = f.readline().rstrip("\n").split(",")
            nrows = sum(1 for line in f if line.strip())
        df = getattr(run, attr)
        assert list(df.columns) == header, (name, list(df.columns), header)
        assert len(df) == nrows, (name, len(df), nrows)
    assert isinstance(run.config, dict) and run.config["protocol"]["period"] == 100.0
    assert run.cfg("capillary", "enabled") is True
    assert set(run.cycles["phase"]) == {"shear_servo", "shear_fixed", "measure"}
    fs = run.final_state
    assert fs["id"].tolist() == sorted(fs["id"].tolist()) and len(fs) == len(sim.particles["x"])
    # the Python state after run() is the final state
    p = sim.particles
    order = np.argsort(p["id"])
    assert np.array_equal(p["x"][order], fs["x"].to_numpy())
    # a second run() of a stepped Simulation is refused
    try:
        sim.run(os.path.join(tmp, "again"))
    except ValueError:
        pass
    else:
        raise AssertionError("run() of a stepped simulation was accepted")
    print(f"run(): {run.summary['steps']} steps, outputs identical to wetdem run; read_run columns = CSV headers")


def test_state_dicts(tmp):
    sim = wetdem.Simulation(overrides=dict(SHORT))
    sim.step(1000)
    led, st = sim.ledger, sim.stored
    for k in ("e_w", "e_bb", "e_damp_n", "e_damp_t", "e_slip", "e_l_direct", "n_formed", "n_ruptured"):
        assert k in led, k
    for k in ("e_kin", "e_kin_rot", "e_el_n", "e_el_t", "e_cap", "e_cap_overlap", "e_grav", "n_contacts", "n_bridges",
              "max_overlap"):
        assert k in st, k
    assert abs(led["e_l_direct"] - (led["e_damp_n"] + led["e_damp_t"] + led["e_slip"])) < 1e-12
    c = sim.contacts
    for k in ("i", "j", "fn", "ft", "bridge", "S"):
        assert k in c, k
    assert int(c["contact"].sum()) == st["n_contacts"] and int(c["bridge"].sum()) == st["n_bridges"]
    assert np.all(c["S"][c["contact"]] <= 0) and np.all(c["fn"][~c["contact"]] == 0)
    pr, sx = sim.pressures, sim.stress
    assert pr["p_cf"] == 0.5 * (pr["p1"] + pr["p2"]) and sx["step"] == 1000
    assert sim.phase == "compress" and sim.cycle == 0 and abs(sim.time - 20.0) < 1e-9
    # the CLI's timeseries row at step 1000 has the same values
    out = os.path.join(tmp, "cli_dicts")
    over = dict(SHORT)
    over["time.t_end"] = 20.0
    cli(["run", "--out", out, "-q"] + set_args(over))
    ts = wetdem.read_run(out).timeseries
    row = ts[ts["step"] == 1000].iloc[0]
    for k in ("e_w", "e_bb", "e_damp_n", "e_slip", "n_formed"):
        assert row[k] == led[k], (k, row[k], led[k])
    for k in ("e_kin", "e_el_n", "e_cap", "n_contacts", "n_bridges"):
        assert row[k] == st[k], (k, row[k], st[k])
    for k in ("p1", "p2", "p_cf", "gap"):
        assert row[k] == pr[k], (k, row[k], pr[k])
    for k in ("sxx", "sxy", "syy", "p_stress"):
        assert row[k] == sx[k], (k, row[k], sx[k])
    print("ledger, stored, pressures, stress: equal to the CLI's timeseries row at step 1000")


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_pyapi_")
    try:
        test_restitution(tmp)
        test_views_are_not_copies(tmp)
        test_bad_overrides()
        test_state_hash_matches_cli(tmp)
        test_config_file_matches_cli(tmp)
        test_run_matches_cli_and_readers(tmp)
        test_state_dicts(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("python API: all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
