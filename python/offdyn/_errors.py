"""The exceptions of the offdyn package (docs/python.md, "Errors")."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional


class Error(Exception):
    """Base class of the errors offdyn raises itself."""


@dataclass(frozen=True)
class Diagnostic:
    """One problem of a scene, as `offdyn validate` prints it.

    `pointer` is the JSON pointer as printed (where the value was written: a
    case's patch, a pattern's template), `line` and `column` are 1-based in
    the scene's text (`Scene.text`; 0 where unknown), `message` is what the
    CLI prints after the pointer ("... (found X; expected Y)"), `case` the
    case it occurs in ("" for the base scene) and `text` the whole line.
    """

    pointer: str
    line: int
    column: int
    message: str
    case: str = ""
    note: str = ""
    text: str = ""

    def __str__(self) -> str:
        return self.text


class SceneError(Error, ValueError):
    """An invalid scene, case, patch or setting: every problem at once.

    `diagnostics` is the list the CLI prints (exit code 2 there).
    """

    def __init__(self, diagnostics: List[Diagnostic]):
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(d.text for d in self.diagnostics) or "invalid scene")


class RunError(Error, RuntimeError):
    """A run that did not finish (the CLI's exit code 3, or 2 for a fixed
    step above the stability limit). `result` holds what was computed up to
    the failure (None when nothing ran), `message` the engine's message and
    `exit_code` the code `offdyn run` would have returned.
    """

    def __init__(self, message: str, result: Optional[Any] = None, exit_code: int = 3):
        self.message = message
        self.result = result
        self.exit_code = exit_code
        super().__init__(message)


class SweepError(Error, RuntimeError):
    """`offdyn sweep` failed or is not available; `stderr` has what it printed."""

    def __init__(self, message: str, stderr: str = "", exit_code: Optional[int] = None):
        self.stderr = stderr
        self.exit_code = exit_code
        super().__init__(message + (("\n" + stderr.strip()) if stderr.strip() else ""))


def _scene_error(items: list) -> SceneError:
    """Called by offdyn._core with the engine's diagnostics as dicts."""
    return SceneError([Diagnostic(pointer=d["pointer"], line=d["line"], column=d["column"],
                                  message=d["message"], case=d["case"], note=d["note"], text=d["text"])
                       for d in items])
