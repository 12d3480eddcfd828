# A run killed (SIGKILL) at an arbitrary moment leaves a run file that opens with its completed
# frames and a checkpoint; resuming it gives bitwise the run that was never killed.
source "$(dirname "$0")/common.sh"
scene=$src/tests/scenes/tiny.toml
rot=0.6
"$drumseg" run "$scene" -o "$work/straight.h5" --set time.rotations=$rot 2>/dev/null
# Each kill waits for the first checkpoint (the poured state) and then 0, 0.5 or 0.9 s more: the
# first lands while settling (resumed by settling again from the poured state), the others while
# rotating. Waiting for the checkpoint keeps a loaded machine from killing before the run starts.
for delay in 0 0.5 0.9; do
  rm -f "$work/killed.h5" "$work/killed.h5.ckpt"
  "$drumseg" run "$scene" -o "$work/killed.h5" --set time.rotations=$rot 2>/dev/null &
  pid=$!
  for _ in $(seq 300); do [ -f "$work/killed.h5.ckpt" ] && break; sleep 0.01; done
  sleep $delay
  kill -9 $pid 2>/dev/null || true
  wait $pid 2>/dev/null || true
  h5ls "$work/killed.h5/fields/t" >/dev/null || fail "run file unreadable after SIGKILL at ${delay}s"
  [ -f "$work/killed.h5.ckpt" ] || fail "no checkpoint after SIGKILL at ${delay}s"
  "$drumseg" run "$scene" -o "$work/killed.h5" --set time.rotations=$rot --resume 2>/dev/null
  same_run "$work/straight.h5" "$work/killed.h5"
done
echo "kill_resume: 3 passed, 0 failed"
