"""offdyn.sweep: a thin wrapper of `offdyn sweep` (issue 19), the CLI's own machinery.

The grid is expanded, run on a pool of processes, made resumable and
tabulated by the offdyn program; this module only writes its command line
and reads the table it writes (DIR/sweep.csv). The program is the one built
with this package (docs/python.md, "Sweeps"): $OFFDYN_EXE if set, else the
copy installed beside the package, else the build tree's.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

from ._errors import SweepError

Value = Union[int, float, str]


def offdyn_executable() -> str:
    """The offdyn program this package runs for sweeps (SweepError if there is none)."""
    candidates = [os.environ.get("OFFDYN_EXE")]
    candidates.append(str(Path(__file__).resolve().parent / "bin" / "offdyn"))
    try:
        from ._build_info import OFFDYN_EXE
        candidates.append(OFFDYN_EXE)
    except ImportError:
        pass
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise SweepError("no offdyn program found for the sweep (set OFFDYN_EXE to the built ./build/offdyn)")


def has_sweep_command(exe: Optional[str] = None) -> bool:
    """Whether the offdyn program has the `sweep` command (issue 19)."""
    exe = exe or offdyn_executable()
    p = subprocess.run([exe, "sweep", "--help"], capture_output=True, text=True)
    return p.returncode == 0 and "grid" in p.stdout


def _list_text(key: str, values: Union[str, Sequence[Value]]) -> str:
    if isinstance(values, str):  # "a:b:step" or "v1,v2" as the CLI takes it
        return values
    if isinstance(values, (int, float)):
        values = [values]
    try:
        items = list(values)
    except TypeError:
        raise TypeError(f"grid[{key!r}]: a list of values or a 'a:b:step' string, not {type(values).__name__}")
    if not items:
        raise ValueError(f"grid[{key!r}]: an empty list of values")
    out = []
    for v in items:
        if isinstance(v, bool) or not isinstance(v, (int, float, str)) and type(v).__module__ != "numpy":
            raise TypeError(f"grid[{key!r}]: {v!r} is not a number or a string")
        if isinstance(v, str) and "," in v:
            raise ValueError(f"grid[{key!r}]: {v!r}: a value may not hold a comma")
        out.append(repr(float(v)) if isinstance(v, float) or type(v).__module__ == "numpy" else str(v))
    return ",".join(out)


def sweep(scene: Any, grid: Mapping[str, Union[str, Sequence[Value]]], jobs: Optional[int] = None, *,
          cases: Optional[Sequence[str]] = None, channels: Optional[Sequence[str]] = None,
          out: Optional[Union[str, "os.PathLike[str]"]] = None, exe: Optional[str] = None):
    """Runs `offdyn sweep` over `grid` and returns sweep.csv as a DataFrame.

    `grid`: {KEY: values}, KEY a scene parameter or a JSON pointer, values a
    list or an "a:b:step" string (the CLI's --grid KEY=LIST). `jobs`: -j N
    (default: the program's, all cores). `cases`: --cases; a scene with a case
    chosen runs that case. `channels`: --channels. `out`: the sweep folder
    (the per-case results and sweep.csv stay there; rerun with the same
    `out` to resume); None: a temporary folder, removed afterwards.
    A scene from a dict or a patch is written to OUT/scene.json first, so its
    relative file paths must then be valid from OUT (use absolute ones).
    """
    import pandas as pd

    if not isinstance(grid, Mapping) or not grid:
        raise ValueError("grid: a dict {KEY: values} with at least one key")
    grid_args = []
    for key, values in grid.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"grid: a key is a parameter name or a JSON pointer, not {key!r}")
        grid_args += ["--grid", f"{key}={_list_text(key, values)}"]
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs: a whole number >= 1, not {jobs!r}")
    exe = exe or offdyn_executable()
    if not has_sweep_command(exe):
        raise SweepError(f"{exe} has no `sweep` command (issue 19: `offdyn sweep SCENE --grid KEY=LIST "
                         "... -j N --out DIR`); build an offdyn that has it")
    folder = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="offdyn-sweep-"))
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if scene.path is not None:
            scene_file = scene.path
        else:
            scene_file = str(folder / "scene.json")
            Path(scene_file).write_text(json.dumps(scene.doc, indent=2) + "\n")
        cmd = [exe, "sweep", scene_file] + grid_args
        chosen = list(cases) if cases is not None else ([scene.case_name] if scene.case_name else [])
        if chosen:
            cmd += ["--cases", ",".join(chosen)]
        if channels:
            cmd += ["--channels", ",".join(channels)]
        if jobs is not None:
            cmd += ["-j", str(jobs)]
        cmd += ["--out", str(folder)]
        p = subprocess.run(cmd, capture_output=True, text=True)
        table = folder / "sweep.csv"
        if p.returncode != 0:
            err = SweepError(f"offdyn sweep failed (exit code {p.returncode}): {' '.join(cmd)}", p.stderr,
                             p.returncode)
            err.table = pd.read_csv(table) if table.is_file() else None
            raise err
        if not table.is_file():
            raise SweepError(f"offdyn sweep wrote no {table}", p.stderr, p.returncode)
        return pd.read_csv(table)
    finally:
        if out is None:
            shutil.rmtree(folder, ignore_errors=True)
