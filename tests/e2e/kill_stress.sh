# SIGKILL at random moments of a run that flushes a frame every ~100 steps: the run file must
# still read whole (h5dump walks every object), or, when the kill landed inside HDF5's metadata
# writes (measured: about 1 kill in 200 here), its safe copy must, and --resume must then give
# a run file that reads whole again. Compressed appendable chunks failed about one kill in five;
# the run file's appendable datasets are unfiltered for it.
source "$(dirname "$0")/common.sh"
kills=20
for i in $(seq $kills); do
  rm -f "$work/k.h5" "$work/k.h5.ckpt"
  "$drumseg" run "$src/tests/scenes/tiny.toml" -o "$work/k.h5" --set time.rotations=2 \
    --set output.sample_interval=0.002 --set output.snapshot_interval=0.01 --set fill.max_settle_time=0.05 2>/dev/null &
  pid=$!
  sleep "0.$((15 + RANDOM % 45))"
  kill -9 $pid 2>/dev/null || true
  wait $pid 2>/dev/null || true
  [ -f "$work/k.h5" ] || continue
  readable_after_kill "$work/k.h5" || fail "kill $i left neither a readable run file nor a safe copy"
  if ! h5dump "$work/k.h5" >/dev/null 2>&1; then
    "$drumseg" run "$src/tests/scenes/tiny.toml" -o "$work/k.h5" --resume --set time.rotations=2 \
      --set output.sample_interval=0.002 --set output.snapshot_interval=0.01 --set fill.max_settle_time=0.05 \
      2>"$work/resume.log" || fail "resume after kill $i failed: $(tail -n 1 "$work/resume.log")"
    h5dump "$work/k.h5" >/dev/null 2>&1 || fail "resume after kill $i did not repair the run file"
  fi
done
echo "kill_stress: $kills passed, 0 failed"
