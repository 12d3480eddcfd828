#!/usr/bin/env bash
# The working tree's drumseg against an earlier commit's, in one run, on a spun drum: builds drumseg at
# OLD in a temporary worktree and at the working tree, spins examples/run_b.toml (with the --set
# overrides given) three quarters of a turn once, then alternates resumed runs of the two builds from
# that state, on 1 and 2 threads. This is how the engine commits of bench/results/README.md
# (floor_ab, "4541fa1 to dcc7620") were compared.
#   bench/resume_ab.sh OLD [ROUNDS] [TURNS] [--set key=value ...]     (defaults: 3 rounds, 0.05 turn)
# e.g. the 6,300-grain periodic drum of bench/scaling.sh:
#   bench/resume_ab.sh 4541fa1 3 0.05 --set drum.axis=periodic --set grains.n_small=5600 \
#     --set grains.n_large=700 --set drum.length=0.1931 --set fill.max_settle_time=0.2
# Appends one row per timed run to bench/results/resume_ab.csv and prints each round's new/old ratio
# and their median. OLD_DRUMSEG=path: that binary is OLD's drumseg, and no worktree is built.
set -euo pipefail
cd "$(dirname "$0")/.."
old=${1:?usage: bench/resume_ab.sh OLD_COMMIT [ROUNDS] [TURNS] [--set key=value ...]}
rounds=${2:-3}
turns=${3:-0.05}
shift $(($# < 3 ? $# : 3))
source bench/stamp.sh
if [ -n "${OLD_DRUMSEG:-}" ]; then
  # A drumseg already built at OLD (e.g. from `git archive OLD`), instead of a worktree build of it.
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  mkdir -p "$work/old/build/apps"
  ln -s "$(realpath "$OLD_DRUMSEG")" "$work/old/build/apps/drumseg"
else
  bench_ab_start "$old" drumseg
fi
new=$(bench_commit dem)
quiet=(--set output.sample_interval=0.01 --set output.snapshot_interval=1000 --set output.checkpoint_interval=1000)
build/apps/drumseg run examples/run_b.toml -o "$work/spun.h5" --threads 2 --set time.rotations=0.75 \
  "${quiet[@]}" "$@" >/dev/null 2>"$work/spin.log"
until=$(awk -v t="$turns" 'BEGIN { printf "%.4f", 0.75 + t }')
out=bench/results/resume_ab.csv
[ -f "$out" ] || echo "threads,build,round,grains,psteps_per_s,overrides,date,machine" > "$out"
rows=$work/rows.csv
for round in $(seq "$rounds"); do
  for threads in 1 2; do
    for build in old new; do
      bin=build/apps/drumseg label=$new
      [ "$build" = old ] && bin=$work/old/build/apps/drumseg label=$old
      cp "$work/spun.h5" "$work/r.h5"
      cp "$work/spun.h5.ckpt" "$work/r.h5.ckpt"
      line=$("$bin" run examples/run_b.toml -o "$work/r.h5" --resume --threads "$threads" \
        --set time.rotations="$until" "${quiet[@]}" "$@" 2>&1 | grep 'p-steps/s; wrote' | tail -n1)
      grains=$(sed -E 's/^drumseg run: ([0-9]+) grains.*/\1/' <<<"$line")
      rate=$(sed -E 's/.*: ([0-9.e+-]+) p-steps\/s;.*/\1/' <<<"$line")
      echo "$threads,$build,$round,$grains,$rate,$*,$(date -u +%FT%TZ),$(bench_machine)" >> "$rows"
    done
  done
done
sed -E "s/^([0-9]+),old,/\1,$old,/; s/^([0-9]+),new,/\1,$new,/" "$rows" >> "$out"
python3 - "$rows" "$old" "$new" <<'EOF'
import statistics, sys
rates = {}
for line in open(sys.argv[1]):
    threads, build, rnd, grains, rate = line.strip().split(",")[:5]
    rates[(threads, build, rnd)] = float(rate)
old, new = sys.argv[2], sys.argv[3]
rounds = sorted({k[2] for k in rates}, key=int)
print(f"new ({new}) / old ({old}), resumed runs alternating, p-steps/s")
for threads in ("1", "2"):
    ratios = [rates[(threads, "new", r)] / rates[(threads, "old", r)] for r in rounds]
    print(f"{threads} thread(s): by round " + ", ".join(f"{x:.3f}" for x in ratios) +
          f"; median {statistics.median(ratios):.3f}")
EOF
