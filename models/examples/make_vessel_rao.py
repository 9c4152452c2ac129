#!/usr/bin/env python3
"""Writes vessel_rao.json: ILLUSTRATIVE displacement RAOs of a 100 m x 24 m
barge at 6 m draft, from long-wave Froude-Krylov factors and one-DOF
oscillators (heave and pitch Tn ~ 6.6 s, zeta 0.2-0.25; roll Tn 10 s, zeta
0.08). They have the right shape and limits (heave -> 1 m/m, pitch -> wave
slope in long waves) but are NOT from a diffraction analysis: use a real
vessel's RAOs for design. Run: python3 make_vessel_rao.py"""
import cmath, json, math

g, L, B, T = 9.81, 100.0, 24.0, 6.0
periods = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18, 20, 25, 30]
headings = [0, 30, 60, 90, 120, 150, 180]  # going to, from the bow towards port


def sinc(x):
    return 1.0 if abs(x) < 1e-9 else math.sin(x) / x


def moment_factor(x):  # 3 (sin x - x cos x) / x^3 -> 1 for long waves
    return 1.0 if abs(x) < 1e-4 else 3 * (math.sin(x) - x * math.cos(x)) / x ** 3


def oscillator(w, wn, zeta):
    r = w / wn
    return 1 / complex(1 - r * r, 2 * zeta * r)


dofs = {d: {"amplitude": [], "phase": []} for d in ("surge", "sway", "heave", "roll", "pitch", "yaw")}
for Tp in periods:
    w = 2 * math.pi / Tp
    k = w * w / g
    rows = {d: ([], []) for d in dofs}
    for hd in headings:
        b = math.radians(hd)
        kl, kb = k * L * math.cos(b) / 2, k * B * math.sin(b) / 2
        depth = math.exp(-k * T / 2)
        z = {
            # surge/sway follow the particle excursion (90 deg lag) in long waves
            "surge": math.cos(b) * depth * sinc(kl) * sinc(kb) * cmath.exp(-0.5j * math.pi),
            "sway": math.sin(b) * depth * sinc(kl) * sinc(kb) * cmath.exp(-0.5j * math.pi),
            "heave": depth * sinc(kl) * sinc(kb) * oscillator(w, 0.952, 0.2),
            # rotations in deg per metre of wave amplitude
            "pitch": math.degrees(k * math.cos(b) * depth * moment_factor(kl) * sinc(kb)) * oscillator(w, 0.95, 0.25) * cmath.exp(-0.5j * math.pi),
            "roll": math.degrees(k * math.sin(b) * depth * moment_factor(kb) * sinc(kl)) * oscillator(w, 2 * math.pi / 10, 0.08) * cmath.exp(-0.5j * math.pi),
            "yaw": math.degrees(0.3 * k * math.sin(2 * b) * depth * sinc(kl) * sinc(kb)) * cmath.exp(-0.5j * math.pi),
        }
        for d, c in z.items():
            rows[d][0].append(round(abs(c), 5))
            rows[d][1].append(round(-math.degrees(cmath.phase(c)), 2))  # stored as a lag
    for d in dofs:
        dofs[d]["amplitude"].append(rows[d][0])
        dofs[d]["phase"].append(rows[d][1])

table = {
    "description": "ILLUSTRATIVE RAOs of a 100 m x 24 m barge, draft 6 m (make_vessel_rao.py); not from a diffraction analysis",
    "conventions": {"phase": "lag", "phase_units": "deg", "rotation_units": "deg", "frequency": "period",
                    "heading": "going_to", "symmetry": "xz", "reference_point": [0, 0, 0]},
    "frequencies": periods,
    "headings_deg": headings,
}
table.update(dofs)
with open("vessel_rao.json", "w") as f:  # one line per key and per table row
    f.write("{\n")
    items = list(table.items())
    for i, (key, v) in enumerate(items):
        end = ",\n" if i + 1 < len(items) else "\n"
        if key in dofs:
            f.write(' "%s": {\n' % key)
            for part in ("amplitude", "phase"):
                rows = ",\n    ".join(json.dumps(r) for r in v[part])
                f.write('  "%s": [\n    %s\n  ]%s' % (part, rows, ",\n" if part == "amplitude" else "\n"))
            f.write(" }" + end)
        else:
            f.write(' "%s": %s%s' % (key, json.dumps(v), end))
    f.write("}\n")
