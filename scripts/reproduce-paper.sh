#!/usr/bin/env bash
# The paper's protocol end to end, both domains: label a dataset, train the estimator,
# evaluate every approach on 500 environments, and write the tables into docs/RESULTS.md.
#   scripts/reproduce-paper.sh            # full scale (see docs/RESULTS.md for the time it takes)
#   ENVS=20 STATES=1000 scripts/reproduce-paper.sh   # a quick, smaller run
# Env: PROFILE (cargo profile, default release), OUT (default runs/paper), RESULTS (the file
# written, default docs/RESULTS.md: the run's section, between markers naming its domains, is
# replaced or added after the title; the rest of the file is kept), DOMAINS (default "restaurant home": the domains run,
# each independently of the other),
# ENVS (evaluation environments, default 500), STATES (labelled states per domain,
# default 10000), EPOCHS (20: the most), PATIENCE (N: training stops once the held-out
# error has not improved for N epochs and keeps the best epoch's model; 0: every epoch, the
# last one kept; default 3 in restaurants, 0 in homes: docs/BENCHMARKS.md, "Early
# stopping"), WORKERS (2), SAMPLES (200), PREP_STEPS (5000),
# ORACLE_ENVS (environments for the oracle row, default 10: it plans every task of the
# distribution from every candidate), ORACLE_SEQ_LEN (tasks per oracle sequence, default 10 in
# restaurants, 5 in homes), ORACLE_SAMPLES (candidates sampled per oracle task, default 30),
# the sizes of docs/RESULTS.md's oracle sections, about 15 minutes together; at the main
# evaluation's 200 samples and full sequences 20 environments take hours,
# COST_AWARE_FILTER (1: evaluate with `foresight eval --cost-aware-filter`, about half the
# evaluation time at some of anticipation's gain, docs/RESULTS.md; default 0: reference.md's
# filter), MAX_PLANNED (most filter survivors planned per task, the most promising first,
# default 20; 0: every survivor, as reference.md's Algorithm 1), AUTHORS_PROTOCOL (1: evaluate restaurants as the authors' code does: one
# preparation before each sequence, proposals that fill jars and clean dishes, sequences of
# the authors' task mix, V-hat weighted 5 in the anticipatory score, every jar empty in the
# initial states; docs/RESULTS.md;
# default 0: reference.md's protocol), PREP_FILL_AND_CLEAN (1: only preparation's proposals
# as the authors' code has them, filling jars and cleaning dishes: in 30 restaurants the
# configuration that met the paper's preparation rows, docs/RESULTS.md; default 0),
# CONSUME_SERVED (1: the diner consumes what each restaurant service task served before the
# next task, in the sequence states labelled and in the evaluation, as the authors'
# evaluation does, docs/RESULTS.md; AUTHORS_PROTOCOL=1 implies it; default 0),
# PREP_ROBOT_TO_TARGET (1: each preparation ends with the robot where the annealed state has
# it, `--prep-robot-to-target`: in homes what made preparation pay, docs/RESULTS.md; or the
# domains that do so, e.g. "home"; default 0). The home oracle row also prepares on the exact V_AP (oracle-prep-myopic, beside
# the learned prep-myopic): the oracle costs home tasks in closed form, so that is cheap.
set -euo pipefail
cd "$(dirname "$0")/.."
domains=${DOMAINS:-restaurant home}
# in_list LIST WORD: whether WORD is one of LIST's space-separated words.
in_list() { [[ " $1 " == *" $2 "* ]]; }
# check_domains NAME LIST: exits 2 naming the variable NAME when LIST has a word that is no domain.
check_domains() {
  for d in $2; do
    in_list "restaurant home" "$d" || { echo "$1: unknown domain $d (restaurant, home)" >&2; exit 2; }
  done
}
check_domains DOMAINS "$domains"
runs() { in_list "$domains" "$1"; }
envs=${ENVS:-500}
states=${STATES:-10000}
epochs=${EPOCHS:-20}
# Early stopping per domain: in homes the early-stopped model (held-out error 6.6% against
# 8.8%) prepared worse (prep-myopic +9.5 ± 8.4 a task on 100 houses), so homes train every
# epoch unless PATIENCE says otherwise.
patience_of() { case $1 in restaurant) echo "${PATIENCE:-3}" ;; *) echo "${PATIENCE:-0}" ;; esac; }
patience=${PATIENCE:-3/0}
workers=${WORKERS:-2}
samples=${SAMPLES:-200}
prep_steps=${PREP_STEPS:-5000}
oracle_envs=${ORACLE_ENVS:-10}
oracle_samples=${ORACLE_SAMPLES:-30}
filter=(); [ "${COST_AWARE_FILTER:-0}" = 1 ] && filter=(--cost-aware-filter)
# The most promising 20 survivors of the filter planned per task (`foresight eval
# --max-planned`): on 16 restaurants x 40 tasks, anticipatory planning 3.2x faster at +0.13%
# cost (831.0 -> 832.1), identical costs on 20 houses (docs/BENCHMARKS.md, "Planned
# candidates"). 0: every survivor, as in reference.md's Algorithm 1.
max_planned=${MAX_PLANNED:-20}
case $max_planned in
  0) ;;
  *[!0-9]*|'') echo "MAX_PLANNED: a count of candidates or 0 (all), not $max_planned" >&2; exit 2 ;;
  *) filter+=(--max-planned "$max_planned") ;;
esac
authors_restaurant=()
[ "${AUTHORS_PROTOCOL:-0}" = 1 ] && authors_restaurant=(--prep-schedule before-sequence
  --sequence-mix authors --future-weight 5 --initial-jars-full 0)
consume=0; { [ "${CONSUME_SERVED:-0}" = 1 ] || [ "${AUTHORS_PROTOCOL:-0}" = 1 ]; } && consume=1
[ $consume = 1 ] && authors_restaurant+=(--consume-served)
authors_home=()
{ [ "${PREP_FILL_AND_CLEAN:-0}" = 1 ] || [ "${AUTHORS_PROTOCOL:-0}" = 1 ]; } &&
  filter+=(--prep-fill-and-clean)
# The domains whose preparations end with the robot at the annealed state's place.
case ${PREP_ROBOT_TO_TARGET:-0} in
  0) robot_to_target="" ;;
  1) robot_to_target="restaurant home" ;;
  *) robot_to_target=$PREP_ROBOT_TO_TARGET; check_domains PREP_ROBOT_TO_TARGET "$robot_to_target" ;;
esac
robot_to_target_of() { in_list "$robot_to_target" "$1" && echo --prep-robot-to-target || true; }
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
profile=${PROFILE:-release}   # PROFILE=quick-release: no LTO, for trying the script out
cargo build --profile "$profile" --quiet -p foresight-cli -p foresight-labeler -p foresight-trainer
bin=target/$profile
out=${OUT:-runs/paper}
results=${RESULTS:-docs/RESULTS.md}
mkdir -p "$out"
started=$(date +%s)
# Wall time of each phase, for the results file ("phase seconds" lines; a resumed run counts
# only what it had left to do).
phase_started=$started
phase() { local now; now=$(date +%s); echo "$1 $(( now - phase_started ))" >> "$out/phases.txt"; phase_started=$now; }
: > "$out/phases.txt"

sweep() { # name, config lines...
  local name=$1; shift
  local cfg="$out/$name-sweep.toml"
  printf '%s\n' "$@" > "$cfg"
  "$bin/foresight" sweep --config "$cfg" --out "$out/$name-data" \
    $([ -f "$out/$name-data/manifest.json" ] && echo --resume) || [ $? -eq 40 ]
}
planner=('[planner]' 'search = "wastar"' 'heuristic = "ff"' 'weight = 2.0' 'timeout_s = 10.0')
# Half the states uniformly random (reference.md), half the states a myopic robot leaves after
# 0-40 tasks: the estimator is queried on the latter during evaluation, and a model trained on
# random states alone misjudges them (docs/RESULTS.md).
half=$(( (states + 1) / 2 ))
layouts="layouts = \"$PWD/../shared/data/restaurant/layouts.json\""
runs restaurant && sweep restaurant 'sweep_id = "paper-restaurant"' 'domain = "restaurant"' 'seed = 2024' \
  "envs = $(( (half + 19) / 20 ))" 'states_per_env = 20' 'states_per_job = 10' \
  'shard_records = 500' '[restaurant]' "$layouts" "${planner[@]}"
runs restaurant && sweep restaurant-seq 'sweep_id = "paper-restaurant-seq"' 'domain = "restaurant"' 'seed = 2025' \
  "envs = $(( (half + 19) / 20 ))" 'states_per_env = 20' 'states_per_job = 10' \
  'shard_records = 500' '[restaurant]' "$layouts" "${planner[@]}" '[states]' 'sequence_tasks = 40' \
  "$([ $consume = 1 ] && echo 'consume_served = true')"
# Homes: the 20 shared ProcTHOR houses, 0-9 for training (each under several task
# distributions), 10-19 for evaluation.
houses=../shared/data/procthor/houses
train_files=$(for i in 0 1 2 3 4 5 6 7 8 9; do printf '"%s",' "$PWD/$houses/house_$i.json"; done)
per_house=$(( half >= 250 ? 25 : (half + 9) / 10 ))    # states per (house, task seed)
task_seeds=$(( (half + 10 * per_house - 1) / (10 * per_house) ))
# Home labels are closed-form: every home task places one object, and its optimal plan is
# built and checked without a search (`closed_form`, ~20x faster than lazy weighted A*,
# labels 1.3% lower; docs/BENCHMARKS.md). A task that is not closed-form would plan
# lazily: half the time of eager search at a 0.5% higher label. The evaluations plan eagerly
# (lazy plans cost 1.4% more there).
for kind in home home-seq; do
  runs home || break
  extra=(); [ $kind = home-seq ] && extra=('[states]' 'sequence_tasks = 40')
  sweep $kind "sweep_id = \"paper-$kind\"" 'domain = "home"' 'seed = 2024' \
    "states_per_env = $per_house" "states_per_job = $per_house" 'shard_records = 500' \
    '[procthor]' "files = [${train_files%,}]" "task_seeds = $task_seeds" \
    "task_seed = $([ $kind = home ] && echo 0 || echo 1000)" "${planner[@]}" \
    'lazy = true' 'closed_form = true' \
    "${extra[@]}"
done
phase "data"
mkdir -p "$out/procthor-test"
for i in $(seq 10 19); do ln -sf "$PWD/$houses/house_$i.json" "$out/procthor-test/"; done

# Two training seeds per domain, the one with the lower held-out error kept: training
# sometimes settles on a plateau (seed 0 on the 10,000 mixed restaurant states: 14.4% held-out
# error; seed 1: 4.75%, docs/BENCHMARKS.md). Early stopping (restaurants): the 10,000
# consumed-service states stopped at epochs 16 and 12 (1.79% kept), 320 s for both.
for domain in $domains; do
  [ -f "$out/$domain-model/model.json" ] && continue
  p=$(patience_of "$domain"); early=(); [ "$p" != 0 ] && early=(--patience "$p")
  # With two or more cores the seeds train side by side, each on half the threads: libtorch's
  # ops here are too small to use two threads well, and two one-thread trainings take 1.7x
  # less wall time than the same two on two threads one after the other (docs/BENCHMARKS.md,
  # "Training seeds side by side"). One thread gives the same model whatever else runs.
  pids=(); trained=()
  for seed in 0 1; do
    [ -f "$out/$domain-model-s$seed/model.json" ] && continue
    trained+=($seed)
    train=("$bin/foresight-train" --data "$out/$domain-data" --data "$out/$domain-seq-data" \
      --out "$out/$domain-model-s$seed" --epochs "$epochs" "${early[@]}" --step-size 5000 --seed $seed)
    if [ "$workers" -ge 2 ]; then
      "${train[@]}" --threads $(( workers / 2 )) > "$out/$domain-train-s$seed.log" 2>&1 &
      pids+=($!)
    else
      "${train[@]}" --threads "$workers"
    fi
  done
  # The first to fail stops the other at once (the script has no other background jobs).
  for _ in "${pids[@]}"; do
    if ! wait -n; then
      kill "${pids[@]}" 2> /dev/null || true
      echo "$domain training failed: $out/$domain-train-s0.log, $out/$domain-train-s1.log" >&2
      exit 1
    fi
  done
  if [ ${#pids[@]} -gt 0 ]; then
    for seed in "${trained[@]}"; do tail -n 1 "$out/$domain-train-s$seed.log"; done
  fi
  best=$(python3 -c 'import json,sys; print(min(sys.argv[1:], key=lambda d: json.load(open(d + "/model.json"))["metrics"]["val_mae"]))' "$out/$domain-model-s0" "$out/$domain-model-s1")
  cp -r "$best" "$out/$domain-model"
done
phase "training"

src_restaurant=(--layouts ../shared/data/restaurant/layouts.json)
src_home=(--procthor "$out/procthor-test")
for domain in $domains; do
  src="src_$domain[@]"
  protocol="authors_$domain[@]"
  "$bin/foresight" eval --domain "$domain" --model "$out/$domain-model" --envs "$envs" \
    --approaches myopic,anticipatory,prep-myopic,prep-anticipatory --samples "$samples" \
    --prep-steps "$prep_steps" --workers "$workers" "${!src}" "${filter[@]}" \
    $(robot_to_target_of "$domain") "${!protocol}" --out "$out/$domain-eval" || [ $? -eq 40 ]
  phase "$domain evaluation"
  # The oracle row, with myopic and learned anticipatory on the same environments, tasks and
  # candidates: the learned planner's share of the oracle's reduction.
  oracle_seq_len=${ORACLE_SEQ_LEN:-$([ $domain = restaurant ] && echo 10 || echo 5)}
  oracle_approaches=myopic,anticipatory,oracle-anticipatory
  [ $domain = home ] && oracle_approaches+=,prep-myopic,oracle-prep-myopic
  "$bin/foresight" eval --domain "$domain" --model "$out/$domain-model" --envs "$oracle_envs" \
    --seq-len "$oracle_seq_len" --approaches "$oracle_approaches" \
    --samples "$oracle_samples" --prep-steps "$prep_steps" --workers "$workers" \
    "${!src}" "${filter[@]}" $(robot_to_target_of "$domain") "${!protocol}" \
    --out "$out/$domain-oracle" || [ $? -eq 40 ]
  phase "$domain oracle"
done

elapsed=$(( $(date +%s) - started ))
# The run's section of the results file: between markers named by the domains run, so that a
# run replaces its own earlier section (a home-only run the home-only one) and keeps the rest
# of the file, hand-written sections included.
section=$(mktemp)
{
  echo "<!-- reproduce-paper.sh: $domains: begin -->"
  echo "## The protocol, $domains ($(date -u +%Y-%m-%d), \`scripts/reproduce-paper.sh\`)"
  echo
  echo "Command: \`DOMAINS=\"$domains\" ENVS=$envs STATES=$states EPOCHS=$epochs PATIENCE=$patience SAMPLES=$samples PREP_STEPS=$prep_steps ORACLE_ENVS=$oracle_envs ORACLE_SEQ_LEN=${ORACLE_SEQ_LEN:-10/5} ORACLE_SAMPLES=$oracle_samples COST_AWARE_FILTER=${COST_AWARE_FILTER:-0} MAX_PLANNED=$max_planned AUTHORS_PROTOCOL=${AUTHORS_PROTOCOL:-0} PREP_FILL_AND_CLEAN=${PREP_FILL_AND_CLEAN:-0} CONSUME_SERVED=${CONSUME_SERVED:-0} PREP_ROBOT_TO_TARGET=\"${PREP_ROBOT_TO_TARGET:-0}\" scripts/reproduce-paper.sh\`"
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown); wall time ${elapsed} s."
  echo
  echo "| phase | wall time |"
  echo "|---|---|"
  awk '{ s = $NF; $NF = ""; sub(/ $/, ""); printf "| %s | %d s (%.2f h) |\n", $0, s, s / 3600 }' "$out/phases.txt"
  echo
  for domain in $domains; do
    sed 's/^# /### /' "$out/$domain-eval/summary.md"
    echo
    sed 's/^# /#### Oracle: /' "$out/$domain-oracle/summary.md"
    echo
  done
  echo "<!-- reproduce-paper.sh: $domains: end -->"
} > "$section"
python3 - "$results" "$section" "$domains" <<'PY'
import os, sys
path, section_file, domains = sys.argv[1:]
section = open(section_file).read()
begin, end = f"<!-- reproduce-paper.sh: {domains}: begin -->", f"<!-- reproduce-paper.sh: {domains}: end -->"
text = open(path).read() if os.path.exists(path) else "# Results\n"
if begin in text and end in text[text.index(begin):]:
    i = text.index(begin)
    j = text.index(end, i) + len(end) + 1
    text = text[:i] + section + text[j:]
else:
    # After the title line: the newest run first.
    first, _, rest = text.partition("\n")
    text = first + "\n\n" + section + ("\n" + rest.lstrip("\n") if rest.strip() else "")
tmp = path + ".tmp"
open(tmp, "w").write(text)
os.replace(tmp, path)
PY
rm -f "$section"
echo "wrote the $domains section of $results (${elapsed} s)"
