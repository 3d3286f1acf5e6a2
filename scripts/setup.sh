#!/usr/bin/env bash
# Installs what bezclip needs, builds it, and runs the main job (`bezclip query`)
# on every bundled example document.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1; then
  curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal
  # shellcheck disable=SC1091
  . "$HOME/.cargo/env"
fi
cargo build --release --locked -p bezclip-cli
for doc in examples/*.json; do
  echo "== bezclip query $doc"
  target/release/bezclip query "$doc" --pretty
done
bash scripts/setup_python.sh
bash scripts/setup_web.sh || echo "setup.sh: the web playground did not build (see above); the CLI is ready"
# Run from a terminal (not CI), the set-up ends by serving the playground on
# 127.0.0.1 (Ctrl-C stops it); BEZCLIP_NO_SERVE=1 skips that.
if [ -t 1 ] && [ -z "${CI:-}" ] && [ "${BEZCLIP_NO_SERVE:-0}" != 1 ] && [ -f web/dist/index.html ]; then
  echo "== the playground: http://127.0.0.1:${PORT:-5173}/ (Ctrl-C to stop)"
  exec bash scripts/serve_web.sh
fi
