#!/usr/bin/env bash
# The whole test suite as CI runs it: a sanitized build (AddressSanitizer and
# UndefinedBehaviorSanitizer), every test on lavapipe with the Khronos
# validation layer. Run from the repository root after scripts/install-deps.sh.
set -euo pipefail
cmake -S . -B build-test -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKISO_SANITIZE=ON
cmake --build build-test
ctest --test-dir build-test --output-on-failure -j"$(nproc)" --timeout 900
# Every volume reader under libFuzzer for a bounded time (a clang build of its own).
FUZZ_SECONDS="${FUZZ_SECONDS:-15}" bash scripts/fuzz.sh
