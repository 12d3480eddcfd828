#!/usr/bin/env bash
# Set-up, build and the main job: `drumseg demo` on the built-in scene, into demo-output/.
# Extra arguments go to `drumseg demo` (e.g. --set time.rotations=2 --until 1000).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build/apps/drumseg demo -o demo-output "$@"
