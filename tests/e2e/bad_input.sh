# Bad input: a one-line message naming the key or file, and a non-zero exit.
source "$(dirname "$0")/common.sh"
tiny=$src/tests/scenes/tiny.toml
expect_error 2 "nope.toml" "$drumseg" run "$work/nope.toml" -o "$work/x.h5"
expect_error 2 "drum.radiuss" "$drumseg" run "$tiny" -o "$work/x.h5" --set drum.radiuss=1
expect_error 2 "drum.radius" "$drumseg" run "$tiny" -o "$work/x.h5" --set drum.radius=-1
expect_error 2 "contact.scaling" "$drumseg" run "$tiny" -o "$work/x.h5" --set contact.scaling=linear
expect_error 2 "time.dt_fraction" "$drumseg" run "$tiny" -o "$work/x.h5" --set time.dt_fraction=1.0
expect_error 2 "x.h5.ckpt" "$drumseg" run "$tiny" -o "$work/x.h5" --resume
expect_error 2 "drum.rotation_rate" "$drumseg" run "$tiny" -o "$work/x.h5" --set drum.rotation_rate=0
expect_error 2 "drum.length" "$drumseg" run "$src/tests/scenes/periodic.toml" -o "$work/x.h5" --set drum.length=0.03 --set grains.n_small=80 --set grains.n_large=10
printf 'seed = 1\n[drum]\nradius = "wide"\n' > "$work/typed.toml"
expect_error 2 "drum.radius" "$drumseg" run "$work/typed.toml" -o "$work/x.h5"
printf '[drum\nradius = 1\n' > "$work/syntax.toml"
expect_error 2 "syntax.toml" "$drumseg" run "$work/syntax.toml" -o "$work/x.h5"
expect_error 2 "friction.SS" "$drumseg" contacts "$tiny" --set friction.SS=-0.1
expect_error 2 "contact.spring_stiffness_ratio" "$drumseg" run "$tiny" -o "$work/x.h5" --set contact.tangential=spring --set contact.spring_stiffness_ratio=-1
# Resuming with a changed physical key is refused with the key named.
"$drumseg" run "$tiny" -o "$work/ok.h5" --set time.rotations=0.05 2>/dev/null
expect_error 2 "friction.SS" "$drumseg" run "$tiny" -o "$work/ok.h5" --set friction.SS=0.9 --resume
# A new run never replaces an existing run file silently.
expect_error 2 "ok.h5: exists" "$drumseg" run "$tiny" -o "$work/ok.h5" --set time.rotations=0.05
# A deliberately unstable step (allowed) blows up and is stopped by the guard: exit 3.
expect_error 3 "unstable" "$drumseg" run "$tiny" -o "$work/boom.h5" --set time.dt_fraction=1.0 --set time.allow_unstable=true
h5ls "$work/boom.h5" >/dev/null || fail "the unstable run left no readable run file"
echo "bad_input: $passed passed, 0 failed"
