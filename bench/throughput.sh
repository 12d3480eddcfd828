#!/usr/bin/env bash
# drumseg's DEM throughput in steady rotation: particle-steps per second on 1 and 2 threads.
#   bench/throughput.sh [SCENE] [REPS] [STEPS]     (defaults: examples/run_b.toml 3 20000)
# Pours and settles the scene, rotates it half a turn (the spun-up state), then times REPS
# resumed runs of about STEPS steps each per thread count, alternating 1 and 2 threads, from
# the same checkpoint. Appends one row per run to bench/results/throughput.csv and prints the
# medians. Needs a build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-examples/run_b.toml}
reps=${2:-3}
steps=${3:-20000}
drumseg=build/apps/drumseg
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=bench/results/throughput.csv
source bench/stamp.sh
commit=$(bench_commit)
machine=$(bench_machine)
[ -f "$out" ] || echo "code,scene,threads,grains,steps,wall_s,psteps_per_s,commit,date,machine" > "$out"

# Rotations are whole sample intervals: sample every 0.05 rotation (~2,500 steps), a frame
# cost the timing includes, as a real run pays it.
common=(--set output.sample_interval=0.05 --set output.snapshot_interval=100 --set output.checkpoint_interval=100)
"$drumseg" run "$scene" -o "$work/spun.h5" --threads 2 --set time.rotations=0.5 "${common[@]}" 2>"$work/spin.log"
spr=$(awk '/dt = /{for(i=1;i<=NF;i++) if($i=="dt") {print 1/(0.5*$(i+2)); exit}}' "$work/spin.log")
extra=$(awk -v s="$steps" -v spr="$spr" 'BEGIN{r=s/spr; printf "%.2f", int(r/0.05+0.5)*0.05}')
until=$(awk -v e="$extra" 'BEGIN{printf "%.2f", 0.5+e}')
for rep in $(seq "$reps"); do
  for t in 1 2; do
    cp "$work/spun.h5" "$work/r.h5"
    cp "$work/spun.h5.ckpt" "$work/r.h5.ckpt"
    line=$("$drumseg" run "$scene" -o "$work/r.h5" --resume --threads "$t" --set time.rotations="$until" "${common[@]}" 2>&1 | tail -n 1)
    # "drumseg run: N grains, S steps in W s: R p-steps/s; wrote ..."
    read -r grains nsteps wall rate < <(echo "$line" | sed -E 's/.*: ([0-9]+) grains, ([0-9]+) steps in ([0-9.e+-]+) s: ([0-9.e+-]+) p-steps.*/\1 \2 \3 \4/')
    echo "drumseg,$scene,$t,$grains,$nsteps,$wall,$rate,$commit,$(date -u +%FT%TZ),$machine" | tee -a "$out"
  done
done
echo "medians (p-steps/s) for $scene at $commit:"
for t in 1 2; do
  grep "^drumseg,$scene,$t,.*,$commit," "$out" | tail -n "$reps" | cut -d, -f7 | sort -g | awk -v t="$t" '{a[NR]=$1} END {print "  threads " t ": " a[int((NR+1)/2)]}'
done
