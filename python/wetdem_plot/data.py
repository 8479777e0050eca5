"""Readers for a sweep directory (sweep.csv + run directories) and a run directory
(timeseries.csv, cycles.csv, alpha_bins.csv, summary.json).

Why hand-written: no pandas on the target machines. A Table is a dict of numpy columns:
numbers as float arrays (nan for 'nan'/''), everything else as arrays of str. Streams a run
is still writing are read from NAME.partial, so a sweep in progress can be plotted too.
"""
import csv
import json
import os

import numpy as np


class DataError(RuntimeError):
    """Something a figure needs is missing; the message says what."""


class Table:
    """Columns of a CSV file: table['p_cf_mean'] is a numpy array."""

    def __init__(self, columns, path=""):
        self.columns = columns  # dict name -> np.ndarray
        self.path = path

    def __len__(self):
        for v in self.columns.values():
            return len(v)
        return 0

    def __contains__(self, name):
        return name in self.columns

    def __getitem__(self, name):
        if name not in self.columns:
            raise DataError(f"{self.path or 'table'}: no column '{name}'")
        return self.columns[name]

    def get(self, name, default=None):
        return self.columns.get(name, default)

    def where(self, mask):
        mask = np.asarray(mask, dtype=bool)
        return Table({k: v[mask] for k, v in self.columns.items()}, self.path)

    def names(self):
        return list(self.columns)


def _column(values):
    out = np.empty(len(values), dtype=float)
    for i, v in enumerate(values):
        v = v.strip()
        if v == "" or v.lower() == "nan":
            out[i] = np.nan
            continue
        try:
            out[i] = float(v)
        except ValueError:
            return np.array(values, dtype=object).astype(str)
    return out


def read_csv(path):
    """A CSV file with a header row as a Table."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise DataError(f"{path}: empty file")
    header = rows[0]
    body = [r for r in rows[1:] if len(r) == len(header)]
    cols = {h: _column([r[k] for r in body]) for k, h in enumerate(header)}
    return Table(cols, path)


def stream_path(path):
    """path, or path.partial while a run is still writing it; None when neither exists."""
    for p in (path, path + ".partial"):
        if os.path.exists(p):
            return p
    return None


def read_json(path):
    with open(path) as f:
        return json.load(f)


def is_sweep_dir(d):
    return os.path.isfile(os.path.join(d, "sweep.csv"))


def is_run_dir(d):
    return stream_path(os.path.join(d, "cycles.csv")) is not None


def truthy(values):
    """'true'/'false' strings (or 1/0 numbers) as a bool array."""
    a = np.asarray(values)
    if a.dtype.kind in "fiu":
        return a > 0.5
    return np.array([str(v).strip().lower() in ("true", "1", "yes") for v in a], dtype=bool)


class Run:
    """What one run directory holds (each part loaded on first use; None when absent)."""

    def __init__(self, path):
        self.path = path
        self._cache = {}

    def _load(self, key, fn):
        if key not in self._cache:
            self._cache[key] = fn()
        return self._cache[key]

    def _csv(self, name):
        p = stream_path(os.path.join(self.path, name))
        return read_csv(p) if p else None

    @property
    def name(self):
        return os.path.basename(os.path.normpath(self.path))

    @property
    def summary(self):
        p = os.path.join(self.path, "summary.json")
        return self._load("summary", lambda: read_json(p) if os.path.exists(p) else None)

    @property
    def cycles(self):
        return self._load("cycles", lambda: self._csv("cycles.csv"))

    @property
    def alpha_bins(self):
        return self._load("bins", lambda: self._csv("alpha_bins.csv"))

    @property
    def timeseries(self):
        return self._load("ts", lambda: self._csv("timeseries.csv"))

    def n_system(self):
        s = self.summary
        if s and s.get("n_system"):
            return float(s["n_system"])
        return np.nan

    def p_init(self):
        """P_init from the run's resolved config.toml (nan if unreadable)."""
        p = os.path.join(self.path, "config.toml")
        if not os.path.exists(p):
            return np.nan
        section = ""
        with open(p) as f:
            for line in f:
                line = line.strip()
                if line.startswith("["):
                    section = line.strip("[]")
                elif section == "protocol" and line.startswith("p_init"):
                    try:
                        return float(line.split("=", 1)[1])
                    except ValueError:
                        return np.nan
        return np.nan


class Sweep:
    """A sweep directory: sweep.csv and its run directories."""

    def __init__(self, path):
        self.path = path
        self.table = read_csv(os.path.join(path, "sweep.csv"))

    def complete(self):
        t = self.table
        if "status" not in t:
            return t
        return t.where(t["status"] == "complete")

    def run(self, dirname):
        return Run(os.path.join(self.path, dirname))
