#!/usr/bin/env bash
# Installs what is missing, builds everything and runs all tests; then builds the unit tests
# once more under AddressSanitizer + UndefinedBehaviorSanitizer and runs them; then fuzzes
# every parser (tests/fuzz/).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
jobs=$(nproc)
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON

cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPDR_WERROR=$werror > /dev/null
cmake --build build -j "$jobs"
(cd build && ctest --output-on-failure -j "$jobs" --timeout 600)

# Sanitizers: unit tests only (suites named *DatasetTest read ../shared and are slow here).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DPDR_SANITIZE=ON -DPDR_BENCHMARKS=OFF \
      -DPDR_WERROR=$werror > /dev/null
cmake --build build-asan -j "$jobs" --target pdr_tests pdr
(cd build-asan && ctest --output-on-failure -j "$jobs" --timeout 600 -E 'DatasetTest')

# Fuzzing (tests/fuzz/): every parser and decoder under ASan+UBSan, over its regression inputs,
# then 20 s of libFuzzer per target, as many targets at a time as there are cores.
tests/fuzz/run.sh 20
