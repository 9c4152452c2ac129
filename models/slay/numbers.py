#!/usr/bin/env python3
"""The figures models/slay/README.md quotes, from finished runs of slay.json.

Usage: numbers.py RUN_DIR ...   (each an `offdyn run` output folder)
Prints `name value` lines per run, the run's folder name first
(scripts/doc-numbers.tsv greps them). Reads static.json, ranges.csv and
timeseries.csv only.
"""
import csv, json, math, os, sys

OD, WT, E = 0.1135, 0.00595, 2.1e11
EA = E * math.pi * (OD - WT) * WT  # thin-wall steel area is exact enough here: EA for the axial strain


def rows(path, kind, line="pipe"):
    with open(path) as f:
        return [r for r in csv.DictReader(f) if r["line"] == line and r["kind"] == kind]


def report(run):
    tag = os.path.basename(os.path.normpath(run))
    st = json.load(open(os.path.join(run, "static.json")))
    out = lambda k, v: print(f"{tag}.{k} {v:.6g}")
    ranges = os.path.join(run, "ranges.csv")
    rs = rows(ranges, "static")
    s = [float(r["arc_length"]) for r in rs]
    vm = [float(r["von_mises"]) for r in rs]
    M = [float(r["bending_moment"]) for r in rs]
    T = [float(r["tension"]) for r in rs]
    kap = [float(r["curvature"]) for r in rs]
    n = len(rs)
    z = [st[f"pipe.{k}.position.z"] for k in range(n + 1)]
    x = [st[f"pipe.{k}.position.x"] for k in range(n + 1)]
    pitch = [st[f"pipe.{k}.euler_zyx.y"] for k in range(n + 1)]
    for c in "xz":
        out(f"S_{c}", st[f"pipe.end_last.reaction.{c}"])
        out(f"H_{c}", st[f"pipe.end_first.reaction.{c}"])
        out(f"hinge_{c}", st[f"hinge.reaction.{c}"])
    out("rope_S", st["rope_S.tension"])
    out("rope_P", st["rope_P.tension"])
    out("touchdown", st["pipe.touchdown_arc_length"])
    names = [f"D{i}" for i in range(1, 5)] + [f"R{i}" for i in range(1, 9)]
    for r in names:
        out(f"{r}_N", st[f"{r}.normal_force"])
    out("rollers_in_contact", sum(st[f"{r}.contact"] for r in names))
    out("last_stinger_roller", max([i for i in range(1, 9) if st[f"R{i}.contact"] > 0] or [0]))
    # The overbend peak: the largest stress; the sagbend peak: the largest
    # below 20 m depth (joint k lies between elements k and k + 1).
    ko = max(range(n), key=lambda k: vm[k])
    deep = [k for k in range(n) if 0.5 * (z[k] + z[k + 1]) < -20]
    ks = max(deep, key=lambda k: vm[k])
    for tagp, k in (("overbend", ko), ("sagbend", ks)):
        out(f"{tagp}_vm", vm[k] / 1e6)
        out(f"{tagp}_s", s[k])
        out(f"{tagp}_z", 0.5 * (z[k] + z[k + 1]))
        out(f"{tagp}_M", M[k])
        out(f"{tagp}_T", T[k])
    out("max_M_overbend", max(M[k] for k in range(n) if 0.5 * (z[k] + z[k + 1]) > -20))
    out("max_M_sagbend", max(M[k] for k in deep))
    # The signed moment: the turn between neighbouring elements in the x-z
    # plane (pitch k+1 - pitch k) gives its sign; the zero between the two
    # peaks is where it changes, interpolated linearly in M.
    sgn = [math.copysign(1.0, pitch[k + 1] - pitch[k]) for k in range(n)]
    zero = None
    for k in range(ks, ko):
        if sgn[k] != sgn[k + 1]:
            a, b = sgn[k] * M[k], sgn[k + 1] * M[k + 1]
            f = a / (a - b)
            zero = (s[k] + f * (s[k + 1] - s[k]), k)
    if zero:
        k = zero[1]
        out("zero_moment_s", zero[0])
        out("zero_moment_z", 0.5 * (z[k + 1] + z[k + 2]))
        out("zero_moment_x", 0.5 * (x[k + 1] + x[k + 2]))
    out("pipe_length", s[-1] + s[0])
    out("tension_S_joint", T[-1])
    # Curvature over the stinger: the mean over the joints between the first
    # and the last stinger roller in contact, against 1/R of the pipe's axis.
    segs = [int(st[f"R{i}.segment"]) for i in range(1, 9) if st[f"R{i}.contact"] > 0]
    if segs:
        lo, hi = min(segs), max(segs)
        on = kap[lo:hi]
        out("stinger_kappa_mean", sum(on) / len(on))
        out("stinger_kappa_max", max(on))
        out("stinger_kappa_min", min(on))
    # DNV simplified overbend criterion: the largest strain eps = kappa D / 2
    # + T / EA at the overbend.
    kmax = max(range(n), key=lambda k: kap[k] * OD / 2 + T[k] / EA if 0.5 * (z[k] + z[k + 1]) > -20 else 0)
    out("overbend_strain_pct", 100 * (kap[kmax] * OD / 2 + T[kmax] / EA))
    out("overbend_bending_strain_pct", 100 * kap[kmax] * OD / 2)
    ts = os.path.join(run, "timeseries.csv")
    summary = json.load(open(os.path.join(run, "summary.json")))
    out("static_iterations", summary["stages"][0]["iterations"])
    dyn = rows(ranges, "max")
    if any(x["type"] == "dynamic" for x in summary["stages"]):
        vmax = [float(r["von_mises"]) for r in dyn]
        vmin = [float(r["von_mises"]) for r in rows(ranges, "min")]
        swing = [(vmax[k] - vmin[k]) / 1e6 for k in range(n)]
        up = [k for k in range(n) if 0.5 * (z[k] + z[k + 1]) > -20]
        out("vm_envelope_max", max(vmax) / 1e6)
        ku = max(up, key=lambda k: swing[k])
        out("vm_swing_upper", swing[ku])
        out("vm_swing_upper_z", 0.5 * (z[ku] + z[ku + 1]))
        out("vm_swing_upper_x", 0.5 * (x[ku] + x[ku + 1]))
        out("vm_swing_lower", max(swing[k] for k in deep))
        out("vm_swing_lower_s", s[max(deep, key=lambda k: swing[k])])
        with open(ts) as f:
            tr = [r for r in csv.DictReader(f) if float(r["time"]) >= 8.0]  # after the ramp
        for c in "xz":
            v = [float(r[f"pipe.end_last.reaction.{c}"]) for r in tr]
            out(f"dyn_S_{c}_min", min(v))
            out(f"dyn_S_{c}_max", max(v))
            w = [float(r[f"pipe.52.velocity.{c}"]) for r in tr]
            out(f"v52_{c}_amp", 0.5 * (max(w) - min(w)))
        out("z52", st["pipe.52.position.z"])
        for r in ("rope_S",):
            v = [float(q[f"{r}.tension"]) for q in tr]
            out(f"dyn_{r}_min", min(v))
            out(f"dyn_{r}_max", max(v))


if __name__ == "__main__":
    for run in sys.argv[1:]:
        report(run)
