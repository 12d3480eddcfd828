# `drumseg ensemble` on synthetic runs named as a campaign names them: two seeds of one group and a
# stationary third run. Every figure is a PNG, ensemble.md lists them and the groups with their
# seeds; a missing file or one that is not a run file is refused, naming it.
source "$(dirname "$0")/common.sh"
"$drumseg" synthetic -o "$work/osc_s1.h5" --no-snapshots --seed 1 >/dev/null
"$drumseg" synthetic -o "$work/osc_s2.h5" --no-snapshots --seed 2 >/dev/null
"$drumseg" synthetic -o "$work/still.h5" --no-snapshots --stationary --seed 3 >/dev/null
expect_error any "nope_s1.h5" "$drumseg" ensemble "$work/nope_s1.h5" -o "$work/fig"
echo "not HDF5" > "$work/text_s1.h5"
expect_error any "text_s1.h5" "$drumseg" ensemble "$work/text_s1.h5" -o "$work/fig"
"$drumseg" ensemble "$work/osc_s1.h5" "$work/osc_s2.h5" "$work/still.h5" -o "$work/fig" --surrogates 19 2>/dev/null |
  grep -qF "3 runs in 2 groups" || fail "ensemble did not report 3 runs in 2 groups"
for f in spacetime delta_seg band_count core spectra; do
  [ "$(head -c 8 "$work/fig/$f.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$f.png is not a PNG"
  grep -qF "($f.png)" "$work/fig/ensemble.md" || fail "ensemble.md does not show $f.png"
done
grep -qF "osc: seeds 1, 2; still;" "$work/fig/ensemble.md" || fail "ensemble.md groups: $(cat "$work/fig/ensemble.md")"
grep -qF "windows: each run whole" "$work/fig/ensemble.md" || fail "ensemble.md does not name the whole-run window"
"$drumseg" ensemble "$work/osc_s1.h5" -o "$work/fig2" --surrogates 19 --before-merging >/dev/null 2>&1 ||
  fail "--before-merging failed"
grep -qF "windows: from each run's first band to its first merging" "$work/fig2/ensemble.md" ||
  fail "ensemble.md does not name the pre-merging window"
passed=$((passed + 1))
echo "ensemble: $passed passed, 0 failed"
