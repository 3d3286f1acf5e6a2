#!/usr/bin/env bash
# Serves the built playground (web/dist) on http://127.0.0.1:${PORT:-5173}/
# (loopback only; every asset is in the bundle). Build it first with
# `bash scripts/setup_web.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f web/dist/index.html ]; then
  echo "web/dist is missing: run bash scripts/setup_web.sh first" >&2
  exit 1
fi
exec node web/serve.mjs "${PORT:-5173}"
