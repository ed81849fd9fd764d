#!/usr/bin/env bash
# A [planner] switch in labelling: the same sweeps with `[planner] KEY = true` and `false`,
# REPS interleaved runs each on one worker (default 3), medians. KEY: `prune_objects`
# (irrelevant-object pruning), `lazy` (lazy evaluation in weighted A* + FF), `closed_form`
# (home placements planned in closed form, not searched; use SIZES=home) or `heuristic`
# (`"ff-balanced"` against `"ff"`, weighted A* either way). Sizes (SIZES,
# default "default large home"): 4 default restaurants (3 tables, 12 items), 1 large one (8
# tables, 3 copies, 16 extra categories: 19 locations, 54 items; ~6 s a state) and ProcTHOR
# houses 0 and 1 of ../shared/data (4 sequence states each, ~1 s a state). Prints wall time,
# records/s, the mean label (satisficing plans may differ), failed states (a task over the
# 10 s limit) and the speed-up of `true` (or ff-balanced) over `false` (or ff).
# Usage: scripts/bench-labelling.sh KEY [REPS]   (STATES=N restaurant states per env, default 6)
set -euo pipefail
cd "$(dirname "$0")/.."
KEY=${1:?usage: scripts/bench-labelling.sh prune_objects|lazy|closed_form|heuristic [REPS]}
REPS=${2:-3}
STATES=${STATES:-6}
SIZES=${SIZES:-default large home}
case "$KEY" in
  prune_objects|lazy|closed_form) on=true; off=false ;;
  heuristic) on='"ff-balanced"'; off='"ff"' ;;
  *) echo "unknown key $KEY: prune_objects, lazy, closed_form or heuristic" >&2; exit 2 ;;
esac
cargo build --release -q -p foresight-cli -p foresight-labeler
BIN=$PWD/target/release/foresight
HOUSES=$(realpath "${FORESIGHT_SHARED:-../shared/data}/procthor/houses")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for size in $SIZES; do
  for value in true false; do
    {
      echo "sweep_id = \"bench-$KEY-$size\""
      case $size in
        home)
          printf 'domain = "home"\nseed = 2024\nstates_per_env = 4\nstates_per_job = 4\n'
          printf '[procthor]\nfiles = ["%s/house_0.json", "%s/house_1.json"]\ntask_seeds = 1\n' \
            "$HOUSES" "$HOUSES"
          ;;
        default|large)
          printf 'domain = "restaurant"\nseed = 1\nstates_per_env = %s\nstates_per_job = 3\n' "$STATES"
          if [ "$size" = large ]; then
            printf 'envs = 1\n[restaurant]\nserving_tables = 8\ncopies = 3\nextra_categories = 16\n'
          else
            echo 'envs = 4'
          fi
          ;;
        *) echo "unknown size $size" >&2; exit 2 ;;
      esac
      printf '[planner]\n%s = %s\n' "$KEY" "$([ $value = true ] && echo "$on" || echo "$off")"
      [ "$size" = home ] && printf '[states]\nsequence_tasks = 40\n'
    } > "$tmp/$size-$value.toml"
  done
done
for rep in $(seq 1 "$REPS"); do
  for size in $SIZES; do
    for value in true false; do
      out="$tmp/run-$size-$value-$rep"
      # A state whose task times out fails (listed, counted below); the sweep goes on.
      "$BIN" sweep --config "$tmp/$size-$value.toml" --out "$out" --workers 1 --json \
        > "$tmp/$size-$value-$rep.json" 2> /dev/null || true
      "$BIN" replay "$out" --json > "$tmp/$size-$value-$rep.replay.json"
      rm -rf "$out"
    done
  done
done
python3 - "$tmp" "$REPS" "$KEY" $SIZES <<'PY'
import json, statistics, sys
tmp, reps, key, sizes = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
names = {"true": "true", "false": "false"} if key != "heuristic" else {"true": "ff-balanced", "false": "ff"}
print(f"{'size':<8} {key:>13} {'records':>7} {'failed':>6} {'wall s':>8} {'records/s':>9} {'mean label':>10} {'speed-up':>8}")
for size in sizes:
    walls = {}
    for value in ("true", "false"):
        runs = [json.load(open(f"{tmp}/{size}-{value}-{r}.json")) for r in range(1, reps + 1)]
        replay = json.load(open(f"{tmp}/{size}-{value}-1.replay.json"))
        walls[value] = statistics.median(r["stats"]["wall_s"] for r in runs)
        rate = statistics.median(r["stats"]["records_per_s"] for r in runs)
        up = f"{walls['false'] / walls['true']:.2f}x" if value == "false" else ""
        print(f"{size:<8} {names[value]:>13} {runs[0]['records']:>7} {runs[0]['failures']:>6} {walls[value]:>8.2f} {rate:>9.2f} {replay['label_mean']:>10.1f} {up:>8}")
PY
