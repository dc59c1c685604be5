#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of the whole test suite
# (gcc, -O1, -fno-omit-frame-pointer, asserts on) in build-asan/, then ctest.
# Any ASan or UBSan report aborts the test that hit it (halt_on_error, and
# -fno-sanitize-recover=all at compile time), so ctest fails.
#   bash scripts/sanitize.sh            # build + test
#   SCA_ASAN_DIR=/tmp/b bash scripts/sanitize.sh -R fuzz   # extra args go to ctest
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${SCA_ASAN_DIR:-build-asan}
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1" \
  -DSCA_SANITIZE=address,undefined -DSCA_BUILD_BENCH=OFF -DSCA_WERROR=${werror} >/dev/null
cmake --build "$dir" -j"$(nproc)"
export ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
cd "$dir"
ctest --output-on-failure -j"$(nproc)" --timeout 900 "$@"
