# A run killed (SIGKILL) at an arbitrary moment leaves a run file that opens with its completed
# frames (or its safe copy, see dem/run.hpp) and a checkpoint; resuming it gives bitwise the run
# that was never killed.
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
  readable_after_kill "$work/killed.h5" || fail "neither the run file nor its safe copy reads after SIGKILL at ${delay}s"
  [ -f "$work/killed.h5.ckpt" ] || fail "no checkpoint after SIGKILL at ${delay}s"
  "$drumseg" run "$scene" -o "$work/killed.h5" --set time.rotations=$rot --resume 2>/dev/null
  same_run "$work/straight.h5" "$work/killed.h5"
done
# A run file broken as a kill inside HDF5's metadata writes can leave it: --resume restores the
# copy kept at the last checkpoint and the run still ends bitwise as the straight one.
rm -f "$work/broken.h5" "$work/broken.h5.ckpt" "$work/broken.h5.safe"
"$drumseg" run "$scene" -o "$work/broken.h5" --set time.rotations=0.3 2>/dev/null
head -c 3000 "$work/broken.h5" > "$work/cut.h5" && mv "$work/cut.h5" "$work/broken.h5"
if h5dump "$work/broken.h5" >/dev/null 2>&1; then fail "the cut run file still reads"; fi
"$drumseg" run "$scene" -o "$work/broken.h5" --set time.rotations=$rot --resume 2>/dev/null
same_run "$work/straight.h5" "$work/broken.h5"
echo "kill_resume: 4 passed, 0 failed"
