# N rotations straight equal N/2, stop, resume to N: bitwise fields, snapshots and final state.
source "$(dirname "$0")/common.sh"
scene=$src/tests/scenes/tiny.toml
"$drumseg" run "$scene" -o "$work/straight.h5" --set time.rotations=0.2 2>/dev/null
"$drumseg" run "$scene" -o "$work/split.h5" --set time.rotations=0.1 2>/dev/null
"$drumseg" run "$scene" -o "$work/split.h5" --set time.rotations=0.2 --resume 2>/dev/null
same_run "$work/straight.h5" "$work/split.h5"
frames=$(h5ls "$work/split.h5/fields/t" | sed 's/.*{\([0-9]*\)\/.*/\1/')
[ "$frames" = 5 ] || fail "expected 5 frames (0, 0.05, ..., 0.2 rotations), got $frames"
echo "restart: 1 passed, 0 failed"
