"""examples/python: the J-lay table against the CLI, the crane study runs."""
import importlib.util
import json
import math
import os
import subprocess
import sys

from conftest import JLAY, REPO, run_cli

EXAMPLES = REPO / "examples" / "python"


def load_example(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_jlay_table_equals_the_cli_statics(tmp_path, exe):
    jlay = load_example("jlay_table")
    assert len(jlay.CASES) == 12
    t = jlay.table(["R4-SP-L700", "R12-SN-L750"], path=JLAY)
    cli = run_cli(exe, "run", JLAY, "--case", "R12-SN-L750", "--t-end", 0, "--out", tmp_path, "-q")
    assert cli.returncode == 0, cli.stderr
    s = json.loads((tmp_path / "static.json").read_text())
    row = t.loc["R12-SN-L750"]
    assert math.isclose(row["P_X(S)"], s["pipe.end_last.reaction.x"] / 1e3, rel_tol=1e-12)
    assert math.isclose(row["P_Y(S)"], s["pipe.end_last.reaction.z"] / 1e3, rel_tol=1e-12)
    # frictionless statics: the horizontal forces at S and H balance (models/jlay/README.md)
    for case, r in t.iterrows():
        assert math.isclose(r["P_X(S)"], -r["P_X(H)"], rel_tol=1e-3), case


def test_crane_study_runs_and_plots(tmp_path):
    import offdyn
    package_root = os.path.dirname(os.path.dirname(offdyn.__file__))  # build/python, absolute
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=package_root)
    p = subprocess.run([sys.executable, str(EXAMPLES / "crane_lift_study.py"), "0.4"], cwd=tmp_path,
                       capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert "v_hook = 0.40 m/s: peak hoist tension" in p.stdout
    assert (tmp_path / "crane_lift_study.png").is_file()
