#!/bin/sh
# Whole-process timing of `brakelab run` (bench/README.md, "Whole process"): 10 paired rounds,
# each running every command once in turn, medians with their range, wall and CPU (user + sys).
# Usage: bench/whole_process.sh [BASELINE_BINARY]   (from the source root; build/brakelab is timed,
# and BASELINE_BINARY beside it when given). BRAKELAB_LOAD=1 keeps one core busy meanwhile.
set -eu
new=build/brakelab
base=${1:-}
out=$(mktemp -d)
trap 'rm -rf "$out"; [ -n "${load:-}" ] && kill "$load"' EXIT
if [ "${BRAKELAB_LOAD:-0}" = 1 ]; then sh -c 'while :; do :; done' & load=$!; fi
rows() {  # simulated seconds, then the run's arguments
  sim=$1; shift
  set -- "$new run $* --out $out/n" "$new run $* --out $out/npy --set sim.trace_format=npy"
  [ -n "$base" ] && set -- "$base run ${1#"$new run "}" "$@"
  python3 bench/paired_runs.py 10 "$sim" "$@"
}
rows 2.510 scenes/car_dry_100kmh.toml
rows 2.513 scenes/car_dry_100kmh.toml --plant analytic
rows 2.239 scenes/paper_dry_asphalt_constant.toml
