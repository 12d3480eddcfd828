# The XDMF sidecar read back by ParaView itself: a tiny run and its compact copy (float32 z, no
# x, y or velocities) through `drumseg report`, then pvpython's OpenDataFile (the reader ParaView
# picks) on each sidecar; the snapshot times, the particle count, a grain's z and a field value
# must equal h5dump's of the run file. Under CI a missing pvpython fails the test; elsewhere it
# is skipped (exit 77).
source "$(dirname "$0")/common.sh"
if ! command -v pvpython >/dev/null; then
  [ -z "${CI:-}" ] || fail "pvpython not found (CI installs paraview and python3-paraview: .ci/run)"
  echo "SKIP: pvpython not found (apt-get install paraview python3-paraview)"
  exit 77
fi
# The value at INDEX (0-based, row-major) of a dataset, as h5dump prints it to 17 digits.
h5value() {
  h5dump -y -w 0 -m %.17g -d "$2" "$1" | tr -d '\n' | sed 's/.*DATA {//; s/}.*//' | tr ',' '\n' | sed 's/ //g; /^$/d' |
    sed -n "$(($3 + 1))p"
}
same_number() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 == b + 0) }'; }
# 21 frames (the spectra need 16) and 3 snapshots.
"$drumseg" run "$src/tests/scenes/tiny.toml" -o "$work/tiny.h5" --set output.sample_interval=0.01 >/dev/null 2>&1
"$drumseg" compact "$work/tiny.h5" "$work/compact.h5" >/dev/null
check() {  # run file, report folder, sidecar name, the grains' attributes
  local run=$1 dir=$2 name=$3 arrays=$4 out snapshot=1 grain=5 row=7 column=2 grains z field expected
  "$drumseg" report "$run" -o "$dir" --surrogates 19 >/dev/null 2>&1 || fail "drumseg report $run"
  out=$(cd "$dir" && pvpython "$src/tests/e2e/paraview_read.py" "./$name" $snapshot $grain n_small $row $column 2>&1) ||
    fail "pvpython on $name: $out"
  grep -q '^reader Xdmf3ReaderS$' <<<"$out" || fail "$name: ParaView picked another reader: $out"
  [ "$(printf '%s\n' "$out" | awk '$1 == "times" { print $2 }')" = "$(h5ls "$run/snapshots" | wc -l)" ] ||
    fail "$name: not every snapshot is a time step: $out"
  grains=$(h5ls "$run/snapshots/00001/id" | sed 's/.*{\([0-9]*\)}.*/\1/')
  grep -q "^points $grains cells $grains$" <<<"$out" || fail "$name: expected $grains points and cells: $out"
  grep -q "^arrays $arrays$" <<<"$out" || fail "$name: expected the grains' attributes $arrays: $out"
  z=$(printf '%s\n' "$out" | awk -v g=$grain '$1 == "z" && $2 == g { print $3 }')
  expected=$(h5value "$run" /snapshots/00001/z $grain)
  same_number "$z" "$expected" || fail "$name: grain $grain's z read as $z, h5dump gives $expected"
  field=$(printf '%s\n' "$out" | awk '$1 == "field" { print $5 }')
  expected=$(h5value "$run" /fields/n_small $((row * $(h5ls "$run/fields/z" | sed 's/.*{\([0-9]*\)}.*/\1/') + column)))
  same_number "$field" "$expected" || fail "$name: n_small[$row, $column] read as $field, h5dump gives $expected"
  passed=$((passed + 1))
}
check "$work/tiny.h5" "$work/rep" tiny.xmf "id label radius species velocity"
check "$work/compact.h5" "$work/rep_compact" compact.xmf "id label species"
echo "paraview: $passed passed, 0 failed"
