#!/usr/bin/env python3
"""The figures models/reel/README.md quotes, from finished (or failed) runs of reel.json.

Usage: numbers.py RUN_DIR ...   (each an `offdyn run` output folder, named after its case)
       numbers.py --compare FULL_RUN SURROGATE_RUN ...   (the network against the full model)
Prints `case.name value` lines (scripts/doc-numbers.tsv greps them). Reads summary.json,
static.json, ranges.csv (the first static stage: the wound and transferred pipe) and
timeseries.csv.
"""
import csv, json, math, os, sys


def report(run):
    tag = os.path.basename(os.path.normpath(run))
    out = lambda k, v: print(f"{tag}.{k} {v:.6g}")
    s = json.load(open(os.path.join(run, "summary.json")))
    if not os.path.exists(os.path.join(run, "static.json")):  # the network's run has no static stage
        return dynamics(run, s, out)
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
    dynamics(run, s, out)


def dynamics(run, s, out):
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
    late = [u for r, u in zip(ts, ue) if float(r["time"]) >= 20]  # after the laying speed's ramp and the waves' fade-in
    out("U_E_mean20", sum(late) / len(late) / 1e3)
    out("U_E_min", min(ue) / 1e3)
    out("reel_speed_max", max(w))
    out("reel_speed_min", min(w))
    if "pipe.paid_out" in ts[-1]:
        out("paid_out", float(ts[-1]["pipe.paid_out"]))
    out("t_end", float(ts[-1]["time"]))
    for name, e in s.get("events", {}).items():
        out(f"events_{name}", e["count"])
        if e["count"]:
            out(f"first_{name}", e["first"])




def compare(full, surr):
    """Errors of the network's run against the full model's: U_E and the reel's relative speed,
    RMS and largest over the common output times, and the ratio of the dynamic stages' CPU time."""
    tag = os.path.basename(os.path.normpath(surr))
    out = lambda k, v: print(f"{tag}.{k} {v:.6g}")
    fa = list(csv.DictReader(open(os.path.join(full, "timeseries.csv"))))
    ta = [float(r["time"]) for r in fa]
    # The full model's dynamics start after the static stages' `tau` (1 ms): its series
    # is interpolated linearly at the network run's output times.
    b = [r for r in csv.DictReader(open(os.path.join(surr, "timeseries.csv"))) if ta[0] <= float(r["time"]) <= ta[-1]]

    def at(ch, t):
        i = max(1, min(len(ta) - 1, next(k for k in range(len(ta)) if ta[k] >= t)))
        f = (t - ta[i - 1]) / (ta[i] - ta[i - 1])
        return (1 - f) * float(fa[i - 1][ch]) + f * float(fa[i][ch])

    for ch, name, unit in [("E.tension", "U_E", 1e3), ("reel_brake.speed", "speed", 1.0)]:
        ref = [at(ch, float(r["time"])) / unit for r in b]
        d = [float(r[ch]) / unit - x for r, x in zip(b, ref)]
        out(f"{name}_rms_error", math.sqrt(sum(x * x for x in d) / len(d)))
        out(f"{name}_rms", math.sqrt(sum(x * x for x in ref) / len(ref)))
        out(f"{name}_max_error", max(abs(x) for x in d))
    sf, ss = (json.load(open(os.path.join(x, "summary.json"))) for x in (full, surr))
    wall = lambda s: sum(st["wall_seconds"] for st in s["stages"] if st["type"] == "dynamic")
    out("speedup", wall(sf) / wall(ss))
    out("samples", len(b))


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] == "--compare":  # --compare FULL SURROGATE [FULL SURROGATE ...]
        for i in range(1, len(args), 2):
            compare(args[i], args[i + 1])
    else:
        for run in args:
            report(run)
