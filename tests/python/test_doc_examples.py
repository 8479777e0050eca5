#!/usr/bin/env python3
"""The docs' shell examples run: every command listed in doc_examples.txt (next to this
file) is found verbatim in its README.md or docs/*.md file and runs with exit status 0.

Why: a documented command that no longer works (docs/sweeps.md's `wetdem plot DIR --
--totals` failed for a while) is found only by a user. The list is curated rather than
scraped, because most examples are full protocols (hours) or need earlier results: each
entry names the doc, the command as the doc spells it, the arguments that shorten it
(SHORT: a short shear-cell protocol through --set) and the placeholders to fill (DIR=out).
The commands run in order in one temporary directory, with the examples/ folder of the
source tree linked into it, so later ones use what earlier ones wrote (plot and render
read the runs made above). A command edited in the doc and not here fails the test, and
so does a listed command that fails.

Run by CTest with WETDEM_BINARY and WETDEM_SOURCE_DIR set.
"""
import os
import shlex
import subprocess
import sys
import tempfile
import time

BIN = os.environ.get("WETDEM_BINARY", "wetdem")
SRC = os.environ.get("WETDEM_SOURCE_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
LIST = os.path.join(os.path.dirname(os.path.abspath(__file__)), "doc_examples.txt")
# what the output of a listed command must contain (the scripts' options in the help)
EXPECT = {"wetdem plot --help": "--totals", "wetdem render --help": "--movie"}
SHORT = ["--set", "protocol.period=200", "--set", "protocol.servo_min_cycles=0", "--set", "protocol.servo_max_cycles=0",
         "--set", "protocol.fixed_min_cycles=0", "--set", "protocol.fixed_max_cycles=0",
         "--set", "protocol.measure_cycles=1", "--set", "protocol.compress_max_time=100", "-q"]


def entries():
    for n, line in enumerate(open(LIST), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        f = [x.strip() for x in line.split("|")]
        assert 2 <= len(f) <= 4, f"{LIST}:{n}: FILE | COMMAND [| EXTRA [| NAME=VALUE ...]]"
        yield n, f[0], f[1], f[2] if len(f) > 2 else "", f[3] if len(f) > 3 else ""


def argv(cmd, extra, subst):
    for s in filter(None, (x.strip() for x in subst.split(";"))):
        name, value = s.split("=", 1)
        assert name in cmd, f"placeholder {name} is not in: {cmd}"
        cmd = cmd.replace(name, value)
    args = shlex.split(cmd)
    if args[0] == "wetdem":
        args[0] = BIN
    elif args[0] in ("python3", "/usr/bin/python3"):
        args[0] = "/usr/bin/python3"
        args = [os.path.join(SRC, a) if a.startswith("python/") else a for a in args]
    for e in shlex.split(extra):
        args += SHORT if e == "SHORT" else [e]
    return args


def main():
    docs = {}
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        os.symlink(os.path.join(SRC, "examples"), os.path.join(tmp, "examples"))
        env = dict(os.environ, MPLBACKEND="Agg")
        for n, doc, cmd, extra, subst in entries():
            if doc != "setup":
                if doc not in docs:
                    docs[doc] = open(os.path.join(SRC, doc)).read()
                if cmd not in docs[doc]:
                    failures.append(f"{LIST}:{n}: {doc} no longer contains `{cmd}` (update the list with the doc)")
                    continue
            args = argv(cmd, extra, subst)
            t0 = time.time()
            r = subprocess.run(args, cwd=tmp, capture_output=True, text=True, env=env)
            print(f"{'ok ' if r.returncode == 0 else 'FAIL'} {time.time() - t0:5.1f} s  {doc}: {cmd}", flush=True)
            if r.returncode == 0 and cmd.split("#")[0].strip() in EXPECT and EXPECT[cmd.split("#")[0].strip()] not in r.stdout:
                failures.append(f"{LIST}:{n}: `{cmd}` does not show {EXPECT[cmd.split('#')[0].strip()]}:\n{r.stdout[-2000:]}")
            if r.returncode != 0:
                failures.append(f"{LIST}:{n}: {doc}: `{' '.join(args)}` exited {r.returncode}:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    if failures:
        print("\n\n".join(failures), file=sys.stderr)
        sys.exit(1)
    print("test_doc_examples: OK")


if __name__ == "__main__":
    main()
