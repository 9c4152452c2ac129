"""The J-lay table of models/jlay/README.md ("The 24 forces at S") from Python:
the forces at S and at H of the twelve static cases, in kN.

    PYTHONPATH=build/python python3 examples/python/jlay_table.py
"""
from pathlib import Path

import pandas as pd
import offdyn

CASES = [f"R{d}-{c}-L{l}" for d in (4, 12) for c in ("SP", "SN") for l in (700, 725, 750)]


JLAY = Path(__file__).parents[2] / "models" / "jlay" / "jlay.json"


def table(cases=CASES, path=JLAY):
    scene = offdyn.load(path)
    rows = []
    for case in cases:
        s = scene.run(case=case, t_end=0).static  # statics only (--t-end 0)
        rows.append({"case": case,
                     "P_X(S)": s["pipe.end_last.reaction.x"] / 1e3, "P_Y(S)": s["pipe.end_last.reaction.z"] / 1e3,
                     "P_X(H)": s["pipe.end_first.reaction.x"] / 1e3, "P_Y(H)": s["pipe.end_first.reaction.z"] / 1e3,
                     "touchdown s [m]": s["pipe.touchdown_arc_length"]})
    return pd.DataFrame(rows).set_index("case")


if __name__ == "__main__":
    print(table().round(2).to_string())
