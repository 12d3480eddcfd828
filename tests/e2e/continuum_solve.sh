# drumseg solve on every example model file (shortened), the run-file layout, --json, bad input
# and the explicit step: refused above the stability limit, and a forced one detected, non-zero
# exit and no run file.
source "$(dirname "$0")/common.sh"
ex=$src/examples/continuum
short=(--set solver.rotations=40 --set solver.output_interval=10)
for name in cahn_hilliard aranson_tsimring_oscillating aranson_tsimring_stationary core_mediated_arrest; do
  json=$("$drumseg" solve "$ex/$name.toml" -o "$work/$name.h5" "${short[@]}" --json)
  for key in mass_drift steps rhs_evaluations wall_seconds band_count_final; do
    grep -q "\"$key\": " <<<"$json" || fail "$name: --json lacks $key: $json"
  done
  for ds in /fields/z /fields/t /fields/rotations /fields/c_small /series/time /series/rotations /series/delta_seg \
            /series/delta_left /series/delta_right /series/band_count /series/mass /scene/toml /scene/source; do
    h5ls "$work/$name.h5$ds" >/dev/null 2>&1 || fail "$name: $ds missing"
  done
  h5ls "$work/$name.h5/fields/c_small" | grep -q "{5/Inf, " || fail "$name: expected 5 frames of c_small"
  passed=$((passed + 1))
done
h5ls "$work/aranson_tsimring_oscillating.h5/fields/angle" >/dev/null || fail "aranson_tsimring: /fields/angle missing"
# The oscillating example in full (0.3 s) through the CLI: `spectrum` flags its saturated frames (from
# rotation 27, tests/continuum/saturated_oscillation_test.cpp), and not with the angle flux off.
osc=$ex/aranson_tsimring_oscillating.toml
"$drumseg" solve "$osc" -o "$work/osc_full.h5" 2>/dev/null
"$drumseg" spectrum "$work/osc_full.h5" --from 27 --json | grep -qF '"oscillating": true' || fail "the oscillating example is not flagged"
"$drumseg" solve "$osc" -o "$work/osc_off.h5" --set angle_flux=0 2>/dev/null
"$drumseg" spectrum "$work/osc_off.h5" --from 27 --json | grep -qF '"oscillating": false' || fail "angle_flux = 0 is flagged"
h5ls "$work/core_mediated_arrest.h5/fields/core_small" >/dev/null || fail "core_mediated: /fields/core_small missing"
h5dump -a /scene/chi "$work/core_mediated_arrest.h5" | grep -q "0.7" || fail "core_mediated: /scene chi attribute"
passed=$((passed + 1))
ch=$ex/cahn_hilliard.toml
expect_error 2 "D00: unknown key" "$drumseg" solve "$ch" -o "$work/e.h5" --set D00=1
expect_error 2 "solver.rtool: unknown key" "$drumseg" solve "$ch" -o "$work/e.h5" --set solver.rtool=1
expect_error 2 "xi: must be > 0" "$drumseg" solve "$ch" -o "$work/e.h5" --set xi=-1
expect_error 2 "solver.method: must be one of" "$drumseg" solve "$ch" -o "$work/e.h5" --set solver.method=euler
expect_error 2 "unknown model" "$drumseg" solve "$ch" -o "$work/e.h5" --set model=allen_cahn
expect_error 2 "nope.toml" "$drumseg" solve "$work/nope.toml" -o "$work/e.h5"
expect_error 2 "exists" "$drumseg" solve "$ch" -o "$work/cahn_hilliard.h5"
# SUNDIALS' own reason and the time reached.
expect_error 3 "CV_TOO_MUCH_WORK" "$drumseg" solve "$ch" -o "$work/e.h5" --set solver.max_steps=3
# The explicit step: above the limit refused; forced, the blow-up is detected and nothing is written.
tiny=(--set grid.cells=32 --set solver.method=explicit --set solver.rotations=50 --set solver.output_interval=50)
"$drumseg" solve "$ch" -o "$work/ok.h5" "${tiny[@]}" --json | grep -q '"dt_limit"' || fail "explicit run at the default step"
expect_error 2 "stability limit" "$drumseg" solve "$ch" -o "$work/e.h5" "${tiny[@]}" --set solver.dt=100.0
expect_error 3 "blew up" "$drumseg" solve "$ch" -o "$work/boom.h5" "${tiny[@]}" --set solver.dt=100.0 --set solver.allow_unstable=true
[ ! -e "$work/boom.h5" ] && [ ! -e "$work/boom.h5.tmp" ] || fail "a blown-up run left a run file"
echo "continuum_solve: $passed passed, 0 failed"
