"""`epicycle.Dataset`: a series directory as a machine-learning data set: its index (one
row per run, with its levels as labels) and fixed-length windows of chosen channels, read
run by run through `epicycle.read`."""

from __future__ import annotations

import csv
import os
import pathlib

import numpy as np

from . import _epicycle

#: Columns of index.csv that describe a run rather than label it.
_NOT_LABELS = {"run", "index", "path", "status", "error"}


class Dataset:
    """A series directory written by ``epicycle simulate``, ``run_series`` or ``sweep``.

    ``index``: one row per run of the series (its ``index.csv``), a pandas DataFrame when
    pandas is installed, else a dict of column lists. ``labels``: the level columns
    (speed_rpm, load_n_m, faults, parameter paths, seed) that tell the runs apart.
    ``windows(...)`` cuts the committed runs into windows for a classifier.
    """

    def __init__(self, path):
        self.path = pathlib.Path(os.fspath(path))
        index = self.path / "index.csv"
        if not index.is_file():
            raise FileNotFoundError(
                f"{index}: no index.csv (not a series directory, or the series has not "
                "finished: running it again rebuilds the index)"
            )
        with index.open(newline="") as f:
            rows = list(csv.DictReader(f))
        self._rows = rows
        columns = list(rows[0]) if rows else []
        try:
            level_end = columns.index("path")
        except ValueError:
            level_end = len(columns)
        self.labels = [c for c in columns[:level_end] if c not in _NOT_LABELS]

    def __len__(self):
        return len(self._rows)

    def __repr__(self):
        ok = sum(r["status"] == "ok" for r in self._rows)
        return f"Dataset({str(self.path)!r}, runs={len(self)}, ok={ok}, labels={self.labels})"

    @property
    def index(self):
        """index.csv: a pandas DataFrame (pandas installed) or a dict of column lists."""
        try:
            import pandas as pd
        except ImportError:
            return {k: [r[k] for r in self._rows] for k in (self._rows[0] if self._rows else [])}
        return pd.read_csv(
            self.path / "index.csv", na_values=["not recorded", "not steady"], keep_default_na=True
        )

    def runs(self):
        """The committed runs' rows (dicts of index.csv), in the series' order."""
        return [r for r in self._rows if r["status"] == "ok"]

    def _why_empty(self, length):
        """Why a data set gives no window: no run committed (with the first failures), or
        runs shorter than a window."""
        ok = self.runs()
        if not ok:
            failed = [r for r in self._rows if r["status"] != "ok"]
            causes = sorted({r["error"] for r in failed if r.get("error")})
            said = "; ".join(causes[:3]) or "none finished"
            return (
                f"{self.path}: no run of the {len(self._rows)} in the data set was committed "
                f"(index.csv: {', '.join(sorted({r['status'] for r in failed}))}); {said}"
            )
        return (
            f"{self.path}: every committed run is shorter than one window of {length} samples: "
            "give a smaller length, or record longer runs"
        )

    def _signals(self, row, channels):
        run = self.path / row["path"]
        for name in ("signals.npz", "signals.mat", "signals.csv"):
            if (run / name).is_file():
                return _epicycle.read(run / name)
        raise FileNotFoundError(f"{run}: no signal file (signals.npz, .mat or .csv)")

    def iter_windows(self, channels=("i_a",), length=4096, hop=None):
        """Yield (X, row) per committed run: X float32 [windows, channels, length] of that
        run, row its index.csv row. One run in memory at a time."""
        channels = [channels] if isinstance(channels, str) else list(channels)
        if not channels:
            raise ValueError("channels: name at least one")
        if length < 1 or (hop is not None and hop < 1):
            raise ValueError("length and hop are positive numbers of samples")
        hop = hop or length
        for row in self.runs():
            d = self._signals(row, channels)
            missing = [c for c in channels if c not in d["signals"]]
            if missing:
                raise KeyError(
                    f"{row['run']}: no channel {', '.join(missing)} "
                    f"(recorded: {', '.join(d['signals'])})"
                )
            x = np.stack([np.asarray(d["signals"][c], dtype=np.float32) for c in channels])
            n = 0 if x.shape[1] < length else 1 + (x.shape[1] - length) // hop
            starts = np.arange(n) * hop
            windows = (
                np.stack([x[:, s : s + length] for s in starts])
                if n
                else np.empty((0, len(channels), length), np.float32)
            )
            yield windows, row

    def windows(self, channels=("i_a",), length=4096, hop=None):
        """Every committed run cut into windows of ``length`` samples every ``hop``
        (default: ``length``, no overlap) of ``channels``.

        Returns (X, labels): X float32 [n, channels, length]; labels one entry per window:
        a pandas DataFrame of the level columns plus ``run`` (pandas installed), else a
        dict of numpy arrays. Runs are read one at a time and only the windows kept, so
        the set never has to fit in memory whole in float64 with every channel. A set
        that gives no window (no run committed, or every run shorter than ``length``)
        raises ``ValueError`` saying which, with the runs' errors.
        """
        parts, label_rows = [], []
        for x, row in self.iter_windows(channels, length, hop):
            parts.append(x)
            label_rows.extend([row] * len(x))
        if not label_rows:
            raise ValueError(self._why_empty(length))
        X = np.concatenate(parts)
        keys = ["run", *self.labels]
        columns = {k: np.array([_number(r[k]) for r in label_rows]) for k in keys}
        try:
            import pandas as pd
        except ImportError:
            return X, columns
        return X, pd.DataFrame(columns)


def _number(text):
    """A level as a number where it is one (an integer for seeds), else the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text
