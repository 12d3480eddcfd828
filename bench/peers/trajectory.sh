#!/usr/bin/env bash
# Short-time cross-check of drumseg against LAMMPS: from one spun-up drumseg state of the run C
# drum (13,050 grains; SCENE=FILE for another scene; contact.tangential = "explicit", the law
# LAMMPS's hooke + linear_nohistory evaluates), both codes rotate NSTEPS steps (default 3,000);
# the total translational kinetic energy every 100 steps goes to bench/results/trajectory.csv,
# with its relative difference, and a PNG of both curves and the difference. drumseg pours, settles and spins the drum up for
# SPIN rotations (default 0.5) first.
#   bench/peers/trajectory.sh [NSTEPS] [SPIN]      (needs a build: scripts/build.sh)
#   bench/peers/trajectory.sh --plot CSV PNG       (redraws the figure of a CSV)
source "$(dirname "$0")/common.sh"
# plot_trajectory CSV PNG: both KE curves and their relative difference; the CSV's first line
# (command, scene, date, commit, machine, version) is the caption.
plot_trajectory() {
  gnuplot <<GP
set terminal pngcairo size 900,600 font ",10" noenhanced
set output "$2"
set datafile separator ","
set multiplot layout 2,1 title "drumseg vs LAMMPS, explicit tangential law, from one spun-up state\n$(head -n 1 "$1" | cut -c3- | sed "s/; commit/\\\\ncommit/")" font ",9"
set ylabel "translational KE (J)"
set key top left
plot "$1" using 2:3 with lines lw 2 title "drumseg", "" using 2:4 with points pt 7 ps 0.6 title "LAMMPS"
set xlabel "time since the common state (s)"
set ylabel "(KE_drumseg - KE_LAMMPS) / KE_LAMMPS"
set format y "%.1e"
unset key
plot "$1" using 2:5 with linespoints pt 7 ps 0.5
unset multiplot
GP
}
if [ "${1:-}" = --plot ]; then plot_trajectory "$2" "$3"; exit; fi
nsteps=${1:-3000}
spin=${2:-0.5}
every=100
work=$(mktemp -d /tmp/peers-trajectory.XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=${SCENE:-$root/examples/run_c.toml}
law=(--set contact.tangential=explicit)
quiet=(--set output.snapshot_interval=1000 --set output.checkpoint_interval=1000)
spin_up "$work/spun.h5" "$scene" "$spin" "${law[@]}"
prepare "$work" "$scene" "$work/spun.h5" "${law[@]}"
grains=$(python3 "$peers/peers.py" scene "$work/state.json" grains)
scene_name=$(basename "$scene")
"$drumseg" run "$scene" -o "$work/d.h5" --threads 1 "${law[@]}" "${quiet[@]}" --set initial.from="$work/state.data" \
  --set output.sample_interval="$(rot "$work/state.json" $every)" --set time.rotations="$(rot "$work/state.json" "$nsteps")" \
  2>"$work/d.log"
h5dump -m %.17g -y -w 1 -d /series/kinetic_translational "$work/d.h5" | awk '/DATA/{d=1; next} d && /^ *[-0-9]/{gsub(",",""); print $1}' \
  > "$work/ke_drumseg"
run_lammps "$work" 1 "$nsteps" "$every" "$work/lammps.log"
python3 "$peers/peers.py" thermo "$work/lammps.log" > "$work/ke_lammps"
name=trajectory${SCENE:+_$(basename "$SCENE" .toml)}
out=$root/bench/results/$name.csv
{
  echo "# SCENE=$(basename "$scene") bench/peers/trajectory.sh $nsteps $spin; $grains grains; $(date -u +%FT%TZ); commit $commit; $machine; lammps $v_lammps"
  echo "step,time_s,ke_drumseg_J,ke_lammps_J,rel_diff"
  paste -d' ' "$work/ke_drumseg" "$work/ke_lammps" | awk -v dt="$(python3 "$peers/peers.py" scene "$work/state.json" dt)" \
    '{printf "%d,%.6g,%.10g,%.10g,%.4e\n", $2, $2*dt, $1, $3, ($1-$3)/$3}'
} > "$out"
[ "$(grep -c '^[0-9]' "$out")" = $((nsteps / every + 1)) ] || { echo "trajectory.sh: frames of the two codes do not pair up" >&2; exit 1; }
awk -F, '/^[0-9]/{d=$5<0?-$5:$5; if(d>m)m=d} END {printf "max |relative difference| of the translational KE over the run: %.3g %%\n", 100*m}' "$out"
plot_trajectory "$out" "$root/bench/results/$name.png"
echo "wrote $out and bench/results/$name.png"
