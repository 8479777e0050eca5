"""wetdem from Python: drive simulations, read their outputs (docs/python.md).

    import wetdem
    sim = wetdem.Simulation(overrides={"protocol.period": 500.0})   # None: the built-in default
    sim.step(1000); sim.particles["x"]; sim.ledger; sim.stored
    sim.run("out")                                                   # what `wetdem run` writes
    run = wetdem.read_run("out"); run.cycles; run.summary; run.config
    sweep = wetdem.read_sweep("sweep_quick"); sweep.table; sweep.cycles

The readers (read_run, read_sweep) are pure Python (pandas); Simulation is the compiled
extension wetdem._wetdem, built by the project's CMake build into build/<preset>/python/wetdem/
(PYTHONPATH=build/release/python) and installed by `cmake --install`.
"""
import os as _os
import sys as _sys

from ._readers import (ReadError, Run, Sweep, is_run_dir, is_sweep_dir, read_csv, read_run, read_snapshot, read_sweep,
                       read_trajectory, read_vti, read_vtp, stream_path)

__all__ = ["read_run", "read_sweep", "Run", "Sweep", "ReadError", "read_csv", "stream_path", "is_run_dir",
           "is_sweep_dir", "read_vtp", "read_vti", "read_snapshot", "read_trajectory", "Simulation", "InputError", "RuntimeError", "HealthError", "have_extension", "find_binary"]


def _other_python(d):
    """The reason the compiled extension in folder d cannot load here when it was built for
    another Python (its ABI tag, e.g. cpython-311, is not one this interpreter loads), or
    None. Without it the import fails with Python's misleading "partially initialized
    module ... (most likely due to a circular import)"."""
    import importlib.machinery
    import re
    sos = sorted(n for n in _os.listdir(d) if n.startswith("_wetdem.") and n.endswith(".so"))
    if not sos or any(n == "_wetdem" + s for n in sos for s in importlib.machinery.EXTENSION_SUFFIXES):
        return None
    built = []
    for n in sos:
        m = re.match(r"_wetdem\.cpython-(\d)(\d+)", n)
        built.append(f"Python {m.group(1)}.{m.group(2)}" if m else n)
    here = f"Python {_sys.version_info.major}.{_sys.version_info.minor}"
    return (f"the compiled extension {', '.join(sos)} in {d} was built for {' and '.join(built)}, but this is "
            f"{here} ({_sys.executable}): run with the interpreter of the build (the configure step names it: "
            "\"-- Python module: building wetdem for ...\"; by default Debian's /usr/bin/python3), or configure with "
            f"-DWETDEM_PYTHON_EXECUTABLE={_sys.executable} and rebuild")


def _find_extension():
    """Import wetdem._wetdem; when this package is the source tree's python/wetdem (no
    compiled part), look for a built one in another wetdem/ folder on sys.path (for example
    PYTHONPATH=build/release/python while a script of the source tree's python/ runs)."""
    here = _os.path.dirname(_os.path.abspath(__file__))
    try:
        from . import _wetdem
        return _wetdem, None
    except ImportError as e:
        has_so = any(n.startswith("_wetdem.") and n.endswith(".so") for n in _os.listdir(here))
        first = (_other_python(here) or e) if has_so else f"no _wetdem*.so in {here} or in a wetdem/ folder on sys.path"
        for entry in _sys.path:
            d = _os.path.join(_os.path.abspath(entry or "."), "wetdem")
            if _os.path.normpath(d) == _os.path.normpath(here) or not _os.path.isdir(d):
                continue
            if any(n.startswith("_wetdem.") and n.endswith(".so") for n in _os.listdir(d)):
                other = _other_python(d)
                if other:
                    return None, other
                __path__.append(d)  # noqa: F821 - the package's search path
                try:
                    from . import _wetdem
                    return _wetdem, None
                except ImportError as e:
                    return None, e
        return None, first


def find_binary():
    """The `wetdem` command of this package's build or install, for running the CLI
    (`wetdem sweep`, `wetdem plot`) from Python: $WETDEM_BINARY when set; else the one
    beside the compiled module's folder (the build tree: build/<preset>/python/wetdem ->
    build/<preset>/apps/wetdem/wetdem; an install: <prefix>/lib/python3.X/dist-packages/wetdem
    -> <prefix>/bin/wetdem); else `wetdem` on PATH. Raises FileNotFoundError naming the
    places looked at."""
    import shutil
    env = _os.environ.get("WETDEM_BINARY")
    if env:
        if _os.path.isfile(env) and _os.access(env, _os.X_OK):
            return _os.path.abspath(env)
        raise FileNotFoundError(f"WETDEM_BINARY={env}: not an executable file")
    pkg = _os.path.dirname(_os.path.abspath(getattr(_ext, "__file__", None) or __file__))
    up = _os.path.dirname(pkg)
    tried = [_os.path.join(_os.path.dirname(up), "apps", "wetdem", "wetdem"),  # build/<preset>/python/wetdem
             _os.path.join(up, "..", "..", "..", "bin", "wetdem")]  # <prefix>/lib/python3.X/dist-packages/wetdem
    for c in tried:
        if _os.path.isfile(c) and _os.access(c, _os.X_OK):
            return _os.path.normpath(_os.path.abspath(c))
    on_path = shutil.which("wetdem")
    if on_path:
        return _os.path.abspath(on_path)
    raise FileNotFoundError("cannot find the wetdem command: not beside this package (" +
                            ", ".join(_os.path.normpath(c) for c in tried) +
                            ") nor on PATH; set WETDEM_BINARY to it")


_ext, _ext_error = _find_extension()
have_extension = _ext is not None
_ext_other_python = isinstance(_ext_error, str) and " was built for Python" in _ext_error

def _from_arrays(x, y, d, vx=None, vy=None, omega=None, group=None, path=None, config=None, overrides=None,
                 threads=1):
    """A `particles` scenario (scenario.type = "particles") of these disks: positions x, y,
    diameters d, velocities vx, vy and spins omega (default 0), groups (names "system",
    "fixed", "driven" or codes 0, 1, 2; default "system"), all 1-D of one length, written as
    the scenario's particle file (`path`, default a file in a temporary folder that lives as
    long as this process) and read back by the engine with its own checks (the CLI's
    messages, as InputError). `config`, `overrides` as for Simulation (the box:
    domain.*, the laws: material.*, time.dt, time.t_end ...); a run() of it records the
    file in config.toml, so give `path` for a run to keep."""
    import math
    import tempfile
    cols = {"x": x, "y": y, "d": d}
    n = None
    for k, v in list(cols.items()):
        v = [float(a) for a in v]
        if n is not None and len(v) != n:
            raise InputError(f"from_arrays: '{k}' has {len(v)} values, 'x' has {n}: allowed arrays of one length")
        n = len(v)
        cols[k] = v
    for k, v in (("vx", vx), ("vy", vy), ("omega", omega)):
        v = [0.0] * n if v is None else [float(a) for a in v]
        if len(v) != n:
            raise InputError(f"from_arrays: '{k}' has {len(v)} values, 'x' has {n}: allowed arrays of one length")
        cols[k] = v
    names = group_names()
    g = ["system"] * n if group is None else [names[int(a)] if not isinstance(a, str) and 0 <= int(a) < len(names)
                                                else str(a) for a in group]
    if len(g) != n:
        raise InputError(f"from_arrays: 'group' has {len(g)} values, 'x' has {n}: allowed arrays of one length")
    if n == 0:
        raise InputError("from_arrays: no particles (allowed: at least one)")
    for k in ("x", "y", "vx", "vy", "omega", "d"):
        for i, a in enumerate(cols[k]):
            if not math.isfinite(a):
                raise InputError(f"from_arrays: {k}[{i}] = {a}: allowed a finite number")
    if path is None:
        global _arrays_dir
        if _arrays_dir is None:
            _arrays_dir = tempfile.TemporaryDirectory(prefix="wetdem_arrays_")
        path = _os.path.join(_arrays_dir.name, f"particles_{_os.getpid()}_{id(cols)}.csv")
    path = _os.path.abspath(_os.fspath(path))
    with open(path, "w", encoding="utf-8") as f:
        f.write("x,y,vx,vy,omega,d,group\n")
        for i in range(n):
            f.write(",".join(repr(cols[k][i]) for k in ("x", "y", "vx", "vy", "omega", "d")) + f",{g[i]}\n")
    over = dict(overrides or {})
    over.setdefault("scenario.type", "particles")
    over["particles.file"] = path
    return Simulation(config=config, overrides=over, threads=threads)


_arrays_dir = None

if have_extension:
    Simulation = _ext.Simulation
    Simulation.from_arrays = staticmethod(_from_arrays)
    InputError = _ext.InputError
    RuntimeError = _ext.RuntimeError  # noqa: A001 - wetdem.RuntimeError, a subclass of the builtin
    HealthError = _ext.HealthError
    group_names = _ext.group_names
    __version__ = _ext.__version__
else:
    class InputError(ValueError):
        """Bad input (config key or value, file): the message names it."""

    class RuntimeError(RuntimeError):  # noqa: A001
        """The run failed (numerical health check, I/O)."""

    class HealthError(RuntimeError):
        """A numerical health check failed."""

    class Simulation:
        """Placeholder: the compiled extension wetdem._wetdem is not available."""

        def __init__(self, *args, **kwargs):
            if _ext_other_python:
                raise ImportError(f"wetdem.Simulation: {_ext_error}")
            raise ImportError(
                "wetdem.Simulation needs the compiled extension wetdem._wetdem, which was not found "
                f"({_ext_error}). Build it (cmake --preset release && cmake --build --preset release; "
                "needs Debian's pybind11-dev and python3-dev) and set PYTHONPATH=build/release/python, "
                "or install it with cmake --install. read_run and read_sweep work without it.")

    def group_names():
        return ["system", "fixed", "driven"]

    __version__ = "unknown"
