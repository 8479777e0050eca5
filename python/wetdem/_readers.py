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
           "is_sweep_dir"]

RUN_CSVS = ("timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv")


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

    .timeseries, .cycles, .alpha_bins, .final_state: DataFrames (None when absent), each
    with its columns' units in .attrs["units"] (column -> unit, from summary.json);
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

    def __repr__(self):
        return f"<wetdem.Run {self.path}>"


class Sweep:
    """A sweep directory (`wetdem sweep ... --out DIR`).

    .table: sweep.csv (one row per run, docs/sweeps.md); .plan: runs.csv; .runs: {dir: Run}
    in plan order; .run(dir); .complete(): the rows of complete runs. .timeseries, .cycles,
    .alpha_bins, .final_state: those of every run, concatenated, with the run's `run` and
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
