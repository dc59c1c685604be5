#!/usr/bin/env bash
# Static analysis of our own code (libraries, CLI, tests, benches) with cppcheck.
# Check set: every check of the categories warning, style, performance and
# portability (plus cppcheck's always-on error class), C++17, on the sources
# under collision/ control/ cli/ tests/ bench/; configuration in
# scripts/cppcheck.supp. Style advice we do not follow is switched off there
# (useStlAlgorithm: a raw loop is often the clearer way to write an equation),
# with one entry per deliberate exception. Exits non-zero on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cppcheck >/dev/null; then
  echo "lint: cppcheck not installed (apt-get install cppcheck; scripts/install-deps.sh does)" >&2
  exit 1
fi
mkdir -p build/cppcheck-cache
dirs=(collision/src control/src cli/loop cli/modeling cli/runner cli/plants cli/formats cli/render cli/commands cli/main.cpp tests bench)
existing=()
for d in "${dirs[@]}"; do [ -e "$d" ] && existing+=("$d"); done
cppcheck --std=c++17 --language=c++ --enable=warning,style,performance,portability \
  --inline-suppr --error-exitcode=1 -q -j"$(nproc)" --cppcheck-build-dir=build/cppcheck-cache \
  -I collision/include -I control/include -I cli/include -I cli/loop/include -I cli/modeling/include \
  -I collision/src -I control/src \
  -DSCA_SOURCE_DIR='"."' -DSCA_SHARED_DIR='"."' -DSCA_BINARY='"sca"' \
  --suppressions-list=scripts/cppcheck.supp \
  -i tests/install/consumer/build "${existing[@]}"
echo "lint: cppcheck $(cppcheck --version | cut -d' ' -f2) clean on ${existing[*]}"
