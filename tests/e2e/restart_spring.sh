# The spring law's contact history through a checkpoint: N rotations straight equal N/2, stop,
# resume to N, bitwise (fields, snapshots, final state); and its checkpoint holds the springs.
source "$(dirname "$0")/common.sh"
scene=$src/tests/scenes/tiny.toml
law=(--set contact.tangential=spring)
"$drumseg" run "$scene" -o "$work/straight.h5" "${law[@]}" --set time.rotations=0.2 2>/dev/null
"$drumseg" run "$scene" -o "$work/split.h5" "${law[@]}" --set time.rotations=0.1 2>/dev/null
rows=$(h5dump -a /state/spring_rows "$work/split.h5.ckpt" | awk '/\(0\)/{print $2}')
[ "${rows:-0}" -gt 0 ] || fail "the checkpoint of a spring run holds no live springs (spring_rows = ${rows:-none})"
"$drumseg" run "$scene" -o "$work/split.h5" "${law[@]}" --set time.rotations=0.2 --resume 2>/dev/null
same_run "$work/straight.h5" "$work/split.h5"
echo "restart_spring: 1 passed, 0 failed"
