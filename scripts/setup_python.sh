#!/usr/bin/env bash
# Sets up the Python package: a virtual environment at .venv with maturin,
# numpy, pytest, dask[distributed] and trimesh (from PyPI), builds and
# installs bezclip into it (`pip install .`), and runs a bundled example
# through Python.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
VPY=.venv/bin/python
# maturin (the build backend) is run from PATH.
export PATH="$PWD/.venv/bin:$PATH"
"$VPY" -m pip install --quiet --upgrade pip
"$VPY" -m pip install --quiet "maturin>=1.5,<2" numpy pytest pandas "dask[array,dataframe,distributed]" trimesh rtree scipy rhino3dm
# Optional: OpenCASCADE for STEP files (bezclip.step); its tests are skipped without it.
"$VPY" -m pip install --quiet "cadquery-ocp==8.0.1.1.0" || echo "cadquery-ocp not installed: the STEP tests will be skipped"
# pip builds the wheel with maturin (pyproject.toml) from the Rust sources.
"$VPY" -m pip install --quiet --no-build-isolation .
echo "== bezclip (Python): the teapot document, and 1000 scanned-like points against its 32 patches"
"$VPY" examples/python/teapot_scan.py --points 1000
