#!/usr/bin/env python3
"""wetdem.read_run / wetdem.read_sweep (python/wetdem/_readers.py), and the interpreter
`wetdem plot` / `wetdem render` pick.

- The readers are pure Python: the source tree's python/wetdem imports without the
  compiled extension (have_extension False, Simulation raises ImportError saying how to
  build it) and reads a run the CLI wrote: DataFrames with exactly the CSV headers as
  columns (a stream still being written, NAME.partial, too, without its half last line),
  summary.json and config.toml as dicts.
- read_sweep of a two-run sweep: .table has sweep.csv's columns, .runs its run directories,
  .cycles every run's cycles.csv with `run` and `dir` in front, .summary/.config per run.
- `wetdem render` says which python3 it runs: the one on PATH when it has numpy,
  matplotlib and pandas, else Debian's /usr/bin/python3.

CTest runs it with WETDEM_BINARY and WETDEM_SOURCE_DIR; it needs only the wetdem binary.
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
SHORT = ["--set", "protocol.compress_max_time=100", "--set", "protocol.period=100", "--set",
         "protocol.servo_max_cycles=1", "--set", "protocol.fixed_max_cycles=1", "--set", "protocol.measure_cycles=1",
         "--set", "output.every=500"]

# the source tree's package (pure Python), whatever PYTHONPATH says
sys.path.insert(0, os.path.join(SRC, "python"))
for k in [m for m in sys.modules if m == "wetdem" or m.startswith("wetdem.")]:
    del sys.modules[k]
sys.path = [p for p in sys.path if not os.path.isdir(os.path.join(p, "wetdem")) or
            os.path.abspath(p) == os.path.abspath(os.path.join(SRC, "python"))]
import wetdem  # noqa: E402


def header(path):
    with open(path) as f:
        return f.readline().rstrip("\n").split(",")


def test_pure_python_run(tmp):
    assert os.path.dirname(wetdem.__file__) == os.path.abspath(os.path.join(SRC, "python", "wetdem")), wetdem.__file__
    assert not wetdem.have_extension, "the source tree's package should have no compiled part"
    try:
        wetdem.Simulation()
    except ImportError as e:
        assert "cmake" in str(e) and "read_run" in str(e), e
    else:
        raise AssertionError("Simulation without the extension did not raise")
    out = os.path.join(tmp, "run")
    subprocess.run([BIN, "run", "--out", out, "-q"] + SHORT, check=True)
    run = wetdem.read_run(out)
    for attr in ("timeseries", "cycles", "alpha_bins", "final_state"):
        df = getattr(run, attr)
        assert list(df.columns) == header(os.path.join(out, attr + ".csv")), attr
    assert run.summary["status"] == "complete" and isinstance(run.config, dict)
    assert run.config["protocol"]["period"] == 100.0 and run.cfg("protocol", "measure_cycles") == 1
    assert run.cycles["phase"].tolist() == ["shear_servo", "shear_fixed", "measure"]
    assert run.final_state["group"].isin(["system", "fixed", "driven"]).all()
    # events.csv (on by default in the shear cell): its rows add up to the ledger
    ev = run.events
    assert list(ev.columns) == header(os.path.join(out, "events.csv"))
    assert ev.attrs["units"]["energy"] == "energy" and ev.attrs["units"]["gap"] == "d̄", ev.attrs
    assert set(ev["kind"]) <= {"form_contact", "form_distance", "rupture"}
    led, tot = run.summary["ledger"], run.events_ledger()
    assert tot["n_formed"] == led["n_formed"] and tot["n_ruptured"] == led["n_ruptured"] > 0, (tot, led)
    assert abs(tot["e_bb"] - led["e_bb"]) <= 1e-12 * max(1.0, led["e_bb"]), (tot, led)
    assert abs(tot["e_bf"] - led["e_bf"]) <= 1e-12, (tot, led)
    assert "e_bb_count" in run.cycles.columns
    # a stream being written: NAME.partial, the half-written last line left out
    part = os.path.join(tmp, "partial")
    os.makedirs(part)
    with open(os.path.join(out, "timeseries.csv")) as f:
        text = f.read()
    lines = text.splitlines(keepends=True)
    with open(os.path.join(part, "timeseries.csv.partial"), "w") as f:
        f.write("".join(lines[:5]) + lines[5][:17])
    ts = wetdem.read_run(part).timeseries
    assert len(ts) == 4 and list(ts.columns) == header(os.path.join(out, "timeseries.csv"))
    assert wetdem.read_run(part).cycles is None and wetdem.read_run(part).summary is None
    try:
        wetdem.read_run(os.path.join(tmp, "nope"))
    except wetdem.ReadError:
        pass
    else:
        raise AssertionError("read_run of a missing directory did not raise")
    print(f"read_run (pure Python): 4 tables with the CSV headers, summary, config; a .partial stream")


def test_sweep(tmp):
    sweep_file = os.path.join(tmp, "two.toml")
    with open(sweep_file, "w") as f:
        f.write('[set]\n"protocol.compress_max_time" = 100.0\n"protocol.period" = 100.0\n'
                '"protocol.servo_max_cycles" = 1\n"protocol.fixed_max_cycles" = 1\n"protocol.measure_cycles" = 1\n'
                '[grid]\n"protocol.p_init" = [0.1, 0.2]\n')
    out = os.path.join(tmp, "sweep")
    subprocess.run([BIN, "sweep", sweep_file, "--jobs", "2", "--out", out, "-q"], check=True)
    sw = wetdem.read_sweep(out)
    assert list(sw.table.columns) == header(os.path.join(out, "sweep.csv"))
    assert len(sw.table) == 2 and (sw.complete()["status"] == "complete").all()
    assert list(sw.runs) == sw.table["dir"].tolist()
    cyc = sw.cycles
    assert list(cyc.columns[:2]) == ["run", "dir"]
    first = sw.table["dir"][0]
    assert list(cyc.columns[2:]) == header(os.path.join(out, first, "cycles.csv"))
    assert len(cyc) == sum(len(r.cycles) for r in sw.runs.values())
    assert set(sw.summary) == set(sw.table["dir"]) and all(s["status"] == "complete" for s in sw.summary.values())
    assert sorted(c["protocol"]["p_init"] for c in sw.config.values()) == [0.1, 0.2]
    for attr in ("timeseries", "alpha_bins", "final_state"):
        assert getattr(sw, attr) is not None and "dir" in getattr(sw, attr), attr
    print(f"read_sweep: {len(sw.table)} runs, table = sweep.csv, {len(cyc)} cycle rows with run and dir")


def python_line(env):
    r = subprocess.run([BIN, "render", os.path.join(SRC, "examples")], capture_output=True, text=True, env=env)
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("wetdem: running render.py with")]
    assert lines, r.stderr
    return lines[0]


def test_python_choice(tmp):
    fake = os.path.join(tmp, "fakebin")
    os.makedirs(fake)
    with open(os.path.join(fake, "python3"), "w") as f:
        f.write("#!/bin/sh\nexit 1\n")  # a python3 without numpy and matplotlib
    os.chmod(os.path.join(fake, "python3"), 0o755)
    env = dict(os.environ)
    env["PATH"] = fake + ":" + env.get("PATH", "")
    line = python_line(env)
    assert "/usr/bin/python3" in line and "lacks" in line and fake in line, line
    print(" ", line)
    env["PATH"] = "/usr/bin:" + os.environ.get("PATH", "")
    line = python_line(env)
    assert "/usr/bin/python3" in line and "on PATH" in line, line
    print(" ", line)
    # a venv-like python3 that has them: a wrapper around Debian's
    good = os.path.join(tmp, "goodbin")
    os.makedirs(good)
    with open(os.path.join(good, "python3"), "w") as f:
        f.write('#!/bin/sh\nexec /usr/bin/python3 "$@"\n')
    os.chmod(os.path.join(good, "python3"), 0o755)
    env["PATH"] = good + ":" + os.environ.get("PATH", "")
    line = python_line(env)
    assert os.path.join(good, "python3") in line and "has numpy" in line, line
    print(" ", line)


def main():
    tmp = tempfile.mkdtemp(prefix="wetdem_readers_")
    try:
        test_pure_python_run(tmp)
        test_sweep(tmp)
        test_python_choice(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("readers: all passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
