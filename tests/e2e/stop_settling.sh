# SIGTERM while the bed settles stops the run at once with a checkpoint (exit 130), as it does while
# the drum turns; the resumed run equals a straight one bitwise. The demo drum settles for seconds.
source "$(dirname "$0")/common.sh"
scene=$src/examples/demo.toml
args=(--set time.rotations=0.05 --set output.sample_interval=0.025 --set output.snapshot_interval=0.05 --threads 2)
"$drumseg" run "$scene" -o "$work/straight.h5" "${args[@]}" 2>/dev/null
"$drumseg" run "$scene" -o "$work/stopped.h5" "${args[@]}" 2> "$work/log" &
pid=$!
for _ in $(seq 200); do grep -q "settling" "$work/log" && break; sleep 0.05; done
grep -q "settling" "$work/log" || fail "the run never said it was settling: $(cat "$work/log")"
kill -TERM $pid
rc=0
wait $pid || rc=$?
grep -q "settled after" "$work/log" && fail "the stop waited for the end of settling: $(cat "$work/log")"
[ "$rc" = 130 ] || fail "a run stopped while settling exited $rc, not 130: $(tail -2 "$work/log")"
grep -q "interrupted while settling" "$work/log" || fail "no interruption message: $(tail -2 "$work/log")"
"$drumseg" run "$scene" -o "$work/stopped.h5" "${args[@]}" --resume 2>/dev/null
same_run "$work/straight.h5" "$work/stopped.h5"
echo "stop_settling: 1 passed, 0 failed"
