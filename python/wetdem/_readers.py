"""Readers of wetdem's output directories (docs/outputs.md, docs/sweeps.md), in pure Python.

read_run(DIR) reads one run directory, read_sweep(DIR) a sweep directory. The CSV files
become pandas DataFrames with exactly the files' columns, summary.json a dict (json) and
config.toml a dict (tomllib). A stream a run is still writing is read from NAME.partial
(its last line only when complete), so a run or sweep in progress can be read too.
Every part is read on first use and kept; a part that is absent is None.

Why here and not in the compiled extension: plotting and rendering must work where the
extension is not built, so this module needs only pandas (Debian: python3-pandas).
"""
import io
import json
import os

try:  # Python 3.11+
    import tomllib
except ImportError:  # pragma: no cover - Python < 3.11
    tomllib = None

__all__ = ["ReadError", "Run", "Sweep", "read_run", "read_sweep", "read_csv", "stream_path", "is_run_dir",
           "is_sweep_dir", "read_vtp", "read_vti", "read_snapshot", "read_trajectory"]

RUN_CSVS = ("timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv", "events.csv")


class ReadError(RuntimeError):
    """An output directory or file is missing or unreadable; the message says which."""


def stream_path(path):
    """`path`, or `path.partial` while a run is still writing it; None when neither exists."""
    for p in (path, path + ".partial"):
        if os.path.exists(p):
            return p
    return None


def read_csv(path):
    """A wetdem CSV file (header row, then rows) as a pandas DataFrame with its columns.

    'nan' cells are NaN. Of a stream still being written only the complete lines are
    read. An empty file is an empty DataFrame."""
    import pandas as pd

    with open(path, "r", newline="", encoding="utf-8") as f:
        text = f.read()
    if path.endswith(".partial") and not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]  # a half-written last line
    if not text.strip():
        return pd.DataFrame()
    try:
        # round_trip: the files hold shortest round-trip numbers; pandas' default parser is
        # off by an ulp now and then
        return pd.read_csv(io.StringIO(text), keep_default_na=False, na_values=["nan", "NaN", "-nan", ""],
                           float_precision="round_trip")
    except Exception as e:  # pandas' ParserError and friends
        raise ReadError(f"{path}: not a readable CSV file ({e})") from e


_VTK_TYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt64": "<u8", "UInt32": "<u4",
              "Int8": "<i1", "UInt8": "<u1"}


def read_vtp(path):
    """A VTK PolyData file as wetdem writes it (snapshots/*.vtp, docs/visualization.md):
    {"field": {name: value}, "points": (n, 3) array, name: array} for every point or cell
    array ((n,) or (n, k)); ASCII or base64 encoding (output.vtk_encoding)."""
    import base64
    import xml.etree.ElementTree as ET

    import numpy as np

    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise ReadError(f"{path}: not a readable VTK file ({e})") from e
    header = _VTK_TYPES.get(root.get("header_type", "UInt32"), "<u4")

    def array(el):
        dt = _VTK_TYPES.get(el.get("type"))
        if dt is None:
            raise ReadError(f"{path}: DataArray {el.get('Name')}: type {el.get('type')} is not one wetdem writes")
        text = el.text or ""
        if el.get("format", "ascii") == "binary":
            raw = base64.b64decode("".join(text.split()))
            nh = np.dtype(header).itemsize
            nbytes = int(np.frombuffer(raw[:nh], dtype=header)[0])
            a = np.frombuffer(raw[nh:nh + nbytes], dtype=dt).copy()
        else:
            a = np.array(text.split(), dtype=np.float64).astype(dt) if dt.startswith("<f") else \
                np.array([int(v) for v in text.split()], dtype=dt)
        k = int(el.get("NumberOfComponents", "1"))
        return a.reshape(-1, k) if k > 1 else a

    out = {"field": {}}
    for el in root.iter("FieldData"):
        for da in el.findall("DataArray"):
            a = array(da)
            out["field"][da.get("Name")] = a[0].item() if a.size == 1 else a
    for tag in ("Points", "PointData", "CellData", "Lines", "Verts"):
        for el in root.iter(tag):
            for da in el.findall("DataArray"):
                name = da.get("Name")
                out["points" if tag == "Points" else name if tag in ("PointData", "CellData") else f"{tag.lower()}_{name}"] = array(da)
    return out


def read_snapshot(path):
    """A particles_NNNNNN.vtp snapshot as a DataFrame in id order (the order of
    final_state.csv): id, x, y, vx, vy, omega, d, group, wall, fx, fy, torque and the other
    point arrays (fn_total, fn_norm, n_contacts, n_bridges, d2min); the field data (step,
    TimeValue, alpha_deg, cycle) in .attrs."""
    import numpy as np
    import pandas as pd

    v = read_vtp(path)
    if "points" not in v or "id" not in v:
        raise ReadError(f"{path}: not a wetdem particle snapshot (no Points or id array)")
    cols = {"id": v["id"], "x": v["points"][:, 0], "y": v["points"][:, 1]}
    for name, a in v.items():
        if name in ("field", "points", "id") or name.startswith(("lines_", "verts_")):
            continue
        if name == "velocity":
            cols["vx"], cols["vy"] = a[:, 0], a[:, 1]
        elif name == "force":
            cols["fx"], cols["fy"] = a[:, 0], a[:, 1]
        elif name == "radius":
            cols["d"] = 2.0 * a
        elif a.ndim == 1:
            cols[name] = a
    df = pd.DataFrame(cols).iloc[np.argsort(v["id"], kind="stable")].reset_index(drop=True)
    df.attrs.update(v["field"])
    return df


def read_trajectory(path):
    """trajectory.h5 (H5MD, output.h5md; needs h5py) or trajectory.gsd (GSD, output.gsd;
    needs gsd) as a dict of NumPy arrays: step (F,), time (F,), and per frame in id order
    position, velocity (F, N, 2), spin (F, N), plus id, diameter, group (N,). GSD positions
    are stored relative to the box centre (shifted back here by the frames' origin) as 32-bit
    floats, and GSD has no spins (None); trajectory.h5 holds the exact doubles."""
    import numpy as np

    if path.endswith(".h5"):
        try:
            import h5py
        except ImportError as e:
            raise ReadError(f"{path}: reading H5MD needs h5py (apt install python3-h5py)") from e
        with h5py.File(path, "r") as f:
            g = f["particles/all"]
            out = {"step": g["position/step"][()] if "step" in g["position"] else None,
                   "time": g["position/time"][()] if "time" in g["position"] else None,
                   "position": g["position/value"][()], "velocity": g["velocity/value"][()],
                   "spin": g["spin/value"][()], "id": g["id"][()], "diameter": g["diameter"][()],
                   "group": g["species"][()]}
        return out
    if path.endswith(".gsd"):
        try:
            import gsd.hoomd
        except ImportError as e:
            raise ReadError(f"{path}: reading GSD needs gsd (apt install python3-gsd)") from e
        with gsd.hoomd.open(path, "rb") as t:
            frames = list(t)
        steps, times, pos, vel = [], [], [], []
        for fr in frames:
            steps.append(fr.configuration.step)
            times.append(float(np.asarray(fr.log.get("wetdem/t", [np.nan])).ravel()[0]))
            origin = np.asarray(fr.log.get("wetdem/box_origin", [0.0, 0.0]), dtype=np.float64).ravel()[:2]
            pos.append(np.asarray(fr.particles.position, dtype=np.float64)[:, :2] + origin)
            vel.append(np.asarray(fr.particles.velocity, dtype=np.float64)[:, :2])
        last = frames[-1].particles if frames else None
        return {"step": np.array(steps), "time": np.array(times), "position": np.array(pos),
                "velocity": np.array(vel), "spin": None,
                "id": np.arange(last.N) if last is not None else np.array([], dtype=int),
                "diameter": np.asarray(last.diameter) if last is not None else None,
                "group": np.asarray(last.typeid) if last is not None else None}
    raise ReadError(f"{path}: not a trajectory file (trajectory.h5 or trajectory.gsd)")


MAP_CHANNELS = ("e_damp_n", "e_damp_t", "e_slip", "e_bb", "n_ruptured")


def read_vti(path):
    """One map of the profiles (OUT/maps/*.vti, profiles.map; docs/outputs.md) as numpy arrays:
    {"cycle" (the cycle or window number), "n_samples", "x", "y" (cell centres, d̄),
    "x_edges", "y_edges", "dx", "dy", and per cell, shaped (ny, nx) with [iy, ix]:
    "e_damp_n", "e_damp_t", "e_slip", "e_bb", "n_ruptured" (the cell's share of the total;
    Σ = the cycle's channel total; ÷ dx dy for a density), "phi", "vx", "vy" (NaN where
    no disk was sampled: the file holds 0 there)}."""
    import xml.etree.ElementTree as ET

    import numpy as np

    try:
        img = ET.parse(path).getroot().find("ImageData")
    except (OSError, ET.ParseError) as e:
        raise ReadError(f"{path}: not a readable VTK file ({e})") from e
    if img is None:
        raise ReadError(f"{path}: not a VTK ImageData file")
    ext = [int(v) for v in img.get("WholeExtent").split()]
    nx, ny = ext[1] - ext[0], ext[3] - ext[2]
    x0, y0 = (float(v) for v in img.get("Origin").split()[:2])
    dx, dy = (float(v) for v in img.get("Spacing").split()[:2])
    raw = read_vtp(path)
    out = {"dx": dx, "dy": dy, "x_edges": x0 + dx * np.arange(nx + 1), "y_edges": y0 + dy * np.arange(ny + 1)}
    out["x"] = 0.5 * (out["x_edges"][1:] + out["x_edges"][:-1])
    out["y"] = 0.5 * (out["y_edges"][1:] + out["y_edges"][:-1])
    field = raw.get("field", {})
    out["cycle"] = int(field.get("cycle", field.get("window", 0)))
    out["n_samples"] = int(field.get("n_samples", 0))
    for name in MAP_CHANNELS + ("phi",):
        out[name] = np.asarray(raw[name], dtype=float).reshape(ny, nx)
    v = np.asarray(raw["velocity"], dtype=float).reshape(ny, nx, 3)
    empty = out["phi"] == 0
    out["vx"] = np.where(empty, np.nan, v[:, :, 0])
    out["vy"] = np.where(empty, np.nan, v[:, :, 1])
    return out


def _read_json(path):
    with open(path, encoding="utf-8") as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            raise ReadError(f"{path}: not valid JSON ({e})") from e


def _read_toml(path):
    if tomllib is None:  # pragma: no cover
        raise ReadError(f"{path}: reading TOML needs Python 3.11 (tomllib)")
    with open(path, "rb") as f:
        try:
            return tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ReadError(f"{path}: not valid TOML ({e})") from e


def is_run_dir(d):
    """A run directory: it has (or is writing) cycles.csv or timeseries.csv, or a summary."""
    return any(stream_path(os.path.join(d, n)) for n in ("cycles.csv", "timeseries.csv")) or os.path.isfile(
        os.path.join(d, "summary.json"))


def is_sweep_dir(d):
    return os.path.isfile(os.path.join(d, "sweep.csv")) or os.path.isfile(os.path.join(d, "runs.csv"))


class Run:
    """One run directory (`wetdem run --out DIR`).

    .timeseries, .cycles, .alpha_bins, .final_state, .events: DataFrames (None when absent),
    each with its columns' units in .attrs["units"] (column -> unit, from summary.json);
    .events is events.csv (output.events): one row per bridge formation and rupture;
    .summary: dict of summary.json; .config: dict of config.toml ({section: {key: value}});
    .path, .name; .cfg(section, key, default)."""

    def __init__(self, path):
        if not os.path.isdir(path):
            raise ReadError(f"'{path}' is not a directory")
        self.path = path
        self._cache = {}

    def _load(self, key, fn):
        if key not in self._cache:
            self._cache[key] = fn()
        return self._cache[key]

    def _csv(self, name):
        def load():
            p = stream_path(os.path.join(self.path, name))
            df = read_csv(p) if p else None
            if df is not None:
                # summary.json "units": column -> unit of each file (docs/outputs.md)
                units = ((self.summary or {}).get("units") or {}).get(name) or {}
                df.attrs["units"] = {c: units[c] for c in df.columns if c in units}
            return df
        return self._load(name, load)

    @property
    def name(self):
        return os.path.basename(os.path.normpath(self.path))

    @property
    def timeseries(self):
        return self._csv("timeseries.csv")

    @property
    def cycles(self):
        return self._csv("cycles.csv")

    @property
    def alpha_bins(self):
        return self._csv("alpha_bins.csv")

    @property
    def final_state(self):
        return self._csv("final_state.csv")

    @property
    def events(self):
        """events.csv (output.events; docs/outputs.md): one row per bridge formation
        (`kind` form_contact, form_distance) and rupture, with the energy the ledger booked
        for it; None when the run wrote none."""
        return self._csv("events.csv")

    @property
    def profiles(self):
        """profiles.csv (output.profiles): per cycle (or window, profiles.every) and height bin."""
        return self._csv("profiles.csv")

    @property
    def profiles_alpha(self):
        """profiles_alpha.csv (profiles.alpha): per cycle, branch, α bin and height bin."""
        return self._csv("profiles_alpha.csv")

    def maps(self):
        """The maps of the profiles (profiles.map): a list of read_vti() dicts, one per cycle
        (or window), in the order of OUT/maps.pvd; [] when the run wrote none."""
        import xml.etree.ElementTree as ET

        def load():
            pvd = os.path.join(self.path, "maps.pvd")
            if not os.path.isfile(pvd):
                return []
            try:
                root = ET.parse(pvd).getroot()
            except (OSError, ET.ParseError) as e:
                raise ReadError(f"{pvd}: not a readable collection ({e})") from e
            return [read_vti(os.path.join(self.path, d.get("file"))) for d in root.iter("DataSet")]
        return self._load("maps", load)

    def events_ledger(self):
        """The events summed as the ledger sums them: {"n_formed", "n_ruptured", "e_bb",
        "e_bf"} (equal to summary.json "ledger" up to rounding in the last digits), or None
        without events.csv."""
        ev = self.events
        if ev is None:
            return None
        if len(ev.columns) == 0:
            return {"n_formed": 0, "n_ruptured": 0, "e_bb": 0.0, "e_bf": 0.0}
        rup = ev["kind"] == "rupture"
        return {"n_formed": int((~rup).sum()), "n_ruptured": int(rup.sum()),
                "e_bb": float(ev.loc[rup, "energy"].sum()), "e_bf": float(ev.loc[~rup, "energy"].sum())}

    @property
    def summary(self):
        p = os.path.join(self.path, "summary.json")
        return self._load("summary.json", lambda: _read_json(p) if os.path.exists(p) else None)

    @property
    def config(self):
        p = os.path.join(self.path, "config.toml")
        return self._load("config.toml", lambda: _read_toml(p) if os.path.exists(p) else None)

    def cfg(self, section, key, default=None):
        """A value of the run's resolved config (default when the file or key is absent)."""
        return (self.config or {}).get(section, {}).get(key, default)

    @property
    def snapshots(self):
        """snapshots/index.csv: step, t, particles, contacts (one row per snapshot), or None."""
        return self._csv(os.path.join("snapshots", "index.csv"))

    def _snapshot_row(self, k):
        idx = self.snapshots
        if idx is None or len(idx) == 0:
            raise ReadError(f"{self.path}: no snapshots (snapshots/index.csv; output.snapshot_every)")
        if not -len(idx) <= k < len(idx):
            raise ReadError(f"{self.path}: snapshot {k}: allowed -{len(idx)} … {len(idx) - 1}")
        return idx.iloc[k]

    def snapshot(self, k=-1):
        """The particles of snapshot k (a row of .snapshots; -1 the last) as read_snapshot reads them."""
        return read_snapshot(os.path.join(self.path, self._snapshot_row(k)["particles"]))

    def contacts(self, k=-1):
        """The contact table of snapshot k (snapshots/contacts_NNNNNN.csv, docs/outputs.md) as a DataFrame."""
        row = self._snapshot_row(k)
        p = os.path.join(self.path, os.path.splitext(row["particles"])[0].replace("particles_", "contacts_") + ".csv")
        if not os.path.exists(p):
            raise ReadError(f"{p}: no contact table for snapshot {k}")
        return read_csv(p)

    def trajectory(self, fmt=None):
        """trajectory.h5 (fmt "h5md") or trajectory.gsd (fmt "gsd"; default: whichever exists,
        H5MD first) as read_trajectory reads it."""
        names = {"h5md": "trajectory.h5", "gsd": "trajectory.gsd"}
        if fmt is not None and fmt not in names:
            raise ValueError(f"trajectory(fmt={fmt!r}): allowed 'h5md', 'gsd' or None")
        for f in ([names[fmt]] if fmt else list(names.values())):
            p = os.path.join(self.path, f)
            if os.path.exists(p):
                return read_trajectory(p)
        raise ReadError(f"{self.path}: no trajectory file (output.h5md = true or output.gsd = true writes one)")

    def __repr__(self):
        return f"<wetdem.Run {self.path}>"


class Sweep:
    """A sweep directory (`wetdem sweep ... --out DIR`).

    .table: sweep.csv (one row per run, docs/sweeps.md); .plan: runs.csv; .runs: {dir: Run}
    in plan order; .run(dir); .complete(): the rows of complete runs. .timeseries, .cycles,
    .alpha_bins, .final_state, .events: those of every run, concatenated, with the run's `run` and
    `dir` as the first two columns; .summary and .config: {dir: dict}."""

    def __init__(self, path):
        if not os.path.isdir(path):
            raise ReadError(f"'{path}' is not a directory")
        if not is_sweep_dir(path):
            raise ReadError(f"'{path}' is not a sweep directory (no sweep.csv or runs.csv)")
        self.path = path
        self._cache = {}

    def _load(self, key, fn):
        if key not in self._cache:
            self._cache[key] = fn()
        return self._cache[key]

    @property
    def name(self):
        return os.path.basename(os.path.normpath(self.path))

    @property
    def table(self):
        p = os.path.join(self.path, "sweep.csv")
        return self._load("sweep.csv", lambda: read_csv(p) if os.path.exists(p) else None)

    @property
    def plan(self):
        p = os.path.join(self.path, "runs.csv")
        return self._load("runs.csv", lambda: read_csv(p) if os.path.exists(p) else None)

    def _index(self):
        t = self.table if self.table is not None else self.plan
        if t is None or "dir" not in t:
            return []
        runs = t["run"].tolist() if "run" in t else list(range(len(t)))
        return list(zip(runs, t["dir"].astype(str).tolist()))

    @property
    def runs(self):
        def load():
            out = {}
            for _, d in self._index():
                p = os.path.join(self.path, d)
                if os.path.isdir(p):
                    out[d] = Run(p)
            return out
        return self._load("runs", load)

    def run(self, dirname):
        r = self.runs.get(dirname)
        return r if r is not None else Run(os.path.join(self.path, dirname))

    def complete(self):
        t = self.table
        if t is None or "status" not in t:
            return t
        return t[t["status"] == "complete"].reset_index(drop=True)

    def _concat(self, name):
        import pandas as pd

        def load():
            parts = []
            for k, d in self._index():
                r = self.runs.get(d)
                df = getattr(r, name) if r is not None else None
                if df is None or len(df.columns) == 0:
                    continue
                df = df.copy()
                df.insert(0, "dir", d)
                df.insert(0, "run", k)
                parts.append(df)
            return pd.concat(parts, ignore_index=True) if parts else None
        return self._load("concat:" + name, load)

    @property
    def timeseries(self):
        return self._concat("timeseries")

    @property
    def cycles(self):
        return self._concat("cycles")

    @property
    def alpha_bins(self):
        return self._concat("alpha_bins")

    @property
    def final_state(self):
        return self._concat("final_state")

    @property
    def events(self):
        return self._concat("events")

    @property
    def summary(self):
        return {d: r.summary for d, r in self.runs.items()}

    @property
    def config(self):
        return {d: r.config for d, r in self.runs.items()}

    def __repr__(self):
        return f"<wetdem.Sweep {self.path}: {len(self._index())} runs>"


def read_run(path):
    """The run directory `path` (what `wetdem run --out path` wrote) as a Run."""
    return Run(os.fspath(path))


def read_sweep(path):
    """The sweep directory `path` (what `wetdem sweep --out path` wrote) as a Sweep."""
    return Sweep(os.fspath(path))
