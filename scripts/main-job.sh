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
# Where the sweep writes: runs/default unless --out DIR (or --out=DIR) is given.
out=runs/default
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[i]}" in
    --out) out=${args[i + 1]:-$out} ;;
    --out=*) out=${args[i]#--out=} ;;
  esac
done
if [ -f runs/default/manifest.json ] && [ ${#args[@]} -eq 0 ]; then
  args=(--resume)
fi
$BIN sweep "${args[@]}"
$BIN replay "$out" --validate
echo "main job done: see $out/"
