#!/usr/bin/env bash
# Set-up, configure and build drumseg (-O2 -g) in build/; the program is build/apps/drumseg.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$(nproc)"
