# The campaign driver (scripts/reproduce.sh) on examples/reproduce/tiny.campaign: a straight
# campaign; one stopped (SIGTERM, what --stop sends) mid-run and run again, bitwise the straight one; finished runs
# skipped; a job array's task; resuming under another commit allowed only when it records the
# fingerprint alike; bad campaign files refused with file and line.
source "$(dirname "$0")/common.sh"
export DRUMSEG=$drumseg
driver=$src/scripts/reproduce.sh
campaign=$src/examples/reproduce/tiny.campaign
drive() { bash "$driver" "$campaign" --threads 1 "$@"; }

[ "$(drive --dir "$work/a" --list | tr '\n' ' ')" = "tiny_s1 tiny_s2 tiny_rest_s3 " ] || fail "--list: $(drive --dir "$work/a" --list)"

drive --dir "$work/a" --results "$work/ra" > "$work/a.log" 2>&1 || fail "straight campaign: $(tail -3 "$work/a.log")"
for id in tiny_s1 tiny_s2 tiny_rest_s3; do
  [ -f "$work/a/$id/done" ] || fail "$id: not done"
  for f in "$id.h5" "$id.spectrum.json" "$id.analyse.json" "$id.md"; do [ -s "$work/ra/$f" ] || fail "results: no $f"; done
  h5diff -q "$work/a/$id/run.h5" "$work/ra/$id.h5" /fields /fields || fail "$id: the compact copy's fields differ"
done
# +keep=z: snapshots of z alone; without it, none.
h5ls "$work/ra/tiny_s1.h5/snapshots/00000" | grep -q '^z ' || fail "tiny_s1: no z in the compact snapshots"
if h5ls "$work/ra/tiny_s1.h5/snapshots/00000" | grep -q '^x '; then fail "tiny_s1: x kept though +keep=z"; fi
if h5ls "$work/ra/tiny_rest_s3.h5" | grep -q snapshots; then fail "tiny_rest_s3: snapshots kept without +keep"; fi
grep -q 'campaign: nothing left to run' "$work/a.log" || fail "no closing status"
grep -q '^| tiny | 2 |' "$work/ra/summary.md" || fail "summary.md has no row for tiny's two seeds: $(cat "$work/ra/summary.md")"
# The tiny runs are too short for a band to stand out of the noise: no bands, so no arrest either.
grep -q '^| tiny_s1 | .* | 0 (0 + 0) | - - | - | no |' "$work/ra/summary.md" ||
  fail "tiny_s1: a bed without bands is not reported unarrested: $(grep '^| tiny_s1 |' "$work/ra/summary.md")"
# The table's band events are the run's analysed events.
events=$(grep -c '"type": "' "$work/ra/tiny_s1.analyse.json" || true)
grep '^| tiny_s1 |' "$work/ra/summary.md" | grep -qE "\| $events \([^)]*\) \|\$" ||
  fail "summary.md's band events for tiny_s1 are not its $events events: $(grep '^| tiny_s1 |' "$work/ra/summary.md")"

# Stopped while its first run rotates, then run again: every run file as the straight campaign's.
bash "$driver" "$campaign" --threads 1 --dir "$work/b" --results "$work/rb" > "$work/b.log" 2>&1 &
pid=$!
# Stopped once tiny_s1 has checkpointed while rotating (the run file is locked while written;
# each checkpoint is a closed file, renamed into place).
step() { h5dump -a /state/step "$work/b/tiny_s1/run.h5.ckpt" 2>/dev/null | sed -n 's/^ *(0): *\([0-9]*\).*/\1/p'; }
for _ in $(seq 3000); do [ "$(step)" -gt 0 ] 2>/dev/null && break; sleep 0.01; done
kill -TERM $pid
rc=0
wait $pid || rc=$?
[ "$rc" = 130 ] || fail "stopped driver exited $rc, not 130: $(tail -3 "$work/b.log")"
status=$(drive --dir "$work/b" --status)
grep -q '^  tiny_s1 *interrupted *rotation [0-9.]* / 1$' <<<"$status" || fail "--status after the stop: $status"
grep -q '^campaign: .* particle-steps left' <<<"$status" || fail "--status has no total: $status"
drive --dir "$work/b" --results "$work/rb" > "$work/b2.log" 2>&1 || fail "resumed campaign: $(tail -3 "$work/b2.log")"
for id in tiny_s1 tiny_s2 tiny_rest_s3; do same_run "$work/a/$id/run.h5" "$work/b/$id/run.h5"; done

# Finished runs are skipped, their files untouched.
before=$(stat -c %Y.%s "$work/b/tiny_s1/run.h5")
drive --dir "$work/b" --results "$work/rb" > "$work/b3.log" 2>&1 || fail "third pass failed"
grep -q 'tiny_s1: done' "$work/b3.log" || fail "finished run not reported as done"
[ "$(stat -c %Y.%s "$work/b/tiny_s1/run.h5")" = "$before" ] || fail "a finished run was run again"

# A job array's task runs one run alone.
drive --dir "$work/c" --results "$work/rc" --index 2 > "$work/c.log" 2>&1 || fail "--index 2: $(tail -3 "$work/c.log")"
[ -f "$work/c/tiny_rest_s3/done" ] && [ ! -d "$work/c/tiny_s1" ] || fail "--index 2 did not run tiny_rest_s3 alone"
expect_error 2 "--index 3" drive --dir "$work/c" --index 3

# Another commit continues a run when it records the fingerprint bitwise alike, and not otherwise.
DRUMSEG_CAMPAIGN_COMMIT=aaa drive --dir "$work/d" --results "$work/rd" --only tiny_s1 > /dev/null 2>&1
rm "$work/d/tiny_s1/done"
DRUMSEG_CAMPAIGN_COMMIT=bbb drive --dir "$work/d" --results "$work/rd" --only tiny_s1 > "$work/d.log" 2>&1 ||
  fail "resume under an alike commit refused: $(tail -2 "$work/d.log")"
grep -q 'records the fingerprint bitwise as aaa' "$work/d.log" || fail "no fingerprint check logged: $(cat "$work/d.log")"
rm "$work/d/tiny_s1/done"
cp "$work/a/tiny_rest_s3/fingerprint.h5" "$work/d/tiny_s1/fingerprint.h5"  # as if aaa had recorded otherwise
expect_error 2 "cannot resume: it was recorded by aaa" env DRUMSEG_CAMPAIGN_COMMIT=ccc bash "$driver" "$campaign" \
  --threads 1 --dir "$work/d" --results "$work/rd" --only tiny_s1

# Bad campaign files: the file and line.
printf 'tiny tests/scenes/tiny.toml 1\ntiny tests/scenes/tiny.toml 1\n' > "$work/twice.campaign"
expect_error 2 "twice.campaign:2: run tiny_s1 listed twice" bash "$driver" "$work/twice.campaign" --dir "$work/e"
printf 'tiny tests/scenes/none.toml 1\n' > "$work/none.campaign"
expect_error 2 "none.campaign:1: tests/scenes/none.toml: no such scene file" bash "$driver" "$work/none.campaign" --dir "$work/e"
printf 'tiny tests/scenes/tiny.toml x\n' > "$work/seeds.campaign"
expect_error 2 "seeds.campaign:1: seeds 'x'" bash "$driver" "$work/seeds.campaign" --dir "$work/e"
expect_error 2 "no driver running" bash "$driver" "$campaign" --dir "$work/e" --stop
# Reaching here, the 20 checks guarded by fail above passed too.
echo "reproduce: $((passed + 20)) passed, 0 failed"
