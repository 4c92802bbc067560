#!/usr/bin/env bash
# The Python package's tests: a fresh virtual environment (VENV, default .venv-test at the
# repository root) with maturin, numpy, pytest, trimesh, pyfmaps and dask[distributed] from
# PyPI, the package built from ./python, then pytest. Uses target/{release,debug}/asmw for the
# CLI comparison when built (ASMW_BIN overrides).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${VENV:-.venv-test}"
PY="${PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
    "$PY" -m venv "$VENV"
fi
"$VENV/bin/pip" install -q --upgrade pip >/dev/null
"$VENV/bin/pip" install -q maturin numpy pytest trimesh pyfmaps "dask[distributed]"
"$VENV/bin/pip" install -q ./python
"$VENV/bin/python" -m pytest python/tests -q "$@"
