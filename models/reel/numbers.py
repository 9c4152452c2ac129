#!/usr/bin/env python3
"""The figures models/reel/README.md quotes, from finished (or failed) runs of reel.json.

Usage: numbers.py RUN_DIR ...   (each an `offdyn run` output folder, named after its case)
Prints `case.name value` lines (scripts/doc-numbers.tsv greps them). Reads summary.json,
static.json, ranges.csv (the first static stage: the wound and transferred pipe) and
timeseries.csv.
"""
import csv, json, os, sys


def report(run):
    tag = os.path.basename(os.path.normpath(run))
    out = lambda k, v: print(f"{tag}.{k} {v:.6g}")
    s = json.load(open(os.path.join(run, "summary.json")))
    st = json.load(open(os.path.join(run, "static.json")))
    statics = [x for x in s["stages"] if x["type"] == "static"]
    for i, x in enumerate(statics):
        out(f"static{i + 1}_iterations", x["iterations"])
    out("U_E_static", st["E.tension"])
    out("takeoff_static", st["pipe.guide_tension"])
    out("strut_static", st["ramp_strut.tension"])
    rows = [r for r in csv.DictReader(open(os.path.join(run, "ranges.csv"))) if r["kind"] == "static"]
    n_free = int(st["pipe.elements_out"])
    free, reel = rows[:n_free - 1], rows[n_free:]
    kap = [float(r["curvature"]) for r in free]
    k = kap.index(max(kap))
    out("wheel_curvature", kap[k])
    out("wheel_plastic_curvature", float(free[k]["plastic_curvature"]))
    out("wheel_moment", float(free[k]["bending_moment"]))
    out("max_von_mises", max(float(r["von_mises"]) for r in rows) / 1e6)
    out("reel_curvature", float(reel[1]["curvature"]))
    out("reel_plastic_curvature", float(reel[1]["plastic_curvature"]))
    out("reel_moment", float(reel[1]["bending_moment"]))
    dyn = [x for x in s["stages"] if x["type"] == "dynamic"]
    if not dyn:
        return
    out("failed", 0 if s["status"] == "ok" else 1)
    if s["status"] != "ok":
        out("t_failed", dyn[-1]["t_end"])
    with open(os.path.join(run, "timeseries.csv")) as f:
        ts = list(csv.DictReader(f))
    ue = [float(r["E.tension"]) for r in ts]
    w = [float(r["reel_brake.speed"]) for r in ts]
    out("U_E_max", max(ue) / 1e3)
    out("U_E_min", min(ue) / 1e3)
    out("reel_speed_max", max(w))
    out("reel_speed_min", min(w))
    out("paid_out", float(ts[-1]["pipe.paid_out"]))
    out("t_end", float(ts[-1]["time"]))
    for name, e in s.get("events", {}).items():
        out(f"events_{name}", e["count"])
        if e["count"]:
            out(f"first_{name}", e["first"])


for run in sys.argv[1:]:
    report(run)
