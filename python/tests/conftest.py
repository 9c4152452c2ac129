"""Shared fixtures of the offdyn Python tests (run by ctest as python.pytest:
PYTHONPATH=build/python, OFFDYN_EXE=build/offdyn, from the repository root)."""
import copy
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CRANE = REPO / "models" / "crane" / "crane.json"
JLAY = REPO / "models" / "jlay" / "jlay.json"

# examples/tutorial/01_hanging_hook.json as a dict: a 1 t hook on a 20 m rope
# of EA 6.5e7 N from a tip 30 m up; statics, then 5 s of dynamics.
HOOK = {
    "format": "offdyn/1",
    "name": "hook",
    "parameters": {"m_hook": 1000, "EA": 6.5e7, "L": 20},
    "bodies": [
        {"name": "ground", "type": "ground", "markers": {"tip": [0, 0, 30]}},
        {"name": "hook", "type": "point_mass", "mass": "=m_hook", "position": [0, 0, "=30 - L"]},
    ],
    "forces": [
        {"name": "hoist", "type": "rope", "path": ["ground.tip", "hook"], "EA": "=EA", "length": "=L",
         "damping": 2e4},
    ],
    "analysis": [
        {"type": "static"},
        {"type": "dynamic", "t_end": 5, "solver": {"type": "generalized_alpha", "dt": 0.01}},
    ],
    "output": {"dt": 0.05, "channels": ["hoist.tension", "hook.position.z"]},
}


@pytest.fixture
def hook_dict():
    return copy.deepcopy(HOOK)


@pytest.fixture(scope="session")
def exe():
    """The offdyn program built with the module (OFFDYN_EXE, set by ctest)."""
    import offdyn
    return offdyn.offdyn_executable()


def run_cli(exe, *args, cwd=REPO):
    return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=cwd)
