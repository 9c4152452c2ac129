#!/usr/bin/env bash
# Regenerates the plots that the shipped models' READMEs show, each made by
# `offdyn plot` from a run of the shipped scene (docs/results.md, "The
# models' plots"). Commit the PNG files it changes.
# Usage: scripts/model-plots.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build}/offdyn"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# plot NAME "RUN ARGS" "PLOT ARGS" FIGURE DEST: runs, plots, copies FIGURE to DEST.
plot() {
  "$bin" run $2 --quiet --out "$tmp/$1"
  "$bin" plot "$tmp/$1" $3 --out "$tmp/$1/plots"
  cp "$tmp/$1/plots/$4" "$5"
  echo "model-plots: $5"
}

plot snap "models/examples/snap_load.json" "--channels hoist.tension" ts_hoist.tension.png \
  models/examples/snap_load_tension.png
plot splash "models/examples/splash_zone.json" "--channels hoist.tension" ts_hoist.tension.png \
  models/examples/splash_zone_tension.png
plot jlay "models/jlay/jlay.json --case W1" "--ranges" range_pipe_bending_moment.png \
  models/jlay/W1_bending_moment.png
plot crane "models/crane/crane.json --case LC-2" "--channels hoist.tension,absorber.extension" ts_hoist.tension.png \
  models/crane/LC-2_hoist_tension.png
plot gantry "models/gantry/gantry.json --case Z3-M1F-C1" "--channels leg1.force" ts_leg1.force.png \
  models/gantry/Z3-M1F-C1_leg1_force.png
