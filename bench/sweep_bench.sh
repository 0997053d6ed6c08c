#!/usr/bin/env bash
# Sweep throughput: runs/s of the paper-scene sweep (scenes/sweeps/paper_1000.toml) on
# each plant at --jobs 1 and --jobs 2, and the parallel efficiency rate(2) / (2 rate(1)), by
# whole-process timing.
#
# This VM's speed drifts by ±15 % from minute to minute, more than the parallel loss, so one long
# phase per job count measures the drift. The sweep is therefore cut into 16 shards, and shards
# 1..R run at --jobs 1 and then at --jobs 2, alternating: each pair sees the same machine. Prints
# every pair, the median of the pairs' efficiencies, and the pooled efficiency (all runs).
# Usage: bench/sweep_bench.sh [R = 8 pairs, i.e. half the sweep at each job count]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${BRAKELAB_BUILD_DIR:-$root/build}/brakelab"
pairs="${1:-8}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

timed_shard() {  # plant jobs shard → prints "runs seconds"
  local out="$tmp/$1-$2-$3" start end
  start=$(date +%s.%N)
  "$bin" sweep "$root/scenes/sweeps/paper_1000.toml" --set sim.plant="$1" --jobs "$2" \
    --shard "$3/16" --out "$out" >/dev/null
  end=$(date +%s.%N)
  echo "$(($(wc -l < "$out/results.csv") - 1)) $(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')"
}

for plant in analytic bullet; do
  printf '%-9s %-5s %-5s %-12s %-12s %s\n' plant shard runs 'runs/s j=1' 'runs/s j=2' efficiency
  effs=()
  n1=0 s1=0 s2=0
  for k in $(seq 1 "$pairs"); do
    read -r runs t1 <<<"$(timed_shard "$plant" 1 "$k")"
    read -r _ t2 <<<"$(timed_shard "$plant" 2 "$k")"
    eff=$(awk -v a="$t1" -v b="$t2" 'BEGIN { print 100 * a / (2 * b) }')
    effs+=("$eff")
    n1=$((n1 + runs))
    s1=$(awk -v a="$s1" -v b="$t1" 'BEGIN { print a + b }')
    s2=$(awk -v a="$s2" -v b="$t2" 'BEGIN { print a + b }')
    printf '%-9s %-5s %-5s %-12.3f %-12.3f %.1f %%\n' "$plant" "$k/16" "$runs" \
      "$(awk -v n="$runs" -v t="$t1" 'BEGIN { print n / t }')" \
      "$(awk -v n="$runs" -v t="$t2" 'BEGIN { print n / t }')" "$eff"
  done
  median=$(printf '%s\n' "${effs[@]}" | sort -g | awk '{ a[NR] = $1 } END {
    print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }')
  printf '%-9s %d runs per job count: %.3f runs/s at 1 job, %.3f at 2; efficiency pooled %.1f %%, median of pairs %.1f %%\n\n' \
    "$plant" "$n1" "$(awk -v n="$n1" -v t="$s1" 'BEGIN { print n / t }')" \
    "$(awk -v n="$n1" -v t="$s2" 'BEGIN { print n / t }')" \
    "$(awk -v a="$s1" -v b="$s2" 'BEGIN { print 100 * a / (2 * b) }')" "$median"
done
