#!/usr/bin/env bash
# The quick tests under AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan/.
#   scripts/sanitize.sh                      every quick test (the whole tree instrumented: long)
#   scripts/sanitize.sh sim_test pose_test   only these test binaries (what CI runs)
# Built at -O1 with line tables. Leaks inside OSMesa and assimp are suppressed
# (tests/sanitizer/lsan.supp). Left out: the colour-and-pose harness test (minutes under ASan)
# and the TSDF's noise statistics over many seeds (41 s under ASan, the code the other Tsdf tests
# run, on more frames).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKINSIM_SANITIZE=ON -DKINSIM_MARCH= \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
if [ "$#" -gt 0 ]; then
  cmake --build build-asan --target "$@" --parallel "$(nproc)"
else
  cmake --build build-asan --parallel "$(nproc)"
fi
# Tests of binaries that were not built carry no label, so -L quick leaves them out.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0" \
  ctest --test-dir build-asan -L quick -E 'GreenTriangleIsSegmentedByColourAndItsPoseFound|Tsdf.NoiseAveragesDownAsOneOverRootN' --output-on-failure \
    -j"$(nproc)" --timeout 600
