#!/usr/bin/env bash
# Installs the peer libraries (OpenCASCADE, SISL) and builds the peer benchmark
# programs into bench/peers/build/. Idempotent: re-running only rebuilds what changed.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PKGS=(g++ make cmake pkg-config nlohmann-json3-dev libsisl-dev
      libocct-foundation-dev libocct-modeling-data-dev libocct-modeling-algorithms-dev)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup.sh: installing ${missing[*]}"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$HERE" -B "$HERE/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$HERE/build" -j "$(nproc)"
echo "setup.sh: built $(ls "$HERE/build" | grep -E '_bench$' | tr '\n' ' ')"
