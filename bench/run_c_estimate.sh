#!/usr/bin/env bash
# Wall time of run C (examples/run_c.toml) on 2 threads, estimated from steady rotation:
#   bench/run_c_estimate.sh [REPS] [ROTATIONS] [TARGET]     (defaults: 3 0.5 110)
# Pours and settles run C exactly as a run does (timed: the settling is part of a real run) and
# rotates a quarter turn, then times REPS resumed runs of ROTATIONS rotations each on 2 threads from
# that checkpoint, with the scene's own output settings (samples every 0.1 rotation, a
# checkpoint every rotation; a snapshot every 5 rotations is the only output a short run misses).
# Estimate = settle wall time + TARGET x median wall time per rotation: run C's cost per rotation
# is flat once the bed rotates steadily (same grains, same contacts per grain). Appends to
# bench/results/run_c_estimate.csv and prints the estimate.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
rotations=${2:-0.5}
target=${3:-110}
[ -d build ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j2 --target drumseg >/dev/null
drumseg=build/apps/drumseg
scene=examples/run_c.toml
out=bench/results/run_c_estimate.csv
source bench/stamp.sh
commit=$(bench_commit)
machine=$(bench_machine)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[ -f "$out" ] || echo "kind,threads,rotations,steps,wall_s,psteps_per_s,commit,date,machine" > "$out"

start=$(date +%s.%N)
"$drumseg" run "$scene" -o "$work/spun.h5" --threads 2 --set time.rotations=0.25 2>"$work/spin.log" >/dev/null
spin_wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}')
# "drumseg run: settled after T s (S steps, KE ... J per grain, 1m23s)"
settle=$(grep -E 'settled after|settle time limit' "$work/spin.log" | sed -E 's/.*, ([0-9hms]+)\)$/\1/' |
  awk '{s=$0; t=0; if (match(s,/[0-9]+h/)) t+=3600*substr(s,RSTART,RLENGTH-1); if (match(s,/[0-9]+m/)) t+=60*substr(s,RSTART,RLENGTH-1);
        if (match(s,/[0-9]+s/)) t+=substr(s,RSTART,RLENGTH-1); print t}')
grep -E 'settled after|settle time limit' "$work/spin.log"
echo "settle,2,0,,$settle,,$commit,$(date -u +%FT%TZ),$machine" | tee -a "$out"
echo "spinup,2,0.25,,$spin_wall,,$commit,$(date -u +%FT%TZ),$machine" | tee -a "$out"
until=$(awk -v r="$rotations" 'BEGIN{printf "%.2f", 0.25 + r}')
for rep in $(seq "$reps"); do
  cp "$work/spun.h5" "$work/r.h5"
  cp "$work/spun.h5.ckpt" "$work/r.h5.ckpt"
  line=$("$drumseg" run "$scene" -o "$work/r.h5" --resume --threads 2 --set time.rotations="$until" 2>&1 | tail -n 1)
  read -r nsteps wall rate < <(echo "$line" | sed -E 's/.*: [0-9]+ grains, ([0-9]+) steps in ([0-9.e+-]+) s: ([0-9.e+-]+) p-steps.*/\1 \2 \3/')
  echo "rotation,2,$rotations,$nsteps,$wall,$rate,$commit,$(date -u +%FT%TZ),$machine" | tee -a "$out"
done
grep ",$commit," "$out" | awk -F, '$1 == "rotation" { print $5 / $3 }' | tail -n "$reps" | sort -g |
  awk -v s="$settle" -v n="$target" '{a[NR] = $1} END {m = NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
    printf "run C on 2 threads: median %.1f s per rotation (min %.1f, max %.1f); settle %.0f s; %d rotations: %.1f h (range %.1f-%.1f h)\n",
      m, a[1], a[NR], s, n, (s + n * m) / 3600, (s + n * a[1]) / 3600, (s + n * a[NR]) / 3600 }'
