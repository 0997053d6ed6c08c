#!/usr/bin/env bash
# Sweep throughput (issue #5): the 1000-run sweep of the paper scene (scenes/sweeps/paper_1000.toml)
# on each plant at --jobs 1 and --jobs 2, by whole-process timing. Prints runs/s and the parallel
# efficiency (runs/s at 2 jobs) / (2 × runs/s at 1 job). Usage: bench/sweep_bench.sh [runs]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${BRAKELAB_BUILD_DIR:-$root/build}/brakelab"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '%-9s %-5s %-6s %-9s %-8s\n' plant jobs runs wall_s runs_per_s
for plant in analytic bullet; do
  declare -A rate
  for jobs in 1 2; do
    out="$tmp/$plant-$jobs"
    start=$(date +%s.%N)
    "$bin" sweep "$root/scenes/sweeps/paper_1000.toml" --set sim.plant="$plant" --jobs "$jobs" \
      --out "$out" >/dev/null
    end=$(date +%s.%N)
    runs=$(($(wc -l < "$out/results.csv") - 1))
    wall=$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')
    rate[$jobs]=$(awk -v r="$runs" -v w="$wall" 'BEGIN { print r / w }')
    printf '%-9s %-5s %-6s %-9.2f %-8.2f\n' "$plant" "$jobs" "$runs" "$wall" "${rate[$jobs]}"
  done
  printf '%-9s efficiency at 2 jobs: %.1f %%\n' "$plant" "$(awk -v a="${rate[1]}" -v b="${rate[2]}" 'BEGIN { print 100 * b / (2 * a) }')"
done
