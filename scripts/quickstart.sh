#!/usr/bin/env bash
# Installs what is missing, builds kinsim (Release) into build/, and runs the main job:
# `kinsim run` on the default suite. Safe to run again; quick when everything is in place.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build --parallel "$(nproc)"
if [ "${1:-}" != "--build-only" ]; then
  build/kinsim run --out reports/latest
fi
