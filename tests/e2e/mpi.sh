# The slab backend on MPI ranks (dem/slab_backend.hpp): the run file and the checkpoint are bitwise
# those of the CPU backend on 1 thread for 1 (`--backend slab`, no launcher), 2 and 3 ranks, with
# caps and around a periodic axis, and for 2 ranks of 2 threads; grains thrown along the axis cross the slabs' faces and the
# periodic ends, and still give the CPU backend's run; a run checkpointed on 2 ranks resumes on 3
# as if never stopped; a SIGTERM to one rank stops every rank at one checkpoint, which resumes
# bitwise; so does the last checkpoint of a run one of whose ranks was killed; what the slabs cannot
# take is refused in one line naming the rank count.
source "$(dirname "$0")/common.sh"
# CI runs as root; ranks oversubscribe the cores and talk through shared memory.
mpi=(mpirun -q --allow-run-as-root --oversubscribe --bind-to none --mca btl self,vader)
caps=$src/tests/scenes/tiny.toml
ring=$src/tests/scenes/periodic.toml
# A short settling and frames, snapshots and checkpoints every few hundred steps.
quick=(--set fill.max_settle_time=0.1 --set output.sample_interval=0.01 --set output.snapshot_interval=0.02
  --set output.checkpoint_interval=0.02)
short=("${quick[@]}" --set time.rotations=0.04)
# Longer than its diameter, the periodic drum is sorted in the axial order (6 cell layers).
long=(--set drum.length=0.08)
"$drumseg" run "$caps" -o "$work/caps.h5" --threads 1 "${short[@]}" 2>/dev/null
"$drumseg" run "$caps" -o "$work/caps_slab1.h5" --backend slab "${short[@]}" 2>/dev/null
same_run "$work/caps.h5" "$work/caps_slab1.h5"
for n in 2 3; do
  "${mpi[@]}" -np "$n" "$drumseg" run "$caps" -o "$work/caps_$n.h5" "${short[@]}" 2>"$work/caps_$n.log"
  same_run "$work/caps.h5" "$work/caps_$n.h5"
done
grep -q "slab backend: 3 ranks" "$work/caps_3.log" || fail "the 3-rank run did not say it ran on slabs: $(cat "$work/caps_3.log")"
"$drumseg" run "$ring" -o "$work/ring.h5" --threads 1 "${short[@]}" "${long[@]}" 2>/dev/null
for n in 2 3; do
  "${mpi[@]}" -np "$n" "$drumseg" run "$ring" -o "$work/ring_$n.h5" "${short[@]}" "${long[@]}" 2>/dev/null
  same_run "$work/ring.h5" "$work/ring_$n.h5"
done

# 2 ranks x 2 threads (each rank's ~3,400 pairs evaluated on its threads; OpenMP's threads wait
# passively, since the ranks' threads oversubscribe the cores).
wide=$src/tests/scenes/threads.toml
brief=(--set time.rotations=0.01 --set fill.max_settle_time=0.02)
"$drumseg" run "$wide" -o "$work/wide.h5" --threads 1 "${brief[@]}" 2>/dev/null
"${mpi[@]}" -x OMP_WAIT_POLICY=passive -np 2 "$drumseg" run "$wide" -o "$work/wide_2x2.h5" --threads 2 "${brief[@]}" \
  2>/dev/null
same_run "$work/wide.h5" "$work/wide_2x2.h5"

# Thrown along the axis at 0.3 m/s, half each way, the periodic drum's grains would travel 3 cm of its
# 8 in the run's 0.1 s; in the dense bed they collide at once, and some 30 cross a face, half of them
# the periodic ends.
"$drumseg" run "$ring" -o "$work/still.h5" "${quick[@]}" --set time.rotations=0 "${long[@]}" 2>/dev/null
"$drumseg" export-state "$work/still.h5" "$work/still.data" >/dev/null
awk '/^Velocities$/ { v = 1; print; next } v && NF == 7 { $4 = ($1 % 2 ? 0.3 : -0.3) } { print }' \
  "$work/still.data" >"$work/thrown.data"
thrown=(--set initial.from="$work/thrown.data" "${quick[@]}" --set time.rotations=0.05 "${long[@]}")
"$drumseg" run "$ring" -o "$work/thrown.h5" --threads 1 "${thrown[@]}" 2>/dev/null
"${mpi[@]}" -np 3 "$drumseg" run "$ring" -o "$work/thrown_3.h5" "${thrown[@]}" 2>"$work/thrown_3.log"
same_run "$work/thrown.h5" "$work/thrown_3.h5"
crossing=$(sed -n 's/.*slab backend: 3 ranks, \([0-9]*\) grains crossed a face, \([0-9]*\) of them the periodic ends.*/\1 \2/p' \
  "$work/thrown_3.log")
read -r crossed wrapped <<<"${crossing:-0 0}"
[ "$crossed" -ge 20 ] && [ "$wrapped" -ge 5 ] ||
  fail "thrown grains: $crossed crossed a face, $wrapped the periodic ends: $(cat "$work/thrown_3.log")"

# 2 ranks to half the run, 3 ranks on to its end: the straight run.
"${mpi[@]}" -np 2 "$drumseg" run "$caps" -o "$work/split.h5" "${quick[@]}" --set time.rotations=0.02 2>/dev/null
"${mpi[@]}" -np 3 "$drumseg" run "$caps" -o "$work/split.h5" "${short[@]}" --resume 2>/dev/null
same_run "$work/caps.h5" "$work/split.h5"

# SIGTERM to one rank, as mpirun forwards an interrupt: every rank stops at the same checkpoint
# (exit 130), and the run resumes from it, bitwise, on another rank count.
long_run=("${quick[@]}" --set time.rotations=0.15)
"$drumseg" run "$caps" -o "$work/long.h5" --threads 1 "${long_run[@]}" 2>/dev/null
# Starts a 2-rank run of long_run into $1 and sends signal $2 to one of its ranks once the bed has
# settled; the launcher's exit code in $rc.
signal_a_rank() {
  "${mpi[@]}" -np 2 "$drumseg" run "$caps" -o "$work/$1.h5" "${long_run[@]}" 2>"$work/$1.log" &
  local launcher=$! rank
  for _ in $(seq 600); do
    grep -q "^drumseg run: settle" "$work/$1.log" 2>/dev/null && break
    sleep 0.05
  done
  rank=$(pgrep -P "$launcher" -f drumseg | tail -n 1)
  [ -n "$rank" ] || fail "no rank process of mpirun $launcher"
  kill "-$2" "$rank"
  set +e
  wait "$launcher"
  rc=$?
  set -e
}
signal_a_rank stop TERM
[ "$rc" = 130 ] || fail "a SIGTERM to one rank: exit $rc, expected 130: $(cat "$work/stop.log")"
grep -q "interrupted at rotation" "$work/stop.log" || fail "no interruption message: $(cat "$work/stop.log")"
"${mpi[@]}" -np 3 "$drumseg" run "$caps" -o "$work/stop.h5" "${long_run[@]}" --resume 2>/dev/null
same_run "$work/long.h5" "$work/stop.h5"
# A rank killed mid-run (mpirun then ends the others) leaves the last checkpoint, which resumes bitwise.
signal_a_rank killed KILL
[ "$rc" != 0 ] || fail "a run with a killed rank exited 0"
[ -f "$work/killed.h5.ckpt" ] || fail "a run with a killed rank left no checkpoint"
"${mpi[@]}" -np 2 "$drumseg" run "$caps" -o "$work/killed.h5" "${long_run[@]}" --resume 2>/dev/null
same_run "$work/long.h5" "$work/killed.h5"

expect_error 2 "5 ranks" "${mpi[@]}" -np 5 "$drumseg" run "$caps" -o "$work/x.h5" "${short[@]}"
expect_error 2 "spring\" on 2 ranks" "${mpi[@]}" -np 2 "$drumseg" run "$caps" -o "$work/x.h5" \
  --set contact.tangential=spring
expect_error 2 "drum.length: 2 ranks" "${mpi[@]}" -np 2 "$drumseg" run "$ring" -o "$work/x.h5"
[ ! -e "$work/x.h5" ] || fail "a refused run left a run file"
echo "mpi: $((passed + 14)) passed, 0 failed"
