#!/usr/bin/env bash
# GNN throughput, ours vs PyTorch Geometric, same graphs, same architecture, same threads.
#   scripts/bench-gnn.sh [REPS]     (default 3; medians of REPS runs, the two alternating)
# Ours: tch training (Adagrad, batch 8; the first layer projects each vocabulary word once),
# tch and native (no libtorch; the batch split over THREADS threads) inference. PyG: TransformerConv + BatchNorm + LeakyReLU,
# mean+add pool, Adagrad, batch 8 via its DataLoader. Graphs: real scene graphs of generated
# 12-14-room homes and default restaurants, features exported once and read by both.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
threads=${THREADS:-2}
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
py=$(bash scripts/setup-pyg.sh)
# quick-release = release without LTO (the hot code is libtorch's and the native kernels).
cargo build --profile quick-release --quiet -p foresight-trainer --example bench_gnn
ours=target/quick-release/examples/bench_gnn
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-11s %-14s %6s %9s %9s %7s %9s %9s %9s %7s %8s %8s %7s\n' domain hidden nodes \
  "PyG tr/s" "our tr/s" ratio "PyG in/s" "tch in/s" "nat in/s" ratio "PyG 1 ms" "nat 1 ms" ratio
for cfg in "home 200 64,64,64,64" "home 200 256,128,32,8" "restaurant 400 256,128,32,8"; do
  set -- $cfg
  domain=$1 count=$2 hidden=$3
  for r in $(seq "$reps"); do
    "$ours" "$domain" "$count" "$hidden" "$threads" 60 "$tmp/g.safetensors" >> "$tmp/ours.$domain.$hidden"
    "$py" scripts/bench_gnn_pyg.py "$tmp/g.safetensors" "$hidden" "$threads" 60 >> "$tmp/pyg.$domain.$hidden"
  done
  python3 - "$tmp/ours.$domain.$hidden" "$tmp/pyg.$domain.$hidden" "$domain" "$hidden" <<'PY'
import json, statistics, sys
ours = [json.loads(l) for l in open(sys.argv[1])]
pyg = [json.loads(l) for l in open(sys.argv[2])]
m = lambda rows, k: statistics.median(r[k] for r in rows)
ot, pt = m(ours, "train_graphs_per_s"), m(pyg, "train_graphs_per_s")
oi, ti, pi = m(ours, "native_infer_graphs_per_s"), m(ours, "tch_infer_graphs_per_s"), m(pyg, "infer_graphs_per_s")
os_, ps = m(ours, "native_single_ms"), m(pyg, "single_ms")
print(f"{sys.argv[3]:<11} {sys.argv[4]:<14} {ours[0]['mean_nodes']:6.0f} {pt:9.0f} {ot:9.0f} {ot/pt:6.2f}x "
      f"{pi:9.0f} {ti:9.0f} {oi:9.0f} {oi/pi:6.2f}x {ps:8.2f} {os_:8.3f} {ps/os_:6.1f}x")
PY
done
echo "(threads: $threads; inputs: 384-d all-MiniLM-L6-v2 name embedding + 5 kinds + 2 position + attributes)"
