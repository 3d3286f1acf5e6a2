#!/usr/bin/env bash
# Runs every test: formatting, lints, unit/integration/property/doc tests,
# the docs build, and a compile check of the benches.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
cargo fmt --all --check
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo test --workspace --release --locked
RUSTDOCFLAGS="-D warnings" cargo doc -p bezclip --no-deps --locked
cargo bench --workspace --no-run --locked
bash scripts/test_python.sh
bash scripts/test_web.sh
