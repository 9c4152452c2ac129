#!/usr/bin/env python3
"""Writes models/slay/slay.json (the scene is what ships; this only saves
typing its 12 rollers and the 29 points of the pipe's start path, all of
them expressions over the scene's parameters, so that stinger_radius and
liftoff_arc move them). Run it after editing and commit both."""
import json, sys
# The stinger's type: "beam" (curved, stress-free along its arc; rollers on
# its nodes) or "line" (rigid elements, straight chord, rollers on posts).
STINGER = sys.argv[1] if len(sys.argv) > 1 else "beam"
P = {}
def rollers():
    out = []
    # deck rollers on the vessel, under the horizontal firing line
    for i, x in enumerate([0, 7.5, 15, 22.5]):
        out.append({"name": f"D{i+1}", "type": "roller", "body": "vessel", "line": "pipe",
                    "at": [x, 0, "=zS - rp - rr + pre"], "axis": [0, 1, 0], "radius": "=rr",
                    "stiffness": "=k_roller", "damping": "=c_roller"})
    for i, s in enumerate([2, 6, 10, 14, 18, 22, 26, 30]):
        phi = f"{s}/R"
        body = f"stinger.{2 * i + 1}" if STINGER == "beam" else f"stinger.{i}"
        out.append({"name": f"R{i+1}", "type": "roller", "body": body, "line": "pipe",
                    "at": [f"=-(R - rr + pre)*sin({phi})", 0, f"=zC + (R - rr + pre)*cos({phi})"],
                    "axis": [0, 1, 0], "radius": "=rr", "stiffness": "=k_roller", "damping": "=c_roller"})
    return out

path = [["=xTD - Lrest", 0, "=zb"], ["=xTD", 0, "=zb"]]
K = 16
for k in range(1, K + 1):
    path.append([f"=xTD + xiL*{k}/{K}", 0, f"=zb + a*(cosh(xiL*{k}/{K}/a) - 1)"])
J = 10
for j in range(1, J + 1):
    phi = f"th*{J - j}/{J}"
    path.append([f"=-Rp*sin({phi})", 0, f"=zC + Rp*cos({phi})"])
path.append(["=xS", 0, "=zS"])

section = {"outer_diameter": "=OD", "wall_thickness": "=WT", "youngs_modulus": 2.1e11, "density": 7900,
           "contents_density": "=rho_c", "contents_pressure_factor": "=rho_c/1025", "yield_stress": 4.48e8}
if STINGER == "beam":
    stinger = {"name": "stinger", "type": "beam", "elements": 16,
               "path": [[f"=-(R - hU)*sin({2 * j}/R)", 0, f"=zC + (R - hU)*cos({2 * j}/R)"] for j in range(17)],
               "section": {"mass_per_length": 400, "diameter": 0.5, "EA": 1e10, "EI": 5e9, "GJ": 1e9},
               "hydro": {"cd_normal": 1.2, "ca_normal": 1.0}}
    rope_body = "stinger.13"
    rope_at = {"xr": "=-(R - hU)*sin(26/R)", "zr": "=zC + (R - hU)*cos(26/R)"}
else:
    stinger = {"name": "stinger", "type": "line", "elements": 8,
               "from": [0, 0, "=zU"], "to": ["=-Lst*cos(beta)", 0, "=zU - Lst*sin(beta)"],
               "section": {"mass_per_length": 400, "diameter": 0.5, "EA": 1e10, "EI": 5e9, "GJ": 1e9},
               "hydro": {"cd_normal": 1.2, "ca_normal": 1.0}}
    rope_body = "stinger.6"
    rope_at = {"xr": "=-26*cos(beta)", "zr": "=zU - 26*sin(beta)"}

scene = {
  "format": "offdyn/1",
  "name": "slay",
  "description": "S-lay of a 4 inch pipe at 100 m depth (seed 9.3.2): tensioner at S on the deck, deck rollers, "
                 "a stinger hinged at U and hung on two ropes, rollers along its curve, overbend, sagbend, seabed",
  "parameters": {
    "stinger_radius": 50,
    "liftoff_arc": 27,
    "OD": 0.1135, "WT": 0.00595, "rho_c": 0, "depth": 100,
    "zS": 3, "xS": 30, "rr": 0.15, "pre": 2e-4, "hU": 1.5, "Lst": 32, "Lrest": 40,
    "k_roller": 1e7, "c_roller": 1e4, "dt_dyn": 0.01,
    "R": "=stinger_radius", "rp": "=OD/2", "Rp": "=R + rp", "zC": "=zS - Rp", "zU": "=zS - rp - hU",
    "beta": "=Lst/(2*R)", "zb": "=-depth",
    "th": "=liftoff_arc/R", "xL": "=-Rp*sin(th)", "zL": "=zC + Rp*cos(th)",
    "a": "=(zL - zb)/(1/cos(th) - 1)", "xiL": "=a*asinh(tan(th))", "xTD": "=xL - xiL",
    **rope_at,
    "L_rope": "=sqrt((6 - xr)^2 + 1.5^2 + (22 - zr)^2) - 0.01"
  },
  "gravity": [0, 0, -9.81],
  "environment": {
    "water": {"density": 1025, "depth": "=depth"},
    "seabed": {"stiffness": 1.1e5, "damping": 0, "friction": {"axial": 0.02, "lateral": 0.04}}
  },
  "motions": {"vessel_motion": {"type": "harmonic"}},
  "bodies": [{"name": "vessel", "type": "kinematic", "motion": "vessel_motion",
              "markers": {"A_S": [6, -3, 22], "A_P": [6, 3, 22]}}],
  "assemblies": [
    {"name": "pipe", "type": "line", "elements": 220, "path": path, "section": section,
     "hydro": {"cd_normal": 1.0, "ca_normal": 1.0}, "seabed_contact": True,
     "ends": {"first": {"joint": "spherical", "body": "ground"},
              "last": {"joint": "spherical", "body": "vessel"}}},
    stinger
  ],
  "joints": [{"name": "hinge", "type": "revolute", "body1": "vessel", "body2": "stinger.first",
              "at": [0, 0, "=zU"], "axis": [0, 1, 0]}],
  "forces": [
    {"name": "rope_S", "type": "rope", "path": ["vessel.A_S", {"body": rope_body, "point": [0, 1.5, 0]}],
     "EA": 2e8, "damping": 2e5, "length": "=L_rope"},
    {"name": "rope_P", "type": "rope", "path": ["vessel.A_P", {"body": rope_body, "point": [0, -1.5, 0]}],
     "EA": 2e8, "damping": 2e5, "length": "=L_rope"}
  ] + rollers(),
  "analysis": [{"type": "static"}],
  "output": {"dt": 0.1, "channels": ["pipe.end_last.reaction", "hinge.reaction", "hinge.moment",
                                      "rope_S.tension", "rope_P.tension", "pipe.52.velocity", "pipe.52.position",
                                      "vessel.position", "pipe.touchdown_arc_length"]
                                     + [f"D{i}.force" for i in range(1, 5)] + [f"R{i}.force" for i in range(1, 9)]},
  "cases": {
    "4in-P": {},
    "4in-N": {"parameters": {"rho_c": 1025}},
  }
}
dyn = {"motions": {"vessel_motion": {"ramp": 8, "surge": [{"amplitude": 0.5, "period": 8.0, "phase_deg": 90}],
                                     "heave": [{"amplitude": 1.0, "period": 8.0}]}},
       "analysis": [{"type": "static"},
                    {"type": "dynamic", "t_end": 24,
                     "solver": {"type": "generalized_alpha", "dt": "=dt_dyn", "rho_inf": 0.8}}]}
scene["cases"]["4in-P-dyn"] = dyn
# sensitivity (statics of the air-filled pipe): the stinger's radius at the
# same lift-off station, and the lift-off station (the tension) at R = 50 m
scene["cases"]["4in-P-R40"] = {"parameters": {"stinger_radius": 40}}
scene["cases"]["4in-P-R70"] = {"parameters": {"stinger_radius": 70}}
scene["cases"]["4in-P-lift23"] = {"parameters": {"liftoff_arc": 23}}
scene["cases"]["4in-P-lift19"] = {"parameters": {"liftoff_arc": 19}}
if STINGER == "beam":
    # the same statics with the stinger as a line of 8 rigid elements (a
    # straight chord from U, the rollers on posts up to the same curve)
    line_stinger = {"type": "line", "elements": 8, "path": None,
                    "from": [0, 0, "=zU"], "to": ["=-Lst*cos(beta)", 0, "=zU - Lst*sin(beta)"]}
    patch = {"assemblies": {"stinger": line_stinger},
             "parameters": {"xr": "=-26*cos(beta)", "zr": "=zU - 26*sin(beta)"},
             "forces": {f"R{i + 1}": {"body": f"stinger.{i}"} for i in range(8)}}
    for r in ("rope_S", "rope_P"):
        patch["forces"][r] = {"path": ["vessel.A_" + r[-1], {"body": "stinger.6", "point": [0, 1.5 if r == "rope_S" else -1.5, 0]}]}
    scene["cases"]["4in-P-line-stinger"] = patch
import copy
d2 = copy.deepcopy(dyn); d2["parameters"] = {"rho_c": 1025}
scene["cases"]["4in-N-dyn"] = d2
# the same without the surge: the heave alone
d3 = copy.deepcopy(dyn); d3["motions"]["vessel_motion"]["surge"] = []
scene["cases"]["4in-P-dyn-heave"] = d3
open(__import__("os").path.join(__import__("os").path.dirname(__file__), "slay.json"), "w").write(json.dumps(scene, indent=2) + "\n")
