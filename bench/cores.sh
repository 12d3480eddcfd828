#!/usr/bin/env bash
# The machine's two cores, REPS times (default 5), interleaved with nothing else: the round trip of a
# cache line between them, a core's re-read of lines it wrote after the other core read them (and
# after writing them back clean), and each core's sweep rate alone and beside the other
# (bench/cores.cpp).
# Appends to bench/results/cores.csv (rep, date, machine per row) and prints the medians.
#   bench/cores.sh [REPS] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-5}
seconds=${2:-1}
bash scripts/build.sh >/dev/null
source bench/stamp.sh
out=bench/results/cores.csv
[ -f "$out" ] || echo "probe,cpu,kib,value,unit,rep,date,machine" > "$out"
rows=$(mktemp)
trap 'rm -f "$rows"' EXIT
for rep in $(seq "$reps"); do
  build/bench/cores "$seconds" | tail -n +2 |
    awk -v r="$rep" -v d="$(date -u +%FT%TZ)" -v m="$(bench_machine)" '{print $0","r","d","m}' >> "$rows"
done
cat "$rows" >> "$out"
python3 - "$rows" <<'PY'
import collections, statistics, sys
v = collections.defaultdict(list)
for line in open(sys.argv[1]):
    probe, cpu, kib, value, unit, *_ = line.strip().split(",")
    v[(probe, kib, cpu, unit)].append(float(value))
for (probe, kib, cpu, unit), x in sorted(v.items(), key=lambda e: (int(e[0][1]), e[0][0], e[0][2])):
    print(f"{probe:10s} cpu {cpu:3s} {kib:>6s} KiB: median {statistics.median(x):8.2f} {unit} "
          f"(min {min(x):.2f}, max {max(x):.2f}, n {len(x)})")
PY
