#!/usr/bin/env bash
# Builds the Python package (maturin, release) into a virtual environment and runs its pytest
# suite: what tests/python.rs runs, and what a developer runs by hand. The venv is
# target/python-venv unless DAGGER_LAB_VENV names another; PYTHON picks the interpreter.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
venv="${DAGGER_LAB_VENV:-$root/target/python-venv}"
python="${PYTHON:-python3}"
if ! command -v "$python" >/dev/null; then
  echo "no $python: the Python package needs Python 3.9 or later (apt-get install python3 python3-venv)" >&2
  exit 2
fi
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv" || {
    echo "cannot create a virtual environment with $python -m venv (apt-get install python3-venv)" >&2
    exit 2
  }
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check "maturin>=1.9,<2"
cd "$here"
# Its own target folder: the lab's `cargo test` holds the workspace's while this runs.
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="$root/target/python" \
  "$venv/bin/maturin" develop --release --extras test --quiet
"$venv/bin/python" -m pytest -q tests "$@"
