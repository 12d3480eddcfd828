# scripts/validate.sh on two seeds of a small Cahn-Hilliard run: each fitted to its first 20
# rotations, its band checked against itself and the other seed, the tables, --table again from
# the rows, and bad input.
source "$(dirname "$0")/common.sh"
model=(--set grid.cells=32 --set drum.length=0.4 --set xi=0.02 --set D0=4e-4 --set solver.rotations=40 --set solver.output_interval=0.5)
for s in 1 2; do
  "$drumseg" solve "$src/examples/continuum/cahn_hilliard.toml" -o "$work/ch_s$s.h5" "${model[@]}" --set initial.seed=$s 2>/dev/null
done
cp "$work/ch_s1.h5" "$work/before.h5"
export DRUMSEG=$drumseg
validate=$src/scripts/validate.sh
expect_error 2 "nope.h5: no such run file" "$validate" "$work/nope.h5"
expect_error 2 "--bogus: unknown option" "$validate" --bogus "$work/ch_s1.h5"
expect_error 2 "nope.jsonl: no such rows file" "$validate" --table "$work/nope.jsonl"
"$validate" --models cahn_hilliard --draws 20 --to 20 --out "$work/v.md" "$work/ch_s1.h5" "$work/ch_s2.h5" 2>/dev/null
for text in "| ch_s1 | cahn_hilliard | 20 | True |" "| ch_s2 | cahn_hilliard | 20 | True |" "| cahn_hilliard | 2 of 2 |" \
  "| cahn_hilliard | 2 | " "| final band count | particle (DEM) |"; do
  grep -qF -- "$text" "$work/v.md" || fail "validate table lacks '$text': $(cat "$work/v.md")"
done
[ "$(wc -l < "$work/v.md.jsonl")" = 2 ] || fail "validate rows: $(cat "$work/v.md.jsonl")"
grep -qF '"against": [{"run": ' "$work/v.md.jsonl" || fail "validate rows lack the other seed's coverage"
# The run files are left as they were: the fits went into copies.
h5diff -q "$work/ch_s1.h5" "$work/before.h5" || fail "validate changed its run file"
"$validate" --table "$work/v.md.jsonl" > "$work/again.md"
cmp -s "$work/v.md" "$work/again.md" || fail "--table does not give the same tables"
passed=$((passed + 1))
echo "validate: $passed passed, 0 failed"
