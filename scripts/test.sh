#!/usr/bin/env bash
# The whole test suite: formatting, lints, then every unit, property and end-to-end test.
# Tests read the reference data in ../shared/data (override with FORESIGHT_SHARED=DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -d "${FORESIGHT_SHARED:-../shared}/data" ]; then
  echo "error: ${FORESIGHT_SHARED:-../shared}/data not found: the tests read the shared reference data there" >&2
  exit 1
fi
# pyarrow and mcap: the end-to-end tests read every sweep output through them.
FORESIGHT_PYTHON=$(bash scripts/setup-python.sh)
export FORESIGHT_PYTHON
# libtorch for the trainer crate (the only one that links it).
LIBTORCH=$(bash scripts/setup-libtorch.sh)
export LIBTORCH LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# Property tests draw from a fixed seed so that CI is reproducible (override to explore:
# PROPTEST_RNG_SEED=N scripts/test.sh). A random run once found a home whose random state
# could not place a statue; fixed (random states make room along an augmenting path) with a
# regression test in workers/world/tests/properties.rs.
export PROPTEST_RNG_SEED=${PROPTEST_RNG_SEED:-20261215}
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -q -- -D warnings
cargo test --workspace
