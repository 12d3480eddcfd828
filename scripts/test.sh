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
  # The benchmark programs have nothing for the sanitizers to run; the plain build compiles them.
  # Built without MPI, so that CI builds that path too (the plain build has the slab backend and its
  # tests), and the sanitizers do not report Open MPI's own allocations.
  args+=(-DDRUMSEG_SANITIZE=ON -DDRUMSEG_BENCH=OFF -DDRUMSEG_MPI=OFF)
  export LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp"
  # Random SIGKILL timing tests the run file's HDF5 writes, not memory; under the sanitizers'
  # slowdown its kills land in other phases. The recoveries at DEM-like noise and the frozen
  # baseline's selection repeat one fit path over 50 seeds (a third of the sanitizers' test time);
  # each path runs there once in the Select and FitUncertainty tests. All of them run in the plain build.
  ctest_args+=(-E 'e2e_kill_stress|FitRecovery\.[A-Za-z]*AtDemLikeNoise|Select\.FieldsWithoutDynamicsKeepTheFrozenBaseline')
fi
[ -n "${CI:-}" ] && args+=(-DDRUMSEG_WERROR=ON)
cmake -S . -B "$build" "${args[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" "${ctest_args[@]}"
