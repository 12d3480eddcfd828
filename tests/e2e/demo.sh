# `drumseg demo` end to end on a reduced setting (a quarter of the grains, 1 rotation, a
# prediction to rotation 100, 19 surrogates; ~10 s on 2 cores): every step runs, the report is
# written, and the summary says where it is and what was found.
source "$(dirname "$0")/common.sh"
"$drumseg" demo -o "$work/demo" --set time.rotations=1 --set grains.n_small=422 \
  --set grains.n_large=53 --until 100 --surrogates 19 --threads 2 > "$work/out.txt" 2> "$work/err.txt" ||
  fail "demo failed: $(tail -5 "$work/err.txt")"
for k in 1 2 3 4 5 6; do grep -qF "[$k/6]" "$work/err.txt" || fail "no progress line for step $k"; done
grep -qE "bands: (final count|none stands out from the counting noise)" "$work/out.txt" ||
  fail "the summary says nothing of the bands: $(cat "$work/out.txt")"
for text in "what it found" "radial core: core" "chosen model: " "report: $work/demo/report.md"; do
  grep -qF "$text" "$work/out.txt" || fail "the summary lacks '$text': $(cat "$work/out.txt")"
done
[ -s "$work/demo/report.md" ] || fail "no report.md"
h5ls "$work/demo/demo.h5/spectra/power" >/dev/null || fail "no /spectra in the demo's run file"
# A model is predicted, and has a column in the comparison, only where its fit determines its
# dynamics; the summary says what the chosen fit determines or that it forecasts nothing.
fits=""
if h5ls "$work/demo/demo.h5" | grep -q '^fits '; then fits=$(h5ls "$work/demo/demo.h5/fits" | awk '{print $1}'); fi
for m in $fits; do
  determined=$(h5dump -a "/fits/$m/dynamics_determined" "$work/demo/demo.h5" | awk '/\(0\)/ {print $2}')
  if [ "$determined" = 1 ]; then
    h5ls "$work/demo/demo.h5/predictions/$m/c_small" >/dev/null || fail "fit of $m determines its dynamics but was not predicted"
    grep -qF " $m |" "$work/demo/report.md" || fail "no column for $m"
  elif h5ls "$work/demo/demo.h5/predictions/$m" >/dev/null 2>&1; then
    fail "fit of $m does not determine its dynamics, yet it was predicted"
  fi
done
grep -qE "its fit determines:|it forecasts nothing: |no forecast" "$work/out.txt" ||
  fail "the summary does not say what the fit determines: $(cat "$work/out.txt")"
echo "demo: 1 passed, 0 failed"
