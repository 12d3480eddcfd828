#!/usr/bin/env bash
# Speed vs accuracy of the DEM time step: bench/dt_accuracy.sh [SEEDS] [ROTATIONS] [MODE]
# (defaults: "1" and 4). MODE: none = a fresh CSV and the whole sweep per seed; --add-seeds =
# append the short sweep (1/10 and 1/30, both tangential laws: the spread over seeds) of SEEDS;
# --report-only = keep the CSV. Every mode then reruns the quick failure demonstration and
# redraws the chart. Builds drumseg and bench/dt_accuracy, then writes
#   bench/results/dt_accuracy.csv          one row per measurement (bench/dt_accuracy.cpp says what)
#   bench/results/dt_accuracy_failure.txt  the engine refusing an unstable dt, and the guard's exit 3
#   bench/results/dt_accuracy.png          errors and drum observables vs 1/dt_fraction, p-steps/s
# The drum cases of one seed rotate the same poured state of examples/demo.toml; their order
# alternates fine and coarse steps so that a slow period of the shared machine does not fall on
# one end of the sweep. Needs Debian's gnuplot-nox (installed if missing and run as root).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-1}
rotations=${2:-4}
scene=examples/demo.toml
fractions="1/10 1/15 1/20 1/30 1/40 1/60"
# Beyond the range, towards the stability limit (dt / dt_limit = 0.054 at 1/30).
coarse="1/2 1/3 1/5"
mode=${3:-}
[ -d build ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j2 --target drumseg dt_accuracy >/dev/null
if ! command -v gnuplot >/dev/null; then
  if [ "$(id -u)" = 0 ]; then apt-get install -y --no-install-recommends gnuplot-nox >/dev/null; else
    echo "dt_accuracy.sh: gnuplot is missing: apt-get install gnuplot-nox" >&2; exit 2; fi
fi
bin=build/bench/dt_accuracy
drumseg=build/apps/drumseg
out=bench/results/dt_accuracy.csv
source bench/stamp.sh
commit=$(bench_commit dem apps bench/dt_accuracy.cpp)
machine=$(bench_machine)
stamp() { while IFS= read -r line; do echo "$line,$commit,$(date -u +%FT%TZ),$machine"; done; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -z "$mode" ]; then
echo "$("$bin" header),commit,date,machine" > "$out"
# shellcheck disable=SC2086
"$bin" restitution "$scene" $coarse $fractions | stamp | tee -a "$out"
for seed in $seeds; do
  # shellcheck disable=SC2086
  "$bin" energy "$seed" 2.0 $fractions | stamp | tee -a "$out"
done

# Drum cases, interleaved: both tangential laws at each dt, coarse and fine alternating; the
# neighbour skin (2 mm default, at most 2 R_S) at the paper's dt on the first seed only.
order="1/30 1/10 1/60 1/15 1/40 1/20 1/5 1/3 1/2"
first=1
fi
if [ "$mode" = --add-seeds ]; then order="1/10 1/30"; first=0; fi
if [ "$mode" != --report-only ]; then
for seed in $seeds; do
  cases=()
  for f in $order; do cases+=("$f:implicit:2" "$f:explicit:2"); done
  if [ "$first" = 1 ]; then for skin in 2 0.5 3 1 4.8 2; do cases+=("1/30:implicit:$skin:0.5"); done; fi
  first=0
  "$bin" drum "$scene" "$seed" "$rotations" 1 "${cases[@]}" | stamp | tee -a "$out"
done
fi

# What the engine does beyond the stability limit: refuse, or with allow_unstable run into the guard.
fail=bench/results/dt_accuracy_failure.txt
{
  echo "# bench/dt_accuracy.sh at $commit, $(date -u +%FT%TZ)"
  "$drumseg" contacts "$scene" --set time.dt_fraction=0.7 | grep -E '^dt ='
  for extra in "" "--set time.allow_unstable=true"; do
    echo "\$ drumseg run $scene --set time.dt_fraction=0.7 $extra"
    # shellcheck disable=SC2086
    set +e; "$drumseg" run "$scene" -o "$work/u.h5" --overwrite --threads 1 --set time.dt_fraction=0.7 $extra \
      --set time.rotations=1 2>&1 | grep -v '^settling:' | tail -n 2; rc=${PIPESTATUS[0]}; set -e
    echo "exit $rc"
  done
} > "$fail"
cat "$fail"

# Chart: medians would hide the seeds' spread, so the drum panels show the mean and min-max.
agg="$work/agg.dat"
awk -F, 'NR > 1 && $1 == "drum" && $5 == 0.002 && $19 == "ok" {
    k = $3 " " $4; n[k]++; a[k] += $16; r[k] += $17; p[k] += $22; w[k] += $21 / $24
    if (!(k in amin) || $16 < amin[k]) amin[k] = $16; if (!(k in amax) || $16 > amax[k]) amax[k] = $16
    if (!(k in rmin) || $17 < rmin[k]) rmin[k] = $17; if (!(k in rmax) || $17 > rmax[k]) rmax[k] = $17 }
  END { for (k in n) { split(k, q, " "); print 1 / q[1], q[2], a[k] / n[k], amin[k], amax[k], r[k] / n[k], rmin[k], rmax[k], p[k] / n[k], w[k] / n[k] } }' \
  "$out" | sort -k2,2 -k1,1g > "$agg"
awk -F, 'NR > 1 && $1 == "restitution" { print 1 / $3, $9, $10, $11, $12, $13 }' "$out" | sort -g > "$work/e.dat"
awk -F, 'NR > 1 && $1 == "energy" { d = $14 < 0 ? -$14 : $14; print 1 / $3, d, $15, $2 }' "$out" | sort -g > "$work/en.dat"
grep ' implicit ' "$agg" > "$work/imp.dat" || true
grep ' explicit ' "$agg" > "$work/exp.dat" || true
all_seeds=$(awk -F, 'NR > 1 && $1 == "drum" { print $2 }' "$out" | sort -un | tr '\n' ' ' | sed 's/ $//')
gnuplot <<EOF
set terminal pngcairo size 1400,1000 font ",11" noenhanced
set output "bench/results/dt_accuracy.png"
set multiplot layout 2,2 title "DEM time step: accuracy and speed (demo drum, $rotations rotations, drum seeds $all_seeds; $commit)"
set logscale x
set xlabel "1 / time.dt_fraction  (dt = t_c,min x fraction)"
set key top right
set xrange [1.7:70]
set x2range [1.7:70]
set title "|e_sim - e| / e per pair (head-on, 0.2 m/s); energy error (elastic drum, 2 s)"
set logscale y
set format y "%.0e"
set ylabel "relative error"
plot "$work/e.dat" u 1:(abs(\$2)) w lp t "SS", "" u 1:(abs(\$3)) w lp t "SL", "" u 1:(abs(\$4)) w lp t "LL", \
     "" u 1:(abs(\$5)) w lp t "SW", "" u 1:(abs(\$6)) w lp t "LW", \
     "$work/en.dat" u 1:2 w p pt 7 ps 1.3 t "|energy drift|", "" u 1:3 w p pt 9 ps 1.3 t "max |E-E0|/E0"
unset logscale y
set format y "%g"
set title "angle of repose, last rotation (min-max where several seeds)"
set ylabel "angle [deg]"
plot "$work/imp.dat" u 1:3:4:5 w yerrorlines t "implicit tangential", "$work/exp.dat" u 1:3:4:5 w yerrorlines t "explicit tangential"
set title "RSI at the end (min-max where several seeds)"
set ylabel "RSI"
plot "$work/imp.dat" u 1:6:7:8 w yerrorlines t "implicit tangential", "$work/exp.dat" u 1:6:7:8 w yerrorlines t "explicit tangential", \
     -0.05 w l dt 2 lc rgb "gray" t "mixed bed (about -0.05)"
set title "speed of the drum runs (1 thread, observation included)"
set ylabel "p-steps/s"
set format y "%.1e"
set y2label "wall seconds per rotation"
set y2tics
set logscale y2
set key top left
plot "$work/imp.dat" u 1:9 w lp t "p-steps/s, implicit", "$work/exp.dat" u 1:9 w lp t "p-steps/s, explicit", \
     "$work/imp.dat" u 1:10 axes x1y2 w lp dt 2 t "s per rotation, implicit", "$work/exp.dat" u 1:10 axes x1y2 w lp dt 2 t "s per rotation, explicit"
unset multiplot
EOF
echo "wrote $out, $fail and bench/results/dt_accuracy.png"
