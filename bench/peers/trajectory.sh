#!/usr/bin/env bash
# Short-time cross-check of drumseg against LAMMPS: from one spun-up drumseg state of the run C
# drum (13,050 grains; SCENE=FILE for another scene; contact.tangential = "explicit", the law
# LAMMPS's hooke + linear_nohistory evaluates), both codes rotate NSTEPS steps (default 3,000);
# the total translational kinetic energy every 100 steps goes to bench/results/trajectory.csv,
# with its relative difference, and a PNG of both curves and the difference. drumseg pours, settles and spins the drum up for
# SPIN rotations (default 0.5) first. LAW=spring: the spring law instead (contact.tangential = "spring",
# LAMMPS's hooke + linear_history, walls alike), both codes from the state with no springs stretched;
# its results go to bench/results/trajectory_spring.csv and .png.
# The chaos floor: PERTURBED (default 4) more drumseg runs start from the same state with one grain
# (atoms 1, 2, ...) moved by 1 nm in x. How far they end from the unmoved run is how close two
# trajectories of one law can stay over NSTEPS steps; the CSV has their range beside LAMMPS's.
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
set multiplot layout 2,1 title "drumseg vs LAMMPS, ${LAW:-explicit} tangential law, from one spun-up state\n$(head -n 1 "$1" | cut -c3- | sed "s/; commit/\\\\ncommit/")" font ",9"
set ylabel "translational KE (J)"
set key top left
plot "$1" using 2:3 with lines lw 2 title "drumseg", "" using 2:4 with points pt 7 ps 0.6 title "LAMMPS"
set xlabel "time since the common state (s)"
set ylabel "relative KE difference"
set format y "%.1e"
set key top left
plot "$1" using 2:6:7 with filledcurves fs transparent solid 0.3 lc rgb "gray40" title "drumseg, one grain moved 1 nm, against drumseg", \
     "" using 2:5 with linespoints pt 7 ps 0.5 title "(drumseg - LAMMPS) / LAMMPS"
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
law=(--set contact.tangential="${LAW:-explicit}")
case ${LAW:-explicit} in explicit | spring) ;; *) echo "trajectory.sh: LAW must be explicit or spring" >&2; exit 2 ;; esac
quiet=(--set output.snapshot_interval=1000 --set output.checkpoint_interval=1000)
spin_up "$work/spun.h5" "$scene" "$spin" "${law[@]}"
prepare "$work" "$scene" "$work/spun.h5" "${law[@]}"
grains=$(python3 "$peers/peers.py" scene "$work/state.json" grains)
scene_name=$(basename "$scene")
"$drumseg" run "$scene" -o "$work/d.h5" --threads 1 "${law[@]}" "${quiet[@]}" --set initial.from="$work/state.data" \
  --set output.sample_interval="$(rot "$work/state.json" $every)" --set time.rotations="$(rot "$work/state.json" "$nsteps")" \
  2>"$work/d.log"
# ke RUN.h5: the run's translational KE series, one value a line.
ke() { h5dump -m %.17g -y -w 1 -d /series/kinetic_translational "$1" | awk '/DATA/{d=1; next} d && /^ *[-0-9]/{gsub(",",""); print $1}'; }
ke "$work/d.h5" > "$work/ke_drumseg"
perturbed=${PERTURBED:-4}
for c in $(seq "$perturbed"); do
  python3 "$peers/peers.py" perturb "$work/state.data" "$work/state_p$c.data" "$c" 1e-9
  "$drumseg" run "$scene" -o "$work/p$c.h5" --threads 1 "${law[@]}" "${quiet[@]}" --set initial.from="$work/state_p$c.data" \
    --set output.sample_interval="$(rot "$work/state.json" $every)" --set time.rotations="$(rot "$work/state.json" "$nsteps")" \
    2>"$work/p$c.log"
  ke "$work/p$c.h5" > "$work/ke_p$c"
done
run_lammps "$work" 1 "$nsteps" "$every" "$work/lammps.log"
python3 "$peers/peers.py" thermo "$work/lammps.log" > "$work/ke_lammps"
name=trajectory${SCENE:+_$(basename "$SCENE" .toml)}${LAW:+_$LAW}
out=$root/bench/results/$name.csv
{
  echo "# SCENE=$(basename "$scene") LAW=${LAW:-explicit} PERTURBED=$perturbed bench/peers/trajectory.sh $nsteps $spin; $grains grains; $(date -u +%FT%TZ); commit $commit; $machine; lammps $v_lammps"
  echo "step,time_s,ke_drumseg_J,ke_lammps_J,rel_diff,perturbed_min_rel,perturbed_max_rel"
  # rel_diff: LAMMPS against drumseg; perturbed_*: the moved-grain runs against the unmoved one.
  python3 - "$(python3 "$peers/peers.py" scene "$work/state.json" dt)" "$work/ke_drumseg" "$work/ke_lammps" \
    "$work"/ke_p* "$every" <<'EOF'
import sys
dt = float(sys.argv[1])
base = [float(l) for l in open(sys.argv[2])]
lammps = [tuple(float(v) for v in l.split()) for l in open(sys.argv[3])]
copies = [[float(l) for l in open(f)] for f in sys.argv[4:-1]]
if len(lammps) != len(base) or any(len(c) != len(base) for c in copies):
    sys.exit("trajectory.sh: the runs' frames do not pair up")
every = int(sys.argv[-1])
for k, (ke, (_, ke_l)) in enumerate(zip(base, lammps)):
    step = k * every  # LAMMPS counts its steps from `every` (bench/peers/drum_lammps.in)
    rel = [(c[k] - ke) / ke for c in copies] or [0.0]
    print("%d,%.6g,%.10g,%.10g,%.4e,%.4e,%.4e" % (step, step * dt, ke, ke_l, (ke - ke_l) / ke_l, min(rel), max(rel)))
EOF
} > "$out"
[ "$(grep -c '^[0-9]' "$out")" = $((nsteps / every + 1)) ] || { echo "trajectory.sh: frames of the two codes do not pair up" >&2; exit 1; }
awk -F, -v p="$perturbed" '/^[0-9]/{d=$5<0?-$5:$5; if(d>m)m=d; for(i=6;i<=7;i++){e=$i<0?-$i:$i; if(e>c)c=e}}
  END {printf "max |relative difference| of the translational KE over the run: %.3g %% against LAMMPS, %.3g %% between drumseg runs one grain 1 nm apart (%d)\n", 100*m, 100*c, p}' "$out"
plot_trajectory "$out" "$root/bench/results/$name.png"
echo "wrote $out and bench/results/$name.png"
