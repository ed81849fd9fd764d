#!/usr/bin/env bash
# A Python environment with the readers our users use on sweep outputs: pyarrow (Parquet
# shards) and mcap (MCAP logs). The end-to-end tests read every sink through them.
# Prints the interpreter's path on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv-data
if ! "$venv/bin/python" -c "import pyarrow, mcap" >/dev/null 2>&1; then
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install --quiet --disable-pip-version-check "pyarrow>=15" "mcap>=1.1" >&2
fi
echo "$PWD/$venv/bin/python"
