"""Crane lift study: the peak tension of one hoist fall against the hook speed
`v_hook` for the lift off the heaving supply vessel (models/crane, case LC-2).

    PYTHONPATH=build/python python3 examples/python/crane_lift_study.py   # -> ./crane_lift_study.png
    PYTHONPATH=build/python python3 examples/python/crane_lift_study.py 0.3 0.5   # other speeds
"""
import sys
from pathlib import Path
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt
import offdyn

speeds = [float(v) for v in sys.argv[1:]] or [0.2, 0.3, 0.4, 0.5, 0.6]
scene = offdyn.load(Path(__file__).parents[2] / "models/crane/crane.json").case("LC-2")
if offdyn.has_sweep_command():  # `offdyn sweep` (issue 19): the runs on a pool of processes
    table = offdyn.sweep(scene, grid={"v_hook": speeds}, jobs=2, channels=["hoist.tension"])
    peaks = table.filter(regex=r"hoist\.tension.*max").iloc[:, 0].to_numpy()
else:  # the same runs one after another in this process
    peaks = [scene.patch({"parameters": {"v_hook": v}}).run()["hoist.tension"].max() for v in speeds]
for v, p in zip(speeds, peaks):
    print(f"v_hook = {v:.2f} m/s: peak hoist tension {p / 1e3:.2f} kN (DAF {p / (18000 * 9.81 / 4):.3f})")
plt.plot(speeds, [p / 1e3 for p in peaks], "o-")
plt.xlabel("hook speed v_hook [m/s]"); plt.ylabel("peak tension of one fall [kN]"); plt.title("LC-2")
plt.savefig("crane_lift_study.png", dpi=100)
