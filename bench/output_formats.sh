#!/usr/bin/env bash
# Cost of the result formats on the J-lay model, case W1 (models/jlay):
# the same run written as CSV (the baseline), as HDF5, as both, and as CSV
# with the ParaView series; with the case's 16 output columns at its 0.1 s
# output interval, and with every channel (3368 columns) every 0.02 s.
# CPU time (user + system) of the whole `offdyn run`, best of 3, which a
# busy machine disturbs less than wall time; its ratio to the CSV run of the
# same kind (the baseline, measured in the same session); and the size of
# what was written. Usage: bench/output_formats.sh [BUILD] [T_END]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
t_end=${2:-20}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/offdyn" validate models/jlay/jlay.json --expand W1 > "$out/w1.json"
python3 - "$build/offdyn" "$out" "$t_end" <<'PY'
import json, os, subprocess, sys
exe, out, t_end = sys.argv[1], sys.argv[2], sys.argv[3]
s = json.load(open(f"{out}/w1.json"))
s["output"].pop("channels", None)
s["output"]["dt"] = 0.02
json.dump(s, open(f"{out}/w1_all.json", "w"))

def run(scene, args):
    best = None
    for _ in range(3):
        subprocess.run(["rm", "-rf", f"{out}/run"], check=True)
        p = subprocess.Popen([exe, "run", f"{out}/{scene}.json", "--t-end", t_end, "--quiet", "--out", f"{out}/run"] + args)
        _, status, ru = os.wait4(p.pid, 0)
        assert status == 0, status
        cpu = ru.ru_utime + ru.ru_stime
        best = cpu if best is None else min(best, cpu)
    size = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(f"{out}/run") for f in fs)
    summ = json.load(open(f"{out}/run/summary.json"))
    return best, size / 1e6, len(summ["channels"]), summ["rows"], summ.get("vtk_frames", 0)

print("| columns | rows | format | CPU s | ratio to CSV | files MB |\n|---|---|---|---|---|---|")
for scene in ("w1", "w1_all"):
    base = None
    for name, args in (("csv", []), ("hdf5", ["--format", "hdf5"]), ("csv,hdf5", ["--format", "csv,hdf5"]),
                       ("csv + vtk", ["--vtk"]), ("csv (again)", [])):
        cpu, mb, cols, rows, frames = run(scene, args)
        base = base or cpu
        extra = f" ({frames} frames)" if frames else ""
        print(f"| {cols} | {rows} | {name}{extra} | {cpu:.2f} | {cpu / base:.3f} | {mb:.2f} |", flush=True)
PY
