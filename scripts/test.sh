#!/usr/bin/env bash
# Set-up, configure, build and the whole test suite (what CI runs).
#   scripts/test.sh              -O2 -g build in build/
#   scripts/test.sh --sanitize   AddressSanitizer + UBSan build in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=build
args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
ctest_args=()
if [ "${1:-}" = "--sanitize" ]; then
  build=build-asan
  args+=(-DDRUMSEG_SANITIZE=ON)
  export LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp"
  # Random SIGKILL timing tests the run file's HDF5 writes, not memory; under the sanitizers'
  # slowdown its kills land in other phases. It runs in the plain build.
  ctest_args+=(-E e2e_kill_stress)
fi
[ -n "${CI:-}" ] && args+=(-DDRUMSEG_WERROR=ON)
cmake -S . -B "$build" "${args[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" "${ctest_args[@]}"
