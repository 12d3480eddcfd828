#!/usr/bin/env bash
# Runs a campaign: a list of scenes x seeds (examples/reproduce/*.campaign), each run one
# checkpointed `drumseg run` process, then each finished run's compact copy and analysis.
#
#   scripts/reproduce.sh CAMPAIGN                 run what is not done (resumes the interrupted), then analyse
#   scripts/reproduce.sh CAMPAIGN --background    the same, detached; log in DIR/driver.log
#   scripts/reproduce.sh CAMPAIGN --status        progress of every run and an ETA for the campaign
#   scripts/reproduce.sh CAMPAIGN --stop          SIGTERM to the running driver: its run checkpoints, it exits
#                                                 (Ctrl-C does the same in the foreground; a shell starts
#                                                 background jobs with SIGINT ignored, hence TERM)
#   scripts/reproduce.sh CAMPAIGN --list          the run ids, one a line (index 0, 1, ... for --index)
#   scripts/reproduce.sh CAMPAIGN --index K       run the K-th run alone (a job array's task; no analysis)
#   scripts/reproduce.sh CAMPAIGN --only ID       run that run alone
#   scripts/reproduce.sh CAMPAIGN --analyse       only the compact copies and analyses of finished runs
# Options: --dir DIR (raw run files; default $DRUMSEG_CAMPAIGNS/NAME, DRUMSEG_CAMPAIGNS defaulting
# to ~/drumseg-campaigns), --results DIR (compact results; default examples/reproduce/results/NAME),
# --threads N (default: all cores), --commit (git-commit each run's results as it completes).
#
# A campaign line: NAME SCENE SEEDS [+keep=COORDS] [KEY=VALUE ...]. SEEDS is 1-5 or 1,3,7; each
# KEY=VALUE is a `--set` of drumseg run; +keep=z|xz|xyz keeps snapshots (those coordinates, single
# precision) in the compact copy. The run id is NAME_sSEED.
#
# Resuming under another commit: each run stores, when it starts, the commit and a fingerprint (its
# own scene shrunk to a few hundred grains and a twentieth of a rotation, run by that commit). A run
# is continued by a different commit only if that commit records the fingerprint bitwise alike;
# otherwise the driver refuses, naming both commits, so that one run file never mixes two programs.
set -euo pipefail
# DRUMSEG_ROOT: the repository, when this runs as the campaign folder's copy (--background).
root=${DRUMSEG_ROOT:-$(cd "$(dirname "$0")/.." && pwd)}
# DRUMSEG runs the scenes (a program kept apart, so that rebuilding the tree cannot change a run);
# DRUMSEG_ANALYSER makes the compact copies and analyses (the newest analysis; rerun with --analyse).
drumseg=${DRUMSEG:-$root/build/apps/drumseg}
analyser=${DRUMSEG_ANALYSER:-$drumseg}

die() { echo "reproduce: $*" >&2; exit 2; }

[ $# -ge 1 ] || die "usage: scripts/reproduce.sh CAMPAIGN [--status|--stop|--list|--index K|--only ID|--analyse|--background] [--dir DIR] [--results DIR] [--threads N] [--commit]"
campaign=$1
shift
[ -f "$campaign" ] || die "$campaign: no such campaign file"
campaign=$(cd "$(dirname "$campaign")" && pwd)/$(basename "$campaign")
name=$(basename "$campaign" .campaign)

mode=run index="" only="" dir="" results="" threads=$(nproc) commit_results=0 background=0
while [ $# -gt 0 ]; do
  case $1 in
    --status|--stop|--list|--analyse) mode=${1#--} ;;
    --index) mode=one; index=${2:?--index needs a number}; shift ;;
    --only) mode=one; only=${2:?--only needs a run id}; shift ;;
    --dir) dir=${2:?--dir needs a folder}; shift ;;
    --results) results=${2:?--results needs a folder}; shift ;;
    --threads) threads=${2:?--threads needs a number}; shift ;;
    --commit) commit_results=1 ;;
    --background) background=1 ;;
    *) die "$1: unknown option" ;;
  esac
  shift
done
dir=${dir:-${DRUMSEG_CAMPAIGNS:-$HOME/drumseg-campaigns}/$name}
results=${results:-$root/examples/reproduce/results/$name}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)

# --- the campaign file --------------------------------------------------------------------------
ids=() scenes=() seeds=() sets=() keeps=()
expand_seeds() {
  local spec=$1 part
  for part in ${spec//,/ }; do
    if [[ $part =~ ^([0-9]+)-([0-9]+)$ ]]; then seq "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    elif [[ $part =~ ^[0-9]+$ ]]; then echo "$part"
    else return 1; fi
  done
}
line_no=0
while IFS= read -r line || [ -n "$line" ]; do
  line_no=$((line_no + 1))
  line=${line%%#*}
  read -r -a words <<< "$line"
  [ ${#words[@]} -eq 0 ] && continue
  [ ${#words[@]} -ge 3 ] || die "$campaign:$line_no: expected NAME SCENE SEEDS [+keep=...] [KEY=VALUE ...]"
  run_name=${words[0]} scene=${words[1]}
  [[ $run_name =~ ^[A-Za-z0-9_]+$ ]] || die "$campaign:$line_no: name '$run_name' must be letters, digits and _"
  [[ $scene = /* ]] || scene=$root/$scene
  [ -f "$scene" ] || die "$campaign:$line_no: ${words[1]}: no such scene file"
  seed_list=$(expand_seeds "${words[2]}") || die "$campaign:$line_no: seeds '${words[2]}' are not like 1-5 or 1,3"
  keep="" set_args=""
  for w in "${words[@]:3}"; do
    case $w in
      +keep=*) keep=${w#+keep=}; [[ $keep =~ ^[xyz]+$ ]] || die "$campaign:$line_no: $w: keep x, y and/or z" ;;
      +*) die "$campaign:$line_no: $w: unknown option (+keep=COORDS)" ;;
      *=*) set_args+=" $w" ;;
      *) die "$campaign:$line_no: $w: expected KEY=VALUE" ;;
    esac
  done
  for s in $seed_list; do
    id=${run_name}_s$s
    for known in "${ids[@]}"; do [ "$known" != "$id" ] || die "$campaign:$line_no: run $id listed twice"; done
    ids+=("$id") scenes+=("$scene") seeds+=("$s") sets+=("$set_args") keeps+=("$keep")
  done
done < "$campaign"
[ ${#ids[@]} -gt 0 ] || die "$campaign: lists no runs"

set_flags() {  # the --set flags of run $1
  local k=$1 kv
  printf '%s\n' --set "seed=${seeds[$k]}"
  for kv in ${sets[$k]}; do printf '%s\n' --set "$kv"; done
}

# --- state of a run -----------------------------------------------------------------------------
head_commit() {
  if [ -n "${DRUMSEG_CAMPAIGN_COMMIT:-}" ]; then echo "$DRUMSEG_CAMPAIGN_COMMIT"; return; fi
  local c
  c=$(git -C "$root" rev-parse HEAD 2>/dev/null) || { echo unknown; return; }
  git -C "$root" diff --quiet HEAD -- dem fields apps CMakeLists.txt 2>/dev/null || c+="-dirty"
  echo "$c"
}
state_of() {  # done | failed | interrupted | pending
  local d=$dir/$1
  if [ -f "$d/done" ]; then echo done
  elif [ -f "$d/failed" ]; then echo failed
  elif [ -f "$d/run.h5.ckpt" ]; then echo interrupted
  else echo pending; fi
}
# Rotations reached (at the last checkpoint; a run that is settling counts 0) and the last rate
# its log reported (p-steps/s, 0 if none yet).
progress_of() {
  local k=$1 d=$dir/${ids[$1]} step=0 rate
  if [ -f "$d/run.h5.ckpt" ]; then
    step=$( (h5dump -a /state/step "$d/run.h5.ckpt" 2>/dev/null || true) | sed -n 's/^ *(0): *\([0-9]*\).*/\1/p')
    (h5dump -a /state/settling "$d/run.h5.ckpt" 2>/dev/null || true) | grep '(0): 1' > /dev/null && step=0
  fi
  rate=$( (grep -a -o '[0-9.e+]* p-steps/s' "$d/log" 2>/dev/null || true) | tail -1 | awk '{print $1}')
  read -r _ _ _ _ spr aim < <(run_numbers "$k")
  awk -v s="${step:-0}" -v spr="$spr" -v a="$aim" -v r="${rate:-0}" 'BEGIN {printf "%.2f %g %s\n", (spr > 0 ? s / spr : 0), a, r}'
}

# The "run" numbers of `drumseg contacts --json` for run k:
# n_small n_large length particle_steps steps_per_rotation rotations.
run_numbers() {
  local k=$1
  mapfile -t flags < <(set_flags "$k")
  "$drumseg" contacts "${scenes[$k]}" "${flags[@]}" --json 2>/dev/null | sed -n 's/.*"run": {\(.*\)}.*/\1/p' |
    tr ',' '\n' | awk -F: '/"n_small"/ {ns = $2} /"n_large"/ {nl = $2} /"length"/ {l = $2} /"particle_steps"/ {c = $2}
      /"steps_per_rotation"/ {spr = $2} /"rotations"/ {r = $2}
      END {if (c == "") print "0 0 0 0 0 0"; else printf "%d %d %.10g %.0f %.10g %.10g\n", ns, nl, l, c, spr, r}'
}
cost_of() { run_numbers "$1" | awk '{print $4}'; }

# --- one run ------------------------------------------------------------------------------------
child=""
stop=0
on_signal() {
  stop=1
  [ -n "$child" ] && kill -TERM "$child" 2>/dev/null || true
}

fingerprint() {  # k out.h5: the run's scene shrunk to ~900 grains at its fill, run by this program
  local k=$1 out=$2 ns nl l c shrunk
  read -r ns nl l c _ _ < <(run_numbers "$k")
  [ "$((ns + nl))" -gt 0 ] || { echo "reproduce: ${ids[$k]}: drumseg contacts cannot read its scene" >&2; return 1; }
  shrunk=$(awk -v ns="$ns" -v nl="$nl" -v l="$l" 'BEGIN {
    f = 900 / (ns + nl); if (f > 1) f = 1
    s = int(ns * f + 0.5); g = int(nl * f + 0.5); if (ns > 0 && s == 0) s = 1; if (nl > 0 && g == 0) g = 1
    printf "%d %d %.10g", s, g, l * (s + g) / (ns + nl) }')
  read -r ns nl l <<< "$shrunk"
  mapfile -t flags < <(set_flags "$k")
  rm -f "$out" "$out.ckpt" "$out.safe"
  "$drumseg" run "${scenes[$k]}" -o "$out" --threads 1 "${flags[@]}" \
    --set grains.n_small="$ns" --set grains.n_large="$nl" --set drum.length="$l" --set output.slices=6 \
    --set time.rotations=0.05 --set output.sample_interval=0.01 --set output.snapshot_interval=0.05 \
    --set output.checkpoint_interval=0.05 --set fill.max_settle_time=0.05 --set output.label_time=0 \
    --overwrite > "$out.log" 2>&1 || { cat "$out.log" >&2; return 1; }
  rm -f "$out.ckpt" "$out.safe"
}
same_outputs() {  # a.h5 b.h5: the frames, series and snapshots bitwise alike
  local g
  for g in /fields /series /snapshots; do h5diff -q "$1" "$2" "$g" "$g" > /dev/null 2>&1 || return 1; done
}

run_one() {
  local k=$1 id=${ids[$1]} d=$dir/${ids[$1]} now rc resume=()
  mkdir -p "$d"
  case $(state_of "$id") in
    done) echo "reproduce: $id: done"; return 0 ;;
    failed) echo "reproduce: $id: failed before ($(cat "$d/failed")); remove $d to run it again"; return 0 ;;
  esac
  now=$(head_commit)
  if [ -f "$d/run.h5.ckpt" ]; then
    if [ "$(cat "$d/commit")" != "$now" ]; then
      fingerprint "$k" "$d/fingerprint_check.h5" || die "$id: the fingerprint scene failed under $now"
      same_outputs "$d/fingerprint.h5" "$d/fingerprint_check.h5" ||
        die "$id: cannot resume: it was recorded by $(cat "$d/commit") and $now records its fingerprint scene differently; run it on to the end under $(cat "$d/commit"), or remove $d to start it again"
      echo "reproduce: $id: $now records the fingerprint bitwise as $(cat "$d/commit"): resuming under it"
      echo "$now" >> "$d/resumed_by"
    fi
    resume=(--resume)
    echo "reproduce: $id: resuming"
  else
    echo "$now" > "$d/commit"
    fingerprint "$k" "$d/fingerprint.h5" || die "$id: the fingerprint scene failed"
    resume=(--overwrite)
    echo "reproduce: $id: starting"
  fi
  [ "$stop" = 1 ] && return 0
  mapfile -t flags < <(set_flags "$k")
  echo "drumseg run ${scenes[$k]#"$root"/} -o run.h5 --threads $threads ${flags[*]} ${resume[*]}  # $(date -u +%FT%TZ), $now" >> "$d/commands"
  "$drumseg" run "${scenes[$k]}" -o "$d/run.h5" --threads "$threads" "${flags[@]}" "${resume[@]}" >> "$d/log" 2>&1 &
  child=$!
  # A trapped signal ends a wait early: wait again until the run itself has exited.
  while :; do
    rc=0
    wait "$child" || rc=$?
    kill -0 "$child" 2>/dev/null || break
  done
  child=""
  case $rc in
    0) grep -a 'drumseg run: .*p-steps/s' "$d/log" | tail -1 > "$d/done" || true
       [ -s "$d/done" ] || echo "finished" > "$d/done"
       echo "reproduce: $id: finished"
       finish_one "$k" ;;
    130) echo "reproduce: $id: interrupted at a checkpoint; run the campaign again to resume" ;;
    *) tail -1 "$d/log" > "$d/failed"; echo "reproduce: $id: failed (exit $rc): $(cat "$d/failed")" >&2 ;;
  esac
}

# The compact copy and its analysis, into the results folder.
finish_one() {
  local k=$1 id=${ids[$1]} d=$dir/${ids[$1]} out
  mkdir -p "$results"
  out=$results/$id.h5
  if [ -n "${keeps[$k]}" ]; then
    "$analyser" compact "$d/run.h5" "$d/compact.h5" --positions "${keeps[$k]}" --snapshot-every 1.99 > /dev/null
  else
    "$analyser" compact "$d/run.h5" "$d/compact.h5" --no-snapshots > /dev/null
  fi
  h5repack -f SHUF -f GZIP=6 "$d/compact.h5" "$out.tmp" && mv "$out.tmp" "$out"
  rm -f "$d/compact.h5"
  local analyses="" what
  for what in spectrum analyse; do
    # The oscillation test of analyse runs before the first merging (docs/analysis.md, Spectra);
    # spectrum's over the whole run.
    local flag=--json
    [ "$what" = analyse ] && flag=--before-merging
    if "$analyser" "$what" "$out" $flag > "$results/$id.$what.json" 2> "$d/$what.log"; then
      analyses+="drumseg $what $id.h5 $flag > $id.$what.json ($("$analyser" --version))"$'\n'
    else
      rm -f "$results/$id.$what.json"
      analyses+="drumseg $what failed: $(tail -1 "$d/$what.log")"$'\n'
    fi
  done
  { echo "# $id"; echo; echo "Made by scripts/reproduce.sh from ${campaign#"$root"/}; commands (UTC date, commit):"; echo
    sed 's/^/    /' "$d/commands"; echo; echo "Last progress line: $(cat "$d/done")"; echo; echo "$analyses"; } > "$results/$id.md"
  # The campaign's table so far: every finished run, then each scene over its seeds.
  { echo "# $name: finished runs"; echo; echo "\`drumseg analyse --table --before-merging\` of the compact copies ($("$analyser" --version)); docs/analysis.md defines the measures."; echo
    "$analyser" analyse --table --before-merging "$results"/*.h5 --surrogates 99; } > "$results/summary.md.tmp" 2> "$d/table.log" &&
    mv "$results/summary.md.tmp" "$results/summary.md" || rm -f "$results/summary.md.tmp"
  if [ "$commit_results" = 1 ]; then
    local files=("$results/$id.h5" "$results/$id.md") f
    for f in "$results/$id.spectrum.json" "$results/$id.analyse.json" "$results/summary.md"; do [ -f "$f" ] && files+=("$f"); done
    # A failed commit (another git command holding the index) leaves the files for a later commit;
    # the campaign goes on.
    { git -C "$root" add -- "${files[@]}" &&
        git -C "$root" commit -q -m "reproduce/$name: $id finished ($(sed 's/^drumseg run: //' "$d/done"))" -- "${files[@]}"; } ||
      echo "reproduce: $id: git commit failed; commit ${files[*]} by hand" >&2
  fi
}

status() {
  local k id st p rate=0 left=0 cost done_rot aim line running=""
  if [ -f "$dir/driver.pid" ] && kill -0 "$(cat "$dir/driver.pid")" 2>/dev/null; then running=$(cat "$dir/current" 2>/dev/null || true); fi
  printf '  %-18s %-12s %s\n' run state progress
  for k in "${!ids[@]}"; do
    id=${ids[$k]}
    st=$(state_of "$id")
    [ "$id" = "$running" ] && st=running
    read -r done_rot aim line < <(progress_of "$k")
    [ "$line" != 0 ] && rate=$line
    p=""
    if [ "$st" != done ] && [ "$st" != failed ]; then
      cost=$(cost_of "$k")
      [ "$st" = pending ] && p=$(awk -v c="$cost" 'BEGIN {printf "%.2g p-steps", c}') || p="rotation $done_rot / $aim"
      left=$(awk -v l="$left" -v c="$cost" -v r="$done_rot" -v a="$aim" 'BEGIN {printf "%.0f", l + (a > 0 ? c * (1 - r / a) : c)}')
    fi
    printf '  %-18s %-12s %s\n' "$id" "$st" "$p"
  done
  # The ETA at the last rate any run reported (p-steps/s).
  awk -v l="$left" -v r="$rate" 'BEGIN {
    if (l == 0) { print "campaign: nothing left to run"; exit }
    printf "campaign: %.3g particle-steps left", l
    if (r > 0) printf "; at %.3g p-steps/s (the last rate reported) about %.1f h", r, l / r / 3600
    print "" }'
}

case $mode in
  list) printf '%s\n' "${ids[@]}"; exit 0 ;;
  status) status; exit 0 ;;
  stop)
    pid=$(cat "$dir/driver.pid" 2>/dev/null || true)
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || die "$name: no driver running (no live $dir/driver.pid)"
    kill -TERM "$pid"
    while kill -0 "$pid" 2>/dev/null; do sleep 0.5; done
    echo "reproduce: $name: stopped (its run checkpointed)"; exit 0 ;;
esac

[ -x "$drumseg" ] || die "$drumseg: not built (bash scripts/build.sh)"
if [ "$background" = 1 ]; then
  args=("$campaign" --dir "$dir" --results "$results" --threads "$threads")
  [ "$commit_results" = 1 ] && args+=(--commit)
  # The detached driver runs a copy: bash reads a script as it goes, so an edit of the tree's copy
  # must not reach a driver that is running.
  cp "$0" "$dir/driver.sh"
  DRUMSEG_ROOT=$root DRUMSEG=$drumseg DRUMSEG_ANALYSER=$analyser \
    setsid nohup bash "$dir/driver.sh" "${args[@]}" >> "$dir/driver.log" 2>&1 < /dev/null &
  echo "reproduce: $name: running in the background (pid $!); log $dir/driver.log; --status, --stop"
  exit 0
fi

trap on_signal INT TERM
case $mode in
  one)
    if [ -n "$index" ]; then
      [[ $index =~ ^[0-9]+$ ]] && [ "$index" -lt ${#ids[@]} ] || die "--index $index: the campaign has runs 0..$((${#ids[@]} - 1))"
      k=$index
    else
      k=""
      for j in "${!ids[@]}"; do [ "${ids[$j]}" = "$only" ] && k=$j; done
      [ -n "$k" ] || die "--only $only: no such run in $name (--list)"
    fi
    run_one "$k" ;;
  analyse)
    for k in "${!ids[@]}"; do [ "$(state_of "${ids[$k]}")" = done ] && finish_one "$k"; done ;;
  run)
    if [ -f "$dir/driver.pid" ] && kill -0 "$(cat "$dir/driver.pid")" 2>/dev/null && [ "$(cat "$dir/driver.pid")" != $$ ]; then
      die "$name: a driver already runs (pid $(cat "$dir/driver.pid"))"
    fi
    echo $$ > "$dir/driver.pid"
    for k in "${!ids[@]}"; do
      [ "$stop" = 1 ] && break
      echo "${ids[$k]}" > "$dir/current"
      run_one "$k"
    done
    rm -f "$dir/current" "$dir/driver.pid"
    [ "$stop" = 1 ] && exit 130
    status ;;
esac
