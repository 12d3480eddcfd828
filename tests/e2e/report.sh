# `drumseg synthetic`, `spectrum` and `report` on small synthetic run files: every figure is a
# non-empty PNG, report.md lists them with their numbers, the sidecar is XML naming the run file,
# /spectra is written, and a file without snapshots gets the field figures and says why not the rest.
source "$(dirname "$0")/common.sh"
passed=0
png_ok() {  # a PNG starts with the 8-byte signature 89 50 4E 47 0D 0A 1A 0A
  [ -s "$1" ] || fail "$1 missing or empty"
  [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$1 is not a PNG"
}
# 16 rotations (8 periods): over 12 the line of this record has p = 0.014 (999 surrogates), short of alpha.
"$drumseg" synthetic -o "$work/osc.h5" --rotations 16 --merge 8 --period 2 2>/dev/null
"$drumseg" spectrum "$work/osc.h5" --json > "$work/spectrum.json"
for key in '"oscillating": true' '"period_rotations"' '"peak_significance"' '"phase_left_right_rad"'; do
  grep -qF "$key" "$work/spectrum.json" || fail "spectrum JSON lacks $key: $(cat "$work/spectrum.json")"
done
h5ls "$work/osc.h5/spectra/power" >/dev/null || fail "no /spectra/power in the run file"
passed=$((passed + 1))
"$drumseg" report "$work/osc.h5" -o "$work/rep" 2>/dev/null
figures="spacetime_binary spacetime_grey segregation power_spectrum partial_spectra band_count core_fraction drum_snapshot large_by_origin cross_section"
for f in $figures; do
  png_ok "$work/rep/$f.png"
  grep -qF "($f.png)" "$work/rep/report.md" || fail "report.md does not show $f.png"
done
grep -q "period 2" "$work/rep/report.md" || fail "report.md lacks the 2-rotation period"
grep -q "osc.h5:/snapshots/00000/id" "$work/rep/osc.xmf" || fail "the sidecar does not reference the snapshots"
grep -q "osc.xmf.h5:/snapshots/00000/position" "$work/rep/osc.xmf" || fail "the sidecar does not reference the positions"
h5ls "$work/rep/osc.xmf.h5/snapshots/00000/position" >/dev/null || fail "no interleaved positions beside the sidecar"
grep -q "osc.h5:/fields/n_small" "$work/rep/osc.xmf" || fail "the sidecar does not reference the fields"
if command -v xmllint >/dev/null; then xmllint --noout "$work/rep/osc.xmf" || fail "the sidecar is not well-formed XML"; fi
passed=$((passed + 1))
# Continuum layout, no snapshots: field figures only, and report.md says why.
"$drumseg" synthetic -o "$work/cont.h5" --rotations 12 --merge 6 --concentration --no-snapshots 2>/dev/null
"$drumseg" report "$work/cont.h5" -o "$work/rep2" 2>/dev/null
for f in spacetime_binary spacetime_grey segregation power_spectrum partial_spectra band_count core_fraction; do
  png_ok "$work/rep2/$f.png"
done
[ ! -e "$work/rep2/drum_snapshot.png" ] || fail "a snapshot figure from a file without snapshots"
grep -q "Not drawn: the run file has no /snapshots" "$work/rep2/report.md" || fail "report.md does not say why"
passed=$((passed + 1))
# Bad input: a missing file and a window too short are one-line errors naming the cause.
set +e
out=$("$drumseg" spectrum "$work/nope.h5" 2>&1); rc=$?
[ $rc -ne 0 ] && grep -q "nope.h5" <<<"$out" || fail "missing run file: rc $rc, '$out'"
out=$("$drumseg" spectrum "$work/osc.h5" --from 3 --to 3.5 2>&1); rc=$?
[ $rc -ne 0 ] && grep -q "frames in the window" <<<"$out" || fail "short window: rc $rc, '$out'"
set -e
passed=$((passed + 1))
echo "report: $passed passed, 0 failed"
