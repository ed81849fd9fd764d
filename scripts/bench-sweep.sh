#!/usr/bin/env bash
# Sweep throughput: records/s with 1 and 2 workers on a restaurant and a home sweep, and the
# share of the wall time the coordinator spends in IPC and in writing shards, logs and
# manifests. Each configuration runs REPS times (default 3), interleaved; the table shows
# medians. Scaling efficiency = records/s with 2 workers / (2 × records/s with 1).
# Usage: scripts/bench-sweep.sh [REPS]   (STATES=N: states per restaurant, N/2 per home; 4
# restaurants, 2 six-room homes; homes have ~200 tasks each and take ~10× longer per state)
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-3}
STATES=${STATES:-12}
cargo build --release -q -p foresight-cli -p foresight-labeler
BIN=$PWD/target/release/foresight
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/restaurant.toml" <<TOML
sweep_id = "bench-restaurant"
domain = "restaurant"
seed = 1
envs = 4
states_per_env = $STATES
states_per_job = 3
shard_records = 24
TOML
cat > "$tmp/home.toml" <<TOML
sweep_id = "bench-home"
domain = "home"
seed = 1
envs = 2
states_per_env = $((STATES / 2))
states_per_job = 3
shard_records = 24
[home]
rooms = 6
TOML
for rep in $(seq 1 "$REPS"); do
  for domain in restaurant home; do
    for w in 1 2; do
      out="$tmp/run-$domain-$w-$rep"
      "$BIN" sweep --config "$tmp/$domain.toml" --out "$out" --workers "$w" --json \
        > "$tmp/$domain-$w-$rep.json"
      rm -rf "$out"
    done
  done
done
python3 - "$tmp" "$REPS" <<'PY'
import json, statistics, sys
tmp, reps = sys.argv[1], int(sys.argv[2])
print(f"{'domain':<11} {'workers':>7} {'records':>7} {'wall s':>8} {'records/s':>9} {'IPC %':>6} {'write %':>7} {'efficiency':>10}")
for domain in ("restaurant", "home"):
    rps = {}
    for w in (1, 2):
        runs = [json.load(open(f"{tmp}/{domain}-{w}-{r}.json")) for r in range(1, reps + 1)]
        wall = statistics.median(r["stats"]["wall_s"] for r in runs)
        rps[w] = statistics.median(r["stats"]["records_per_s"] for r in runs)
        ipc = statistics.median(100 * r["stats"]["ipc_s"] / r["stats"]["wall_s"] for r in runs)
        wr = statistics.median(100 * r["stats"]["writing_s"] / r["stats"]["wall_s"] for r in runs)
        eff = f"{100 * rps[2] / (2 * rps[1]):.0f}%" if w == 2 else ""
        print(f"{domain:<11} {w:>7} {runs[0]['records']:>7} {wall:>8.2f} {rps[w]:>9.2f} {ipc:>6.2f} {wr:>7.2f} {eff:>10}")
PY
