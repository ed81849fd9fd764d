#!/usr/bin/env bash
# The main job on its embedded default, until the sweep pipeline lands: generates the default
# restaurant (seed 0) and a 14-room home (seed 0), imports ProcTHOR house_0 when ../shared is
# present, and writes each environment, its map (PNG) and its task list into runs/default/.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/default}
cargo build --release -q -p foresight-cli
BIN=target/release/foresight
mkdir -p "$OUT"
$BIN env generate --domain restaurant --seed 0 --out "$OUT/restaurant.json"
$BIN env generate --domain home --seed 0 --rooms 14 --out "$OUT/home.json"
envs=(restaurant home)
HOUSE=${FORESIGHT_SHARED:-../shared}/data/procthor/houses/house_0.json
if [ -f "$HOUSE" ]; then
  $BIN env import-procthor "$HOUSE" --out "$OUT/procthor-house_0.json"
  envs+=(procthor-house_0)
fi
for e in "${envs[@]}"; do
  $BIN env render "$OUT/$e.json" --out "$OUT/$e.png"
  $BIN tasks "$OUT/$e.json" > "$OUT/$e.tasks.txt"
  $BIN env show "$OUT/$e.json"
done
echo "main job done: see $OUT/"
