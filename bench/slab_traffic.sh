#!/usr/bin/env bash
# The slab backend's traffic (dem/slab_backend.hpp): the bytes each rank sends, counted by the
# backend, not timed, on a spun-up drum. A finished run's checkpoint is resumed for a stretch on the
# CPU backend and on each rank count; the run files must be bitwise the CPU backend's (h5diff), and the
# backend's log line gives the bytes a rank sent a step (ghosts' motions, block sums), a list rebuild
# (grains that crossed a face, new ghosts) and a gather of the whole drum (each advance() call's end).
#   bench/slab_traffic.sh DRUMSEG RUN.h5 SCENE TO_ROTATIONS "RANKS..." [--set KEY=VALUE ...] > CSV
set -euo pipefail
drumseg=$1 run=$2 scene=$3 to=$4 counts=$5
shift 5
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi=(mpirun -q --allow-run-as-root --oversubscribe --bind-to none --mca btl self,vader)
copy() { cp "$run" "$work/$1.h5"; cp "$run.ckpt" "$work/$1.h5.ckpt"; }
copy cpu
"$drumseg" run "$scene" -o "$work/cpu.h5" --resume --set time.rotations="$to" "$@" 2>"$work/cpu.log"
echo "ranks,grains,steps,rebuilds,gathers,kB_per_step_per_rank,kB_per_rebuild_per_rank,kB_per_gather_per_rank,bitwise"
for n in $counts; do
  copy "r$n"
  "${mpi[@]}" -np "$n" "$drumseg" run "$scene" -o "$work/r$n.h5" --resume --set time.rotations="$to" "$@" \
    2>"$work/r$n.log"
  same=ok
  for g in /fields /series /snapshots; do h5diff -q "$work/cpu.h5" "$work/r$n.h5" $g $g >/dev/null || same=FAIL; done
  h5diff -q "$work/cpu.h5.ckpt" "$work/r$n.h5.ckpt" /state /state >/dev/null || same=FAIL
  grains=$(sed -n 's/^drumseg run: \([0-9]*\) grains, .*/\1/p' "$work/r$n.log")
  sed -n 's/.*sent per rank: \([0-9.e+-]*\) kB a step, \([0-9.e+-]*\) kB a rebuild, \([0-9.e+-]*\) kB a gather (\([0-9]*\) steps, \([0-9]*\) rebuilds, \([0-9]*\) gathers).*/\4 \5 \6 \1 \2 \3/p' \
    "$work/r$n.log" | while read -r steps rebuilds gathers step rebuild gather; do
    echo "$n,$grains,$steps,$rebuilds,$gathers,$step,$rebuild,$gather,$same"
  done
done
