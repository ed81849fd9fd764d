#!/usr/bin/env bash
# Two training seeds on a 2-core machine, the way scripts/reproduce-paper.sh can run them: one
# after the other on 2 libtorch threads each, against side by side on 1 thread each.
#   scripts/bench-train-seeds.sh DATA_DIR [DATA_DIR...]    (shard folders of `foresight sweep`)
# Env: EPOCHS (default 4), REPS (default 3; the two ways alternate). Prints each repetition's
# wall times and their ratio, then the medians.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: $0 DATA_DIR [DATA_DIR...]" >&2; exit 2; }
for d in "$@"; do [ -f "$d/manifest.json" ] || { echo "$d: no manifest.json (not a sweep's output)" >&2; exit 2; }; done
epochs=${EPOCHS:-4}
reps=${REPS:-3}
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cargo build --release --quiet -p foresight-trainer
data=(); for d in "$@"; do data+=(--data "$d"); done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
train() { # out seed threads
  target/release/foresight-train "${data[@]}" --out "$tmp/$1" --epochs "$epochs" --step-size 5000 \
    --seed "$2" --threads "$3" > "$tmp/$1.log" 2>&1
}
now() { date +%s.%N; }
printf '%-4s %22s %22s %7s\n' rep "sequential, 2 threads" "side by side, 1 thread" ratio
for r in $(seq "$reps"); do
  s=$(now); train seq-$r-0 0 2; train seq-$r-1 1 2; e=$(now)
  a=$(python3 -c "print(f'{$e - $s:.1f}')")
  s=$(now); train par-$r-0 0 1 & p0=$!; train par-$r-1 1 1 & p1=$!; wait $p0; wait $p1; e=$(now)
  b=$(python3 -c "print(f'{$e - $s:.1f}')")
  printf '%-4s %21ss %21ss %6.2fx\n' "$r" "$a" "$b" "$(python3 -c "print($a / $b)")"
  echo "$a $b" >> "$tmp/times"
done
python3 - "$tmp/times" <<'PY'
import statistics, sys
rows = [tuple(map(float, l.split())) for l in open(sys.argv[1])]
a = statistics.median(r[0] for r in rows)
b = statistics.median(r[1] for r in rows)
r = statistics.median(x / y for x, y in rows)
print(f"median {a:20.1f}s {b:21.1f}s {r:6.2f}x (median of the ratios)")
PY
