#!/usr/bin/env bash
# This commit's engine against an earlier commit's, in one run: builds bench/floor at OLD in a
# temporary worktree and at the working tree, then alternates the two on one checkpoint.
#   bench/floor_ab.sh OLD [ROUNDS] [STEPS] [CHECKPOINT]     (defaults: 5 2000, a drum spun up here)
# Without CHECKPOINT it pours and settles examples/run_b.toml and rotates it half a turn first.
# Appends one row per timed run to bench/results/floor_ab.csv (kernel, threads, build, rates, the
# process's CPU time) and prints the medians and the new/old ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
old=${1:?usage: bench/floor_ab.sh OLD_COMMIT [ROUNDS] [STEPS] [CHECKPOINT]}
rounds=${2:-5}
steps=${3:-2000}
ckpt=${4:-}
source bench/stamp.sh
bench_ab_start "$old" floor
[ -n "$ckpt" ] || ckpt=$(bench_spun_run_b "$work")
new=$(bench_commit dem bench)
out=bench/results/floor_ab.csv
[ -f "$out" ] || echo "kernel,threads,build,grains,steps,wall_s,psteps_per_s,cpu_s,date" > "$out"
rows=$work/rows.csv
for _ in $(seq "$rounds"); do
  for build in old new; do
    bin=build/bench/floor label=$new
    [ "$build" = old ] && bin=$work/old/build/bench/floor label=$old
    "$bin" "$ckpt" "$steps" 1 1,2 2>&1 >/dev/null | grep -v '^kernel' |
      awk -F, -v b="$label" -v d="$(date -u +%FT%TZ)" '{print $1","$2","b","$3","$4","$5","$6","$7","d}' >> "$rows"
  done
done
cat "$rows" >> "$out"
python3 - "$rows" "$old" "$new" <<'EOF'
import collections, statistics, sys
rates = collections.defaultdict(list)
for line in open(sys.argv[1]):
    kernel, threads, build, *_ , rate, cpu, date = line.strip().split(",")
    rates[(kernel, threads, build)].append(float(rate))
old, new = sys.argv[2], sys.argv[3]
print(f"medians of {len(rates[('engine', '1', old)])} alternating rounds, p-steps/s; each round's new/old,")
print("its median and range: on a shared host the range says what the median can resolve")
print("kernel  threads  old (%s)  new (%s)  new/old  by round (min-max)" % (old, new))
for kernel in ("engine", "floor"):
    for threads in ("1", "2"):
        a = rates[(kernel, threads, old)]
        b = rates[(kernel, threads, new)]
        by_round = [y / x for x, y in zip(a, b)]
        print(f"{kernel:7} {threads:>7}  {statistics.median(a):10.3g}  {statistics.median(b):10.3g}"
              f"  {statistics.median(b) / statistics.median(a):7.2f}  {statistics.median(by_round):.2f}"
              f" ({min(by_round):.2f}-{max(by_round):.2f})")
EOF
