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
# What a run killed at any moment must leave: a run file that reads whole, or, when the kill
# landed inside HDF5's own metadata writes, the whole copy kept at the last checkpoint.
readable_after_kill() {
  local f=$1
  h5dump "$f" >/dev/null 2>&1 && return 0
  [ -f "$f.safe" ] && h5dump "$f.safe" >/dev/null 2>&1
}
# A command that must fail: exit code (or "any"), text its one-line message must contain, the
# command. DEM runs log a few lines first (dt, grain counts, settling, progress); those are set
# aside, and what remains must be the single line of the error. Counts passes in $passed.
passed=0
expect_error() {
  local code=$1 text=$2 out rc rest
  shift 2
  set +e
  out=$("$@" 2>&1 >/dev/null)
  rc=$?
  set -e
  [ "$rc" -ne 0 ] || fail "exit 0 for: $* (expected $code)"
  [ "$code" = any ] || [ "$rc" = "$code" ] || fail "exit $rc, expected $code, for: $*: $out"
  rest=$(printf '%s\n' "$out" | grep -v -e '^drumseg run: dt = ' -e '^drumseg run: tangential' -e 'p-steps/s' \
    -e '^drumseg run: settle' -e 'grains; settling' -e '^settling: ' | sed '/^$/d')
  [ "$(printf '%s\n' "$rest" | wc -l)" = 1 ] || fail "not one line for: $*: $out"
  grep -qF -- "$text" <<<"$rest" || fail "message lacks '$text' for: $*: $out"
  passed=$((passed + 1))
}
