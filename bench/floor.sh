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
source bench/stamp.sh
[ -n "$ckpt" ] || ckpt=$(bench_spun_run_b "$work")
out=bench/results/floor.csv
machine=$(bench_machine)
build/bench/floor "$ckpt" "$steps" "$reps" 1,2 2>"$work/rows.csv"
[ -f "$out" ] || echo "kernel,threads,grains,steps,wall_s,psteps_per_s,cpu_s,commit,date,machine" > "$out"
tail -n +2 "$work/rows.csv" | sed "s/\$/,$(date -u +%FT%TZ),$machine/" >> "$out"
