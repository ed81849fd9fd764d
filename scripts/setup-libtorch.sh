#!/usr/bin/env bash
# libtorch for the trainer (tch 0.26 links torch 2.13.0 exactly). PyPI has only torch's CUDA
# build; without its dependencies (--no-deps) plus the two small CUDA runtime wheels it loads
# and runs on CPU machines (about 540 MB to download). Only `foresight-train` needs this.
# Prints the LIBTORCH directory on stdout; callers put "$LIBTORCH/lib" on LD_LIBRARY_PATH.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv
site=$PWD/$venv/lib/python3.11/site-packages
# Installed is checked by the files, not by importing torch: without its dependencies the
# CUDA build's Python side does not import (no cuDNN), which made every call reinstall.
if ! [ -f "$site/torch/lib/libtorch_cpu.so" ] || ! [ -d "$site/torch-2.13.0.dist-info" ] ||
    ! [ -f "$site/numpy/__init__.py" ]; then
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps \
    torch==2.13.0 nvidia-cuda-runtime==13.0.96 nvidia-cuda-cupti==13.0.85 >&2
  # torch imports these pure-Python dependencies (the Python side is used by bench-gnn.sh).
  "$venv/bin/pip" install --quiet --disable-pip-version-check --no-warn-conflicts \
    numpy filelock typing-extensions sympy networkx jinja2 fsspec >&2
fi
echo "$site/torch"
