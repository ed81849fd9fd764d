#!/usr/bin/env bash
# Nightly retraining, meant for cron:
#   0 2 * * *  cd /srv/foresight && scripts/nightly-retrain.sh >> logs/nightly.log 2>&1
# 1. sweeps fresh data (the config with tonight's seed) into runs/nightly-YYYYMMDD;
# 2. trains from models/current (warm start) on the last $NIGHTS nightly runs;
# 3. keeps the better model: the new one replaces models/current only if its held-out MAE
#    beats the current model's on the same held-out records (foresight-train's
#    parent_val_mae); either way both stay in models/.
# Env: CONFIG (sweep TOML, default the 5,000-state restaurant sweep), NIGHTS (default 3),
# EPOCHS (default 10), MODELS (default models), RUNS (default runs).
set -euo pipefail
cd "$(dirname "$0")/.."
config=${CONFIG:-scripts/sweeps/restaurant-5k.toml}
nights=${NIGHTS:-3}
epochs=${EPOCHS:-10}
models=${MODELS:-models}
runs=${RUNS:-runs}
night=$(date -u +%Y%m%d)
stamp=$(date -u +%Y%m%dT%H%M%SZ)   # a model per run, so a rerun never replaces its parent
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cargo build --release --quiet -p foresight-cli -p foresight-labeler -p foresight-trainer
bin=target/release

run="$runs/nightly-$night"
resume=()
[ -f "$run/manifest.json" ] && resume=(--resume)
# Exit 40 = finished with some failed states (listed in the manifest): still usable data.
"$bin/foresight" sweep --config "$config" --out "$run" --seed "$night" \
  --sweep-id "nightly-$night" "${resume[@]}" || [ $? -eq 40 ]

mapfile -t data < <(ls -d "$runs"/nightly-* | sort | tail -n "$nights")
mkdir -p "$models"
new="$models/$stamp"
init=()
[ -e "$models/current/model.json" ] && init=(--init "$(readlink -f "$models/current")")
rm -rf "$new.partial"
"$bin/foresight-train" --data "${data[@]}" --out "$new.partial" --epochs "$epochs" \
  --seed "$night" "${init[@]}" --json > "$new.partial.json"
mv "$new.partial.json" "$new.report.json"
rm -rf "$new" && mv "$new.partial" "$new"

verdict=$(python3 - "$new.report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
new, old = r.get("val_mae"), r.get("parent_val_mae")
if old is None:
    print("promote (no current model)")
elif new is not None and new < old:
    print(f"promote (held-out MAE {new:.2f} < current {old:.2f})")
else:
    print(f"keep (held-out MAE {new} >= current {old:.2f})")
PY
)
echo "$(date -u +%FT%TZ) $new: $verdict"
if [[ $verdict == promote* ]]; then
  ln -sfn "$stamp" "$models/current"
fi
