# Shared by the end-to-end tests: $drumseg, $src, a scratch directory $work, and helpers.
set -euo pipefail
drumseg=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Bitwise equality of the recorded frames, snapshots and final state of two runs.
same_run() {
  local a=$1 b=$2 g
  for g in /fields /series /snapshots; do
    h5diff -q "$a" "$b" "$g" "$g" || fail "$a and $b differ in $g"
  done
  h5diff -q "$a.ckpt" "$b.ckpt" /state /state || fail "$a.ckpt and $b.ckpt differ in /state"
}
