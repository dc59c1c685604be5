#!/usr/bin/env bash
# Configures and builds sca (Release) into build/. Warnings are errors when CI=true.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSCA_WERROR=${werror} "$@" >/dev/null
cmake --build build -j"$(nproc)"
