#!/usr/bin/env bash
# The engine's bitwise gate: runs the gate scenes with a reference drumseg and the working tree's and
# requires the same run file (fields, series, snapshots, /scene attributes but the provenance ones)
# and the same checkpoint, h5diff's verdict. The scenes reach every engine path: the serial one
# (under 1,024 grains, tests/scenes/tiny.toml), the 2,000-grain periodic drum (transverse order,
# parallel passes), run B (caps rotating; 0.02 turn, over two list rebuilds), caps at rest, the
# explicit tangential treatment, 1 and 2 threads, and a resume (a split run against the straight one).
#   bench/bitwise_gate.sh REF_DRUMSEG [NEW_DRUMSEG] [--big] [--backend NAME]
# --big adds the 2e5-grain periodic drum (the prefetching path, minutes). --backend runs the new
# binary with that engine backend (drumseg run --backend; the reference with its default), so that
# `--backend serial` holds the serial reference backend to the CPU backend's run files.
set -euo pipefail
cd "$(dirname "$0")/.."
ref=${1:?usage: bench/bitwise_gate.sh REF_DRUMSEG [NEW_DRUMSEG] [--big] [--backend NAME]}
new=build/apps/drumseg
big=0
new_args=()
shift
while [ $# -gt 0 ]; do
  case $1 in
    --big) big=1 ;;
    --backend) new_args=(--backend "${2:?--backend needs a name}"); shift ;;
    *) new=$1 ;;
  esac
  shift
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=0 passed=0
drum2e3=(--set drum.axis=periodic --set grains.n_small=1776 --set grains.n_large=222 --set drum.length=0.0612414
  --set fill.max_settle_time=0.2)
drum2e5=(--set drum.axis=periodic --set grains.n_small=177776 --set grains.n_large=22222 --set drum.length=6.13021
  --set fill.max_settle_time=0.2)
# /scene's attributes less the run's provenance, one per line.
scene_attrs() {
  h5dump -A -g /scene "$1" | awk 'NR == 1 { next } /^   ATTRIBUTE "(date|git_commit|machine|threads|resumed_by)"/ { skip = 1 }
    skip && /^   }$/ { skip = 0; next } !skip'
}
same() {
  local name=$1 a=$2 b=$3 g ok=1
  for g in /fields /series /snapshots; do
    h5diff -q "$a" "$b" "$g" "$g" >/dev/null 2>&1 || { echo "  $name: $g differs"; ok=0; }
  done
  h5diff -q "$a.ckpt" "$b.ckpt" >/dev/null 2>&1 || { echo "  $name: checkpoint differs"; ok=0; }
  diff <(scene_attrs "$a") <(scene_attrs "$b") >/dev/null || { echo "  $name: /scene attributes differ"; ok=0; }
  if [ "$ok" = 1 ]; then
    echo "ok    $name"
    passed=$((passed + 1))
  else
    echo "FAIL  $name"
    failed=$((failed + 1))
  fi
}
# name scene threads [--set ...]: one run with each binary.
gate() {
  local name=$1 scene=$2 threads=$3
  shift 3
  "$ref" run "$scene" -o "$work/$name.ref.h5" --threads "$threads" "$@" >/dev/null 2>"$work/$name.ref.log"
  "$new" run "$scene" -o "$work/$name.new.h5" --threads "$threads" "${new_args[@]}" "$@" >/dev/null \
    2>"$work/$name.new.log"
  same "$name" "$work/$name.ref.h5" "$work/$name.new.h5"
}
quiet=(--set output.sample_interval=0.01 --set output.snapshot_interval=0.01 --set output.checkpoint_interval=0.01)
gate tiny_1t tests/scenes/tiny.toml 1
gate tiny_2t tests/scenes/tiny.toml 2
gate tiny_capsrest_explicit tests/scenes/tiny.toml 2 --set drum.caps_rotate=false --set contact.tangential=explicit
gate drum2e3_1t examples/run_b.toml 1 "${drum2e3[@]}" --set time.rotations=0.02 "${quiet[@]}"
gate drum2e3_2t examples/run_b.toml 2 "${drum2e3[@]}" --set time.rotations=0.02 "${quiet[@]}"
gate run_b_1t examples/run_b.toml 1 --set time.rotations=0.02 "${quiet[@]}"
gate run_b_2t examples/run_b.toml 2 --set time.rotations=0.02 "${quiet[@]}"
gate run_b_capsrest_explicit examples/run_b.toml 2 --set time.rotations=0.02 --set drum.caps_rotate=false \
  --set contact.tangential=explicit "${quiet[@]}"

# A resume: the reference binary runs half and checkpoints (format as written before), the new one
# resumes to the end; the straight reference run is the yardstick.
resume() {
  local name=$1 scene=$2 threads=$3 half=$4 full=$5
  shift 5
  "$ref" run "$scene" -o "$work/$name.ref.h5" --threads "$threads" --set time.rotations="$full" "$@" \
    >/dev/null 2>"$work/$name.ref.log"
  "$ref" run "$scene" -o "$work/$name.new.h5" --threads "$threads" --set time.rotations="$half" "$@" \
    >/dev/null 2>"$work/$name.half.log"
  "$new" run "$scene" -o "$work/$name.new.h5" --threads "$threads" --set time.rotations="$full" --resume \
    "${new_args[@]}" "$@" \
    >/dev/null 2>"$work/$name.new.log"
  same "$name" "$work/$name.ref.h5" "$work/$name.new.h5"
}
resume tiny_resume tests/scenes/tiny.toml 1 0.1 0.2
resume drum2e3_resume_2t examples/run_b.toml 2 0.01 0.02 "${drum2e3[@]}" "${quiet[@]}"
resume run_b_resume_1t examples/run_b.toml 1 0.01 0.02 "${quiet[@]}"
if [ "$big" = 1 ]; then
  gate drum2e5_2t examples/run_b.toml 2 "${drum2e5[@]}" --set time.rotations=0.002 \
    --set output.sample_interval=0.001 --set output.snapshot_interval=1000 --set output.checkpoint_interval=0.001
fi
echo "bitwise gate: $passed passed, $failed failed"
[ "$failed" = 0 ]
