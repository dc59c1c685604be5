#!/usr/bin/env bash
# libFuzzer runs of the input readers (tests/fuzz): builds build-fuzz/ with
# clang (-fsanitize=fuzzer,address,undefined), then runs every harness for
# SCA_FUZZ_SECONDS (default 30) on a working copy of its seed corpus, all
# harnesses in parallel. Crashes, hangs (> 10 s per input) and sanitizer
# reports land in build-fuzz/artifacts/<harness>/ and make the script fail;
# copy such a file into tests/fuzz/regressions/<harness>/ once it is fixed.
#   bash scripts/fuzz.sh                        # 30 s each
#   SCA_FUZZ_SECONDS=600 bash scripts/fuzz.sh   # the issue's 10 minutes each
#   bash scripts/fuzz.sh sidecar srdf           # some harnesses only
# Not part of scripts/test.sh: ctest replays the corpus and the regressions
# (fuzz.replay.*) in every build instead.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${SCA_FUZZ_SECONDS:-30}
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(target_file sidecar srdf urdf robot_yaml capsule_batch merge)

cxx=$(command -v clang++ || command -v clang++-14 || true)
rt=$(ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a 2>/dev/null | head -1 || true)
if [ -z "$cxx" ] || [ -z "$rt" ]; then
  echo "fuzz: installing clang-14 and libclang-rt-14-dev"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends clang-14 libclang-rt-14-dev
  cxx=$(command -v clang++ || command -v clang++-14)
fi
cc=${cxx/clang++/clang}
CC=$cc CXX=$cxx cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1" \
  -DSCA_FUZZ=ON -DSCA_BUILD_BENCH=OFF >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]}"

export ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
pids=()
for h in "${harnesses[@]}"; do
  work=build-fuzz/corpus/$h art=build-fuzz/artifacts/$h
  mkdir -p "$work" "$art"
  cp -n tests/fuzz/corpus/$h/* "$work"/ 2>/dev/null || true
  dict=(); [ -f tests/fuzz/$h.dict ] && dict=(-dict=tests/fuzz/$h.dict)
  ./build-fuzz/tests/fuzz/fuzz_$h "$work" "${dict[@]}" -max_total_time="$seconds" -max_len=16384 -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$art/" > build-fuzz/fuzz_$h.log 2>&1 &
  pids+=($!)
done
fail=0
for i in "${!harnesses[@]}"; do
  h=${harnesses[$i]}
  if wait "${pids[$i]}"; then res=ok; else res=FAILED; fail=1; fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' build-fuzz/fuzz_$h.log | grep -o '[0-9]*$' || echo "?")
  echo "fuzz_$h: $res, ${seconds} s, $execs executions, corpus $(ls build-fuzz/corpus/$h | wc -l) files (log build-fuzz/fuzz_$h.log)"
done
exit $fail
