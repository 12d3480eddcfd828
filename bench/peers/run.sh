#!/usr/bin/env bash
# drumseg, LAMMPS and LIGGGHTS side by side on the run B/C drum (examples/run_c.toml: 13,050
# grains, run C's friction, rotating caps), all three from one state and with one law:
# drumseg pours, settles and spins the drum up (0.5 rotation), exports the state, and each code
# then rotates it NSTEPS steps, contact.tangential = "explicit" (the peers' no-history laws, README.md).
# The runs alternate (per repetition: 1 thread / rank for each code, then 2), REPS repetitions.
# Timed: drumseg's rotation phase (frames every 1,000 steps and the closing checkpoint included),
# the peers' "Loop time" (thermo every 1,000 steps); start-up and reading excluded for all three.
# Writes bench/results/peers.csv (one row per run; commit, machine and versions in the first line)
# and bench/results/peers.png (median particle-steps per second).
#   bench/peers/run.sh [--quick]     --quick: 1,000 steps per run (minutes), writes peers_quick.*
#   bench/peers/run.sh --plot CSV PNG   redraws the chart of a CSV
# Environment: REPS (default 3), NSTEPS (default 20,000; a multiple of 1,000), SPUN (common.sh).
source "$(dirname "$0")/common.sh"
if [ "${1:-}" = --plot ]; then plot_peers "$2" "$3"; exit; fi
name=peers
nsteps=${NSTEPS:-20000}
if [ "${1:-}" = --quick ]; then name=peers_quick; nsteps=${NSTEPS:-1000}; fi
reps=${REPS:-3}
work=$(mktemp -d /tmp/peers-run.XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=$root/examples/run_c.toml
law=(--set contact.tangential=explicit)
quiet=(--set output.snapshot_interval=1000 --set output.checkpoint_interval=1000)
spin_up "$work/spun.h5" "$scene" 0.5 "${law[@]}"
prepare "$work" "$scene" "$work/spun.h5" "${law[@]}"
grains=$(python3 "$peers/peers.py" scene "$work/state.json" grains)
frame=$(rot "$work/state.json" 1000)
length=$(rot "$work/state.json" "$nsteps")

csv=$root/bench/results/$name.csv
echo "# bench/peers/run.sh ${1:-}; $(date -u +%FT%TZ); drumseg commit $commit; lammps $v_lammps; liggghts $v_liggghts; $machine" > "$csv"
echo "code,threads,grains,steps,wall_s,psteps_per_s" >> "$csv"
row() {  # code threads wall
  awk -v c="$1" -v t="$2" -v n="$grains" -v s="$nsteps" -v w="$3" 'BEGIN {printf "%s,%d,%d,%d,%.4f,%.4g\n", c, t, n, s, w, n*s/w}' |
    tee -a "$csv"
}
for rep in $(seq "$reps"); do
  for t in 1 2; do
    rm -f "$work/d.h5"*
    "$drumseg" run "$scene" -o "$work/d.h5" --threads "$t" "${law[@]}" "${quiet[@]}" --set initial.from="$work/state.data" \
      --set output.sample_interval="$frame" --set time.rotations="$length" 2>"$work/d.log"
    wall=$(sed -nE 's/.* grains, ([0-9]+) steps in ([0-9.e+-]+) s: .*/\1 \2/p' "$work/d.log")
    [ "${wall%% *}" = "$nsteps" ] || { echo "run.sh: drumseg ran ${wall%% *} steps, not $nsteps" >&2; exit 1; }
    row drumseg "$t" "${wall#* }"
    run_lammps "$work" "$t" "$nsteps" 1000 "$work/lammps.log"
    row lammps "$t" "$(python3 "$peers/peers.py" loop "$work/lammps.log")"
    run_liggghts "$work" "$t" "$nsteps" 1000 "$work/liggghts.log"
    row liggghts "$t" "$(python3 "$peers/peers.py" loop "$work/liggghts.log")"
  done
done

plot_peers "$csv" "$root/bench/results/$name.png"
echo "wrote $csv and bench/results/$name.png"
