#!/usr/bin/env bash
# The main job on its embedded default: `foresight sweep` with no config, a small restaurant
# sweep (4 environments × 10 states, every task planned from every state by 2 worker
# processes) into runs/default/ (Parquet shards, MCAP logs, manifest.json). Extra arguments go
# to `foresight sweep` (e.g. --workers 1, --out DIR); an existing runs/default is resumed.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p foresight-cli -p foresight-labeler
BIN=target/release/foresight
args=("$@")
if [ -f runs/default/manifest.json ] && [ ${#args[@]} -eq 0 ]; then
  args=(--resume)
fi
$BIN sweep "${args[@]}"
$BIN replay runs/default --validate
echo "main job done: see runs/default/"
