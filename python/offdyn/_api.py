"""Scenes: loading, cases, patches and runs (docs/python.md)."""
from __future__ import annotations

import errno
import json
import math
import os
import shutil
import tempfile
import warnings
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

from . import _core
from ._errors import RunError
from ._result import Result

PathLike = Union[str, "os.PathLike[str]"]

# Exit codes of run_model (engine/runner.hpp).
_EXIT_FAILED, _EXIT_INTERRUPTED = 3, 130


class OffdynWarning(UserWarning):
    """A warning of the engine (an unstable or unchecked static equilibrium, an impact at the start, ...)."""


def _to_json(value: Any, pointer: str = "") -> Any:
    """`value` as plain JSON data, or TypeError/ValueError naming where it is wrong."""
    where = pointer or "/"
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where}: {value!r} is not a JSON number (use a finite number)")
        return float(value)
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise TypeError(f"{where}: a key must be a string, found {k!r} ({type(k).__name__})")
            out[k] = _to_json(v, pointer + "/" + k.replace("~", "~0").replace("/", "~1"))
        return out
    if isinstance(value, (list, tuple)):
        return [_to_json(v, f"{pointer}/{i}") for i, v in enumerate(value)]
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    # numpy scalars and arrays, without importing numpy here
    if hasattr(value, "tolist") and type(value).__module__ == "numpy":
        return _to_json(value.tolist(), pointer)
    raise TypeError(f"{where}: {type(value).__name__} {value!r} is not JSON data "
                    "(dict, list, str, int, float, bool or None)")


def _dumps(value: Any) -> str:
    return json.dumps(_to_json(value), indent=2)


def _plugin_paths(plugins: Optional[Sequence[PathLike]]) -> List[str]:
    return [os.fspath(p) for p in (plugins or [])]


def load(source: Union[PathLike, Mapping[str, Any]], *, plugins: Optional[Sequence[PathLike]] = None,
         allow_plugins: bool = False, base_dir: Optional[PathLike] = None) -> "Scene":
    """Reads a scene from a file (JSON with comments) or from a dict.

    Raises SceneError with the diagnostics `offdyn validate` prints for a
    scene that cannot be read (syntax, duplicate keys), FileNotFoundError
    for a missing file and TypeError for a dict that is not JSON data. The
    scene is compiled (every type and value checked) by `validate`,
    `channels` and `run`. `plugins`: element libraries to load (the CLI's
    --plugin); `allow_plugins`: load those the scene names (--allow-plugins).
    A dict's relative paths resolve from `base_dir` (default: the current folder).
    """
    paths = _plugin_paths(plugins)
    if isinstance(source, Mapping):
        text = _dumps(source)
        folder = Path(base_dir) if base_dir is not None else Path.cwd()
        core = _core.load_text(text, "<dict>", str(folder), paths, allow_plugins)
        return Scene(core, origin=None)
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"offdyn.load takes a path or a dict, not {type(source).__name__}")
    path = os.fspath(source)
    if not os.path.isfile(path):
        raise FileNotFoundError(errno.ENOENT, "no scene file", path)
    return Scene(_core.load_file(path, paths, allow_plugins), origin=path)


def types(*, plugins: Optional[Sequence[PathLike]] = None) -> Dict[str, Any]:
    """The registry (`offdyn list`) as Python data.

    {"environment": {...}, "body": {"point_mass": {...}, ...}, "motion": ...,
    "force": ..., "joint": ..., "assembly": ..., "solver": ...}; each type has
    "summary", "origin", "outputs" and "params", each parameter "type",
    "description", "unit", "doc", "required", "default", "min", "max",
    "choices", "sizes" and "fields" (the keys of a nested object).
    """
    return _core.types(_plugin_paths(plugins))


class Scene:
    """A scene as loaded, optionally with a case chosen (`scene.case(name)`).

    Scenes are immutable: `case` and `patch` return new scenes.
    """

    def __init__(self, core: Any, origin: Optional[str], case: str = ""):
        self._core = core
        self._origin = origin  # the file, while the scene is that file unchanged
        self._case = case

    # --- what it is -------------------------------------------------------
    @property
    def path(self) -> Optional[str]:
        """The scene file, or None for a scene from a dict or a patch."""
        return self._origin

    @property
    def name(self) -> str:
        """The name messages give the scene (the file, "<dict>", "... (patched)")."""
        return self._core.display

    @property
    def case_name(self) -> str:
        """The case chosen with `case()` ("" for the base scene)."""
        return self._case

    @property
    def base_dir(self) -> str:
        """Where relative paths in the scene are resolved from."""
        return str(self._core.base_dir)

    @property
    def text(self) -> str:
        """The JSON text the diagnostics' lines and columns refer to."""
        return self._core.text

    @property
    def doc(self) -> Dict[str, Any]:
        """The scene as a dict (a copy; without the case applied: see `expand`)."""
        return json.loads(self._core.json)

    @property
    def cases(self) -> List[str]:
        """The names of the scene's cases."""
        c = self.doc.get("cases")
        return list(c) if isinstance(c, dict) else []

    def __repr__(self) -> str:
        case = f", case={self._case!r}" if self._case else ""
        return f"<offdyn.Scene {self.name}{case}>"

    # --- configurations ---------------------------------------------------
    def case(self, name: str) -> "Scene":
        """The scene with case `name` chosen; SceneError (with suggestions) for an unknown case."""
        if not isinstance(name, str):
            raise TypeError(f"a case name is a str, not {type(name).__name__}")
        self._core.expand(name)  # raises on an unknown or broken case
        return Scene(self._core, self._origin, name)

    def expand(self, case: Optional[str] = None) -> Dict[str, Any]:
        """The scene a case resolves to (`offdyn validate --expand CASE`): patches applied, patterns expanded."""
        return json.loads(self._core.expand(self._pick(case)))

    def patch(self, patch: Mapping[str, Any]) -> "Scene":
        """A new scene: `patch` applied as a case is (RFC 7386 merge patch; arrays of
        named objects patched by name, null removes, "+" appends), on this scene
        with its chosen case. Problems raise SceneError with pointers into the
        patch; later diagnostics point into the patched scene's `text`.
        """
        if not isinstance(patch, Mapping):
            raise TypeError(f"a patch is a dict, not {type(patch).__name__}")
        core = self._core.patched(self._case, _dumps(patch), f"{self._display_base()} (patched)")
        return Scene(core, origin=None)

    def _display_base(self) -> str:
        name = self.name[:-len(" (patched)")] if self.name.endswith(" (patched)") else self.name
        return f"{name} [case {self._case}]" if self._case else name

    def _pick(self, case: Optional[str]) -> str:
        if case is None:
            return self._case
        if not isinstance(case, str):
            raise TypeError(f"a case name is a str, not {type(case).__name__}")
        return case

    # --- checks -----------------------------------------------------------
    def validate(self, case: Optional[str] = None) -> None:
        """Compiles the scene (and case): SceneError with every problem, else None."""
        self._core.channels(self._pick(case))

    def channels(self, case: Optional[str] = None) -> List[Dict[str, Any]]:
        """The output channels (`offdyn validate --channels`): name, unit, size, doc, object, columns."""
        return self._core.channels(self._pick(case))

    # --- running ----------------------------------------------------------
    def run(self, case: Optional[str] = None, solver: Optional[str] = None, t_end: Optional[float] = None,
            out: Optional[PathLike] = None, *, dt: Optional[float] = None, force: bool = False,
            strict: bool = False, progress: bool = False, verbose: bool = False) -> Result:
        """Runs the analysis stages in this process, as `offdyn run` does.

        `solver` as `offdyn run --solver` ("rk4:dt=1e-3"), `t_end` and `dt` as
        --t-end and --dt, `force` and `strict` as --force and --strict. `out`:
        a folder for the usual files (timeseries.csv, summary.json, static.json,
        ranges.csv; those of an earlier run there are removed first); None keeps
        them only in the result. The GIL is released
        while the engine runs; Ctrl-C stops it at the next output sample and
        raises KeyboardInterrupt with the partial result as its `.result`.
        Engine warnings become OffdynWarning; `verbose` prints every message.
        Raises SceneError for an invalid scene or setting, RunError for a
        failed run (its `.result` holds what was computed up to then).
        """
        case_name = self._pick(case)
        if solver is not None and not isinstance(solver, str):
            raise TypeError(f"solver is a str such as 'rk4:dt=1e-3', not {type(solver).__name__}")
        for key, v in (("t_end", t_end), ("dt", dt)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))
                                  and type(v).__module__ != "numpy"):
                raise TypeError(f"{key} is a number, not {type(v).__name__}")
        if t_end is not None and not (float(t_end) >= 0 and math.isfinite(float(t_end))):
            raise ValueError(f"t_end must be a finite number >= 0 (0: statics only), not {t_end!r}")
        if dt is not None and not (float(dt) > 0 and math.isfinite(float(dt))):
            raise ValueError(f"dt must be a finite number > 0, not {dt!r}")
        # run_model removes the files a previous run left in `out` (engine/runner.cpp)
        folder = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="offdyn-run-"))
        try:
            raw = self._core.run(case_name, solver, None if dt is None else float(dt),
                                 None if t_end is None else float(t_end), str(folder), force, strict, progress)
            result = Result._from_run(raw, folder, keep_folder=out is not None)
        finally:
            if out is None:
                shutil.rmtree(folder, ignore_errors=True)
        _report(raw["log"], verbose)
        code = raw["code"]
        if raw["interrupt"] is not None or code == _EXIT_INTERRUPTED:
            exc = raw["interrupt"] if raw["interrupt"] is not None else KeyboardInterrupt()
            exc.result = result
            raise exc
        if code != 0:
            message = result.summary.get("error") if result.summary else None
            if not message:  # refused before it ran (a fixed step above the stability limit)
                message = raw["log"].strip() or f"the run failed (exit code {code})"
                result = result if result.summary else None
            raise RunError(message, result=result, exit_code=code)
        return result


def _report(log: str, verbose: bool) -> None:
    import sys
    for line in log.splitlines():
        if verbose:
            print(line, file=sys.stderr)
        elif line.startswith("offdyn: warning: "):
            warnings.warn(line[len("offdyn: warning: "):], OffdynWarning, stacklevel=3)
