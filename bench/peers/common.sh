# Shared by bench/peers/{run,trajectory,statistics}.sh (sourced): paths, packages, and running each
# code from a drumseg state. The peers read the state drumseg exports (drumseg export-state) and
# drumseg's own pair table (drumseg contacts --json), so all three integrate the same law from the
# same grains.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
peers=$root/bench/peers
drumseg=${DRUMSEG:-$root/build/apps/drumseg}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
[ -x "$drumseg" ] || { echo "$drumseg: not built (scripts/build.sh)" >&2; exit 2; }

# Installs the Debian packages the peers need (command:package pairs) when a command is missing.
need() {
  local missing=() pair
  for pair in "$@"; do command -v "${pair%%:*}" >/dev/null || missing+=("${pair#*:}"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
}
need liggghts:liggghts lmp:lammps mpirun:openmpi-bin gnuplot:gnuplot-nox python3:python3 h5dump:hdf5-tools

source "$root/bench/stamp.sh"
commit=$(bench_commit)
machine=$(bench_machine)
v_liggghts=$(dpkg-query -W -f '${Version}' liggghts)
v_lammps=$(dpkg-query -W -f '${Version}' lammps)

# prepare WORK SCENE STATE.h5 [--set ...]: exports STATE.h5's checkpoint for the peers
# (WORK/state.data with types 1, 2; WORK/state3.data with a third, wall, type for LIGGGHTS),
# writes the coefficient includes and the STL caps, and WORK/state.json.
prepare() {
  local work=$1 scene=$2 state=$3
  shift 3
  "$drumseg" export-state "$state" "$work/state.data" --json > "$work/state.json"
  "$drumseg" export-state "$state" "$work/state3.data" --atom-types 3 > /dev/null
  "$drumseg" contacts "$scene" "$@" --json > "$work/contacts.json"
  python3 "$peers/peers.py" coeffs "$work/contacts.json" "$work/state.json" "$work"
  python3 "$peers/peers.py" caps "$(python3 "$peers/peers.py" scene "$work/state.json" drum_radius)" \
    "$(python3 "$peers/peers.py" scene "$work/state.json" drum_length)" "$work/cap"
  : > "$work/nodump.in"
}

# spin_up RUN.h5 SCENE ROTATIONS [--set ...]: drumseg pours, settles and rotates the scene (1
# threads); SPUN=FILE.h5 (with FILE.h5.ckpt) takes that run instead, when it is the same scene.
spin_up() {
  local out=$1 scene=$2 rotations=$3
  shift 3
  if [ -n "${SPUN:-}" ]; then
    cp "$SPUN" "$out" && cp "$SPUN.ckpt" "$out.ckpt"
    echo "spun-up state: $SPUN" >&2
    return
  fi
  echo "spinning the drum up: drumseg, $scene, $rotations rotations" >&2
  "$drumseg" run "$scene" -o "$out" --threads 1 "$@" --set output.snapshot_interval=1000 \
    --set output.checkpoint_interval=1000 --set time.rotations="$rotations" 2>"$out.log"
}

# launcher RANKS: the MPI prefix for that many ranks (none for 1).
launcher() { [ "$1" = 1 ] || echo "mpirun -np $1 --bind-to core"; }

# run_lammps WORK RANKS NSTEPS EVERY LOG
run_lammps() {
  $(launcher "$2") lmp -echo none -screen none -log "$5" -var data "$1/state.data" -var coeffs "$1/coeffs_lammps.in" \
    -var nsteps "$3" -var every "$4" -in "$peers/drum_lammps.in" >/dev/null
}

# run_liggghts WORK RANKS NSTEPS EVERY LOG [DUMPCMD]
run_liggghts() {
  (cd "$1" && $(launcher "$2") liggghts -echo none -log "$5" -var data state3.data \
    -var coeffs coeffs_liggghts.in -var caps cap -var nsteps "$3" -var every "$4" -var dumpcmd "${6:-nodump.in}" \
    -in "$peers/drum_liggghts.in" >/dev/null)
}

# rot STATE.json N: N steps in rotations at the state's dt and rotation rate; drumseg's schedule
# rounds intervals to whole steps, so this makes exactly N steps.
rot() { python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(repr(int(sys.argv[2])*s['dt']*abs(s['scene']['rotation_rate'])))" "$1" "$2"; }

# plot_peers CSV PNG: median particle-steps per second per code and thread count, as bars; the
# CSV's first line (command, date, commit, versions, machine) is the caption.
plot_peers() {
  local medians chart reps
  medians=$(awk -F, '/^[a-z]/ && !/^code,/ {print $1 "_" $2, $6}' "$1" | python3 "$peers/peers.py" median | sort)
  reps=$(awk -F, '/^drumseg,1,/' "$1" | wc -l)
  chart=$(for code in drumseg lammps liggghts; do
    echo "$code $(echo "$medians" | awk -v k="${code}_1" '$1 == k {print $2}') $(echo "$medians" | awk -v k="${code}_2" '$1 == k {print $2}')"
  done)
  echo "medians (particle-steps/s) of $reps runs each:"
  echo "$medians"
  gnuplot <<GP
set terminal pngcairo size 900,560 font ",10" noenhanced
set output "$2"
set title "Run B/C drum, $(awk -F, '/^drumseg,/ {print $3 " grains, " $4 " steps"; exit}' "$1") from one spun-up state, median of $reps interleaved runs\n$(head -n 1 "$1" | cut -c3- | sed 's/; lammps/\\nlammps/')" font ",9"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel "particle-steps per second"
set format y "%.1e"
set yrange [0:*]
set key top right
set grid ytics
\$data << EOD
$chart
EOD
plot \$data using 2:xtic(1) title "1 thread / rank", "" using 3 title "2 threads / ranks"
GP
}
