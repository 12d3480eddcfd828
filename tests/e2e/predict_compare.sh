# `drumseg predict`, `compare` and `report` on a continuum run with a fit record made by the
# fixture (the model file's own parameters): bad input first, then a prediction far beyond the
# data, the table with a column for it, and the report's coupling sections.
source "$(dirname "$0")/common.sh"
fixture=$3
png_ok() {
  [ -s "$1" ] || fail "$1 missing or empty"
  [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$1 is not a PNG"
}
model=(--set grid.cells=64 --set drum.length=0.4 --set xi=0.02 --set D0=4e-4 --set solver.rotations=40 --set solver.output_interval=0.5)
"$drumseg" solve "$src/examples/continuum/cahn_hilliard.toml" -o "$work/ch.h5" "${model[@]}" 2>/dev/null
expect_error 2 "no fit of cahn_hilliard (run drumseg fit first)" "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 1000
expect_error 2 "--until" "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 20
expect_error 2 "nope.h5" "$drumseg" predict "$work/nope.h5" --model cahn_hilliard --until 1000
expect_error 2 "nope.h5" "$drumseg" compare "$work/nope.h5"
"$fixture" "$work/ch.h5" "$src/examples/continuum/cahn_hilliard.toml" grid.cells=64 drum.length=0.4 xi=0.02 D0=4e-4 \
  solver.rotations=40 solver.output_interval=0.5
expect_error 2 "--until" "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 40
# A band needs the fit's joint covariance, which the fixture's record (not a fit) lacks; bad settings.
expect_error 2 "no joint covariance of its parameters and start state" "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 1000 --draws 5
expect_error 2 "--draws 1" "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 1000 --draws 1
expect_error 2 "--against needs a band" "$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 1000 --against "$work/ch.h5"
# A fit that does not determine its dynamics: refused with the reason, or integrated under --force
# and labelled not a forecast.
cp "$work/ch.h5" "$work/open.h5"
"$fixture" --undetermined "$work/open.h5" "$src/examples/continuum/cahn_hilliard.toml" grid.cells=64 drum.length=0.4 \
  xi=0.02 D0=4e-4 solver.rotations=40 solver.output_interval=0.5
expect_error 2 "no forecast from /fits/cahn_hilliard: the data do not determine the dynamics of cahn_hilliard: D0 undetermined" \
  "$drumseg" predict "$work/open.h5" --model cahn_hilliard --until 1000
h5ls "$work/open.h5/predictions" >/dev/null 2>&1 && fail "a refused prediction wrote /predictions"
"$drumseg" predict "$work/open.h5" --model cahn_hilliard --until 1000 --force > "$work/forced.txt"
grep -qF "NOT A FORECAST (--force): the data do not determine" "$work/forced.txt" || fail "forced output not labelled: $(cat "$work/forced.txt")"
h5dump -a /predictions/cahn_hilliard/forecast "$work/open.h5" | grep -q "(0): 0" || fail "forced prediction not marked forecast = 0"
"$drumseg" compare "$work/open.h5" --surrogates 19 --json > "$work/open_compare.json"
grep -qF '"cahn_hilliard (not a forecast)"' "$work/open_compare.json" || fail "compare column of a forced prediction not labelled"
"$drumseg" report "$work/open.h5" -o "$work/open_rep" --surrogates 19 2>/dev/null
for text in "cahn_hilliard (NOT a forecast: its fit did not determine the dynamics)" "| not determined |"; do
  grep -qF "$text" "$work/open_rep/report.md" || fail "report of an undetermined fit lacks '$text'"
done
"$drumseg" predict "$work/ch.h5" --model cahn_hilliard --until 5000 --json > "$work/predict.json"
for key in '"model": "cahn_hilliard"' '"until_rotations": 5000' '"law": "' '"final_band_count": ' '"arrested": '; do
  grep -qF "$key" "$work/predict.json" || fail "predict JSON lacks $key: $(cat "$work/predict.json")"
done
for d in z rotations t c_small band_count; do
  h5ls "$work/ch.h5/predictions/cahn_hilliard/$d" >/dev/null || fail "no /predictions/cahn_hilliard/$d"
done
# The prediction starts at the data's end and reaches --until.
h5dump -d /predictions/cahn_hilliard/rotations "$work/ch.h5" | grep -q "5000" || fail "prediction does not reach 5000"
passed=$((passed + 1))
"$drumseg" compare "$work/ch.h5" --surrogates 19 > "$work/compare.txt"
grep -q "cahn_hilliard" "$work/compare.txt" || fail "compare has no cahn_hilliard column: $(cat "$work/compare.txt")"
grep -qF "n/a (the model has no core field)" "$work/compare.txt" || fail "compare does not say why no core loss: $(cat "$work/compare.txt")"
"$drumseg" compare "$work/ch.h5" --surrogates 19 --json > "$work/compare.json"
grep -qF '"columns": ["particle (DEM)", "cahn_hilliard"]' "$work/compare.json" || fail "compare JSON columns: $(cat "$work/compare.json")"
passed=$((passed + 1))
"$drumseg" report "$work/ch.h5" -o "$work/rep" --surrogates 19 2>/dev/null
png_ok "$work/rep/fit_cahn_hilliard.png"
png_ok "$work/rep/prediction.png"
for text in "(fit_cahn_hilliard.png)" "(prediction.png)" "## Ranking of the fitted models" "cahn_hilliard (lowest AIC)" \
  "## Particle vs continuum" "| final band count [bands] |"; do
  grep -qF "$text" "$work/rep/report.md" || fail "report.md lacks '$text'"
done
passed=$((passed + 1))
echo "predict_compare: $passed passed, 0 failed"
