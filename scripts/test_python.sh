#!/usr/bin/env bash
# Runs the Python tests (python/tests) in the .venv that setup_python.sh made,
# after rebuilding the package from the current sources.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  bash scripts/setup_python.sh
fi
VPY=.venv/bin/python
# maturin (the build backend) is run from PATH.
export PATH="$PWD/.venv/bin:$PATH"
"$VPY" -m pip install --quiet --no-build-isolation .
# The command line the tests compare against.
cargo build --release --locked -p bezclip-cli
"$VPY" -m pytest -q python/tests
