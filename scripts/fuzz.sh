#!/usr/bin/env bash
# Fuzzes every volume reader and the PLY reader with libFuzzer for a bounded time: builds the
# fuzz targets with clang in build-fuzz (cmake -DVKISO_FUZZ=ON), then runs each
# for FUZZ_SECONDS (default 20) on its seed corpus tests/fuzz/corpus/<reader>/.
# New inputs go to build-fuzz/corpus/<reader>/ (the seeds stay untouched); a
# crash leaves its input in build-fuzz/ and fails the script.
# Run from the repository root after scripts/install-deps.sh.
set -euo pipefail
SECONDS_EACH="${FUZZ_SECONDS:-20}"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKISO_FUZZ=ON -DVKISO_TESTS=OFF
cmake --build build-fuzz --target vkiso_fuzzers
for reader in nifti nrrd metaimage raw tiff ply dicom; do
  mkdir -p "build-fuzz/corpus/$reader"
  echo "fuzzing the $reader reader for ${SECONDS_EACH} s"
  # -rss_limit_mb: a header may not make a reader allocate past what its bytes justify.
  # dicom: GDCM's codecs leak on a stream they cannot decode (JPEG-LS: 58
  # bytes; lossless JPEG: its libjpeg pools, ~0.7 MB, so a run of millions of
  # inputs can reach -rss_limit_mb); not vkiso's to fix: leaks not reported.
  leaks=1; [ "$reader" = dicom ] && leaks=0
  ASAN_OPTIONS="detect_leaks=$leaks" "build-fuzz/fuzz_$reader" -detect_leaks=$leaks -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="build-fuzz/crash-$reader-" -print_final_stats=1 \
    "build-fuzz/corpus/$reader" "tests/fuzz/corpus/$reader"
done
