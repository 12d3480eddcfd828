# The same seed gives the same run file, and 1 and 2 threads give bitwise equal runs.
source "$(dirname "$0")/common.sh"
scene=$src/tests/scenes/threads.toml
"$drumseg" run "$scene" -o "$work/t1.h5" --threads 1 2>/dev/null
"$drumseg" run "$scene" -o "$work/t2.h5" --threads 2 2>/dev/null
"$drumseg" run "$scene" -o "$work/t2b.h5" --threads 2 2>/dev/null
same_run "$work/t1.h5" "$work/t2.h5"
same_run "$work/t2.h5" "$work/t2b.h5"
"$drumseg" run "$scene" -o "$work/seed.h5" --threads 2 --set seed=99 2>/dev/null
if h5diff -q "$work/t2.h5" "$work/seed.h5" /series /series; then fail "another seed gave the same run"; fi
echo "threads: 3 passed, 0 failed"
