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
# Built with the dev profile (opt-level 2, debug assertions: the tests' build), which reuses the
# artifacts of `cargo test --workspace` instead of a release build of every dependency; a user's
# `pip install ./python` builds the release profile.
MATURIN_PEP517_ARGS="${MATURIN_PEP517_ARGS---profile dev}" "$VENV/bin/pip" install -q ./python
"$VENV/bin/python" -m pytest python/tests -q "$@"
