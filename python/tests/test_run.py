"""Runs in-process against the CLI's files, failed and interrupted runs, results."""
import csv
import json
import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import offdyn
from conftest import CRANE, JLAY, run_cli

G = 9.81


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    return {name: values[:, j] for j, name in enumerate(header)}


def test_run_equals_the_cli_csv_to_round_off(tmp_path, exe):
    """LC-2 (statics, then a heaving deck) for 3 s: every column of the
    in-process run against timeseries.csv of `offdyn run`, which prints 12
    significant digits: so to 1e-11 of each column's largest magnitude (the
    same engine and the same steps; only the printing rounds)."""
    cli = run_cli(exe, "run", CRANE, "--case", "LC-2", "--t-end", 3, "--out", tmp_path / "cli", "-q")
    assert cli.returncode == 0, cli.stderr
    csv_cols = read_csv(tmp_path / "cli" / "timeseries.csv")
    r = offdyn.load(CRANE).run(case="LC-2", t_end=3)
    assert r.status == "ok" and r.columns == list(csv_cols)[1:]
    assert len(r) == len(csv_cols["time"]) == 301
    for name, ref in csv_cols.items():
        scale = max(np.abs(ref).max(), 1e-300)
        np.testing.assert_allclose(r[name], ref, rtol=0, atol=1e-11 * scale, err_msg=name)
    static_cli = json.loads((tmp_path / "cli" / "static.json").read_text())
    assert r.static.keys() == static_cli.keys()
    for k, v in static_cli.items():
        assert math.isclose(r.static[k], v, rel_tol=1e-12, abs_tol=1e-12), k
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert [s["steps"] for s in r.summary["stages"] if s["type"] == "dynamic"] == \
           [s["steps"] for s in summary["stages"] if s["type"] == "dynamic"]


def test_arrays_are_numpy_without_copy(hook_dict):
    r = offdyn.load(hook_dict).run()
    t = r["hoist.tension"]
    assert isinstance(t, np.ndarray) and t.dtype == np.float64 and t.flags["C_CONTIGUOUS"]
    assert t.base is not None  # a view of the engine's own buffer, not a copy
    assert r["hoist.tension"] is t
    assert r.time[0] == 0 and math.isclose(r.time[-1], 5.0) and len(r.time) == 101
    # statics: the rope carries the hook's weight, m g, to the static tolerance (1e-6 of the weight)
    assert math.isclose(r.static["hoist.tension"], 1000 * G, rel_tol=1e-6)
    assert math.isclose(r.static["hook.position.z"], 10 - 1000 * G * 20 / 6.5e7, rel_tol=1e-9)
    df = r.to_pandas()
    assert list(df.columns) == r.columns and df.index.name == "time"
    np.testing.assert_array_equal(df["hoist.tension"].to_numpy(), t)
    assert r.units["hoist.tension"] == "N" and r.summary["status"] == "ok"


def test_vector_channel_and_a_channel_that_does_not_exist():
    r = offdyn.load(CRANE).run(t_end=0.1)
    pos = r["load.position"]
    assert pos.shape == (len(r), 3)
    np.testing.assert_array_equal(pos[:, 2], r["load.position.z"])
    with pytest.raises(KeyError, match="did you mean 'hoist.tension'"):
        r["hoist.tensoin"]
    with pytest.raises(KeyError, match="no channel 'nothing.here'"):
        r["nothing.here"]
    assert "hoist.tension" in r and "load.position" in r and "x" not in r


def test_ranges_and_static_of_a_line():
    r = offdyn.load(JLAY).run(case="R4-SP-L700", t_end=0)
    assert r.status == "ok"
    ranges = r.ranges
    assert {"line", "kind", "time", "arc_length"} <= set(ranges.columns)
    assert set(ranges["kind"]) >= {"static", "min", "max"}
    # the horizontal forces at S and H balance (frictionless statics, models/jlay/README.md)
    px_s, px_h = r.static["pipe.end_last.reaction.x"], r.static["pipe.end_first.reaction.x"]
    assert px_s > 0 and math.isclose(px_s, -px_h, rel_tol=1e-3)


def test_out_folder_has_the_cli_files(tmp_path, hook_dict):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "ranges.csv").write_text("line,kind,time,arc_length\nold,static,0,1\n")
    r = offdyn.load(hook_dict).run(out=tmp_path / "run", t_end=1)
    assert r.ranges.empty and not (tmp_path / "run" / "ranges.csv").exists()  # not an earlier run's
    assert r.out == tmp_path / "run"
    for f in ("timeseries.csv", "summary.json", "static.json"):
        assert (tmp_path / "run" / f).is_file()
    np.testing.assert_allclose(read_csv(tmp_path / "run" / "timeseries.csv")["hoist.tension"],
                               r["hoist.tension"], rtol=1e-11)


def test_solver_override_and_bad_settings(hook_dict):
    scene = offdyn.load(hook_dict)
    r = scene.run(solver="rk4:dt=1e-3", t_end=0.5)
    assert r.summary["stages"][1]["steps"] == 500
    with pytest.raises(offdyn.SceneError, match="unknown solver 'rk5'"):
        scene.run(solver="rk5")
    with pytest.raises(offdyn.SceneError, match="bad solver setting"):
        scene.run(solver="rk4:dt")
    with pytest.raises(ValueError):
        scene.run(t_end=-1)


def test_failed_run_raises_and_keeps_the_partial_results(hook_dict, exe, tmp_path):
    """The winch hauls the 20 m rope in at 10 m/s: it reaches its floor at about 2 s (exit 3 in the CLI)."""
    hook_dict["motions"] = {"haul": {"type": "expr", "value": "-10*t", "rate": "-10"}}
    hook_dict["forces"][0]["payout"] = "haul"
    hook_dict["analysis"] = [{"type": "dynamic", "t_end": 5, "solver": {"type": "rk4", "dt": 1e-4}}]
    scene = offdyn.load(hook_dict)
    with pytest.raises(offdyn.RunError) as info:
        scene.run()
    e = info.value
    assert e.exit_code == 3 and e.result is not None and e.result.status == "failed"
    assert 0.5 < e.result.time[-1] < 2.5 and len(e.result["hoist.tension"]) == len(e.result.time)
    assert e.message == e.result.summary["error"]
    path = tmp_path / "haul.json"
    path.write_text(json.dumps(hook_dict))
    cli = run_cli(exe, "run", path, "--out", tmp_path / "cli", "-q")
    assert cli.returncode == 3 and e.message in cli.stderr


def test_step_above_the_stability_limit_is_refused(hook_dict):
    with pytest.raises(offdyn.RunError, match="above the stability limit") as info:
        offdyn.load(hook_dict).run(solver="rk4:dt=0.05")
    assert info.value.exit_code == 2 and info.value.result is None


def test_ctrl_c_stops_the_run_and_keeps_the_results(hook_dict):
    """SIGINT 0.3 s into a run of 2e7 steps (some 30 s here): KeyboardInterrupt soon after, with the
    rows so far. Were Ctrl-C not seen, the run would end normally and pytest.raises fail."""
    hook_dict["analysis"] = [{"type": "dynamic", "t_end": 2000, "solver": {"type": "rk4", "dt": 1e-4}}]
    scene = offdyn.load(hook_dict)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt) as info:
        scene.run()
    timer.join()
    assert time.monotonic() - start < 20
    r = info.value.result
    assert r.status == "interrupted" and 0 < r.time[-1] < 2000 and len(r["hoist.tension"]) == len(r.time)
    assert scene.run(t_end=0.1).status == "ok"  # the stop does not stay set for the next run


def test_the_gil_is_released_during_a_run(hook_dict):
    hook_dict["analysis"] = [{"type": "dynamic", "t_end": 20, "solver": {"type": "rk4", "dt": 1e-4}}]
    scene = offdyn.load(hook_dict)
    count, stop = [0], threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.05)
    before = count[0]
    start = time.monotonic()
    scene.run()
    wall = time.monotonic() - start
    during = count[0] - before
    stop.set()
    t.join()
    # a Python thread holding the GIL for the whole run would leave the counter still
    assert during > 1000 * wall, (during, wall)


def test_events_are_in_the_result():
    """output.events through the Python run: x = 0.1 cos(10 t) goes below
    0.05 m at w t = pi/3 + 2 pi n; the second episode is still going on at
    t_end = 1 s. The times are interpolated between output samples, good to
    1.6e-4 s here (tests/test_events.cpp derives the bound)."""
    scene = offdyn.load({
        "gravity": [0, 0, 0],
        "bodies": [{"name": "m", "type": "point_mass", "mass": 2, "position": [0.1, 0, 0]}],
        "forces": [{"name": "k", "type": "spring_damper", "from": [-1, 0, 0], "to": "m", "stiffness": 200,
                    "free_length": 1}],
        "analysis": [{"type": "dynamic", "t_end": 1.0, "solver": {"type": "rk4", "dt": 1e-3}}],
        "output": {"dt": 0.01, "channels": ["k.tension"],
                   "events": [{"name": "low", "channel": "m.position.x", "below": 0.05}]}})
    r = scene.run()
    low = r.events["low"]
    assert low["count"] == 2 and low["episodes"][1]["open"] and low["episodes"][1]["end"] is None
    assert abs(low["first"] - math.pi / 30) < 1.6e-4
    assert "event low: 2 episodes" in r.log
    assert offdyn.load(CRANE).run(t_end=0.01).events == {}
