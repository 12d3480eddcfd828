#!/usr/bin/env bash
# The engine against the floor of its design on the run B/C drum in steady rotation, 1 and 2
# threads, in one process (bench/floor.cpp says what the floor is).
#   bench/floor.sh [STEPS] [REPS] [CHECKPOINT]     (defaults: 2000 3, a drum spun up here)
# Without CHECKPOINT it pours and settles examples/run_b.toml and rotates it half a turn first.
# Writes bench/results/floor.csv (one row per timed run) and prints the medians.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-2000}
reps=${2:-3}
ckpt=${3:-}
bash scripts/build.sh >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -z "$ckpt" ]; then
  build/apps/drumseg run examples/run_b.toml -o "$work/spun.h5" --threads 2 --set time.rotations=0.5 \
    --set output.snapshot_interval=100 --set output.checkpoint_interval=100 2>"$work/spin.log"
  ckpt=$work/spun.h5.ckpt
fi
out=bench/results/floor.csv
source bench/stamp.sh
machine=$(bench_machine)
build/bench/floor "$ckpt" "$steps" "$reps" 1,2 2>"$work/rows.csv"
[ -f "$out" ] || echo "kernel,threads,grains,steps,wall_s,psteps_per_s,cpu_s,commit,date,machine" > "$out"
tail -n +2 "$work/rows.csv" | sed "s/\$/,$(date -u +%FT%TZ),$machine/" >> "$out"
