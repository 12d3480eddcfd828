#!/usr/bin/env bash
# drumseg against LIGGGHTS 3.8 (Debian package `liggghts`) on the paper's run B/C drum, in steady
# rotation, interleaved in one run: REPS x (LIGGGHTS 1 rank, drumseg run_b and run_c on 1 thread,
# LIGGGHTS 2 ranks, drumseg on 2 threads). LIGGGHTS uses the working input of ../shared/peers
# (13,050 grains, run C friction, rotating caps, its own random packing, spun up 1 s); drumseg
# pours and settles its own packing and spins it up half a rotation. Each timed run is 20,000
# steps (LIGGGHTS after a 500-step warm-up; its "Loop time"; drumseg's rotation-phase wall time,
# frames every 0.05 rotation included). Writes bench/results/liggghts_quick.csv.
#   bench/peers/liggghts_quick.sh [REPS]        (needs scripts/build.sh; installs liggghts)
set -euo pipefail
cd "$(dirname "$0")/../.."
reps=${1:-3}
root=$(pwd)
peers_src=${PEERS:-$root/../shared/peers}
drumseg=$root/build/apps/drumseg
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v liggghts >/dev/null && command -v mpirun >/dev/null ||
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts openmpi-bin python3; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1

cp -r "$peers_src" "$work/peers" && chmod -R u+w "$work/peers"
cd "$work/peers"
python3 params.py >/dev/null && python3 write_coeffs.py >/dev/null
python3 gen_init.py BC 0.40 1450 1 >/dev/null && python3 gen_caps.py 0.40 cap_BC
lig_args=(-echo none -var run C -var L 0.40 -var cap cap_BC -in drum_liggghts.in)
liggghts "${lig_args[@]}" -var data init_BC_liggghts.data -var rot 0 -var nwarm 0 -var nsteps 25000 \
  -var out settled.data -log settle.log >/dev/null
mpirun -np 2 --bind-to core liggghts "${lig_args[@]}" -var data settled.data -var rot 1 -var nwarm 0 \
  -var nsteps 25000 -var out spun.data -log spin.log >/dev/null

common=(--set output.sample_interval=0.05 --set output.snapshot_interval=100 --set output.checkpoint_interval=100)
for scene in run_b run_c; do
  "$drumseg" run "$root/examples/$scene.toml" -o "$work/$scene.h5" --threads 2 --set time.rotations=0.5 "${common[@]}" 2>/dev/null
done

out=$root/bench/results/liggghts_quick.csv
commit=$(git -C "$root" rev-parse --short=12 HEAD)
echo "code,scene,threads,grains,steps,wall_s,psteps_per_s,commit" > "$out"
liggghts_run() {
  local np=$1 launcher=()
  [ "$np" = 1 ] || launcher=(mpirun -np "$np" --bind-to core)
  "${launcher[@]}" liggghts "${lig_args[@]}" -var data spun.data -var rot 1 -var nwarm 500 -var nsteps 20000 \
    -var out last.data -log timed.log >/dev/null
  local loop
  loop=$(grep '^Loop time' timed.log | tail -n 1 | awk '{print $4}')
  echo "liggghts,BC,$np,13050,20000,$loop,$(awk -v t="$loop" 'BEGIN{printf "%.4g", 13050*20000/t}'),$commit" >> "$out"
}
drumseg_run() {
  local scene=$1 threads=$2
  cp "$work/$scene.h5" "$work/r.h5" && cp "$work/$scene.h5.ckpt" "$work/r.h5.ckpt"
  "$drumseg" run "$root/examples/$scene.toml" -o "$work/r.h5" --resume --threads "$threads" \
    --set time.rotations=0.9 "${common[@]}" 2>&1 | tail -n 1 |
    sed -E "s/.*: ([0-9]+) grains, ([0-9]+) steps in ([0-9.e+-]+) s: ([0-9.e+-]+) p-steps.*/drumseg,$scene,$threads,\1,\2,\3,\4,$commit/" >> "$out"
}
for rep in $(seq "$reps"); do
  liggghts_run 1; drumseg_run run_b 1; drumseg_run run_c 1
  liggghts_run 2; drumseg_run run_b 2; drumseg_run run_c 2
done
echo "medians (p-steps/s):"
for key in "liggghts,BC,1" "liggghts,BC,2" "drumseg,run_b,1" "drumseg,run_b,2" "drumseg,run_c,1" "drumseg,run_c,2"; do
  grep "^$key," "$out" | cut -d, -f7 | sort -g | awk -v k="$key" '{a[NR]=$1} END {print "  " k ": " a[int((NR+1)/2)]}'
done
