#!/usr/bin/env bash
# Irrelevant-object pruning in labelling: scripts/bench-labelling.sh with KEY = prune_objects
# (the same sweeps with pruning on and off, interleaved, medians; see that script).
# Usage: scripts/bench-pruning.sh [REPS]   (STATES=N, SIZES="default large home")
exec "$(dirname "$0")/bench-labelling.sh" prune_objects "$@"
