# `drumseg contacts`: the table and its JSON for the three scaling modes of run C.
source "$(dirname "$0")/common.sh"
for mode in as_printed consistent exact_restitution; do
  "$drumseg" contacts "$src/examples/run_c.toml" --set contact.scaling=$mode > "$work/$mode.txt"
  grep -q "scaling = $mode" "$work/$mode.txt" || fail "$mode: table does not name the mode"
  "$drumseg" contacts "$src/examples/run_c.toml" --set contact.scaling=$mode --json > "$work/$mode.json"
  for key in '"pairs"' '"SS"' '"SL"' '"LL"' '"SW"' '"LW"' '"k"' '"gamma"' '"t_c"' '"e_analytic"' '"e_simulated"' '"dt"' '"dt_limit"'; do
    grep -q "$key" "$work/$mode.json" || fail "$mode: JSON lacks $key"
  done
done
# consistent scaling: S-S stiffness 120 N/m and dt = t_c,min / 30 = 3.98465e-05 s (DESIGN.md)
grep -q '"SS": {"r_eff": 0.0012, "m_eff": [0-9.e-]*, "k": 120,' "$work/consistent.json" || fail "S-S stiffness is not 120 N/m"
grep -q '"dt": 3.98464987' "$work/consistent.json" || fail "dt is not 3.98465e-05 s"
echo "contacts: 3 passed, 0 failed"
