"""offdyn from Python: scenes, cases, patches, runs and sweeps on the engine
the offdyn program runs (docs/python.md).

    import offdyn
    scene = offdyn.load("models/crane/crane.json")
    result = scene.run(case="LC-2")
    result["hoist.tension"].max()
"""
from ._errors import Diagnostic, Error, RunError, SceneError, SweepError
from ._api import OffdynWarning, Scene, load, types
from ._result import Result
from ._sweep import has_sweep_command, offdyn_executable, sweep

__version__ = "0.1.0"

__all__ = ["Diagnostic", "Error", "OffdynWarning", "Result", "RunError", "Scene", "SceneError", "SweepError",
           "has_sweep_command", "load", "offdyn_executable", "sweep", "types", "__version__"]
