# drumseg fit and select on a small continuum run: the JSON they print, the /fits they write, and
# one-line errors with exit 2 for an unknown model, a missing file and a window outside the run.
source "$(dirname "$0")/common.sh"
run=$work/ch.h5
"$drumseg" solve "$src/examples/continuum/cahn_hilliard.toml" -o "$run" --set drum.length=0.16 --set grid.cells=16 \
  --set solver.rotations=60 --set solver.output_interval=2 >/dev/null

out=$("$drumseg" fit "$run" --model cahn_hilliard --json)
for key in '"parameters"' '"D0": {"value"' '"stderr"' '"misfit"' '"aic"' '"bic"' '"holdout_error"' '"converged": true'; do
  grep -qF -- "$key" <<<"$out" || fail "fit --json lacks $key: $out"
done
h5ls -r "$run" | grep -q '^/fits/cahn_hilliard/end_state ' || fail "no /fits/cahn_hilliard/end_state"
fd=$("$drumseg" fit "$run" --model cahn_hilliard --jacobian fd --json)
# Noise-free data of D0 = 5e-5: both Jacobians recover it (to the solver's precision).
for j in "$out" "$fd"; do
  grep -qE '"D0": \{"value": (4\.99|5\.00)[0-9]*e-05' <<<"$j" || fail "D0 not recovered: $j"
done

sel=$("$drumseg" select "$run" --json)
for key in '"ranking": [{"model"' '"chosen": "cahn_hilliard"' '"holdout_error"' '"reason"'; do
  grep -qF -- "$key" <<<"$sel" || fail "select --json lacks $key: $sel"
done
for m in cahn_hilliard aranson_tsimring core_mediated; do
  h5ls "$run/fits" | grep -q "^$m " || fail "select wrote no /fits/$m"
done

expect_error 2 'unknown model "bogus"' "$drumseg" fit "$run" --model bogus
expect_error 2 "$work/none.h5: no such file" "$drumseg" fit "$work/none.h5" --model cahn_hilliard
expect_error 2 "--from 500 is outside the run" "$drumseg" fit "$run" --model cahn_hilliard --from 500
expect_error 2 "--to 90 is outside the run" "$drumseg" select "$run" --to 90
expect_error 2 "--start nope: not a parameter of cahn_hilliard" "$drumseg" fit "$run" --model cahn_hilliard --start nope=1
echo "fit_select: ok ($passed error cases)"
