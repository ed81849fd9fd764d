#!/usr/bin/env bash
# Irrelevant-object pruning in labelling: the same sweeps with `[planner] prune_objects` on and
# off, REPS interleaved runs each on one worker (default 3), medians. Two restaurant sizes: 4
# default restaurants (3 tables, 12 items) and 1 large one (8 tables, 3 copies, 16 extra
# categories: 19 locations, 54 items; ~6 s a state). Prints wall time, records/s, the mean
# label (satisficing plans may differ with fewer operators), failed states (a task over the
# 10 s limit) and the speed-up.
# Usage: scripts/bench-pruning.sh [REPS]   (STATES=N states per environment, default 6)
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-3}
STATES=${STATES:-6}
cargo build --release -q -p foresight-cli -p foresight-labeler
BIN=$PWD/target/release/foresight
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for size in default large; do
  for prune in true false; do
    {
      echo "sweep_id = \"bench-pruning-$size\""
      echo 'domain = "restaurant"'
      echo 'seed = 1'
      if [ "$size" = large ]; then echo 'envs = 1'; else echo 'envs = 4'; fi
      echo "states_per_env = $STATES"
      echo 'states_per_job = 3'
      if [ "$size" = large ]; then
        printf '[restaurant]\nserving_tables = 8\ncopies = 3\nextra_categories = 16\n'
      fi
      printf '[planner]\nprune_objects = %s\n' "$prune"
    } > "$tmp/$size-$prune.toml"
  done
done
for rep in $(seq 1 "$REPS"); do
  for size in default large; do
    for prune in true false; do
      out="$tmp/run-$size-$prune-$rep"
      # A state whose task times out fails (listed, counted below); the sweep goes on.
      "$BIN" sweep --config "$tmp/$size-$prune.toml" --out "$out" --workers 1 --json \
        > "$tmp/$size-$prune-$rep.json" 2> /dev/null || true
      "$BIN" replay "$out" --json > "$tmp/$size-$prune-$rep.replay.json"
      rm -rf "$out"
    done
  done
done
python3 - "$tmp" "$REPS" <<'PY'
import json, statistics, sys
tmp, reps = sys.argv[1], int(sys.argv[2])
print(f"{'restaurant':<10} {'pruning':>7} {'records':>7} {'failed':>6} {'wall s':>8} {'records/s':>9} {'mean label':>10} {'speed-up':>8}")
for size in ("default", "large"):
    walls = {}
    for prune in ("true", "false"):
        runs = [json.load(open(f"{tmp}/{size}-{prune}-{r}.json")) for r in range(1, reps + 1)]
        replay = json.load(open(f"{tmp}/{size}-{prune}-1.replay.json"))
        wall = statistics.median(r["stats"]["wall_s"] for r in runs)
        walls[prune] = wall
        rate = statistics.median(r["stats"]["records_per_s"] for r in runs)
        up = f"{walls['false'] / walls['true']:.2f}x" if prune == "false" else ""
        print(f"{size:<10} {'on' if prune == 'true' else 'off':>7} {runs[0]['records']:>7} {runs[0]['failures']:>6} {wall:>8.2f} {rate:>9.2f} {replay['label_mean']:>10.1f} {up:>8}")
PY
