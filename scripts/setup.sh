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
