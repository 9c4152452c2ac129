#!/usr/bin/env python3
"""Writes models/reel/reel.json, the reel-lay system of seed 9.3.3 (Fig. 9.42,
Table 9.7, 4-inch pipe). The scene is what ships; this script only does the
geometry that would be tedious by hand: the common tangent from the reel to
the guide wheel, the pipe's start path over the wheel and the wheel's rollers.
Run it after editing and commit both."""
import json, math, os, subprocess, sys, tempfile
OFFDYN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../build/offdyn")

# Table 9.7 and our choices (README: "Model").
R_W = 10.0            # winding radius: the pipe layer on the reel (D_I = 15 m ... D_0 = 25 m)
D_P = 25.7            # gear's dividing diameter: the brake force acts at D_P / 2
L_H = 55.0            # reel to the ramp's hinge
ALPHA_R = 60.0        # ramp inclination
L_R = 20.0            # ramp length
R_H = 8.0             # guide wheel radius (at the pipe's axis)
M_RAMP = 120e3
I_REEL = 2.75e8       # 2.5 ... 3.0 10^8 kg m^2
M_REEL = 2.5e6
OD, WT = 0.1143, 0.0060   # 4 inch pipe, 16.0 kg/m of steel (Table 9.7: m_u = 16 kg)
L_ELEM = 1.0          # element length: 7.2 deg of the wheel, 5.7 deg of the reel
S_WHEEL = 18.5        # where the pipe leaves the wheel, along the ramp from the hinge
S_E = 17.0            # the tensioner's grip at the start (point E), along the ramp
R_ROLL = 0.25         # the wheel as rollers on its rim, every 6 deg
T_NOMINAL = 100e3     # the tension the system is stretched to before the dynamics (README: "Model")
STRETCH = 0.0
STORED = 25           # elements on the reel: 25 m of pipe (the reel's inertia holds the rest)

reel_c = (-30.0, 22.0)          # x, z of the reel's axis (vessel frame = world at t = 0)
H = (reel_c[0] + L_H, 8.0)      # the ramp's hinge on the deck
a = math.radians(ALPHA_R)
up = (-math.cos(a), math.sin(a))            # up the ramp, towards the reel
n_w = (math.sin(a), math.cos(a))            # normal of the ramp on the wheel's side away from its centre
P_w = (H[0] + S_WHEEL * up[0], H[1] + S_WHEEL * up[1])
C_w = (P_w[0] - R_H * n_w[0], P_w[1] - R_H * n_w[1])
E = (H[0] + S_E * up[0], H[1] + S_E * up[1])

# Upper common tangent of the reel's winding circle and the wheel.
D = (C_w[0] - reel_c[0], C_w[1] - reel_c[1])
d = math.hypot(*D)
Dh = (D[0] / d, D[1] / d)
Dp = (-Dh[1], Dh[0])
cphi = (R_W - R_H) / d
sphi = math.sqrt(1 - cphi * cphi)
n_t = (cphi * Dh[0] + sphi * Dp[0], cphi * Dh[1] + sphi * Dp[1])
T1 = (reel_c[0] + R_W * n_t[0], reel_c[1] + R_W * n_t[1])   # take-off from the reel
T2 = (C_w[0] + R_H * n_t[0], C_w[1] + R_H * n_t[1])         # onto the wheel

ang_w, ang_t = math.atan2(n_w[1], n_w[0]), math.atan2(n_t[1], n_t[0])
wrap = ang_t - ang_w
path = [E, P_w]
K = 24
for k in range(1, K):
    ang = ang_w + wrap * k / K
    path.append((C_w[0] + R_H * math.cos(ang), C_w[1] + R_H * math.sin(ang)))
path += [T2, T1]
L_free = sum(math.dist(path[i], path[i + 1]) for i in range(len(path) - 1))
N = round(L_free / L_ELEM)

rollers = []
step = math.radians(6.0)
k = 0
ang = ang_w - 2 * step
while ang <= ang_t + 2 * step + 1e-9:
    r = R_H - OD / 2 - R_ROLL
    rollers.append({"name": f"wheel_{k}", "type": "roller", "body": "ramp", "line": "pipe",
                    "at": [round(C_w[0] + r * math.cos(ang), 6), 0, round(C_w[1] + r * math.sin(ang), 6)],
                    "axis": [0, 1, 0], "radius": R_ROLL, "stiffness": "=k_wheel", "damping": "=c_wheel"})
    ang += step
    k += 1

ramp_c = (H[0] + 0.5 * L_R * up[0], H[1] + 0.5 * L_R * up[1])
strut_ramp = (H[0] + 14 * up[0], H[1] + 14 * up[1])
strut_deck = (H[0] - 16, H[1])
EA = 2.1e11 * math.pi / 4 * (OD**2 - (OD - 2 * WT)**2)

# Table 9.8: amplitudes [m, m, deg] and phases [deg] of eq. 9.98. The OCR lost the periods of
# F1-F3; T = 4.5 sqrt(Hs) is ours (the middle of DNV-RP-C205's JONSWAP range 3.6 ... 5 sqrt(Hs)),
# F4's 10 s is the seed's.
WAVES = {"F1": (0.12, 90, 0.40, 75, 0.15, -45, 4.5 * math.sqrt(3.0)),
         "F2": (0.00, 0, 0.45, 90, 2.55, 20, 4.5 * math.sqrt(3.0)),
         "F3": (1.00, -100, 2.20, 0, 4.10, 60, 4.5 * math.sqrt(5.0)),
         "F4": (0.27, -95, 0.27, 0, 0.85, 70, 10.0)}
BRAKE = T_NOMINAL * R_W / (D_P / 2)  # holds the nominal tension at the winding radius
CASES = {}
for name, (ax, gx, ay, gy, ap, gp, tw) in WAVES.items():
    p = {"A_x": ax, "g_x": gx, "A_y": ay, "g_y": gy, "A_psi": ap, "g_psi": gp, "T_wave": round(tw, 4)}
    CASES[name] = {"parameters": p}
    CASES[name + "-brake2"] = {"parameters": dict(p, brake_force=round(2 * BRAKE, 1))}

# The surrogate (seed: "the discrete model of the pipeline is replaced with an artificial neural
# network"). Training: the full model's quasi-statics with the reel turned by turn_p from where
# the stretch left it (positive pays out: slack; negative hauls in) and the vessel pitched by
# psi_p; outputs the pipe's moment on the reel (the reaction of the driver that holds it) and U_E.
# The pipe the tensioner has drawn since the stretch (the laying motion less the stretch).
TRAVEL = "v_lay*(t < tau ? 0 : (t < tau + T_speed ? (t - tau)^3/T_speed^2 - (t - tau)^4/(2*T_speed^3) : t - tau - T_speed/2))"
ROLLERS = [f"wheel_{k}" for k in range(len(rollers))]
CASES["surrogate-train"] = {
    "parameters": {"turn_p": 0, "psi_p": 0},
    "motions": {"vessel_motion": {"type": "harmonic", "ramp": 0, "surge": None, "heave": None,
                                  "pitch": [{"amplitude": "=psi_p", "period": 1e9, "phase_deg": 90}]},
                "reel_turn": {"type": "expr", "value": "t < tau ? 0 : turn_p*min((t - tau)/tau, 1)",
                              "rate": "t < tau ? 0 : (t < 2*tau ? turn_p/tau : 0)", "acceleration": "0"}},
    "joints": {"reel_hinge": {"lock": False},
               "+": [{"name": "reel_turn", "type": "prescribed", "joint": "reel_hinge", "motion": "reel_turn"}]},
    "analysis": [{"type": "static", "load_steps": 5},
                 {"type": "static", "time": "=tau", "load_steps": 4, "gravity_ramp": False},
                 {"type": "static", "time": "=tau", "load_steps": 4, "gravity_ramp": False}],
    "surrogate_training": {
        "inputs": [{"name": "turn", "parameter": "turn_p", "min": -0.025, "max": 0.012},
                   {"name": "pitch", "parameter": "psi_p", "min": -0.09, "max": 0.09}],
        "outputs": [{"name": "torque", "channel": "reel_turn.reaction"}, {"name": "tension", "channel": "E.tension"}],
        "samples": 100, "hidden": [16, 16], "seed": 1}}
# F1 on the network: the reel alone on its hinge, braked, turned by the network's moment; the pipe,
# the ramp and the wheel are gone. The network's turn input is the reel's turn less the pipe the
# tensioner has drawn since the stretch over the winding radius (the turn that would leave the pipe
# as stretched as after the static stages).
SURROGATE = {
    "assemblies": None,
    "bodies": {"ramp": None},
    "joints": {"ramp_hinge": None, "tensioner": None, "tensioner_drive": None},
    "forces": dict({"ramp_strut": None}, **{r: None for r in ROLLERS}, **{"+": [
        {"name": "E", "type": "surrogate", "network": "net.json",
         "inputs": [{"joint": "reel_hinge", "quantity": "angle", "plus": f"-({TRAVEL})/{R_W}"},
                    {"body": "vessel", "quantity": "pitch"}],
         "loads": [{"output": "torque", "joint": "reel_hinge", "load": "torque", "factor": -1}]}]}),
    "analysis": [{"type": "dynamic", "t_end": 60, "release": ["reel_hinge.lock"],
                  "solver": {"type": "generalized_alpha", "dt": 0.005, "rho_inf": 0.8, "adaptive": True,
                             "rtol": 1e-3, "atol": 1e-6, "max_step": 0.01, "newton_tolerance": 1e-4}}],
    "output": {"channels": ["E.tension", "E.torque", "reel.angular_velocity", "reel_brake.torque", "reel_brake.speed",
                            "vessel.position"], "sums": None}}
# F1-surrogate ships (the case); F2-F4 on the network validate it. They need net.json:
# without it (a first run) the scene is written without them; train, then run this again:
#   offdyn surrogate train models/reel/reel.json --case surrogate-train --out models/reel/net.json
NET = os.path.join(os.path.dirname(os.path.abspath(__file__)), "net.json")
SURROGATE_CASES = {name + "-surrogate": dict(SURROGATE, parameters=CASES[name]["parameters"]) for name in WAVES}

def xz(p):
    return [round(p[0], 6), 0, round(p[1], 6)]

scene = {
  "format": "offdyn/1",
  "name": "reel",
  "description": "reel-lay of a 4 inch pipe (seed 9.3.3, Fig. 9.42, Tables 9.7 and 9.8): a braked reel on a "
                 "moving vessel, the pipe unwound from it over the ramp's guide wheel to the tensioner at E, "
                 "elastic-plastic bending, planar",
  "parameters": {
    "A_x": 0.12, "g_x": 90, "A_y": 0.4, "g_y": 75, "A_psi": 0.15, "g_psi": -45, "T_wave": 7.8,
    "brake_force": round(BRAKE, 1),
    "v_lay": 0.25, "T_speed": 10, "tau": 0.001,
    "stretch": STRETCH,
    "k_wheel": 1e8, "c_wheel": 1e5, "k_strut": 5e7, "c_strut": 5e5
  },
  "planar": [0, 1, 0],
  "motions": {
    "vessel_motion": {"type": "harmonic", "ramp": "=T_wave",
                      "surge": [{"amplitude": "=A_x", "period": "=T_wave", "phase_deg": "=g_x"}],
                      "heave": [{"amplitude": "=A_y", "period": "=T_wave", "phase_deg": "=g_y"}],
                      "pitch": [{"amplitude": "=A_psi*pi/180", "period": "=T_wave", "phase_deg": "=g_psi"}]},
    # The tensioner's slide down the ramp: the stretch (found below: U_E = T_NOMINAL after the
    # static stages) over the static stage's `tau`, then the laying speed faded in over T_speed
    # (the C1 profile of seed eq. 9.36).
    "laying": {"type": "expr",
               "value": "stretch*(t < tau ? t/tau : 1) + v_lay*(t < tau ? 0 : (t < tau + T_speed ? (t - tau)^3/T_speed^2 - (t - tau)^4/(2*T_speed^3) : t - tau - T_speed/2))",
               "rate": "(t < tau ? stretch/tau : 0) + v_lay*(t < tau ? 0 : (t < tau + T_speed ? 3*(t - tau)^2/T_speed^2 - 2*(t - tau)^3/T_speed^3 : 1))",
               "acceleration": "v_lay*(t < tau ? 0 : (t < tau + T_speed ? 6*(t - tau)/T_speed^2 - 6*(t - tau)^2/T_speed^3 : 0))"}
  },
  "bodies": [
    {"name": "vessel", "type": "kinematic", "motion": "vessel_motion"},
    {"name": "reel", "type": "rigid", "mass": M_REEL, "inertia": [1.6e8, I_REEL, 1.6e8], "position": xz(reel_c)},
    {"name": "ramp", "type": "rigid", "mass": M_RAMP,
     "inertia": [M_RAMP * L_R**2 / 24, M_RAMP * L_R**2 / 12, M_RAMP * L_R**2 / 24], "position": xz(ramp_c)}
  ],
  "assemblies": [
    {"name": "pipe", "type": "line", "elements": N, "path": [xz(p) for p in path],
     "section": {"outer_diameter": OD, "wall_thickness": WT, "youngs_modulus": 2.1e11, "density": 7850,
                 "contents_density": 0, "yield_stress": 4.48e8,
                 "plasticity": {"yield_stress": 4.48e8, "hardening_modulus": 2.1e9}},
     "damping": {"ratio": 0.02},
     "reel": {"body": "reel", "frame": "vessel", "radius": R_W, "stored": STORED}}
  ],
  "joints": [
    {"name": "reel_hinge", "type": "revolute", "body1": "vessel", "body2": "reel", "at": xz(reel_c),
     "axis": [0, 1, 0], "lock": True},
    {"name": "ramp_hinge", "type": "revolute", "body1": "vessel", "body2": "ramp", "at": xz(H), "axis": [0, 1, 0]},
    {"name": "tensioner", "type": "prismatic", "body1": "ramp", "body2": "pipe.0", "at": xz(E),
     "axis": [-up[0], 0, -up[1]]},
    {"name": "tensioner_drive", "type": "prescribed", "joint": "tensioner", "motion": "laying"}
  ],
  "forces": [
    {"name": "reel_brake", "type": "brake", "joint": "reel_hinge", "force": "=brake_force", "radius": D_P / 2,
     "velocity": 1e-3},
    {"name": "ramp_strut", "type": "spring_damper", "from": {"body": "vessel", "point": xz(strut_deck)},
     "to": {"body": "ramp", "point": xz((strut_ramp[0] - ramp_c[0], strut_ramp[1] - ramp_c[1]))},
     "stiffness": "=k_strut", "damping": "=c_strut"}
  ] + rollers,
  "analysis": [
    {"type": "static", "load_steps": 5},
    {"type": "static", "time": "=tau", "load_steps": 4, "gravity_ramp": False},
    {"type": "dynamic", "t_end": 60, "release": ["reel_hinge.lock"],
     "solver": {"type": "generalized_alpha", "dt": 0.005, "rho_inf": 0.8, "adaptive": True, "rtol": 1e-3,
                "atol": 1e-6, "max_step": 0.01, "newton_tolerance": 1e-4}}
  ],
  "output": {
    "dt": 0.05,
    "channels": ["E.tension", "reel.angular_velocity", "reel_brake.torque", "reel_brake.speed", "pipe.paid_out",
                 "pipe.guide_tension", "pipe.elements_out", "tensioner_drive.reaction", "ramp_hinge.reaction",
                 "ramp_strut.tension", "vessel.position"],
    "sums": {"E.tension": ["tensioner_drive.reaction"]},
    # Slack: U_E near zero; jerk: the reel arrested abruptly (a deceleration of 0.02 rad/s^2, 0.2 m/s^2
    # at the winding radius); overload: U_E above the pipe's yield tension sigma_y A.
    "events": [{"name": "slack", "channel": "E.tension", "below": 5e3, "clear": 20e3},
               {"name": "jerk", "channel": "reel_brake.speed", "rate_below": -0.02},
               {"name": "overload", "channel": "E.tension", "above": round(4.48e8 * EA / 2.1e11, -3)}]
  },
  "cases": CASES
}
OUT = __file__.replace("make_scene.py", "reel.json")

def static_tension(stretch):
    """U_E after the static stages of the scene with this stretch (offdyn run --t-end 0)."""
    scene["parameters"]["stretch"] = stretch
    json.dump(scene, open(OUT, "w"), indent=1)
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([OFFDYN, "run", OUT, "--out", d, "--t-end", "0"], check=True, capture_output=True)
        return json.load(open(os.path.join(d, "static.json")))["E.tension"]

# Stage 3 of Fig. 9.43, "stretching the system to the nominal tension": the stretch that gives
# U_E = T_NOMINAL, by the secant method from the elastic estimate T L / EA (the wheel, the plastic
# bends and the ramp's strut take up more of it).
s0 = T_NOMINAL * L_free / EA
u0 = static_tension(s0)
s1 = 2 * s0
for it in range(8):
    u1 = static_tension(s1)
    if abs(u1 - T_NOMINAL) < 1e-4 * T_NOMINAL:
        break
    s0, u0, s1 = s1, u1, s1 + (T_NOMINAL - u1) * (s1 - s0) / (u1 - u0)
scene["parameters"]["stretch"] = round(s1, 7)
if os.path.exists(NET):
    CASES.update(SURROGATE_CASES)
else:
    print(f"no {NET}: the scene is written without the -surrogate cases; train the network and run this again")
json.dump(scene, open(OUT, "w"), indent=1)
print(f"N = {N} free elements over {L_free:.3f} m, {len(rollers)} wheel rollers, wrap {math.degrees(wrap):.1f} deg, "
      f"T1 = {T1}, EA = {EA:.4g} N, stretch {s1:.6f} m for U_E = {u1:.1f} N")
