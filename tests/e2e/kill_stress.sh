# SIGKILL at random moments of a run that flushes a frame every ~100 steps: every killed run
# file must still read whole (h5dump walks every object). Compressed appendable chunks failed
# this about one time in five; the run file's appendable datasets are unfiltered for it.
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
  h5dump "$work/k.h5" >/dev/null 2>&1 || fail "kill $i left an unreadable run file"
done
echo "kill_stress: $kills passed, 0 failed"
