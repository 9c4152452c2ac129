#!/usr/bin/env bash
# Cost of the result formats on the J-lay model, case W1 (models/jlay):
# the same run written as CSV (the baseline), as HDF5, as both, and as CSV
# with the ParaView series; once with the case's 6 output channels and once
# with every channel (about 2200 columns). Wall time of the whole run
# (summary.json wall_seconds, best of 3), its ratio to the CSV run of the
# same kind, and the size of what was written.
# Usage: bench/output_formats.sh [BUILD] [T_END]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
t_end=${2:-20}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/offdyn" validate models/jlay/jlay.json --expand W1 > "$out/w1.json"
python3 - "$out/w1.json" "$out/w1_all.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["output"].pop("channels", None)
json.dump(s, open(sys.argv[2], "w"))
PY
printf '| channels | format | wall s | ratio to CSV | files MB |\n|---|---|---|---|---|\n'
for scene in w1 w1_all; do
  base=""
  for fmt in csv hdf5 csv,hdf5 csv+vtk; do
    args=(--format "${fmt%+vtk}"); [ "$fmt" = csv+vtk ] && args+=(--vtk)
    best=""
    for rep in 1 2 3; do
      rm -rf "$out/run"
      "$build/offdyn" run "$out/$scene.json" --t-end "$t_end" --quiet "${args[@]}" --out "$out/run" >/dev/null
      w=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$out/run/summary.json")
      best=$(python3 -c "import sys; a=sys.argv[1]; print(min(float(a), float(sys.argv[2])) if a else sys.argv[2])" "$best" "$w")
    done
    [ -z "$base" ] && base=$best
    mb=$(python3 -c "import os,sys; print(f'{sum(os.path.getsize(os.path.join(d,f)) for d,_,fs in os.walk(sys.argv[1]) for f in fs)/1e6:.2f}')" "$out/run")
    cols=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['channels']))" "$out/run/summary.json")
    python3 -c "import sys; b,w=float(sys.argv[1]),float(sys.argv[2]); print(f'| {sys.argv[3]} | {sys.argv[4]} | {w:.2f} | {w/b:.3f} | {sys.argv[5]} |')" \
      "$base" "$best" "$cols" "$fmt" "$mb"
  done
done
