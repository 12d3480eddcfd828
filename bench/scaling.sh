#!/usr/bin/env bash
# Cost per particle-step vs system size: bench/scaling.sh [REPS] [GRAINS...]
# (defaults: 3 and 2000 6300 20000 63000 200000). The run B/C cross-section (examples/run_b.toml:
# R = 96 mm, 8 small per large at equal volume, 13,050 grains per 0.40 m) with a periodic axis
# whose length grows with N, so the bed's depth and every grain's surroundings stay the same.
# Per N: pour, settle for 0.2 s (the fall over one diameter; the bed's contacts are made) and
# rotate three quarters of a turn (spin-up, its wall time recorded). After a quarter turn the bed was
# still compacting. From 0.75 turn on the flow is periodic: the bed slumps and refills with a period
# of 0.30 turn, in phase for every drum length, and the contacts per grain swing from 0.84 to 1.61
# over it (0.04-turn windows of the 6,300- and 63,000-grain drums agree within 5 %). A grain's force
# cost goes with its contacts, so every size is timed over the same window, one period from 0.75
# turn: timed over max(2000, 5e7/N) steps instead, 2e5 grains (0.04 turn) had had 1.21 contacts a
# grain and 6,300 grains (0.16 turn) 0.90, and the sizes had been compared in different flows. Each
# timed run's contacts per grain and steps per rebuild are recorded, to show the flows agree. Then
# REPS resumed runs over that window on 1 and 2 threads from that checkpoint, each under
# /usr/bin/time -v (peak RSS),
# interleaved over sizes and thread counts so that the machine's slow periods spread evenly.
# In the same repetitions, bench/floor runs on each checkpoint, 1,000 steps from it at every size
# (repeated from the checkpoint on small drums, to 2e8 particle-steps): the floor of the design at that
# size (the force, wall and integration code over exactly the touching pairs) and the engine beside
# it in one process, so that what grows with N in the floor itself is told from what grows in the
# list upkeep. Writes bench/results/scaling.csv (one row per run: kind "timed" for drumseg run,
# "floor" and "floor_engine" for bench/floor, the spin-up's own wall time as "spinup"),
# bench/results/scaling_summary.csv (medians, memory per grain, the floor) and scaling.png.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
shift || true
grains=("$@")
[ ${#grains[@]} -gt 0 ] || grains=(2000 6300 20000 63000 200000)
[ -d build ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j2 --target drumseg floor >/dev/null
for tool in /usr/bin/time gnuplot; do
  command -v "$tool" >/dev/null && continue
  pkg=$([ "$tool" = gnuplot ] && echo gnuplot-nox || echo time)
  if [ "$(id -u)" = 0 ]; then apt-get install -y --no-install-recommends "$pkg" >/dev/null; else
    echo "scaling.sh: $tool is missing: apt-get install $pkg" >&2; exit 2; fi
done
drumseg=build/apps/drumseg
scene=examples/run_b.toml
out=bench/results/scaling.csv
summary=bench/results/scaling_summary.csv
source bench/stamp.sh
commit=$(bench_commit)
machine=$(bench_machine)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "kind,grains,threads,rep,steps,wall_s,psteps_per_s,max_rss_kb,contacts_per_grain,steps_per_rebuild,drum_length_m,omp_wait_policy,commit,date,machine" > "$out"
# OpenMP's spinning barrier collapses when the cores are shared (10x slower on 2 threads with
# other work running): OMP_WAIT_POLICY=passive is then the meaningful setting; it is recorded.
policy=${OMP_WAIT_POLICY:-default}

# Samples every 0.01 rotation (~500 steps): the frame's cost is timed, as a run pays it.
common=(--set drum.axis=periodic --set fill.max_settle_time=0.2 --set output.sample_interval=0.01
        --set output.snapshot_interval=1000 --set output.checkpoint_interval=1000)
spinup=0.75
window=0.30
until=$(awk -v u=$spinup -v w=$window 'BEGIN{print u + w}')
declare -A size length freps
for n in "${grains[@]}"; do
  nl=$(( (n + 4) / 9 )); ns=$(( 8 * nl )); total=$(( ns + nl ))
  length[$total]=$(awk -v t="$total" 'BEGIN{printf "%.6g", 0.40 * t / 13050}')
  size[$total]="--set grains.n_small=$ns --set grains.n_large=$nl --set drum.length=${length[$total]}"
  # shellcheck disable=SC2086
  /usr/bin/time -v -o "$work/spin.time" "$drumseg" run "$scene" -o "$work/s$total.h5" --threads 2 \
    --set time.rotations=$spinup "${common[@]}" ${size[$total]} 2>"$work/spin.log" >/dev/null
  wall=$(awk '/Elapsed \(wall clock\)/{n=split($NF,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$work/spin.time")
  rss=$(awk '/Maximum resident set size/{print $NF}' "$work/spin.time")
  echo "spinup,$total,2,1,,$wall,,$rss,,,${length[$total]},$policy,$commit,$(date -u +%FT%TZ),$machine" | tee -a "$out"
  freps[$total]=$(( 200000000 / (1000 * total) )); [ "${freps[$total]}" -ge 1 ] || freps[$total]=1
done
# Interleaved: every size and thread count once per repetition.
for rep in $(seq "$reps"); do
  for total in "${!size[@]}"; do
    for t in 1 2; do
      cp "$work/s$total.h5" "$work/r.h5"
      cp "$work/s$total.h5.ckpt" "$work/r.h5.ckpt"
      # shellcheck disable=SC2086
      /usr/bin/time -v -o "$work/r.time" "$drumseg" run "$scene" -o "$work/r.h5" --resume --threads "$t" \
        --set time.rotations="$until" "${common[@]}" ${size[$total]} 2>"$work/r.log" >/dev/null
      line=$(grep 'p-steps/s; wrote' "$work/r.log" | tail -n 1)
      # "drumseg run: N grains, S steps in W s: R p-steps/s; wrote ..."
      read -r g nsteps w rate < <(echo "$line" | sed -E 's/.*: ([0-9]+) grains, ([0-9]+) steps in ([0-9.e+-]+) s: ([0-9.e+-]+) p-steps.*/\1 \2 \3 \4/')
      rss=$(awk '/Maximum resident set size/{print $NF}' "$work/r.time")
      # "drumseg run: neighbour list P pairs per grain, rebuilt every S steps (F % of the time); C contacts per grain"
      read -r every contacts < <(sed -nE 's/.*rebuilt every ([0-9.e+-]+) steps.*; ([0-9.e+-]+) contacts per grain.*/\1 \2/p' "$work/r.log" | tail -n 1)
      echo "timed,$g,$t,$rep,$nsteps,$w,$rate,$rss,$contacts,$every,${length[$total]},$policy,$commit,$(date -u +%FT%TZ),$machine" | tee -a "$out"
    done
    # bench/floor's rows: kernel,threads,grains,steps,wall_s,psteps_per_s,cpu_s,commit
    build/bench/floor "$work/s$total.h5.ckpt" 1000 "${freps[$total]}" 1,2 2>"$work/f.csv" >/dev/null
    tail -n +2 "$work/f.csv" | while IFS=, read -r kernel t g nsteps w rate _; do
      kind=floor; [ "$kernel" = engine ] && kind=floor_engine
      echo "$kind,$g,$t,$rep,$nsteps,$w,$rate,,,,${length[$total]},$policy,$commit,$(date -u +%FT%TZ),$machine"
    done | tee -a "$out"
  done
done

# Medians per (grains, threads); memory per grain between successive sizes from the median RSS;
# the floor's cost and the engine's rate over the floor's, both from bench/floor's process.
python3 - "$out" "$summary" <<'EOF'
import collections, csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
rates = collections.defaultdict(list)
rss = collections.defaultdict(list)
flow = collections.defaultdict(list)
for r in rows:
    if r["kind"] in ("timed", "floor", "floor_engine"):
        key = (r["kind"], int(r["threads"]), int(r["grains"]))
        rates[key].append(float(r["psteps_per_s"]))
        if r["kind"] == "timed":
            rss[key[1:]].append(float(r["max_rss_kb"]))
            flow[key[1:]].append((float(r["contacts_per_grain"]), float(r["steps_per_rebuild"])))
with open(sys.argv[2], "w") as f:
    f.write("grains,threads,runs,median_psteps_per_s,median_ns_per_pstep,median_max_rss_kb,"
            "bytes_per_grain_from_previous,floor_ns_per_pstep,engine_over_floor,contacts_per_grain,steps_per_rebuild\n")
    for t in (1, 2):
        previous = None
        for g in sorted(k[2] for k in rates if k[0] == "timed" and k[1] == t):
            rate = statistics.median(rates[("timed", t, g)])
            mem = statistics.median(rss[(t, g)])
            per = "" if previous is None else "%.0f" % ((mem - previous[1]) * 1024 / (g - previous[0]))
            floor = rates.get(("floor", t, g))
            engine = rates.get(("floor_engine", t, g))
            floor_ns = "%.4g" % (1e9 / statistics.median(floor)) if floor else ""
            ratio = "%.3f" % (statistics.median(engine) / statistics.median(floor)) if floor and engine else ""
            contacts = statistics.median(c for c, _ in flow[(t, g)])
            every = statistics.median(e for _, e in flow[(t, g)])
            f.write("%d,%d,%d,%.4g,%.4g,%d,%s,%s,%s,%.3g,%.3g\n" % (g, t, len(rates[("timed", t, g)]), rate, 1e9 / rate,
                                                                 mem, per, floor_ns, ratio, contacts, every))
            previous = (g, mem)
EOF
cat "$summary"

awk -F, 'NR > 1 && $2 == 1' "$summary" > "$work/t1.dat"
awk -F, 'NR > 1 && $2 == 2' "$summary" > "$work/t2.dat"
gnuplot <<EOF
set terminal pngcairo size 1300,500 font ",11"
set output "bench/results/scaling.png"
set datafile separator ","
set multiplot layout 1,2 title "DEM cost vs system size (run B/C cross-section, periodic axis; medians of $reps; $commit)"
set logscale x
set xlabel "grains"
set key bottom left
set title "cost per particle-step"
set ylabel "ns per particle-step"
set yrange [0:*]
plot "$work/t1.dat" u 1:5 w lp pt 7 lc 1 t "1 thread", "$work/t2.dat" u 1:5 w lp pt 7 lc 2 t "2 threads", \
     "$work/t1.dat" u 1:8 w lp pt 6 dt 2 lc 1 t "floor, 1 thread", "$work/t2.dat" u 1:8 w lp pt 6 dt 2 lc 2 t "floor, 2 threads"
set title "peak resident memory (max RSS)"
set logscale y
set ylabel "MiB"
set yrange [*:*]
set key top left
plot "$work/t1.dat" u 1:(\$6/1024) w lp pt 7 t "1 thread", "$work/t2.dat" u 1:(\$6/1024) w lp pt 7 t "2 threads"
unset multiplot
EOF
echo "wrote $out, $summary and bench/results/scaling.png"
