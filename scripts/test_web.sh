#!/usr/bin/env bash
# The browser tests: builds the playground (scripts/setup_web.sh), then drives
# Debian's headless chromium with playwright-core through every view.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_web.sh
cd web
node --test --test-concurrency=1 tests/
