#!/usr/bin/env bash
# Issue 31's speed targets, Cahn-Hilliard, standard errors included: a fit of a 200-slice, 100-frame
# field (bench/fit_speed.cpp, with one parameter's profile interval); the shipped 256-cell example
# solved and fitted (curvature, then profile intervals); a 10,000-rotation prediction from that fit;
# `select` on run C (a copy of RUN_C, when given). Appends one row per case to
# bench/results/fit_speed.csv with the commit, host CPU, load and command, and ends with every
# target row beside its target (a case not run says why). Needs a build (scripts/build.sh). Each
# command is stopped after LIMIT seconds (the row then says so).
#   bench/fit_speed.sh [RUN_C.h5] [LIMIT]       (default LIMIT 600)
# FIT_SPEED_BASE=DIR (a directory holding another build's bench/fit_speed, e.g. the branch's base):
# the 200 x 100 rows are then taken alternately with that binary and this build's, FIT_SPEED_ROUNDS
# times (default 1), its rows named *_base, so that their ratio is measured side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
run_c=${1:-}
limit=${2:-600}
build=${FIT_SPEED_BUILD:-$PWD/build}  # a copy of another build can be timed beside this one
drumseg=$build/apps/drumseg
out=bench/results/fit_speed.csv
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source bench/stamp.sh
commit=$(bench_commit coupling continuum bench)
machine=$(bench_machine)
[ -f "$out" ] || echo "case,wall_s,cpu_s,detail,commit,date,machine,load,command" > "$out"
load() { cut -d' ' -f1-3 /proc/loadavg; }
summary=()
# row CASE WALL CPU DETAIL COMMAND [TARGET_S]: one CSV row; with a target, a line of the summary.
row() {
  echo "$1,$2,$3,\"$4\",$commit,$(date -u +%FT%TZ),$machine,$(load),\"$5\"" | tee -a "$out"
  if [ -n "${6:-}" ]; then
    local verdict
    verdict=$(awk -v w="$2" -v t="$6" 'BEGIN{ if (w == "" || w == "-") print "not run"; else if (w + 0 < t + 0) print "met"; else print "NOT met" }')
    summary+=("$(printf '%-28s wall %8s s  cpu %8s s  target < %4s s wall: %-8s %s' "$1" "${2:--}" "${3:--}" "$6" "$verdict" "$4")")
  fi
}
# Times COMMAND...: sets wall, cpu (user + sys of it and its children) and rc (124: stopped).
timed() {
  rc=0
  /usr/bin/time -f '%e %U %S' -o "$work/time" timeout "$limit" "$@" >"$work/stdout" 2>"$work/stderr" || rc=$?
  read -r wall user sys < <(tail -n 1 "$work/time")
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN{printf "%.2f", u + s}')
}
what() { [ "$rc" -eq 0 ] && echo "$1" || echo "stopped after $limit s (exit $rc)"; }

# The 200 x 100 field: the fit with standard errors (target 10 s), D0's profile interval (60 s).
bench_rows() {  # BINARY SUFFIX
  "$1" 200 100 D0 | while IFS=, read -r name wall cpu detail; do
    echo "$name$2,$wall,$cpu,$detail"
  done
}
for round in $(seq "${FIT_SPEED_ROUNDS:-1}"); do
  if [ -n "${FIT_SPEED_BASE:-}" ]; then
    while IFS=, read -r name wall cpu detail; do
      row "$name" "$wall" "$cpu" "round $round: $detail" "$FIT_SPEED_BASE/fit_speed 200 100 D0"
    done < <(bench_rows "$FIT_SPEED_BASE/fit_speed" _base)
  fi
  while IFS=, read -r name wall cpu detail; do
    case $name in *_stderr) target=10 ;; *) target=60 ;; esac
    row "$name" "$wall" "$cpu" "round $round: $detail" "build/bench/fit_speed 200 100 D0" "$target"
  done < <(bench_rows "$build/bench/fit_speed" "")
done

cmd=("$drumseg" solve examples/continuum/cahn_hilliard.toml -o "$work/ch.h5")
timed "${cmd[@]}"
row solve_example_256 "$wall" "$cpu" "$(what "401 frames")" "drumseg solve examples/continuum/cahn_hilliard.toml"
for intervals in curvature profile; do
  timed "$drumseg" fit "$work/ch.h5" --model cahn_hilliard --intervals "$intervals" --json
  detail=$(what "$(grep -o '"converged": [a-z]*' "$work/stdout" | head -n 1 | tr -d '"')")
  target=""
  [ "$intervals" = curvature ] && target=60
  row "fit_example_256_$intervals" "$wall" "$cpu" "$detail" "drumseg fit ch.h5 --model cahn_hilliard --intervals $intervals" $target
done
if h5ls "$work/ch.h5/fits" 2>/dev/null | grep -q cahn_hilliard; then
  timed "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 10000 --force --json
  row predict_10000 "$wall" "$cpu" "$(what "from the example's fit")" "drumseg predict ch.h5 --model cahn_hilliard --until 10000 --force" 5
else
  row predict_10000 - - "not run: no fit record (the example's fit did not finish)" "drumseg predict ch.h5 --model cahn_hilliard --until 10000 --force" 5
fi
if [ -n "$run_c" ]; then
  cp "$run_c" "$work/run_c.h5"
  timed "$drumseg" select "$work/run_c.h5" --json
  detail=$(what "$(grep -o '"chosen": "[a-z_]*"' "$work/stdout" | head -n 1 | tr -d '"')")
  row select_run_c "$wall" "$cpu" "$detail" "drumseg select $(basename "$run_c")" 120
else
  row select_run_c - - "not run: no RUN_C.h5 given" "drumseg select RUN_C.h5" 120
fi
echo
echo "targets (wall seconds on 2 cores; cpu counts every thread):"
printf '%s\n' "${summary[@]}"
