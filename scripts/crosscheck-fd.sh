#!/usr/bin/env bash
# Cross-checks our planner against Fast Downward (PyPI up-fast-downward, installed into
# .venv-fd on first use): see scripts/crosscheck_fd.py for what it checks and prints.
# Usage: scripts/crosscheck-fd.sh [--time-limit S] [--runs N] [--quick] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv-fd/bin/python ]; then
  python3 -m venv .venv-fd
  .venv-fd/bin/pip install -q up-fast-downward
fi
# Locate the driver without importing the package (its __init__ needs unified_planning).
FD=$(.venv-fd/bin/python -c 'import importlib.util, os; s = importlib.util.find_spec("up_fast_downward"); print(os.path.join(s.submodule_search_locations[0], "downward", "fast-downward.py"))')
cargo build --release -q -p foresight-cli
exec python3 scripts/crosscheck_fd.py --fd "$FD" --python .venv-fd/bin/python "$@"
