#!/usr/bin/env bash
# Wall time of one sweep (examples/studies/lift_limits.json, 16 cases of 60 s
# each: hs x seed) on the local pool with 1 and 2 processes and, where MPI is
# installed, on mpirun with 3 ranks (2 workers); and the fixed cost per case
# (process, scene compiled, folder, table) from 40 cases of a near-empty run.
# Usage: bench/sweep_scaling.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=$(mktemp -d)
scene=examples/studies/lift_limits.json
grid=(--grid hs=1:4:1 --grid seed=1:4:1 --channels hoist.tension -q)
secs() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N); python3 -c "print(f'{$t1 - $t0:.2f}')"; }
case_sum() { python3 -c "import csv,sys; print(f'{sum(float(r[\"wall_s\"]) for r in csv.DictReader(open(sys.argv[1]))):.2f}')" "$1"; }
printf '| runner | wall s | sum of case wall times s | speed-up against -j 1 |\n|---|---|---|---|\n'
t1=$(secs "$build/offdyn" sweep $scene "${grid[@]}" -j 1 --out "$out/j1")
printf '| local pool, -j 1 | %s | %s | 1.00 |\n' "$t1" "$(case_sum "$out/j1/sweep.csv")"
t2=$(secs "$build/offdyn" sweep $scene "${grid[@]}" -j 2 --out "$out/j2")
printf '| local pool, -j 2 | %s | %s | %s |\n' "$t2" "$(case_sum "$out/j2/sweep.csv")" "$(python3 -c "print(f'{$t1/$t2:.2f}')")"
if command -v mpirun >/dev/null && [ -n "$(ldd "$build/offdyn" | grep -i mpi || true)" ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  t3=$(secs mpirun --oversubscribe -n 3 "$build/offdyn" sweep $scene "${grid[@]}" --out "$out/mpi3")
  printf '| mpirun -n 3 (2 workers) | %s | %s | %s |\n' "$t3" "$(case_sum "$out/mpi3/sweep.csv")" "$(python3 -c "print(f'{$t1/$t3:.2f}')")"
fi
# Rank 0's serial share per case: the check (every case compiled) and the
# table, from a rerun in which every case is finished.
t5=$(secs "$build/offdyn" sweep $scene "${grid[@]}" -j 1 --out "$out/j1")
echo
echo "check and table per case (rerun of 16 finished cases): $(python3 -c "print(f'{$t5/16*1000:.0f}')") ms"
# The fixed cost per case: 40 cases of 1 ms of simulated time.
t4=$(secs "$build/offdyn" sweep $scene --grid seed=1:40:1 --grid T=0.001 -q -j 1 --out "$out/fixed")
echo "fixed cost per case (40 cases of 1 ms, -j 1): $(python3 -c "print(f'{$t4/40*1000:.0f}')") ms"
rm -rf "$out"
