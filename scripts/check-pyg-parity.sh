#!/usr/bin/env bash
# Cross-check of our network semantics against PyTorch Geometric: a trained model's
# model.safetensors loaded into PyG's TransformerConv network gives the native estimator's
# outputs on a run's graphs (within 1e-4 relative).
#   scripts/check-pyg-parity.sh MODEL_DIR RUN_DIR [COUNT]
set -euo pipefail
cd "$(dirname "$0")/.."
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
py=$(bash scripts/setup-pyg.sh)
cargo build --profile quick-release --quiet -p foresight-trainer --example export_features
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
target/quick-release/examples/export_features "$1" "$2" "${3:-200}" "$tmp/graphs.safetensors"
"$py" scripts/check_pyg_parity.py "$1" "$tmp/graphs.safetensors"
