#!/usr/bin/env bash
# Builds everything (engine, elements, modules, solvers, the CLI, the example
# plugin and the tests; not bench/) with AddressSanitizer and
# UndefinedBehaviorSanitizer in build-asan/ (CMakePresets.json, preset asan)
# and runs the whole test suite there. Any sanitizer report fails its test:
# ASan stops at the first error, UBSan does not recover (-fno-sanitize-recover).
# Prints the wall time of the build and of the suite. Not in .ci/run (yet).
#   scripts/sanitize.sh            configure, build, test
#   scripts/sanitize.sh -R Pattern only the tests that match (ctest -R)
set -euo pipefail
cd "$(dirname "$0")/.."
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
t0=$(date +%s)
cmake --preset asan "${launcher[@]}" > /dev/null
cmake --build --preset asan
t1=$(date +%s)
# ctest --preset asan sets ASAN_OPTIONS and UBSAN_OPTIONS (CMakePresets.json).
status=0
ctest --preset asan "$@" || status=$?
t2=$(date +%s)
echo "sanitize.sh: build $((t1 - t0)) s, tests $((t2 - t1)) s, total $((t2 - t0)) s (exit $status)"
exit $status
