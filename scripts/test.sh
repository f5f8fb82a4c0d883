#!/usr/bin/env bash
# The whole test suite as CI runs it: a sanitized build (AddressSanitizer and
# UndefinedBehaviorSanitizer), every test on lavapipe with the Khronos
# validation layer; the streamed extraction's memory tests from a plain build. Run from the repository root after scripts/install-deps.sh.
set -euo pipefail
cmake -S . -B build-test -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKISO_SANITIZE=ON
cmake --build build-test
ctest --test-dir build-test --output-on-failure -j"$(nproc)" --timeout 900
# The --memory-limit tests measure the process's peak memory, which AddressSanitizer's own (its
# shadow memory and quarantine, some 100 MiB) would pass: the sanitized suite skips them, saying
# why, and they run here from a plain build.
cmake -S . -B build-plain -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build-plain --target vkiso_cli stream_extract_test
ctest --test-dir build-plain --output-on-failure -R '^StreamExtract[.]' --timeout 900
# Every volume reader under libFuzzer for a bounded time (a clang build of its own).
FUZZ_SECONDS="${FUZZ_SECONDS:-15}" bash scripts/fuzz.sh
