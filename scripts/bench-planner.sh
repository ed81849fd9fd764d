#!/usr/bin/env bash
# Planner benchmark: the cross-check corpus with our planner timed over 3 runs (median) and
# Fast Downward once per configuration, in the same invocation on the same machine; prints
# per-problem times (search and grounding apart) and FD/ours wall-time ratios.
# Usage: scripts/bench-planner.sh [--time-limit S] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
exec scripts/crosscheck-fd.sh --runs 3 "$@"
