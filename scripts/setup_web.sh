#!/usr/bin/env bash
# Sets up and builds the browser playground: the wasm32 target, wasm-bindgen-cli
# (the version in Cargo.lock, cached in .tools/), Debian's chromium for the
# browser tests, the npm packages (npm ci), then the wasm module and the bundle
# in web/dist. Safe to run again: what is there is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never

if command -v rustup >/dev/null 2>&1; then
  rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
fi

wb_version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
WASM_BINDGEN=.tools/bin/wasm-bindgen
if ! "$WASM_BINDGEN" --version 2>/dev/null | grep -qF " $wb_version"; then
  if command -v wasm-bindgen >/dev/null 2>&1 && wasm-bindgen --version | grep -qF " $wb_version"; then
    WASM_BINDGEN=$(command -v wasm-bindgen)
  else
    echo "== installing wasm-bindgen-cli $wb_version into .tools/ (a few minutes)"
    # --locked first; a registry mirror missing a locked dependency gets the plain resolve.
    cargo install wasm-bindgen-cli --version "$wb_version" --locked --root .tools \
      || cargo install wasm-bindgen-cli --version "$wb_version" --root .tools
  fi
fi

if [ ! -x /usr/bin/chromium ]; then
  echo "== installing Debian's chromium (browser tests)"
  sudo_=""
  [ "$(id -u)" -eq 0 ] || sudo_="sudo"
  $sudo_ apt-get update
  $sudo_ env DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
fi

echo "== building the native CLI (the browser tests compare with it)"
cargo build --release --locked -p bezclip-cli

echo "== building the wasm module"
# Whole-program optimisation for the module only (smaller and no slower); the
# native profile is left as it is.
CARGO_PROFILE_RELEASE_LTO=true CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 CARGO_PROFILE_RELEASE_DEBUG=0 \
  cargo build --release --locked -p bezclip-wasm --target wasm32-unknown-unknown
"$WASM_BINDGEN" --target web --remove-name-section --remove-producers-section \
  --out-dir web/src/wasm target/wasm32-unknown-unknown/release/bezclip_wasm.wasm

echo "== building the page (npm ci, vite build)"
cd web
npm ci --no-audit --no-fund
npm run build
echo "== playground built in web/dist: serve it with bash scripts/serve_web.sh (http://127.0.0.1:5173/)"
