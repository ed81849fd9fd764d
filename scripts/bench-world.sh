#!/usr/bin/env bash
# Times `foresight env generate` end to end (process start, generation with grid, access
# poses, all-pairs move costs and tasks, JSON write) in a release build, RUNS times per case
# (default 7, seeds 1000, 1001, ...), and prints median / min / max wall time in ms with
# the size (rooms, locations = containers + start) of the last run's environment.
# Usage: scripts/bench-world.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-7}
cargo build --release -q -p foresight-cli
BIN=target/release/foresight
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

cases=(
  "home-14-rooms|--domain home --rooms 14"
  "home-random-rooms|--domain home"
  "restaurant-default|--domain restaurant"
  "restaurant-large|--domain restaurant --large"
  "restaurant-xl-16-tables|--domain restaurant --tables 16 --copies 4 --extra-categories 16"
)
printf "%-26s %6s %6s %8s %8s %8s %8s\n" case rooms locs "median" "min" "max" "runs"
for c in "${cases[@]}"; do
  name=${c%%|*}; args=${c#*|}
  times=()
  for ((i = 0; i < RUNS; i++)); do
    seed=$((1000 + i))
    t0=$(date +%s%N)
    # shellcheck disable=SC2086
    $BIN env generate $args --seed $seed --out "$OUT/$name.json" 2>/dev/null
    t1=$(date +%s%N)
    times+=($(( (t1 - t0) / 1000000 )))
  done
  sorted=($(printf "%s\n" "${times[@]}" | sort -n))
  median=${sorted[$((RUNS / 2))]}
  info=$($BIN env show "$OUT/$name.json" --json)
  rooms=$(echo "$info" | python3 -c 'import json,sys; print(json.load(sys.stdin)["rooms"])')
  locs=$(echo "$info" | python3 -c 'import json,sys; print(json.load(sys.stdin)["locations"])')
  printf "%-26s %6s %6s %6sms %6sms %6sms %8s\n" "$name" "$rooms" "$locs" "$median" "${sorted[0]}" "${sorted[$((RUNS - 1))]}" "$RUNS"
done
