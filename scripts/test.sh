#!/usr/bin/env bash
# Installs dependencies, builds, and runs the whole test suite with ctest;
# then static analysis (scripts/lint.sh) and the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer (scripts/sanitize.sh, build-asan/).
#   SCA_SKIP_SANITIZE=1 bash scripts/test.sh   # the normal build + ctest only
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 600)
if [ "${SCA_SKIP_LINT:-}" != "1" ]; then
  bash scripts/lint.sh
fi
if [ "${SCA_SKIP_SANITIZE:-}" != "1" ]; then
  bash scripts/sanitize.sh
fi
