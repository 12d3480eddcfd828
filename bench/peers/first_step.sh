#!/usr/bin/env bash
# One step of drumseg against one of LAMMPS, grain by grain, from one spun-up state of the run C drum
# (SCENE=FILE for another; LAW=spring (default) or explicit): each grain's velocity after the step,
# grouped by the walls it touches. Then the cylinder grain that differs most, alone, twice: where it
# is, and moved onto the low cap as deep as it was into the cylinder (a flat wall), each with the drum
# turning at 1e-6 of a turn per second, so that the walls' velocity, which LAMMPS's rotating region
# takes as zero at its first step, plays no part. Writes nothing to bench/results; prints its findings.
#   bench/peers/first_step.sh [SPIN]      (SPUN=RUN.h5 takes a spun-up run, as trajectory.sh does)
source "$(dirname "$0")/common.sh"
spin=${1:-0.5}
work=$(mktemp -d /tmp/peers-first-step.XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=${SCENE:-$root/examples/run_c.toml}
law=(--set contact.tangential="${LAW:-spring}")
case ${LAW:-spring} in explicit | spring) ;; *) echo "first_step.sh: LAW must be explicit or spring" >&2; exit 2 ;; esac
spin_up "$work/spun.h5" "$scene" "$spin" "${law[@]}"
prepare "$work" "$scene" "$work/spun.h5" "${law[@]}"
R=$(python3 "$peers/peers.py" scene "$work/state.json" drum_radius)
L=$(python3 "$peers/peers.py" scene "$work/state.json" drum_length)
# one_step DIR DATA RATE [--set ...]: each code one step from DATA, the drum turning at RATE turns a
# second; DIR/d.data (drumseg's state after it) and DIR/l.dump (LAMMPS's).
one_step() {
  local dir=$1 data=$2 rate=$3
  shift 3
  set -- --set drum.rotation_rate="$rate" "$@"
  mkdir -p "$dir"
  "$drumseg" contacts "$scene" "${law[@]}" "$@" --json > "$dir/contacts.json"
  python3 "$peers/peers.py" coeffs "$dir/contacts.json" "$work/state.json" "$dir"
  sed -i "s/^variable omega string .*/variable omega string $(python3 -c "import math; print(repr(2 * math.pi * $rate))")/" \
    "$dir/coeffs_lammps.in"
  local one
  one=$(python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt'] * $rate))" "$dir/contacts.json")
  "$drumseg" run "$scene" -o "$dir/d.h5" --threads 1 "${law[@]}" "$@" --set initial.from="$data" \
    --set time.rotations="$one" --set output.sample_interval="$one" --set output.snapshot_interval="$one" \
    --set output.checkpoint_interval="$one" 2>"$dir/d.log"
  "$drumseg" export-state "$dir/d.h5" "$dir/d.data" >/dev/null
  printf 'dump d all custom 1 %s id type radius x y z vx vy vz omegax omegay omegaz\ndump_modify d format float %%.17g sort id\n' \
    "$dir/l.dump" > "$dir/dump.in"
  lmp -echo none -screen none -log "$dir/l.log" -var data "$data" -var coeffs "$dir/coeffs_lammps.in" -var nsteps 1 \
    -var every 1 -var dumpcmd "$dir/dump.in" -in "$peers/drum_lammps.in" >/dev/null
}
echo "all grains, one step from the spun-up state (${LAW:-spring} law, $(basename "$scene")):"
one_step "$work/all" "$work/state.data" "$(python3 "$peers/peers.py" scene "$work/state.json" rotation_rate)"
report=$(python3 "$peers/peers.py" first-step "$work/all/d.data" "$work/all/l.dump" "$R" "$L")
echo "$report"
atom=${ATOM:-$(awk '/^worst cylinder grain/ {print $5}' <<<"$report" | tr -d ,)}
for place in cylinder cap; do
  python3 "$peers/peers.py" one-grain "$work/state.data" "$atom" "$work/one_$place.data" "$place"
  one_step "$work/$place" "$work/one_$place.data" 1e-6 --set grains.n_small=1 --set grains.n_large=1
  echo "atom $atom alone, on the $place, the drum nearly at rest:"
  python3 "$peers/peers.py" first-step "$work/$place/d.data" "$work/$place/l.dump" "$R" "$L" | grep -v '^worst'
done
