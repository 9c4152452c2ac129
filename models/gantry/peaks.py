#!/usr/bin/env python3
"""Peaks of the gantry's channels in a finished run (models/gantry/README.md).

Usage: models/gantry/peaks.py RUN_DIR [T_FROM [T_TO]]
       models/gantry/peaks.py --static SCENE RUN_DIR

Prints, for each column of the run, the largest value, the
smallest and the largest magnitude from T_FROM (default 0) to T_TO (default
the end), each with its time, one line per column:
  COLUMN  max V at T  min V at T  |max| V at T
Forces in kN, angles in mrad, displacements in mm; the static equilibrium
(the run's first row) is printed too. scripts/doc-numbers.tsv reads these
lines.

--static compares the legs' vertical forces at the static equilibrium
(RUN_DIR/static.json) with those of a rigid frame on four equal springs:
the deflections are a plane, so F_i = W/4 + x_i Sx/(4 a^2) + y_i Sy/(4 b^2),
x_i, y_i the feet from their centroid O, Sx, Sy the moments the legs carry
about O: the weight W at the centre of mass of frame and load, plus the
wind's forces at their heights above the feet.
"""
import csv, json, math, re, sys

SCALE = {"force": (1e-3, "kN"), "tension": (1e-3, "kN"), "normal_force": (1e-3, "kN"),
         "euler_zyx": (1e3, "mrad"), "position": (1e3, "mm")}


def scene_parameters(path):
    """The scene's plain-number parameters (// comments stripped)."""
    text = re.sub(r"//[^\n]*", "", open(path).read())
    return {k: v for k, v in json.loads(text)["parameters"].items() if isinstance(v, (int, float))}


def rot_zyx(yaw, pitch, roll):
    cz, sz, cy, sy, cx, sx = (math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch),
                              math.cos(roll), math.sin(roll))
    return [[cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
            [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
            [-sy, cy * sx, cy * cx]]


def static_check(scene, run):
    p = scene_parameters(scene)
    st = json.load(open(run + "/static.json"))
    vec = lambda name: [st[name + ".x"], st[name + ".y"], st[name + ".z"]]
    rF, rL = vec("frame.position"), vec("load.position")
    e = vec("frame.euler_zyx")
    R = rot_zyx(e[2], e[1], e[0])
    at = lambda r, m: [r[i] + sum(R[i][j] * m[j] for j in range(3)) for i in range(3)]
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
    feet = [at(rF, [sx * p["a"] - p["xF"], sy * p["b"] - p["yF"], -p["zF"]]) for sx, sy in corners]
    O = [sum(f[i] for f in feet) / 4 for i in range(3)]
    mF, mL, g = p["m_F"], p["m_L"], 9.81
    W = (mF + mL) * g
    com = [(mF * rF[i] + mL * rL[i]) / (mF + mL) for i in range(3)]
    Sx, Sy = W * (com[0] - O[0]), W * (com[1] - O[1])
    for x, F in ((at(rF, [0, 0, p["z_wind_frame"] - p["zF"]]), vec("wind_frame.force")), (rL, vec("wind_load.force"))):
        Sx += (x[2] - O[2]) * F[0]
        Sy += (x[2] - O[2]) * F[1]
    a2 = sum((f[0] - O[0]) ** 2 for f in feet) / 4
    b2 = sum((f[1] - O[1]) ** 2 for f in feet) / 4
    total = 0
    for i, f in enumerate(feet, 1):
        share = W / 4 + (f[0] - O[0]) * Sx / (4 * a2) + (f[1] - O[1]) * Sy / (4 * b2)
        Fz = st[f"leg{i}.force.z"]
        total += Fz
        print(f"leg{i} static {Fz / 1e3:.2f} kN  rigid frame {share / 1e3:.2f} kN  difference {Fz - share:.1f} N")
    print(f"legs total {total / 1e3:.2f} kN  (m_F + m_L) g {W / 1e3:.2f} kN")
    print(f"centre of mass from O: x {com[0] - O[0]:.4f} m  y {com[1] - O[1]:.4f} m; "
          f"wind moments Sx {Sx / W - com[0] + O[0]:.4f} W m  Sy {Sy / W - com[1] + O[1]:.4f} W m")


def main():
    if sys.argv[1] == "--static":
        return static_check(sys.argv[2], sys.argv[3])
    run = sys.argv[1]
    t_from = float(sys.argv[2]) if len(sys.argv) > 2 else 0.0
    t_to = float(sys.argv[3]) if len(sys.argv) > 3 else math.inf
    with open(run + "/timeseries.csv") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], [[float(x) for x in r] for r in rows[1:]]
    time = [r[0] for r in data]
    for j, name in enumerate(head[1:], 1):
        quantity = name.split(".")[1] if name.count(".") >= 2 else name.split(".")[-1]
        scale, unit = SCALE.get(quantity, (1.0, ""))
        col = [r[j] * scale for r in data]
        sel = [(t, v) for t, v in zip(time, col) if t_from - 1e-9 <= t <= t_to + 1e-9]
        if not sel:
            continue
        hi = max(sel, key=lambda p: p[1])
        lo = min(sel, key=lambda p: p[1])
        mag = max(sel, key=lambda p: abs(p[1]))
        print(f"{name:28s} static {col[0]:.6g} {unit}  max {hi[1]:.6g} at {hi[0]:.2f}  "
              f"min {lo[1]:.6g} at {lo[0]:.2f}  |max| {abs(mag[1]):.6g} at {mag[0]:.2f}")


if __name__ == "__main__":
    main()
