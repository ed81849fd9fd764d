#!/usr/bin/env bash
# The paper's protocol end to end, both domains: label a dataset, train the estimator,
# evaluate every approach on 500 environments, and write the tables into docs/RESULTS.md.
#   scripts/reproduce-paper.sh            # full scale (see docs/RESULTS.md for the time it takes)
#   ENVS=20 SEQ_SCALE=0.5 STATES=1000 scripts/reproduce-paper.sh   # a quick, smaller run
# Env: ENVS (evaluation environments, default 500), STATES (labelled states per domain,
# default 10000), EPOCHS (20), WORKERS (2), SAMPLES (200), PREP_STEPS (5000),
# ORACLE_ENVS (environments for the oracle row, default 20: it plans every task per candidate).
set -euo pipefail
cd "$(dirname "$0")/.."
envs=${ENVS:-500}
states=${STATES:-10000}
epochs=${EPOCHS:-20}
workers=${WORKERS:-2}
samples=${SAMPLES:-200}
prep_steps=${PREP_STEPS:-5000}
oracle_envs=${ORACLE_ENVS:-20}
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cargo build --release --quiet -p foresight-cli -p foresight-labeler -p foresight-trainer
bin=target/release
out=runs/paper
mkdir -p "$out"
started=$(date +%s)

sweep() { # domain, config lines...
  local domain=$1; shift
  local cfg="$out/$domain-sweep.toml"
  printf '%s\n' "$@" > "$cfg"
  "$bin/foresight" sweep --config "$cfg" --out "$out/$domain-data" \
    $([ -f "$out/$domain-data/manifest.json" ] && echo --resume) || [ $? -eq 40 ]
}
sweep restaurant 'sweep_id = "paper-restaurant"' 'domain = "restaurant"' 'seed = 2024' \
  "envs = $(( (states + 19) / 20 ))" 'states_per_env = 20' 'states_per_job = 10' \
  'shard_records = 500' '[restaurant]' "layouts = \"$PWD/../shared/data/restaurant/layouts.json\"" \
  '[planner]' 'search = "wastar"' 'heuristic = "ff"' 'weight = 2.0' 'timeout_s = 10.0'
sweep home 'sweep_id = "paper-home"' 'domain = "home"' 'seed = 2024' \
  "envs = $(( (states + 19) / 20 ))" 'states_per_env = 20' 'states_per_job = 10' \
  'shard_records = 500' '[planner]' 'search = "wastar"' 'heuristic = "ff"' 'weight = 2.0' \
  'timeout_s = 10.0'

for domain in restaurant home; do
  [ -f "$out/$domain-model/model.json" ] || "$bin/foresight-train" --data "$out/$domain-data" \
    --out "$out/$domain-model" --epochs "$epochs" --step-size 2500 --threads "$workers"
done

src_restaurant=(--layouts ../shared/data/restaurant/layouts.json)
src_home=(--procthor ../shared/data/procthor/houses)
for domain in restaurant home; do
  src="src_$domain[@]"
  "$bin/foresight" eval --domain "$domain" --model "$out/$domain-model" --envs "$envs" \
    --approaches myopic,anticipatory,prep-myopic,prep-anticipatory --samples "$samples" \
    --prep-steps "$prep_steps" --workers "$workers" "${!src}" --out "$out/$domain-eval" || [ $? -eq 40 ]
  # The oracle row, with myopic and learned anticipatory on the same environments: the
  # learned planner's share of the oracle's reduction.
  "$bin/foresight" eval --domain "$domain" --model "$out/$domain-model" --envs "$oracle_envs" \
    --approaches myopic,anticipatory,oracle-anticipatory --samples "$samples" --workers "$workers" \
    "${!src}" --out "$out/$domain-oracle" || [ $? -eq 40 ]
done

elapsed=$(( $(date +%s) - started ))
{
  echo "# Results"
  echo
  echo "Command: \`ENVS=$envs STATES=$states EPOCHS=$epochs SAMPLES=$samples PREP_STEPS=$prep_steps ORACLE_ENVS=$oracle_envs scripts/reproduce-paper.sh\`"
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); wall time ${elapsed} s."
  echo
  for domain in restaurant home; do
    sed 's/^# /## /' "$out/$domain-eval/summary.md"
    echo
    sed 's/^# /### Oracle: /' "$out/$domain-oracle/summary.md"
    echo
  done
} > docs/RESULTS.md
echo "wrote docs/RESULTS.md (${elapsed} s)"
