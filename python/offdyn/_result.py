"""The results of a run (docs/python.md, "Results")."""
from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional

from . import _core


class Result:
    """What `Scene.run` computed: the time series in memory (numpy arrays, one
    contiguous array per column, no copy), and the small files of the run
    (summary.json, static.json, ranges.csv) as Python data.
    """

    def __init__(self) -> None:
        self.time = None                     # numpy array of the output times [s]
        self.columns: List[str] = []         # the columns of timeseries.csv after "time"
        self.summary: Dict[str, Any] = {}    # summary.json
        self.static: Dict[str, Any] = {}     # static.json: every column at the last static equilibrium
        self.out: Optional[Path] = None      # the results folder, when run with out=...
        self.log: str = ""                   # the engine's messages (what `offdyn run` prints on stderr)
        self._data: Dict[str, Any] = {}
        self._ranges_text: Dict[str, str] = {}  # "" -> ranges.csv, NAME -> ranges_NAME.csv

    @classmethod
    def _from_run(cls, raw: Dict[str, Any], folder: Path, keep_folder: bool) -> "Result":
        r = cls()
        r.time = raw["time"]
        r.columns = list(raw["names"])
        r._data = dict(zip(r.columns, raw["columns"]))
        r.log = raw["log"]
        r.out = folder if keep_folder else None
        if (folder / "summary.json").is_file():
            r.summary = json.loads((folder / "summary.json").read_text())
        if (folder / "static.json").is_file():
            r.static = json.loads((folder / "static.json").read_text())
        for f in sorted(folder.glob("ranges*.csv")):
            key = "" if f.name == "ranges.csv" else f.stem[len("ranges_"):]
            r._ranges_text[key] = f.read_text()
        return r

    # --- status -----------------------------------------------------------
    @property
    def status(self) -> str:
        """"ok", "failed" or "interrupted" (summary.json's status)."""
        return self.summary.get("status", "failed")

    @property
    def units(self) -> Dict[str, str]:
        """Unit of each channel (summary.json's "units")."""
        return dict(self.summary.get("units", {}))

    @property
    def events(self) -> Dict[str, Any]:
        """The episodes of output.events by event name (summary.json's "events";
        {} for a scene without them): each with "count", "first",
        "total_duration" and "episodes" ({"start", "end", "extreme", ...})."""
        return dict(self.summary.get("events", {}))

    # --- the time series --------------------------------------------------
    def __getitem__(self, name: str):
        """A column ("hoist.tension", "load.position.z") as a numpy array without
        a copy, or a vector channel ("load.position") as an (n, 3) array (a copy).
        KeyError with suggestions for a name that is not there."""
        if not isinstance(name, str):
            raise TypeError(f"a channel name is a str, not {type(name).__name__}")
        if name == "time":
            return self.time
        if name in self._data:
            return self._data[name]
        parts = [c for c in self.columns if c.startswith(name + ".")]
        if parts:
            import numpy as np
            return np.column_stack([self._data[c] for c in parts])
        raise KeyError(self._missing(name))

    def _missing(self, name: str) -> str:
        names = self.columns + sorted({c.rsplit(".", 1)[0] for c in self.columns if c.count(".") > 1})
        hint = _core.did_you_mean(name, names)
        import difflib
        close = [c for c in difflib.get_close_matches(name, names, n=5, cutoff=0.6) if c != hint]
        msg = f"no channel '{name}' in this result"
        if hint:
            msg += f"; did you mean '{hint}'?"
        if close:
            msg += " (also close: " + ", ".join(close) + ")"
        if not hint and not close:
            shown = ", ".join(self.columns[:12]) + (", ..." if len(self.columns) > 12 else "")
            msg += f"; the columns are: {shown}"
        return msg

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and (name == "time" or name in self._data
                                          or any(c.startswith(name + ".") for c in self.columns))

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        return 0 if self.time is None else len(self.time)

    def keys(self) -> List[str]:
        return list(self.columns)

    def to_pandas(self):
        """The time series as a pandas DataFrame indexed by time (timeseries.csv)."""
        import pandas as pd
        return pd.DataFrame(self._data, columns=self.columns, index=pd.Index(self.time, name="time"), copy=False)

    # --- the small files --------------------------------------------------
    @property
    def ranges(self):
        """ranges.csv as a DataFrame (line, kind, time, arc_length, quantities...);
        empty when the scene has no lines. Lines with other quantities are in `ranges_of`."""
        return self.ranges_of("")

    def ranges_of(self, line: str):
        """ranges_LINE.csv, the range table of a line whose quantities differ from the first line's."""
        import pandas as pd
        text = self._ranges_text.get(line)
        if text is None:
            if line == "":
                return pd.DataFrame(columns=["line", "kind", "time", "arc_length"])
            raise KeyError(f"no range table of its own for '{line}' (those there: "
                           + (", ".join(k for k in self._ranges_text if k) or "none") + ")")
        return pd.read_csv(io.StringIO(text))

    def __repr__(self) -> str:
        span = f"t = {self.time[0]:g} .. {self.time[-1]:g} s" if len(self) else "no rows"
        return f"<offdyn.Result {self.status}: {len(self)} rows, {len(self.columns)} columns, {span}>"
