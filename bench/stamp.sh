# shellcheck shell=bash
# Sourced by the bench scripts: what a result row names as its build and its machine, and the
# spun-up drum the engine timings start from.
#   bench_commit [PATH...]   HEAD's short hash, with "+dirty" where PATHs (default: dem apps) have changes
#   bench_machine            "N cores MODEL (family F model M ISA)" (no comma: it is one CSV field)
#   bench_spun_run_b DIR     pours, settles and rotates examples/run_b.toml half a turn in DIR (built
#                            drumseg needed); prints the checkpoint's path
#   bench_build_at COMMIT TARGET DIR   builds TARGET at COMMIT in a git worktree, DIR/old/build
#   bench_drop DIR                     removes that worktree and DIR
bench_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bench_commit() {
  local paths=("$@") hash
  [ ${#paths[@]} -gt 0 ] || paths=(dem apps)
  hash=$(git -C "$bench_root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
  [ -z "$(git -C "$bench_root" status --porcelain -- "${paths[@]}" 2>/dev/null)" ] || hash="$hash+dirty"
  echo "$hash"
}
cpu_field() { grep -m1 "^$1[[:space:]]*:" /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'; }
# The model name alone does not tell the hosts apart ("AMD EPYC" on both a Zen 3 and a Zen 5 VM),
# and the engine's kernels depend on the vector width: family, model and the widest of the two.
bench_machine() {
  local isa="no AVX2"
  grep -qw avx2 /proc/cpuinfo && isa=AVX2
  grep -qw avx512f /proc/cpuinfo && isa=AVX-512
  echo "$(nproc --all) cores $(cpu_field 'model name') (family $(cpu_field 'cpu family') model $(cpu_field model) $isa)"
}
bench_spun_run_b() {
  "$bench_root/build/apps/drumseg" run "$bench_root/examples/run_b.toml" -o "$1/spun.h5" --threads 2 \
    --set time.rotations=0.5 --set output.snapshot_interval=100 --set output.checkpoint_interval=100 \
    2>"$1/spin.log" >/dev/null
  echo "$1/spun.h5.ckpt"
}
bench_build_at() {
  git -C "$bench_root" worktree add --detach "$3/old" "$1" >/dev/null 2>&1
  cmake -S "$3/old" -B "$3/old/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$3/old/build" -j "$(nproc)" --target "$2" >/dev/null
}
bench_drop() {
  git -C "$bench_root" worktree remove --force "$1/old" >/dev/null 2>&1 || true
  rm -rf "$1"
}
# An A/B benchmark's start: the working tree built, and TARGET built at commit OLD in a temporary
# directory, dropped on exit. Sets `old` (OLD, abbreviated) and `work` (that directory).
bench_ab_start() {
  old=$(git -C "$bench_root" rev-parse --short=12 "$1")
  bash "$bench_root/scripts/build.sh" >/dev/null
  work=$(mktemp -d)
  trap 'bench_drop "$work"' EXIT
  bench_build_at "$old" "$2" "$work"
}
