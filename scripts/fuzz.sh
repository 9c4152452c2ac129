#!/usr/bin/env bash
# Fuzzes the scene loader and validator, the expression parser and the RAO
# and table readers with libFuzzer (clang), under ASan and UBSan
# (docs/robustness.md, "Fuzzing").
# Usage: scripts/fuzz.sh [--minutes N | --seconds N | --runs N] [TARGET ...]
#   --minutes N  each target for N whole minutes (default 1), random seed
#   --seconds N  each target for N seconds
#   --runs N     each target for N inputs from seed 1: the same inputs every time (CI)
# Targets: scene expression tables (default all). Crashes land in
# fuzz/artifacts/TARGET/; a found input becomes a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60 runs=0 targets=()
whole() { [[ "$2" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: $1 takes a whole number (found '$2')" >&2; exit 2; }; }
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) whole "$1" "${2-}"; seconds=$(($2 * 60)); shift 2 ;;
    --seconds) whole "$1" "${2-}"; seconds=$2; shift 2 ;;
    --runs) whole "$1" "${2-}"; runs="$2"; shift 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(scene expression tables)

build=build-fuzz
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DOFFDYN_FUZZ=ON -DOFFDYN_BUILD_TESTS=OFF \
  -DOFFDYN_BUILD_BENCH=OFF -DOFFDYN_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" -j2 --target $(printf 'fuzz_%s ' "${targets[@]}") >/dev/null

# Seed corpora: every scene in the repository, expressions taken from them,
# and the RAO tables (the first byte picks the reader: 0 .json, 1 .csv, 2 table CSV).
corpus=$build/corpus
mkdir -p "$corpus"/{scene,expression,tables}
find models examples tests bench -name '*.json' -size -64k | while read -r f; do
  cp "$f" "$corpus/scene/$(echo "$f" | tr '/' '_')"
done
grep -rhoE '"=[^"]{1,200}"' models examples | sort -u | head -400 | nl -ba | while read -r n e; do
  printf '%s' "${e:2:${#e}-3}" > "$corpus/expression/e$n"
done
for f in models/examples/vessel_rao.json; do { printf '\x00'; cat "$f"; } > "$corpus/tables/rao_json"; done
printf '\x01omega,heading,heave_amp,heave_phase\n0.5,0,1.0,0\n1.0,0,0.5,10\n' > "$corpus/tables/rao_csv"
printf '\x02time,value\n0,0\n1,2\n2,3\n' > "$corpus/tables/table_csv"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for t in "${targets[@]}"; do
  # --runs: from the seed corpus alone, so that the same inputs run every time
  [ "$runs" -gt 0 ] && rm -rf "$build/work/$t"
  mkdir -p "fuzz/artifacts/$t" "$build/work/$t"
  if [ "$runs" -gt 0 ]; then limit=(-seed=1 -runs="$runs"); else limit=(-max_total_time="$seconds"); fi
  echo "fuzz: $t (${limit[*]})"
  if ! "$build/fuzz/fuzz_$t" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
       -artifact_prefix="fuzz/artifacts/$t/" -print_final_stats=1 "$build/work/$t" "$corpus/$t" \
       2> "$build/fuzz_$t.log"; then
    echo "fuzz: $t FOUND A PROBLEM (fuzz/artifacts/$t/, log $build/fuzz_$t.log)"; status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/fuzz_$t.log" | sed "s/^/fuzz: $t /"
done
exit $status
