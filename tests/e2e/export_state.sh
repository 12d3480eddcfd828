# export-state and [initial] from: a state written as a LAMMPS data file and started from comes
# back bitwise; bad data files give one line naming the file and line, exit 2.
source "$(dirname "$0")/common.sh"
scene=$src/tests/scenes/tiny.toml
"$drumseg" run "$scene" -o "$work/a.h5" --set time.rotations=0.1 2>/dev/null
"$drumseg" export-state "$work/a.h5" "$work/a.data" >/dev/null
# Rotation starts from the file's state as read (no settling): zero rotations keep it unchanged.
"$drumseg" run "$scene" -o "$work/b.h5" --set time.rotations=0 --set initial.from="$work/a.data" 2>/dev/null
"$drumseg" export-state "$work/b.h5" "$work/b.data" >/dev/null
cmp <(tail -n +2 "$work/a.data") <(tail -n +2 "$work/b.data") || fail "export -> start from -> export changed the state"
grep -q '^Velocities$' "$work/a.data" || fail "no Velocities section"
# Angular velocities are part of it: the last column of some grain is non-zero.
awk '/^Velocities$/{v=1; next} v && NF == 7 && $7 != 0 {found=1} END {exit !found}' "$work/a.data" ||
  fail "the checkpoint's angular velocities were not written"
# A run from the file goes on, and so does one that settles the file's grains first.
"$drumseg" run "$scene" -o "$work/c.h5" --set time.rotations=0.05 --set initial.from="$work/a.data" 2>/dev/null
"$drumseg" run "$scene" -o "$work/d.h5" --set time.rotations=0.05 --set initial.from="$work/a.data" \
  --set initial.settle=true --set fill.max_settle_time=0.05 2>/dev/null
h5dump -a /fields/settle_time "$work/d.h5" >/dev/null 2>&1 || fail "initial.settle = true did not settle"
! h5dump -a /fields/settle_time "$work/c.h5" >/dev/null 2>&1 || fail "a run from a data file settled by default"
"$drumseg" export-state "$work/a.h5" "$work/s.data" --snapshot 1 --atom-types 3 >/dev/null
grep -q '^3 atom types$' "$work/s.data" || fail "--atom-types 3 not in the header"
# Bad data files: the line is named.
sed '12s/^\([0-9]*\) \([12]\) [^ ]*/\1 \2 0.001/' "$work/a.data" > "$work/radius.data"
expect_error 2 "radius.data:12: diameter" "$drumseg" run "$scene" -o "$work/x.h5" --set initial.from="$work/radius.data"
sed '12s/^\([0-9]*\) \([12]\) \([^ ]*\) \([^ ]*\) [^ ]*/\1 \2 \3 \4 0.5/' "$work/a.data" > "$work/outside.data"
expect_error 2 "outside.data:12: grain" "$drumseg" run "$scene" -o "$work/x.h5" --set initial.from="$work/outside.data"
[ ! -e "$work/x.h5" ] || fail "a refused data file left a run file"
head -n 20 "$work/a.data" > "$work/short.data"
expect_error 2 "short.data:10: Atoms: 9 entries" "$drumseg" run "$scene" -o "$work/x.h5" --set initial.from="$work/short.data"
expect_error 2 "nope.data: cannot read" "$drumseg" run "$scene" -o "$work/x.h5" --set initial.from="$work/nope.data"
expect_error 2 "grains.n_small" "$drumseg" run "$scene" -o "$work/x.h5" --set initial.from="$work/a.data" --set grains.n_small=100
expect_error 2 "initial.settle" "$drumseg" run "$scene" -o "$work/x.h5" --set initial.settle=true
expect_error 2 "--snapshot 9" "$drumseg" export-state "$work/a.h5" "$work/y.data" --snapshot 9
expect_error 2 "nope.h5.ckpt" "$drumseg" export-state "$work/nope.h5" "$work/y.data"
echo "export_state: $((passed + 1)) passed, 0 failed"
