#!/usr/bin/env bash
# Steady-rotation statistics of drumseg and LIGGGHTS on one scene: examples/demo.toml's drum
# cross-section (radius 4.8 cm, run C's friction) shortened to 7.5 cm (950 grains, 16 slices), so
# that a few rotations of both codes take minutes; contact.tangential = "explicit" (LIGGGHTS's
# no-history law). drumseg pours and settles the bed; both codes rotate that state SPIN + ROT
# rotations (defaults 1 + 3) and record it every 2,500 steps (0.05 rotation); the frames after
# SPIN give the bed's centre-of-mass angle, the dynamic angle of repose (mean over slices of the
# principal-axis inclination) and the translational kinetic energy, with their spread (standard
# deviation over frames), all computed by one script (peers.py stats, drumseg's observer
# definitions) from drumseg's snapshots and LIGGGHTS's dumps. Writes bench/results/statistics.csv.
# LIGGGHTS runs on RANKS ranks (default 1: on a loaded machine two MPI ranks wait on each other).
#   bench/peers/statistics.sh [ROT] [SPIN]     (needs a build: scripts/build.sh)
source "$(dirname "$0")/common.sh"
rot_measured=${1:-3}
rot_spin=${2:-1}
every=2500
work=$(mktemp -d /tmp/peers-statistics.XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=$root/examples/demo.toml
law=(--set contact.tangential=explicit --set drum.length=0.075 --set grains.n_small=844 --set grains.n_large=106
  --set output.slices=16)
"$drumseg" run "$scene" -o "$work/settled.h5" --threads 2 "${law[@]}" --set time.rotations=0 2>"$work/settle.log"
prepare "$work" "$scene" "$work/settled.h5" "${law[@]}"
sample=$(rot "$work/state.json" $every)
first=$(python3 -c "print(round($rot_spin / $sample))")
frames=$(python3 -c "print(round(($rot_spin + $rot_measured) / $sample))")
nsteps=$((frames * every))
"$drumseg" run "$scene" -o "$work/d.h5" --threads 2 "${law[@]}" --set initial.from="$work/state.data" \
  --set output.sample_interval="$sample" --set output.snapshot_interval="$sample" \
  --set output.checkpoint_interval=1000 --set time.rotations="$(rot "$work/state.json" $nsteps)" 2>"$work/d.log"
mkdir -p "$work/drumseg" "$work/liggghts"
for k in $(seq "$first" "$frames"); do
  "$drumseg" export-state "$work/d.h5" "$work/drumseg/$(printf %05d "$k").data" --snapshot "$k" >/dev/null
done
echo "dump frames all custom $every dump/frame.*.txt id type radius x y z vx vy vz" > "$work/dump.in"
mkdir -p "$work/dump"
run_liggghts "$work" "${RANKS:-1}" "$nsteps" $every "$work/liggghts.log" dump.in
for k in $(seq "$first" "$frames"); do mv "$work/dump/frame.$((k * every)).txt" "$work/liggghts/"; done
slices=$(python3 "$peers/peers.py" scene "$work/state.json" slices)
length=$(python3 "$peers/peers.py" scene "$work/state.json" drum_length)
rate=$(python3 "$peers/peers.py" scene "$work/state.json" rotation_rate)
rho=$(python3 "$peers/peers.py" scene "$work/state.json" density)
out=$root/bench/results/statistics.csv
{
  echo "# bench/peers/statistics.sh $rot_measured $rot_spin; $(date -u +%FT%TZ); drumseg commit $commit; liggghts $v_liggghts; $machine; examples/demo.toml at l = 0.075 m (950 grains), explicit tangential, frames $first..$frames every $every steps"
  echo "code,measure,frames,mean,std"
  python3 "$peers/peers.py" stats drumseg "$work/drumseg" "$slices" "$length" "$rate" "$rho"
  python3 "$peers/peers.py" stats liggghts "$work/liggghts" "$slices" "$length" "$rate" "$rho"
} > "$out"
cat "$out"
